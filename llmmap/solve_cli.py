"""`llmmap solve` and `llmmap check`: `add_commands` registers them on the main parser."""

from __future__ import annotations

import argparse
from pathlib import Path


def _agents_table(plan):
    """One row per step; a column per agent that acts, and one for the actions of none."""
    from rich.table import Table

    acting = [h for h in plan.hands if any(h in a.hands for a in plan.actions)]
    free = any(not a.hands for a in plan.actions)
    columns = [*acting, *(["actions" if not acting else "other"] if free else [])]
    table = Table("step", title=f"{plan.makespan} parallel steps")
    for column in columns:
        table.add_column(column, overflow="fold")  # many agents: long names wrap, never cut
    for t, step in enumerate(plan.steps, start=1):
        cells: dict[str, list[str]] = {c: [] for c in columns}
        for action in step:
            for hand in action.hands or (columns[-1],):
                cells[hand].append(str(action))
        table.add_row(str(t), *("\n".join(cells[c]) for c in columns))
    return table


def cmd_solve(args: argparse.Namespace) -> int:
    from rich.console import Console

    from llmmap.formats import write_json_model
    from llmmap.solving import read_text, solve, to_ipc

    domain_text = read_text(args.domain, "domain")
    problem_text = read_text(args.problem, "problem")
    plan = solve(domain_text, problem_text, args.planner, args.timeout, args.agent_type)
    stats = plan.stats
    if args.json:
        write_json_model(args.json, plan)
    if args.ipc:
        Path(args.ipc).parent.mkdir(parents=True, exist_ok=True)
        Path(args.ipc).write_text(to_ipc(plan, stats.cost))
    console = Console()
    console.print(_agents_table(plan))
    proven = "proven minimal" if stats.makespan_optimal else "not proven minimal"
    if not stats.makespan_optimal and stats.makespan_lower_bound:
        proven += f", lower bound {stats.makespan_lower_bound}"
    fewest = " (fewest at this makespan)" if stats.actions_minimal else ""
    line = f"makespan {plan.makespan} ({proven}), {len(plan.actions)} actions{fewest}"
    if stats.cost is not None:
        least = ", least at this makespan" if stats.cost_minimal else ""
        line += f", cost {stats.cost}{least}"
    console.print(line)
    console.print(
        f"planner {stats.planner} {stats.planner_s:.2f} s, total {stats.total_s:.2f} s; "
        "plan checked under the parallel rules"
    )
    for what, path in (("plan", args.json), ("IPC plan", args.ipc)):
        if path:
            console.print(f"wrote {what}: {path}")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    from llmmap.cli import print_report
    from llmmap.solving import check_file, read_text

    domain, problem = read_text(args.domain, "domain"), read_text(args.problem, "problem")
    report = check_file(domain, problem, args.plan, args.agent_type)
    return print_report(report, args.json, "the goal holds", rule=True)


def _agent_type(p: argparse.ArgumentParser, default: str = "hand") -> None:
    p.add_argument(
        "--agent-type",
        metavar="TYPE",
        help=f"objects of this type are agents, one action each per step (default: {default})",
    )


def add_commands(sub) -> None:
    from llmmap.cli import add_planner_arguments

    p = sub.add_parser("solve", help="plan any PDDL domain and problem into parallel steps")
    p.add_argument("domain", metavar="DOMAIN.pddl")
    p.add_argument("problem", metavar="PROBLEM.pddl")
    add_planner_arguments(p)
    p.add_argument("--json", metavar="PATH", help="write the plan as plan/1 JSON")
    p.add_argument("--ipc", metavar="FILE", help="write the plan in the sequential IPC format")
    _agent_type(p)
    p.set_defaults(run=cmd_solve)

    p = sub.add_parser("check", help="check a plan (plan/1 JSON or IPC) under the parallel rules")
    p.add_argument("domain", metavar="DOMAIN.pddl")
    p.add_argument("problem", metavar="PROBLEM.pddl")
    p.add_argument("plan", metavar="PLAN")
    p.add_argument("--json", action="store_true", help="print the execution report as JSON")
    _agent_type(p, "the type of a plan/1 file's hands, else hand")
    p.set_defaults(run=cmd_check)
