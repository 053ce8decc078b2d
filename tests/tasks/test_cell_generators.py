"""Task generators per robot cell: the same seed gives the same task, things lie in the areas
they were put in, every generated goal fits the domain, and NICOL's tasks did not move."""

import hashlib
import json

import pytest

from llmmap.errors import InputError, SceneError
from llmmap.pddl.parser import parse_goal
from llmmap.scene.camera import seen_in_cell
from llmmap.scene.cells import cell_names, shipped_cell
from llmmap.scene.model import PointKind
from llmmap.scene.recognizer import Evidence, recognize
from llmmap.tasks import servefruit_far
from llmmap.tasks.common import CellGeometry
from llmmap.tasks.model import Task
from llmmap.tasks.registry import FAMILIES, generate

from ..conftest import FIXTURES

SEEDS = range(12)
ANY_CELL = [name for name, spec in FAMILIES.items() if spec.any_cell]
MULTI = ("dual-nicol", "three-arm")


def test_nicol_tasks_are_byte_for_byte_those_before_cells():
    """The 80 paper instances (and the mixed families) of seeds 0-19, as `generate` wrote them
    before the generators took cells."""
    digests = json.loads((FIXTURES / "nicol_task_digests.json").read_text())["digests"]
    assert {"servewater", "servefruit", "stackblock-4", "stackblock-5"} <= set(digests)
    for family, seeds in digests.items():
        for seed, digest in seeds.items():
            text = generate(family, int(seed)).model_dump_json(indent=2)
            assert hashlib.sha256(text.encode()).hexdigest() == digest, (family, seed)
            assert generate(family, int(seed), "nicol") == generate(family, int(seed))


def test_stackblock_families_run_from_four_to_ten_blocks_on_every_cell():
    assert [f for f in FAMILIES if f.startswith("stackblock-")] == [
        f"stackblock-{n}" for n in range(4, 11)
    ]
    for cell in cell_names():
        for n in range(4, 11):
            task = generate(f"stackblock-{n}", 3, cell)
            assert len(task.scene.objects) == n
            assert sum(len(p) for p in task.target.piles) == n
            assert task.scene.robot_cell.name == cell


@pytest.mark.parametrize("cell", MULTI)
@pytest.mark.parametrize("family", ANY_CELL)
def test_a_cell_task_is_seeded_and_round_trips(cell, family):
    task = generate(family, 3, cell)
    assert generate(family, 3, cell) == task
    assert generate(family, 4, cell) != task
    assert Task.model_validate_json(task.model_dump_json()) == task
    assert task.scene.cell == shipped_cell(cell).cell
    assert task.scene.table == shipped_cell(cell).table


@pytest.mark.parametrize("cell", MULTI)
@pytest.mark.parametrize("family", ANY_CELL)
def test_boxes_and_positions_put_everything_in_the_same_area(cell, family):
    for seed in SEEDS:
        scene = generate(family, seed, cell).scene
        by_box, by_position = recognize(scene), recognize(scene, prefer=Evidence.POSITION)
        for r in by_box.items:
            assert r.area_name == by_position.area_name_of(r.name), (seed, r)


@pytest.mark.parametrize("cell", MULTI)
def test_a_box_is_seen_back_where_its_object_is(cell):
    """The scene stage reads a box through the same cell lines the generator drew it with."""
    for seed in SEEDS:
        for o in generate("stackblock-10", seed, cell).scene.objects:
            seen = seen_in_cell(o.bbox, shipped_cell(cell).cell)
            assert seen.y == pytest.approx(o.position.y, abs=0.002), (seed, o.name)


@pytest.mark.parametrize("cell", MULTI)
@pytest.mark.parametrize("family", ANY_CELL)
def test_the_goal_names_only_what_the_scene_and_cell_have(cell, family):
    for seed in SEEDS:
        task = generate(family, seed, cell)
        names = {o.name for o in task.scene.objects} | {p.name for p in task.scene.points}
        names |= set(task.scene.robot_cell.hand_names)
        for atom in parse_goal(task.goal_pddl):
            assert set(atom.args) <= names, (seed, atom)


@pytest.mark.parametrize("cell", MULTI)
def test_stackblock_puts_a_block_in_every_area_and_the_person_before_each(cell):
    areas = set(shipped_cell(cell).cell.area_names)
    humans = set()
    for seed in range(30):
        task = generate("stackblock-8", seed, cell)
        layout = recognize(task.scene)
        assert {layout.area_name_of(o.name) for o in task.scene.objects} == areas
        humans.add(layout.human_area_name)
        assert layout.area_name_of("tray") == layout.human_area_name
    assert humans == areas


