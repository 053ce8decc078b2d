"""The true initial state and true goal of a task, whatever problem was written for it."""

from __future__ import annotations

from llmmap.domain import bimanual_domain
from llmmap.errors import InputError, PddlError
from llmmap.execute.executor import ExecutionReport, execute
from llmmap.pddl.check import atom_errors
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_goal
from llmmap.plan.model import ParallelPlan
from llmmap.plan.parallel import DEFAULT_MODE, ParallelMode, ParallelRule
from llmmap.problem.initial_state import initial_atoms, scene_objects
from llmmap.scene.model import Frozen
from llmmap.tasks.model import Task


class GroundTruth(Frozen):
    objects: dict[str, str]
    init: frozenset[Atom]
    goal: tuple[Atom, ...]


def ground_truth(task: Task) -> GroundTruth:
    """Return the task's true state and goal; a goal naming what the scene lacks is bad input."""
    domain = bimanual_domain()
    objects = {**domain.constants, **scene_objects(task.scene)}
    try:
        goal = parse_goal(task.goal_pddl)
    except PddlError as e:
        raise InputError(f"the task's goal_pddl does not parse: {e}") from None
    errors = [e for atom in goal for e in atom_errors(domain, objects, atom)]
    if errors:
        raise InputError("the task's goal does not fit its scene: " + "; ".join(errors))
    return GroundTruth(objects=objects, init=initial_atoms(task.scene), goal=goal)


def validate(
    task: Task, plan: ParallelPlan, parallel: ParallelMode = DEFAULT_MODE
) -> ExecutionReport:
    """Execute the plan from the task's true initial state and check its true goal; under
    `safe` the arms must also stay apart in the task's scene."""
    truth = ground_truth(task)
    rule = ParallelRule.from_scene(task.scene, parallel)
    return execute(bimanual_domain(), truth.objects, truth.init, truth.goal, plan, rule)
