"""Towers and piles: which blocks stand on which, bottom first, and on which point.

A tower description names blocks and says how they stand with order words: "X on Y on Z",
"from top to bottom: X, Y, Z", "bottom up", "first X, then Y", "X at the bottom", "on top",
"another pile", "by itself".  Each block is one symbol (the chunker has found it already),
each point a POINT symbol; the rest are phrases looked up in a table.  The order inside a
pile comes from the relations between neighbours, then from the direction words, and a
plain list is read in the order a person builds it: bottom first.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from enum import Enum

from llmmap.errors import TranslationError
from llmmap.problem.reader import words as W
from llmmap.problem.reader.references import Item, Ref, RefKind, listing
from llmmap.problem.reader.words import word_set


class Sym(Enum):
    """What a word or phrase does in a description of piles."""

    BLOCK = "block"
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
    POINT = "point"  # "on the tray": where the pile stands
    ALONE = "alone"  # "on its own": a pile of one
    APART = "apart"  # "next to them": the block starts a pile of its own beside the others
    PILED = "piled"  # "on top of each other": one pile, in the order named
    BESIDE = "beside"  # "next to the yellow block": no goal says where beside a thing is
    WORD = "word"


def _alts(phrases: str) -> tuple[str, ...]:
    """Read 'on top | at the top' into its phrases."""
    return tuple(p.strip() for p in phrases.split("|"))


_PILES = ("pile", "tower", "stack", "column")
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
            "one of | one with"
        ),
    ),
    Sym.APART: tuple(
        f"{p} {r}"
        for p in _alts("next to | beside | besides | alongside | by the side of")
        for r in _alts(
            "it | that | this | them | those | the pile | the tower | the stack | the others | "
            "the other blocks | the first pile | the first one | the first tower | "
            "the first stack | each other | one another"
        )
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
        *(f"at the bottom of {a} {p}" for a in ("the", "a", "the first", "a new") for p in _PILES),
    ),
    Sym.TOP: (
        *_alts("on top | at the top | on the top | at the very top | as the top"),
        *(
            f"{a} {d} {p}"
            for a in ("on top of", "at the top of")
            for d in ("the", "a")
            for p in _PILES
        ),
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
    Sym.ALONE: _alts(
        "on its own | by itself | alone | separately | in its own pile | as its own pile | "
        "in a pile of its own | on a pile of its own | as a separate pile"
    ),
    Sym.PILED: _alts(
        "on top of each other | on top of one another | one on top of the other | on each other | "
        "one on top of another | one on another | in one pile | in a single pile | in a pile | "
        "into one pile | into a pile | in one stack | into one stack | in a tower | into a tower"
    ),
    Sym.BESIDE: _alts("next to | beside | besides | alongside | near | behind | between"),
    Sym.NOUN: ("block", "blocks", "cube", "cubes", "brick", "bricks", "one", "ones"),
}
_TABLE = {tuple(p.split()): sym for sym, phrases in _PHRASES.items() for p in phrases}
_LONGEST = max(map(len, _TABLE))
_BREAKS = {Sym.COMMA, Sym.AND, Sym.THEN, Sym.SOFT, Sym.HARD}
_POINT_PREPS = ("on", "onto", "in", "into", "to", "at", "upon")
_POINT_GLUE = word_set("goes go is sits placed put lies stays first directly straight")
TOWER_WORDS = frozenset(w for phrase in _TABLE for w in phrase)


@dataclass(frozen=True)
class Tok:
    sym: Sym
    text: str  # the word, or the scene name of a block or point


@dataclass(frozen=True)
class Pile:
    blocks: tuple[str, ...]  # bottom first
    point: str | None  # where the bottom block stands, if the words say


@dataclass
class Mention:
    """A block, and what the words around it say about it."""

    at: int  # index in the symbol list
    block: str
    on_prev: bool = False
    point: str | None = None  # "X on the tray"
    point_at: int | None = None  # where in the symbols that point was said
    alone: bool = False
    apart: bool = False  # starts a pile beside the others ("put pink next to them")
    own: bool = False  # put on the point itself, side by side ("put X and Y on the tray")
    marks: set[Sym] = field(default_factory=set)


def said(name: str) -> str:
    return name.replace("_", " ")


def read_piles(items: Sequence[Item]) -> list[Pile]:
    """Return the piles a tower description asks for, each bottom first."""
    toks = symbols(items)
    apart = _each_apart(toks)
    if not _builds(toks) or apart:  # "put the two blocks in the middle on the tray": each
        toks = symbols(items, each=True)
    mentions = _mentions(toks)
    _refuse_unplaced_groups(items, mentions)
    _refuse_beside(toks)
    _stacked_after_all(toks, mentions)
    if not mentions:
        if any(isinstance(i, Ref) and i.kind is RefKind.OBJECT and i.plural for i in items):
            raise TranslationError(
                "say how the blocks stand, e.g. 'the red block on the blue block', or 'from "
                "bottom to top: red, blue, green'"
            )
        return []
    points = list(dict.fromkeys(t.text for t in toks if t.sym is Sym.POINT))
    shared = points[0] if len(points) == 1 else None
    if not _builds(toks) or apart:  # "put the red and the blue block on the tray": side by side
        nowhere = [said(m.block) for m in mentions if not (m.point or shared)]
        if nowhere:
            raise TranslationError(f"could not tell where to put the {', '.join(nowhere)}")
        return [Pile((m.block,), m.point or shared) for m in mentions]
    piles = _joined(_built(toks, mentions, shared))
    used = [b for pile in piles for b in pile.blocks]
    twice = sorted({said(b) for b in used if used.count(b) > 1})
    if twice:
        raise TranslationError(f"the {' and the '.join(twice)} are each named in two piles")
    return piles


def _each_apart(toks: Sequence[Tok]) -> bool:
    """'Put all four blocks on the tray, each one by itself': no single block is named, and
    the only order word says they stand apart."""
    syms = {t.sym for t in toks}
    return (
        Sym.BLOCK not in syms
        and bool(syms & {Sym.ALONE, Sym.APART})
        and not syms & (_ORDER_SYMS - {Sym.ALONE, Sym.APART})
    )


def _built(toks: Sequence[Tok], mentions: Sequence[Mention], shared: str | None) -> list[Pile]:
    """The piles, each on its own point, else on the one point said of the piles in general
    ("two piles on the tray: ..."), else beside the pile before ("next to it"). A point said
    of one block ("the purple block on the tray by itself") is its pile's only."""
    attached = {m.point_at for m in mentions}
    if not any(t.sym is Sym.POINT and i not in attached for i, t in enumerate(toks)):
        shared = None
    piles: list[Pile] = []
    for group in _group(toks, mentions):
        beside = piles[-1].point if piles and group[0].apart else None
        piles.append(Pile(tuple(_order(toks, group)), _pile_point(group) or shared or beside))
    return piles


