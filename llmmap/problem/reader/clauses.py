"""One clause, read for the request it makes.

A clause is read by its main verb and the roles of the things it names: what is moved (the
theme), where to (after 'to', 'into', 'on' ...), from where ('from', 'out of'), with what
('with', 'using'), by which hands, and for whom.  The destination decides what a plain "put"
asks for: a point, an area, into a container, onto a block, or to the person.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from llmmap.errors import TranslationError
from llmmap.problem.initial_state import spot_name
from llmmap.problem.reader import goals as G
from llmmap.problem.reader import words as W
from llmmap.problem.reader.references import Item, Ref, RefKind, SceneWords
from llmmap.problem.reader.segments import cannot_read, verbs_of
from llmmap.problem.reader.towers import TOWER_WORDS
from llmmap.scene.model import PointKind


@dataclass
class Roles:
    themes: list[Ref] = field(default_factory=list)
    destinations: list[tuple[str, Ref]] = field(default_factory=list)  # (preposition, ref)
    sources: list[Ref] = field(default_factory=list)
    contents: list[Ref] = field(default_factory=list)  # 'with the apple', 'with water'
    water_in: list[Ref] = field(default_factory=list)  # 'the water in the blue cup'
    hands: tuple[str, ...] | None = None
    pair: bool = False  # "with both hands" on a cell of more: the two that can
    recipient: bool = False
    handed_to: bool = False  # the person came after 'to': "lift it up to the user"
    for_person: bool = False  # "for me": who asks, unless nothing else says where
    person_subject: bool = False  # "the person should get the cup"
    back: bool = False
    unplaced: list[str] = field(default_factory=list)

    @property
    def destination(self) -> Ref | None:
        """Of several, the one said with 'to' ('the cup on the left to the right area')."""
        if not self.destinations:
            return None
        towards = [r for p, r in self.destinations if p in ("to", "into", "onto", "towards")]
        return (towards or [r for _, r in self.destinations])[-1]


def roles_of(clause: Sequence[Item], sw: SceneWords) -> Roles:
    """Walk the clause: each preposition gives the role of the thing named after it."""
    reader = _RoleReader(sw, main_verb(clause))
    for i, item in enumerate(clause):
        if isinstance(item, str):
            reader.word(item)
        else:
            reader.ref(item, follows_previous=i > 0 and clause[i - 1] is reader.previous)
    return reader.roles


class _RoleReader:
    def __init__(self, sw: SceneWords, verb: str | None) -> None:
        self.sw, self.verb = sw, verb
        self.roles = Roles()
        self.prep: str | None = None  # the preposition the next thing named comes after
        self.last_prep: str | None = None  # the one the thing named before came after
        self.previous: Ref | None = None
        self.after_verb = False
        self.has = False  # 'has' came after the thing named before: "the cup has water"
        self.last_word = ""

    def word(self, word: str) -> None:
        after_verb_word, self.last_word = self.last_word in W.VERBS, word
        self.after_verb |= word == self.verb
        # "the cup has water", "the yellow cup needs some water"
        self.has = word in W.HAVE_WORDS or (self.has and word in ("got", "some", "to", "be"))
        if word in W.VERBS:
            self.prep = None  # "you to fill the cup": the cup comes after the verb
        elif word in W.BACK_WORDS:
            self.roles.back = True
        elif word in ("and", ",", "or") and self.previous is not None:
            self.prep = self.last_prep  # "with the apple and the pear": both go with "with"
        elif word in W.CLAUSE_BREAKS or (word == "over" and after_verb_word):
            # "in the bowl first, then the apple": the apple is moved too; "hand over the
            # block": a particle, not a place
            self.prep = None
        elif word in W.ROLE_PREPS and not (word == "of" and self.prep in ("out", "top", "front")):
            self.prep = word
        elif word == "top" and self.prep == "on":
            self.prep = "onto"
        elif word.isalpha() and word not in self.sw.known and word not in TOWER_WORDS:
            self.roles.unplaced.append(word)
            if self.prep in W.DESTINATION_PREPS | W.SOURCE_PREPS:
                raise cannot_read([word])

    def ref(self, ref: Ref, follows_previous: bool) -> None:
        if ref.kind is RefKind.PERSON and not self.after_verb and self.prep is None:
            self.prep = "subject"  # "the person wants ...": who asks, not who receives
            self.roles.person_subject = True
        if (
            ref.kind is RefKind.WATER
            and self.previous is not None
            and (follows_previous or (self.has and self.previous.kind is RefKind.OBJECT))
        ):
            _unassign(self.roles, self.previous)  # "the blue cup's water": the cup holds it
            self.roles.water_in.append(self.previous)
        _assign(self.roles, ref, self.prep, self.previous)
        self.prep, self.previous, self.last_prep = None, ref, self.prep


def _unassign(roles: Roles, ref: Ref) -> None:
    for refs in (roles.themes, roles.sources, roles.contents, roles.water_in):
        if ref in refs:
            refs.remove(ref)
    roles.destinations = [(p, r) for p, r in roles.destinations if r is not ref]


def _assign(roles: Roles, ref: Ref, prep: str | None, previous: Ref | None) -> None:
    if ref.kind is RefKind.HANDS:
        # "with the middle arm and the right arm": every hand the clause names
        roles.hands = (*(roles.hands or ()), *ref.names) if ref.names else ref.names
        roles.pair |= ref.pair
    elif ref.kind is RefKind.PERSON:
        roles.recipient |= prep in (None, "to", "for", "towards", "toward", "with")
        roles.handed_to |= prep in ("to", "towards", "toward")
        roles.for_person |= prep == "for"
    elif (
        previous is not None
        and previous.kind is RefKind.WATER
        and prep in ("in", "of", "from", "inside", "out")
    ):
        roles.water_in.append(ref)
    elif prep in W.SOURCE_PREPS:
        roles.sources.append(ref)
    elif prep in W.WITH_PREPS:
        roles.contents.append(ref)
    elif prep in W.DESTINATION_PREPS or prep == "onto" or ref.kind in (RefKind.POINT, RefKind.AREA):
        roles.destinations.append((prep, ref))
    elif prep != "front":  # "in front of X" says where a point is, not what moves
        roles.themes.append(ref)


_AGAIN = W.word_set("too also as well again likewise")
_BARE_PLACES = W.word_set("in into inside on onto there")


def with_places(clauses: Sequence[list[Item]], sw: SceneWords) -> list[list[Item]]:
    """'Put the apple in the bowl, then put the banana in as well': a place word with nothing
    after it is the place named last."""
    out: list[list[Item]] = []
    last: Ref | None = None
    for clause in clauses:
        at = _bare_place(clause)
        if at is not None and last is not None:
            clause = [
                *clause[:at],
                *(["to"] if clause[at - 1] == "there" else []),
                last,
                *clause[at:],
            ]
        out.append(clause)
        last = roles_of(clause, sw).destination or last
    return out


def _bare_place(clause: Sequence[Item]) -> int | None:
    """Where the place goes in a clause that ends on 'in', 'on' or 'there' (and 'too')."""
    k = len(clause)
    while k and isinstance(clause[k - 1], str) and clause[k - 1] in _AGAIN:
        k -= 1
    end = clause[k - 1] if k else None
    return k if isinstance(end, str) and end in _BARE_PLACES else None


def main_verb(clause: Sequence[Item]) -> str | None:
    """The verb that says the most: serve over pour over push over lift over put."""
    verbs = verbs_of(clause)
    for group in (
        W.SERVE_VERBS,
        W.POUR_VERBS | W.FILL_VERBS,
        W.PUSH_VERBS,
        W.STORE_VERBS,
        W.LIFT_VERBS - {"keep"},
        W.WANT_VERBS,
        W.MOVE_VERBS | W.STACK_VERBS,
        {"keep"},
    ):
        for v in verbs:
            if v in group:
                return v
    return None


def _objects(refs: Sequence[Ref]) -> list[str]:
    for r in refs:
        r.check_count()
    return [n for r in refs if r.kind is RefKind.OBJECT for n in r.names]


def _waters(refs: Sequence[Ref]) -> list[Ref]:
    return [r for r in refs if r.kind is RefKind.WATER]


def _verb_and_roles(clause: Sequence[Item], sw: SceneWords) -> tuple[str | None, Roles]:
    roles = roles_of(clause, sw)
    verb = main_verb(clause)
    if roles.for_person and not roles.handed_to and roles.destinations:
        roles.recipient = False  # "put the apple in the bowl for me": put, politely
    if verb is None and roles.themes and (roles.destinations or roles.recipient):
        verb = "put"  # "apple in the bowl, please", "the yellow cup to the person"
    return verb, roles


def read_clause(clause: Sequence[Item], sw: SceneWords) -> list[G.Request]:
    verb, roles = _verb_and_roles(clause, sw)
    if verb is None:
        if roles.unplaced:
            raise cannot_read(roles.unplaced)
        return []
    said = {w for w in clause if isinstance(w, str)}
    if verb in _BE and "full" in said:  # "the yellow cup should be full"
        return _pour(roles, sw, fills=True)
    if verb in W.POUR_VERBS | W.FILL_VERBS or (_waters(roles.themes) and not roles.recipient):
        return _pour(roles, sw, fills=verb in W.FILL_VERBS)
    if roles.person_subject and verb in W.GRASP_VERBS | W.HOLD_VERBS | W.HAVE_WORDS:
        return [G.Serve(n) for n in _objects(roles.themes)]  # "the person should get it"
    if verb in _CONTAIN and _contents(roles, sw):
        return _contents(roles, sw)
    if roles.recipient and verb not in W.SERVE_VERBS and _held_for_person(clause, roles, sw, verb):
        return _lift(roles, verb)
    if verb in W.SERVE_VERBS or roles.recipient:
        return _serve(roles, sw, verb)
    if verb in W.PUSH_VERBS:
        return _push(roles)
    if verb in W.LIFT_VERBS or (roles.hands and not roles.destinations and verb in W.GRASP_VERBS):
        return _lift(roles, verb)  # "take the apple in your left hand"
    if verb in W.WANT_VERBS and not roles.destinations:
        return [*_water_asked(roles, sw), *(G.Wanted(n) for n in _objects(roles.themes))]
    return _put(roles, sw, verb)


_BE = W.word_set("is are be")
_CONTAIN = W.word_set("contain contains has have")


def _contents(roles: Roles, sw: SceneWords) -> list[G.Request]:
    """'The bowl should contain the apple and the banana': each in the container first named."""
    things = _objects(roles.themes)
    if len(things) < 2 or not sw.obj(things[0]).container:
        return []
    return [G.PutIn(t, things[0]) for t in things[1:]]


def _water_asked(roles: Roles, sw: SceneWords) -> list[G.Request]:
    """'water in the yellow cup', 'the water from the blue cup': a pour into or out of it."""
    out: list[G.Request] = []
    for ref in roles.water_in:
        for name in _objects([ref]):
            full = sw.obj(name).has_water
            out.append(G.Fill(None, name) if full else G.Fill(name, None))
    for water in _waters(roles.themes + roles.contents):
        out += [G.Fill(None, n) for n in water.names]
    if _waters(roles.themes + roles.contents) and not out:
        out.append(G.Fill(None, None))
    return out


def _pour(roles: Roles, sw: SceneWords, fills: bool) -> list[G.Request]:
    """Pour into the target from the source; 'fill X' makes X the target, and a cup with
    water that comes 'with' or 'using' is the source ('fill the yellow cup using the blue')."""
    themes = [r for r in roles.themes if r.kind is RefKind.OBJECT]
    asked = [r for r in _water_asked(roles, sw) if isinstance(r, G.Fill)]
    with_water = [n for n in _objects(roles.contents) if sw.obj(n).has_water]
    sources = with_water + _objects(roles.sources) + [r.source for r in asked if r.source]
    into = _objects([r for _, r in roles.destinations if r.kind is RefKind.OBJECT])
    targets = into + [r.target for r in asked if r.target]
    contents = [n for n in _objects(roles.contents) if n not in with_water]
    if fills and contents:  # "fill the bowl with the apple": the apple goes in
        return [G.PutIn(t, c) for c in _objects(themes) for t in contents]
    if fills:
        targets = _objects(themes) + targets
    elif not sources:
        sources = _objects([t for t in themes if not t.pronoun]) or _objects(themes)
    elif not targets and len(themes) == 1 and _may_be_target(themes[0], sw):
        # "pour the yellow cup full"; "the yellow cup needs water; pour it from the blue cup"
        targets = [n for n in themes[0].names if n not in sources]
    source = sources[0] if sources else None
    return [G.Fill(t, source) for t in dict.fromkeys(targets)] or [G.Fill(None, source)]


def _may_be_target(theme: Ref, sw: SceneWords) -> bool:
    """A thing named as what is poured, with a source named too, is poured into; 'it' only
    when it is an empty container (else 'it' may be the water)."""
    return not theme.pronoun or all(
        sw.obj(n).container and not sw.obj(n).has_water for n in theme.names
    )


def _serve(roles: Roles, sw: SceneWords, verb: str) -> list[G.Request]:
    """Serve X; 'X in Y' or 'Y with X in it' serves the container Y with X in it."""
    out = _water_asked(roles, sw)
    served = _objects(roles.themes)
    into = [n for _, r in roles.destinations if r.kind is RefKind.OBJECT for n in r.names]
    empty = [n for n in _objects(roles.water_in) if not sw.obj(n).has_water]
    containers = [n for n in into + served + empty if sw.obj(n).container]
    if not containers and not served and _waters(roles.themes):
        containers = _only_empty_cup(sw)  # "give the person water": in the empty cup
    contents = _objects(roles.contents) + [n for n in served if containers and n not in containers]
    if containers:
        for c in contents:
            out.append(G.PutIn(c, containers[0]))
        for ref in _waters(roles.themes + roles.contents):
            out.append(G.Fill(containers[0], ref.names[0] if ref.names else None))
        served = [containers[0]]
    elif roles.destinations and not roles.recipient:
        return _put(roles, sw, verb)
    if not served:
        raise TranslationError("could not tell what to hand to the person")
    return [*out, *(G.Serve(n) for n in served)]


def _held_for_person(clause: Sequence[Item], roles: Roles, sw: SceneWords, verb: str) -> bool:
    """'Hold the cup for me' is a lift ('hold it out for me' offers it); 'grab the cup for me'
    hands it over, but where the scene has no serve point to hand it over at, the thing is
    grasped and held."""
    if roles.destinations or roles.handed_to or _waters(roles.themes) or "out" in clause:
        return False
    if verb in W.HOLD_VERBS:
        return True
    return verb in W.GRASP_VERBS and not sw.scene.points_of(PointKind.SERVE)


def _only_empty_cup(sw: SceneWords) -> list[str]:
    empty = [o.name for o in sw.scene.objects if o.container and not o.bulky and not o.has_water]
    return empty if len(empty) == 1 else []


def _push(roles: Roles) -> list[G.Request]:
    goal = roles.destination
    things = _objects(roles.themes)
    if goal is None or not things:
        raise TranslationError("could not tell what to push where")
    if goal.kind is RefKind.AREA:
        return [G.ToArea(t, goal.names[0], pushed=True) for t in things]
    if goal.kind is RefKind.POINT:
        return [G.PutAt(t, goal.names[0], pushed=True) for t in things]
    raise TranslationError(f"could not push onto '{goal.text}': name an area or a point")


def _lift(roles: Roles, verb: str) -> list[G.Request]:
    things = _objects(roles.themes)
    if not things:
        raise TranslationError(f"could not tell what to {verb}")
    if roles.hands == () and not roles.pair and len(things) == 2:  # "one in each hand"
        return [G.Lift(t, None, each=True) for t in things]
    weak = verb in W.GRASP_VERBS and roles.hands is None and not roles.pair
    return [G.Lift(t, roles.hands or None, weak, pair=roles.pair) for t in things]


def _put(roles: Roles, sw: SceneWords, verb: str) -> list[G.Request]:
    """Put X where the destination says: a point, an area, into a container, onto a block."""
    things = _objects(roles.themes)
    goal = roles.destination
    _refuse_two_points(roles)
    containers = [t for t in things if sw.obj(t).container]
    if goal is None and len(containers) == 1 and _objects(roles.contents):
        # "load the bowl with the apple and the banana"
        return [G.PutIn(c, containers[0]) for c in _objects(roles.contents)]
    if goal is None:
        if roles.back or verb in W.STORE_VERBS:
            return [G.PutBack(t) for t in things]
        if verb in W.BRING_VERBS:
            return [G.Serve(t) for t in things]  # "bring it over": to the person
        if verb in W.GRASP_VERBS:
            return _lift(roles, verb)  # "take the blue cup": held, unless more is asked of it
        if verb in W.WANT_VERBS | {"is", "are", "be"} or not things:
            return []
        raise TranslationError(
            f"could not tell where to {verb} the {', '.join(things).replace('_', ' ')}"
        )
    out: list[G.Request] = []
    for thing in things:
        out += _put_one(thing, goal, sw)
    for water in _waters(roles.themes):
        out.append(G.Fill(goal.names[0], water.names[0] if water.names else None))
    return out


def _refuse_two_points(roles: Roles) -> None:
    """'Put the two cups on the cork mat and the wooden board': which goes where is unsaid."""
    points = [(p, r) for p, r in roles.destinations if r.kind is RefKind.POINT]
    if len({p for p, _ in points}) == 1 and len({r.names for _, r in points}) > 1:
        said = " and ".join(f"'{r.text}'" for _, r in points)
        raise TranslationError(f"could not tell which thing goes on {said}: say each in turn")


def _put_one(thing: str, goal: Ref, sw: SceneWords) -> list[G.Request]:
    if goal.kind is RefKind.POINT:
        # "put them back in their places": each in its own
        own = spot_name(thing)
        return [G.PutAt(thing, own if own in goal.names else goal.names[0])]
    if goal.kind is RefKind.AREA:
        return [G.ToArea(thing, goal.names[0])]
    if goal.kind is RefKind.OBJECT and len(goal.names) == 1:
        support = goal.names[0]
        if support == thing:
            return []  # "the bowl with the apple in it": the contents are read below
        if sw.obj(support).container:
            return [G.PutIn(thing, support)]
        return [G.PutOn(thing, support)]
    raise TranslationError(f"could not tell where '{goal.text}' is")
