"""Clauses: the instruction cut at 'and', 'then', commas and full stops, each read for the
request it makes.

Clauses that only name blocks (and points, and the person) with no other verb than a
building one form a tower description, read as a whole by `towers`.  Every other clause
is read by its main verb and the roles of the things it names: what is moved (the theme),
where to (after 'to', 'into', 'on' ...), from where ('from', 'out of'), with what ('with'),
by which hands, and for whom.  The destination decides what a plain "put" asks for.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from llmmap.errors import TranslationError
from llmmap.problem.reader import goals as G
from llmmap.problem.reader import words as W
from llmmap.problem.reader.references import Item, Ref, RefKind, SceneWords, quoted
from llmmap.problem.reader.towers import TOWER_WORDS

READS = (
    "X on Y; X in Y; towers (X on Y on Z, top to bottom, bottom up, first ... then ...); "
    "pour or fill A into B; give, hand, serve or bring X to the person; put X back, or store X "
    "on a point; push or slide X to an area or point; lift or hold X (with both hands, or the "
    "left or right hand); put X in an area -- joined by 'and', 'then', commas or sentences"
)


def cannot_read(words: Sequence[str]) -> TranslationError:
    return TranslationError(f"could not place: {quoted(words)}; the reader reads: {READS}")


# ---- cutting the instruction ------------------------------------------------------------


def _is_break(item: Item) -> bool:
    return isinstance(item, str) and (item in W.CLAUSE_BREAKS or item in W.SENTENCE_ENDS)


def pieces(items: Sequence[Item]) -> list[tuple[int, int]]:
    """The spans of the clauses between breaks, breaks left out."""
    spans, start = [], 0
    for i, item in enumerate([*items, "."]):
        if _is_break(item):
            if i > start:
                spans.append((start, i))
            start = i + 1
    return spans


def split_towers(items: Sequence[Item], sw: SceneWords) -> tuple[list[list[Item]], list[Item]]:
    """Return the tower descriptions (runs of block-only clauses) and the other items."""
    blocks_named = sum(_block_ref(i, sw) for i in items)
    kinds: list[tuple[tuple[int, int], str]] = []
    for span in pieces(items):
        clause = items[span[0] : span[1]]
        kind = _clause_kind(clause, sw, blocks_named)
        if kind == "tower" and not _verbs(clause) and kinds and kinds[-1][1] == "other":
            between = items[kinds[-1][0][1] : span[0]]
            if not any(w in W.SENTENCE_ENDS for w in between if isinstance(w, str)):
                kind = "other"  # "move the cup to the plate, the block to the mat"
        kinds.append((span, kind))
    towers: list[list[Item]] = []
    rest: list[Item] = list(items)
    run: list[tuple[tuple[int, int], str]] = []
    for span, kind in [*kinds, ((len(items), len(items)), "other")]:
        if kind != "other":
            run.append((span, kind))
            continue
        if any(k == "tower" for _, k in run):
            start, end = run[0][0][0], run[-1][0][1]
            _refuse_unknown_after_relations(items[start:end], sw)
            towers.append(list(items[start:end]))
            # Full stops keep the clauses around it apart; its verb stays for a list that goes
            # on after it: "put the block on the mat, the cup on the plate".
            verbs = _verbs(items[start:end])
            rest[start:end] = ["."] * (end - start - 1) + (verbs[:1] or ["."])
        run = []
    return towers, rest


_RELATIONS = W.DESTINATION_PREPS | W.word_set("under below beneath underneath above")


def _refuse_unknown_after_relations(items: Sequence[Item], sw: SceneWords) -> None:
    """'the red block over the florp': an unknown word where a block or point should be."""
    for i, item in enumerate(items):
        if not (isinstance(item, str) and item in _RELATIONS):
            continue
        after = [w for w in items[i + 1 : i + 3] if w not in ("the", "a", "an")]
        word = after[0] if after else None
        if isinstance(word, str) and word.isalpha() and word not in sw.known | TOWER_WORDS:
            raise cannot_read([word])


def _block_ref(item: Item, sw: SceneWords) -> bool:
    return (
        isinstance(item, Ref)
        and item.kind is RefKind.OBJECT
        and all(sw.obj(n).kind == "block" for n in item.names)
    )


def _clause_kind(clause: Sequence[Item], sw: SceneWords, blocks_named: int) -> str:
    """'tower' (blocks only, built), 'neutral' (names nothing, asks nothing) or 'other'."""
    words = {w for w in clause if isinstance(w, str)}
    if words & (W.VERBS - W.TOWER_VERBS) or words & W.BACK_WORDS:
        return "other"
    tower = bool(words & W.PILE_NOUNS)
    for i, item in enumerate(clause):
        if isinstance(item, str):
            continue
        if item.kind is RefKind.OBJECT:
            if not _block_ref(item, sw):
                return "other"
            tower = True
        elif item.kind is RefKind.POINT:
            if not all(sw.point(n).releasable for n in item.names):
                return "other"
        elif item.kind is RefKind.AREA:
            # "white in the middle" of a pile of three, not the middle of the table
            pile_middle = item.words == ("the", "middle") and clause[i - 1 : i] == ["in"]
            if not (pile_middle and blocks_named >= 3):
                return "other"
        elif item.kind is not RefKind.PERSON:
            return "other"
    return "tower" if tower else "neutral"


def clauses(items: Sequence[Item]) -> list[list[Item]]:
    """Cut at breaks; a piece without a verb belongs to the clause before it (a list goes on:
    'put the apple, and the pear, in the bowl'), or at a sentence's start to the one after."""
    out: list[list[Item]] = []
    piece: list[Item] = []
    joiner: list[Item] = []  # the break before the piece, kept where a list goes on
    sentence_start = True
    for item in [*items, "."]:
        if not _is_break(item):
            piece.append(item)
            continue
        if piece:
            _place_piece(out, joiner, piece, sentence_start)
            sentence_start, joiner = False, []
        piece = []
        joiner.append(item)
        if item in W.SENTENCE_ENDS:
            sentence_start, joiner = True, []
    return [c for c in out if c]


