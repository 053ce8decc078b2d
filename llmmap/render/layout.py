"""Where each action of a plan goes in a picture, and what it is called there; no drawing here.

Lanes are numbered from the top: the plan's first hand (LEFT on NICOL) is lane 0, one lane per
hand in the plan's (the cell's) order.  Every hand has a colour of its own: `left` and `right`
keep the paper's Fig. 1 light blue and red, other hands take the next free colour of a palette.
"""

from __future__ import annotations

from dataclasses import dataclass

from llmmap.domain import bimanual_domain
from llmmap.plan.model import ParallelPlan, PlanAction
from llmmap.problem.initial_state import spot_name

HAND_FILL = {"left": "#b3d4f5", "right": "#f7b7b2"}
HAND_EDGE = {"left": "#2b6cb0", "right": "#c0392b"}
# (fill, edge) for hands of any other name, in the order they are handed out: the paper's two
# first, then colours apart from both and from the joint skills' purple.
PALETTE = (
    ("#b3d4f5", "#2b6cb0"),  # light blue
    ("#f7b7b2", "#c0392b"),  # red
    ("#b9e4c4", "#1e8449"),  # green
    ("#fbd3a4", "#ca6f1e"),  # orange
    ("#f9ef9f", "#9a7d0a"),  # yellow
    ("#aee6e6", "#148f8f"),  # teal
    ("#f5b9dc", "#b03a7a"),  # pink
    ("#d9c3a5", "#7e5109"),  # brown
)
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
    def segments(self) -> tuple[tuple[int, int], ...]:
        """The runs of neighbouring lanes the box covers, as (top, bottom): one run unless a
        joint skill's hands have another hand's lane between them, which it must not cover."""
        runs: list[tuple[int, int]] = []
        for lane in self.lanes:
            if runs and lane == runs[-1][1] + 1:
                runs[-1] = (runs[-1][0], lane)
            else:
                runs.append((lane, lane))
        return tuple(runs)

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


def _extra_colour(k: int) -> tuple[str, str]:
    """The k-th colour past the palette: hues spread by the golden angle, light fill, dark edge."""
    from colorsys import hls_to_rgb

    hue = (0.25 + 0.382 * k) % 1.0  # from lime on, a hue the palette leaves free

    def hex_of(lightness: float, saturation: float) -> str:
        r, g, b = hls_to_rgb(hue, lightness, saturation)
        return f"#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}"

    return hex_of(0.75, 0.65), hex_of(0.3, 0.7)


def hand_colours(hands: tuple[str, ...]) -> dict[str, tuple[str, str]]:
    """Return (fill, edge) per hand: `left` and `right` the paper's, the others in order the
    palette's free colours, then generated ones, so any number of hands get distinct colours."""
    fixed = {h: (HAND_FILL[h], HAND_EDGE[h]) for h in hands if h in HAND_FILL}
    free = iter([c for c in PALETTE if c not in fixed.values()])
    out, extra = {}, 0
    for h in hands:
        if h in fixed:
            out[h] = fixed[h]
            continue
        colour = next(free, None)
        if colour is None:
            colour, extra = _extra_colour(extra), extra + 1
        out[h] = colour
    return out


def colours(
    hands: tuple[str, ...], palette: dict[str, tuple[str, str]] | None = None
) -> tuple[str, str]:
    """Return (fill, edge) for an action done by these hands, by the plan's `hand_colours`."""
    if len(hands) > 1:
        return JOINT_FILL, JOINT_EDGE
    palette = hand_colours(hands) if palette is None else palette
    if len(hands) == 1 and hands[0] in palette:
        return palette[hands[0]]
    return OTHER_FILL, OTHER_EDGE


def lane_hands(plan: ParallelPlan) -> tuple[str, ...]:
    """The hands with a lane: the plan's, in its order, then any hand an action names that the
    plan does not list (a file written by hand), in the order they first act."""
    lanes = list(plan.hands)
    for action in plan.actions:
        lanes += [h for h in action.hands if h not in lanes]
    return tuple(lanes)


def in_cell_order(plan: ParallelPlan, cell_hands: tuple[str, ...]) -> ParallelPlan:
    """The plan with a lane for every hand of its cell, in the cell's order, when all of the
    plan's hands are the cell's (a plan file may list them otherwise, or only those acting)."""
    if plan.hands == cell_hands or not set(lane_hands(plan)) <= set(cell_hands):
        return plan
    return plan.model_copy(update={"hands": cell_hands})


def plan_boxes(plan: ParallelPlan) -> list[Box]:
    """Return a box per action, in the flattened numbering that `order` uses."""
    boxes = []
    hands = lane_hands(plan)
    palette = hand_colours(hands)
    all_lanes = tuple(range(len(hands)))
    for n, t, action in plan.numbered():
        lanes = tuple(sorted(hands.index(h) for h in action.hands))
        obj, detail = _object_and_detail(action)
        fill, edge = colours(action.hands, palette)
        boxes.append(Box(n, t, lanes or all_lanes, action.action, obj, detail, fill, edge))
    return boxes


def cross_hand_edges(plan: ParallelPlan) -> list[tuple[int, int]]:
    """Return the order edges between actions that share no hand: the ones a lane cannot show."""
    actions = plan.actions
    return [(a, b) for a, b in plan.order if not set(actions[a].hands) & set(actions[b].hands)]
