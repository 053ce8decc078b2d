"""The problem-writing stage: a scene and an instruction in, a PDDL problem out."""

from __future__ import annotations

from typing import Protocol

from llmmap.errors import InputError
from llmmap.pddl.model import Atom, Problem
from llmmap.problem.initial_state import initial_atoms, scene_objects
from llmmap.problem.reader import translate_goal
from llmmap.scene.model import Scene
from llmmap.scene.recognizer import recognize

DOMAIN_NAME = "bimanual"


class ProblemWriter(Protocol):
    name: str

    def write(self, scene: Scene, instruction: str, problem_name: str) -> Problem:
        """Return the problem; raise TranslationError when the instruction is not understood."""
        ...


class BuiltinProblemWriter:
    """Initial state from the recognized scene, goal from the built-in reader."""

    name = "builtin"

    def write(self, scene: Scene, instruction: str, problem_name: str) -> Problem:
        return scene_problem(scene, translate_goal(scene, instruction), problem_name, self.name)


def scene_problem(scene: Scene, goal: tuple[Atom, ...], problem_name: str, writer: str) -> Problem:
    """The problem of a scene as perceived, with the goal given."""
    return Problem(
        name=problem_name,
        domain_name=DOMAIN_NAME,
        objects=scene_objects(scene),
        init=initial_atoms(scene, recognize(scene)),
        goal=goal,
        metadata={"writer": writer},
    )


WRITERS: dict[str, ProblemWriter] = {"builtin": BuiltinProblemWriter()}


def get_writer(name: str) -> ProblemWriter:
    if name not in WRITERS:
        raise InputError(f"unknown problem writer {name!r}; choose one of: {', '.join(WRITERS)}")
    return WRITERS[name]
