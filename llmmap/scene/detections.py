"""From a detector's output to a scene: boxes with labels, the two line columns, the human.

`llmmap.detections/1` is what a camera pipeline hands llmmap: a box in pixels and a label per
thing seen ("red cup", "apple", "tray", "brown box", "person"), the image columns of the two
area lines, and optionally each thing's table position.  The recognizer then reads every
area from the boxes.  Points every NICOL table has (hand origins, handover points) and the
serve point in front of the person are added; so is a store point on a detected box."""

from __future__ import annotations

import re
from typing import Literal

from pydantic import Field

from llmmap.errors import SceneError
from llmmap.scene.camera import Camera
from llmmap.scene.fixed_points import hand_origins, handover_points
from llmmap.scene.model import (
    AreaLines,
    BoundingBox,
    Finite,
    Frozen,
    Human,
    PddlName,
    PointKind,
    Position,
    SceneFile,
    SceneObject,
    ScenePoint,
    Table,
)

DETECTIONS_FORMAT = "llmmap.detections/1"
# The last word of a label that says what a thing is, and the kind it becomes.
OBJECT_WORDS = {
    "cup": "cup",
    "mug": "cup",
    "glass": "cup",
    "bowl": "bowl",
    "block": "block",
    "cube": "block",
    "plate": "plate",
    "bottle": "bottle",
    **{fruit: "fruit" for fruit in ("apple", "banana", "orange", "lemon", "pear", "peach")},
}
HUMAN_WORDS = ("person", "human")
POINT_WORDS = {"tray": PointKind.TRAY, "box": PointKind.STORE}
WATER_WORDS = ("water", "full")
HUMAN_X = 1.25  # a person stands a little beyond the table's far edge
FRONT_OFFSET = 0.15  # the tray and the serve point: this far inside the far edge
SERVE_Z = 1.0  # the serve point is held out above the table


class DetectedLines(Frozen):
    """The two area lines: their image columns (found in the image) and table y (known)."""

    left_u: Finite
    right_u: Finite
    left_y: Finite = 0.2
    right_y: Finite = -0.2

    def area_lines(self) -> AreaLines:
        return AreaLines(**self.model_dump())


class Detection(Frozen):
    label: str = Field(min_length=1)  # "red cup", "apple", "tray", "brown box", "person"
    box: BoundingBox
    score: float | None = Field(default=None, ge=0.0, le=1.0)
    position: Position | None = None  # where it is on the table, when the pipeline knows
    name: PddlName | None = None  # else from the label: red_cup, apple
    has_water: bool | None = None  # else from the label: "cup of water"


class CameraRows(Frozen):
    """How image rows map to distance from the robot, to place things that have only a box."""

    v_near: Finite = 460.0
    x_near: Finite = 0.3
    v_per_m: Finite = Field(default=300.0, gt=0)


class Detections(Frozen):
    format: Literal["llmmap.detections/1"] = DETECTIONS_FORMAT
    lines: DetectedLines
    detections: tuple[Detection, ...]
    min_score: float = Field(default=0.0, ge=0.0, le=1.0)  # weaker detections are dropped
    table: Table = Table()
    camera: CameraRows = CameraRows()
    human: Human | None = None  # else from a detection labelled person
    points: tuple[ScenePoint, ...] = ()  # points known beforehand, as in a scene file


def scene_from_detections(dets: Detections) -> SceneFile:
    """Build the scene; unknown labels and a missing person are errors that say what to add."""
    lines = dets.lines.area_lines()
    camera = Camera(lines=lines, **dets.camera.model_dump())
    kept = [d for d in dets.detections if d.score is None or d.score >= dets.min_score]
    humans = [d for d in kept if _kind_word(d.label) in HUMAN_WORDS]
    human = dets.human or _human(humans, camera)
    objects, points, names = [], [], {p.name for p in dets.points}
    for d in kept:
        if d in humans:
            continue
        word = _kind_word(d.label)
        if word in POINT_WORDS:
            points.append(_point(d, word, camera, names))
        else:
            objects.append(_object(d, word, names))
    fixed = [*hand_origins(), *handover_points(releasable=True), _serve_point(human, dets.table)]
    fixed = [p for p in fixed if p.name not in names]
    return SceneFile(
        table=dets.table,
        lines=lines,
        objects=tuple(objects),
        points=(*fixed, *dets.points, *points),
        human=human,
    )


