"""The LLM as PDDL writer (the paper's section III-B), in two modes.

`problem`: the model writes :objects, :init and :goal, as in the paper.  `goal`: the initial
state comes from perception (`initial_atoms`) and the model writes only the goal: fewer
tokens, fewer ways to be wrong.  Nothing the model writes is executed: it is parsed as PDDL
(or JSON, under a JSON schema) and checked against the domain and the scene."""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Sequence
from dataclasses import replace
from enum import StrEnum

from llmmap.domain import bimanual_domain, domain_text
from llmmap.errors import PddlError
from llmmap.llm import fences, grammar
from llmmap.llm.base import (
    ChatModel,
    ChatRequest,
    Completion,
    Constraint,
    ConstraintKind,
    Message,
    system,
    user,
)
from llmmap.llm.errors import LlmAnswerError
from llmmap.pddl.check import problem_errors
from llmmap.pddl.model import Atom, Domain, Problem
from llmmap.pddl.parser import parse_goal, parse_problem
from llmmap.problem import prompts
from llmmap.problem.initial_state import complete_hands, initial_atoms, scene_objects
from llmmap.problem.repair import DEFAULT_MAX_REPAIRS, Rejected, Stage, converse
from llmmap.scene.model import Scene
from llmmap.scene.recognizer import SceneLayout, recognize

log = logging.getLogger(__name__)
Describe = Callable[[Scene, SceneLayout], str]
MAX_GOAL_ATOMS = 16  # StackBlock-5 needs 8; a bound keeps a small model from looping
INIT_SLACK = 20  # room in the init bound beyond what perception finds
MAX_ERROR_LINES = 20  # of a long error list, the model sees the first lines and a count


class WriterMode(StrEnum):
    PROBLEM = "problem"
    GOAL = "goal"


DEFAULT_MAX_TOKENS = {WriterMode.GOAL: 1024, WriterMode.PROBLEM: 4096}


def default_describe(scene: Scene, layout: SceneLayout) -> str:
    from llmmap.scene.describe import describe_scene

    return describe_scene(scene, layout)


def choose_constraint(kinds: frozenset[ConstraintKind]) -> ConstraintKind | None:
    """A grammar where the backend takes one (PDDL out, exact), else a JSON schema, else none."""
    for kind in (ConstraintKind.GRAMMAR, ConstraintKind.JSON):
        if kind in kinds:
            return kind
    return None


def predicates_text(text: str) -> str:
    """Return the domain's (:predicates ...) section as written, with its comments."""
    return fences.sexpr_at(text, text.index("(:predicates"))


def atom_json(atom: Atom, domain: Domain) -> dict[str, str]:
    params = domain.predicates[atom.predicate].params
    pairs = zip((grammar.param_key(p) for p in params), atom.args, strict=True)
    return {grammar.GOAL_KEY: atom.predicate, **dict(pairs)}


def clip_error(error: str) -> str:
    lines = error.splitlines()
    if len(lines) <= MAX_ERROR_LINES:
        return error
    return "\n".join(lines[:MAX_ERROR_LINES] + [f"  ... and {len(lines) - MAX_ERROR_LINES} more"])


