"""`llmmap bench` and `llmmap report`: `add_commands` registers them on the main parser."""

from __future__ import annotations

import argparse

from llmmap.errors import InputError


def _names(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise argparse.ArgumentTypeError("give at least one name, comma-separated")
    return names


def cmd_bench(args: argparse.Namespace) -> int:
    from rich.console import Console

    from llmmap.evaluate.bench import METHODS, Settings, bench, instances
    from llmmap.evaluate.executors import make_executor
    from llmmap.evaluate.report import summary_tables
    from llmmap.evaluate.store import RESULTS, read_records
    from llmmap.llm.arguments import model_options
    from llmmap.llm.registry import is_builtin, parse_spec
    from llmmap.plan.planners import planner_names
    from llmmap.scene.cells import DEFAULT_CELL
    from llmmap.tasks.registry import generate

    models = tuple(dict.fromkeys(args.llm or ["builtin"]))
    for spec in models:
        parse_spec(spec)  # an unknown backend fails now, not once per instance
    if args.planner not in planner_names():
        raise InputError(
            f"unknown planner {args.planner!r}; choose one of: {', '.join(planner_names())}"
        )
    if args.timeout <= 0:
        raise InputError("--timeout must be > 0")
    retry = None
    if args.retry_failed is not None:
        if not args.resume:
            raise InputError("--retry-failed continues a store: pass --resume too")
        retry = [kind for kind in args.retry_failed.split(",") if kind]
    llm = model_options(args)
    todo = instances(args.methods, models, args.families, args.runs)
    cell = args.cell or DEFAULT_CELL
    for family in args.families:
        generate(family, 0, cell)  # a family that does not fit the cell fails now, in one line
    err = Console(stderr=True)
    direct = [m for m in args.methods if METHODS[m].direct]
    if direct and any(map(is_builtin, models)):
        err.print(
            f"note: {', '.join(direct)} skipped for --llm builtin: the builtin writer writes "
            "problems, not plans; name a model with --llm openai:MODEL, local:PATH or replay:FILE"
        )
    if not todo:
        raise InputError("nothing to run: every method given needs a model (--llm)")
    settings = Settings(
        planner=args.planner,
        timeout_s=args.timeout,
        max_repairs=args.max_repairs,
        llm_mode=args.llm_mode,
        constrain=args.llm_constrain,
        execute=args.execute,
        parallel=args.parallel,
        cell=cell,
    )
    if args.execute == "sim":
        from llmmap.simulate import simulator

        simulator()  # a missing extra stops the bench now, not once per instance
    executor = make_executor(args.executor, args.jobs, args.ray_address)
    try:
        run = bench(args.out, todo, settings, llm, executor, args.resume, err, retry)
    except KeyboardInterrupt:
        err.print(f"stopped; {args.out} keeps every finished instance: rerun with --resume")
        raise
    Console().print(*summary_tables(read_records(args.out)))
    retried = f" ({run.retried} of them failed before)" if run.retried else ""
    print(
        f"{run.ran} instances run{retried}, {run.skipped} already in the store; "
        f"results: {args.out}/{RESULTS}"
    )
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from llmmap.evaluate.report import write_report

    out = args.output or f"{args.store}/report"
    written = write_report(args.store, out)
    for path in (written.markdown, written.html, written.metrics, *written.figures):
        print(f"wrote {path}")
    return 0


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register `bench` and `report` on the main parser's subcommands."""
    from llmmap.evaluate.bench import METHODS
    from llmmap.evaluate.executors import EXECUTORS
    from llmmap.pipeline import DEFAULT_PLANNER
    from llmmap.plan.planners import DEFAULT_TIMEOUT_S
    from llmmap.tasks.registry import FAMILIES, PAPER_FAMILIES

    p = subparsers.add_parser(
        "bench",
        help="plan many seeded tasks with each method and model; record every verdict",
        description="Plan seeds 0..N-1 of each family with each method and model, execute "
        "every plan against the true scene and goal, and append one record per instance to "
        "DIR/results.jsonl.",
    )
    p.add_argument(
        "--families",
        type=_names,
        default=PAPER_FAMILIES,
        metavar="F,...",
        help=f"task families (default: the paper's, {','.join(PAPER_FAMILIES)}; any of "
        f"{','.join(FAMILIES)})",
    )
    p.add_argument(
        "--runs",
        type=int,
        default=100,
        metavar="N",
        help="seeds 0..N-1 (default 100, as in the paper)",
    )
    p.add_argument(
        "--methods",
        type=_names,
        default=tuple(METHODS),
        metavar="M,...",
        help=f"of {','.join(METHODS)} (default: all)",
    )
    p.add_argument(
        "--llm",
        action="append",
        metavar="SPEC",
        help="a model, repeatable: builtin (default) | openai:MODEL | local:PATH | replay:FILE",
    )
    p.add_argument(
        "--planner",
        default=DEFAULT_PLANNER,
        metavar="NAME",
        help="LLM+MAP's planner, e.g. fmap for the paper's (default %(default)s); LLM+P "
        "always plans sequentially",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=DEFAULT_TIMEOUT_S,
        metavar="SECONDS",
        help="planner deadline per instance (default %(default)s)",
    )
    p.add_argument(
        "-j",
        "--jobs",
        type=int,
        default=1,
        metavar="N",
        help="instances at once: worker processes, or tasks in flight on Ray (default 1)",
    )
    p.add_argument(
        "--execute",
        choices=("symbolic", "sim"),
        default="symbolic",
        help="sim: also run every plan on the simulated arms and record its verdict beside "
        "the executor's (needs llmmap[sim]; default %(default)s)",
    )
    p.add_argument("--executor", choices=EXECUTORS, default="local", help="default local")
    p.add_argument(
        "--ray-address",
        metavar="ADDR",
        help="Ray cluster: HEAD:6379, ray://HEAD:10001 or auto (default: $RAY_ADDRESS, else "
        "a new local Ray)",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="the result store")
    p.add_argument("--resume", action="store_true", help="skip the instances DIR already holds")
    p.add_argument(
        "--retry-failed",
        nargs="?",
        const="",
        metavar="KINDS",
        help="with --resume, run the failed instances again: all of them, or those whose "
        "failure kind starts with one of KINDS (comma-separated, e.g. RepairFailed/llm,crash)",
    )
    from llmmap.cli import add_cell_argument
    from llmmap.llm.arguments import add_model_arguments
    from llmmap.plan.parallel import add_parallel_argument

    add_parallel_argument(p)
    add_cell_argument(p)
    add_model_arguments(p)
    p.set_defaults(run=cmd_bench)

    p = subparsers.add_parser(
        "report",
        help="tables and figures of a bench store: Markdown and a self-contained HTML page",
    )
    p.add_argument("store", metavar="DIR", help="a bench's --out directory")
    p.add_argument(
        "-o", "--output", metavar="REPORT", help="folder for the report (default: DIR/report)"
    )
    p.set_defaults(run=cmd_report)
