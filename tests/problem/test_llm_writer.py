import json

import pytest

from llmmap.domain import bimanual_domain
from llmmap.errors import InputError, PlannerTimeout, Unsolvable
from llmmap.execute.executor import execute
from llmmap.execute.ground_truth import validate
from llmmap.llm.base import Completion, ConstraintKind
from llmmap.llm.errors import LlmUnavailable
from llmmap.llm.mock import MockModel
from llmmap.llm.replay import RecordingModel, ReplayModel, read_records
from llmmap.pddl.check import problem_errors
from llmmap.pddl.model import Atom
from llmmap.pddl.parser import parse_goal
from llmmap.pddl.writer import problem_to_pddl
from llmmap.plan.llm_direct import LlmDirectPlanner
from llmmap.plan.model import ParallelPlan
from llmmap.problem import prompts
from llmmap.problem.initial_state import initial_atoms, scene_objects
from llmmap.problem.llm_writer import LlmProblemWriter, WriterMode
from llmmap.problem.repair import RepairFailed, Stage, write_with_repairs
from llmmap.problem.writer import scene_problem
from llmmap.tasks.registry import generate
from tests.conftest import FIXTURES

TASK = generate("servewater", 0)
NAME = "servewater_seed0"
FENCED_PROBLEM = (FIXTURES / "llm_answer_servewater_seed0.md").read_text()
GARBAGE = "I would pour the water first and then hand over the cup."
EMPTY_PLAN = ParallelPlan(makespan=0, steps=())


def no_planner(problem):
    return EMPTY_PLAN


def run(answers, mode=WriterMode.PROBLEM, solve=no_planner, max_repairs=3, **model_kw):
    model = MockModel(answers, **model_kw)
    writer = LlmProblemWriter(model, mode)
    return model, write_with_repairs(writer, TASK.scene, TASK.instruction, NAME, solve, max_repairs)


def test_a_fenced_correct_problem_passes_the_check(domain):
    _, result = run([FENCED_PROBLEM])
    assert problem_errors(domain, result.problem) == []
    assert result.problem.name == NAME  # the model's own name for it is replaced
    assert [a.stage for a in result.attempts] == [Stage.DONE]
    assert result.problem.init == initial_atoms(TASK.scene)


def test_an_answer_written_when_hands_were_constants_gets_the_cells_hands_and_partners(domain):
    # The recorded answer declares no hands and lists no partners (the old domain's constants).
    assert " - hand" not in FENCED_PROBLEM and "partners" not in FENCED_PROBLEM
    _, result = run([FENCED_PROBLEM])
    problem = result.problem
    assert list(problem.objects)[:2] == ["left", "right"]
    assert {problem.objects["left"], problem.objects["right"]} == {"hand"}
    assert Atom("partners", ("left", "right")) in problem.init
    note = result.attempts[-1].note
    assert note is not None and "hand objects left, right" in note
    assert "(partners left right)" in note
    assert problem.metadata["completed"] == note


def test_an_answer_that_declares_the_hands_is_taken_as_written(domain):
    full = problem_to_pddl(scene_problem(TASK.scene, parse_goal(TASK.goal_pddl), "p", "x"))
    _, result = run([f"```pddl\n{full}```"])
    assert result.attempts[-1].note is None and "completed" not in result.problem.metadata
    assert result.problem.init == initial_atoms(TASK.scene)


def test_goal_mode_takes_objects_and_init_from_perception():
    _, result = run([f"```\n{TASK.goal_pddl}\n```"], mode=WriterMode.GOAL)
    assert result.problem.init == initial_atoms(TASK.scene)
    assert dict(result.problem.objects) == scene_objects(TASK.scene)
    assert [str(a) for a in result.problem.goal][0] == "(has_water yellow_cup)"


def test_garbage_every_time_stops_after_max_repairs_carrying_each_error_back():
    model = MockModel([GARBAGE] * 4)
    writer = LlmProblemWriter(model, WriterMode.PROBLEM)
    with pytest.raises(RepairFailed, match=r"after 4 attempts \(3 repairs\)") as failure:
        write_with_repairs(writer, TASK.scene, TASK.instruction, NAME, no_planner, max_repairs=3)
    attempts = failure.value.attempts
    assert failure.value.exit_code == 1
    assert [a.number for a in attempts] == [1, 2, 3, 4]
    assert all(a.stage == Stage.ANSWER and "holds no PDDL problem" in a.error for a in attempts)
    assert len(model.requests) == 4
    for previous, request in zip(attempts, model.requests[1:], strict=False):
        *_, answer, repair = request.messages
        assert (answer.role, answer.content) == ("assistant", GARBAGE)
        assert repair.role == "user" and previous.error in repair.content
    assert [r.attempt for r in model.requests] == [1, 2, 3, 4]


