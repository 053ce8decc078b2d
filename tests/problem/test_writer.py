import pytest

from llmmap.domain import bimanual_domain
from llmmap.errors import InputError, TranslationError
from llmmap.pddl.check import problem_errors
from llmmap.pddl.parser import parse_goal
from llmmap.problem.initial_state import initial_atoms, scene_objects
from llmmap.problem.writer import WRITERS, BuiltinProblemWriter, get_writer
from llmmap.tasks.registry import FAMILIES, generate


@pytest.mark.parametrize("family", FAMILIES)
def test_the_builtin_writer_builds_the_whole_problem(family):
    task = generate(family, 7)
    problem = BuiltinProblemWriter().write(task.scene, task.instruction, "p7")
    assert (problem.name, problem.domain_name) == ("p7", "bimanual")
    assert dict(problem.objects) == scene_objects(task.scene)
    assert problem.init == initial_atoms(task.scene)
    assert sorted(problem.goal) == sorted(parse_goal(task.goal_pddl))
    assert problem_errors(bimanual_domain(), problem) == []


def test_writers_are_found_by_name():
    assert get_writer("builtin") is WRITERS["builtin"]
    assert WRITERS["builtin"].name == "builtin"
    with pytest.raises(InputError, match="unknown problem writer 'gpt'.*builtin"):
        get_writer("gpt")


def test_an_instruction_it_cannot_read_is_a_translation_error():
    task = generate("stackblock-4", 0)
    with pytest.raises(TranslationError, match="could not place"):
        BuiltinProblemWriter().write(task.scene, "stack the turquoise block on the tray", "p")
