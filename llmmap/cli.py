"""The `llmmap` command: human-readable by default, JSON for tools, one clear line on errors."""

from __future__ import annotations

import argparse
import gc
import json
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from llmmap.errors import InputError, LlmmapError

EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # 128 + SIGTERM, as llmmap.plan.deadline ends a terminated caller


def _console():
    from rich.console import Console

    return Console()


class _Printer:
    """The run's printer, made ready while the planner's child works (`meanwhile`), or else
    when it is first needed: its imports take about 0.03 s."""

    def __init__(self) -> None:
        self._console = None

    def ready(self) -> None:
        from rich.console import Console

        import llmmap.render.terminal  # noqa: F401 - only imported now; printing comes later

        if self._console is None:
            # No automatic highlighting: on the first print its patterns take 7 ms to compile,
            # to colour the numbers of lines whose markup says what matters.
            self._console = Console(highlight=False)

    def console(self):
        self.ready()
        return self._console


def _load_task(args: argparse.Namespace):
    from llmmap.formats import read_task

    if getattr(args, "task_file", None):
        task = read_task(args.task_file)
        _check_cell(args, task.scene, f"task file {args.task_file}")
        return task
    if args.task is None:
        raise InputError("name a task with --task FAMILY --seed N, or give --task-file FILE")
    return _generate(args)


def _generate(args: argparse.Namespace):
    """The task of --task and --seed, on the cell of --cell (default nicol)."""
    from llmmap.scene.cells import DEFAULT_CELL
    from llmmap.tasks.registry import generate

    return generate(args.task, args.seed, args.cell or DEFAULT_CELL)


def _check_cell(args: argparse.Namespace, scene, what: str) -> None:
    """--cell with an input that carries its own scene: that scene must be on the cell named."""
    if getattr(args, "cell", None) is not None:
        from llmmap.scene.cells import check_cell

        check_cell(scene.robot_cell, args.cell, what)


def cmd_cells(args: argparse.Namespace) -> int:
    from llmmap.scene.cells import cell_text, shipped_cells

    if args.json:
        print(json.dumps([c.model_dump(mode="json") for c in shipped_cells()], indent=2))
        return 0
    print("\n\n".join(cell_text(c) for c in shipped_cells()))
    return 0


def cmd_tasks(args: argparse.Namespace) -> int:
    from llmmap.tasks.registry import FAMILIES

    if args.json:
        print(json.dumps({name: spec.description for name, spec in FAMILIES.items()}, indent=2))
        return 0
    from rich.table import Table

    table = Table("family", "what it asks for", "cells")
    for name, spec in FAMILIES.items():
        table.add_row(name, spec.description, "any" if spec.any_cell else "nicol")
    _console().print(table)
    from llmmap.tasks.stackblock import FAMILY_FORMS

    print(f"also {FAMILY_FORMS}; --cell NAME on generate, plan, bench (see `llmmap cells`)")
    return 0


def cmd_generate(args: argparse.Namespace) -> int:
    task = _generate(args)
    on = f" on {args.cell}" if args.cell else ""
    return _write_or_print(
        args.output, task, f"{task.family} seed {task.seed}{on} ({task.variant})"
    )


def _write_or_print(output: str | None, value, what: str) -> int:
    """Write the file and say what it holds, or print the JSON when no file is named."""
    from llmmap.formats import write_json_model

    if output:
        write_json_model(output, value)
        print(f"wrote {output}: {what}")
    else:
        print(value.model_dump_json(indent=2))
    return 0


def cmd_plan(args: argparse.Namespace) -> int:
    from llmmap.formats import write_json_model
    from llmmap.plan.deadline import meanwhile

    scene = _load_scene(args)
    task = None if scene is not None else _load_task(args)
    printer = _Printer()
    with meanwhile(_resume_collector, printer.ready):
        run, task = _plan_run(args, scene, task)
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

    title = f"scene {args.scene}" if scene is not None else None
    print_run(
        printer.console(),
        task,
        run,
        written={"plan": args.json, "pddl": args.pddl_dir},
        title=title,
    )
    if args.show:
        _print_pictures(_pictures(run.plan, task, args.show))
    if args.simulate:
        size, fps = _size(SIM_SIZE), SIM_FPS
        simulated = _simulate(task, run.plan, args.simulate, None, size, fps)
        return 0 if run.report.success and simulated.success else 1
    return 0 if run.report.success else 1


