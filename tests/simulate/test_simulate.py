"""The simulator end to end: physics, the judge, pictures, the CLI's errors and report."""

from __future__ import annotations

import importlib.util
import json

import numpy as np
import pytest

from llmmap.cli import main
from llmmap.execute.ground_truth import validate
from llmmap.formats import write_json_model
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.tasks.registry import generate
from tests.simulate.tiny import carry_plan, one_block_task

# Not imported here: MuJoCo picks its GL backend on import, and llmmap.simulate chooses it.
if not all(importlib.util.find_spec(m) for m in ("mujoco", "mink", "gymnasium_robotics")):
    pytest.skip("the simulator extra is not installed", allow_module_level=True)


@pytest.fixture
def files(tmp_path):
    def write(task, plan):
        task_file, plan_file = tmp_path / "task.json", tmp_path / "plan.json"
        write_json_model(task_file, task)
        write_json_model(plan_file, plan)
        return str(task_file), str(plan_file)

    return write


@pytest.mark.slow
def test_a_grasp_move_release_reaches_the_goal_judged_from_poses():
    from llmmap.simulate import simulator

    task, plan = one_block_task(), carry_plan()
    assert validate(task, plan).success  # the symbolic executor agrees it is a plan
    runner = simulator().Runner(task)
    report = simulator()._run(runner, task, plan, lambda _s: None, None, None)
    assert report.success and report.goal_reached, report.failures
    assert report.arm_arm_contacts == 0 and report.reach_failures == 0
    block = runner.world.pose("red_block")[0]
    tray = task.scene.point("tray").position
    assert np.hypot(block[0] - tray.x, block[1] - tray.y) < 0.02  # on the tray, from physics
    assert abs(block[2] - tray.z) < 0.01
    assert [s.step for s in report.steps] == [1, 2, 3]
    assert all(s.sim_s > 0 for s in report.steps)


@pytest.mark.slow
def test_a_block_let_go_past_the_table_edge_fails_with_one_line(files, capsys):
    plan = carry_plan(to="ledge", hand="left", block="green_block")
    task_file, plan_file = files(one_block_task(ledge=True), plan)
    assert main(["simulate", task_file, plan_file, "--no-render"]) == 1
    out = capsys.readouterr().out
    fell = [line for line in out.splitlines() if "fell off the table" in line]
    assert fell and fell[0].strip().startswith("step 3 -: green_block fell off the table")


@pytest.mark.slow
def test_frames_are_not_blank_and_the_camera_sees_the_table(tmp_path):
    from llmmap.simulate import simulator

    runner_module = simulator(render=True)
    task = one_block_task()
    runner = runner_module.Runner(task)
    from llmmap.simulate.render import Recorder

    recorder = Recorder(runner.world.model, runner.world.data, (160, 120), fps=5)
    try:
        frame = recorder.frame()
        assert frame.shape == (120, 160, 3)
        assert frame.std() > 20  # not one flat colour
        assert recorder.visible_share("table_top") > 0.15
        assert recorder.visible_share("red_block") > 0.0
    finally:
        recorder.close()


@pytest.mark.slow
def test_the_report_and_the_pictures_are_written(files, tmp_path):
    task_file, plan_file = files(one_block_task(), carry_plan())
    out, report_file = tmp_path / "sim", tmp_path / "report.json"
    args = ["simulate", task_file, plan_file, "-o", str(out), "--json", str(report_file)]
    assert main([*args, "--size", "160x120", "--fps", "5"]) == 0
    report = json.loads(report_file.read_text())
    for field in ("success", "arm_arm_contacts", "reach_failures", "sim_s", "wall_s", "failures"):
        assert field in report
    assert report["success"] is True and report["failures"] == []
    assert report["sim_s"] > 1.0 and report["wall_s"] > 0
    assert len(report["steps"]) == 3
    for name in ("plan.mp4", "plan.gif", "keyframes.png"):
        assert (out / name).stat().st_size > 1000


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("llmmap: error:")
    return err


def test_a_plan_for_another_task_is_bad_input(files, capsys):
    task_file, plan_file = files(generate("servefruit", 0), carry_plan())
    assert main(["simulate", task_file, plan_file, "--no-render"]) == 2
    assert "red_block" in _one_error_line(capsys)


def test_an_unknown_object_is_bad_input(files, capsys):
    plan = carry_plan()
    bad = PlanAction(
        action="grasp", args=("right", "ghost", "red_block_spot", "right_area"), hands=("right",)
    )
    plan = ParallelPlan(makespan=1, steps=((bad,),))
    task_file, plan_file = files(one_block_task(), plan)
    assert main(["simulate", task_file, plan_file, "--no-render"]) == 2
    assert "'ghost'" in _one_error_line(capsys)


def test_a_missing_file_is_bad_input(files, capsys, tmp_path):
    task_file, _ = files(one_block_task(), carry_plan())
    assert main(["simulate", task_file, str(tmp_path / "none.json"), "--no-render"]) == 2
    assert "not found" in _one_error_line(capsys)


def test_a_bad_size_is_bad_input(files, capsys):
    task_file, plan_file = files(one_block_task(), carry_plan())
    assert main(["simulate", task_file, plan_file, "--size", "big"]) == 2
    assert "--size" in _one_error_line(capsys)


def test_a_missing_simulator_exits_6_with_the_pip_command(files, capsys, monkeypatch):
    task_file, plan_file = files(one_block_task(), carry_plan())
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "mink" else real(name, *a)
    )
    assert main(["simulate", task_file, plan_file, "--no-render"]) == 6
    assert "pip install 'llmmap[sim]'" in _one_error_line(capsys)


def test_a_task_of_your_own_is_refused_in_one_line(files, capsys):
    from llmmap.tasks.model import CUSTOM_FAMILY, Task

    known = one_block_task()
    custom = Task(
        family=CUSTOM_FAMILY,
        scene=known.scene,
        instruction=known.instruction,
        goal_pddl=known.goal_pddl,
    )
    task_file, plan_file = files(custom, carry_plan())
    assert main(["simulate", task_file, plan_file, "--no-render"]) == 2
    assert "custom task" in _one_error_line(capsys)


def test_a_plan_for_a_hand_the_cell_lacks_is_bad_input(files, capsys):
    grasp = PlanAction(
        action="grasp",
        args=("middle", "red_block", "red_block_spot", "right_area"),
        hands=("middle",),
    )  # NICOL has no middle arm
    plan = ParallelPlan(hands=("middle",), makespan=1, steps=((grasp,),))
    task_file, plan_file = files(one_block_task(), plan)
    assert main(["simulate", task_file, plan_file, "--no-render"]) == 2
    err = _one_error_line(capsys)
    assert "'middle'" in err and "left, right" in err
