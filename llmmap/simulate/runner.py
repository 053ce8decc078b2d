"""Run a plan on the simulated arms (one per hand of the scene's cell), step by step, and
judge it from physics.

Control runs at 50 Hz: each tick solves the IK for all hands' targets on their paths and
sets the arms' position servos; physics runs at 250 Hz in between.  A step ends when every
motion of every hand has ended and the hands have settled on their targets."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from llmmap.errors import InputError
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.problem.initial_state import spot_name
from llmmap.scene.model import Frozen
from llmmap.simulate import judge
from llmmap.simulate.ik import DualArmIK, Pose
from llmmap.simulate.model import Failure, SimReport, StepReport
from llmmap.simulate.skills import (
    JOINT,
    SKILL_ARGS,
    Grip,
    Hands,
    Move,
    Wait,
    WaitFor,
    arguments_fit,
    brought_to,
    idle,
    kept_for_pour,
    objects_of,
    side_grasps,
    skill_for,
    top_down,
)
from llmmap.simulate.world import (
    ARM_JOINTS,
    FINGER_JOINTS,
    TIMESTEP,
    arm_base,
    away_from_neighbours,
    build_world,
)
from llmmap.tasks.model import Task

CONTROL_DT = 0.02  # s: the IK and servo targets are updated at 50 Hz
SUBSTEPS = round(CONTROL_DT / TIMESTEP)  # physics steps per control tick
SETTLE_TOL = 0.006  # m: a hand has arrived when this close to its target ...
SETTLE_MAX_S = 0.8  # ... or after this long waiting for it
# A reach failure: the IK's own solution ends further than this from the target.
REACH_TOL = 0.02  # m: the gripper opens 8 cm around a 5-7 cm object
REACH_ANGLE_TOL = 0.35  # rad: 20 degrees; what matters of a tilt, physics shows
SWING_SPEED = 1.0  # rad/s of the fastest joint when an arm swings to a fresh IK solution
GIVE_WAY_RADIUS = 0.2  # m between a hand leaving and where the other's action works ...
GIVE_WAY_MAX_S = 10.0  # ... which waits for it to be gone, at most this long
STEP_LIMIT_S = 60.0  # simulated seconds after which a step is stuck
SETTLE_AT_START_S = 0.5  # the objects come to rest on the table first
REST_FORWARD = 0.15  # m: a resting hand in front of its base ...
REST_OUTWARD = 0.1  # ... this much further out, away from its neighbour ...
REST_HEIGHT = 0.35  # ... and this high above the table
REST_IK_TICKS = 150
OBJECT_CODE = 100  # geom owners: arm k is k + 1 (k from 0), object k is OBJECT_CODE + k

Tick = Callable[[float], None]  # called after every control tick with the simulated time


def check_plan(task: Task, plan: ParallelPlan) -> None:
    """Reject a plan that does not fit the task: unknown skills, objects or points."""
    judge.check_judgeable(task)
    scene = task.scene
    known = {o.name for o in scene.objects} | {p.name for p in scene.points}
    cell = scene.robot_cell
    known |= {spot_name(o.name) for o in scene.objects} | set(cell.area_names)
    known |= set(cell.hand_names)
    for _, t, action in plan.numbered():
        if action.action not in SKILL_ARGS:
            raise InputError(f"step {t + 1}: {action.action!r} is not a skill of the domain")
        unknown_hands = [h for h in action.hands if h not in cell.hand_names]
        if unknown_hands:
            raise InputError(
                f"step {t + 1}: {action} is for hand {unknown_hands[0]!r}; the scene's cell "
                f"has the hands {', '.join(cell.hand_names)}"
            )
        if not arguments_fit(action):
            raise InputError(f"step {t + 1}: {action} needs {SKILL_ARGS[action.action]} arguments")
        for arg in action.args:
            if arg not in known:
                raise InputError(
                    f"step {t + 1}: {action} names {arg!r}, which {task.family} seed "
                    f"{task.seed} does not have (a plan for another task?)"
                )


@dataclass
class _Motion:
    """A motion of one hand under way."""

    spec: Move | Grip | Wait | WaitFor
    start_s: float
    swing: tuple[np.ndarray, np.ndarray, float, float] | None = None  # from, to, start, s
    swung: bool = False
    settling_since: float | None = None


class Runner:
    def __init__(self, task: Task) -> None:
        self.task = task
        self.world = build_world(task.scene)
        self.hands_order = self.world.hands
        self.ik = DualArmIK(task.scene)
        m = self.world.model
        self.arm_actuators = {
            hand: [m.actuator(f"{hand}/panda0_joint{i}").id for i in range(1, 8)]
            for hand in self.hands_order
        }
        self.finger_actuators = {
            hand: [
                m.actuator(f"{hand}/{n}").id
                for n in ("r_gripper_finger_joint", "l_gripper_finger_joint")
            ]
            for hand in self.hands_order
        }
        self.rest = self._rest_poses()
        self._start_arms()
        self.hands = Hands(
            self.world,
            task.scene,
            dict(self.rest),
            wrist=lambda hand: self.ik.arm_q(hand)[-1],
            reachable=lambda hand, pose: self.ik.reaches(
                hand, pose, REACH_TOL / 2, REACH_ANGLE_TOL / 2
            ),
            self_clearance=self._self_clearance,
            clearance=self._clearance,
            links_near=self._links_at,
        )
        self._solutions: dict[tuple[str, bytes], np.ndarray | None] = {}
        self.side_grasps: frozenset[tuple[int, str]] = frozenset()  # (step, hand), from the plan
        self.kept_for_pour: frozenset[tuple[int, str]] = frozenset()  # (step, hand), the same
        self.brought_to: dict[tuple[int, str], tuple[str, ...]] = {}  # per grasp, the same
        self.owner = self._geom_owners()
        self.time_s = 0.0
        self.done: dict[str, bool] = {}  # per hand: its part of the step under way is done

    def _solution(self, hand: str, pose: Pose) -> np.ndarray | None:
        """The IK's offline solution for the hand at `pose`, solved once per pose."""
        key = (hand, pose.position.tobytes() + pose.rotation.tobytes())
        if key not in self._solutions:
            self._solutions[key] = self.ik.reach_solution(
                hand, pose, REACH_TOL / 2, REACH_ANGLE_TOL / 2
            )
        return self._solutions[key]

    def _clearance(self, hand: str, pose: Pose) -> float | None:
        q = self._solution(hand, pose)
        return None if q is None else self.ik.clearance(hand, q)

    def _self_clearance(self, hand: str, pose: Pose) -> float | None:
        q = self._solution(hand, pose)
        return None if q is None else self.ik.self_clearance(hand, q)

    def _links_at(self, hand: str, pose: Pose) -> np.ndarray:
        q = self._solution(hand, pose)
        return np.zeros((0, 3)) if q is None else self.ik.link_points(hand, q)

    def _rest_poses(self) -> dict[str, Pose]:
        """Each hand rests above its own side, behind the objects, out of the other's way:
        an arm between two others right in front of its base (leaning to one side, the middle
        arm of three-arm rested 7 cm from where its left neighbour took a block)."""
        rest = {}
        for hand in self.hands_order:
            base = arm_base(self.task.scene, hand)
            side = away_from_neighbours(self.task.scene, hand)
            position = base + np.array([REST_FORWARD, REST_OUTWARD * side, 0.0])
            position[2] = self.task.scene.table.height + REST_HEIGHT
            rest[hand] = Pose(position, top_down(0.0))
        for _ in range(REST_IK_TICKS):
            self.ik.step(rest, CONTROL_DT)
        return {hand: self.ik.site_pose(hand) for hand in self.hands_order}

    def _start_arms(self) -> None:
        m, d = self.world.model, self.world.data
        for hand in self.hands_order:
            q = self.ik.arm_q(hand)
            for joint, value in zip(ARM_JOINTS, q, strict=True):
                d.qpos[m.joint(f"{hand}/{joint}").qposadr[0]] = value
            for joint in FINGER_JOINTS:
                d.qpos[m.joint(f"{hand}/{joint}").qposadr[0]] = 0.04
        mujoco.mj_forward(m, d)

    def _geom_owners(self) -> np.ndarray:
        """Per geom: k + 1 the k-th hand's arm, OBJECT_CODE + k the k-th object, 0 else."""
        m = self.world.model
        owner = np.zeros(m.ngeom, dtype=int)
        names = [o.name for o in self.task.scene.objects]
        for g in range(m.ngeom):
            body = m.body(m.geom_bodyid[g]).name
            for k, hand in enumerate(self.hands_order):
                if body.startswith(f"{hand}/"):
                    owner[g] = k + 1
            if body in names:
                owner[g] = OBJECT_CODE + names.index(body)
        return owner

    # ---- one control tick ---------------------------------------------------------------

    def _targets(self, motions: dict[str, _Motion | None]) -> dict[str, Pose]:
        targets = {}
        for hand in self.hands_order:
            motion = motions[hand]
            if motion is not None and isinstance(motion.spec, Move):
                targets[hand] = _along(motion, self.time_s)
            else:
                targets[hand] = self.hands.reference[hand]
        return targets

    def _tick(
        self, targets: dict[str, Pose], contacts: dict[str, int], allowed, swings=None, motions=None
    ) -> None:
        precise = frozenset(
            h
            for h, m in (motions or {}).items()
            if m and isinstance(m.spec, Move) and m.spec.upright_matters
        )
        heading_free = frozenset(
            h for h in precise if isinstance(motions[h].spec, Move) and motions[h].spec.heading_free
        )
        self.ik.step(targets, CONTROL_DT, precise, heading_free)
        for hand, motion in (swings or {}).items():
            q_from, q_to, start, duration = motion.swing
            s = min((self.time_s + CONTROL_DT - start) / duration, 1.0)
            self.ik.set_arm_q(hand, q_from + (3 * s * s - 2 * s**3) * (q_to - q_from))
        d = self.world.data
        for hand in self.hands_order:
            d.ctrl[self.arm_actuators[hand]] = self.ik.arm_q(hand)
            d.ctrl[self.finger_actuators[hand]] = self.hands.opening[hand]
        arm_arm = unplanned = False
        for _ in range(SUBSTEPS):
            mujoco.mj_step(self.world.model, d)
            if d.ncon:
                pairs = self.owner[d.contact.geom[: d.ncon]]
                low, high = pairs.min(axis=1), pairs.max(axis=1)
                arm_arm |= bool(np.any((low >= 1) & (high < OBJECT_CODE) & (low != high)))
                unplanned |= _unplanned(pairs, allowed)
        contacts["arm_arm"] += arm_arm
        contacts["arm_object"] += unplanned
        ys = [self.hands.site(hand).position[1] for hand in self.hands_order]
        if len(ys) > 1:  # each hand's y minus its right neighbour's: negative, they crossed
            gap = min(a - b for a, b in zip(ys, ys[1:], strict=False))
            contacts["gap"] = min(contacts.get("gap", gap), gap)
        self.time_s += CONTROL_DT

    # ---- a step -------------------------------------------------------------------------

    def run_step(
        self, t: int, actions: tuple[PlanAction, ...], on_tick: Tick
    ) -> tuple[StepReport, list[Failure]]:
        skills, allowed = {}, {hand: set() for hand in self.hands_order}
        names = [o.name for o in self.task.scene.objects]
        for action in actions:
            for hand in action.hands if action.action in JOINT else action.hands[:1]:
                skills[hand] = skill_for(
                    self.hands,
                    action,
                    hand,
                    (t, hand) in self.side_grasps,
                    self.brought_to.get((t, hand), ()),
                )
                allowed[hand] |= {OBJECT_CODE + names.index(o) for o in objects_of(action)}
        self._leaving_first(actions, skills)
        # What the step's actions use and where they work, for every idle hand alike.
        in_use = frozenset(o for a in actions for o in objects_of(a))
        places = [
            (arm_base(self.task.scene, a.hands[0]), p) for a in actions for p in self._places_of(a)
        ]
        for hand in self.hands_order:
            if hand not in skills:
                used = in_use
                hold = self.hands.holds[hand]
                if hold is not None and (t, hand) in self.kept_for_pour:
                    used |= {hold.obj}  # held still: the other hand pours into it later
                skills[hand] = idle(self.hands, hand, self.rest[hand], used, places)
                self._give_way(hand, actions, skills)
            hold = self.hands.holds[hand]
            if hold is not None:
                allowed[hand].add(OBJECT_CODE + names.index(hold.obj))
        allowed_codes = {
            k + 1: np.array(sorted(allowed[hand])) for k, hand in enumerate(self.hands_order)
        }
        motions: dict[str, _Motion | None] = {hand: None for hand in self.hands_order}
        done = {hand: False for hand in self.hands_order}
        self.done = done
        contacts = {"arm_arm": 0, "arm_object": 0}
        failures: list[Failure] = []
        start = self.time_s
        while not all(done.values()):
            for hand in self.hands_order:
                while not done[hand] and self._finished(hand, motions[hand], t, failures):
                    try:
                        spec = next(skills[hand])
                    except StopIteration:
                        done[hand], motions[hand] = True, None
                        break
                    motions[hand] = _Motion(spec, self.time_s)
            if all(done.values()):
                break
            swings = {h: m for h, m in motions.items() if m is not None and m.swing}
            self._tick(self._targets(motions), contacts, allowed_codes, swings, motions)
            on_tick(self.time_s)
            if self.time_s - start > STEP_LIMIT_S:
                failures.append(
                    Failure(step=t + 1, hand="both", kind="stuck", message="the step did not end")
                )
                break
        for hand, name, aside in self.hands.missed:
            closed = f"the fingertips closed {aside * 100:.1f} cm outside it"
            message = f"the grasp of {name} missed: {closed}"
            failures.append(Failure(step=t + 1, hand=hand, kind="reach", message=message))
        self.hands.missed.clear()
        if contacts["arm_arm"]:
            hands_at = ", ".join(str(a) for a in actions) or "resting"
            failures.append(
                Failure(
                    step=t + 1,
                    hand="both",
                    kind="arm-arm",
                    message=f"the arms touched for {contacts['arm_arm']} ticks ({hands_at})",
                )
            )
        return StepReport(
            step=t + 1,
            actions=tuple(str(a) for a in actions),
            sim_s=round(self.time_s - start, 3),
            arm_arm_contacts=contacts["arm_arm"],
            arm_object_contacts=contacts["arm_object"],
            reach_failures=sum(f.kind == "reach" for f in failures),
            hands_gap_y=round(float(contacts.get("gap", 0.0)), 4),
            failures=tuple(str(f) for f in failures),
        ), failures

    def _give_way(self, idle_hand: str, actions, skills) -> None:
        """A hand going back to rest (or parking what it holds) from near where another
        hand's action is going to work, or from beyond it on that hand's side of the table,
        clears out first: the other waits for it."""
        here = self.hands.reference[idle_hand].position
        mine = arm_base(self.task.scene, idle_hand)[1]
        for action in actions:
            hand = action.hands[0]
            side = np.sign(mine - arm_base(self.task.scene, hand)[1])
            if any(
                np.linalg.norm(where[:2] - here[:2]) < GIVE_WAY_RADIUS
                or side * (here[1] - where[1]) < GIVE_WAY_RADIUS
                for where in self._places_of(action)
            ):
                skills[hand] = _after(WaitFor(idle_hand, GIVE_WAY_MAX_S), skills[hand])

    def _leaving_first(self, actions, skills) -> None:
        """A hand whose action starts from near where another hand's action works (e.g. it
        leaves the pile it just built for a handover point while the other brings a block to
        the pile beside it, 7.5 cm away) goes first: the other waits until it is
        GIVE_WAY_RADIUS away from there.  Where each starts near the other's work, neither
        waits."""
        acting = {a.hands[0]: a for a in actions if a.action not in JOINT}
        places = {hand: self._places_of(action) for hand, action in acting.items()}

        def near(leaving: str, hand: str) -> bool:
            here = self.hands.reference[leaving].position[:2]
            return any(np.linalg.norm(p[:2] - here) < GIVE_WAY_RADIUS for p in places[hand])

        for hand in acting:
            for leaving in acting:
                if leaving != hand and near(leaving, hand) and not near(hand, leaving):
                    wait = WaitFor(leaving, GIVE_WAY_MAX_S, tuple(places[hand]), GIVE_WAY_RADIUS)
                    skills[hand] = _after(wait, skills[hand])

    def _places_of(self, action: PlanAction) -> list[np.ndarray]:
        """Where an action works: at each object it names (e.g. the block it goes above, not
        only the one it holds) and at each point it names that the scene has, the spots where
        objects stood at the start included (a block brought to another's spot)."""
        places = [self.world.pose(name)[0] for name in objects_of(action)]
        points = {p.name for p in self.task.scene.points}
        points |= {spot_name(o.name) for o in self.task.scene.objects}
        for arg in action.args:
            if arg in points:
                places.append(self.hands.point_surface(arg)[0])
        return places

    def _finished(self, hand: str, motion: _Motion | None, t: int, failures: list[Failure]) -> bool:
        if motion is None:
            return True
        elapsed = self.time_s - motion.start_s
        if isinstance(motion.spec, WaitFor) and (
            self.done.get(motion.spec.hand) or self._clear(motion.spec)
        ):
            return True
        if elapsed < motion.spec.duration:
            return False
        if not isinstance(motion.spec, Move):
            return True
        target = motion.spec.target
        error = float(np.linalg.norm(self.hands.site(hand).position - target.position))
        if motion.settling_since is None:
            motion.settling_since = self.time_s
        if error > SETTLE_TOL and self.time_s - motion.settling_since < SETTLE_MAX_S:
            return False
        position_error, angle_error = self.ik.error(hand, target, motion.spec.heading_free)
        missed = position_error > REACH_TOL or angle_error > REACH_ANGLE_TOL
        if missed and not motion.swung:
            motion.swung = True
            q = self.ik.solve_from_ready(hand, target, REACH_TOL / 3, REACH_ANGLE_TOL)
            if q is not None:  # swing the arm over in joint space, then settle again
                q_now = self.ik.arm_q(hand)
                duration = max(float(np.max(np.abs(q - q_now))) / SWING_SPEED, 0.3)
                motion.swing = (q_now, q, self.time_s, duration)
                motion.start_s, motion.settling_since = self.time_s, None
                spec = motion.spec
                motion.spec = Move(
                    target, target, duration, spec.upright_matters, spec.heading_free
                )
                return False
        if motion.swing is not None and self.time_s - motion.swing[2] < motion.swing[3]:
            return False
        motion.swing = None
        position_error, angle_error = self.ik.error(hand, target, motion.spec.heading_free)
        if position_error > REACH_TOL or angle_error > REACH_ANGLE_TOL:
            failures.append(
                Failure(
                    step=t + 1,
                    hand=hand,
                    kind="reach",
                    message=f"could not reach ({position_error * 100:.1f} cm, "
                    f"{np.degrees(angle_error):.0f}° off its target at "
                    f"{_fmt(target.position)})",
                )
            )
        return True

    def _clear(self, wait: WaitFor) -> bool:
        """Whether the hand waited for is `wait.radius` from each of its places."""
        if not wait.clear_of:
            return False
        there = self.hands.site(wait.hand).position[:2]
        return all(np.linalg.norm(p[:2] - there) >= wait.radius for p in wait.clear_of)

    def settle(self, seconds: float, on_tick: Tick) -> None:
        contacts = {"arm_arm": 0, "arm_object": 0}
        for _ in range(round(seconds / CONTROL_DT)):
            nothing = {k + 1: np.array([], dtype=int) for k in range(len(self.hands_order))}
            self._tick(dict(self.hands.reference), contacts, nothing)
            on_tick(self.time_s)

    def holders(self) -> dict[str, set[str]]:
        """Which hands hold each object: a weld on and the fingers touching it."""
        held: dict[str, set[str]] = {}
        for hand, hold in self.hands.holds.items():
            if hold is not None:
                held.setdefault(hold.obj, set()).add(hand)
        return held


