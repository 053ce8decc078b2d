"""Our PDDL model to unified-planning (UP) and back.

UP is imported only inside these functions: importing its model and parsers costs over a
second, which the default planner should never pay.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable
from types import ModuleType
from typing import TYPE_CHECKING, Any

from llmmap.errors import PddlError, PlannerCrashed, PlannerMissing, PlannerTimeout, Unsolvable
from llmmap.pddl.grounding import GroundAction, instantiate
from llmmap.pddl.model import ROOT_TYPE, Atom, Domain, Problem
from llmmap.pddl.writer import problem_to_pddl

if TYPE_CHECKING:
    from unified_planning.environment import Environment
    from unified_planning.model import Problem as UpProblem

INSTALL_HINT = "pip install 'llmmap[planners]'"


def require(module: str, planner: str) -> ModuleType:
    """Import a module a planner needs, or raise PlannerMissing saying how to install it."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        missing = e.name or module
        raise PlannerMissing(
            f"planner {planner!r} needs the Python package {missing!r}, which is not installed "
            f"({e}); install the planners with: {INSTALL_HINT}"
        ) from e


def up_environment(planner: str = "unified-planning") -> Environment:
    """Return UP's global environment with the engines' credits banner silenced."""
    shortcuts = require("unified_planning.shortcuts", planner)
    env = shortcuts.get_environment()
    env.credits_stream = None
    return env


def domain_to_pddl(domain: Domain) -> str:
    """Write the domain model back as STRIPS+typing PDDL."""
    # A type listed without a parent stays so: with `object` among them it is a sibling of
    # hand, area and point (see Domain.top_level), and `hand - object` would change that.
    types = " ".join(
        t if t in domain.top_level else f"{t} - {p}"
        for t, p in domain.types.items()
        if t != ROOT_TYPE or t in domain.top_level
    )
    constants = " ".join(f"{c} - {t}" for c, t in domain.constants.items())
    # UP's reader takes no `either`: a predicate gets the members' closest common type.
    predicates = "\n    ".join(
        f"({p.name}{''.join(f' {q.name} - {domain.widened(q.type)}' for q in p.params)})"
        for p in domain.predicates.values()
    )
    refuse_either_parameters(domain, "the PDDL written for the other planners")
    actions = "\n".join(
        f"  (:action {a.name}\n"
        f"    :parameters ({' '.join(f'{p.name} - {p.type}' for p in a.params)})\n"
        f"    :precondition (and {_atoms(a.precondition)})\n"
        f"    :effect (and {_atoms(a.add)} {_atoms(f'(not {d})' for d in a.delete)}))"
        for a in domain.actions.values()
    )
    return (
        f"(define (domain {domain.name})\n"
        "  (:requirements :strips :typing)\n"
        + (f"  (:types {types})\n" if types else "")
        + (f"  (:constants {constants})\n" if constants else "")
        + f"  (:predicates\n    {predicates})\n{actions}\n)\n"
    )


def refuse_either_parameters(domain: Domain, writer: str) -> None:
    """Raise PddlError for an action parameter of an `either` type, which the writer cannot
    express (in a predicate it is widened instead: see Domain.widened)."""
    for a in domain.actions.values():
        either = [p.name for p in a.params if p.type != domain.widened(p.type)]
        if either:
            raise PddlError(
                f"action {a.name}: parameter {either[0]} has an `either` type, which "
                f"{writer} cannot express; use --planner optimal"
            )


def _atoms(atoms: Iterable[Atom | str]) -> str:
    return " ".join(map(str, atoms))


def to_up_problem(domain: Domain, problem: Problem, planner: str = "unified-planning") -> UpProblem:
    """Return the problem as a single-agent UP Problem, read through UP's own PDDL reader."""
    up_environment(planner)
    io = require("unified_planning.io", planner)
    return io.PDDLReader().parse_problem_string(domain_to_pddl(domain), problem_to_pddl(problem))


def solved_plan(result: Any, planner: str) -> Any:
    """Return the plan of a UP PlanGenerationResult, or raise the matching PlanningError."""
    from unified_planning.engines import PlanGenerationResultStatus as Status

    status = result.status
    if status in (Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY) and result.plan is not None:
        return result.plan
    if status == Status.UNSOLVABLE_PROVEN:
        raise Unsolvable(f"{planner}: no plan reaches the goal (proved by the planner)")
    if status == Status.UNSOLVABLE_INCOMPLETELY:
        raise Unsolvable(f"{planner}: gave up without a plan (no proof that none exists)")
    if status == Status.TIMEOUT:
        raise PlannerTimeout(f"{planner}: the engine reported a timeout")
    raise PlannerCrashed(f"{planner}: the engine ended with {status.name}{_log_tail(result)}")


def _log_tail(result: Any, lines: int = 8) -> str:
    text = "\n".join(m.message for m in result.log_messages or () if m.message.strip())
    tail = text.strip().splitlines()[-lines:]
    return (":\n  " + "\n  ".join(tail)) if tail else ""


def to_ground_actions(domain: Domain, problem: Problem, plan: Any) -> list[GroundAction]:
    """Map a UP SequentialPlan of the single-agent problem back to our ground actions."""
    objects = problem.all_objects(domain)
    out = []
    for instance in plan.actions:
        name = instance.action.name
        args = tuple(p.object().name for p in instance.actual_parameters)
        schema = domain.actions.get(name)
        if schema is None:
            raise PlannerCrashed(f"the planner returned an unknown action {name!r}")
        try:
            out.append(instantiate(domain, objects, schema, args))
        except PddlError as e:
            raise PlannerCrashed(f"the planner returned an action that does not fit: {e}") from e
    return out