def test_stackblock_piles_can_be_given_in_the_family_name():
    assert [len(p) for p in generate("stackblock-8x2", 3, "dual-nicol").target.piles] == [4, 4]
    assert [len(p) for p in generate("stackblock-9x2", 0).target.piles] == [5, 4]
    assert [len(p) for p in generate("stackblock-6x1", 0).target.piles] == [6]
    assert [len(p) for p in generate("stackblock-5+3", 1, "three-arm").target.piles] == [5, 3]
    assert generate("stackblock-8x2", 3).family == "stackblock-8x2"
    with pytest.raises(InputError, match="one pile or two"):
        generate("stackblock-9x3", 0)
    with pytest.raises(InputError, match="1 to 10 blocks"):
        generate("stackblock-8+5", 0)


@pytest.mark.parametrize("cell", cell_names())
def test_handover_chain_crosses_the_whole_table(cell):
    areas = shipped_cell(cell).cell.area_names
    directions = set()
    for seed in SEEDS:
        task = generate("handover-chain", seed, cell)
        (thing,) = task.scene.objects
        (move,) = task.target.moves
        layout = recognize(task.scene)
        ends = (layout.area_name_of(thing.name), layout.area_name_of(move.point))
        assert set(ends) == {areas[0], areas[-1]}, seed
        directions.add(ends)
        # Every shared area on the way has a releasable handover point.
        shared = CellGeometry.of(cell).shared_areas
        handovers = {
            layout.area_name_of(p.name)
            for p in task.scene.points_of(PointKind.HANDOVER)
            if p.releasable
        }
        assert handovers == set(shared)
    assert len(directions) == 2


def test_handover_chain_needs_a_handover_in_every_shared_area():
    """No hand reaches both ends; on dual-nicol the reach chain is four hands long."""
    cell = shipped_cell("dual-nicol").cell
    first, last = cell.area_names[0], cell.area_names[-1]
    assert not [h for h in cell.hands if first in h.reaches and last in h.reaches]
    assert CellGeometry.of("dual-nicol").shared_areas == (
        "left_overlap_area",
        "middle_area",
        "right_overlap_area",
    )


@pytest.mark.parametrize("cell", cell_names())
def test_servefruit_far_starts_the_bowl_at_the_far_end(cell):
    geometry = CellGeometry.of(cell)
    areas = geometry.cell.area_names
    for seed in SEEDS:
        task = generate("servefruit-far", seed, cell)
        layout = recognize(task.scene)
        human, bowl = layout.human_area_name, layout.area_name_of("bowl")
        assert human in geometry.shared_areas
        distance = abs(areas.index(bowl) - areas.index(human))
        assert distance == max(areas.index(human), len(areas) - 1 - areas.index(human))
        lifting = [a.args[1] for a in parse_goal(task.goal_pddl) if a.predicate == "lifting"]
        assert len(lifting) == 2 and set(lifting) <= set(geometry.cell.hands_reaching(human))
        # A stop to push the bowl to in every area between its own and the human's.
        stops = [p for p in task.scene.points if p.name.startswith("bowl_stop_")]
        assert len(stops) == distance and all(p.releasable for p in stops)


def test_servefruit_far_on_dual_nicol_covers_every_shared_area():
    labels = {v.label for v in servefruit_far.variants(CellGeometry.of("dual-nicol"))}
    assert labels == {
        "human left overlap, bowl right",
        "human middle, bowl left",
        "human middle, bowl right",
        "human right overlap, bowl left",
    }
    seen = {generate("servefruit-far", s, "dual-nicol").variant for s in range(4)}
    assert seen == labels


@pytest.mark.parametrize("family", ["servewater", "servefruit", "rearrange", "serve-both"])
def test_nicol_only_families_are_refused_on_another_cell_in_one_line(family):
    with pytest.raises(InputError, match=f"'{family}' is laid out for the nicol cell only") as e:
        generate(family, 0, "dual-nicol")
    assert "\n" not in str(e.value) and "handover-chain" in str(e.value)


def test_an_unknown_cell_names_the_shipped_ones():
    with pytest.raises(SceneError, match="unknown cell 'quad'.*nicol, dual-nicol, three-arm"):
        generate("stackblock-8", 0, "quad")