def _stacked_after_all(toks: Sequence[Tok], mentions: Sequence[Mention]) -> None:
    """'Put red and yellow on the tray, with yellow on top of red': not side by side after
    all, but one pile on the point."""
    own = {m.block for m in mentions if m.own}
    for a, b in zip(mentions, mentions[1:], strict=False):
        rel = _relation(toks, a, b)
        if rel is not None and {a.block, b.block} <= own and not _only_then(toks, a, b):
            for m in mentions:
                if m.own:
                    m.own, m.point, m.point_at = False, None, None
            return


def _refuse_beside(toks: Sequence[Tok]) -> None:
    """'Put the red block next to the yellow block': a place beside a thing is no goal."""
    for tok, after in zip(toks, toks[1:], strict=False):
        if tok.sym is Sym.BESIDE and after.sym in (Sym.BLOCK, Sym.POINT):
            raise TranslationError(
                f"could not place: '{tok.text}' a block -- a goal puts a block on a block, on a "
                "point or in an area, not beside a thing (say 'on the tray', or 'next to them' "
                "for a pile beside the others on the same point)"
            )


def _refuse_unplaced_groups(items: Sequence[Item], mentions: Sequence[Mention]) -> None:
    """'Stack red on the tray and the rest next to it': a group of blocks none of which the
    description places one by one cannot be left out unsaid."""
    placed = {m.block for m in mentions}
    for item in items:
        if _is_blocks(item) and not item.pronoun and mentions and not placed & set(item.names):
            assert isinstance(item, Ref)
            raise TranslationError(
                f"say how the {listing([said(n) for n in item.names])} stand, e.g. 'the red "
                "block on the blue block', or 'from bottom to top: red, blue, green'"
            )


