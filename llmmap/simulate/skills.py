"""Every skill of the bimanual domain as a motion of one hand (or both, for the joint skills).

A skill is a generator: it yields what its hand should do next (a straight move of the hand
to a pose, a gripper command, a wait), reading the world anew each time it resumes, so a
move aims at where things are now, not where the plan thought they would be.  The runner
advances the generators of both hands together, so the actions of a parallel step run at
the same time.

Positions in a skill are of the "end effector" site between the fingers; an object held by
a hand moves with it, welded at the pose it had when the fingers closed."""

from __future__ import annotations

import math
from collections.abc import Callable, Generator
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from llmmap.errors import InputError
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.problem.initial_state import spot_name
from llmmap.scene.model import PointKind, Scene
from llmmap.simulate.ik import Pose, rotation_about
from llmmap.simulate.world import (
    EE_SITE,
    FLOOR,
    STORE_BOX_SIZE,
    WALL,
    World,
    arm_base,
    cell_middle_y,
    outward,
)

# Heights and clearances (metres).
FINGER_REACH = 0.05  # from the end-effector site down to the fingertips
GRASP_MISS = 0.02  # fingertips this far outside an object when they close: the grasp missed
GRIP_ABOVE_BOTTOM = 0.012  # fingertips this far above an object's bottom when grasping ...
# ... but a cup is held high up its wall: the palm sits 8.3 cm above the fingertips, and
# held at the bottom it would come down on the rim of a 9 cm cup and, tipped, cover its
# mouth; held here it is 3.8 cm over the rim, room for the beads to run out below it.
CUP_GRIP_BELOW_RIM = 0.045
GRASP_TILT_NEAR = 0.22  # m from the arm's base: closer, the hand leans in a grasp ...
GRASP_TILT = math.radians(20)  # ... by this much, or where the arm does not reach that:
GRASP_TILTS_FURTHER = (math.radians(30), math.radians(40))
# A little further out the IK may still point the hand down with the elbow folded to its
# limit, the forearm through the arm's own shoulder (the IK knows nothing of that; physics
# stops the forearm there and the hand comes down tilted and centimetres off).  Within this
# distance of the base a grasp leans too where the forearm would come nearer the shoulder
# than SELF_CLEAR.
GRASP_TILT_CHECKED = 0.3
LEANED = math.radians(10)  # a hand holding something this far from pointing down leans
SELF_CLEAR = 0.01
APPROACH = 0.08  # hand above its grasp pose before going down
TRAVEL_CLEARANCE = 0.03  # a carried object's bottom above anything it passes over
HOVER = 0.025  # a carried object's bottom above the surface it is brought to
RELEASE_GAP = 0.003  # an object's bottom above the surface when the fingers open
LIFT_AFTER = 0.08  # hand up after letting go
PUSH_STANDOFF = 0.025  # fingers' distance from the bowl's wall when a push starts
PUSH_HEIGHT = 0.065  # the site above the table while pushing: fingertips 1.5 cm up
# Behind a bowl near the arm's base the hand cannot point down (the Panda reaches no hand
# pointing down within ~12 cm beside its base): there it pushes the bowl's near wall from
# inside, the fingers' middle starting this far inside the outer wall, 1.9 cm over the
# bowl's floor.
NEAR_BASE = 0.16
WALL_INSIDE_STANDOFF = 0.04
PUSH_INSIDE_HEIGHT = 0.07
FINGER_DEPTH = 0.022  # a finger's size along a push
PARK_Z = 0.2  # a held object's bottom above the table while its hand waits ...
PARK_FORWARD = 0.3  # ... this far in front of its arm's base ...
# ... at this share of the base's y from the cell's middle, on a cell of two arms; with more,
# in front of its base: nearer the middle works a neighbour.
PARK_SIDE = 0.75
# An idle hand's rest or park this near (m, sideways) where another hand's action works is
# moved aside, by the least of these offsets (m, along y) that keeps it that far.
KEEP_CLEAR = 0.25
CLEAR_OFFSETS = (0.1, -0.1, 0.2, -0.2)
SERVED_NEAR = 0.05  # a held object's middle this near a serve point is being served
PARKED_AWAY = 0.1  # a held object this far from the point it is released at was parked
OVER_IT = 0.02  # a held object this near (sideways) where it is let go is above it
NEIGHBOUR_NEAR = 0.15  # an object this near (m, sideways) a goal stands beside it ...
UNDER = 0.025  # ... one this near stands under it
SAME_SURFACE = 0.02  # m between the bottoms of two objects resting on one surface
SLOT_GAP = 0.075  # centre to centre of two objects put at one point (e.g. two piles)
# Speeds (m/s) and times (s).
SPEED_FREE = 0.45
SPEED_CARRY = 0.3
SPEED_FINE = 0.12  # going down to grasp, place or release, and pushing
SPEED_JOINT = 0.15  # two hands carrying one object
MIN_MOVE_S = 0.15
GRIP_S = 0.35  # fingers closing or opening
POUR_TILT = math.radians(105)  # the tipped cup's lip at its lowest, just over the target ...
# ... reached in stages (angle, seconds): quickly until the beads come to the lip, then slowly
# on past it, so that they trickle out instead of being thrown across the target.
POUR_STAGES = (
    (math.radians(50), 1.0),
    (math.radians(80), 1.5),
    (POUR_TILT, 1.5),
    (math.radians(125), 1.0),
)
POUR_ARC_STEP = math.radians(10)
POUR_HOLD_S = 3.0  # tipped, while the beads run out
# Tipping back: tipped back faster, the differential IK let the arm's redundant joints drift
# (the shoulder turned 1.2 rad and the upper arm back as much) into a pose that brought the
# base's shoulder housing round onto a cup beside the base (servewater 3).
POUR_BACK_S = 3.0
POUR_LIP_SHORT = 0.015  # the lip this far short of the target's middle, on the base's side
POUR_ABOVE = 0.02  # the pouring cup's bottom above the target's rim, before tipping
POUR_LIP = 0.012  # the tipped cup's lip above the target's rim
FINGER_OPEN = 0.04  # per finger: 8 cm between them
FINGER_SQUEEZE = 0.006  # closing this far past an object's faces
CO_HOLD_GAP = 0.03  # the site's distance from the wall before a joint grasp presses in ...
CO_HOLD_SQUEEZE = 0.012  # ... by this much
# A cup held from the side: the fingertips this far past its axis, at this share of its
# height, so that the level hand stays below the rim.
SIDE_GRIP_PAST = 0.01
SIDE_GRIP_HEIGHT = 0.45
LINKS_OVER_TABLE = 0.03  # m: the lowest of the arm's link origins above the table top
SIDE_GRIP_TURNS = tuple(math.radians(a) for a in (0, 30, -30, 60, -60, 90, -90))


@dataclass(frozen=True)
class Move:
    """The hand goes in a straight line from `start` to `target` in `duration` seconds."""

    start: Pose
    target: Pose
    duration: float
    upright_matters: bool = False  # keep the orientation close, e.g. a tipped cup's ...
    heading_free: bool = False  # ... but for a round cup upright, its turn about the vertical


@dataclass(frozen=True)
class Grip:
    """Set both fingers' opening (m from the middle) and give them time to get there."""

    opening: float
    duration: float = GRIP_S


@dataclass(frozen=True)
class Wait:
    duration: float


@dataclass(frozen=True)
class WaitFor:
    """Hold still until another hand has done its part of the step (e.g. cleared out of the
    way), or is `radius` (m, sideways) from each of the places `clear_of`, or at most
    `duration` seconds."""

    hand: str
    duration: float
    clear_of: tuple[np.ndarray, ...] = ()
    radius: float = 0.0


Motion = Move | Grip | Wait | WaitFor
Skill = Generator[Motion, None, None]


def top_down(yaw: float) -> np.ndarray:
    """The hand pointing down, its fingers closing along (-sin yaw, cos yaw, 0)."""
    c, s = math.cos(yaw), math.sin(yaw)
    columns = np.array([[-c, -s, 0.0], [-s, c, 0.0], [0.0, 0.0, -1.0]])
    return columns.T


@dataclass
class Hold:
    """A hand's grasp: the object it holds and the object's pose in the hand's frame."""

    obj: str
    offset_pos: np.ndarray
    offset_rot: np.ndarray
    side: bool = False  # held from the side, the hand level, rather than from above


