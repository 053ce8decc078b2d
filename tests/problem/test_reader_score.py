"""The built-in reader reads at least 95 % of the sentences people wrote without its rules.

Issue 10's target, kept as a guard against regressions: a change that breaks sentences of
either fixture (see test_paraphrases.py for how they were written) fails here and names them.
The held-out set must never be used to tune the reader; only this guard may read it."""

import pytest

from llmmap.errors import LlmmapError
from llmmap.pddl.parser import parse_goal
from llmmap.problem.translator import translate_goal
from llmmap.tasks.registry import generate
from tests.problem.test_paraphrases import CELL_ROWS, SETS, cell_scene

TARGET = 0.95


def misread(row: dict) -> str | None:
    """Return why the reader got the sentence wrong, or None when it read the expected goal."""
    scene = cell_scene(row) if "scene" in row else generate(row["task"], row["seed"]).scene
    try:
        got = set(translate_goal(scene, row["sentence"]))
    except LlmmapError as e:
        return f"{row['sentence']!r}: refused: {e}"
    expected = set(parse_goal(row["goal"]))
    if got == expected:
        return None
    return f"{row['sentence']!r}: missing {sorted(map(str, expected - got))}, extra " + str(
        sorted(map(str, got - expected))
    )


@pytest.mark.parametrize("name", [*SETS, "cells"])
def test_the_reader_reads_at_least_95_percent(name):
    rows = {**SETS, "cells": CELL_ROWS}[name]
    misses = [why for row in rows if (why := misread(row))]
    assert 1 - len(misses) / len(rows) >= TARGET, "\n".join(misses)
