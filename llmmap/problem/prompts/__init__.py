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


def knowledge(scene: Scene) -> str:
    """What the model must know of the robot and the domain, with this scene's cell."""
    return fill("knowledge.txt", cell=cell_text(scene))


def cell_text(scene: Scene) -> str:
    """The scene's hands and areas, and which hand reaches which area, in two or three sentences."""
    cell = scene.robot_cell
    hands, areas = cell.hand_names, cell.area_names
    text = (
        f"The robot has {_count(len(hands), 'hand')}, {_and(hands)} (objects of type hand; a "
        f"joint skill names two partners). The table is cut into "
        f"{_count(len(areas), 'area')}, from the "
        f"robot's left to its right: {_and(areas)}."
    )
    reach = "; ".join(f"the {h.name} hand reaches {_and(h.reaches)}" for h in cell.hands)
    text += f" {reach[0].upper()}{reach[1:]}."
    shared = [a for a in areas if len(cell.hands_reaching(a)) > 1]
    if shared:
        meet = _and(shared, "or")
        return text + f" Hands meet only in {meet}, where one hands a thing to another."
    return text + " No area is reached by two hands, so nothing can be handed over."


_NUMBERS = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")


def _count(n: int, noun: str) -> str:
    word = _NUMBERS[n] if n < len(_NUMBERS) else str(n)
    return f"{word} {noun}{'' if n == 1 else 's'}"


def _and(words: tuple[str, ...] | list[str], last: str = "and") -> str:
    words = list(words)
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + f" {last} {words[-1]}"