def _words(label: str) -> list[str]:
    return re.findall(r"[^\W\d_]+", label.lower())


def _kind_word(label: str) -> str:
    """The last word of the label that says what the thing is: 'cup' of 'blue cup of water'."""
    for word in reversed(_words(label)):
        if word in OBJECT_WORDS or word in POINT_WORDS or word in HUMAN_WORDS:
            return word
    known = sorted({*OBJECT_WORDS, *POINT_WORDS, *HUMAN_WORDS})
    raise SceneError(
        f"detection label {label!r} names no kind llmmap knows; known: {', '.join(known)}"
    )


def _human(humans: list[Detection], camera: Camera) -> Human:
    if not humans:
        raise SceneError(
            "no person among the detections: add a detection labelled 'person', or "
            '"human": {"position": {...}}'
        )
    if len(humans) > 1:
        raise SceneError(f"{len(humans)} people detected; llmmap serves one person")
    d = humans[0]
    if d.position is not None:
        return Human(position=d.position)
    # Beyond the table: only the column tells where the person stands.
    y = camera.seen_at(d.box).y
    return Human(position=Position(x=HUMAN_X, y=y, z=1.1))


def _unique(base: str, names: set[str]) -> str:
    name, n = base, 1
    while name in names:
        n += 1
        name = f"{base}_{n}"
    names.add(name)
    return name


def _colour(words: list[str], kind_word: str) -> str | None:
    # The word just before the kind, when there is one: "red cup"; "cup of water" has none.
    at = words.index(kind_word)
    return words[at - 1] if at > 0 and words[at - 1] not in WATER_WORDS else None


def _object(d: Detection, word: str, names: set[str]) -> SceneObject:
    words = _words(d.label)
    kind, colour = OBJECT_WORDS[word], _colour(words, word)
    base = word if kind == "fruit" else "_".join(filter(None, (colour, kind)))
    name = d.name or _unique(_ascii_name(base, d.label), names)
    if d.name:
        names.add(d.name)
    water = d.has_water if d.has_water is not None else any(w in words for w in WATER_WORDS)
    return SceneObject(
        name=name,
        kind=kind,
        color=colour,
        label=f"the {d.label.strip()}",
        position=d.position,
        bbox=d.box,
        bulky=kind == "bowl",
        container=kind in ("cup", "bowl"),
        has_water=water,
    )


def _point(d: Detection, word: str, camera: Camera, names: set[str]) -> ScenePoint:
    kind = POINT_WORDS[word]
    base = "tray" if kind == PointKind.TRAY else "store_point"
    label = f"the {d.label}" if kind == PointKind.TRAY else f"the store point on the {d.label}"
    return ScenePoint(
        name=d.name or _unique(base, names),
        kind=kind,
        label=label,
        position=d.position or camera.seen_at(d.box),
        bbox=d.box,
    )


def _serve_point(human: Human, table: Table) -> ScenePoint:
    return ScenePoint(
        name="serve_point",
        kind=PointKind.SERVE,
        label="the serve point in front of the human",
        position=Position(x=table.x_max - FRONT_OFFSET, y=human.position.y, z=SERVE_Z),
        releasable=False,
    )


def _ascii_name(base: str, label: str) -> str:
    if not re.fullmatch(r"[a-z][a-z0-9_]*", base):
        raise SceneError(
            f"detection label {label!r} does not make an ASCII name; give the detection a "
            '"name" such as "blue_cup" (the label may stay as it is)'
        )
    return base