def _after(first, skill):
    yield first
    yield from skill


def _fmt(p: np.ndarray) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in p) + ")"


def _along(motion: _Motion, now: float) -> Pose:
    """The hand's target on a minimum-jerk straight path from its start to its end."""
    spec = motion.spec
    s = min(max((now + CONTROL_DT - motion.start_s) / spec.duration, 0.0), 1.0)
    s = s * s * s * (10 - 15 * s + 6 * s * s)
    start = spec.start
    position = start.position + s * (spec.target.position - start.position)
    return Pose(position, _slerp(start.rotation, spec.target.rotation, s))


def _slerp(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
    qa, qb = np.zeros(4), np.zeros(4)
    mujoco.mju_mat2Quat(qa, a.flatten())
    mujoco.mju_mat2Quat(qb, b.flatten())
    if np.dot(qa, qb) < 0:
        qb = -qb
    angle = np.arccos(np.clip(np.dot(qa, qb), -1, 1))
    if angle < 1e-6:
        q = qb
    else:
        q = (np.sin((1 - s) * angle) * qa + np.sin(s * angle) * qb) / np.sin(angle)
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, q / np.linalg.norm(q))
    return mat.reshape(3, 3)


def _unplanned(pairs: np.ndarray, allowed: dict[int, np.ndarray]) -> bool:
    """Whether an arm touches an object its hand's action does not name."""
    for arm, other in ((pairs[:, 0], pairs[:, 1]), (pairs[:, 1], pairs[:, 0])):
        for code, names in allowed.items():
            touching = other[(arm == code) & (other >= OBJECT_CODE)]
            if touching.size and not np.isin(touching, names).all():
                return True
    return False


