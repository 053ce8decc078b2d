"""The bounded repair loop: ask, check, and on a fixable failure send the error back.

A fixable failure is one about what the model wrote: an empty or cut-off answer, PDDL that
does not parse or does not fit the domain, a goal the planner proves unreachable.  Anything
else (the server is down, the planner ran out of time) ends the run at once.  Either way the
run ends in one RepairFailed error that carries every attempt, for the report."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from enum import StrEnum
from typing import TYPE_CHECKING, TypeVar

from llmmap.errors import InputError, LlmmapError, PddlError, PlanningError, Unsolvable
from llmmap.llm.base import CallRecord, ChatModel, ChatRequest, Completion, Message, assistant
from llmmap.llm.errors import LlmError
from llmmap.pddl.model import Problem
from llmmap.plan.model import ParallelPlan
from llmmap.scene.model import Frozen, Scene

if TYPE_CHECKING:
    from llmmap.problem.llm_writer import LlmProblemWriter

DEFAULT_MAX_REPAIRS = 3
T = TypeVar("T")
Solve = Callable[[Problem], ParallelPlan]


class Stage(StrEnum):
    """Where an attempt ended."""

    LLM = "llm"  # the call itself failed: no answer to repair
    ANSWER = "answer"  # empty, cut off, or no PDDL/JSON in it
    PDDL = "pddl"  # does not parse, or does not fit the domain and the scene
    PLAN = "plan"  # the planner rejected the problem
    DONE = "done"


class Attempt(Frozen):
    number: int  # 1 is the first request, 2 the first repair
    stage: Stage
    error: str | None = None
    call: CallRecord | None = None  # None when the call itself failed
    llm_s: float = 0.0
    planner_s: float = 0.0
    note: str | None = None  # what the checker completed in the answer, e.g. the cell's hands


class RepairFailed(LlmError):
    """The run ended without a usable answer; `attempts` says what each attempt did."""

    def __init__(self, message: str, attempts: Sequence[Attempt], exit_code: int = 1) -> None:
        super().__init__(message)
        self.attempts = tuple(attempts)
        self.exit_code = exit_code


class Rejected(Exception):
    """Raised by an accept function: why an answer was refused, and whether to ask again."""

    def __init__(
        self, stage: Stage, error: LlmmapError, planner_s: float = 0.0, fixable: bool = True
    ) -> None:
        super().__init__(str(error))
        self.stage = stage
        self.error = error
        self.planner_s = planner_s
        self.fixable = fixable


def converse(
    model: ChatModel,
    messages: Sequence[Message],
    make_request: Callable[[tuple[Message, ...], int], ChatRequest],
    accept: Callable[[Completion], tuple[T, float]],
    repair_message: Callable[[str], Message],
    max_repairs: int,
) -> tuple[T, tuple[Attempt, ...]]:
    """Ask until `accept` takes an answer, at most 1 + max_repairs times.

    `accept` returns (value, planner seconds) or raises Rejected; each repair request holds
    the whole conversation: every earlier answer, each followed by the error it earned."""
    if max_repairs < 0:
        raise InputError(f"the number of repairs must be 0 or more, got {max_repairs}")
    history = tuple(messages)
    attempts: list[Attempt] = []
    for number in range(1, max_repairs + 2):
        request = make_request(history, number)
        try:
            completion = model.complete(request)
        except LlmError as e:
            attempts.append(Attempt(number=number, stage=Stage.LLM, error=str(e)))
            raise RepairFailed(f"attempt {number}: {e}", attempts, e.exit_code) from e
        call = CallRecord(backend=model.name, request=request, completion=completion)
        try:
            value, planner_s = accept(completion)
        except Rejected as r:
            attempts.append(
                Attempt(
                    number=number,
                    stage=r.stage,
                    error=str(r.error),
                    call=call,
                    llm_s=completion.latency_s,
                    planner_s=r.planner_s,
                )
            )
            if not r.fixable:
                raise RepairFailed(
                    f"attempt {number}: {r.error}", attempts, r.error.exit_code
                ) from r.error
            history += (assistant(completion.text), repair_message(str(r.error)))
            continue
        attempts.append(
            Attempt(
                number=number,
                stage=Stage.DONE,
                call=call,
                llm_s=completion.latency_s,
                planner_s=planner_s,
            )
        )
        return value, tuple(attempts)
    raise RepairFailed(
        f"no usable answer from {model.name} after {len(attempts)} attempts "
        f"({max_repairs} repairs); the last error: {attempts[-1].error}",
        attempts,
    )


class RepairRun(Frozen):
    """A problem that was written, checked and solved, and what it took to get there."""

    problem: Problem
    plan: ParallelPlan
    attempts: tuple[Attempt, ...]

    @property
    def llm_s(self) -> float:
        return sum(a.llm_s for a in self.attempts)

    @property
    def planner_s(self) -> float:
        return sum(a.planner_s for a in self.attempts)

    @property
    def calls(self) -> tuple[CallRecord, ...]:
        return tuple(a.call for a in self.attempts if a.call is not None)


def solve_rejection(error: LlmmapError, planner_s: float) -> Rejected:
    """Unsolvable goes back to the model; a timeout or a crash is the planner's, not its."""
    if isinstance(error, Unsolvable):
        message = (
            f"the planner proved that this goal cannot be reached from the initial state: {error}"
        )
        return Rejected(Stage.PLAN, Unsolvable(message), planner_s)
    if isinstance(error, PddlError):
        return Rejected(Stage.PDDL, error, planner_s)
    return Rejected(Stage.PLAN, error, planner_s, fixable=False)


def write_with_repairs(
    writer: LlmProblemWriter,
    scene: Scene,
    instruction: str,
    problem_name: str,
    solve: Solve,
    max_repairs: int = DEFAULT_MAX_REPAIRS,
) -> RepairRun:
    """Write the problem with the writer's model, check and solve it, repairing on failure.

    `solve` is called with each problem that fits the domain and returns its plan or raises
    a PlanningError; its wall time is the attempt's planner seconds."""

    def accept(completion: Completion) -> tuple[tuple[Problem, ParallelPlan], float]:
        problem = writer.decode(completion, scene, problem_name)  # raises Rejected
        start = time.perf_counter()
        try:
            plan = solve(problem)
        except (PlanningError, PddlError) as e:
            raise solve_rejection(e, time.perf_counter() - start) from e
        return (problem, plan), time.perf_counter() - start

    (problem, plan), attempts = converse(
        writer.model,
        writer.prompt(scene, instruction, problem_name),
        lambda history, number: writer.request(history, scene, problem_name, number),
        accept,
        writer.repair_message,
        max_repairs,
    )
    return RepairRun(problem=problem, plan=plan, attempts=noted(attempts, problem))


def noted(attempts: tuple[Attempt, ...], problem: Problem) -> tuple[Attempt, ...]:
    """The attempts, the last (the one accepted) with what the checker completed in it."""
    note = problem.metadata.get("completed")
    if note is None or not attempts:
        return attempts
    return (*attempts[:-1], attempts[-1].model_copy(update={"note": note}))
