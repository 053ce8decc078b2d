"""The built-in reader reads what the generators say on every cell into their true goal."""

import pytest

from llmmap.pddl.parser import parse_goal
from llmmap.problem.translator import translate_goal
from llmmap.tasks.registry import FAMILIES, generate


@pytest.mark.parametrize("cell", ["three-arm", "dual-nicol"])
@pytest.mark.parametrize("family", [name for name, spec in FAMILIES.items() if spec.any_cell])
def test_the_true_goal_is_read_on_cells_with_more_hands(cell, family):
    for seed in range(20):
        task = generate(family, seed, cell)
        goal = translate_goal(task.scene, task.instruction)
        assert sorted(goal) == sorted(parse_goal(task.goal_pddl)), task.instruction
