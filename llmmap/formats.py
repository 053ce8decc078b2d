"""Reading and writing the JSON files users hand around: tasks and plans, with clear errors."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import TypeVar

from pydantic import BaseModel, ValidationError

from llmmap.errors import InputError
from llmmap.plan.model import ParallelPlan
from llmmap.scene.model import SceneFile
from llmmap.tasks.model import Task

Model = TypeVar("Model", bound=BaseModel)


def _validation_summary(error: ValidationError, limit: int = 3) -> str:
    parts = []
    for e in error.errors()[:limit]:
        where = ".".join(str(p) for p in e["loc"]) or "top level"
        parts.append(f"{where}: {e['msg']}")
    more = len(error.errors()) - limit
    return "; ".join(parts) + (f" (and {more} more)" if more > 0 else "")


def read_json_model(path: str | Path, model: type[Model], what: str) -> Model:
    """Load a JSON file into a model; every way it can be wrong becomes one InputError line."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise InputError(f"{what} file not found: {path}") from None
    except OSError as e:
        raise InputError(f"cannot read {what} file {path}: {e.strerror}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(
            f"{path}: not valid JSON (line {e.lineno}, column {e.colno}: {e.msg})"
        ) from None
    expected = model.model_fields.get("format")
    if isinstance(data, dict) and expected is not None and data.get("format") != expected.default:
        found = repr(data["format"]) if "format" in data else "no format field"
        raise InputError(
            f"{path}: expected a {what} file with format {expected.default!r}, found {found}"
        )
    try:
        return model.model_validate(data)
    except ValidationError as e:
        raise InputError(f"{path}: not a valid {what}: {_validation_summary(e)}") from None


def write_json_model(path: str | Path, value: BaseModel) -> None:
    """Write atomically, so that an interrupted run never leaves half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(value.model_dump_json(indent=2) + "\n")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def read_task(path: str | Path) -> Task:
    return read_json_model(path, Task, "task")


def read_plan(path: str | Path) -> ParallelPlan:
    return read_json_model(path, ParallelPlan, "plan")


def read_scene(path: str | Path) -> SceneFile:
    return read_json_model(path, SceneFile, "scene")


def read_detections(path: str | Path):
    from llmmap.scene.detections import Detections  # only `llmmap scene` needs it

    return read_json_model(path, Detections, "detections")
