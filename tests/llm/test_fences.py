import pytest

from llmmap.llm.errors import LlmAnswerError
from llmmap.llm.fences import extract_goal, extract_json, extract_problem, strip_reasoning

PROBLEM = "(define (problem p) (:domain bimanual) (:init) (:goal (on a b)))"


def test_a_fenced_problem_is_taken_from_among_prose():
    answer = f"Sure! Here is the problem:\n```pddl\n{PROBLEM}\n```\nIt stacks a on b."
    assert extract_problem(answer) == PROBLEM


def test_an_unfenced_problem_is_found_after_prose():
    assert extract_problem(f"The problem is {PROBLEM} as asked.") == PROBLEM


def test_a_fence_without_closing_still_yields_its_content():
    assert extract_problem(f"```lisp\n{PROBLEM}") == PROBLEM


def test_comments_with_parentheses_do_not_end_the_expression():
    text = "(define (problem p) ; a comment with ( in it\n (:domain bimanual))"
    assert extract_problem("x " + text + " y") == text


def test_a_cut_off_expression_is_returned_to_the_end_for_the_parser():
    assert extract_problem("(define (problem p) (:init (on a") == "(define (problem p) (:init (on a"


def test_reasoning_is_dropped_before_searching():
    answer = "<think>maybe (define (problem wrong))?</think>\n" + PROBLEM
    assert strip_reasoning(answer).strip() == PROBLEM
    assert extract_problem(answer) == PROBLEM


@pytest.mark.parametrize(
    ("answer", "goal"),
    [
        ("(:goal (and (on a b) (on b c)))", " (and (on a b) (on b c))"),
        ("```\n(and (on a b))\n```", "(and (on a b))"),
        ("The goal is (on a b).", "(on a b)"),
        (PROBLEM, " (on a b)"),
    ],
)
def test_the_goal_is_found_in_any_of_its_forms(answer, goal):
    assert extract_goal(answer) == goal


def test_no_pddl_is_a_clear_error_quoting_the_answer():
    with pytest.raises(LlmAnswerError, match="holds no PDDL problem.*'I am sorry"):
        extract_problem("I am sorry, I cannot help with that.")
    with pytest.raises(LlmAnswerError, match="holds no PDDL goal"):
        extract_goal("no parentheses here")


def test_json_is_found_in_a_fence_and_braces_in_strings_are_ignored():
    assert extract_json('Plan:\n```json\n{"a": "}", "b": [1]}\n```') == {"a": "}", "b": [1]}
    assert extract_json('text {"steps": []} more') == {"steps": []}


def test_bad_or_missing_json_is_a_clear_error():
    with pytest.raises(LlmAnswerError, match="not valid JSON"):
        extract_json('{"steps": [')
    with pytest.raises(LlmAnswerError, match="no JSON object"):
        extract_json("no braces")
