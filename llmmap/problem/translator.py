"""The built-in translator: the goal from the instruction's words and the scene, by rules.

It reads nothing but the instruction and the scene, as an LLM writing the goal would: the
words say which task is asked for and which things take part, the scene says what those
things are called.  It is deterministic and errs loudly: words it cannot place, or things
the scene does not have, raise a TranslationError that names them.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import Enum

from llmmap.errors import TranslationError
from llmmap.pddl.model import Atom
from llmmap.scene.model import PointKind, Scene, SceneObject

_TOKEN = re.compile(r"[a-z]+|\d+|[,;:.!?]")


def _set(words: str) -> frozenset[str]:
    return frozenset(words.split())


def _alts(phrases: str) -> tuple[str, ...]:
    """Read 'on top | at the top' into its phrases."""
    return tuple(p.strip() for p in phrases.split("|"))


COLOURS = _set(
    "red yellow purple black green blue orange white pink brown grey gray cyan magenta violet "
    "gold golden silver beige navy teal maroon lime indigo crimson turquoise"
)
HUMAN_WORDS = _set("human person user him her them guest customer someone somebody")
_FAMILY_WORDS = {
    "servewater": _set("water pour pouring poured cup cups mug mugs glass glasses"),
    "servefruit": _set("apple apples banana bananas fruit fruits bowl"),
    "stackblock": _set(
        "block blocks cube cubes brick bricks tower towers pile piles stack stacks column"
    ),
}
# Words that may stand before "block" or "cup" without being a colour.
_MODIFIERS = _set(
    "the a an this that these those which each every all both any some its their my your other "
    "another same selected remaining given following chosen first second third last next final "
    "top bottom middle lowest highest upper lower single lone only small big large little tiny "
    "wooden toy plastic coloured colored different empty full filled water new of no two three "
    "four five six seven eight nine ten one"
)


def translate_goal(scene: Scene, instruction: str) -> tuple[Atom, ...]:
    """Return the goal atoms the instruction asks for, in the scene's names."""
    words = _TOKEN.findall(instruction.lower().replace("-", " "))
    family = _family(words, scene)
    if family == "servewater":
        return _servewater(scene, words)
    if family == "servefruit":
        return _servefruit(scene, words)
    return _stackblock(scene, words)


_SCENE_FAMILY = {"cup": "servewater", "fruit": "servefruit", "bowl": "servefruit"}


def _family(words: Sequence[str], scene: Scene) -> str:
    """Which task the words ask for; the scene decides only when the words name its things."""
    scores = {f: sum(w in vocab for w in words) for f, vocab in _FAMILY_WORDS.items()}
    best = max(scores.values())
    winners = [f for f, s in scores.items() if s == best]
    if best == 0:
        in_scene = {_SCENE_FAMILY.get(o.kind, "stackblock") for o in scene.objects}
        named = {w for o in scene.objects for w in (o.color, o.name, o.kind)} | {"tray"}
        if len(in_scene) == 1 and named & set(words):
            return in_scene.pop()
        alpha = [w for w in words if w.isalpha()]
        unknown = [w for w in alpha if w not in _KNOWN] or alpha
        raise TranslationError(
            "could not tell which task this asks for (serving water, serving fruit or "
            f"stacking blocks); could not place: {_quoted(unknown)}"
        )
    if len(winners) > 1:
        raise TranslationError(f"the instruction mixes tasks: {' and '.join(winners)}")
    return winners[0]


def _quoted(words: Iterable[str]) -> str:
    return ", ".join(f"'{w}'" for w in dict.fromkeys(words))


def _cannot_place(phrase: str, why: str) -> TranslationError:
    return TranslationError(f"could not place: '{phrase}' ({why})")


def _single_point(scene: Scene, kind: PointKind, what: str) -> str:
    points = scene.points_of(kind)
    if len(points) != 1:
        raise TranslationError(f"the scene has {len(points)} {what}s, expected exactly one")
    return points[0].name


def _colours(scene: Scene) -> frozenset[str]:
    return COLOURS | {o.color for o in scene.objects if o.color}