_ORDER_SYMS = {
    Sym.UP,
    Sym.DOWN,
    Sym.ON_PREV,
    Sym.THEN,
    Sym.BOTTOM,
    Sym.TOP,
    Sym.BOTTOM_UP,
    Sym.TOP_DOWN,
    Sym.HARD,
    Sym.ALONE,
    Sym.APART,
    Sym.PILED,
}
_BUILD_WORDS = set(W.STACK_VERBS) | {"pile", "piles", "tower", "towers", "stack", "stacks"}


def _builds(toks: Sequence[Tok]) -> bool:
    """Whether the words build piles (an order word, 'stack', 'tower'), not just put things
    down side by side."""
    return any(t.sym in _ORDER_SYMS or t.text in _BUILD_WORDS for t in toks)


def _joined(piles: list[Pile]) -> list[Pile]:
    """'Put red on yellow. Then put green on red.': a pile whose bottom is another's top
    goes on with it."""
    out: list[Pile] = []
    for pile in piles:
        for i, before in enumerate(out):
            if len(set(before.blocks) & set(pile.blocks)) != 1:
                continue
            if before.blocks[-1] == pile.blocks[0]:
                out[i] = Pile(before.blocks + pile.blocks[1:], before.point or pile.point)
                break
            if pile.blocks[-1] == before.blocks[0]:
                out[i] = Pile(pile.blocks + before.blocks[1:], pile.point or before.point)
                break
        else:
            out.append(pile)
    return out


def _pile_point(group: Sequence[Mention]) -> str | None:
    return next((m.point for m in group if m.point), None)


def symbols(items: Sequence[Item], each: bool = False) -> list[Tok]:
    """Blocks and points are one symbol each; words are read through the phrase table. With
    `each`, a phrase naming several blocks ("the two blocks") is each of them."""
    out: list[Tok] = []
    i = 0
    while i < len(items):
        item = items[i]
        if _is_block(item):
            out.append(Tok(Sym.BLOCK, item.names[0]))
            i += 1
            continue
        if each and _is_blocks(item):
            assert isinstance(item, Ref)
            item.check_count()
        if _is_moved_pronoun(items, i) or (each and _is_blocks(item)):
            # "take the red block and put it on the tray"
            assert isinstance(item, Ref)
            for k, name in enumerate(item.names):
                out += [Tok(Sym.AND, "and")] * (k > 0) + [Tok(Sym.BLOCK, name)]
            i += 1
            continue
        if isinstance(item, Ref) and item.kind is RefKind.POINT:
            while out and out[-1].text in _POINT_PREPS:
                out.pop()  # "on the tray" says where, not what lies under what
            out.append(Tok(Sym.POINT, item.names[0]))
            i += 1
            continue
        words = _words_from(items, i)
        for n in range(min(_LONGEST, len(words)), 0, -1):
            sym = _TABLE.get(tuple(words[:n]))
            if sym is not None:
                out.append(Tok(sym, " ".join(words[:n])))
                i += _items_for(items, i, n)
                break
        else:
            out.append(Tok(Sym.WORD, words[0]))
            i += _items_for(items, i, 1)
    return out


def _is_block(item: Item) -> bool:
    """One block named by its words; 'it' stays a word, as in 'on top of it'."""
    return (
        isinstance(item, Ref)
        and item.kind is RefKind.OBJECT
        and len(item.names) == 1
        and not item.pronoun
    )


_RELATION_WORDS = word_set(
    "on onto of over above atop upon under below beneath underneath to beside besides with"
)


def _is_blocks(item: Item) -> bool:
    return isinstance(item, Ref) and item.kind is RefKind.OBJECT and len(item.names) > 1


