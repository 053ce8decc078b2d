"""Where each action of a plan goes in a picture, and what it is called there; no drawing here.

Lanes are numbered from the top: the plan's first hand (LEFT) is lane 0, as in the paper's
Fig. 1 where left-hand actions are light blue and right-hand ones red.
"""

from __future__ import annotations

from dataclasses import dataclass

from llmmap.domain import bimanual_domain
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.problem.initial_state import spot_name

HAND_FILL = {"left": "#b3d4f5", "right": "#f7b7b2"}
HAND_EDGE = {"left": "#2b6cb0", "right": "#c0392b"}
JOINT_FILL = "#d3b8e6"
JOINT_EDGE = "#6c3483"
OTHER_FILL = "#dddddd"
OTHER_EDGE = "#555555"


@dataclass(frozen=True)
class Box:
    """One action as a box: its number in `order`, its step, and the lanes it covers."""

    index: int
    step: int
    lanes: tuple[int, ...]
    skill: str
    obj: str | None
    detail: str | None
    fill: str
    edge: str

    @property
    def top(self) -> int:
        return min(self.lanes)

    @property
    def bottom(self) -> int:
        return max(self.lanes)

    @property
    def joint(self) -> bool:
        return len(self.lanes) > 1

    @property
    def label(self) -> str:
        """Skill, main object, and where it goes or is, one per line."""
        lines = [self.skill]
        if self.obj:
            lines.append(self.obj)
        if self.detail:
            lines.append(self.detail)
        return "\n".join(lines)


def _object_and_detail(action: PlanAction) -> tuple[str | None, str | None]:
    """Return the thing acted on, and where it goes ("→ tray") or where it is ("@ hand1")."""
    # The domain's parameter names say which argument is which, so labels follow the schema
    # rather than a guess at argument positions.
    schema = bimanual_domain().actions.get(action.action)
    if schema is None or len(schema.params) != len(action.args):
        rest = [a for a in action.args if a not in action.hands]
        return (rest[0] if rest else None), None
    objects = [a for p, a in zip(schema.params, action.args, strict=True) if p.type == "object"]
    named = {p.name: a for p, a in zip(schema.params, action.args, strict=True)}
    obj = objects[0] if objects else None
    goes_to = named.get("?to") or (objects[1] if len(objects) > 1 else None)
    if goes_to:
        return obj, f"→ {goes_to}"
    # Where a grasp or release happens is news only away from the object's starting spot.
    at = named.get("?p")
    if at and obj and at != spot_name(obj):
        return obj, f"@ {at}"
    return obj, None


def colours(hands: tuple[str, ...]) -> tuple[str, str]:
    """Return (fill, edge) for an action done by these hands."""
    if len(hands) > 1:
        return JOINT_FILL, JOINT_EDGE
    if len(hands) == 1 and hands[0] in HAND_FILL:
        return HAND_FILL[hands[0]], HAND_EDGE[hands[0]]
    return OTHER_FILL, OTHER_EDGE


def plan_boxes(plan: ParallelPlan) -> list[Box]:
    """Return a box per action, in the flattened numbering that `order` uses."""
    boxes = []
    all_lanes = tuple(range(len(plan.hands)))
    for n, t, action in plan.numbered():
        lanes = tuple(sorted(plan.hands.index(h) for h in action.hands if h in plan.hands))
        obj, detail = _object_and_detail(action)
        fill, edge = colours(action.hands)
        boxes.append(Box(n, t, lanes or all_lanes, action.action, obj, detail, fill, edge))
    return boxes


def cross_hand_edges(plan: ParallelPlan) -> list[tuple[int, int]]:
    """Return the order edges between actions that share no hand: the ones a lane cannot show."""
    actions = plan.actions
    return [(a, b) for a, b in plan.order if not set(actions[a].hands) & set(actions[b].hands)]