def _check_adjectives(words: Sequence[str], nouns: frozenset[str], known: frozenset[str]) -> None:
    """Reject 'the turquoise block': a word before the noun that is no colour we can place."""
    for i, w in enumerate(words):
        if w not in nouns or i == 0:
            continue
        before = words[i - 1]
        if w in ("one", "ones") and (i < 2 or words[i - 2] not in ("the", "a", "an")):
            continue
        if before.isalpha() and before not in known and before not in _MODIFIERS:
            raise _cannot_place(f"{before} {w}", "no such colour in the scene")


# ---- ServeWater --------------------------------------------------------------------------

_CUP_NOUNS = _set("cup cups mug mugs glass glasses")
_NOT_CUPS = _set("box point table tray bowl block")
_CLAUSE_BREAKS = _set(", ; : . ! ? and then after before once while")
_POUR = _set("pour pours pouring poured fill fills filling empty emptying transfer tip")
_STORE = _set("box store storage stored back away return shelf")
_SERVE = HUMAN_WORDS | _set("serve serving hand give bring deliver pass offer carry")
_FROM = _set("from of")
_INTO = _set("into in to")


def _clauses(words: Sequence[str]) -> list[list[str]]:
    out: list[list[str]] = [[]]
    for w in words:
        if w in _CLAUSE_BREAKS:
            out.append([])
        else:
            out[-1].append(w)
    return [c for c in out if c]


def _servewater(scene: Scene, words: Sequence[str]) -> tuple[Atom, ...]:
    cups = {o.color: o for o in scene.objects if o.kind == "cup" and o.color}
    if not cups:
        raise TranslationError("the instruction is about serving water, but the scene has no cups")
    _check_adjectives(words, _CUP_NOUNS, _colours(scene))
    roles: dict[str, SceneObject] = {}
    pours = stores = serves = False
    for clause in _clauses(words):
        named = _named_cups(clause, cups)
        if _POUR & set(clause):
            pours = True
            verb_fills = bool({"fill", "fills", "filling"} & set(clause))
            last = 0
            for pos, cup in named:
                role = _pour_role(clause[last:pos])
                last = pos + 1
                if role:
                    roles[role] = cup
                else:
                    roles.setdefault("target" if verb_fills else "source", cup)
        elif _STORE & set(clause):
            stores = True
            if named:
                roles["stored"] = named[-1][1]
        elif _SERVE & set(clause):
            serves = True
            if named:
                roles["served"] = named[-1][1]
    source, target = _pour_pair(cups, roles.get("source"), roles.get("target"))
    served = roles.get("served", target)
    # "serve water in the yellow cup" asks for a pour even without the verb.
    pours = pours or ("water" in words and serves and not served.has_water)
    if pours and not source.has_water:
        raise TranslationError(f"the {source.color} cup has no water to pour")
    if not (pours or stores or serves):
        raise TranslationError("could not tell what to do with the cups: no pour, store or serve")
    goal: list[Atom] = []
    if pours:
        goal.append(Atom("has_water", (target.name,)))
    if stores:
        store = _single_point(scene, PointKind.STORE, "store point")
        stored = roles.get("stored", source)
        goal += [Atom("object_at_point", (stored.name, store)), Atom("is_free", (stored.name,))]
    if serves:
        serve = _single_point(scene, PointKind.SERVE, "serve point")
        goal.append(Atom("object_at_point", (served.name, serve)))
    return tuple(goal)


def _named_cups(
    clause: Sequence[str], cups: dict[str, SceneObject]
) -> list[tuple[int, SceneObject]]:
    """Return the cups a clause names by colour, with the word position of each."""
    out = []
    for i, w in enumerate(clause):
        if w not in COLOURS and w not in cups:
            continue
        after = clause[i + 1] if i + 1 < len(clause) else ""
        if after in _CUP_NOUNS:
            if w not in cups:
                raise _cannot_place(f"{w} {after}", f"the scene's cups are {_listing(cups)}")
            out.append((i, cups[w]))
        elif w in cups and after not in _NOT_CUPS:
            out.append((i, cups[w]))
    return out


def _pour_role(before: Sequence[str]) -> str | None:
    """Return what the words before a cup make it: 'from X', 'the water in X', 'into X'."""
    for i in range(len(before) - 1, -1, -1):
        w = before[i]
        if w in _FROM or (w in ("in", "of") and i > 0 and before[i - 1] == "water"):
            return "source"
        if w in _INTO:
            return "target"
    return None