class RenderOptions(Frozen):
    out_dir: str
    width: int = 320
    height: int = 240
    fps: float = 25


def simulate(
    task: Task,
    plan: ParallelPlan,
    render: RenderOptions | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SimReport:
    """Run the plan in physics and judge its true goal from the poses at the end.

    With `render`, write plan.mp4, plan.gif and keyframes.png into its folder; `progress` is
    called with (steps done, steps) as the run goes."""
    check_plan(task, plan)
    started = time.perf_counter()
    runner = Runner(task)
    recorder = None
    if render is not None:
        from llmmap.simulate.render import Recorder

        size = (render.width, render.height)
        recorder = Recorder(
            runner.world.model, runner.world.data, size, render.fps, task.scene.table
        )
    tick = recorder.on_tick if recorder else (lambda _s: None)
    try:
        report = _run(runner, task, plan, tick, recorder, progress)
        files = recorder.write(Path(render.out_dir)) if recorder else {}
    finally:
        if recorder:
            recorder.close()
    return report.model_copy(
        update={"wall_s": round(time.perf_counter() - started, 3), "files": files}
    )


def _run(
    runner: Runner, task: Task, plan: ParallelPlan, tick: Tick, recorder, progress
) -> SimReport:
    runner.settle(SETTLE_AT_START_S, tick)
    runner.side_grasps = side_grasps(plan)
    runner.kept_for_pour = kept_for_pour(plan)
    runner.brought_to = brought_to(plan)
    steps, failures = [], []
    dropped: set[str] = set()
    for t, actions in enumerate(plan.steps):
        report, step_failures = runner.run_step(t, actions, tick)
        held = set(runner.holders())
        for name, why in judge.fallen_or_toppled(runner.world, task, held):
            if name not in dropped:
                dropped.add(name)
                kind = "dropped" if "fell" in why else "toppled"
                step_failures.append(Failure(step=t + 1, hand="-", kind=kind, message=why))
        failures += step_failures
        steps.append(report.model_copy(update={"failures": tuple(str(f) for f in step_failures)}))
        if recorder is not None:
            recorder.on_step(t, actions)
        if progress is not None:
            progress(t + 1, len(plan.steps))
    runner.settle(SETTLE_AT_START_S, tick)
    unmet = judge.unmet_goal(runner.world, task, runner.holders())
    last = len(plan.steps)
    failures += [Failure(step=last, hand="-", kind="goal", message=u) for u in unmet]
    arm_arm = sum(s.arm_arm_contacts for s in steps)
    reach = sum(s.reach_failures for s in steps)
    return SimReport(
        family=task.family,
        seed=task.seed,
        success=not unmet and not arm_arm and not reach and not dropped,
        goal_reached=not unmet,
        arm_arm_contacts=arm_arm,
        arm_object_contacts=sum(s.arm_object_contacts for s in steps),
        reach_failures=reach,
        dropped=tuple(sorted(dropped)),
        sim_s=round(runner.time_s, 3),
        wall_s=0.0,
        failures=tuple(str(f) for f in failures),
        steps=tuple(steps),
    )