def _is_moved_pronoun(items: Sequence[Item], i: int) -> bool:
    """'it' or 'them' as what is moved; after 'on', 'on top of', 'next to' it is a relation
    to the block named before, unless the description names no such block ('move the orange
    block to the middle and put the brown block on it')."""
    item = items[i]
    if not (isinstance(item, Ref) and item.kind is RefKind.OBJECT and item.pronoun):
        return False
    named = {
        n
        for other in items
        if isinstance(other, Ref) and not other.pronoun and other.kind is RefKind.OBJECT
        for n in other.names
    }
    if not (i > 0 and isinstance(items[i - 1], str) and items[i - 1] in _RELATION_WORDS):
        # "stack them all on the tray, red at the bottom, then ...": the list says them
        return len(item.names) == 1 or not set(item.names) <= named
    return len(item.names) == 1 and not named & set(item.names) and items[i - 1] != "to"


def _words_from(items: Sequence[Item], i: int) -> list[str]:
    """The words from item i on, up to the next block or point (other refs give their words)."""
    words: list[str] = []
    for k, item in enumerate(items[i : i + _LONGEST], i):
        if isinstance(item, str):
            words.append(item)
        elif _is_block(item) or item.kind is RefKind.POINT or _is_moved_pronoun(items, k):
            break
        else:
            words += item.words
    return words


def _items_for(items: Sequence[Item], i: int, n_words: int) -> int:
    """How many items the first n words from item i take up (a ref is all its words)."""
    count, used = 0, 0
    while used < n_words and i + count < len(items):
        item = items[i + count]
        used += 1 if isinstance(item, str) else len(item.words)
        count += 1
    return count


def _mentions(toks: Sequence[Tok]) -> list[Mention]:
    """Find the blocks and attach to each the markers of its clause."""
    mentions = [Mention(i, t.text) for i, t in enumerate(toks) if t.sym is Sym.BLOCK]
    by_at = {m.at: m for m in mentions}
    clause: list[int] = []
    for i, tok in enumerate([*toks, Tok(Sym.SOFT, "")]):
        if tok.sym in _BREAKS:
            _attach(toks, clause, mentions, by_at)
            clause = []
        else:
            clause.append(i)
    for i, tok in enumerate(toks):
        if tok.sym is Sym.POINT:
            j = i - 1
            while j >= 0 and (toks[j].sym in (Sym.NOUN, Sym.APART) or toks[j].text in _POINT_GLUE):
                j -= 1
            if j in by_at:
                by_at[j].point, by_at[j].point_at = tok.text, i
                _side_by_side(toks, j, by_at)
    return mentions


_PUT_WORDS = word_set("put place set lay leave drop move bring")


def _side_by_side(toks: Sequence[Tok], j: int, by_at: dict[int, Mention]) -> None:
    """'Put the yellow and orange blocks on the tray': each stands on the point itself, when
    a plain put (not a stack) names them joined by 'and' or commas only."""
    run = [j]
    while run[0] >= 2 and toks[run[0] - 1].sym in (Sym.AND, Sym.COMMA) and run[0] - 2 in by_at:
        run.insert(0, run[0] - 2)
    if len(run) < 2 or toks[run[0] - 1].text not in _PUT_WORDS:
        return
    for k in run:
        by_at[k].point, by_at[k].point_at, by_at[k].own = by_at[j].point, by_at[j].point_at, True


def _attach(
    toks: Sequence[Tok], clause: list[int], mentions: list[Mention], by_at: dict[int, Mention]
) -> None:
    """Give each marker of a clause to the block before it there, else to the next block."""
    for i in clause:
        if toks[i].sym not in (Sym.ON_PREV, Sym.BOTTOM, Sym.TOP, Sym.ALONE, Sym.APART):
            continue
        before = [by_at[j] for j in clause if j < i and j in by_at]
        after = [m for m in mentions if m.at > i]
        if toks[i].sym is Sym.APART:  # the pile beside starts with its clause's first block
            before = before[:1]
        owner = before[-1] if before else (after[0] if after else None)
        if owner is None:
            continue
        if toks[i].sym is Sym.APART:
            owner.apart = True
        elif toks[i].sym is Sym.ON_PREV:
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