def _pour_pair(
    cups: dict[str, SceneObject], source: SceneObject | None, target: SceneObject | None
) -> tuple[SceneObject, SceneObject]:
    """Complete the pour from what the text named, then from which cup holds the water."""
    if source is None and target is None:
        full = [c for c in cups.values() if c.has_water]
        if len(full) != 1:
            raise TranslationError("could not tell which cup to pour from")
        source = full[0]
    if source is None or target is None:
        named = source or target
        others = [c for c in cups.values() if c is not named]
        if len(others) != 1:
            raise TranslationError(f"could not tell which cup goes with the {named.color} cup")
        source, target = (named, others[0]) if source else (others[0], named)
    if source is target:
        raise TranslationError(f"cannot pour the {source.color} cup into itself")
    return source, target


def _listing(things: Iterable[str]) -> str:
    return ", ".join(sorted(things)) or "none"


# ---- ServeFruit --------------------------------------------------------------------------

_FRUIT_WORDS = _set(
    "apple banana orange pear peach lemon lime plum kiwi mango cherry grape strawberry"
)


def _singular(word: str) -> str:
    for ending, repl in (("ies", "y"), ("es", "e"), ("s", "")):
        if word.endswith(ending) and word[: -len(ending)] + repl in _FRUIT_WORDS:
            return word[: -len(ending)] + repl
    return word


def _servefruit(scene: Scene, words: Sequence[str]) -> tuple[Atom, ...]:
    in_scene = {o.name: o for o in scene.objects if o.kind == "fruit"}
    fruit: set[str] = set()
    for w in words:
        base = _singular(w)
        if w in ("fruit", "fruits"):
            fruit |= set(in_scene)
        elif base in _FRUIT_WORDS:
            if base not in in_scene:
                raise _cannot_place(w, f"the scene's fruit: {_listing(in_scene)}")
            fruit.add(base)
    if not fruit:
        raise TranslationError("could not tell which fruit to serve")
    bowls = [o for o in scene.objects if o.kind == "bowl"]
    if len(bowls) != 1:
        raise TranslationError(f"the scene has {len(bowls)} bowls, expected exactly one")
    bowl = bowls[0].name
    goal = [Atom("on", (f, bowl)) for f in sorted(fruit)]
    if _SERVE & set(words):
        serve = _single_point(scene, PointKind.SERVE, "serve point")
        goal.append(Atom("object_at_point", (bowl, serve)))
        # Serving the bowl means both hands hold it up in front of the human.
        goal += [Atom("lifting", (bowl, hand)) for hand in ("left", "right")]
    return tuple(goal)


# ---- StackBlock --------------------------------------------------------------------------


class Sym(Enum):
    """What a word or phrase does in a description of piles."""

    COLOUR = "colour"
    NOUN = "noun"  # block, cube, one
    HARD = "hard"  # starts another pile: "another pile", "a second tower"
    SOFT = "soft"  # ends a sentence: a new pile unless the next block refers back
    COMMA = "comma"
    AND = "and"
    THEN = "then"  # the next block goes above
    UP = "up"  # "X under Y": Y above X
    DOWN = "down"  # "X over Y": X above Y
    ON_PREV = "on_prev"  # "on it", "on top of that": above the block named before
    BOTTOM = "bottom"  # "at the bottom"
    TOP = "top"  # "on top"
    BOTTOM_UP = "bottom_up"  # "from bottom to top": the list starts at the bottom
    TOP_DOWN = "top_down"
    TRAY = "tray"  # "on the tray"
    ALONE = "alone"  # "on its own": a pile of one
    WORD = "word"


