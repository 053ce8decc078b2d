"""Which actions may share a parallel step: `free` (the paper's rule) or `safe` (arms kept apart).

Under `free` two actions of different hands share a step when neither interferes with the
other.  `safe` adds the rule `arms-cross`: two hands working at once must stay apart along y,
in the order their arms are mounted, by at least a clearance.  An action works over a
y-interval: the y of every point it touches.  Those are the points it names (a move's target,
a push's target) and the place of every thing it names (where a grasped cup is, the block
below a move_above, the cup a pour tilts over), read off the state at the start of the step,
because a thing held above or resting on another shares that one's place.  A joint skill
occupies the hands it names and has no partner among them.  For hands i < j in mount order
(the robot's right first, y growing to its left) that do different actions, the lowest y of
j must exceed the highest y of i by at least the clearance.  Neighbouring hands are the
binding pairs; the others follow, and still hold when a hand between them is idle.

A rule is built from a scene (the pipeline does it) and handed to the planners and the
executor; a problem without a scene plans under `free`.  The rule lives outside STRIPS: a
PDDL planner reading the exported problem does not see it.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Mapping, Sequence
from typing import Literal

from pydantic import Field

from llmmap.pddl.grounding import GroundAction
from llmmap.pddl.model import Atom
from llmmap.problem.initial_state import spot_name
from llmmap.scene.camera import seen_in_cell
from llmmap.scene.model import Frozen, Scene

ParallelMode = Literal["safe", "free"]
PARALLEL_MODES: tuple[ParallelMode, ...] = ("safe", "free")
DEFAULT_MODE: ParallelMode = "safe"
# The least gap along y between the working intervals of two hands at work, in metres: the
# issue's starting value, to be set from what the simulator measures.
DEFAULT_CLEARANCE_M = 0.12
# Hands mounted along y from the robot's right to its left, when the scene names no mounts.
DEFAULT_HAND_ORDER = ("right", "left")
# The domain's facts of where a thing is: lying or held at a point; or resting on, or held
# right above, another thing, whose place it then shares.
AT_POINT = "object_at_point"
RESTS_ON = ("on", "above")
# Floating-point slack, so that a gap of exactly the clearance counts as enough everywhere.
_EPS = 1e-9


class HandWork(Frozen):
    """What one hand does in a step and the y-values of the points it works at."""

    hand: str
    action: str
    y: tuple[float, ...]

    def span(self) -> str:
        low, high = min(self.y), max(self.y)
        return f"y {low:+.3f}" if low == high else f"y {low:+.3f}..{high:+.3f}"


class Crossing(Frozen):
    """Two hands of one step that work closer than the clearance: `lower` is mounted to the
    right of `upper`, so its highest y must stay clear below the other's lowest."""

    lower: HandWork
    upper: HandWork
    clearance: float

    def __str__(self) -> str:
        gap = min(self.upper.y) - max(self.lower.y)
        return (
            f"the arms would cross: the {self.upper.hand} hand {self.upper.action} works at "
            f"{self.upper.span()} and the {self.lower.hand} hand {self.lower.action} at "
            f"{self.lower.span()}, a gap of {gap:+.3f} m where {self.clearance:g} m is needed"
        )


