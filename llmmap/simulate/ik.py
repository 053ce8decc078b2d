"""Differential IK for all arms in one quadratic program (mink), with joint and speed limits.

The IK runs on a model of the arms alone, at the same bases as in the world: its joint
solution is the position target of the world's arm servos.  One solve covers every hand, so
a joint skill's two hands move as one."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from llmmap.scene.model import Scene
from llmmap.simulate.world import (
    ARM_JOINTS,
    EE_SITE,
    arm_base,
    arms_only_model,
    hand_names,
    outward,
)

# Franka Panda joint speed limits (rad/s), from its datasheet.
JOINT_SPEED = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)
# The left arm's ready pose: elbow up and out, hand pointing down in front of the base,
# well inside the joint limits.  Found by solving the IK from random starts for a hand over
# the middle of the left half of the table and keeping the solution farthest from the limits:
# from it the differential IK reaches 74 of 80 test points over the table (the Panda's
# zero pose, or its usual ready pose in these assets, reach about 51).
HOME_LEFT = np.array([0.398, -0.877, -0.852, -2.759, -0.684, 0.417, -2.592])
# The right arm mirrors it in the x-z plane: the joints about vertical axes change sign.
MIRROR = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
HOME = {"left": HOME_LEFT, "right": HOME_LEFT * MIRROR}


def home(scene: Scene, hand: str) -> np.ndarray:
    """An arm's ready pose: the left arm's, or its mirror for an arm right of the cell's
    middle, so that every elbow leans away from the arms on the other side."""
    return HOME["left"] if outward(scene, hand) > 0 else HOME["right"]
POSITION_COST = 1.0
ORIENTATION_COST = 0.15  # metres matter more than a few degrees of wrist ...
PRECISE_ORIENTATION_COST = 0.5  # ... except where the orientation is the point (pouring)
POSTURE_COST = 1e-2  # keeps the redundant elbow near the ready pose
SOLVER = "daqp"
# The arms keep this far apart (m) in the IK, watched from this distance on; the base links
# (the parts that do not move sideways) are left out.
ARMS_AVOID_EACH_OTHER = True
ARM_GAP = 0.02
BASE_GAP = 0.05  # ... and from a neighbour's base and shoulder
ARM_DETECT = 0.12
BASE_LINKS = ("panda0_link0", "panda0_link1", "panda0_link2")
OFFLINE_TICKS = 200  # iterations of a solve from the ready pose ...
OFFLINE_DT = 0.05  # ... each this long: speed limits allow a big move in 10 s
DAMPING = 1e-3
# The hand points down and closes along the world's y axis: x = -x_world, y = y_world, z = -z.
TOP_DOWN = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])


@dataclass(frozen=True)
class Pose:
    position: np.ndarray
    rotation: np.ndarray  # 3x3

    def se3(self) -> mink.SE3:
        return mink.SE3.from_rotation_and_translation(
            mink.SO3.from_matrix(self.rotation), self.position
        )


class DualArmIK:
    """The IK of all the cell's arms (two on NICOL, hence the name)."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.hands = hand_names(scene)
        self.home = {hand: home(scene, hand) for hand in self.hands}
        self._ready_sites: dict[str, np.ndarray] = {}
        self.model = arms_only_model(scene)
        self.configuration = mink.Configuration(self.model)
        self.frames = {
            hand: mink.FrameTask(
                f"{hand}/{EE_SITE}",
                "site",
                position_cost=POSITION_COST,
                orientation_cost=ORIENTATION_COST,
                lm_damping=0.01,
            )
            for hand in self.hands
        }
        self.posture = mink.PostureTask(self.model, cost=POSTURE_COST)
        speeds = {
            f"{hand}/{joint}": speed
            for hand in self.hands
            for joint, speed in zip(ARM_JOINTS, JOINT_SPEED, strict=True)
        }
        self.limits = [mink.ConfigurationLimit(self.model), mink.VelocityLimit(self.model, speeds)]
        if ARMS_AVOID_EACH_OTHER and len(self.hands) > 1:
            self.limits += self._arms_apart()
        self._joint_ids = {
            hand: np.array([self.model.joint(f"{hand}/{j}").id for j in ARM_JOINTS])
            for hand in self.hands
        }
        self.qpos_index = {
            hand: np.array([self.model.joint(f"{hand}/{j}").qposadr[0] for j in ARM_JOINTS])
            for hand in self.hands
        }
        q = self.model.qpos0.copy()
        for hand in self.hands:
            q[self.qpos_index[hand]] = self.home[hand]
        self.configuration.update(q)
        self.posture.set_target(q)

    def _arms_apart(self) -> list[mink.CollisionAvoidanceLimit]:
        """Neighbouring arms keep ARM_GAP between their bodies, from the elbow on, and
        BASE_GAP between one's moving links and the other's base: the QP slows a joint
        motion that would bring them closer.  (Mounts 0.6 m apart, as on three-arm, put a
        neighbour's shoulder within the reach of a forearm going into the area between
        them: there the right arm's forearm came down on the middle arm's shoulder, which
        the IK did not know of; kept 2 cm off it, the lagging arm still touched it.)"""
        neighbours = list(zip(self.hands, self.hands[1:], strict=False))
        moving = [(self._moving_geoms(a), self._moving_geoms(b)) for a, b in neighbours]
        bases = [(self._moving_geoms(a), self._base_geoms(b)) for a, b in neighbours]
        bases += [(self._base_geoms(a), self._moving_geoms(b)) for a, b in neighbours]
        return [
            mink.CollisionAvoidanceLimit(
                self.model,
                pairs,
                minimum_distance_from_collisions=gap,
                collision_detection_distance=ARM_DETECT,
            )
            for pairs, gap in ((moving, ARM_GAP), (bases, BASE_GAP))
        ]

    def _moving_geoms(self, hand: str) -> list[int]:
        """The arm's colliding geoms from the elbow on, hand included."""
        m = self.model
        return [
            g
            for g in range(m.ngeom)
            if (m.geom_contype[g] or m.geom_conaffinity[g])
            and m.body(m.geom_bodyid[g]).name.startswith(f"{hand}/")
            and m.body(m.geom_bodyid[g]).name.split("/")[1] not in BASE_LINKS
        ]

    def _base_geoms(self, hand: str) -> list[int]:
        """The arm's colliding geoms that do not move sideways: its base and shoulder."""
        return self._geoms_of(hand, BASE_LINKS)

    def arm_q(self, hand: str) -> np.ndarray:
        return self.configuration.q[self.qpos_index[hand]].copy()

    def site_pose(self, hand: str) -> Pose:
        data = self.configuration.data
        sid = self.model.site(f"{hand}/{EE_SITE}").id
        return Pose(data.site_xpos[sid].copy(), data.site_xmat[sid].reshape(3, 3).copy())

    def step(
        self,
        targets: dict[str, Pose],
        dt: float,
        precise: frozenset[str] = frozenset(),
        heading_free: frozenset[str] = frozenset(),
    ) -> None:
        """Move both arms' joint targets one control period toward their hand targets; the
        hands in `precise` keep their orientation closely, those also in `heading_free` only
        their tilt (a round cup's turn about the hand's axis does not matter, and holding it
        too had the IK give up centimetres of position at the wrist's joint limit)."""
        for hand in self.hands:
            self.frames[hand].set_target(targets[hand].se3())
            cost = np.full(3, PRECISE_ORIENTATION_COST if hand in precise else ORIENTATION_COST)
            if hand in heading_free:
                cost[2] = ORIENTATION_COST
            self.frames[hand].set_orientation_cost(cost)
        tasks = [*self.frames.values(), self.posture]
        try:
            velocity = mink.solve_ik(
                self.configuration, tasks, dt, SOLVER, damping=DAMPING, limits=self.limits
            )
        except mink.NoSolutionFound:  # limits that cannot all hold this tick: stay put
            return
        self.configuration.integrate_inplace(velocity, dt)

    def solve_from_ready(
        self, hand: str, target: Pose, tolerance: float, angle_tolerance: float = math.pi
    ) -> np.ndarray | None:
        """The hand's joints for `target`, solved anew from the ready pose, or None.

        The differential IK follows the arm's history and can end in a corner of joint space
        from which a target is out of its reach though not out of the arm's; this finds a
        solution from the ready pose instead, for the arm to swing over to.  Failing that, from
        the ready pose turned about the base towards the target, and from where the arm is."""
        turned = self.home[hand].copy()
        turned[0] += self._azimuth_change(hand, target.position)
        best = None
        for seed in (self.home[hand], turned, self.arm_q(hand)):
            solution = self.solve_from(hand, seed, target)
            if solution is None:
                continue
            q, position_error, angle_error = solution
            if position_error <= tolerance and angle_error <= angle_tolerance:
                return q
            if position_error <= tolerance and (best is None or angle_error < best[1]):
                best = (q, angle_error)
        return None if best is None else best[0]

    def reaches(self, hand: str, target: Pose, tolerance: float, angle_tolerance: float) -> bool:
        """Whether the arm brings its hand to `target` within both tolerances, solved offline
        from the ready pose, turned towards it, or from where the arm is."""
        return self.reach_solution(hand, target, tolerance, angle_tolerance) is not None

    def reach_solution(
        self, hand: str, target: Pose, tolerance: float, angle_tolerance: float
    ) -> np.ndarray | None:
        turned = self.home[hand].copy()
        turned[0] += self._azimuth_change(hand, target.position)
        for seed in (self.home[hand], turned, self.arm_q(hand)):
            solution = self.solve_from(hand, seed, target)
            if solution is not None and solution[1] <= tolerance and solution[2] <= angle_tolerance:
                return solution[0]
        return None

    def clearance(self, hand: str, q: np.ndarray) -> float:
        """The least distance from the arm, at joints `q`, to the other arms where they are
        now, measured between points along their links (elbow to wrist): what keeps them
        apart, roughly."""
        full = self.configuration.q.copy()
        full[self.qpos_index[hand]] = q
        data = mujoco.MjData(self.model)
        data.qpos[:] = full
        mujoco.mj_kinematics(self.model, data)
        points = {h: _link_points(self.model, data, h) for h in self.hands}
        mine = points[hand]
        others = [p for h, p in points.items() if h != hand]
        if not others:
            return math.inf
        theirs = np.vstack(others)
        return float(np.min(np.linalg.norm(mine[:, None, :] - theirs[None, :, :], axis=2)))

    def self_clearance(self, hand: str, q: np.ndarray) -> float:
        """The least distance (m; negative: through it) from the arm's forearm, at joints `q`,
        to its own shoulder: physics keeps them apart, the IK does not."""
        full = self.configuration.q.copy()
        full[self.qpos_index[hand]] = q
        data = mujoco.MjData(self.model)
        data.qpos[:] = full
        mujoco.mj_kinematics(self.model, data)
        return min(
            mujoco.mj_geomDistance(self.model, data, a, b, SELF_DETECT, None)
            for a in self._geoms_of(hand, SHOULDER)
            for b in self._geoms_of(hand, FOREARM)
        )

    def _geoms_of(self, hand: str, links: tuple[str, ...]) -> list[int]:
        m = self.model
        return [
            g
            for g in range(m.ngeom)
            if (m.geom_contype[g] or m.geom_conaffinity[g])
            and m.body(m.geom_bodyid[g]).name in {f"{hand}/{link}" for link in links}
        ]

    def link_points(self, hand: str, q: np.ndarray) -> np.ndarray:
        """Points along the arm's links, elbow to wrist, at joints `q`."""
        full = self.configuration.q.copy()
        full[self.qpos_index[hand]] = q
        data = mujoco.MjData(self.model)
        data.qpos[:] = full
        mujoco.mj_kinematics(self.model, data)
        return _link_points(self.model, data, hand)

    def _azimuth_change(self, hand: str, at: np.ndarray) -> float:
        """How far the arm turns about its base from the ready pose's hand to `at`."""
        base = arm_base(self.scene, hand)
        if hand not in self._ready_sites:
            self._ready_sites[hand] = self._ready_site(hand)
        ready = self._ready_sites[hand]
        a = math.atan2(at[1] - base[1], at[0] - base[0])
        b = math.atan2(ready[1] - base[1], ready[0] - base[0])
        return (a - b + math.pi) % (2 * math.pi) - math.pi

    def _ready_site(self, hand: str) -> np.ndarray:
        q = self.configuration.q.copy()
        q[self.qpos_index[hand]] = self.home[hand]
        return (
            mink.Configuration(self.model, q)
            .get_transform_frame_to_world(f"{hand}/{EE_SITE}", "site")
            .translation()
        )

    def solve_from(
        self, hand: str, seed: np.ndarray, target: Pose
    ) -> tuple[np.ndarray, float, float] | None:
        """The arm's joints solved from `seed` for `target`, with the position (m) and
        orientation (rad) errors left; None if the limits admit no step."""
        q = self.configuration.q.copy()
        low = self.model.jnt_range[:, 0][self._joint_ids[hand]]
        high = self.model.jnt_range[:, 1][self._joint_ids[hand]]
        q[self.qpos_index[hand]] = np.clip(seed, low + 1e-3, high - 1e-3)
        configuration = mink.Configuration(self.model, q)
        frame = mink.FrameTask(
            f"{hand}/{EE_SITE}",
            "site",
            position_cost=POSITION_COST,
            orientation_cost=ORIENTATION_COST,
            lm_damping=0.01,
        )
        frame.set_target(target.se3())
        for _ in range(OFFLINE_TICKS):
            try:
                velocity = mink.solve_ik(
                    configuration,
                    [frame, self.posture],
                    OFFLINE_DT,
                    SOLVER,
                    DAMPING,
                    limits=self.limits,
                )
            except mink.NoSolutionFound:
                return None
            configuration.integrate_inplace(velocity, OFFLINE_DT)
        error = frame.compute_error(configuration)
        return (
            configuration.q[self.qpos_index[hand]].copy(),
            float(np.linalg.norm(error[:3])),
            float(np.linalg.norm(error[3:])),
        )

    def set_arm_q(self, hand: str, q: np.ndarray) -> None:
        full = self.configuration.q.copy()
        full[self.qpos_index[hand]] = q
        self.configuration.update(full)

    def error(self, hand: str, target: Pose, tilt_only: bool = False) -> tuple[float, float]:
        """Position error (m) and orientation error (rad) of the IK solution's hand; with
        `tilt_only`, the angle between the hand's axis and the target's."""
        pose = self.site_pose(hand)
        if tilt_only:
            cosine = float(np.dot(pose.rotation[:, 2], target.rotation[:, 2]))
        else:
            cosine = (np.trace(pose.rotation.T @ target.rotation) - 1) / 2
        angle = np.arccos(np.clip(cosine, -1, 1))
        return float(np.linalg.norm(pose.position - target.position)), float(angle)


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_axisAngle2Quat(quat, np.asarray(axis, dtype=float), angle)
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, quat)
    return mat.reshape(3, 3)


LINKS = tuple(f"panda0_link{i}" for i in range(3, 8))  # elbow .. wrist flange
# The elbow folded to its limit with the hand near the base brings the forearm onto the
# shoulder link; distances are measured up to SELF_DETECT (m), beyond it counted as that.
SHOULDER = ("panda0_link1",)
FOREARM = ("panda0_link5", "panda0_link6")
SELF_DETECT = 0.2


def _link_points(model: mujoco.MjModel, data: mujoco.MjData, hand: str) -> np.ndarray:
    """The origins of an arm's links from the elbow to the wrist and the points between them:
    not the hand, which a joint skill or a pour brings near the other hand on purpose."""
    origins = [data.xpos[model.body(f"{hand}/{link}").id] for link in LINKS]
    between = [(a + b) / 2 for a, b in zip(origins, origins[1:], strict=False)]
    return np.array(origins + between)
