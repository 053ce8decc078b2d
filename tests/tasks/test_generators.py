import re

import pytest

from llmmap.domain import bimanual_domain
from llmmap.errors import InputError
from llmmap.pddl.check import problem_errors
from llmmap.pddl.model import Atom, Problem
from llmmap.pddl.parser import parse_goal
from llmmap.problem.initial_state import initial_atoms, scene_objects
from llmmap.scene.model import Area, PointKind
from llmmap.scene.recognizer import Evidence, recognize
from llmmap.tasks import (
    handover_chain,
    rearrange,
    serve_both,
    servefruit,
    servefruit_far,
    servewater,
    stack_and_serve,
    stackblock,
)
from llmmap.tasks.common import MIN_GAP, NICOL
from llmmap.tasks.model import (
    RearrangeTarget,
    ServeBothTarget,
    ServeFruitTarget,
    ServeWaterTarget,
    StackAndServeTarget,
    StackBlockTarget,
    Target,
    Task,
)
from llmmap.tasks.registry import FAMILIES, PAPER_FAMILIES, generate, stackblock_task

SEEDS = range(20)
ALL_VARIANTS = {
    "servewater": {v.label for v in servewater.VARIANTS},
    "servefruit": {v.label for v in servefruit.VARIANTS},
    **{
        f"stackblock-{n}": {v.label for v in stackblock.layouts(shapes, NICOL)}
        for n, shapes in stackblock.SHAPES.items()
    },
    "rearrange": {v.label for v in rearrange.VARIANTS},
    "serve-both": {v.label for v in serve_both.VARIANTS},
    "stack-and-serve": {v.label for v in stack_and_serve.VARIANTS},
    "handover-chain": {v.label for v in handover_chain.VARIANTS},
    "servefruit-far": {v.label for v in servefruit_far.variants(NICOL)},
}


def tasks(family: str) -> list[Task]:
    return [generate(family, seed) for seed in SEEDS]


def test_the_families_are_the_papers_stackblock_up_to_ten_and_the_mixed_ones():
    assert PAPER_FAMILIES == ("servewater", "servefruit", "stackblock-4", "stackblock-5")
    mixed = ["rearrange", "serve-both", "stack-and-serve"]
    scaled = [f"stackblock-{n}" for n in range(6, 11)]
    any_cell = ["handover-chain", "servefruit-far"]
    assert list(FAMILIES) == [*PAPER_FAMILIES, *scaled, *mixed, *any_cell]
    assert all(spec.description for spec in FAMILIES.values())


def test_an_unknown_family_names_the_known_ones():
    with pytest.raises(InputError, match="unknown task family 'stackblock-11'.*servewater"):
        generate("stackblock-11", 0)


@pytest.mark.parametrize("family", FAMILIES)
def test_the_same_seed_gives_the_same_task(family):
    assert generate(family, 5) == generate(family, 5)
    assert generate(family, 5).model_dump_json() == generate(family, 5).model_dump_json()


@pytest.mark.parametrize("family", FAMILIES)
def test_different_seeds_give_different_tasks(family):
    scenes = {t.scene.model_dump_json() for t in tasks(family)}
    assert len(scenes) == len(SEEDS)
    assert len({t.instruction for t in tasks(family)}) > 5


@pytest.mark.parametrize("family", FAMILIES)
def test_every_variant_occurs_within_twenty_seeds(family):
    expected = ALL_VARIANTS[family]
    assert {t.variant for t in tasks(family)} == expected
    # consecutive blocks of n seeds hold every variant once
    first = [generate(family, s).variant for s in range(len(expected))]
    assert sorted(first) == sorted(expected)


@pytest.mark.parametrize("family", FAMILIES)
def test_tasks_survive_a_json_round_trip(family):
    task = generate(family, 3)
    assert Task.model_validate_json(task.model_dump_json()) == task


def check_areas(task: Task, intended: dict[str, Area]) -> None:
    layout = recognize(task.scene)
    by_position = recognize(task.scene, prefer=Evidence.POSITION)
    for name, area in intended.items():
        assert layout.area_of(name) == area, (task.seed, name)
    # Boxes may straddle a line, but their centre is on the same side as the position.
    for r in layout.items:
        assert r.area == by_position.area_of(r.name), (task.seed, r)


