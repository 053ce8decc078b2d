"""Prompt templates and in-context examples, kept as files so they read and diff as text.

Templates use `$name` placeholders (string.Template): the scene descriptions and PDDL put
into them may hold any character, and nothing in them is read as a placeholder again."""

from __future__ import annotations

import json
from functools import cache
from importlib.resources import files
from string import Template

from llmmap.scene.model import Frozen, Scene


class Example(Frozen):
    """A solved task shown to the model: its scene, instruction, goal and a two-hand plan."""

    instruction: str
    scene: Scene
    goal: str
    plan: tuple[tuple[dict[str, str], ...], ...]  # steps of JSON actions, as the model writes them


@cache
def text(name: str) -> str:
    return files(__package__).joinpath(name).read_text()


def fill(template: str, **values: object) -> str:
    """Return the template with every $placeholder filled; a missing one is a bug."""
    return Template(text(template)).substitute({k: str(v) for k, v in values.items()}).strip()


@cache
def examples() -> tuple[Example, ...]:
    return tuple(Example.model_validate(e) for e in json.loads(text("examples.json")))
