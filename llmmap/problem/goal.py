"""A goal given as PDDL (`--goal`), checked against the scene; and any goal in the scene's words.

The words are how the output shows "the goal as read", one line per condition, so that a
person sees what the writer understood before looking at the plan."""

from __future__ import annotations

from collections.abc import Sequence

from llmmap.domain import bimanual_domain
from llmmap.errors import InputError, PddlError
from llmmap.pddl.model import Atom, Domain
from llmmap.pddl.parser import parse_goal
from llmmap.problem.initial_state import scene_objects, spot_name
from llmmap.scene.model import PointKind, Scene, SceneObject

MAX_INSTRUCTION_CHARS = 2000
_ALLOWED_CONTROLS = frozenset("\n\t")  # lines and tabs of an instruction file are text


def check_instruction(instruction: str) -> str:
    """Return the instruction stripped; refuse an empty, overlong or control-laden one."""
    text = instruction.strip()
    if not text:
        raise InputError("the instruction is empty: say what the robot should do")
    if len(text) > MAX_INSTRUCTION_CHARS:
        raise InputError(
            f"the instruction has {len(text)} characters; at most {MAX_INSTRUCTION_CHARS}"
        )
    for i, c in enumerate(text):
        if (c < " " or "\x7f" <= c < "\xa0") and c not in _ALLOWED_CONTROLS:
            raise InputError(
                f"the instruction holds a control character (U+{ord(c):04X}) at character {i + 1}"
            )
    return text


def read_goal(scene: Scene, text: str, domain: Domain | None = None) -> tuple[Atom, ...]:
    """Parse a goal conjunction and check every atom against the domain and the scene."""
    domain = domain or bimanual_domain()
    try:
        goal = parse_goal(text)
    except PddlError as e:
        raise InputError(f"--goal is not a PDDL goal like (and (on a b) ...): {e}") from None
    if not goal:
        raise InputError("--goal is empty: give at least one condition")
    objects = {**domain.constants, **scene_objects(scene)}
    for atom in goal:
        _check_atom(domain, objects, atom)
    return goal


def _check_atom(domain: Domain, objects: dict[str, str], atom: Atom) -> None:
    pred = domain.predicates.get(atom.predicate)
    if pred is None:
        raise InputError(
            f"--goal {atom}: unknown predicate {atom.predicate!r}; the domain's predicates: "
            f"{', '.join(sorted(domain.predicates))}"
        )
    if len(atom.args) != pred.arity:
        names = " ".join(f"{p.name} - {p.type}" for p in pred.params)
        raise InputError(
            f"--goal {atom}: {atom.predicate} takes {pred.arity} arguments ({names}), "
            f"got {len(atom.args)}"
        )
    for arg, param in zip(atom.args, pred.params, strict=True):
        if arg in objects and domain.is_subtype(objects[arg], param.type):
            continue
        fitting = sorted(n for n, t in objects.items() if domain.is_subtype(t, param.type))
        what = f"has type {objects[arg]}" if arg in objects else "is not in the scene"
        raise InputError(
            f"--goal {atom}: {arg!r} {what}; {atom.predicate} needs {_a(param.type)} there, "
            f"and the scene has: {', '.join(fitting)}"
        )


def _a(noun: str) -> str:
    return f"{'an' if noun[0] in 'aeiou' else 'a'} {noun}"


# --- the goal in words ------------------------------------------------------------------


def object_words(o: SceneObject) -> str:
    """How a person names an object: its label, else its name read as words ('the red block',
    'the apple'), else, for a name with a number in it, its colour and kind."""
    if o.label:
        return o.label
    if any(c.isdigit() for c in o.name):
        return " ".join(filter(None, ("the", o.color, o.kind, f"({o.name})")))
    return "the " + o.name.replace("_", " ")


def goal_in_words(scene: Scene, goal: Sequence[Atom]) -> tuple[str, ...]:
    """One line per goal condition, in the scene's labels; both hands lifting one thing is one."""
    words = _Namer(scene)
    lifted: dict[str, list[str]] = {}
    for atom in goal:
        if atom.predicate == "lifting":
            lifted.setdefault(atom.args[0], []).append(atom.args[1])
    lines, said = [], set()
    hands = scene.robot_cell.hand_names
    for atom in goal:
        if atom.predicate == "lifting":
            thing = atom.args[0]
            if thing in said:
                continue
            said.add(thing)
            by = lifted[thing]
            if len(by) == len(hands) == 2 and set(by) == set(hands):
                lines.append(f"{words(thing)} is held up by both hands")
            elif len(by) == 2:  # two of more hands: say which two
                lines.append(f"{words(thing)} is held up by both {words(by[0])} and {words(by[1])}")
            else:
                held = " and ".join(words(h) for h in by)
                lines.append(f"{words(thing)} is held up by {held}")
            continue
        lines.append(_sentence(atom, words, scene))
    return tuple(lines)


class _Namer:
    """Words for every name of the problem: objects, points, start points, areas, hands."""

    def __init__(self, scene: Scene) -> None:
        cell = scene.robot_cell
        self.words = {o.name: object_words(o) for o in scene.objects}
        self.words |= {p.name: p.label for p in scene.points}
        self.words |= {
            spot_name(o.name): f"the start place of {object_words(o)}" for o in scene.objects
        }
        self.words |= {a.name: a.label for a in cell.areas}
        self.words |= {h.name: h.spoken for h in cell.hands}

    def __call__(self, name: str) -> str:
        return self.words.get(name, name)


def _sentence(atom: Atom, words: _Namer, scene: Scene) -> str:
    a = [words(x) for x in atom.args]
    containers = {o.name for o in scene.objects if o.container}
    serve = {p.name for p in scene.points_of(PointKind.SERVE)}
    match atom.predicate, atom.args:
        case "has_water", _:
            return f"{a[0]} holds water"
        case "on", (_, lower) if lower in containers:
            return f"{a[0]} is in {a[1]}"
        case "on", _:
            return f"{a[0]} rests on {a[1]}"
        case "above", _:
            return f"{a[0]} is held above {a[1]}"
        case "is_free", _:
            return f"{a[0]} is free: nothing on it, no hand holding it"
        case "object_at_point", (_, point) if point in serve:
            return f"{a[0]} is held out at {a[1]}"
        case "object_at_point", (thing, point) if point == spot_name(thing):
            return f"{a[0]} is back where it started"
        case "object_at_point", _:
            return f"{a[0]} is at {a[1]}"
        case "object_at_area", _:
            return f"{a[0]} is in {a[1]}"
    return f"{atom.predicate.replace('_', ' ')}: {', '.join(a)}"