_PILES = ("pile", "tower", "stack", "column")
_BLOCK_NOUNS = _set("block blocks cube cubes brick bricks one ones")
_PILE_OPENERS = _alts(
    "another | the other | a second | the second | second | the first | first | a | one | "
    "a single | a separate | a further"
)
_PHRASES: dict[Sym, Iterable[str]] = {
    Sym.HARD: (
        *(f"{a} {p}" for a in _PILE_OPENERS for p in _PILES),
        *(f"{p} {n}" for p in _PILES for n in ("one", "two", "1", "2")),
        *_alts(
            "another one | the other one | the other is | another of | another with | another is | "
            "next to it | next to that | beside it | beside that"
        ),
    ),
    Sym.SOFT: (";", ".", "!", "?"),
    Sym.COMMA: (",", ":"),
    Sym.AND: ("and", "plus"),
    Sym.THEN: _alts("then | and then | followed by | after that | next | and next | afterwards"),
    Sym.UP: _alts("under | below | beneath | underneath | supporting | topped with | topped by"),
    Sym.DOWN: _alts("over | on | on top of | above | atop | onto | upon | on to"),
    Sym.ON_PREV: tuple(
        f"{p} {r}"
        for p in _alts("on | onto | on top of | over | above | atop | upon")
        for r in _alts("it | that | this | the previous one | the last one | the one before")
    ),
    Sym.BOTTOM: (
        *_alts(
            "at the bottom | on the bottom | at the very bottom | as the base | as the bottom | "
            "at the base | as base | as the foundation"
        ),
        *(f"at the bottom of the {p}" for p in _PILES),
    ),
    Sym.TOP: (
        *_alts("on top | at the top | on the top | at the very top | as the top"),
        *(f"{a} the {p}" for a in ("on top of", "at the top of") for p in _PILES),
    ),
    Sym.BOTTOM_UP: _alts(
        "from bottom to top | bottom to top | from the bottom up | from the bottom to the top | "
        "bottom up | bottom first | starting from the bottom | starting at the bottom | "
        "from the base up | upwards | going up"
    ),
    Sym.TOP_DOWN: _alts(
        "from top to bottom | top to bottom | from the top down | from the top to the bottom | "
        "top down | top first | starting from the top | starting at the top | downwards | "
        "going down"
    ),
    Sym.TRAY: _alts("on the tray | onto the tray | in the tray | on to the tray | to the tray"),
    Sym.ALONE: _alts(
        "on its own | by itself | alone | separately | in its own pile | as its own pile | "
        "in a pile of its own | on a pile of its own | as a separate pile"
    ),
    Sym.NOUN: tuple(_BLOCK_NOUNS),
}
_TABLE = {tuple(p.split()): sym for sym, phrases in _PHRASES.items() for p in phrases}
_LONGEST = max(map(len, _TABLE))
_BREAKS = {Sym.COMMA, Sym.AND, Sym.THEN, Sym.SOFT, Sym.HARD}
_TRAY_GLUE = _set("goes go is sits placed put lies stays first directly straight")
_KNOWN = (
    frozenset(w for phrase in _TABLE for w in phrase)
    | COLOURS
    | _MODIFIERS
    | HUMAN_WORDS
    | frozenset(w for vocab in _FAMILY_WORDS.values() for w in vocab)
    | _set("tray table front right left in to for please make build put place set")
)


@dataclass(frozen=True)
class Tok:
    sym: Sym
    text: str


@dataclass
class Mention:
    """A block named by its colour, and what the words around it say about it."""

    at: int  # index in the symbol list
    colour: str
    on_prev: bool = False
    on_tray: bool = False
    alone: bool = False
    marks: set[Sym] = field(default_factory=set)


def _symbols(words: Sequence[str], colours: frozenset[str]) -> list[Tok]:
    out: list[Tok] = []
    i = 0
    while i < len(words):
        for n in range(min(_LONGEST, len(words) - i), 0, -1):
            sym = _TABLE.get(tuple(words[i : i + n]))
            if sym is not None:
                out.append(Tok(sym, " ".join(words[i : i + n])))
                i += n
                break
        else:
            out.append(Tok(Sym.COLOUR if words[i] in colours else Sym.WORD, words[i]))
            i += 1
    return out