class ParallelRule(Frozen):
    """The step rule every planner and the executor apply: mode, the hands' mount order, the
    y of every point (objects' start spots included) and the things whose place counts."""

    mode: ParallelMode = "free"
    clearance: float = Field(default=DEFAULT_CLEARANCE_M, ge=0.0)
    hands: tuple[str, ...] = DEFAULT_HAND_ORDER  # mount order along y, the robot's right first
    y: dict[str, float] = Field(default_factory=dict)  # point name -> y in the scene's frame
    things: frozenset[str] = frozenset()  # the movable objects

    @classmethod
    def from_scene(
        cls, scene: Scene, mode: ParallelMode = DEFAULT_MODE, clearance: float = DEFAULT_CLEARANCE_M
    ) -> ParallelRule:
        """The rule for a scene: hands in the order of their mounts along y (the scene's robot
        cell), and an object's start point `<name>_spot` at the object's start position, or
        where the camera sees its box when a detector gave no position."""
        cell = scene.robot_cell
        y = {p.name: p.position.y for p in scene.points}
        y |= {
            spot_name(o.name): (o.position or seen_in_cell(o.bbox, cell)).y
            for o in scene.objects
        }
        mounts = sorted((h.mount.y, h.name) for h in cell.hands)
        hands = tuple(h for _, h in mounts) if len(mounts) > 1 else DEFAULT_HAND_ORDER
        things = frozenset(o.name for o in scene.objects)
        return cls(mode=mode, clearance=clearance, hands=hands, y=y, things=things)

    @property
    def safe(self) -> bool:
        """Whether steps must keep the arms apart (two hands at least, and mode safe)."""
        return self.mode == "safe" and len(self.hands) > 1

    def ordered_pairs(self) -> Iterable[tuple[str, str]]:
        """Every two hands (lower, upper) in mount order, neighbours first."""
        for apart in range(1, len(self.hands)):
            for i in range(len(self.hands) - apart):
                yield self.hands[i], self.hands[i + apart]

    def too_close(self, lower_y: float, upper_y: float) -> bool:
        """Whether a point of the lower-mounted hand and one of the upper are too close."""
        return upper_y - lower_y < self.clearance - _EPS

    def reach(self, action: GroundAction) -> tuple[frozenset[str], frozenset[str]]:
        """Return (points, things): the points an action works at whatever the state, and the
        things at whose current place it works.  A point the action names as where one of
        its things lies is that thing's place already, so it is left to the thing."""
        named = {a for a in action.args if a in self.things}
        lying = {f.args[1] for f in action.pre if f.predicate == AT_POINT and f.args[0] in named}
        # A thing held above or resting on another it names is at that one's place.
        over = {f.args[0] for f in action.pre if f.predicate in RESTS_ON and f.args[1] in named}
        points = frozenset(a for a in action.args if a in self.y and a not in lying)
        return points, frozenset(named - over)

    def work(self, action: GroundAction, places: Mapping[str, frozenset[str]]) -> tuple[float, ...]:
        """Return the sorted y-values of the points an action works at, given where things are."""
        points, things = self.reach(action)
        touched = set(points).union(*(places.get(t, frozenset()) for t in things))
        return tuple(sorted(self.y[p] for p in touched if p in self.y))

    def crossing(self, step: Sequence[GroundAction], state: frozenset[Atom]) -> Crossing | None:
        """Return the first two hands of a step whose arms come too close, or None (always
        None under `free`).  Positions are those at the start of the step."""
        if not self.safe or len(step) < 2:
            return None
        places = places_of(state)
        done: dict[str, tuple[int, HandWork]] = {}
        for i, action in enumerate(step):
            y = self.work(action, places)
            if y:
                for hand in action.hands:
                    done[hand] = (i, HandWork(hand=hand, action=str(action), y=y))
        for lower, upper in self.ordered_pairs():
            if lower in done and upper in done and done[lower][0] != done[upper][0]:
                low, up = done[lower][1], done[upper][1]
                if self.too_close(max(low.y), min(up.y)):
                    return Crossing(lower=low, upper=up, clearance=self.clearance)
        return None

    def pddl_note(self) -> str:
        """A PDDL comment saying which step rule the plan of this problem followed."""
        lines = [
            f"; Parallel steps: --parallel {self.mode}.",
            "; The arms-cross rule (two hands working at once keep apart along y by the",
            "; clearance, in mount order) lives outside STRIPS: it depends on the scene's",
            "; coordinates, which this problem does not hold, so a PDDL planner reading it plans",
            "; under the paper's free semantics.",
        ]
        if self.safe:
            lines.append(
                f"; Under safe: clearance {self.clearance:g} m, hands in mount order "
                f"{', '.join(self.hands)}."
            )
        return "\n".join(lines) + "\n"


FREE = ParallelRule()


def places_of(state: Iterable[Atom]) -> dict[str, frozenset[str]]:
    """Return the point(s) where each thing is: its own, or that of what it rests on or is
    held above, followed down."""
    at: dict[str, set[str]] = {}
    below: dict[str, set[str]] = {}
    for f in state:
        if f.predicate == AT_POINT and len(f.args) == 2:
            at.setdefault(f.args[0], set()).add(f.args[1])
        elif f.predicate in RESTS_ON and len(f.args) == 2:
            below.setdefault(f.args[0], set()).add(f.args[1])
    out: dict[str, frozenset[str]] = {}

    def place(thing: str, seen: frozenset[str]) -> frozenset[str]:
        if thing not in out:
            found = set(at.get(thing, ()))
            for other in below.get(thing, ()):
                if other not in seen:  # a cycle never holds in a reachable state
                    found |= place(other, seen | {thing})
            out[thing] = frozenset(found)
        return out[thing]

    for thing in {*at, *below}:
        place(thing, frozenset())
    return out


def add_parallel_argument(parser: argparse.ArgumentParser) -> None:
    """Add `--parallel safe|free`, the same on `plan`, `validate` and `bench`."""
    parser.add_argument(
        "--parallel",
        choices=PARALLEL_MODES,
        default=DEFAULT_MODE,
        help="safe (default): two hands at work keep their arms apart (rule arms-cross); "
        "free: the paper's semantics, any non-interfering actions share a step",
    )
