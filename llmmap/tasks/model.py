"""A task: a scene, what a person asks for, and the goal they mean (the ground truth)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from llmmap.scene.model import Frozen, Scene

TASK_FORMAT = "llmmap.task/1"
CUSTOM_FAMILY = "custom"  # a task a user wrote: its goal_pddl is the answer key, no target


class ServeWaterTarget(Frozen):
    kind: Literal["servewater"] = "servewater"
    source_cup: str  # the cup with water, to be poured and stored
    target_cup: str  # the empty cup, to be filled and served (kept held)
    store_point: str
    serve_point: str


class ServeFruitTarget(Frozen):
    kind: Literal["servefruit"] = "servefruit"
    fruits: tuple[str, ...]
    bowl: str
    serve_point: str


class StackBlockTarget(Frozen):
    kind: Literal["stackblock"] = "stackblock"
    piles: tuple[tuple[str, ...], ...]  # each pile bottom first
    tray: str


class Move(Frozen):
    """One thing to bring to a point or an area (exactly one of the two)."""

    object: str
    point: str | None = None
    area: str | None = None


class RearrangeTarget(Frozen):
    kind: Literal["rearrange"] = "rearrange"
    moves: tuple[Move, ...]


class ServeBothTarget(Frozen):
    kind: Literal["serve-both"] = "serve-both"
    source_cup: str  # poured into target_cup
    target_cup: str
    fruits: tuple[str, ...]  # into the bowl
    bowl: str
    served: str  # the target cup, or the bowl (held with both hands)
    serve_point: str


class StackAndServeTarget(Frozen):
    kind: Literal["stack-and-serve"] = "stack-and-serve"
    tower: tuple[str, ...]  # bottom first
    tray: str
    cup: str  # handed to the person
    serve_point: str


Target = Annotated[
    ServeWaterTarget
    | ServeFruitTarget
    | StackBlockTarget
    | RearrangeTarget
    | ServeBothTarget
    | StackAndServeTarget,
    Field(discriminator="kind"),
]


class Task(Frozen):
    format: Literal["llmmap.task/1"] = TASK_FORMAT
    family: str
    seed: int = 0
    variant: str = ""  # which of the family's layouts this is, e.g. "cups left/right, box left"
    scene: Scene
    instruction: str
    goal_pddl: str
    target: Target | None = None  # None only for a custom task

    @model_validator(mode="after")
    def _answer_key(self) -> Task:
        if self.family != CUSTOM_FAMILY:
            missing = [f for f in ("seed", "variant", "target") if f not in self.model_fields_set]
            if missing or self.target is None:
                raise ValueError(
                    f"a task of family {self.family!r} needs its seed, variant and target "
                    f"(missing: {', '.join(missing) or 'target'}); a task of your own has "
                    f"family {CUSTOM_FAMILY!r} and needs only scene, instruction and goal_pddl"
                )
        return self
