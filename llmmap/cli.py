"""The `llmmap` command: human-readable by default, JSON for tools, one clear line on errors."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from llmmap.errors import InputError, LlmmapError

EXIT_INTERRUPTED = 130


def _console():
    from rich.console import Console

    return Console()


def _load_task(args: argparse.Namespace):
    from llmmap.formats import read_task
    from llmmap.tasks.registry import generate

    if getattr(args, "task_file", None):
        return read_task(args.task_file)
    if args.task is None:
        raise InputError("name a task with --task FAMILY --seed N, or give --task-file FILE")
    return generate(args.task, args.seed)


def cmd_tasks(args: argparse.Namespace) -> int:
    from llmmap.tasks.registry import FAMILIES

    if args.json:
        print(json.dumps({name: spec.description for name, spec in FAMILIES.items()}, indent=2))
        return 0
    from rich.table import Table

    table = Table("family", "what it asks for")
    for name, spec in FAMILIES.items():
        table.add_row(name, spec.description)
    _console().print(table)
    return 0


def cmd_generate(args: argparse.Namespace) -> int:
    from llmmap.formats import write_json_model
    from llmmap.tasks.registry import generate

    task = generate(args.task, args.seed)
    if args.output:
        write_json_model(args.output, task)
        print(f"wrote {args.output}: {task.family} seed {task.seed} ({task.variant})")
    else:
        print(task.model_dump_json(indent=2))
    return 0


def cmd_plan(args: argparse.Namespace) -> int:
    from llmmap.formats import write_json_model
    from llmmap.llm.arguments import model_options
    from llmmap.pipeline import plan_task, plan_task_directly
    from llmmap.problem.llm_writer import WriterMode

    task = _load_task(args)
    options = model_options(args, record=args.llm_record)
    if args.direct:
        if args.llm == "builtin":
            raise InputError(
                "--direct needs a model: --llm openai:MODEL, local:PATH or replay:FILE"
            )
        run = plan_task_directly(task, args.llm, options, args.parallel)
    else:
        run = plan_task(
            task,
            llm=args.llm,
            planner=args.planner,
            timeout=args.timeout,
            llm_options=options,
            llm_mode=WriterMode(args.llm_mode),
            max_repairs=args.max_repairs,
            parallel=args.parallel,
        )
    if args.json:
        write_json_model(args.json, run.plan)
    if args.pddl_dir and run.problem_pddl is not None:  # LLM-direct writes no problem
        from llmmap.domain import domain_text

        out = Path(args.pddl_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "domain.pddl").write_text(domain_text())
        from llmmap.plan.parallel import ParallelRule

        note = ParallelRule.from_scene(task.scene, args.parallel).pddl_note()
        (out / "problem.pddl").write_text(note + run.problem_pddl)
    from llmmap.render.terminal import print_run

    print_run(_console(), task, run, written={"plan": args.json, "pddl": args.pddl_dir})
    if args.show:
        _print_pictures(_pictures(run.plan, task, args.show))
    return 0 if run.report.success else 1


def _pictures(plan, task, out_dir: str) -> dict[str, Path]:
    try:
        from llmmap.render.pictures import render_plan_pictures
    except ImportError as e:  # matplotlib is a dependency, but an install can lack it
        raise InputError(f"pictures need matplotlib ({e}); pip install matplotlib") from None
    return render_plan_pictures(plan, task, out_dir)


def _print_pictures(written: dict[str, Path]) -> None:
    for name, path in written.items():
        print(f"wrote {name}: {path}")


def cmd_show(args: argparse.Namespace) -> int:
    from llmmap.formats import read_plan, read_task

    _print_pictures(_pictures(read_plan(args.plan_file), read_task(args.task_file), args.output))
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from llmmap.execute.ground_truth import validate
    from llmmap.formats import read_plan, read_task

    task = read_task(args.task_file)
    report = validate(task, read_plan(args.plan_file), args.parallel)
    if args.json:
        print(report.model_dump_json(indent=2))
    elif report.success:
        print(
            f"valid: {report.steps_executed} steps, {report.actions_executed} actions, "
            "true goal reached"
        )
    else:
        print(f"invalid: {report.failure} (rule {report.failure.rule})")
    return 0 if report.success else 1


def _add_llm_arguments(p: argparse.ArgumentParser) -> None:
    from llmmap.llm.arguments import SPEC_HELP, add_model_arguments

    g = add_model_arguments(p)
    g.add_argument("--llm", default="builtin", metavar="SPEC", help=SPEC_HELP)
    g.add_argument("--llm-record", metavar="FILE", help="record every call as JSON Lines")
    g.add_argument(
        "--direct",
        action="store_true",
        help="LLM-direct baseline: the model writes the plan itself, no planner",
    )


def build_parser() -> argparse.ArgumentParser:
    from llmmap import __version__
    from llmmap.plan.parallel import add_parallel_argument
    from llmmap.plan.planners import DEFAULT_TIMEOUT_S, planner_names

    parser = argparse.ArgumentParser(
        prog="llmmap",
        description="Bimanual robot task planning: scene + instruction → verified "
        "two-hand parallel plan.",
    )
    parser.add_argument("--version", action="version", version=f"llmmap {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("tasks", help="list the task families")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(run=cmd_tasks)

    p = sub.add_parser("generate", help="make a seeded random task and write it as JSON")
    p.add_argument("--task", required=True, metavar="FAMILY")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("-o", "--output", metavar="FILE", help="task file to write (default: stdout)")
    p.set_defaults(run=cmd_generate)

    p = sub.add_parser("plan", help="write the problem, plan it and check the plan")
    p.add_argument("--task", metavar="FAMILY", help="generate a task of this family")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--task-file", metavar="FILE", help="plan a task file instead")
    p.add_argument("--planner", default="optimal", choices=planner_names())
    p.add_argument(
        "--timeout",
        type=float,
        default=DEFAULT_TIMEOUT_S,
        metavar="SECONDS",
        help="planner deadline (default %(default)s)",
    )
    p.add_argument("--json", metavar="PATH", help="write the plan as JSON")
    add_parallel_argument(p)
    _add_llm_arguments(p)
    p.add_argument("--pddl-dir", metavar="DIR", help="write domain.pddl and problem.pddl here")
    p.add_argument(
        "--show",
        nargs="?",
        const="pictures",
        metavar="DIR",
        help="draw the Gantt chart, plan graph and scene into DIR (default: pictures)",
    )
    p.set_defaults(run=cmd_plan)

    p = sub.add_parser("show", help="draw a plan: Gantt chart per hand, plan graph, scene")
    p.add_argument("plan_file", metavar="PLAN.json")
    p.add_argument("--task-file", required=True, metavar="TASK.json")
    p.add_argument(
        "-o",
        "--output",
        default="pictures",
        metavar="DIR",
        help="folder for the pictures (default: %(default)s)",
    )
    p.set_defaults(run=cmd_show)

    p = sub.add_parser("validate", help="execute a plan against a task's true scene and goal")
    p.add_argument("task_file", metavar="TASK.json")
    p.add_argument("plan_file", metavar="PLAN.json")
    p.add_argument("--json", action="store_true", help="print the execution report as JSON")
    add_parallel_argument(p)
    p.set_defaults(run=cmd_validate)

    from llmmap.evaluate.cli import add_commands

    add_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except LlmmapError as e:
        print(f"llmmap: error: {e}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print("llmmap: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