def _plan_run(args: argparse.Namespace, scene, task):
    """Plan as `llmmap plan` was asked: return the run, and the task it was checked against."""
    from llmmap.llm.arguments import model_options
    from llmmap.pipeline import custom_task, plan_scene, plan_task, plan_task_directly
    from llmmap.problem.goal import read_goal
    from llmmap.problem.llm_writer import WriterMode

    options = model_options(args, record=args.llm_record)
    writing = {
        "llm": args.llm,
        "planner": args.planner,
        "timeout": args.timeout,
        "llm_options": options,
        "llm_mode": WriterMode(args.llm_mode),
        "max_repairs": args.max_repairs,
        "parallel": args.parallel,
    }
    if args.direct:
        if args.llm == "builtin":
            raise InputError(
                "--direct needs a model: --llm openai:MODEL, local:PATH or replay:FILE"
            )
        if scene is not None:
            if args.goal is None:
                raise InputError("--direct with --scene needs --goal: the goal to check it by")
            task = custom_task(scene, _instruction(args), read_goal(scene, args.goal))
        return plan_task_directly(task, args.llm, options, args.parallel), task
    if scene is not None:
        instruction = _instruction(args) if args.goal is None else _instruction(args, "")
        run = plan_scene(scene, instruction, goal=args.goal, **writing)
        return run, custom_task(scene, instruction, _goal_atoms(run.goal_pddl))
    return plan_task(task, **writing), task


SIM_SIZE = "320x240"
SIM_FPS = 25


def _size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise InputError(
            f"--size wants WIDTHxHEIGHT in pixels, e.g. 320x240, not {text!r}"
        ) from None
    if not (16 <= width <= 1280 and 16 <= height <= 960):
        raise InputError(f"--size {text}: width 16-1280 and height 16-960 pixels")
    return width, height