def _place_piece(
    out: list[list[Item]], joiner: list[Item], piece: list[Item], sentence_start: bool
) -> None:
    if out and not _verbs(out[-1]) and _verbs(piece) and not sentence_start:
        out[-1] += piece  # the subject before: "the blue cup, it goes back to the box"
    elif out and _verbs(out[-1]) and _is_ellipsis(piece):
        out.append(_ellipsis(out[-1], piece))
    elif _verbs(piece) or not out or sentence_start:
        out.append(piece)
    elif (
        _verbs(out[-1])
        and _has_destination(out[-1])
        and _has_destination(piece)
        and isinstance(piece[0], Ref)
    ):
        # "put the cup on the mat, the block on the plate": the same verb again
        out.append([_verbs(out[-1])[0], *piece])
    else:
        out[-1] += [*joiner, *piece]


_ELLIPSIS = W.word_set("too also well so does do likewise")


def _is_ellipsis(piece: Sequence[Item]) -> bool:
    """'so does the banana', 'the apple too', 'the pear as well'."""
    words = [w for w in piece if isinstance(w, str)]
    refs = [r for r in piece if isinstance(r, Ref)]
    return (
        bool(refs)
        and bool(words)
        and set(words) <= _ELLIPSIS | {"as"}
        and (
            words[-1] in ("too", "also", "well", "likewise")
            or words[:2] in (["so", "does"], ["so", "do"])
        )
    )


def _ellipsis(previous: Sequence[Item], piece: Sequence[Item]) -> list[Item]:
    """The clause before, said again of the things in the piece."""
    refs = [r for r in piece if isinstance(r, Ref)]
    verb = _verbs(previous)[0]
    start = next(
        (i for i, w in enumerate(previous) if isinstance(w, str) and w in _PREPS), len(previous)
    )
    return [verb, *refs, *previous[start:]]


def _has_destination(clause: Sequence[Item]) -> bool:
    """Whether the clause says where to (or with which hands): 'the cup on the mat'."""
    return any(
        isinstance(a, str) and a in W.DESTINATION_PREPS and isinstance(b, Ref)
        for a, b in zip(clause, clause[1:], strict=False)
    ) or any(isinstance(r, Ref) and r.kind is RefKind.HANDS for r in clause)


def _verbs(clause: Sequence[Item]) -> list[str]:
    """The verbs of a clause; 'make sure' and 'let me' ask nothing themselves."""
    return [
        w
        for w, after in zip(clause, [*clause[1:], ""], strict=True)
        if isinstance(w, str) and w in W.VERBS and not (w == "make" and after == "sure")
    ]


# ---- reading one clause -----------------------------------------------------------------


@dataclass
class Roles:
    themes: list[Ref] = field(default_factory=list)
    destinations: list[tuple[str, Ref]] = field(default_factory=list)  # (preposition, ref)
    sources: list[Ref] = field(default_factory=list)
    contents: list[Ref] = field(default_factory=list)  # 'with the apple', 'with water'
    water_in: list[Ref] = field(default_factory=list)  # 'the water in the blue cup'
    hands: tuple[str, ...] | None = None
    recipient: bool = False
    back: bool = False
    unplaced: list[str] = field(default_factory=list)

    @property
    def destination(self) -> Ref | None:
        """Of several, the one said with 'to' ('the cup on the left to the right area')."""
        if not self.destinations:
            return None
        towards = [r for p, r in self.destinations if p in ("to", "into", "onto", "towards")]
        return (towards or [r for _, r in self.destinations])[-1]


_PREPS = W.DESTINATION_PREPS | W.SOURCE_PREPS | W.WITH_PREPS | {"for", "of", "front"}


