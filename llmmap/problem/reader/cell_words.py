"""What the scene's robot cell is called: its areas and its hands, as a person says them.

Areas run from the robot's left to its right, so "the left" is the first area, "the right"
the last and "the middle" the one in the centre, whatever the cell; each area is also called
by its label without the article and the noun ("the left overlap area": "left overlap").
As where a thing is ("the cup on the left"), a side word covers every area on that side of
the centre; an area said by its label ("the cup in the left area") is that area only.  On
the NICOL cell both readings are the three areas of the paper.

Hands are called by name ("hand left2", "the left2 hand"), by label ("the left robot's right
hand", "the middle arm"; "hand" and "arm" are one), by the end of a label when only one
hand's label ends so ("the middle arm"), and in groups by whose they are ("the right robot's
hands").  "Both hands" is the pair of hands that can hold the thing together (see
`pair_for`); a cell of two hands has one pair.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from itertools import combinations

from llmmap.errors import TranslationError
from llmmap.problem.reader import words as W
from llmmap.scene.model import Cell

Phrase = tuple[str, ...]
HAND_NOUNS = ("hand", "arm")
_CENTRE_WORDS = ("middle", "centre", "center")


def label_words(label: str) -> Phrase:
    """A label as the reader's words: lower case, "'s" dropped, without a leading article."""
    plain = re.sub(r"'s\b", "", label.lower().replace("\u2019", "'")).replace("-", " ")
    words = tuple(re.findall(r"[a-z][a-z0-9_]*|\d+", plain))
    return words[1:] if words[:1] in (("the",), ("a",), ("an",)) else words