@dataclass
class Hands:
    """What the skills share: the world, the scene, and each hand's grasp and reference pose."""

    world: World
    scene: Scene
    reference: dict[str, Pose]  # where the IK is taking each hand
    holds: dict[str, Hold | None] = field(default_factory=dict)
    opening: dict[str, float] = field(default_factory=dict)
    touching: dict[str, set[str]] = field(default_factory=dict)
    # Grasps whose fingers closed away from the object: (hand, object, metres aside).
    missed: list[tuple[str, str, float]] = field(default_factory=list)
    wrist: Callable[[str], float] = lambda _hand: 0.0  # the IK's last wrist joint angle
    # Whether the arm can bring its hand to a pose, solved offline (the IK's own check) ...
    reachable: Callable[[str, Pose], bool] = lambda _hand, _pose: True
    # ... and how far its forearm is from its own shoulder there (None: it cannot get there).
    self_clearance: Callable[[str, Pose], float | None] = lambda _hand, _pose: 1.0
    # ... and how far from the other arms it is there (None: it cannot get there).
    clearance: Callable[[str, Pose], float | None] = lambda _hand, _pose: 1.0
    # ... and how far its links (elbow to wrist) are from a store box there.
    links_near: Callable[[str, Pose], np.ndarray] = lambda _hand, _pose: np.zeros((0, 3))

    def __post_init__(self) -> None:
        for hand in self.world.hands:
            self.holds.setdefault(hand, None)
            self.opening.setdefault(hand, FINGER_OPEN)
            self.touching.setdefault(hand, set())

    # ---- where things are -------------------------------------------------------------

    def site(self, hand: str) -> Pose:
        d, m = self.world.data, self.world.model
        sid = m.site(f"{hand}/{EE_SITE}").id
        return Pose(d.site_xpos[sid].copy(), d.site_xmat[sid].reshape(3, 3).copy())

    def object_pose(self, name: str) -> Pose:
        pos, rot = self.world.pose(name)
        return Pose(pos, rot)

    def top(self, name: str) -> float:
        return float(self.world.pose(name)[0][2] + self.world.shapes[name].height)

    def point_surface(self, point: str) -> tuple[np.ndarray, bool]:
        """Where a point is, and whether things rest there (False: held in the air there)."""
        for obj in self.scene.objects:
            if point == spot_name(obj.name):
                p = obj.position
                return np.array([p.x, p.y, p.z]), True
        try:
            scene_point = self.scene.point(point)
        except KeyError:
            raise InputError(f"the plan names point {point!r}, which the scene lacks") from None
        p = scene_point.position
        return np.array([p.x, p.y, p.z]), scene_point.kind != PointKind.SERVE

    def free_slot(self, point: np.ndarray, moving: str, hand: str) -> np.ndarray:
        """The point itself, or beside it when something already rests there (on the same
        surface: a cup on the table beside the store box is not on the box's top).  Beside a
        point in another arm's half of the table, first on the side of the hand's own arm:
        further on, the slot is among the other arm's things (a right hand putting a block
        left of one at y 0.16 put it 7 cm from a third, and its fingers touched them)."""
        others = [
            self.world.pose(o.name)[0][:2]
            for o in self.scene.objects
            if o.name != moving
            and not self.is_held(o.name)
            and abs(self.world.pose(o.name)[0][2] - point[2]) < SAME_SURFACE
        ]
        across = (point[1] - cell_middle_y(self.scene)) * outward(self.scene, hand) < 0
        own_side = outward(self.scene, hand) if across else 1.0
        for k in range(7):
            offset = SLOT_GAP * ((k + 1) // 2) * (1 if k % 2 else -1) * own_side
            spot = point + np.array([0.0, offset, 0.0])
            if all(np.linalg.norm(spot[:2] - o) >= SLOT_GAP * 0.9 for o in others):
                return spot
        return point

    def is_held(self, name: str) -> bool:
        return any(h is not None and h.obj == name for h in self.holds.values())

    # ---- grasping ---------------------------------------------------------------------

    def weld(self, hand: str, name: str, side: bool = False, beside: float = 0.0) -> None:
        """Switch the hand's weld to the object on at their present relative pose; noted in
        `missed` when the fingertips are not at the object (a weld would hold it anyway), or,
        for a hand pressed against its side, more than `beside` from it."""
        site, obj = self.site(hand), self.object_pose(name)
        tips = site.position + site.rotation[:, 2] * FINGER_REACH
        shape = self.world.shapes[name]
        aside = float(np.linalg.norm(tips[:2] - obj.position[:2])) - shape.radius
        height = tips[2] - obj.position[2]
        if aside > GRASP_MISS + beside or not -GRASP_MISS < height < shape.height + GRASP_MISS:
            self.missed.append((hand, name, max(aside, 0.0)))
        m, d = self.world.model, self.world.data
        eq = self.world.welds[(hand, name)]
        b1, b2 = m.eq_obj1id[eq], m.eq_obj2id[eq]
        x1, r1 = d.xpos[b1], d.xmat[b1].reshape(3, 3)
        inverse, relative = np.zeros(4), np.zeros(4)
        mujoco.mju_negQuat(inverse, d.xquat[b1])
        mujoco.mju_mulQuat(relative, inverse, d.xquat[b2])
        m.eq_data[eq, 0:3] = 0.0  # anchor
        m.eq_data[eq, 3:6] = r1.T @ (d.xpos[b2] - x1)
        m.eq_data[eq, 6:10] = relative
        d.eq_active[eq] = 1
        site, obj = self.site(hand), self.object_pose(name)
        self.holds[hand] = Hold(
            name,
            site.rotation.T @ (obj.position - site.position),
            site.rotation.T @ obj.rotation,
            side,
        )

    def unweld(self, hand: str) -> None:
        hold = self.holds[hand]
        if hold is not None:
            self.world.data.eq_active[self.world.welds[(hand, hold.obj)]] = 0
        self.holds[hand] = None

    def hand_for_object(self, hand: str, target: Pose) -> Pose:
        """The hand pose that puts the held object at `target`."""
        hold = self.holds[hand]
        assert hold is not None
        rotation = target.rotation @ hold.offset_rot.T
        return Pose(target.position - rotation @ hold.offset_pos, rotation)

    # ---- building motions -------------------------------------------------------------

    def move(
        self,
        hand: str,
        target: Pose,
        speed: float,
        upright_matters: bool = False,
        heading_free: bool = False,
    ) -> Move:
        start = self.reference[hand]
        distance = float(np.linalg.norm(target.position - start.position))
        angle = _angle(start.rotation, target.rotation)
        duration = max(distance / speed, angle / 1.5, MIN_MOVE_S)
        self.reference[hand] = target
        return Move(start, target, duration, upright_matters, heading_free)

    def carry(
        self,
        hand: str,
        bottom: np.ndarray,
        speed: float = SPEED_CARRY,
        turn: bool = True,
        into_round: bool = False,
        rotation: np.ndarray | None = None,
    ) -> Skill:
        """Lift the held object clear, go over the goal and down to it, upright; turned
        about the vertical as its shape allows, so that the wrist stays clear of its limits."""
        hold = self.holds[hand]
        assert hold is not None
        now = self.object_pose(hold.obj)
        upright = _upright(now.rotation)
        first = upright
        spills = self.world.shapes[hold.obj].container  # a cup of water is carried upright
        alone = sum(h is not None and h.obj == hold.obj for h in self.holds.values()) == 1
        # A level hand's own axis is horizontal: turning about it would tip the cup.
        heading_free = spills and alone and not hold.side
        period = _turn_period(self.scene.object(hold.obj)) if turn else None
        if turn and into_round:  # any heading fits a round container: the wrist chooses
            period = math.pi / 4
        if turn and hold.side:  # the level hand keeps pointing away from its base
            base = arm_base(self.scene, hand)[:2]
            turn_by = _wrapped(_azimuth(bottom[:2] - base) - _azimuth(now.position[:2] - base))
            upright = rotation_about(np.array([0.0, 0.0, 1.0]), turn_by) @ upright
        elif rotation is not None:  # the object's heading at the goal is given
            upright = rotation
        elif period is not None:
            held_now = self.reference_object(hand)
            target_yaw = self.yaw_near(hand, bottom, 0.0, period, held_now)
            if period < math.pi * 0.75:  # a quarter turn changes the hand's closing axis
                quarter = self.yaw_near(hand, bottom, target_yaw + period, math.pi, held_now)
                target_yaw = self.across_neighbour(hand, bottom, upright, (target_yaw, quarter))
            upright = rotation_about(np.array([0.0, 0.0, 1.0]), target_yaw) @ upright
            upright = self.lean_that_reaches(hand, bottom, upright, period)
        # Travel just above what is in the way, whether the object is higher now or not.
        clear = max(bottom[2], self._highest_between(now.position, bottom, hold.obj))
        clear += TRAVEL_CLEARANCE
        if np.linalg.norm(now.position[:2] - bottom[:2]) < 0.02:  # already over it
            clear = bottom[2]
        way = [
            (np.array([now.position[0], now.position[1], clear]), first),
            (np.array([bottom[0], bottom[1], clear]), upright),
            (bottom, upright),
        ]
        if now.position[2] > clear and self.leaning_out_of_reach(hand, *way[0]):
            way = way[1:]  # from above the travel height, straight on is as clear
        for position, heading in way:
            if (
                np.linalg.norm(position - self.reference_object(hand)) > 1e-3
                or heading is not first
            ):
                pose = self.hand_for_object(hand, Pose(position, heading))
                yield self.move(hand, pose, speed, spills, heading_free=heading_free)

    def leaning_out_of_reach(self, hand: str, position: np.ndarray, heading: np.ndarray) -> bool:
        """Whether the held object at `position` and `heading` puts the hand in a lean the arm
        does not reach: lowered straight down from its park 27 cm in front of the base, a
        block held leaning 30 degrees had the hand end 2.4 cm and 13 degrees off (three-arm
        stackblock-6 seed 8)."""
        pose = self.hand_for_object(hand, Pose(position, heading))
        return pose.rotation[2, 2] > -math.cos(LEANED) and not self.reachable(hand, pose)

    def lean_that_reaches(
        self, hand: str, bottom: np.ndarray, upright: np.ndarray, period: float
    ) -> np.ndarray:
        """A hand that took the object leaning (beside its base: the fingertips towards the
        base) holds it so wherever it brings it, and far out the arm does not reach that lean.
        Of the object's heading `upright` at `bottom` and the others its shape allows (every
        `period`), the one the arm reaches with its forearm off its shoulder (else the first
        it reaches at all): the given one first, then those that lean the fingertips the
        furthest away from the base.  (Beside the base the IK reached a cup leaning 20
        degrees sideways with the forearm on the shoulder; held back there, the arm set the
        cup down 3.4 cm off its mat: three-arm handover-chain seed 4.)"""
        given = self.hand_for_object(hand, Pose(bottom, upright))
        if given.rotation[2, 2] < -math.cos(LEANED) or _clear_of_itself(self, hand, given):
            return upright
        away = bottom[:2] - arm_base(self.scene, hand)[:2]
        turns = [
            rotation_about(np.array([0.0, 0.0, 1.0]), period * k) @ upright
            for k in range(1, round(2 * math.pi / period))
        ]
        poses = [self.hand_for_object(hand, Pose(bottom, turned)) for turned in turns]
        ranked = sorted(
            zip(turns, poses, strict=True), key=lambda tp: -np.dot(tp[1].rotation[:2, 2], away)
        )
        for turned, pose in ranked:
            if _clear_of_itself(self, hand, pose):
                return turned
        for turned, pose in [(upright, given), *ranked]:
            if self.reachable(hand, pose):
                return turned
        return upright

    def across_neighbour(
        self, hand: str, bottom: np.ndarray, upright: np.ndarray, yaws: tuple[float, ...]
    ) -> float:
        """Of the held object's yaws at `bottom`, the first unless an object stands beside
        the goal (e.g. the other pile on the tray): then the one that puts the hand's closing
        axis most across the way to it.  The Panda's hand is 20 cm long along that axis and
        6 cm thick across it: along it, the palm and opened fingers reach the other pile."""
        hold = self.holds[hand]
        assert hold is not None
        near = self.neighbour(bottom, hold.obj)
        if near is None:
            return yaws[0]
        way = near / np.linalg.norm(near)

        def along(yaw: float) -> float:
            rotation = rotation_about(np.array([0.0, 0.0, 1.0]), yaw) @ upright
            closing = (rotation @ hold.offset_rot.T)[:, 1]
            return abs(float(np.dot(closing[:2], way)))

        best = min(yaws, key=lambda yaw: along(yaw) - 1e-3 * (yaw == yaws[0]))
        return self.leaning_away(hand, bottom, upright, best, way)

    def leaning_away(
        self, hand: str, bottom: np.ndarray, upright: np.ndarray, yaw: float, way: np.ndarray
    ) -> float:
        """`yaw`, or, for a hand that holds the object leaning and would lean its wrist
        towards a neighbour standing taller than the object at `bottom` (the palm beside
        it), the way `way` goes, the half turn from it, whose closing axis lies the same
        way, when the arm reaches that: the leaning palm over a block set down 7.5 cm beside
        a pile three blocks high swept the pile's top block off (dual-nicol stackblock-8x2
        seed 0).  Only there: a half turn of the wrist on the way has the arm swing far."""
        hold = self.holds[hand]
        assert hold is not None
        z = np.array([0.0, 0.0, 1.0])
        top = bottom[2] + self.world.shapes[hold.obj].height
        if not any(
            UNDER < np.linalg.norm(self.world.pose(o.name)[0][:2] - bottom[:2]) < NEIGHBOUR_NEAR
            and self.top(o.name) > top
            for o in self.scene.objects
            if o.name != hold.obj and not self.is_held(o.name)
        ):
            return yaw

        def wrist_towards(turn: float) -> float:
            rotation = rotation_about(z, turn) @ upright @ hold.offset_rot.T
            return float(np.dot(-rotation[:2, 2], way) / np.linalg.norm(way))

        if wrist_towards(yaw) < math.sin(LEANED):
            return yaw
        flipped = yaw + math.pi
        pose = self.hand_for_object(hand, Pose(bottom, rotation_about(z, flipped) @ upright))
        return flipped if self.reachable(hand, pose) else yaw

    def neighbour(self, at: np.ndarray, moving: str) -> np.ndarray | None:
        """The horizontal way from `at` to the nearest object standing within NEIGHBOUR_NEAR
        beside it (not under it, nor held), or None."""
        best = None
        for obj in self.scene.objects:
            if obj.name == moving or self.is_held(obj.name):
                continue
            d = self.world.pose(obj.name)[0][:2] - at[:2]
            distance = float(np.linalg.norm(d))
            if UNDER < distance < NEIGHBOUR_NEAR and (best is None or distance < best[0]):
                best = (distance, d)
        return None if best is None else best[1]

    def travel(self, hand: str, pose: Pose, going_to: str) -> Skill:
        """An empty hand's way to `pose` over the table: straight, or, where the fingers would
        sweep through something standing on the way, over it."""
        start = self.reference[hand].position
        top = self._highest_between(start, pose.position, going_to)
        clear = top + FINGER_REACH + TRAVEL_CLEARANCE
        if clear > min(start[2], pose.position[2]):
            high = max(clear, pose.position[2])
            if start[2] < high - 1e-3:
                yield self.move(hand, Pose(np.array([*start[:2], high]), pose.rotation), SPEED_FREE)
            yield self.move(
                hand, Pose(np.array([*pose.position[:2], high]), pose.rotation), SPEED_FREE
            )
        yield self.move(hand, pose, SPEED_FREE)

    def reference_object(self, hand: str) -> np.ndarray:
        """Where the held object will be when the hand reaches its reference pose."""
        hold = self.holds[hand]
        ref = self.reference[hand]
        return ref.position + ref.rotation @ hold.offset_pos

    def _highest_between(self, a: np.ndarray, b: np.ndarray, moving: str) -> float:
        """The top of the highest object near the straight line between a and b."""
        top = self.scene.table.height
        for obj in self.scene.objects:
            if obj.name == moving or self.is_held(obj.name):
                continue
            p = self.world.pose(obj.name)[0]
            if _distance_to_segment(p[:2], a[:2], b[:2]) < 0.12:
                top = max(top, self.top(obj.name))
        return top

    def yaw_near(
        self,
        hand: str,
        at: np.ndarray,
        wanted: float | None = None,
        period: float = math.pi,
        turning: np.ndarray | None = None,
    ) -> float:
        """Of the yaws equivalent to `wanted` (every `period`; for None, the yaw across the
        arm's reach at `at`, every half turn), the one that leaves the last wrist joint
        nearest the middle of its range: the gripper is symmetric, its wrist joint is not."""
        if wanted is None:
            d = at[:2] - arm_base(self.scene, hand)[:2]
            wanted = math.atan2(d[1], d[0])
        ref = self.reference[hand]
        now = math.atan2(-ref.rotation[1, 0], -ref.rotation[0, 0])
        if turning is not None:  # a turn of the held object (and hand) from where it is now
            now = 0.0
        # Going there, the arm turns about its base by the change of azimuth, which turns the
        # hand with it; the wrist joint (+a turns the pointing-down hand's yaw by -a) makes up
        # the rest.
        base = arm_base(self.scene, hand)[:2]
        start = ref.position if turning is None else turning
        turn = _wrapped(_azimuth(at[:2] - base) - _azimuth(start[:2] - base))
        wrist = self.wrist(hand) + turn
        options = [wanted + period * k for k in range(-8, 9)]
        return min(
            options,
            key=lambda yaw: (_half_turn(yaw - now), abs(wrist - _wrapped(yaw - now))),
        )


def _turn_period(obj) -> float | None:
    """How far a carried object may be turned about the vertical and look the same."""
    if obj.kind == "block":
        return math.pi / 2
    if obj.kind in ("cup",) or (obj.kind == "fruit" and "banana" not in obj.name):
        return math.pi / 4  # round: any turn; these steps are fine enough for the wrist
    if "banana" in obj.name:
        return math.pi
    return None  # the bowl, carried by two hands


def _azimuth(d: np.ndarray) -> float:
    return math.atan2(d[1], d[0])


# A hand turned this near half a turn about the vertical goes either way round: the path's
# slerp picks one by the sign of a dot product near 0, not the way the wrist was counted on.
# A block carried past the middle arm's base turned 180 degrees the way that drove the wrist
# into its limit, and the hand ended 11 cm and 76 degrees off (three-arm handover-chain 1).
HALF_TURN_MARGIN = math.radians(20)


def _half_turn(turn: float) -> bool:
    """Whether a turn of the hand about the vertical is so near half a turn that its way
    round is a toss-up."""
    return abs(abs(_wrapped(turn)) - math.pi) < HALF_TURN_MARGIN


def _wrapped(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(a.T @ b) - 1) / 2, -1, 1)))