def _stackblock(scene: Scene, words: Sequence[str]) -> tuple[Atom, ...]:
    blocks = {o.color: o.name for o in scene.objects if o.kind == "block" and o.color}
    if not blocks:
        raise TranslationError("the instruction is about stacking blocks, but the scene has none")
    colours = _colours(scene)
    _check_adjectives(words, _BLOCK_NOUNS, colours)
    toks = _symbols(words, colours)
    _check_relation_targets(toks)
    mentions = _mentions(toks)
    if not mentions:
        raise TranslationError("could not find any block colour in the instruction")
    missing = [m.colour for m in mentions if m.colour not in blocks]
    if missing:
        raise _cannot_place(f"{missing[0]} block", f"the scene's blocks are {_listing(blocks)}")
    piles = [_order(toks, group) for group in _group(toks, mentions)]
    used = [c for pile in piles for c in pile]
    twice = sorted({c for c in used if used.count(c) > 1})
    if twice:
        raise TranslationError(f"the {' and '.join(twice)} block(s) are named in two piles")
    tray = _single_point(scene, PointKind.TRAY, "tray")
    goal: list[Atom] = []
    for pile in ([blocks[c] for c in pile] for pile in piles):
        goal.append(Atom("object_at_point", (pile[0], tray)))
        goal += [Atom("on", (upper, lower)) for lower, upper in zip(pile, pile[1:], strict=False)]
        goal.append(Atom("is_free", (pile[-1],)))
    return tuple(goal)


def _check_relation_targets(toks: Sequence[Tok]) -> None:
    """Reject 'over the florp': an unknown word right where a block should be named."""
    for i, tok in enumerate(toks):
        if tok.sym not in (Sym.UP, Sym.DOWN):
            continue
        rest = [t for t in toks[i + 1 : i + 3] if t.text not in ("the", "a", "an")]
        if rest and rest[0].sym is Sym.WORD and rest[0].text not in _KNOWN:
            raise _cannot_place(rest[0].text, f"expected a block after '{tok.text}'")


def _mentions(toks: Sequence[Tok]) -> list[Mention]:
    """Find the colours and attach to each the markers of its clause."""
    mentions = [Mention(i, t.text) for i, t in enumerate(toks) if t.sym is Sym.COLOUR]
    by_at = {m.at: m for m in mentions}
    clause: list[int] = []
    for i, tok in enumerate([*toks, Tok(Sym.SOFT, "")]):
        if tok.sym in _BREAKS:
            _attach(toks, clause, mentions, by_at)
            clause = []
        else:
            clause.append(i)
    for i, tok in enumerate(toks):
        if tok.sym is Sym.TRAY:
            j = i - 1
            while j >= 0 and (toks[j].sym is Sym.NOUN or toks[j].text in _TRAY_GLUE):
                j -= 1
            if j in by_at:
                by_at[j].on_tray = True
    return mentions


def _attach(
    toks: Sequence[Tok], clause: list[int], mentions: list[Mention], by_at: dict[int, Mention]
) -> None:
    """Give each marker of a clause to the block before it there, else to the next block."""
    for i in clause:
        if toks[i].sym not in (Sym.ON_PREV, Sym.BOTTOM, Sym.TOP, Sym.ALONE):
            continue
        before = [by_at[j] for j in clause if j < i and j in by_at]
        after = [m for m in mentions if m.at > i]
        owner = before[-1] if before else (after[0] if after else None)
        if owner is None:
            continue
        if toks[i].sym is Sym.ON_PREV:
            owner.on_prev = True
        elif toks[i].sym is Sym.ALONE:
            owner.alone = True
        else:
            owner.marks.add(toks[i].sym)


def _relation(toks: Sequence[Tok], a: Mention, b: Mention) -> Sym | None:
    """How b stands to the block named before it: UP (above it), DOWN (below) or unknown."""
    if b.on_prev:
        return Sym.UP
    ops = [t.sym for t in toks[a.at + 1 : b.at] if t.sym in (Sym.UP, Sym.THEN, Sym.DOWN)]
    if not ops:
        return None
    return Sym.DOWN if ops[-1] is Sym.DOWN else Sym.UP


def _group(toks: Sequence[Tok], mentions: Sequence[Mention]) -> list[list[Mention]]:
    """Split the named blocks into piles at 'another pile', at full stops, and at 'on the tray'."""
    pairs = list(zip(mentions, mentions[1:], strict=False))
    gaps = [{t.sym for t in toks[a.at + 1 : b.at]} for a, b in pairs]
    several = (
        any(Sym.HARD in g for g in gaps)
        or any(m.alone for m in mentions)
        or any(t.text in ("piles", "towers", "stacks", "columns") for t in toks)
    )
    groups = [[mentions[0]]]
    for (a, b), gap in zip(pairs, gaps, strict=True):
        rel = _relation(toks, a, b)
        new = (
            Sym.HARD in gap
            or a.alone
            or b.alone
            or (Sym.SOFT in gap and not b.on_prev)
            or (several and b.on_tray and rel is not Sym.DOWN)
        )
        if new:
            groups.append([b])
        else:
            groups[-1].append(b)
    return groups