def _simulate(task, plan, out_dir: str | None, report_path: str | None, size, fps: float):
    """Run the plan on the simulated arms with a progress bar; print the verdict."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from llmmap.formats import write_json_model
    from llmmap.simulate import simulator

    if fps <= 0:
        raise InputError(f"--fps must be > 0, got {fps}")
    runner = simulator(render=out_dir is not None)
    runner.check_plan(task, plan)
    render = None
    if out_dir is not None:
        render = runner.RenderOptions(out_dir=out_dir, width=size[0], height=size[1], fps=fps)
    columns = (
        TextColumn("simulating"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("steps"),
        TimeElapsedColumn(),
    )
    from rich.console import Console

    with Progress(*columns, console=Console(stderr=True), transient=True) as bar:
        job = bar.add_task("simulate", total=len(plan.steps))
        report = runner.simulate(
            task, plan, render, progress=lambda done, _n: bar.update(job, completed=done)
        )
    print(f"simulated: {report.summary}")
    for line in report.failures:
        print(f"  {line}")
    for name, path in report.files.items():
        print(f"wrote {name}: {path}")
    if report_path:
        write_json_model(report_path, report)
        print(f"wrote report: {report_path}")
    return report


def cmd_simulate(args: argparse.Namespace) -> int:
    from llmmap.formats import read_plan, read_task

    task = read_task(args.task_file)
    _check_cell(args, task.scene, f"task file {args.task_file}")
    plan = read_plan(args.plan_file)
    out_dir = None if args.no_render else args.output
    report = _simulate(task, plan, out_dir, args.json, _size(args.size), args.fps)
    return 0 if report.success else 1


def _load_scene(args: argparse.Namespace):
    """The scene file of `plan --scene`, or None when a task is planned instead."""
    from llmmap.formats import read_scene

    given = [f for f in ("task", "task_file") if getattr(args, f, None)]
    if args.scene is None:
        if args.instruction is not None or args.instruction_file is not None or args.goal:
            raise InputError("--instruction, --instruction-file and --goal go with --scene FILE")
        return None
    if given:
        raise InputError("give either --scene FILE or a task (--task, --task-file), not both")
    scene = read_scene(args.scene)
    _check_cell(args, scene, f"scene file {args.scene}")
    return scene


def _instruction(args: argparse.Namespace, default: str | None = None) -> str:
    """The instruction from --instruction, or a file, or standard input for `-`."""
    if args.instruction is not None and args.instruction_file is not None:
        raise InputError("give the instruction once: --instruction TEXT or --instruction-file")
    if args.instruction is not None:
        return args.instruction
    if args.instruction_file is None:
        if default is not None:
            return default
        raise InputError(
            'say what to do: --instruction "...", --instruction-file FILE (- for stdin) '
            'or --goal "(and ...)"'
        )
    if args.instruction_file == "-":
        return sys.stdin.read()
    try:
        return Path(args.instruction_file).read_text()
    except FileNotFoundError:
        raise InputError(f"instruction file not found: {args.instruction_file}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"cannot read instruction file {args.instruction_file}: {e}") from None


def _goal_atoms(goal_pddl: str):
    from llmmap.pddl.parser import parse_goal

    return parse_goal(goal_pddl)


def cmd_scene(args: argparse.Namespace) -> int:
    """Write a scene file: from a detector's output, or a generated task's scene."""
    from llmmap.formats import read_detections
    from llmmap.scene.model import SceneFile

    if bool(args.from_detections) == bool(args.task):
        raise InputError("give one of --from-detections DETS.json or --task FAMILY --seed N")
    if args.from_detections and args.cell:
        raise InputError("--cell goes with --task: a detector's scene is on the NICOL cell")
    if args.from_detections:
        from llmmap.scene.detections import scene_from_detections

        scene = scene_from_detections(read_detections(args.from_detections))
        what = f"{len(scene.objects)} objects, {len(scene.points)} points"
    else:
        task = _generate(args)
        scene = SceneFile.of(task.scene)
        what = f"{task.family} seed {task.seed}, instruction: {task.instruction}"
    return _write_or_print(args.output, scene, what)


SCHEMAS = ("scene", "task", "plan", "detections")


def cmd_schema(args: argparse.Namespace) -> int:
    from llmmap.plan.model import ParallelPlan
    from llmmap.scene.detections import Detections
    from llmmap.scene.model import SceneFile
    from llmmap.tasks.model import Task

    model = {"scene": SceneFile, "task": Task, "plan": ParallelPlan, "detections": Detections}
    print(json.dumps(model[args.what].model_json_schema(), indent=2))
    return 0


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
    return print_report(report, args.json, "true goal reached", rule=True)


def print_report(report, as_json: bool, reached: str, rule: bool = False) -> int:
    """Print an execution report, as JSON or one line; return the exit code (1: invalid)."""
    if as_json:
        print(report.model_dump_json(indent=2))
    elif report.success:
        print(f"valid: {report.steps_executed} steps, {report.actions_executed} actions, {reached}")
    else:
        print(f"invalid: {report.failure}" + (f" (rule {report.failure.rule})" if rule else ""))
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


def add_planner_arguments(p: argparse.ArgumentParser) -> None:
    """--planner and --timeout, as `plan` and `solve` take them."""
    from llmmap.plan.planners import DEFAULT_TIMEOUT_S, planner_names

    p.add_argument("--planner", default="optimal", choices=planner_names())
    p.add_argument(
        "--timeout",
        type=float,
        default=DEFAULT_TIMEOUT_S,
        metavar="SECONDS",
        help="planner deadline (default %(default)s)",
    )


CELL_HELP = (
    "the robot cell (see `llmmap cells`; default nicol): generated tasks are laid out on it; "
    "a task or scene file must already be on it"
)


def add_cell_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--cell", metavar="NAME", help=CELL_HELP)


def build_parser(evaluate: bool = True) -> argparse.ArgumentParser:
    """The whole command line; `evaluate=False` leaves out bench and report, whose imports
    (the bench runner, metrics, process pools) cost every other command a tenth of a second."""
    from llmmap import __version__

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

    p = sub.add_parser("cells", help="list the robot cells that ship: hands, reach, areas")
    p.add_argument("--json", action="store_true", help="print JSON (each cell as a scene holds it)")
    p.set_defaults(run=cmd_cells)

    p = sub.add_parser("generate", help="make a seeded random task and write it as JSON")
    p.add_argument("--task", required=True, metavar="FAMILY")
    p.add_argument("--seed", type=int, default=0)
    add_cell_argument(p)
    p.add_argument("-o", "--output", metavar="FILE", help="task file to write (default: stdout)")
    p.set_defaults(run=cmd_generate)

    p = sub.add_parser("scene", help="write a scene file: from detections or a generated task")
    p.add_argument("--from-detections", metavar="DETS.json", help="an llmmap.detections/1 file")
    p.add_argument("--task", metavar="FAMILY", help="the scene of a generated task, no answer")
    p.add_argument("--seed", type=int, default=0)
    add_cell_argument(p)
    p.add_argument("-o", "--output", metavar="FILE", help="scene file to write (default: stdout)")
    p.set_defaults(run=cmd_scene)

    p = sub.add_parser("schema", help="print the JSON Schema of a file format")
    p.add_argument("what", choices=SCHEMAS)
    p.set_defaults(run=cmd_schema)

    p = sub.add_parser("plan", help="write the problem, plan it and check the plan")
    p.add_argument("--task", metavar="FAMILY", help="generate a task of this family")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--task-file", metavar="FILE", help="plan a task file instead")
    p.add_argument("--scene", metavar="FILE", help="plan in a scene file (llmmap.scene/1)")
    add_cell_argument(p)
    p.add_argument("--instruction", metavar="TEXT", help="what to do, with --scene")
    p.add_argument(
        "--instruction-file", metavar="FILE", help="the instruction from a file, - for stdin"
    )
    p.add_argument(
        "--goal", metavar="PDDL", help='the goal as PDDL, "(and ...)", instead of an instruction'
    )
    add_planner_arguments(p)
    p.add_argument("--json", metavar="PATH", help="write the plan as JSON")
    from llmmap.plan.parallel import add_parallel_argument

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
    p.add_argument(
        "--simulate",
        nargs="?",
        const="sim",
        metavar="DIR",
        help="also run the plan on two simulated arms, video into DIR (default: sim); "
        "needs llmmap[sim]",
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

    p = sub.add_parser(
        "simulate",
        help="run a plan on two simulated Franka Panda arms (MuJoCo) and judge it from physics",
        description="Exit 0 when the true goal holds from the objects' poses with no arm-arm "
        "contact, reach failure or dropped object; 1 otherwise; 2 bad input; 6 the simulator "
        "is not installed (pip install 'llmmap[sim]').",
    )
    p.add_argument("task_file", metavar="TASK.json")
    p.add_argument("plan_file", metavar="PLAN.json")
    p.add_argument(
        "-o",
        "--output",
        default="sim",
        metavar="DIR",
        help="folder for plan.mp4, plan.gif and keyframes.png (default: %(default)s)",
    )
    p.add_argument("--json", metavar="REPORT.json", help="write the simulation report as JSON")
    p.add_argument("--no-render", action="store_true", help="physics only: no pictures")
    add_cell_argument(p)
    p.add_argument(
        "--size", default=SIM_SIZE, metavar="WxH", help="frame size (default %(default)s)"
    )
    p.add_argument(
        "--fps",
        type=float,
        default=SIM_FPS,
        metavar="N",
        help="video frames per second of simulated time (default %(default)s)",
    )
    p.set_defaults(run=cmd_simulate)

    if evaluate:
        from llmmap.evaluate.cli import add_commands

        add_commands(sub)
    from llmmap.solve_cli import add_commands as add_solve_commands

    add_solve_commands(sub)
    return parser


PLAIN_COMMANDS = frozenset(
    {
        "cells",
        "tasks",
        "generate",
        "scene",
        "schema",
        "plan",
        "show",
        "validate",
        "simulate",
        "solve",
        "check",
    }
)


def main(argv: Sequence[str] | None = None, own_process: bool = False) -> int:
    """Run the command line; `own_process` when this process runs nothing else after it."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if own_process:
        _pause_collector()
    try:
        parser = build_parser(evaluate=not argv or argv[0] not in PLAIN_COMMANDS)
        args = parser.parse_args(argv)
        if args.run is not cmd_plan:
            _resume_collector()  # `plan` resumes it once its planner has started
        return args.run(args)
    except LlmmapError as e:
        print(f"llmmap: error: {e}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print("llmmap: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except SystemExit as e:
        if e.code == EXIT_TERMINATED:  # SIGTERM while a planner worked: its tree is gone
            print("llmmap: terminated", file=sys.stderr)
        raise
    finally:
        _resume_collector()


# In a process of its own, Python's cyclic collector pauses while the command sets up: the
# imports of most of llmmap and, for `plan`, the problem, until the planner's child starts.
# What that made lives until the process exits, so the collector's passes over it would free
# nothing; it is frozen out of them, and the collector resumes.  The `llmmap plan` process of
# a StackBlock-5 took 0.625 s without, 0.582 s with the pause over building the command line
# (medians of 20 paired runs), and 0.594 s against 0.610 s with it up to the planner's start.
# Not in a process that goes on after the command (a test), whose garbage the freeze keeps.
_collector_paused = False


def _pause_collector() -> None:
    global _collector_paused
    if gc.isenabled():
        gc.disable()
        _collector_paused = True


def _resume_collector() -> None:
    global _collector_paused
    if _collector_paused:
        _collector_paused = False
        gc.freeze()
        gc.enable()


def script() -> None:
    """The `llmmap` command."""
    # pydantic looks for plugins in every installed package when it builds its first model,
    # which the command never uses: about 0.02 s of each run.  A value of the user's own (an
    # empty one turns plugins back on) stands.
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    sys.exit(main(own_process=True))


if __name__ == "__main__":
    script()