def _upright(rotation: np.ndarray) -> np.ndarray:
    """The same heading, tilt removed: what a carried object is brought back to."""
    yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    return rotation_about(np.array([0.0, 0.0, 1.0]), yaw)


def _distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = 0.0 if not ab.any() else float(np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0, 1))
    return float(np.linalg.norm(p - (a + t * ab)))


def _grasp_yaw(hands: Hands, hand: str, name: str, at: np.ndarray) -> float:
    """Blocks are held across two faces, the banana across its length, round things anyhow."""
    obj = hands.scene.object(name)
    rotation = hands.world.pose(name)[1]
    heading = math.atan2(rotation[1, 0], rotation[0, 0])
    if obj.kind == "block":
        return _block_yaw(hands, hand, name, at, heading)
    if "banana" in name:  # lying along its x axis: fingers close along its y axis
        return hands.yaw_near(hand, at, heading)
    return _clear_yaw(hands, hand, name, at)


FINGER_SPAN = 0.06  # from the site to the outside of a finger, opened, along the closing axis
YAW_CHOICES = 12  # round objects: closing directions tried, every 15 degrees


def _block_yaw(hands: Hands, hand: str, name: str, at: np.ndarray, heading: float) -> float:
    """Of a block's two pairs of faces, the one the wrist reaches most easily, unless its
    opened fingers would come down on a neighbour the other pair keeps them clear of (a
    block put down 7.5 cm beside another, taken across the line to it, had a finger land on
    the other)."""
    easy = hands.yaw_near(hand, at, heading, math.pi / 2)
    across = hands.yaw_near(hand, at, easy + math.pi / 2)
    clearances = [_finger_clearance(hands, name, at, yaw) for yaw in (easy, across)]
    if clearances[0] < min(max(clearances), 0.02) - 0.01:
        return across
    return easy