class LlmProblemWriter:
    """A ProblemWriter that asks a chat model; `write` is one call, repaired only for
    answer and PDDL errors. `repair.write_with_repairs` also solves and repairs on those."""

    def __init__(
        self,
        model: ChatModel,
        mode: WriterMode = WriterMode.PROBLEM,
        *,
        domain: Domain | None = None,
        describe: Describe = default_describe,
        max_tokens: int | None = None,
        max_goal_atoms: int = MAX_GOAL_ATOMS,
        max_repairs: int = DEFAULT_MAX_REPAIRS,
    ) -> None:
        self.model = model
        self.mode = WriterMode(mode)
        self.name = f"llm-{self.mode.value}:{model.name}"
        # The model is named in the call records; the problem says only how it was written,
        # so that a replayed run gives the very same problem.
        self.metadata = {"writer": "llm", "mode": self.mode.value}
        self.domain = domain or bimanual_domain()
        self.describe = describe
        self.max_tokens = max_tokens or DEFAULT_MAX_TOKENS[self.mode]
        self.max_goal_atoms = max_goal_atoms
        self.max_repairs = max_repairs
        self.kind = choose_constraint(model.constraints)

    # --- the ProblemWriter protocol ---------------------------------------------------

    def write(self, scene: Scene, instruction: str, problem_name: str) -> Problem:
        problem, _ = converse(
            self.model,
            self.prompt(scene, instruction, problem_name),
            lambda history, n: self.request(history, scene, problem_name, n),
            lambda completion: (self.decode(completion, scene, problem_name), 0.0),
            self.repair_message,
            self.max_repairs,
        )
        return problem

    # --- the parts the repair loop uses -----------------------------------------------

    def prompt(self, scene: Scene, instruction: str, problem_name: str) -> tuple[Message, ...]:
        layout = recognize(scene)
        values = {
            "knowledge": prompts.knowledge(scene),
            "examples": prompts.examples_text(scene, self._examples(scene)),
            "scene": self.describe(scene, layout).strip(),
            "instruction": instruction.strip(),
            "format": self._format(),
        }
        if self.mode == WriterMode.GOAL:
            task = prompts.fill(
                "goal_task.txt", predicates=predicates_text(domain_text()), **values
            )
        else:
            task = prompts.fill(
                "problem_task.txt", domain=domain_text().strip(), name=problem_name, **values
            )
        return (system(prompts.system_text(scene)), user(task))

    def request(
        self, messages: Sequence[Message], scene: Scene, problem_name: str, attempt: int
    ) -> ChatRequest:
        return ChatRequest(
            messages=tuple(messages),
            constraint=self.constraint(scene, problem_name),
            max_tokens=self.max_tokens,
            attempt=attempt,
        )

    def repair_message(self, error: str) -> Message:
        return user(prompts.fill("repair.txt", error=clip_error(error), format=self._format()))

    def constraint(self, scene: Scene, problem_name: str) -> Constraint | None:
        if self.kind is None:
            return None
        objects = {**self.domain.constants, **scene_objects(scene)}
        max_init = len(initial_atoms(scene)) + INIT_SLACK
        if self.kind == ConstraintKind.GRAMMAR:
            spec = (
                grammar.goal_grammar(self.domain, objects, self.max_goal_atoms)
                if self.mode == WriterMode.GOAL
                else grammar.problem_grammar(
                    self.domain, objects, problem_name, max_init, self.max_goal_atoms
                )
            )
        else:
            schema = (
                grammar.goal_schema(self.domain, objects, self.max_goal_atoms)
                if self.mode == WriterMode.GOAL
                else grammar.problem_schema(self.domain, objects, max_init, self.max_goal_atoms)
            )
            spec = grammar.schema_text(schema)
        return Constraint(kind=self.kind, spec=spec)

    def decode(self, completion: Completion, scene: Scene, problem_name: str) -> Problem:
        """Return the problem the answer holds, checked; raise Rejected saying what is wrong."""
        try:
            problem = self._decode(completion, scene, problem_name)
            problem, note = complete_hands(problem, scene.robot_cell)
            if note is not None:
                log.info("%s", note)
            errors = problem_errors(self.domain, problem)
            if errors:
                raise PddlError("the problem does not fit the domain:\n  " + "\n  ".join(errors))
        except LlmAnswerError as e:
            raise Rejected(Stage.ANSWER, e) from e
        except PddlError as e:
            raise Rejected(Stage.PDDL, e) from e
        return problem

    # --- inside -----------------------------------------------------------------------

    def _decode(self, completion: Completion, scene: Scene, problem_name: str) -> Problem:
        text = completion.text
        if completion.finish_reason == "length":
            raise LlmAnswerError(
                f"the answer was cut off at the {self.max_tokens}-token limit; write it shorter"
            )
        if not text.strip():
            raise LlmAnswerError("the answer is empty")
        if self.kind == ConstraintKind.JSON:
            return self._from_json(fences.extract_json(text), scene, problem_name)
        if self.mode == WriterMode.GOAL:
            return self._goal_problem(scene, problem_name, parse_goal(fences.extract_goal(text)))
        problem = parse_problem(fences.extract_problem(text))
        return replace(problem, name=problem_name, metadata=self.metadata)

    def _goal_problem(self, scene: Scene, name: str, goal: tuple[Atom, ...]) -> Problem:
        return Problem(
            name=name,
            domain_name=self.domain.name,
            objects=scene_objects(scene),
            init=initial_atoms(scene),
            goal=goal,
            metadata=self.metadata,
        )

    def _from_json(self, value: object, scene: Scene, name: str) -> Problem:
        goal = grammar.atoms_from_json(grammar.json_items(value, "goal"), self.domain, "goal")
        if self.mode == WriterMode.GOAL:
            return self._goal_problem(scene, name, goal)
        objects: dict[str, str] = {}
        for i, item in enumerate(grammar.json_items(value, "objects")):
            if not isinstance(item, dict) or not {"name", "type"} <= set(item):
                raise LlmAnswerError(f'objects[{i}]: expected {{"name": ..., "type": ...}}')
            if item["name"] in objects:
                raise PddlError(f"problem: object {item['name']!r} is declared twice")
            objects[str(item["name"])] = str(item["type"])
        init = grammar.atoms_from_json(grammar.json_items(value, "init"), self.domain, "init")
        return Problem(name, self.domain.name, objects, frozenset(init), goal, self.metadata)

    def _format(self) -> str:
        encoding = "json" if self.kind == ConstraintKind.JSON else "pddl"
        return prompts.text(f"format_{self.mode.value}_{encoding}.txt").strip()

    def _examples(self, scene: Scene) -> list[str]:
        shown = []
        for number, example in enumerate(prompts.examples(scene), 1):
            layout = recognize(example.scene)
            goal = parse_goal(example.goal)
            problem = self._goal_problem(example.scene, f"example{number}", goal)
            shown.append(
                prompts.fill(
                    "example.txt",
                    number=number,
                    scene=self.describe(example.scene, layout).strip(),
                    instruction=example.instruction,
                    answer=self._answer(problem),
                )
            )
        return shown

    def _answer(self, problem: Problem) -> str:
        """Return how a correct answer for the problem looks in this mode and encoding."""
        if self.kind == ConstraintKind.JSON:
            value: dict[str, object] = {"goal": [atom_json(a, self.domain) for a in problem.goal]}
            if self.mode == WriterMode.PROBLEM:
                value = {
                    "objects": [{"name": n, "type": t} for n, t in problem.objects.items()],
                    "init": [atom_json(a, self.domain) for a in sorted(problem.init)],
                    **value,
                }
            return json.dumps(value)
        if self.mode == WriterMode.GOAL:
            return grammar.goal_text(problem.goal)
        return grammar.problem_text(problem, self.domain)