def test_servewater_scenes_are_recognised_as_intended():
    layouts = {v.label: v for v in servewater.VARIANTS}
    for task in tasks("servewater"):
        v = layouts[task.variant]
        human = recognize(task.scene).human_area
        intended = {
            "blue_cup": v.blue,
            "yellow_cup": v.yellow,
            "store_point": v.box,
            "serve_point": human,
            "handover_1": Area.OVERLAP,
            "handover_2": Area.OVERLAP,
        }
        check_areas(task, intended)
    humans = {recognize(t.scene).human_area for t in tasks("servewater")}
    assert humans == set(Area)


def test_servefruit_scenes_are_recognised_as_intended():
    layouts = {v.label: v for v in servefruit.VARIANTS}
    for task in tasks("servefruit"):
        v = layouts[task.variant]
        assert recognize(task.scene).human_area == Area.OVERLAP
        intended = {"apple": v.apple, "banana": v.banana, "bowl": v.bowl}
        check_areas(task, {**intended, "serve_point": Area.OVERLAP})


@pytest.mark.parametrize("family", ["stackblock-4", "stackblock-5"])
def test_stackblock_scenes_are_recognised_as_intended(family):
    for task in tasks(family):
        human = re.search(r"human (\w+)", task.variant).group(1)
        check_areas(task, {"tray": Area(human), "handover_1": Area.OVERLAP})
        layout = recognize(task.scene)
        assert {layout.area_of(o.name) for o in task.scene.objects} == set(Area)


def test_some_boxes_straddle_a_line():
    straddling = [
        r for family in PAPER_FAMILIES for t in tasks(family) for r in recognize(t.scene).straddling
    ]
    assert len(straddling) >= 5
    assert {r.straddles for r in straddling} >= {"left line", "right line"}


@pytest.mark.parametrize("family", FAMILIES)
def test_objects_keep_apart(family):
    for task in tasks(family):
        ps = [o.position for o in task.scene.objects]
        for i, a in enumerate(ps):
            for b in ps[i + 1 :]:
                assert ((a.x - b.x) ** 2 + (a.y - b.y) ** 2) ** 0.5 >= MIN_GAP - 1e-9


def target_goal(target: Target) -> set[Atom]:
    """The goal a target stands for, written out independently of the generators."""
    if isinstance(target, ServeWaterTarget):
        return {
            Atom("has_water", (target.target_cup,)),
            Atom("object_at_point", (target.source_cup, target.store_point)),
            Atom("is_free", (target.source_cup,)),
            Atom("object_at_point", (target.target_cup, target.serve_point)),
        }
    if isinstance(target, ServeFruitTarget):
        return {Atom("on", (f, target.bowl)) for f in target.fruits} | {
            Atom("object_at_point", (target.bowl, target.serve_point)),
            Atom("lifting", (target.bowl, "left")),
            Atom("lifting", (target.bowl, "right")),
        }
    if isinstance(target, RearrangeTarget):
        atoms = {Atom("is_free", (m.object,)) for m in target.moves}
        for m in target.moves:
            where = ("object_at_point", m.point) if m.point else ("object_at_area", m.area)
            atoms.add(Atom(where[0], (m.object, where[1])))
        return atoms
    if isinstance(target, ServeBothTarget):
        atoms = {Atom("has_water", (target.target_cup,))}
        atoms |= {Atom("on", (f, target.bowl)) for f in target.fruits}
        atoms.add(Atom("object_at_point", (target.served, target.serve_point)))
        if target.served == target.bowl:
            atoms |= {Atom("lifting", (target.bowl, h)) for h in ("left", "right")}
        return atoms
    if isinstance(target, StackAndServeTarget):
        tower = target.tower
        atoms = {Atom("object_at_point", (tower[0], target.tray)), Atom("is_free", (tower[-1],))}
        atoms |= {Atom("on", (tower[i], tower[i - 1])) for i in range(1, len(tower))}
        return atoms | {Atom("object_at_point", (target.cup, target.serve_point))}
    assert isinstance(target, StackBlockTarget)
    atoms = set()
    for pile in target.piles:
        atoms.add(Atom("object_at_point", (pile[0], target.tray)))
        atoms |= {Atom("on", (pile[i], pile[i - 1])) for i in range(1, len(pile))}
        atoms.add(Atom("is_free", (pile[-1],)))
    return atoms