def _clear_yaw(hands: Hands, hand: str, name: str, at: np.ndarray) -> float:
    """A round object may be held across any diameter: of the closing directions, the one
    whose fingers come down farthest from the neighbouring objects and the store box, and of
    those (within 1 cm) the one the wrist reaches most easily."""
    preferred = hands.yaw_near(hand, at)
    options = [preferred + math.pi * k / YAW_CHOICES for k in range(YAW_CHOICES)]
    clearances = [_finger_clearance(hands, name, at, yaw) for yaw in options]
    best = max(clearances)
    for yaw, clearance in zip(options, clearances, strict=True):
        if clearance >= min(best, 0.02) - 0.01:
            return hands.yaw_near(hand, at, yaw)
    return preferred


def _finger_clearance(hands: Hands, name: str, at: np.ndarray, yaw: float) -> float:
    """The least horizontal distance from either opened finger to another object's side or
    a store box's side."""
    closing = np.array([-math.sin(yaw), math.cos(yaw)])
    fingers = [at[:2] + side * FINGER_SPAN * closing for side in (-1.0, 1.0)]
    least = math.inf
    for obj in hands.scene.objects:
        if obj.name == name or hands.is_held(obj.name):
            continue
        p = hands.world.pose(obj.name)[0][:2]
        radius = hands.world.shapes[obj.name].radius
        least = min(least, *(float(np.linalg.norm(f - p)) - radius for f in fingers))
    for point in hands.scene.points:
        if point.kind == PointKind.STORE:
            c = np.array([point.position.x, point.position.y])
            for f in fingers:
                outside = np.maximum(np.abs(f - c) - STORE_BOX_SIZE / 2, 0.0)
                least = min(least, float(np.linalg.norm(outside)))
    return least


# ---- the skills ---------------------------------------------------------------------------


def grasp(
    hands: Hands, hand: str, name: str, side: bool = False, bring_to: tuple[str, ...] = ()
) -> Skill:
    """Take the object from above; with `side`, a cup from its side, the hand level, if the
    arm reaches that (the other hand is going to pour into it: from above, this hand would be
    over its mouth).  `bring_to`: the points the hand is going to bring it to; where one lies
    beside the arm's base, the hand takes it leaning as it would there, since a hand
    pointing down does not reach that point and a held object is not turned over."""
    if side and hands.world.shapes[name].container:
        approach = _side_grasp(hands, hand, name)
        if approach is not None:
            yield from _grasp_from_side(hands, hand, name, *approach)
            return
    obj = hands.object_pose(name)
    shape = hands.world.shapes[name]
    grip = shape.height - CUP_GRIP_BELOW_RIM if shape.container else GRIP_ABOVE_BOTTOM
    at = obj.position + np.array([0, 0, grip + FINGER_REACH])
    rotation = top_down(_grasp_yaw(hands, hand, name, at))
    there = _beside_base_there(hands, hand, name, at, bring_to)
    if (
        there is not None
        or _beside_base(hands, hand, at)
        or _folds_onto_itself(hands, hand, Pose(at, rotation))
    ):
        at, rotation = _tilted_grasp(hands, hand, name, at, there)
    yield Grip(FINGER_OPEN, 0.0)
    hands.opening[hand] = FINGER_OPEN
    yield from hands.travel(hand, Pose(at + [0, 0, APPROACH + shape.height], rotation), name)
    yield hands.move(hand, Pose(at, rotation), SPEED_FINE)
    hands.touching[hand].add(name)
    hands.opening[hand] = max(shape.radius - FINGER_SQUEEZE, 0.0)
    yield Grip(hands.opening[hand])
    hands.weld(hand, name)
    yield hands.move(hand, Pose(at + [0, 0, LIFT_AFTER], rotation), SPEED_FINE)