def roles_of(clause: Sequence[Item], sw: SceneWords) -> Roles:
    roles, prep, previous, last_prep = Roles(), None, None, None
    verb = _main_verb(clause)
    after_verb = False
    for item in clause:
        after_verb |= item == verb
        if isinstance(item, str):
            if item in W.VERBS:
                prep = None  # "you to fill the cup": the cup comes after the verb
            elif item in W.BACK_WORDS:
                roles.back = True
            elif item in ("and", ",", "or") and isinstance(previous, Ref):
                prep = last_prep  # "with the apple and the pear": both go with "with"
            elif item in W.CLAUSE_BREAKS:
                prep = None  # "in the bowl first, then the apple": the apple is moved too
            elif item in _PREPS and not (item == "of" and prep in ("out", "top", "front")):
                prep = item
            elif item == "top" and prep == "on":
                prep = "onto"
            elif item.isalpha() and item not in sw.known and item not in TOWER_WORDS:
                roles.unplaced.append(item)
                if prep in W.DESTINATION_PREPS | W.SOURCE_PREPS:
                    raise cannot_read([item])
            continue
        if item.kind is RefKind.PERSON and not after_verb:
            prep = "subject"  # "the person wants ...": who asks, not who receives
        if (
            item.kind is RefKind.WATER
            and previous is not None
            and clause[clause.index(item) - 1] is previous
        ):
            _unassign(roles, previous)  # "the blue cup's water": the cup holds it
            roles.water_in.append(previous)
        _assign(roles, item, prep, previous)
        prep, previous, last_prep = None, item, prep
    return roles


def _unassign(roles: Roles, ref: Ref) -> None:
    for refs in (roles.themes, roles.sources, roles.contents, roles.water_in):
        if ref in refs:
            refs.remove(ref)
    roles.destinations = [(p, r) for p, r in roles.destinations if r is not ref]


def _assign(roles: Roles, ref: Ref, prep: str | None, previous: Ref | None) -> None:
    if ref.kind is RefKind.HANDS:
        roles.hands = ref.names
    elif ref.kind is RefKind.PERSON:
        roles.recipient |= prep in (None, "to", "for", "towards", "toward", "with")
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


def _main_verb(clause: Sequence[Item]) -> str | None:
    """The verb that says the most: serve over pour over push over lift over put."""
    verbs = _verbs(clause)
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
    return [n for r in refs if r.kind is RefKind.OBJECT for n in r.names]


def _waters(refs: Sequence[Ref]) -> list[Ref]:
    return [r for r in refs if r.kind is RefKind.WATER]


def read_clause(clause: Sequence[Item], sw: SceneWords) -> list[G.Request]:
    roles = roles_of(clause, sw)
    verb = _main_verb(clause)
    if verb is None:
        if roles.unplaced:
            raise cannot_read(roles.unplaced)
        return []
    if verb in W.POUR_VERBS | W.FILL_VERBS or (_waters(roles.themes) and not roles.recipient):
        return _pour(roles, sw, fills=verb in W.FILL_VERBS)
    if verb in W.SERVE_VERBS or roles.recipient:
        return _serve(roles, sw, verb)
    if verb in W.PUSH_VERBS:
        return _push(roles)
    if verb in W.LIFT_VERBS:
        return _lift(roles, verb)
    if verb in W.WANT_VERBS and not roles.destinations:
        return [*_water_asked(roles, sw), *(G.Wanted(n) for n in _objects(roles.themes))]
    return _put(roles, sw, verb)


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
    elif not targets and len(themes) == 1 and not themes[0].pronoun:
        targets = [n for n in themes[0].names if n not in sources]  # "pour the yellow cup full"
    source = sources[0] if sources else None
    return [G.Fill(t, source) for t in dict.fromkeys(targets)] or [G.Fill(None, source)]


def _serve(roles: Roles, sw: SceneWords, verb: str) -> list[G.Request]:
    """Serve X; 'X in Y' or 'Y with X in it' serves the container Y with X in it."""
    out = _water_asked(roles, sw)
    served = _objects(roles.themes)
    into = [n for _, r in roles.destinations if r.kind is RefKind.OBJECT for n in r.names]
    empty = [n for n in _objects(roles.water_in) if not sw.obj(n).has_water]
    containers = [n for n in into + served + empty if sw.obj(n).container]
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
    return [G.Lift(t, roles.hands) for t in things]


def _put(roles: Roles, sw: SceneWords, verb: str) -> list[G.Request]:
    """Put X where the destination says: a point, an area, into a container, onto a block."""
    things = _objects(roles.themes)
    goal = roles.destination
    if goal is None:
        if roles.back or verb in W.STORE_VERBS:
            return [G.PutBack(t) for t in things]
        if verb in W.BRING_VERBS:
            return [G.Serve(t) for t in things]  # "bring it over": to the person
        if verb in W.WANT_VERBS | {"take", "get", "grab", "is", "are", "be"} or not things:
            return []
        raise TranslationError(
            f"could not tell where to {verb} the {', '.join(things).replace('_', ' ')}"
        )
    out: list[G.Request] = []
    for thing in things:
        out += _put_one(thing, goal, sw, roles)
    for water in _waters(roles.themes):
        out.append(G.Fill(goal.names[0], water.names[0] if water.names else None))
    return out


def _put_one(thing: str, goal: Ref, sw: SceneWords, roles: Roles) -> list[G.Request]:
    if goal.kind is RefKind.POINT:
        return (
            [G.PutAt(thing, n) for n in goal.names[:1]]
            if len(goal.names) == 1 or not goal.plural
            else [G.PutAt(thing, goal.names[0])]
        )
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
