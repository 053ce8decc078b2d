"""Prompt templates and in-context examples, kept as files so they read and diff as text.

Templates use `$name` placeholders (string.Template): the scene descriptions and PDDL put
into them may hold any character, and nothing in them is read as a placeholder again."""

from __future__ import annotations

import json
from functools import cache
from importlib.resources import files
from string import Template
from typing import Any

from pydantic import model_validator

from llmmap.scene.cells import shipped_cell
from llmmap.scene.model import Frozen, Scene


class Example(Frozen):
    """A solved task shown to the model: its scene, instruction, goal and plan.  `cell` names
    the shipped cell the scene is on (its table too); an example on another cell than NICOL is
    shown only for scenes on other cells."""

    cell: str = "nicol"
    instruction: str
    scene: Scene
    goal: str
    plan: tuple[tuple[dict[str, str], ...], ...]  # steps of JSON actions, as the model writes them

    @model_validator(mode="before")
    @classmethod
    def _on_its_cell(cls, data: Any) -> Any:
        if not isinstance(data, dict) or data.get("cell", "nicol") == "nicol":
            return data
        shipped = shipped_cell(data["cell"])
        scene = {"cell": shipped.cell, "table": shipped.table, **data["scene"]}
        return {**data, "scene": scene}


@cache
def text(name: str) -> str:
    return files(__package__).joinpath(name).read_text()


def fill(template: str, **values: object) -> str:
    """Return the template with every $placeholder filled; a missing one is a bug."""
    return Template(text(template)).substitute({k: str(v) for k, v in values.items()}).strip()


@cache
def all_examples() -> tuple[Example, ...]:
    return tuple(Example.model_validate(e) for e in json.loads(text("examples.json")))


def examples(scene: Scene | None = None) -> tuple[Example, ...]:
    """The examples a prompt for this scene shows: NICOL's, and on another cell also those
    on other cells (every example, with no scene)."""
    if scene is not None and _on_nicol_hands(scene):
        return tuple(e for e in all_examples() if e.cell == "nicol")
    return all_examples()


def _on_nicol_hands(scene: Scene) -> bool:
    return scene.robot_cell.hand_names == ("left", "right")


def knowledge(scene: Scene) -> str:
    """What the model must know of the robot and the domain, with this scene's cell."""
    return fill("knowledge.txt", cell=cell_text(scene))


def cell_text(scene: Scene) -> str:
    """The scene's hands (with how a person calls them) and areas, which hand reaches which
    area, and where hands meet, in a few sentences."""
    cell = scene.robot_cell
    hands, areas = cell.hand_names, cell.area_names
    named = [f"{h.name} ({h.label})" if h.label else h.name for h in cell.hands]
    kind = "objects of type hand; a joint skill names two partners"
    kind = f"; they are {kind}" if any(h.label for h in cell.hands) else f" ({kind})"
    text = (
        f"The robot has {_count(len(hands), 'hand')}, {_and(named)}{kind}. The table is cut "
        f"into {_count(len(areas), 'area')}, from the robot's left to its right: {_and(areas)}."
    )
    reach = "; ".join(f"the {h.name} hand reaches {_and(h.reaches)}" for h in cell.hands)
    text += f" {reach[0].upper()}{reach[1:]}."
    shared = [a for a in areas if len(cell.hands_reaching(a)) > 1]
    if not shared:
        return text + " No area is reached by two hands, so nothing can be handed over."
    handing = "where one hands a thing to another"
    if len(hands) == 2:
        return text + f" Hands meet only in {_and(shared, 'or')}, {handing}."
    meet = _and([f"{a} ({_and(cell.hands_reaching(a))})" for a in shared])
    return text + (
        f" Hands meet only in {meet}, {handing}. Two hands that both "
        "reach a thing's area can hold it together: a bulky thing is lifted, and handed to the "
        "person, by such a pair, (lifting OBJ HAND) for each of the two."
    )


def examples_text(scene: Scene, shown: list[str]) -> str:
    """The worked examples; they are on NICOL, which a scene on another robot is told."""
    text = "\n\n".join(shown)
    if _on_nicol_hands(scene):
        return text
    cells = _and(list(dict.fromkeys(e.cell for e in examples(scene))))
    note = (
        f"The examples below are on the robot cells {cells}; each example's scene lists its "
        "areas and which hands reach them. In your task use the hands and areas of your "
        "scene's robot."
    )
    return f"{note}\n\n{text}"


def system_text(scene: Scene) -> str:
    """The system message: what the model does, for this scene's robot."""
    n = len(scene.robot_cell.hands)
    robot = "a two-armed robot" if n == 2 else f"a robot with {_count(n, 'arm')}"
    return fill("system.txt", robot=robot)


_NUMBERS = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")


def _count(n: int, noun: str) -> str:
    word = _NUMBERS[n] if n < len(_NUMBERS) else str(n)
    return f"{word} {noun}{'' if n == 1 else 's'}"


def _and(words: tuple[str, ...] | list[str], last: str = "and") -> str:
    words = list(words)
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + f" {last} {words[-1]}"