def _only_then(toks: Sequence[Tok], a: Mention, b: Mention) -> bool:
    """Whether only 'then' (no 'on', 'under', 'on it') stands between two blocks."""
    between = {t.sym for t in toks[a.at + 1 : b.at]}
    return Sym.THEN in between and not between & {Sym.UP, Sym.DOWN} and not b.on_prev


def _relations(toks: Sequence[Tok], mentions: Sequence[Mention]) -> list[Sym | None]:
    """The relation of each block to the one before it; a bare 'then' says nothing of a block
    whose own clause places it ('red onto blue, and then green onto red')."""
    rels = []
    for k, (a, b) in enumerate(zip(mentions, mentions[1:], strict=False)):
        rel = _relation(toks, a, b)
        if rel is not None and _only_then(toks, a, b) and k + 2 < len(mentions):
            c = mentions[k + 2]
            between = [t.sym for t in toks[b.at + 1 : c.at]]
            if between and between[0] in (Sym.UP, Sym.DOWN):
                rel = None
        rels.append(rel)
    return rels


def _group(toks: Sequence[Tok], mentions: Sequence[Mention]) -> list[list[Mention]]:
    """Split the named blocks into piles at 'another pile', at full stops, and at a point."""
    pairs = list(zip(mentions, mentions[1:], strict=False))
    gaps = [{t.sym for t in toks[a.at + 1 : b.at]} for a, b in pairs]
    several = (
        any(Sym.HARD in g for g in gaps)
        or any(m.alone for m in mentions)
        or any(t.text in ("piles", "towers", "stacks", "columns") for t in toks)
    )
    rels = _relations(toks, mentions)
    groups = [[mentions[0]]]
    for k, ((a, b), gap) in enumerate(zip(pairs, gaps, strict=True)):
        rel = rels[k]
        here = _pile_point(groups[-1])
        # "two piles: red on blue, and green on white": a break between two chains
        chains = (
            rel is None
            and bool(gap & {Sym.AND, Sym.COMMA})
            and k > 0
            and rels[k - 1] is not None
            and not b.marks
            and k + 1 < len(rels)
            and rels[k + 1] is not None
            and not gaps[k + 1] & {Sym.HARD, Sym.SOFT}
        )
        new = (
            Sym.HARD in gap
            or chains
            or (a.alone and not b.on_prev)  # "separately, pink with purple on top of it"
            or b.alone
            or b.apart
            or b.own
            or (a.own and rel is None)
            or _put_on_point(toks, a, b, rel)
            or (Sym.SOFT in gap and not b.on_prev and not _goes_on_top(b))
            or (several and b.point is not None and rel is not Sym.DOWN)
            or (b.point is not None and here is not None and b.point != here)
        )
        if new:
            groups.append([b])
        else:
            groups[-1].append(b)
    return _as_many_as_said(toks, groups)


def _put_on_point(toks: Sequence[Tok], a: Mention, b: Mention, rel: Sym | None) -> bool:
    """'..., and put the yellow block on the tray as well': a block a verb of its own puts on
    the point itself, not on a block, starts a pile; so does one the point is said again of
    ('white on the tray, and green on the tray too')."""
    if b.point is None or rel is Sym.DOWN or b.on_prev or Sym.TOP in b.marks:
        return False
    said_again = rel is None and any(t.sym is Sym.POINT for t in toks[: b.at])
    return said_again or any(t.text in _PUT_WORDS for t in toks[a.at + 1 : b.at])


_COUNTS = {"two": 2, "2": 2, "three": 3, "3": 3, "four": 4, "4": 4, "five": 5, "5": 5}


def _as_many_as_said(toks: Sequence[Tok], groups: list[list[Mention]]) -> list[list[Mention]]:
    """'Two piles: brown with blue on it, and then black, green and yellow': where fewer
    piles were found than said, split at the strongest breaks that no relation crosses."""
    said_count = max(
        (
            _COUNTS.get(a.text, 0)
            for a, b in zip(toks, toks[1:], strict=False)
            if b.text in _PILES_SAID
        ),
        default=0,
    )
    cuts = []
    for g, group in enumerate(groups):
        for k, (a, b) in enumerate(zip(group, group[1:], strict=False)):
            gap = [t.sym for t in toks[a.at + 1 : b.at]]
            if b.on_prev or b.marks or {Sym.UP, Sym.DOWN} & set(gap):
                continue
            strength = sum(s in (Sym.COMMA, Sym.AND, Sym.THEN) for s in gap)
            if strength:
                cuts.append((-strength, g, k + 1))
    needed = said_count - len(groups)
    if needed <= 0 or len(cuts) < needed:
        return groups
    chosen = sorted(cuts)[:needed]
    out: list[list[Mention]] = []
    for g, group in enumerate(groups):
        at = sorted(k for _, gg, k in chosen if gg == g)
        out += [group[s:e] for s, e in zip([0, *at], [*at, len(group)], strict=True)]
    return out