def test_empty_and_cut_off_answers_are_repaired():
    cut = Completion(text="(define (problem p) (:domain bim", model="m", finish_reason="length")
    model, result = run(["", cut, FENCED_PROBLEM])
    errors = [a.error for a in result.attempts]
    assert "empty" in errors[0] and "cut off at the 4096-token limit" in errors[1]
    assert result.attempts[-1].stage == Stage.DONE


def test_a_check_error_goes_back_word_for_word():
    wrong = TASK.goal_pddl.replace("yellow_cup serve_point", "yellow_cup kitchen")
    model, result = run([wrong, TASK.goal_pddl], mode=WriterMode.GOAL)
    first = result.attempts[0]
    assert first.stage == Stage.PDDL and "unknown object 'kitchen'" in first.error
    assert "unknown object 'kitchen'" in model.requests[1].messages[-1].content


def test_a_parse_error_names_its_line():
    _, result = run(["(define (problem p)\n  (:domain bimanual)\n  (:init (on a", FENCED_PROBLEM])
    assert "line 3" in result.attempts[0].error and result.attempts[0].stage == Stage.PDDL


def test_an_unsolvable_goal_is_repaired_and_planner_time_is_kept_apart():
    calls = []

    def solve(problem):
        calls.append(problem)
        if len(calls) == 1:
            raise Unsolvable("no plan exists")
        return EMPTY_PLAN

    model, result = run([TASK.goal_pddl, TASK.goal_pddl], mode=WriterMode.GOAL, solve=solve)
    assert [a.stage for a in result.attempts] == [Stage.PLAN, Stage.DONE]
    assert "cannot be reached" in model.requests[1].messages[-1].content
    assert result.planner_s >= 0 and result.llm_s == 0  # the mock answers in no time


def test_a_planner_timeout_is_not_the_models_fault():
    def solve(problem):
        raise PlannerTimeout("the planner did not finish within the 1 s limit")

    with pytest.raises(RepairFailed, match="attempt 1: the planner did not finish") as failure:
        run([TASK.goal_pddl] * 4, mode=WriterMode.GOAL, solve=solve)
    assert failure.value.exit_code == PlannerTimeout.exit_code
    assert len(failure.value.attempts) == 1


def test_a_server_failure_ends_the_run_at_once():
    class Down:
        name = "down"
        constraints = frozenset()

        def complete(self, request):
            raise LlmUnavailable("cannot reach http://127.0.0.1:9: connection refused")

    writer = LlmProblemWriter(Down(), WriterMode.GOAL)
    with pytest.raises(RepairFailed, match="attempt 1: cannot reach") as failure:
        write_with_repairs(writer, TASK.scene, TASK.instruction, NAME, no_planner)
    assert [a.stage for a in failure.value.attempts] == [Stage.LLM]


def test_replay_reproduces_a_recorded_run_exactly(tmp_path):
    path = tmp_path / "run.jsonl"
    recorder = RecordingModel(MockModel([GARBAGE, TASK.goal_pddl], name="mock:rec"), path)
    writer = LlmProblemWriter(recorder, WriterMode.GOAL)
    recorded = write_with_repairs(writer, TASK.scene, TASK.instruction, NAME, no_planner)

    replay = LlmProblemWriter(ReplayModel.from_file(path), WriterMode.GOAL)
    replayed = write_with_repairs(replay, TASK.scene, TASK.instruction, NAME, no_planner)
    assert replayed.problem == recorded.problem
    assert [(a.stage, a.error, a.llm_s) for a in replayed.attempts] == [
        (a.stage, a.error, a.llm_s) for a in recorded.attempts
    ]
    assert [c.completion.text for c in replayed.calls] == [GARBAGE, TASK.goal_pddl]


def test_a_grammar_backend_gets_a_grammar_of_this_scene():
    model, _ = run([TASK.goal_pddl], mode=WriterMode.GOAL, constraints=[ConstraintKind.GRAMMAR])
    constraint = model.requests[0].constraint
    assert constraint.kind == ConstraintKind.GRAMMAR
    assert '"blue_cup" | "yellow_cup"' in constraint.spec
    assert "purple_block" not in constraint.spec