class CellWords:
    """The phrases that name the cell's areas and hands."""

    def __init__(self, cell: Cell) -> None:
        self.cell = cell
        self.areas = cell.area_names
        self.hand_names = cell.hand_names
        self.area_phrases = _area_phrases(cell)
        self.hand_phrases = _hand_phrases(cell)
        self.group_phrases = _group_phrases(cell)
        self.words = frozenset(
            w
            for phrases in (self.area_phrases, self.hand_phrases, self.group_phrases)
            for phrase in phrases
            for w in phrase
        ) | {"robot", "robots", "overlap"}

    # ---- areas --------------------------------------------------------------------------

    def area_at(self, words: Sequence[str], j: int) -> tuple[str, int] | None:
        """The area a phrase from j on names, longest first, and where the phrase ends."""
        for n in range(min(4, len(words) - j), 0, -1):
            area = self.area_phrases.get(tuple(words[j : j + n]))
            if area is not None:
                return area, j + n
        return None

    def ambiguous_area(self, word: str) -> tuple[str, ...]:
        """'the overlap area' on a cell with two overlaps: the areas it could mean."""
        if (word,) in self.area_phrases:
            return ()
        return tuple(dict.fromkeys(a for p, a in self.area_phrases.items() if word in p))

    def side(self, area: str) -> tuple[str, ...]:
        """Where a thing 'on the left' may be: every area on that side of the centre."""
        k = len(self.areas)
        if area == self.areas[0] and k > 1:
            return self.areas[: max(1, k // 2)]
        if area == self.areas[-1] and k > 1:
            return self.areas[k - max(1, k // 2) :]
        return (area,)

    def end_area(self, word: str) -> str | None:
        """'leftwards', 'the left': the area at that end of the table, 'central' the centre."""
        if word in ("left", "leftwards", "leftward", "leftmost"):
            return self.areas[0]
        if word in ("right", "rightwards", "rightward", "rightmost"):
            return self.areas[-1]
        return self.area_phrases.get(("middle",)) if word == "central" else None

    def opposite(self, area: str) -> str | None:
        """The other side of the table from an area: the far end area, none from the centre."""
        k = self.areas.index(area)
        if 2 * k + 1 == len(self.areas):
            return None
        return self.areas[-1] if 2 * k < len(self.areas) else self.areas[0]

    # ---- hands --------------------------------------------------------------------------

    def hands_at(self, words: Sequence[str], j: int) -> tuple[tuple[str, ...], int] | None:
        """The hands a phrase from j on names (one, or a robot's group), longest first."""
        for n in range(min(8, len(words) - j), 0, -1):
            phrase = tuple(words[j : j + n])
            hands = self.hand_phrases.get(phrase) or self.group_phrases.get(phrase)
            if hands:
                return hands, j + n
        return None

    def one_hand(self, hands: tuple[str, ...], said: str) -> tuple[str, ...]:
        """A phrase meant as one hand that fits several ('the left hand' of two robots)."""
        if len(hands) == 1:
            return hands
        named = " or ".join(self.spoken(h) for h in hands)
        raise TranslationError(f"'{said}' could mean {named}; say which hand")

    def pairs(self) -> list[tuple[str, str]]:
        """The pairs of hands that share an area, in cell order: who can hold a thing together."""
        reach = {h.name: set(h.reaches) for h in self.cell.hands}
        return [(a, b) for a, b in combinations(self.hand_names, 2) if reach[a] & reach[b]]

    def pair_for(self, area: str, what: str) -> tuple[str, ...]:
        """'Both hands' for a thing in this area: the two hands that can.

        The pairs of hands that both reach the area; where only one hand reaches it, the pairs
        with that hand (the thing is carried to where they meet).  A cell of two hands has
        one pair.  Several pairs are refused, naming them."""
        if len(self.hand_names) == 2:
            return self.hand_names
        reaching = self.cell.hands_reaching(area)
        candidates = [p for p in self.pairs() if set(p) <= set(reaching)]
        if not candidates:
            candidates = [p for p in self.pairs() if set(p) & set(reaching)]
        if len(candidates) == 1:
            return candidates[0]
        if not candidates:
            raise TranslationError(f"no two hands of the cell can hold {what} together")
        said = " or ".join(" and ".join(self.spoken(h) for h in p) for p in candidates)
        raise TranslationError(
            f"'both hands' for {what} in {area} could mean {said}; say which hands"
        )

    def first_reaching(self, area: str) -> str:
        """The hand of a thing's side: the first in cell order that reaches its area."""
        reaching = self.cell.hands_reaching(area)
        return reaching[0] if reaching else self.hand_names[0]

    def spoken(self, hand: str) -> str:
        return f"{hand} ({self.cell.hands[self.hand_names.index(hand)].spoken})"


def _area_phrases(cell: Cell) -> dict[Phrase, str]:
    """Side words by position, then every area's label without its article and noun."""
    areas = cell.area_names
    phrases: dict[Phrase, str] = {("left",): areas[0], ("right",): areas[-1]}
    if len(areas) % 2:
        phrases.update({(w,): areas[len(areas) // 2] for w in _CENTRE_WORDS})
    for area in cell.areas:
        for said in (label_words(area.label), tuple(area.name.split("_"))):
            cut = next((k for k, w in enumerate(said) if w in W.SIDE_WORDS), len(said))
            if cut:
                phrases.setdefault(said[:cut], area.name)
    return phrases


def _hand_phrases(cell: Cell) -> dict[Phrase, tuple[str, ...]]:
    """Every hand by name and label; the end of a label names every hand whose label ends so."""
    exact: dict[Phrase, str] = {}
    ends: dict[Phrase, list[str]] = {}
    for hand in cell.hands:
        said = [p for noun in HAND_NOUNS for p in ((hand.name, noun), (noun, hand.name))]
        if not hand.name.isalpha():
            said.append((hand.name,))  # "left2"; a plain word alone is a direction
        label = label_words(hand.label) if hand.label else ()
        if label and label[-1] in HAND_NOUNS:
            for noun in HAND_NOUNS:
                said.append((*label[:-1], noun))
                for k in range(1, len(label) - 1):
                    ends.setdefault((*label[k:-1], noun), []).append(hand.name)
        for phrase in said:
            exact.setdefault(phrase, hand.name)
    phrases = {p: tuple(dict.fromkeys(hands)) for p, hands in ends.items()}
    phrases.update({p: (h,) for p, h in exact.items()})
    return phrases


def _group_phrases(cell: Cell) -> dict[Phrase, tuple[str, ...]]:
    """A robot's hands, by the owner its hands' labels name: "the left robot's hands"."""
    owners: dict[Phrase, list[str]] = {}
    for hand in cell.hands:
        if "'s" in hand.label.replace("\u2019", "'"):
            owner = label_words(hand.label.replace("\u2019", "'").split("'s")[0])
            owners.setdefault(owner, []).append(hand.name)
    phrases: dict[Phrase, tuple[str, ...]] = {}
    for owner, hands in owners.items():
        for noun in ("hands", "arms"):
            phrases[(*owner, noun)] = tuple(hands)
            phrases[(noun, "of", "the", *owner)] = tuple(hands)
        phrases[owner] = tuple(hands)
    return phrases