_PILES_SAID = word_set("piles towers stacks columns")


def _goes_on_top(m: Mention) -> bool:
    """'Finally add the green block on top': on top of the pile before, not a pile of its own."""
    return Sym.TOP in m.marks and m.point is None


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
    """Return the pile's blocks bottom first; a block said to go 'on top' with no other
    relation goes on top of the rest ('red on blue, then put green on top'), or on top of
    the pile so far when a later block goes on it ('pink on top, then white on top of that')."""
    try:
        return _ordered(toks, group)
    except TranslationError:
        tops = [m for m in group if Sym.TOP in m.marks]
        rest = [m for m in group if m not in tops]
        if len(tops) != 1 or not rest or tops[0].point is not None:
            raise
        later = group[group.index(tops[0]) + 1 :]
        if any(m.on_prev for m in later):
            return _ordered(toks, [replace(m, marks=m.marks - {Sym.TOP}) for m in group])
        return [*_ordered(toks, rest), tops[0].block]


def _ordered(toks: Sequence[Tok], group: Sequence[Mention]) -> list[str]:
    pairs: list[tuple[str, str]] = []  # (upper, lower)
    rels = _relations(toks, group)
    for k, ((a, b), rel) in enumerate(zip(zip(group, group[1:], strict=False), rels, strict=True)):
        if rel is None or a.block == b.block:
            continue
        repeated = a.block in {m.block for m in group[:k]}
        if rel is Sym.UP and (_only_then(toks, a, b) or (b.on_prev and repeated)) and k > 0:
            # "pink on white, and then purple": on top of the pile so far, not on white; so
            # is "green on the pink block, and black on top of that"
            pairs.append((b.block, _ordered(toks, group[: k + 1])[-1]))
        else:
            pairs.append((b.block, a.block) if rel is Sym.UP else (a.block, b.block))
    names = list(dict.fromkeys(m.block for m in group))
    bottom_up = _direction(toks, group, names, {r for r in rels if r is not None})
    related = {c for pair in pairs for c in pair}
    for x, y in zip(names, names[1:], strict=False):
        if not (x in related and y in related):
            pairs.append((y, x) if bottom_up else (x, y))
    pile = _chain(names, pairs)
    for m in group:
        bottom = Sym.BOTTOM in m.marks or (m.point is not None and m.block == names[0])
        for end, is_said, at in (
            ("bottom", bottom, pile[0]),
            ("top", Sym.TOP in m.marks, pile[-1]),
        ):
            if is_said and m.block != at:
                raise TranslationError(
                    f"the {said(m.block)} is said to be at the {end}, but the order given puts "
                    f"the {said(at)} there"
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
        on_point = {Sym.BOTTOM} if m.point is not None and m.block == names[0] else set()
        marks[m.block] |= m.marks | on_point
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
    listed = ", ".join(map(said, names))
    for upper, lower in dict.fromkeys(pairs):
        if above.setdefault(lower, upper) != upper or below.setdefault(upper, lower) != lower:
            raise TranslationError(
                f"could not work out the order of the pile {listed}: the {said(lower)} "
                f"is given two blocks on it, or the {said(upper)} two below it"
            )
    bottoms = [c for c in names if c not in below]
    if len(bottoms) != 1:
        raise TranslationError(f"could not work out the order of the pile {listed}")
    pile = [bottoms[0]]
    while pile[-1] in above and len(pile) <= len(names):
        pile.append(above[pile[-1]])
    if sorted(pile) != sorted(names):
        raise TranslationError(f"could not work out the order of the pile {listed}")
    return pile
