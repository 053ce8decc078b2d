"""The families beyond the paper's: skills mixed in one scene, each with an answer key."""

import pytest

from llmmap.execute.ground_truth import validate
from llmmap.pipeline import plan_task
from llmmap.scene.model import Area
from llmmap.scene.recognizer import recognize
from llmmap.tasks import rearrange, serve_both, stack_and_serve
from llmmap.tasks.registry import FAMILIES, generate

MIXED = ("rearrange", "serve-both", "stack-and-serve")
SIDES = {Area.LEFT, Area.RIGHT}


def tasks(family, seeds=range(20)):
    return [generate(family, s) for s in seeds]


@pytest.mark.parametrize("family", MIXED)
def test_they_are_registered_and_described(family):
    assert family in FAMILIES
    assert FAMILIES[family].description


@pytest.mark.parametrize(
    ("family", "module"),
    [("rearrange", rearrange), ("serve-both", serve_both), ("stack-and-serve", stack_and_serve)],
)
def test_each_has_six_phrasings_that_all_occur(family, module):
    templates = getattr(module, "TEMPLATES", None) or (*module.SERVE_CUP, *module.SERVE_BOWL)
    assert len(templates) >= 6
    # The first words of a phrasing tell its sentence shape apart, whatever the names in it.
    openings = {" ".join(t.instruction.split()[:2]) for t in tasks(family, range(120))}
    assert len(openings) >= 6, openings


def test_rearrange_moves_cross_the_table_and_need_a_handover():
    for task in tasks("rearrange"):
        layout = recognize(task.scene)
        crossing = 0
        for move in task.target.moves:
            start = layout.area_of(move.object)
            end = Area(move.area.removesuffix("_area")) if move.area else layout.area_of(move.point)
            # A thing in the left area that must end in the right one (or back) is out of the
            # reach of either hand alone.
            crossing += {start, end} == SIDES
        expected = int(task.variant.split(", ")[1].split()[0])
        assert crossing == expected, task.variant
        assert len(task.target.moves) in (3, 4)


def test_serve_both_serves_the_bowl_with_the_human_in_front_of_the_overlap():
    served = set()
    for task in tasks("serve-both"):
        t = task.target
        served.add(t.served)
        assert task.scene.object(t.source_cup).has_water
        assert not task.scene.object(t.target_cup).has_water
        if t.served == t.bowl:
            assert recognize(task.scene).human_area == Area.OVERLAP
    assert served == {"bowl", "yellow_cup"}


def test_stack_and_serve_puts_tray_and_serve_point_before_the_human():
    for task in tasks("stack-and-serve"):
        layout = recognize(task.scene)
        assert layout.area_of("tray") == layout.area_of("serve_point") == layout.human_area
        assert len(task.target.tower) in (2, 3)
        assert task.scene.object(task.target.cup).kind == "cup"


@pytest.mark.slow
@pytest.mark.parametrize("family", MIXED)
def test_every_seed_plans_validates_and_is_proven_optimal(family):
    for task in tasks(family):
        run = plan_task(task)  # builtin writer, default (optimal) planner, the executor
        assert run.report.success, (task.seed, run.report)
        assert validate(task, run.plan).success
        assert run.plan.stats.makespan_optimal, task.seed
