"""Cutting an instruction into clauses, at 'and', 'then', commas and full stops.

Clauses that only name blocks (and points, and the person) with no verb but a building one
make a tower description, handed whole to `towers`.  The rest are cut into clauses for
`clauses`: a piece with no verb of its own goes on the clause before it ("put the apple,
and the pear, in the bowl"), repeats it ("the banana too"), or says the same verb again of
other things ("put the cup on the mat, the block on the plate").
"""

from __future__ import annotations

from collections.abc import Sequence

from llmmap.errors import TranslationError
from llmmap.problem.reader import words as W
from llmmap.problem.reader.references import Item, Ref, RefKind, SceneWords, quoted
from llmmap.problem.reader.towers import TOWER_WORDS

READS = (
    "X on Y; X in Y; towers (X on Y on Z, top to bottom, bottom up, first ... then ...); "
    "pour or fill A into B; give, hand, serve or bring X to the person; put X back, or store X "
    "on a point; push or slide X to an area or point; lift or hold X (with both hands, or a "
    "hand by side, name or label); put X in an area -- joined by 'and', 'then', commas or "
    "sentences"
)


def cannot_read(words: Sequence[str]) -> TranslationError:
    return TranslationError(f"could not place: {quoted(words)}; the reader reads: {READS}")


def verbs_of(clause: Sequence[Item]) -> list[str]:
    """The verbs of a clause; 'make sure' asks nothing itself."""
    return [
        w
        for w, after in zip(clause, [*clause[1:], ""], strict=True)
        if isinstance(w, str) and w in W.VERBS and not (w == "make" and after == "sure")
    ]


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
    towers: list[list[Item]] = []
    rest: list[Item] = list(items)
    for start, end in _tower_runs(items, sw):
        _refuse_unknown_after_relations(items[start:end], sw)
        towers.append(list(items[start:end]))
        # Full stops keep the clauses around it apart; its verb stays for a list that goes
        # on after it: "put the block on the mat, the cup on the plate".
        verbs = verbs_of(items[start:end])
        rest[start:end] = ["."] * (end - start - 1) + (verbs[:1] or ["."])
    return towers, rest


def _tower_runs(items: Sequence[Item], sw: SceneWords) -> list[tuple[int, int]]:
    """The spans of the runs of tower and neutral clauses that hold a tower clause."""
    runs: list[tuple[int, int]] = []
    run: list[tuple[tuple[int, int], str]] = []
    for span, kind in [*_clause_kinds(items, sw), ((len(items), len(items)), "other")]:
        if kind != "other":
            run.append((span, kind))
            continue
        if any(k == "tower" for _, k in run):
            runs.append((run[0][0][0], run[-1][0][1]))
        run = []
    return runs


def _clause_kinds(items: Sequence[Item], sw: SceneWords) -> list[tuple[tuple[int, int], str]]:
    blocks_named = sum(_block_ref(i, sw) for i in items)
    kinds: list[tuple[tuple[int, int], str]] = []
    for span in pieces(items):
        clause = items[span[0] : span[1]]
        kind = _clause_kind(clause, sw, blocks_named)
        if kind == "tower" and not verbs_of(clause) and kinds and kinds[-1][1] == "other":
            between = items[kinds[-1][0][1] : span[0]]
            if not any(w in W.SENTENCE_ENDS for w in between if isinstance(w, str)):
                kind = "other"  # "move the cup to the plate, the block to the mat"
        kinds.append((span, kind))
    return kinds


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
    said = [w for w in clause if isinstance(w, str)]
    # "white, black, pink going up": an order word, not a verb
    words = {
        w
        for w, after in zip(said, [*said[1:], ""], strict=False)
        if not (w == "going" and after in ("up", "down"))
    }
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
            pile_middle = (
                item.words == ("the", "middle")
                and clause[i - 1 : i] == ["in"]
                and i > 1
                and _block_ref(clause[i - 2], sw)
                and not clause[i - 2].pronoun
            )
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
    if out and not verbs_of(out[-1]) and verbs_of(piece) and not sentence_start:
        out[-1] += piece  # the subject before: "the blue cup, it goes back to the box"
    elif out and verbs_of(out[-1]) and _is_ellipsis(piece):
        out.append(_ellipsis(out[-1], piece))
    elif verbs_of(piece) or not out or sentence_start:
        out.append(piece)
    elif all(isinstance(r, Ref) and r.kind is RefKind.HANDS for r in piece):
        out[-1] += [*joiner, *piece]  # "with the middle arm and the right arm": more hands
    elif (
        verbs_of(out[-1])
        and _has_destination(out[-1])
        and _has_destination(piece)
        and isinstance(piece[0], Ref)
    ):
        # "put the cup on the mat, the block on the plate": the same verb again
        out.append([verbs_of(out[-1])[0], *piece])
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
    verb = verbs_of(previous)[0]
    start = next(
        (i for i, w in enumerate(previous) if isinstance(w, str) and w in W.ROLE_PREPS),
        len(previous),
    )
    return [verb, *refs, *previous[start:]]


def _has_destination(clause: Sequence[Item]) -> bool:
    """Whether the clause says where to (or with which hands): 'the cup on the mat'."""
    return any(
        isinstance(a, str) and a in W.DESTINATION_PREPS and isinstance(b, Ref)
        for a, b in zip(clause, clause[1:], strict=False)
    ) or any(isinstance(r, Ref) and r.kind is RefKind.HANDS for r in clause)
