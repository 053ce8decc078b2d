from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.pddl.grounding import ground, instantiate
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_problem
from llmmap.plan.invariants import prune
from llmmap.plan.mutex import pair_reach
from llmmap.plan.optimal import OptimalPlanner

PROBLEMS = [
    Path(__file__).parents[1] / "fixtures" / "handover_two_blocks.pddl",
    Path(__file__).parent / "fixtures" / "stack4_2piles.pddl",
]


def _task(path: Path):
    domain = bimanual_domain()
    return domain, parse_problem(path.read_text()), ground(domain, parse_problem(path.read_text()))


def test_finds_the_hand_and_the_location_groups():
    domain, _, task = _task(PROBLEMS[0])
    _, groups = prune(domain, task)
    exact = {g.facts for g in groups if g.exactly_one}
    hand = {
        Atom("available", ("left",)),
        Atom("lifting", ("b1", "left")),
        Atom("lifting", ("b2", "left")),
    }
    assert frozenset(hand) in exact
    # b2 lies at a point, is held above a block, or rests on one: exactly one of them.
    where = next(g for g in exact if Atom("object_at_point", ("b2", "b2_spot")) in g)
    assert Atom("above", ("b2", "b1")) in where and Atom("on", ("b2", "b1")) in where


def test_prune_drops_actions_that_need_two_facts_of_one_group():
    domain, _, task = _task(PROBLEMS[0])
    pruned, _ = prune(domain, task)
    names = {str(a) for a in set(task.actions) - set(pruned.actions)}
    # b1 over itself would have to be in two areas at once.
    assert "(move_above left b1 b1 tray left_area overlap_area)" in names


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.stem)
def test_groups_and_mutexes_hold_in_every_state_of_a_plan(path):
    domain, problem, task = _task(path)
    task, groups = prune(domain, task)
    reach = pair_reach(task)
    plan = OptimalPlanner().solve(domain, problem, timeout=60)
    objects = problem.all_objects(domain)
    state = problem.init
    states = [state]
    for step in plan.steps:
        ground_step = [instantiate(domain, objects, domain.actions[a.action], a.args) for a in step]
        for a in ground_step:
            state = state - a.delete
        state = state.union(*(a.add for a in ground_step))
        states.append(state)
    for s in states:
        for g in groups:
            assert len(g.facts & s) <= 1 and (not g.exactly_one or len(g.facts & s) == 1)
        assert reach.consistent(s & task.facts)


def test_h2_knows_one_hand_holds_one_block():
    _, _, task = _task(PROBLEMS[0])
    reach = pair_reach(task)
    assert reach.reached(Atom("lifting", ("b1", "left")))
    assert not reach.consistent([Atom("lifting", ("b1", "left")), Atom("lifting", ("b2", "left"))])
    assert reach.consistent([Atom("lifting", ("b1", "left")), Atom("lifting", ("b2", "right"))])


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.stem)
def test_h2_lists_the_actions_whose_precondition_is_consistent(path):
    domain, _, task = _task(path)
    task, _ = prune(domain, task)
    reach = pair_reach(task)
    expected = tuple(i for i, a in enumerate(task.actions) if reach.consistent(a.pre))
    assert reach.applicable == expected
    assert len(expected) < len(task.actions)  # some actions h^2 rules out, on these fixtures
