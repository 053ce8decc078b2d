"""Any PDDL domain and problem in, a checked parallel plan out: `llmmap solve` and `llmmap check`.

The objects of one type (`hand` unless told otherwise) are agents: each does at most one
action per step, and an action occupies the agents among its arguments.  Every other action
may run beside any action it does not interfere with.  Plans are written as plan/1 JSON or
in the sequential IPC format that VAL and Fast Downward use, one `(action arg ...)` per line.
"""

from __future__ import annotations

import dataclasses
import re
import time
from pathlib import Path

from llmmap.errors import ExecutionError, InputError, PddlError
from llmmap.execute.executor import ExecutionReport, execute_problem
from llmmap.pddl.check import check_problem
from llmmap.pddl.costs import action_cost, minimises_cost
from llmmap.pddl.grounding import instantiate
from llmmap.pddl.model import AGENT_TYPE, Domain, Problem, either_type
from llmmap.pddl.parser import parse_domain, parse_problem, read_sexpr
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.plan.planners import DEFAULT_TIMEOUT_S, get_planner

DEFAULT_PLANNER = "optimal"
# A line of a timed plan, `0.000: (action a b) [1.000]`: the time and duration are dropped.
_IPC_LINE = re.compile(r"^\s*(?:\d+(?:\.\d*)?\s*:)?\s*(\(.*\))\s*(?:\[[^\]]*\])?\s*$")