def _hints(toks: Sequence[Tok], start: int, end: int) -> set[Sym]:
    return {t.sym for t in toks[start:end] if t.sym in (Sym.BOTTOM_UP, Sym.TOP_DOWN)}


def _span(toks: Sequence[Tok], group: Sequence[Mention]) -> tuple[int, int]:
    """The words that belong to a pile: from the separator before it to the one after it."""
    start, end = group[0].at, group[-1].at
    while start > 0 and toks[start - 1].sym not in (Sym.HARD, Sym.SOFT):
        start -= 1
    while end < len(toks) and toks[end].sym not in (Sym.HARD, Sym.SOFT):
        end += 1
    return start, end


def _order(toks: Sequence[Tok], group: Sequence[Mention]) -> list[str]:
    """Return the pile's colours bottom first."""
    pairs: list[tuple[str, str]] = []  # (upper, lower)
    rels = []
    for a, b in zip(group, group[1:], strict=False):
        rel = _relation(toks, a, b)
        rels.append(rel)
        if rel is not None and a.colour != b.colour:
            pairs.append((b.colour, a.colour) if rel is Sym.UP else (a.colour, b.colour))
    names = list(dict.fromkeys(m.colour for m in group))
    bottom_up = _direction(toks, group, names, {r for r in rels if r is not None})
    related = {c for pair in pairs for c in pair}
    for x, y in zip(names, names[1:], strict=False):
        if not (x in related and y in related):
            pairs.append((y, x) if bottom_up else (x, y))
    pile = _chain(names, pairs)
    for m in group:
        bottom = Sym.BOTTOM in m.marks or (m.on_tray and m.colour == names[0])
        for end, said, at in (("bottom", bottom, pile[0]), ("top", Sym.TOP in m.marks, pile[-1])):
            if said and m.colour != at:
                raise TranslationError(
                    f"the {m.colour} block is said to be at the {end}, but the order given puts "
                    f"the {at} block there"
                )
    return pile


def _direction(
    toks: Sequence[Tok], group: Sequence[Mention], names: Sequence[str], rels: set[Sym]
) -> bool:
    """Whether a plain list of this pile runs from the bottom up."""
    if len(rels) == 1:
        return rels == {Sym.UP}
    marks: dict[str, set[Sym]] = {c: set() for c in names}
    for m in group:
        # "on the tray" after the first block says where the pile starts; after the last it
        # is said of the whole pile.
        tray = {Sym.BOTTOM} if m.on_tray and m.colour == names[0] else set()
        marks[m.colour] |= m.marks | tray
    first, last = marks[names[0]], marks[names[-1]]
    if Sym.BOTTOM in first or Sym.TOP in last:
        return True
    if Sym.TOP in first or Sym.BOTTOM in last:
        return False
    for hints in (_hints(toks, *_span(toks, group)), _hints(toks, 0, len(toks))):
        if len(hints) == 1:
            return hints == {Sym.BOTTOM_UP}
    return True  # people list a pile in the order it is built


def _chain(names: Sequence[str], pairs: Iterable[tuple[str, str]]) -> list[str]:
    above: dict[str, str] = {}
    below: dict[str, str] = {}
    for upper, lower in dict.fromkeys(pairs):
        if above.setdefault(lower, upper) != upper or below.setdefault(upper, lower) != lower:
            raise TranslationError(
                f"could not work out the order of the pile {', '.join(names)}: the {lower} block "
                f"is given two blocks on it, or the {upper} block two below it"
            )
    bottoms = [c for c in names if c not in below]
    if len(bottoms) != 1:
        raise TranslationError(f"could not work out the order of the pile {', '.join(names)}")
    pile = [bottoms[0]]
    while pile[-1] in above and len(pile) <= len(names):
        pile.append(above[pile[-1]])
    if sorted(pile) != sorted(names):
        raise TranslationError(f"could not work out the order of the pile {', '.join(names)}")
    return pile