@pytest.mark.parametrize("family", FAMILIES)
def test_the_goal_fits_the_domain_and_matches_the_target(family):
    domain = bimanual_domain()
    for task in tasks(family):
        goal = parse_goal(task.goal_pddl)
        problem = Problem(
            "p", "bimanual", scene_objects(task.scene), initial_atoms(task.scene), goal
        )
        assert problem_errors(domain, problem) == []
        assert len(set(goal)) == len(goal)
        assert set(goal) == target_goal(task.target)


def test_servewater_goal_is_the_papers():
    task = generate("servewater", 0)
    assert task.goal_pddl == (
        "(and (has_water yellow_cup) (object_at_point blue_cup store_point) (is_free blue_cup) "
        "(object_at_point yellow_cup serve_point))"
    )


def test_stackblock_piles_follow_the_variant():
    for family in ("stackblock-4", "stackblock-5"):
        for task in tasks(family):
            shape = re.search(r"piles \(([\d, ]+)\)", task.variant).group(1)
            sizes = [int(s) for s in shape.split(",") if int(s) > 0]
            assert [len(p) for p in task.target.piles] == sizes
            names = [b for p in task.target.piles for b in p]
            assert sorted(names) == sorted(o.name for o in task.scene.objects)


@pytest.mark.parametrize("family", PAPER_FAMILIES)
def test_the_instruction_names_the_right_things(family):
    palette = set(stackblock.PALETTE)
    for task in tasks(family):
        words = set(re.findall(r"[a-z]+", task.instruction.lower()))
        if family.startswith("stackblock"):
            colours = {o.color for o in task.scene.objects}
            assert words & palette == colours, task.instruction
        elif family == "servewater":
            assert {"blue", "yellow"} <= words
            assert words & {"human", "person", "user"}
        else:
            assert {"apple", "banana", "bowl"} <= words


def test_points_have_the_right_affordances():
    water, fruit, stack = (
        generate(f, 1).scene for f in ("servewater", "servefruit", "stackblock-4")
    )
    for scene in (water, fruit, stack):
        for origin in scene.points_of(PointKind.HAND_ORIGIN):
            assert not origin.accessible and not origin.releasable
    assert not water.point("serve_point").releasable
    assert water.point("store_point").label == "the store point on the brown box"
    assert all(p.releasable for p in water.points_of(PointKind.HANDOVER))
    # In ServeFruit only the table's centre, where the bowl goes, may hold something.
    releasable = [p.name for p in fruit.points_of(PointKind.HANDOVER) if p.releasable]
    assert releasable == ["table_centre"]
    assert all(p.accessible for p in fruit.points_of(PointKind.HANDOVER))
    assert stack.point("tray").releasable
    bowl = fruit.object("bowl")
    assert bowl.bulky and bowl.container and not bowl.graspable
    assert water.object("blue_cup").has_water and not water.object("yellow_cup").has_water


@pytest.mark.parametrize(("n", "sizes"), [(6, [3, 3]), (8, [4, 4]), (10, [5, 5]), (5, [3, 2])])
def test_scaled_stackblock_tasks_have_two_even_piles(n, sizes):
    task = stackblock_task(3, n)
    assert task.family == f"stackblock-{n}x2"
    assert generate(task.family, 3) == task
    assert [len(p) for p in task.target.piles] == sizes
    assert len(task.scene.objects) == n


def test_scaled_stackblock_takes_a_pile_shape():
    task = stackblock_task(0, 8, (5, 3))
    assert [len(p) for p in task.target.piles] == [5, 3]
    assert [len(p) for p in stackblock_task(0, 4, (4, 0)).target.piles] == [4]


@pytest.mark.parametrize(
    ("n", "shape", "message"),
    [(11, None, "1 to 10 blocks"), (0, None, "1 to 10 blocks"), (6, (4, 1), "do not add up")],
)
def test_bad_stackblock_sizes_are_input_errors(n, shape, message):
    with pytest.raises(InputError, match=message):
        stackblock_task(0, n, shape)