def test_a_json_backend_answers_atoms_by_parameter_name():
    answer = {
        "goal": [
            {"predicate": "has_water", "o": "yellow_cup"},
            {"predicate": "object_at_point", "o": "yellow_cup", "p": "serve_point"},
        ]
    }
    model, result = run([json.dumps(answer)], mode=WriterMode.GOAL, constraints=["json"])
    assert model.requests[0].constraint.kind == ConstraintKind.JSON
    assert '"predicate": "on"' in model.requests[0].messages[1].content  # the examples
    assert [str(a) for a in result.problem.goal] == [
        "(has_water yellow_cup)",
        "(object_at_point yellow_cup serve_point)",
    ]


def test_the_problem_writer_protocol_returns_a_checked_problem(domain):
    writer = LlmProblemWriter(MockModel([GARBAGE, FENCED_PROBLEM]), WriterMode.PROBLEM)
    problem = writer.write(TASK.scene, TASK.instruction, NAME)
    assert problem_errors(domain, problem) == []


def test_the_prompt_holds_domain_scene_instruction_and_examples():
    writer = LlmProblemWriter(MockModel(), WriterMode.PROBLEM)
    system, task = writer.prompt(TASK.scene, TASK.instruction, NAME)
    assert system.role == "system"
    assert "(:action co_move_to" in task.content
    assert "blue_cup: blue cup, in left_area" in task.content
    assert TASK.instruction in task.content
    assert "Example 2." in task.content and NAME in task.content
    goal_prompt = LlmProblemWriter(MockModel(), WriterMode.GOAL).prompt(TASK.scene, "x", NAME)
    assert "(:action" not in goal_prompt[1].content  # goal mode shows only the predicates
    assert len(goal_prompt[1].content) < len(task.content) / 2


def test_through_a_loopback_server_the_plan_passes_validate():
    pytest.importorskip("openai")
    from llmmap.domain import bimanual_domain
    from llmmap.llm.openai_backend import OpenAIChat
    from llmmap.plan.planners import get_planner
    from tests.llm.fake_server import chat, error, fake_server

    try:
        planner = get_planner("optimal")
    except InputError:  # not registered yet: take the class itself
        planner = pytest.importorskip("llmmap.plan.optimal").OptimalPlanner()
    with fake_server(error(500), chat(FENCED_PROBLEM)) as server:
        model = OpenAIChat("fake-model", base_url=server.url, backoff_s=0.01)
        writer = LlmProblemWriter(model, WriterMode.PROBLEM)
        result = write_with_repairs(
            writer,
            TASK.scene,
            TASK.instruction,
            NAME,
            lambda problem: planner.solve(bimanual_domain(), problem, 60.0),
        )
    assert validate(TASK, result.plan).success
    assert result.attempts[0].call.completion.prompt_tokens == 11


def test_a_recorded_smollm2_run_replays_offline_and_every_answer_parses():
    # A real recording (tests/llm/test_smollm2.py, LLMMAP_RECORD_FIXTURES=1), replayed
    # loosely so that prompt edits do not break it: the answers still go through the parser.
    records = read_records(FIXTURES / "llm_smollm2_goal.jsonl")
    writer = LlmProblemWriter(ReplayModel(records, strict=False), WriterMode.GOAL)

    def refuse(problem):
        raise Unsolvable("refused")

    with pytest.raises(RepairFailed) as failure:
        write_with_repairs(writer, TASK.scene, TASK.instruction, NAME, refuse, len(records) - 1)
    assert [a.stage for a in failure.value.attempts] == [Stage.PLAN] * len(records)
    assert all(r.completion.model.startswith("SmolLM2-135M") for r in records)
    for earlier, later in zip(records, records[1:], strict=False):
        assert later.request.messages[-2].content == earlier.completion.text


@pytest.mark.parametrize("number", range(len(prompts.examples())))
def test_the_prompt_examples_are_right(number):
    # Wrong examples would teach the model wrong answers: check each goal and plan for real.
    domain = bimanual_domain()
    example = prompts.examples()[number]
    goal = parse_goal(example.goal)
    writer = LlmProblemWriter(MockModel([example.goal]), WriterMode.GOAL)
    assert writer.write(example.scene, example.instruction, "example").goal == goal
    direct = LlmDirectPlanner(MockModel([json.dumps({"steps": example.plan})]))
    plan = direct.plan(example.scene, example.instruction).plan
    objects = {**domain.constants, **scene_objects(example.scene)}
    report = execute(domain, objects, initial_atoms(example.scene), goal, plan)
    assert report.success, report.failure