def read_text(path: str | Path, what: str) -> str:
    """Read a file the user named; a missing or unreadable one is bad input."""
    try:
        return Path(path).read_text()
    except FileNotFoundError:
        raise InputError(f"{what} file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"cannot read {what} file {path}: {e}") from None


def load(
    domain_text: str, problem_text: str, agent_type: str | None = None
) -> tuple[Domain, Problem]:
    """Parse and check a domain and problem; `agent_type` names the type of the agents
    (default `hand`, which a domain need not have)."""
    domain = parse_domain(domain_text)
    problem = parse_problem(problem_text, domain)
    check_problem(domain, problem)
    if agent_type is not None and agent_type not in domain.types:
        known = ", ".join(sorted(domain.types))
        raise InputError(f"--agent-type {agent_type!r} is no type of the domain (types: {known})")
    return dataclasses.replace(domain, agent_type=agent_type or AGENT_TYPE), problem


def agents(domain: Domain, problem: Problem) -> tuple[str, ...]:
    """Return the problem's agents: its objects and constants of the agent type."""
    objects = problem.all_objects(domain)
    return tuple(sorted(o for o, t in objects.items() if domain.is_subtype(t, domain.agent_type)))


def solve(
    domain_text: str,
    problem_text: str,
    planner: str = DEFAULT_PLANNER,
    timeout: float = DEFAULT_TIMEOUT_S,
    agent_type: str | None = None,
) -> ParallelPlan:
    """Plan a PDDL problem and check the plan under the parallel rules; return the plan with
    its agents as `hands`, its cost (when the problem minimises cost) and timings.

    Raises PddlError or InputError for bad input, a PlanningError when the planner fails
    (Unsolvable, PlannerTimeout, ...), ExecutionError if the plan does not check out."""
    start = time.perf_counter()
    if timeout <= 0:
        raise InputError("the timeout must be > 0 seconds")
    domain, problem = load(domain_text, problem_text, agent_type)
    solver = get_planner(planner)
    if planner == "fmap" and not agents(domain, problem):
        raise InputError(
            f"planner 'fmap' needs agents: no object has type {domain.agent_type!r}; "
            "name the agents' type with --agent-type TYPE"
        )
    plan = solver.solve(domain, problem, timeout)
    plan = plan.model_copy(update={"hands": agents(domain, problem)})
    report = execute_problem(domain, problem, plan)
    if not report.success:
        raise ExecutionError(f"planner {planner!r} returned an invalid plan: {report.failure}")
    update: dict = {"total_s": time.perf_counter() - start}
    if plan.stats.cost is None and minimises_cost(domain, problem):
        update["cost"] = plan_cost(domain, problem, plan)
    return plan.model_copy(update={"stats": plan.stats.model_copy(update=update)})


def plan_cost(domain: Domain, problem: Problem, plan: ParallelPlan) -> int:
    """Return the plan's total cost under the problem's action costs."""
    objects = problem.all_objects(domain)
    return sum(
        action_cost(domain, problem, instantiate(domain, objects, domain.actions[a.action], a.args))
        for a in plan.actions
    )


def to_ipc(plan: ParallelPlan, cost: int | None = None) -> str:
    """Write the plan as a sequential IPC plan: its actions step by step, then the cost
    comment that Fast Downward writes (`unit cost` when the problem has no action costs)."""
    lines = [str(a) for a in plan.actions]
    if cost is None:
        lines.append(f"; cost = {len(lines)} (unit cost)")
    else:
        lines.append(f"; cost = {cost} (general cost)")
    return "\n".join(lines) + "\n"


def read_ipc_plan(text: str, domain: Domain, problem: Problem) -> ParallelPlan:
    """Read a sequential IPC plan, one action per step; `;` starts a comment."""
    objects = problem.all_objects(domain)
    steps = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        match = _IPC_LINE.match(line)
        if match is None:
            raise InputError(f"plan line {number}: expected (action arg ...), found {line!r}")
        try:
            name, *args = (s.text for s in _symbols(read_sexpr(match.group(1), "plan")))
        except (PddlError, ValueError) as e:
            raise InputError(f"plan line {number}: {e}") from None
        hands = _hands(domain, objects, name, args)
        steps.append((PlanAction(action=name, args=tuple(args), hands=hands),))
    return ParallelPlan(hands=agents(domain, problem), makespan=len(steps), steps=tuple(steps))


def _symbols(expr) -> list:
    if not all(hasattr(s, "text") for s in expr.items):
        raise ValueError("an action's arguments are names, not lists")
    return list(expr.items)


def _hands(domain: Domain, objects: dict[str, str], name: str, args: list[str]) -> tuple[str, ...]:
    """The agents an action occupies; none when it does not fit, which the executor names."""
    schema = domain.actions.get(name)
    if schema is None:
        return ()
    try:
        return instantiate(domain, objects, schema, tuple(args)).hands
    except PddlError:
        return ()


def read_plan_file(path: str | Path, domain: Domain, problem: Problem) -> ParallelPlan:
    """Read a plan/1 JSON file or a sequential IPC plan file, told apart by the first
    character."""
    text = read_text(path, "plan")
    if text.lstrip().startswith("{"):
        from llmmap.formats import read_plan

        return read_plan(path)
    return read_ipc_plan(text, domain, problem)


def check(
    domain_text: str, problem_text: str, plan: ParallelPlan, agent_type: str | None = None
) -> ExecutionReport:
    """Check a plan under the parallel rules from the problem's initial state to its goal.
    Without `agent_type`, the agents are those the plan names as its `hands` (the closest
    type of them all), or of type `hand` when it names none of the problem's objects."""
    domain, problem = load(domain_text, problem_text, agent_type)
    if agent_type is None:
        domain = dataclasses.replace(domain, agent_type=_agent_type_of(domain, problem, plan))
    return execute_problem(domain, problem, plan)


def check_file(
    domain_text: str, problem_text: str, plan_path: str | Path, agent_type: str | None = None
) -> ExecutionReport:
    """Check a plan/1 JSON or IPC plan file, as `check` does."""
    domain, problem = load(domain_text, problem_text, agent_type)
    return check(domain_text, problem_text, read_plan_file(plan_path, domain, problem), agent_type)


def _agent_type_of(domain: Domain, problem: Problem, plan: ParallelPlan) -> str:
    objects = problem.all_objects(domain)
    types = sorted({objects[h] for h in plan.hands if h in objects})
    return domain.widened(either_type(types)) if types else domain.agent_type
