"""Action costs (`:action-costs`): what a ground action adds to (total-cost)."""

from __future__ import annotations

from collections.abc import Iterable

from llmmap.errors import PddlError
from llmmap.pddl.grounding import GroundAction
from llmmap.pddl.model import Atom, Domain, Problem


def minimises_cost(domain: Domain, problem: Problem) -> bool:
    """Whether the problem asks for least total cost: `(:metric minimize (total-cost))` and
    actions with costs.  Without the metric, costs are ignored, as IPC planners do."""
    return problem.minimize_cost and domain.has_costs


def action_cost(domain: Domain, problem: Problem, action: GroundAction) -> int:
    """Return the cost of a ground action: the sum of its `increase` terms, 0 without any."""
    schema = domain.actions[action.name]
    binding = {p.name: a for p, a in zip(schema.params, action.args, strict=True)}
    total = 0
    for term in schema.cost:
        if isinstance(term, int):
            total += term
            continue
        ground = Atom(term.predicate, tuple(binding.get(a, a) for a in term.args))
        if ground not in problem.values:
            raise PddlError(f"{action}: its cost {ground} has no value in the problem's :init")
        total += problem.values[ground]
    return total


def action_costs(
    domain: Domain, problem: Problem, actions: Iterable[GroundAction]
) -> tuple[int, ...] | None:
    """Return each action's cost, or None when the problem does not minimise cost."""
    if not minimises_cost(domain, problem):
        return None
    return tuple(action_cost(domain, problem, a) for a in actions)
