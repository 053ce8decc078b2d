"""Every generated task can be solved: a search over the ground actions reaches its goal."""

import heapq
import itertools
from dataclasses import replace

import pytest

from llmmap.domain import bimanual_domain
from llmmap.pddl.grounding import GroundAction, GroundTask, ground
from llmmap.pddl.model import Atom
from llmmap.pipeline import plan_task
from llmmap.problem.writer import BuiltinProblemWriter
from llmmap.tasks.registry import FAMILIES, PAPER_FAMILIES, generate

# The mixed families have up to seven objects: a best-first search takes seconds on some, so
# they run with the slow tests (tests/tasks/test_mixed_families.py plans them all as well).
# Six blocks and more lie beyond the search's state limit (it finds nothing for some
# stackblock-6 and every stackblock-7 within 300,000 states); Fast Downward shows those
# solvable instead.
TALL_STACKS = [f"stackblock-{n}" for n in range(6, 11)]
SEARCHED = [
    f if f in PAPER_FAMILIES else pytest.param(f, marks=pytest.mark.slow)
    for f in FAMILIES
    if f not in TALL_STACKS
]


def find_plan(task: GroundTask, limit: int = 300_000) -> list[GroundAction] | None:
    """Best-first search on unmet goal atoms over bit-set states; complete below the limit.

    Breadth-first search is exact but needs minutes for five blocks; ordering the frontier by
    unmet goals finds a plan in well under a second, and any plan found proves reachability.
    """
    bit = {atom: 1 << i for i, atom in enumerate(sorted(task.facts))}

    def mask(atoms) -> int:
        return sum(bit[a] for a in atoms)

    ops = [(mask(a.pre), mask(a.add), mask(a.delete), a) for a in task.actions]
    goal, start = mask(task.goal), mask(task.init)
    parent: dict[int, tuple[int, GroundAction] | None] = {start: None}
    tie = itertools.count()
    frontier = [(0, next(tie), start)]
    while frontier and len(parent) < limit:
        _, _, state = heapq.heappop(frontier)
        if state & goal == goal:
            plan = []
            while (step := parent[state]) is not None:
                state, action = step
                plan.append(action)
            return plan[::-1]
        for pre, add, delete, action in ops:
            if state & pre == pre:
                nxt = (state & ~delete) | add
                if nxt not in parent:
                    parent[nxt] = (state, action)
                    heapq.heappush(frontier, ((goal & ~nxt).bit_count(), next(tie), nxt))
    return None


def replay(task: GroundTask, plan: list[GroundAction]) -> bool:
    state = task.init
    for action in plan:
        if not action.applicable(state):
            return False
        state = action.apply(state)
    return task.goal <= state


@pytest.mark.parametrize("family", SEARCHED)
@pytest.mark.parametrize("seed", range(20))
def test_every_task_is_solvable(family, seed):
    task = generate(family, seed)
    problem = BuiltinProblemWriter().write(task.scene, task.instruction, "p")
    grounded = ground(bimanual_domain(), problem)
    plan = find_plan(grounded)
    assert plan is not None, f"{family} seed {seed} ({task.variant}) found no plan"
    assert replay(grounded, plan)


@pytest.mark.slow
@pytest.mark.parametrize("family", TALL_STACKS)
@pytest.mark.parametrize("seed", range(3))
def test_every_tall_stack_is_solvable(family, seed):
    pytest.importorskip("up_fast_downward")
    run = plan_task(generate(family, seed), planner="seq-deorder", timeout=120)
    assert run.report.success, f"{family} seed {seed}: {run.report.failure}"


def test_the_search_reports_an_unreachable_goal():
    task = generate("servewater", 0)
    problem = BuiltinProblemWriter().write(task.scene, task.instruction, "p")
    grounded = ground(bimanual_domain(), problem)
    # A hand cannot hold a cup and be free at once; each alone is reachable.
    both = frozenset({Atom("available", ("left",)), Atom("lifting", ("blue_cup", "left"))})
    assert find_plan(replace(grounded, goal=frozenset({Atom("lifting", ("blue_cup", "left"))})))
    assert find_plan(replace(grounded, goal=both)) is None