def _leaned(hands: Hands, hand: str, upright: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The pointing-down hand `upright` leaned GRASP_TILT about its closing axis, its wrist
    away from the base at `at` (the fingertips towards it)."""
    radial = at[:2] - arm_base(hands.scene, hand)[:2]
    closing = upright[:, 1]
    for sign in (1.0, -1.0):
        rotation = rotation_about(closing, sign * GRASP_TILT) @ upright
        if np.dot(rotation[:, 2][:2], radial) < 0:
            return rotation
    return upright


def _side_grasp(hands: Hands, hand: str, name: str) -> tuple[Pose, Pose] | None:
    """The level hand's grasp pose and the pose APPROACH behind it, pointing away from the
    arm's base through the cup's axis (or turned from that), the fingers across it at its
    middle; None when the arm reaches not all of these and the lift after with any of them,
    or reaches one only with its wrist down at the table."""
    obj = hands.object_pose(name)
    shape = hands.world.shapes[name]
    radial = obj.position[:2] - arm_base(hands.scene, hand)[:2]
    away = _azimuth(radial)
    middle = obj.position + [0, 0, shape.height * SIDE_GRIP_HEIGHT]
    # Pointing straight away from the base first; beside the base, where a level hand cannot
    # point that way, turned towards the table's far side.
    for turn in SIDE_GRIP_TURNS:
        d = np.array([math.cos(away + turn), math.sin(away + turn), 0.0])
        at = middle - d * (FINGER_REACH - SIDE_GRIP_PAST)
        for sign in (1.0, -1.0):
            closing = sign * np.cross([0.0, 0.0, 1.0], d)
            rotation = np.column_stack([np.cross(closing, d), closing, d])
            grip, behind = Pose(at, rotation), Pose(at - d * APPROACH, rotation)
            lifted = Pose(at + [0, 0, LIFT_AFTER], rotation)
            poses = (grip, behind, lifted)
            if all(
                hands.reachable(hand, p) and _links_over_table(hands, hand, p) for p in poses
            ) and _side_way_clear(hands, hand, name, grip, behind):
                return grip, behind
    return None


# m from the level hand's axis (and its arm's link origins) to another object: the wrist's
# link reaches ~0.1 m off its origin (at 0.05, servewater 1's wrist came down on the other
# cup's rim and the hand closed 4 cm high up the cup it took, its fingers at the rim, where
# the pouring arm's wrist then touched them).
SIDE_WAY_CLEAR = 0.12
HAND_BEHIND_SITE = 0.15  # m: the hand and the wrist's link behind the site, along its axis


def _side_way_clear(hands: Hands, hand: str, name: str, grip: Pose, behind: Pose) -> bool:
    """Whether the level hand coming in from `behind` to `grip`, with the hand and wrist
    behind its site and the arm's links there, keeps SIDE_WAY_CLEAR from every other object
    standing on the table (servewater 1: coming straight from the base to a cup at one
    handover point, the hand swept the cup at the other one off the table)."""
    axis = grip.rotation[:, 2]
    points = [
        grip.position + (behind.position - grip.position) * s - axis * back
        for s in (0.0, 0.5, 1.0)
        for back in (0.0, HAND_BEHIND_SITE / 2, HAND_BEHIND_SITE)
    ]
    points += [*hands.links_near(hand, grip), *hands.links_near(hand, behind)]
    for obj in hands.scene.objects:
        if obj.name == name or hands.is_held(obj.name):
            continue
        at = hands.world.pose(obj.name)[0]
        reach = hands.world.shapes[obj.name].radius + SIDE_WAY_CLEAR
        top = hands.top(obj.name) + SIDE_WAY_CLEAR
        for point in points:
            if point[2] < top and np.linalg.norm(point[:2] - at[:2]) < reach:
                return False
    return True


def _links_over_table(hands: Hands, hand: str, pose: Pose) -> bool:
    """Whether the arm's links (elbow to wrist) stay over the table with its hand at `pose`.
    A level hand low over the table, rolled one way about its axis, has its wrist below the
    table top (the Panda's wrist sits 9 cm off the hand's axis): the table stops the arm,
    and it strays from its way (servewater 8: into the cup it was to grasp; 13 and 17: the
    fingers stayed 10 cm over their grasp)."""
    links = hands.links_near(hand, pose)
    return not len(links) or links[:, 2].min() >= hands.scene.table.height + LINKS_OVER_TABLE


def _grasp_from_side(hands: Hands, hand: str, name: str, grip: Pose, behind: Pose) -> Skill:
    shape = hands.world.shapes[name]
    yield Grip(FINGER_OPEN, 0.0)
    hands.opening[hand] = FINGER_OPEN
    yield from hands.travel(hand, behind, name)
    yield hands.move(hand, grip, SPEED_FINE)
    hands.touching[hand].add(name)
    hands.opening[hand] = max(shape.radius - FINGER_SQUEEZE, 0.0)
    yield Grip(hands.opening[hand])
    hands.weld(hand, name, side=True)
    yield hands.move(hand, Pose(grip.position + [0, 0, LIFT_AFTER], grip.rotation), SPEED_FINE)


def _beside_base(hands: Hands, hand: str, at: np.ndarray) -> bool:
    return bool(np.linalg.norm(at[:2] - arm_base(hands.scene, hand)[:2]) < GRASP_TILT_NEAR)


def _folds_onto_itself(hands: Hands, hand: str, pose: Pose) -> bool:
    """Whether the arm brings its hand to `pose`, within GRASP_TILT_CHECKED of its base, only
    with its forearm on its shoulder (or not at all)."""
    if np.linalg.norm(pose.position[:2] - arm_base(hands.scene, hand)[:2]) >= GRASP_TILT_CHECKED:
        return False
    return not _clear_of_itself(hands, hand, pose)


def _beside_base_there(
    hands: Hands, hand: str, name: str, at: np.ndarray, bring_to: tuple[str, ...]
) -> np.ndarray | None:
    """Where the hand, grasping at `at`, will be over the first of the points `bring_to`
    that lies beside its base (within GRASP_TILT_NEAR, or where pointing down would fold
    the forearm onto the shoulder) and that it does not reach pointing down, or None."""
    below = at - hands.object_pose(name).position
    for point in bring_to:
        surface, rests = hands.point_surface(point)
        if not rests:
            continue
        there = surface + [0, 0, HOVER] + below
        down = Pose(there, top_down(hands.yaw_near(hand, there)))
        near = _beside_base(hands, hand, there) or _folds_onto_itself(hands, hand, down)
        if near and not hands.reachable(hand, down):
            return there
    return None


def _leaning(upright: np.ndarray, tilt: float, radial: np.ndarray) -> np.ndarray | None:
    """`upright` turned `tilt` about its closing axis the way that leans its approach towards
    the arm's base (`radial`: from the base outwards), or None when neither way does."""
    for sign in (1.0, -1.0):
        rotation = rotation_about(upright[:, 1], sign * tilt) @ upright
        if np.dot(rotation[:, 2][:2], radial) < 0:
            return rotation
    return None


def _lean_reaches(hands: Hands, hand: str, at: np.ndarray, tilt: float) -> bool:
    """Whether the arm reaches `at` with its hand leaning `tilt` towards its base there,
    the fingers closing across the line to the base, its forearm off its shoulder."""
    radial = at[:2] - arm_base(hands.scene, hand)[:2]
    upright = top_down(hands.yaw_near(hand, at, math.atan2(radial[1], radial[0]), math.pi))
    tip = at + upright[:, 2] * FINGER_REACH
    rotation = _leaning(upright, tilt, radial)
    return rotation is not None and _clear_of_itself(
        hands, hand, Pose(tip - rotation[:, 2] * FINGER_REACH, rotation)
    )


def _tilted_grasp(
    hands: Hands, hand: str, name: str, at: np.ndarray, there: np.ndarray | None = None
) -> tuple[np.ndarray, Pose]:
    """Close to its base the Panda cannot point its hand straight down (its elbow would have
    to fold past its limit): the hand leans GRASP_TILT about the closing axis, its wrist away
    from the base, the fingertips where they would be.  The fingers still close level, so a
    block is still held across two faces; its heading is the one of its allowed yaws whose
    closing axis lies most across the line to the base.  `there`: where beside its base the
    hand will bring the object; it leans as far as it needs to reach that."""
    radial = at[:2] - arm_base(hands.scene, hand)[:2]
    radial /= np.linalg.norm(radial) or 1.0
    options = [_grasp_yaw(hands, hand, name, at) + math.pi / 2 * k for k in range(4)]
    if hands.scene.object(name).kind != "block" and "banana" not in name:
        # Round: the fingers close exactly across the line to the base (top_down(yaw) closes
        # along (-sin yaw, cos yaw)), so that the lean about that axis is towards the base.
        options = [math.atan2(radial[1], radial[0])]
    elif "banana" in name:
        options = options[::2]
    yaw = min(options, key=lambda y: abs(-math.sin(y) * radial[0] + math.cos(y) * radial[1]))
    yaw = hands.yaw_near(hand, at, yaw, math.pi)  # the fingers are symmetric
    upright = top_down(yaw)
    tip = at + upright[:, 2] * FINGER_REACH
    # Closest to the base even the lean of GRASP_TILT is out of reach, or reached only with
    # the forearm through the shoulder: lean further there.
    for tilt in (GRASP_TILT, *GRASP_TILTS_FURTHER):
        rotation = _leaning(upright, tilt, radial)
        if rotation is None:
            continue
        grip = tip + rotation[:, 2] * -FINGER_REACH
        fits = there is None or _lean_reaches(hands, hand, there, tilt)
        if tilt == GRASP_TILTS_FURTHER[-1] or (
            fits and _clear_of_itself(hands, hand, Pose(grip, rotation))
        ):
            return grip, rotation
    return at, upright


def _clear_of_itself(hands: Hands, hand: str, pose: Pose) -> bool:
    """Whether the arm reaches the leaning hand pose with its forearm off its own shoulder:
    11.6 cm from the base, the IK reached a 20 degree lean with the forearm 3.9 cm into the
    shoulder, where physics held the arm back and the fingers closed 4.3 cm beside the block
    (three-arm stackblock-6 seed 6; leaning 40 degrees, the forearm passed 3.9 cm clear); a
    cup taken leaning 20 degrees for a mat 15 cm from the base was set down 3.4 cm off it, the
    forearm on the shoulder there (three-arm handover-chain seed 4)."""
    clearance = hands.self_clearance(hand, pose)
    return clearance is not None and clearance >= SELF_CLEAR


def move_to(hands: Hands, hand: str, name: str, point: str) -> Skill:
    surface, rests = hands.point_surface(point)
    if rests:
        bottom = hands.free_slot(surface, name, hand) + [0, 0, HOVER]
    else:  # held out in the air, e.g. served: the object's middle at the point
        bottom = surface - [0, 0, hands.world.shapes[name].height / 2]
    yield from hands.carry(hand, bottom)


def release(hands: Hands, hand: str, name: str, point: str) -> Skill:
    at = hands.object_pose(name).position
    surface, _ = hands.point_surface(point)
    if np.linalg.norm(at[:2] - surface[:2]) > PARKED_AWAY:  # parked while idle: go back
        yield from move_to(hands, hand, name, point)
        at = hands.reference_object(hand)
    bottom = np.array([at[0], at[1], _surface_below(hands, name, at) + RELEASE_GAP])
    yield from _let_go(hands, hand, name, bottom)


def _surface_below(hands: Hands, name: str, at: np.ndarray) -> float:
    """The top of whatever is right under the object: the table, the tray, the box, a block."""
    top = hands.scene.table.height
    for point in hands.scene.points:
        if point.kind in (PointKind.TRAY, PointKind.STORE):
            p = point.position
            if abs(at[0] - p.x) < 0.1 and abs(at[1] - p.y) < 0.1:
                top = max(top, p.z)
    for obj in hands.scene.objects:
        if obj.name == name or hands.is_held(obj.name):
            continue
        p = hands.world.pose(obj.name)[0]
        if np.linalg.norm(p[:2] - at[:2]) < hands.world.shapes[obj.name].radius:
            top = max(top, hands.top(obj.name))
    return top


def move_above(hands: Hands, hand: str, name: str, below: str) -> Skill:
    base = hands.world.pose(below)[0]
    bottom = np.array([base[0], base[1], hands.top(below) + HOVER])
    yield from hands.carry(hand, bottom, into_round=hands.world.shapes[below].container)


def place(hands: Hands, hand: str, name: str, below: str) -> Skill:
    base = hands.world.pose(below)[0]
    bottom = np.array([base[0], base[1], hands.top(below) + RELEASE_GAP])
    yield from _let_go(hands, hand, name, bottom, below)


def place_in(hands: Hands, hand: str, name: str, container: str) -> Skill:
    base = hands.world.pose(container)[0]
    # Down into the container, but not lower than its rim minus the object's own height.
    floor = base[2] + FLOOR + 0.01
    bottom = np.array([base[0], base[1], floor])
    yield from _let_go(hands, hand, name, bottom, container)


def _let_go(hands: Hands, hand: str, name: str, bottom: np.ndarray, into: str = "") -> Skill:
    """Down to `bottom`, let go and lift; from above it, first, when the hand is elsewhere
    (it parked the object while the other hand worked): a straight way down from there
    would sweep the object through what stands beside the goal."""
    if np.linalg.norm(hands.reference_object(hand)[:2] - bottom[:2]) > OVER_IT:
        round_goal = bool(into) and hands.world.shapes[into].container
        yield from hands.carry(hand, bottom + [0, 0, HOVER], into_round=round_goal)
    upright = _upright(hands.object_pose(name).rotation)
    yield hands.move(hand, hands.hand_for_object(hand, Pose(bottom, upright)), SPEED_FINE)
    side = hands.holds[hand] is not None and hands.holds[hand].side
    hands.unweld(hand)
    hands.opening[hand] = FINGER_OPEN
    yield Grip(FINGER_OPEN)
    ref = hands.reference[hand]
    if side:  # a level hand backs off the cup before it rises
        ref = Pose(ref.position - ref.rotation[:, 2] * APPROACH, ref.rotation)
        yield hands.move(hand, ref, SPEED_FINE)
    yield hands.move(hand, Pose(ref.position + [0, 0, LIFT_AFTER], ref.rotation), SPEED_FINE)
    hands.touching[hand].discard(name)


PUSH_CLEAR = 0.02  # m between a pushed object's side and another object's it passes
# Where along the straight way a detour's corner may lie, and how far aside of it.
PUSH_DETOURS = (0.0, 0.2, 0.35, 0.5, 0.7)
PUSH_ASIDE = (0.06, 0.1, 0.14, 0.18, 0.22, 0.26)


def push(hands: Hands, hand: str, name: str, point: str) -> Skill:
    """Slide a bulky object along the table with the fingers behind it: straight to the
    point, or, where it would shove something standing on the way (the plan knows nothing
    of that), in two pushes round it."""
    goal, _ = hands.point_surface(point)
    for corner in _push_way(hands, name, goal):
        yield from _push_straight(hands, hand, name, corner)


def _push_way(hands: Hands, name: str, goal: np.ndarray) -> list[np.ndarray]:
    """The corners of the pushed object's way: [goal], or [corner, goal] round what stands
    within its width of the straight way, the shortest such detour."""
    start = hands.world.pose(name)[0]
    radius = hands.world.shapes[name].radius
    # Each other object's position and the distance to keep from it: its side PUSH_CLEAR
    # from the pushed one's, or, nearer than that already, no nearer than now.
    others = []
    for obj in hands.scene.objects:
        if obj.name != name and not hands.is_held(obj.name):
            p = hands.world.pose(obj.name)[0]
            now = float(np.linalg.norm(p[:2] - start[:2]))
            keep = radius + hands.world.shapes[obj.name].footprint + PUSH_CLEAR
            others.append((p, min(keep, now - 0.01)))

    def clear(a: np.ndarray, b: np.ndarray) -> bool:
        return all(_distance_to_segment(p[:2], a[:2], b[:2]) >= keep for p, keep in others)

    if clear(start, goal):
        return [goal]
    d = goal[:2] - start[:2]
    across = np.array([-d[1], d[0], 0.0]) / (np.linalg.norm(d) or 1.0)
    corners = [
        start + (goal - start) * t + across * side * aside
        for t in PUSH_DETOURS
        for aside in PUSH_ASIDE
        for side in (1.0, -1.0)
    ]
    corners = [c for c in corners if clear(start, c) and clear(c, goal)]
    if not corners:
        return [goal]
    way = min(corners, key=lambda c: np.linalg.norm(c - start) + np.linalg.norm(goal - c))
    return [np.array([way[0], way[1], goal[2]]), goal]


def _push_straight(hands: Hands, hand: str, name: str, goal: np.ndarray) -> Skill:
    start = hands.world.pose(name)[0]
    direction = goal[:2] - start[:2]
    length = float(np.linalg.norm(direction))
    if length < 1e-3:
        return
    d = np.array([*(direction / length), 0.0])
    shape = hands.world.shapes[name]
    # The fingers open across the push: a round thing pushed at one point slides off aside,
    # between two it stays centred (the fingers' inner faces touch its wall this far behind
    # its middle).
    opening = min(FINGER_OPEN, shape.radius * 0.6)
    standoff = shape.radius + PUSH_STANDOFF
    contact = math.sqrt(shape.radius**2 - opening**2)
    z = hands.scene.table.height + PUSH_HEIGHT
    behind = np.array([start[0], start[1], z]) - d * standoff
    near = np.linalg.norm(behind[:2] - arm_base(hands.scene, hand)[:2]) < NEAR_BASE
    if near and shape.container:  # no room behind it: push its near wall from inside
        standoff = shape.radius - WALL_INSIDE_STANDOFF
        contact = shape.radius - WALL - FINGER_DEPTH / 2
        z = hands.scene.table.height + FLOOR + PUSH_INSIDE_HEIGHT
        opening = 0.0
    # The fingers side by side across the push.
    rotation = top_down(hands.yaw_near(hand, start, math.atan2(d[1], d[0])))
    behind = np.array([start[0], start[1], z]) - d * standoff
    shift = np.zeros(3)
    if _beside_base(hands, hand, behind):  # lean as a grasp there does, fingertips in place
        leaned = _leaned(hands, hand, rotation, behind)
        shift = (rotation[:, 2] - leaned[:, 2]) * FINGER_REACH
        rotation = leaned
    behind = behind + shift
    yield Grip(opening, 0.0)
    hands.opening[hand] = opening
    yield from hands.travel(hand, Pose(behind + [0, 0, APPROACH], rotation), name)
    yield hands.move(hand, Pose(behind, rotation), SPEED_FINE)
    hands.touching[hand].add(name)
    end = np.array([goal[0], goal[1], z]) - d * contact + shift
    yield hands.move(hand, Pose(end, rotation), SPEED_FINE)
    yield hands.move(hand, Pose(end - d * 0.03, rotation), SPEED_FINE)
    hands.touching[hand].discard(name)
    ref = hands.reference[hand]
    yield hands.move(hand, Pose(ref.position + [0, 0, APPROACH], rotation), SPEED_FINE)


@dataclass(frozen=True)
class PourWay:
    """How a cup is poured over another: `u` (horizontal) points from the target's middle to
    where the pouring cup waits, which tips about z x u, its mouth going towards -u."""

    u: np.ndarray
    upright: np.ndarray  # the pouring cup's rotation, upright, as the hand holds it then
    above: np.ndarray  # the pouring cup's bottom before it tips
    pivot: np.ndarray  # the lip it tips over
    drop: float  # how far the pivot goes down while it tips

    def tipped(self, angle: float) -> Pose:
        """The pouring cup's pose tipped by `angle`."""
        turn = rotation_about(np.cross(self.u, [0.0, 0.0, 1.0]), angle)
        fall = [0, 0, self.drop * min(angle / POUR_TILT, 1.0)]
        bottom = self.pivot + turn @ (self.above - self.pivot) - fall
        return Pose(bottom, turn @ self.upright)


def _pour_way(hands: Hands, hand: str, name: str, target: str, u: np.ndarray, sign: float):
    """The pour with the cup waiting towards `u` of the target, the hand's closing axis along
    `sign` (z x u): the tipping axis, which the wrist turns about most easily."""
    shape = hands.world.shapes[name]
    other = hands.world.pose(target)[0]
    closing = sign * np.cross([0.0, 0.0, 1.0], u)
    hand_rotation = top_down(math.atan2(-closing[0], closing[1]))
    upright = _upright(hand_rotation @ hands.holds[hand].offset_rot)
    # The lip the water runs over comes just short of the target's middle: the beads leave
    # it moving on across the rest of the target's mouth.
    above = other + u * (shape.radius + POUR_LIP_SHORT)
    above[2] = hands.top(target) + POUR_ABOVE
    pivot = above + np.array([0, 0, shape.height]) - u * shape.radius
    return PourWay(u, upright, above, pivot, pivot[2] - hands.top(target) - POUR_LIP)


POUR_DIRECTIONS = 12  # waiting sides of the target tried, every 30 degrees
POUR_CHECK_ANGLES = (0.0, math.radians(50), POUR_TILT, math.radians(125))
# m between points along the arms' links (elbow to wrist) that keeps their bodies apart:
# the links are up to 0.13 m thick.
POUR_CLEAR = 0.2
POUR_NEARER = 0.02  # ... or, nearer already, come at most this much nearer


# Points along the hand behind its site (m), out to the wrist's link, and the least distance
# from them to a store box's sides: the hand and the wrist link are ~0.09 m thick.
HAND_BACK = (0.0, 0.05, 0.1, 0.15, 0.2)
BOX_CLEAR = 0.05


def _box_clearance(hands: Hands, hand: str, pose: Pose) -> float:
    """The least distance from the hand's axis (site to wrist) and the arm's links there to
    a store box."""
    points = [pose.position - pose.rotation[:, 2] * back for back in HAND_BACK]
    points += list(hands.links_near(hand, pose))
    least = math.inf
    table = hands.scene.table.height
    for point in hands.scene.points:
        if point.kind != PointKind.STORE:
            continue
        p = point.position
        half = np.array([STORE_BOX_SIZE / 2, STORE_BOX_SIZE / 2, (p.z - table) / 2])
        middle = np.array([p.x, p.y, (p.z + table) / 2])
        for at in points:
            outside = np.maximum(np.abs(at - middle) - half, 0.0)
            least = min(least, float(np.linalg.norm(outside)))
    return least


def choose_pour(hands: Hands, hand: str, name: str, target: str) -> PourWay:
    """The side to pour from: of the sides around the target whose tipped poses the arm
    reaches, the nearest to the one facing the arm's base that keeps the arm POUR_CLEAR from
    the other arms (e.g. the one holding the target), or no nearer than now less POUR_NEARER;
    failing that, the one that keeps it farthest from them; the side facing the base when it
    reaches none."""
    other = hands.world.pose(target)[0]
    facing = arm_base(hands.scene, hand)[:2] - other[:2]
    toward = _azimuth(facing)
    offsets = sorted(
        (2 * math.pi * k / POUR_DIRECTIONS for k in range(POUR_DIRECTIONS)),
        key=lambda a: abs(_wrapped(a)),
    )
    # Arms already nearer each other than POUR_CLEAR (e.g. at two handover points) need only
    # come no nearer.
    now = hands.clearance(hand, hands.reference[hand])
    enough = POUR_CLEAR if now is None else min(POUR_CLEAR, now - POUR_NEARER)
    best, best_clearance = None, -math.inf
    for offset in offsets:
        u = np.array([math.cos(toward + offset), math.sin(toward + offset), 0.0])
        for sign in (1.0, -1.0):
            way = _pour_way(hands, hand, name, target, u, sign)
            deepest = hands.clearance(hand, hands.hand_for_object(hand, way.tipped(POUR_TILT)))
            if deepest is None or deepest <= best_clearance:
                continue
            poses = [hands.hand_for_object(hand, way.tipped(a)) for a in POUR_CHECK_ANGLES]
            clearances = [hands.clearance(hand, pose) for pose in poses]
            if any(c is None for c in clearances):
                continue
            if min(_box_clearance(hands, hand, pose) for pose in poses) < BOX_CLEAR:
                continue  # the wrist or forearm would come down on the store box
            if min(clearances) >= enough:
                return way
            if min(clearances) > best_clearance:
                best, best_clearance = way, min(clearances)
    if best is None:
        u = np.array([*facing, 0.0]) / (np.linalg.norm(facing) or 1.0)
        best = _pour_way(hands, hand, name, target, u, 1.0)
    return best


def pour(hands: Hands, hand: str, name: str, target: str) -> Skill:
    """Hold the cup beside and above the other, tip it over it, wait, tip it back."""
    start = hands.object_pose(name).position.copy()
    way = choose_pour(hands, hand, name, target)
    other = hands.world.pose(target)[0]
    over = other + [0, 0, hands.top(target) - other[2] + POUR_ABOVE + 0.05]
    over[:2] = way.above[:2]
    yield from hands.carry(hand, over, rotation=way.upright)
    yield from hands.carry(hand, way.above, turn=False)
    # Tipped quickly to where the beads reach the lip, then slowly, so they run out rather
    # than being flung past the target; the lip goes down to just over the target's rim.
    # A straight move of the hand would cut the chord of the cup's arc about the lip: the arc
    # is followed in turns of at most POUR_ARC_STEP, down and back up.

    def tipped_by(angle: float) -> Pose:
        return hands.hand_for_object(hand, way.tipped(angle))

    previous = 0.0
    for stage_angle, seconds in POUR_STAGES:
        parts = math.ceil((stage_angle - previous) / POUR_ARC_STEP - 1e-9)
        for k in range(1, parts + 1):
            angle = previous + (stage_angle - previous) * k / parts
            move = hands.move(hand, tipped_by(angle), 0.2, upright_matters=True)
            yield replace(move, duration=seconds / parts)
        previous = stage_angle
    yield Wait(POUR_HOLD_S)
    parts = math.ceil(previous / POUR_ARC_STEP - 1e-9)
    for k in range(parts - 1, -1, -1):
        move = hands.move(hand, tipped_by(previous * k / parts), 0.2, upright_matters=True)
        yield replace(move, duration=POUR_BACK_S / parts)
    yield from hands.carry(hand, start)


def co_hold(hands: Hands, hand: str, partner: str, name: str) -> Skill:
    """One hand's half of a joint grasp: pressed against the wall on its own side (the hand
    mounted further left, at larger y, takes the +y wall).

    The fingers point down beside the wall, closed, and the hand's narrow side faces the
    object, so the two hands stay a hand's depth apart; the welds then hold the squeeze."""
    obj = hands.object_pose(name)
    shape = hands.world.shapes[name]
    mine, theirs = arm_base(hands.scene, hand)[1], arm_base(hands.scene, partner)[1]
    side = 1.0 if mine > theirs else -1.0
    outside = np.array([0.0, side * (shape.radius + CO_HOLD_GAP), 0.0])
    at = obj.position + outside + [0, 0, shape.height / 2 + FINGER_REACH]
    # The fingers close along x: the hand lies along the wall.
    rotation = top_down(hands.yaw_near(hand, obj.position, math.pi / 2))
    yield Grip(0.0, 0.0)
    hands.opening[hand] = 0.0
    yield from hands.travel(hand, Pose(at + [0, 0, APPROACH], rotation), name)
    yield hands.move(hand, Pose(at, rotation), SPEED_FINE)
    hands.touching[hand].add(name)
    squeeze = at - [0, side * CO_HOLD_SQUEEZE, 0]
    yield hands.move(hand, Pose(squeeze, rotation), SPEED_FINE)
    hands.weld(hand, name, beside=CO_HOLD_GAP)


def co_move_to(hands: Hands, hand: str, name: str, point: str) -> Skill:
    """One hand's half of a joint carry: both compute the same path of the object."""
    surface, rests = hands.point_surface(point)
    height = hands.world.shapes[name].height
    bottom = surface + [0, 0, HOVER] if rests else surface - [0, 0, height / 2]
    yield from hands.carry(hand, bottom, SPEED_JOINT, turn=False)


def idle(
    hands: Hands,
    hand: str,
    rest: Pose,
    used: frozenset[str] = frozenset(),
    others_at: list[tuple[np.ndarray, np.ndarray]] | tuple = (),
) -> Skill:
    """A hand with nothing to do goes back to rest, out of the other arm's way; one holding
    something parks it in front of its own base, high up, unless the other hand's action
    works on it (e.g. pours into it): then it holds still.  A rest or park near where the
    other hands' actions work (`others_at`) is moved aside."""
    ref = hands.reference[hand]
    if hands.holds[hand] is not None and hands.holds[hand].obj in used:
        return
    if hands.holds[hand] is not None:
        held = hands.reference_object(hand)
        if _serving(hands, hands.holds[hand].obj, held):
            return  # held out to the human: parked, it would be taken back (servewater 8)
        base = arm_base(hands.scene, hand)
        # In front of its own base, well clear of the middle where the other hand works.
        middle = cell_middle_y(hands.scene)
        side_y = middle + (base[1] - middle) * PARK_SIDE if len(hands.world.hands) == 2 else base[1]
        park = np.array([base[0] + PARK_FORWARD, side_y, hands.scene.table.height + PARK_Z])
        if hands.holds[hand].side:
            park = _side_park(hands, hand, park)
        park += _aside(hands, hand, park, others_at, held - ref.position)
        if _across_other_hand(hands, hand, held, park):
            return  # crossed with the other hand: the way to the park runs through it
        if np.linalg.norm(park - held) > 0.02:
            yield from hands.carry(hand, park)
        return
    aside = _aside(hands, hand, rest.position, others_at, rotation=rest.rotation)
    rest = Pose(rest.position + aside, rest.rotation)
    if np.linalg.norm(ref.position - rest.position) > 0.02:
        if ref.position[2] < rest.position[2] - 0.1:
            yield hands.move(hand, Pose(ref.position + [0, 0, 0.08], ref.rotation), SPEED_FREE)
        yield hands.move(hand, rest, SPEED_FREE)


def _aside(
    hands: Hands,
    hand: str,
    at: np.ndarray,
    others_at: list[tuple[np.ndarray, np.ndarray]] | tuple,
    held_off: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
) -> np.ndarray:
    """The offset (along y) that takes an idle hand's rest, or its held object's park, at
    `at` KEEP_CLEAR from where the other hands work (`others_at`: each a working arm's base
    and a place its action works at: its arm lies between them): the smallest that does and
    that the arm reaches, the hand turned as `rotation` (`held_off`: from the hand to what
    it holds); else the one farthest from them; none when `at` is clear already.  With
    neighbours 0.6 m apart the rest of one lay where the other took a block (dual-nicol
    stackblock-8x2 seed 5)."""

    def room(offset: np.ndarray) -> float:
        spot = (at + offset)[:2]
        return min(
            (_distance_to_segment(spot, base[:2], p[:2]) for base, p in others_at), default=1.0
        )

    none = np.zeros(3)
    if room(none) >= KEEP_CLEAR:
        return none
    rotation = hands.reference[hand].rotation if rotation is None else rotation
    best, best_room = none, room(none)
    for dy in CLEAR_OFFSETS:
        offset = np.array([0.0, dy, 0.0])
        hand_at = at + offset - (none if held_off is None else held_off)
        clear = room(offset)
        if clear <= best_room or not hands.reachable(hand, Pose(hand_at, rotation)):
            continue
        if clear >= KEEP_CLEAR:
            return offset
        best, best_room = offset, clear
    return best


# A cup held from the side is parked lower, or further out, where the level hand (pointing
# away from the base) does not reach the park (servewater 1: 3 to 5 cm short of it).
SIDE_PARK_LOWER = (0.0, 0.06, 0.1)
SIDE_PARK_FURTHER = (0.0, 0.1)


def _side_park(hands: Hands, hand: str, park: np.ndarray) -> np.ndarray:
    """Of the parks near `park` for the cup the hand holds level, the first the arm reaches,
    with the hand turned as a carry there turns it."""
    base = arm_base(hands.scene, hand)
    now = hands.object_pose(hands.holds[hand].obj)
    for further in SIDE_PARK_FURTHER:
        for lower in SIDE_PARK_LOWER:
            at = park + [further, 0.0, -lower]
            turn = _wrapped(_azimuth(at[:2] - base[:2]) - _azimuth(now.position[:2] - base[:2]))
            upright = rotation_about(np.array([0.0, 0.0, 1.0]), turn) @ _upright(now.rotation)
            if hands.reachable(hand, hands.hand_for_object(hand, Pose(at, upright))):
                return at
    return park


def _across_other_hand(hands: Hands, hand: str, held: np.ndarray, park: np.ndarray) -> bool:
    """Whether another hand is between the held object and its park, sideways (y): the hands
    are crossed, e.g. each took a cup at the handover point on the other's side (servewater
    1: parked, the left hand's cup went through the right hand)."""
    low, high = sorted((held[1], park[1]))
    return any(
        low < pose.position[1] < high for other, pose in hands.reference.items() if other != hand
    )


def _serving(hands: Hands, name: str, bottom: np.ndarray) -> bool:
    """Whether a held object (its bottom at `bottom`) is held out at a serve point."""
    middle = bottom + [0, 0, hands.world.shapes[name].height / 2]
    return any(
        point.kind == PointKind.SERVE
        and np.linalg.norm(middle - [point.position.x, point.position.y, point.position.z])
        < SERVED_NEAR
        for point in hands.scene.points
    )


# ---- which motion an action is ------------------------------------------------------------

# How many arguments each skill takes (the joint skills: with their two hands first).
SKILL_ARGS = {
    "grasp": 4,
    "move_to": 6,
    "release": 4,
    "push": 6,
    "pour": 4,
    "move_above": 6,
    "place": 4,
    "place_in": 4,
    "co_hold": 5,  # the two hands first, then what co_hold takes
    "co_move_to": 7,
}
JOINT = ("co_hold", "co_move_to")
LET_GO = ("release", "place", "place_in", "pour")
# Plans for the domain before hands were objects name no hands in a joint skill.
HANDLESS_JOINT_ARGS = {"co_hold": 3, "co_move_to": 5}


def joint_args(action: PlanAction) -> tuple[str, ...]:
    """A joint skill's arguments after its two hands: (object, point, area, ...)."""
    if len(action.args) == HANDLESS_JOINT_ARGS[action.action]:
        return action.args
    return action.args[2:]


def arguments_fit(action: PlanAction) -> bool:
    n = len(action.args)
    return n == SKILL_ARGS[action.action] or n == HANDLESS_JOINT_ARGS.get(action.action)


def skill_for(
    hands: Hands,
    action: PlanAction,
    hand: str,
    side: bool = False,
    bring_to: tuple[str, ...] = (),
) -> Skill:
    """The motion of `hand` for its part of the action; `side`: a grasp from the side;
    `bring_to`: for a grasp, the points the hand is going to bring the object to."""
    a = action.args
    match action.action:
        case "grasp":
            return grasp(hands, hand, a[1], side, bring_to)
        case "move_to":
            return move_to(hands, hand, a[1], a[4])
        case "release":
            return release(hands, hand, a[1], a[2])
        case "push":
            return push(hands, hand, a[1], a[4])
        case "pour":
            return pour(hands, hand, a[1], a[2])
        case "move_above":
            return move_above(hands, hand, a[1], a[2])
        case "place":
            return place(hands, hand, a[1], a[2])
        case "place_in":
            return place_in(hands, hand, a[1], a[2])
        case "co_hold":
            partner = next(h for h in action.hands if h != hand)
            return co_hold(hands, hand, partner, joint_args(action)[0])
        case "co_move_to":
            return co_move_to(hands, hand, joint_args(action)[0], joint_args(action)[3])
    raise InputError(f"the plan has an action {action.action!r} that the domain lacks")


def objects_of(action: PlanAction) -> tuple[str, ...]:
    """The objects an action may touch: contact with anything else is unplanned."""
    a = action.args
    if action.action in JOINT:
        return (joint_args(action)[0],)
    if action.action in ("pour", "move_above", "place", "place_in"):
        return (a[1], a[2])
    return (a[1],)


def _held_until_poured_into(plan: ParallelPlan) -> list[tuple[int, str, int]]:
    """(grasp step, hand, pour step) for each grasp of a cup that another hand pours into
    before this hand lets it go."""
    found = []
    for t, step in enumerate(plan.steps):
        for action in step:
            if action.action != "grasp":
                continue
            hand, cup = action.hands[0], action.args[1]
            for u, later in enumerate(plan.steps[t + 1 :], start=t + 1):
                if any(a.action == "pour" and a.args[2] == cup for a in later):
                    found.append((t, hand, u))
                    break
                if any(hand in a.hands and cup in a.args and a.action in LET_GO for a in later):
                    break  # this hand lets it go first
    return found


def brought_to(plan: ParallelPlan) -> dict[tuple[int, str], tuple[str, ...]]:
    """Per grasp (step, hand): the points the hand moves the object to (`move_to`) before it
    lets it go."""
    found: dict[tuple[int, str], tuple[str, ...]] = {}
    for t, step in enumerate(plan.steps):
        for action in step:
            if action.action != "grasp":
                continue
            hand, obj = action.hands[0], action.args[1]
            points: list[str] = []
            for later in plan.steps[t + 1 :]:
                mine = [a for a in later if hand in a.hands and obj in a.args]
                points += [a.args[4] for a in mine if a.action == "move_to"]
                if any(a.action in LET_GO for a in mine):
                    break
            found[(t, hand)] = tuple(points)
    return found


def side_grasps(plan: ParallelPlan) -> frozenset[tuple[int, str]]:
    """The grasps (step, hand) of a cup that another hand pours into before this hand lets it
    go: held from above, the hand would be over the cup's mouth."""
    return frozenset((t, hand) for t, hand, _ in _held_until_poured_into(plan))


def kept_for_pour(plan: ParallelPlan) -> frozenset[tuple[int, str]]:
    """The steps (step, hand) in which a hand idles holding a cup that the other hand pours
    into in a later step, before this hand lets it go: it holds the cup still where the plan
    has it rather than parking it in front of its own base, from where it would have to come
    back across the other arm, or be poured into out of that arm's reach (servewater 1)."""
    return frozenset(
        (k, hand) for t, hand, u in _held_until_poured_into(plan) for k in range(t + 1, u)
    )
