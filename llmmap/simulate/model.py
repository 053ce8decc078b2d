"""What a simulated run of a plan reports: per step and in total, as JSON."""

from __future__ import annotations

from typing import Literal

from llmmap.scene.model import Frozen

SIM_REPORT_FORMAT = "llmmap.sim-report/1"


class Failure(Frozen):
    """One thing that went wrong, where and with which hand ("both" or "-" when no hand)."""

    step: int  # 1-based, as `llmmap plan` prints steps; 0 before the first
    hand: str
    kind: Literal["reach", "arm-arm", "dropped", "toppled", "goal", "stuck"]
    message: str

    def __str__(self) -> str:
        return f"step {self.step} {self.hand}: {self.message}"


class StepReport(Frozen):
    step: int  # 1-based
    actions: tuple[str, ...]  # as the plan writes them, e.g. "(grasp left b1 b1_spot left_area)"
    sim_s: float  # simulated seconds the step took
    arm_arm_contacts: int  # control ticks (20 ms) with two arms touching
    arm_object_contacts: int  # ticks with an arm touching an object its action does not name
    reach_failures: int
    # The least y of a hand minus y of its right neighbour in the cell during the step
    # (negative: the hands crossed): what clearance between the hands kept the arms apart.
    hands_gap_y: float = 0.0
    failures: tuple[str, ...] = ()


class SimReport(Frozen):
    format: Literal["llmmap.sim-report/1"] = SIM_REPORT_FORMAT
    family: str
    seed: int
    success: bool  # the true goal holds from the poses, and no contact, reach failure or drop
    goal_reached: bool
    arm_arm_contacts: int  # control ticks (20 ms) in which two arms touched
    arm_object_contacts: int
    reach_failures: int
    dropped: tuple[str, ...] = ()  # objects that fell off the table or toppled
    sim_s: float  # simulated seconds the whole plan took
    wall_s: float
    failures: tuple[str, ...]  # one line each: "step 3 right: ..."
    steps: tuple[StepReport, ...]
    files: dict[str, str] = {}  # what was written: video, gif, keyframes

    @property
    def summary(self) -> str:
        verdict = "success" if self.success else "failed"
        return (
            f"{verdict}: {len(self.steps)} steps in {self.sim_s:.1f} s simulated "
            f"({self.wall_s:.1f} s wall), {self.arm_arm_contacts} arm-arm contact ticks, "
            f"{self.reach_failures} reach failures"
        )
