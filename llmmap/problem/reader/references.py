"""Referring expressions: which scene things, points, areas, hands or people words name.

`chunk` turns the words into a list where every phrase that names something is one `Ref`,
resolved against the scene: "the cup on the left" is the cup in the left area, "the brown
box" the point labelled so, "with both hands" both hands.  `resolve_pronouns` then points
"it" and "them" at the last things named.  A name that fits several things, or a thing the
scene does not have, is a TranslationError that says what the scene has.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from enum import StrEnum

from llmmap.errors import TranslationError
from llmmap.problem.initial_state import spot_name
from llmmap.problem.reader import words as W
from llmmap.problem.reader.cell_words import HAND_NOUNS, CellWords
from llmmap.scene.model import PointKind, Scene, SceneObject, ScenePoint
from llmmap.scene.recognizer import recognize


class RefKind(StrEnum):
    OBJECT = "object"
    POINT = "point"
    AREA = "area"
    PERSON = "person"
    HANDS = "hands"
    WATER = "water"
    PRONOUN = "pronoun"  # "it", "them": resolved to objects by resolve_pronouns
    HOME = "home"  # "its place": resolved to the start point of what "it" is


@dataclass(frozen=True)
class Ref:
    kind: RefKind
    names: tuple[str, ...]  # the scene names it stands for (hands for HANDS)
    words: tuple[str, ...]  # the words that said it, for messages
    plural: bool = False
    pronoun: bool = False  # said as "it" or "them"
    count: int | None = None  # how many the words said ("two blocks"), if they said
    # AREA: where a thing said to be there may be ("on the left": every area on that side)
    region: tuple[str, ...] = ()
    pair: bool = False  # HANDS: "both hands", the two that can hold the thing together

    def check_count(self) -> None:
        """'Put two blocks on the tray' where the scene has four: say which."""
        if self.count is not None and self.count != len(self.names):
            raise TranslationError(
                f"'{self.text}': the scene has {len(self.names)} that fit "
                f"({listing(self.names)}); say which {self.count}"
            )

    @property
    def text(self) -> str:
        return " ".join(self.words)


Item = str | Ref


def quoted(words: Sequence[str]) -> str:
    return ", ".join(f"'{w}'" for w in dict.fromkeys(words))


def listing(names: Sequence[str], last: str = "and") -> str:
    names = list(names)
    if len(names) <= 1:
        return "".join(names) or "nothing"
    return ", ".join(names[:-1]) + f" {last} " + names[-1]


class SceneWords:
    """What the scene's things are called, and where they are."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        layout = recognize(scene)
        self.area = {r.name: r.area_name for r in layout.items}
        self.cell = CellWords(scene.robot_cell)
        # The paper's hands keep the reader's own words for them ("in your right", "both").
        self.left_right_hands = self.cell.hand_names == ("left", "right")
        self.colours = W.COLOURS | {o.color for o in scene.objects if o.color}
        self.nouns = {o.name: object_nouns(o) for o in scene.objects}
        self.all_nouns = frozenset().union(*self.nouns.values()) if self.nouns else frozenset()
        self.point_phrases = {p.name: point_phrases(p) for p in scene.points}
        self.names = frozenset(o.name for o in scene.objects) | {p.name for p in scene.points}
        self.known = known_words(scene, self)

    def obj(self, name: str) -> SceneObject:
        return self.scene.object(name)

    def point(self, name: str) -> ScenePoint:
        return self.scene.point(name)

    def is_object_noun(self, word: str) -> bool:
        return singular(word, self.all_nouns | W.GENERIC_NOUNS | W.THING_NOUNS) is not None


def object_nouns(o: SceneObject) -> frozenset[str]:
    nouns = {o.kind, *W.KIND_NOUNS.get(o.kind, ())}
    if o.name.isalpha():
        nouns.add(o.name)
    return frozenset(nouns)


def point_phrases(p: ScenePoint) -> tuple[tuple[str, ...], ...]:
    """The word sequences a point may be called by: its label, its name, its kind."""
    label = tuple(w for w in p.label.lower().replace(",", " ").split())
    kind_words = W.POINT_KIND_WORDS.get(p.kind.value, frozenset())
    kinds = tuple((k, "point") for k in kind_words) + tuple((k,) for k in kind_words & _ALONE)
    return (label, tuple(p.name.split("_")), *kinds)


_ALONE = W.word_set("tray storage handover")  # kind words that name a point without "point"


def point_heads(p: ScenePoint) -> frozenset[str]:
    return W.POINT_NOUNS | (W.POINT_KIND_WORDS.get(p.kind.value, frozenset()) & _ALONE)


def known_words(scene: Scene, sw: SceneWords) -> frozenset[str]:
    vocab = set().union(
        *(v for v in vars(W).values() if isinstance(v, frozenset)),
        *W.KIND_NOUNS.values(),
        *W.POINT_KIND_WORDS.values(),
        W.AREA_WORDS,
        W.HAND_WORDS,
        W.DIRECTION_WORDS,
        W.PRONOUNS,
    )
    vocab |= {"hand", "hands", "arm", "arms", "its", "where", "was", "started", "original"}
    vocab |= sw.cell.words
    for o in scene.objects:
        vocab |= {o.name, *o.name.split("_"), *sw.nouns[o.name], o.color or ""}
    vocab |= {plural for noun in list(vocab) for plural in (noun + "s", noun + "es")}
    for phrases in sw.point_phrases.values():
        vocab |= {w for phrase in phrases for w in phrase}
    return frozenset(vocab)


def singular(word: str, nouns: frozenset[str]) -> str | None:
    """The noun a word is, singular, if it is one of these nouns or their plural."""
    if word in nouns:
        return word
    for ending, repl in (("ies", "y"), ("es", ""), ("s", "")):
        if word.endswith(ending) and word[: -len(ending)] + repl in nouns:
            return word[: -len(ending)] + repl
    return None


# ---- the chunker ------------------------------------------------------------------------


@dataclass
class Named:
    """The objects named so far, in order, and in groups said together ('X and Y')."""

    names: list[str]
    groups: list[list[str]]

    def add(self, names: Sequence[str], joined: bool) -> None:
        self.names += names
        if joined and self.groups:
            self.groups[-1] += names
        else:
            self.groups.append(list(names))

    def other_of_group(self) -> str | None:
        """'Put X and Y on the tray, then black on X and blue on the other one': of the last
        group of several before the one being said, the one not named since."""
        for k in range(len(self.groups) - 2, -1, -1):
            if len(self.groups[k]) > 1:
                since = {n for g in self.groups[k + 1 :] for n in g}
                left = [n for n in self.groups[k] if n not in since]
                return left[0] if len(left) == 1 else None
        return None


def chunk(words: Sequence[str], sw: SceneWords) -> list[Item]:
    """Replace every phrase that names something by its Ref; other words stay words."""
    items: list[Item] = []
    named = Named([], [])
    last_object = -1
    i = 0
    while i < len(words):
        found = _match(words, i, sw, named)
        if found is None:
            _refuse_unknown_adjective(words, i, sw)
            items.append(words[i])
            i += 1
            continue
        ref, i = found
        items.append(ref)
        if ref.kind is RefKind.OBJECT:
            between = items[last_object + 1 : -1]
            named.add(ref.names, bool(between) and set(between) <= {",", "and", "or"})
            last_object = len(items) - 1
    return items


Match = tuple[Ref, int] | None


def _match(words: Sequence[str], i: int, sw: SceneWords, named: Named) -> Match:
    found = _hands(words, i) if sw.left_right_hands else _cell_hands(words, i, sw)
    if found:
        return found
    for matcher in (_person, _home, _water, _pronoun):
        found = matcher(words, i)
        if found:
            return found
    found = _other_side(words, i, sw, named) or _object(words, i, sw, named)
    if found:
        return found
    point, area = _point(words, i, sw), _area(words, i, sw)
    if point and (area is None or point[1] > area[1]):
        return point
    return area


def _skip(words: Sequence[str], i: int, skip: frozenset[str]) -> int:
    while i < len(words) and words[i] in skip:
        i += 1
    return i


def _at(words: Sequence[str], i: int) -> str:
    return words[i] if i < len(words) else ""


def _hands(words: Sequence[str], i: int) -> Match:
    """'with both hands', 'using the left hand', 'in the right hand', 'two handed'."""
    j = i + 1 if _at(words, i) in ("with", "using", "in", "by") else i
    j = _skip(words, j, W.word_set("the his her its their your my one"))
    which = _at(words, j)
    hands = W.HAND_WORDS.get(which) or (("left", "right") if which in ("two", "2") else None)
    if {which, _at(words, j + 2)} == {"left", "right"} and _at(words, j + 1) == "and":
        j, hands = j + 2, ("left", "right")  # "with the left and right hands"
    noun = _at(words, j + 1)
    if which in ("each", "either") and noun in ("hand", "arm"):
        return Ref(RefKind.HANDS, (), tuple(words[i : j + 2])), j + 2  # each its own side's
    with_the = words[i : i + 1] in (["with"], ["using"]) and words[j - 1 : j] == ["the"]
    if hands and (words[j - 1 : j] == ["your"] or with_the) and not noun.isalpha():
        return Ref(RefKind.HANDS, hands, tuple(words[i : j + 1])), j + 1  # "in your right"
    if hands is None or noun not in ("hand", "hands", "arm", "arms", "handed"):
        return None
    if _at(words, j + 2) == "side":  # "the left hand side" is an area
        return None
    if singular(_at(words, j + 2), W.THING_NOUNS | W.GENERIC_NOUNS | {"one"}):
        return None  # "the right-hand cup" is the cup on the right
    return Ref(RefKind.HANDS, hands, tuple(words[i : j + 2])), j + 2


_POSSESSIVES = W.word_set("the his her its their your my one")


def _cell_hands(words: Sequence[str], i: int, sw: SceneWords) -> Match:
    """The hands of any cell: 'with hand left2', 'the left robot's right hand', 'the middle
    arm', 'the left and middle arms', 'the right robot's hands', 'both hands'."""
    cell = sw.cell
    lead = _at(words, i) in ("with", "using", "in", "by")
    j = _skip(words, i + 1 if lead else i, _POSSESSIVES)
    if _at(words, j) in ("each", "either") and _at(words, j + 1) in HAND_NOUNS:
        return Ref(RefKind.HANDS, (), tuple(words[i : j + 2])), j + 2  # each its own side's
    if _at(words, j) in ("both", "two", "2"):
        k = j + 1
        if _at(words, k) in ("hands", "arms", "handed"):
            group = cell.hands_at(words, k)  # "both hands of the left robot"
            if group:
                return Ref(RefKind.HANDS, group[0], tuple(words[i : group[1]])), group[1]
            return Ref(RefKind.HANDS, (), tuple(words[i : k + 1]), pair=True), k + 1
        group = cell.hands_at(words, _skip(words, k, W.word_set("of the")))
        if group is None or len(group[0]) < 2:
            return None
        return Ref(RefKind.HANDS, group[0], tuple(words[i : group[1]])), group[1]
    both = _two_hands(words, j, cell)
    if both:
        return Ref(RefKind.HANDS, both[0], tuple(words[i : both[1]])), both[1]
    found = cell.hands_at(words, j)
    if found is None:
        _refuse_unknown_hand(words, j, cell)
        return None
    hands, end = found
    said = tuple(words[j:end])
    if said in cell.group_phrases:
        acts = _at(words, end) in W.VERBS | _MODALS  # "the left robot should hold the bowl"
        if not (lead or acts) and said[-1] not in ("hands", "arms"):
            return None  # "the left robot" is whose hands, said with 'with' or 'by'
        return Ref(RefKind.HANDS, hands, tuple(words[i:end])), end
    if singular(_at(words, end), W.THING_NOUNS | W.GENERIC_NOUNS | {"one", "side"}):
        return None  # "the right-hand cup", "the left hand side"
    return Ref(RefKind.HANDS, cell.one_hand(hands, " ".join(said)), tuple(words[i:end])), end


_MODALS = W.word_set("should must will can could shall may")
_HAND_PLACES = W.word_set("left right middle centre center first second third fourth outer inner")


def _refuse_unknown_hand(words: Sequence[str], j: int, cell: CellWords) -> None:
    """'with the middle hand' on a cell without one: say which hands the cell has."""
    if _at(words, j) in _HAND_PLACES and _at(words, j + 1) in (*HAND_NOUNS, "hands", "arms"):
        hands = ", ".join(cell.spoken(h) for h in cell.hand_names)
        said = " ".join(words[j : j + 2])
        raise TranslationError(f"'{said}': the robot has no such hand; its hands are {hands}")


def _two_hands(words: Sequence[str], j: int, cell: CellWords) -> tuple[tuple[str, ...], int] | None:
    """'the left and middle arms': two hands said by what their names or labels start with;
    'hands left1 and right1'."""
    if _at(words, j) in ("hands", "arms") and _at(words, j + 2) == "and":
        first, second = (cell.hand_phrases.get((_at(words, k),)) for k in (j + 1, j + 3))
        return ((*first, *second), j + 4) if first and second else None
    if _at(words, j + 1) != "and" or _at(words, j + 3) not in ("hands", "arms"):
        return None
    noun = words[j + 3][:-1]
    hands: list[str] = []
    for word in (words[j], words[j + 2]):
        found = cell.hand_phrases.get((word, noun))
        if found is None:
            return None
        hands += cell.one_hand(found, f"{word} {noun}")
    return tuple(dict.fromkeys(hands)), j + 4


def _person(words: Sequence[str], i: int) -> Match:
    j = _skip(words, i, W.DETERMINERS)
    if singular(_at(words, j), W.PERSON_WORDS) is None and _at(words, j) != "people":
        return None
    end = _where_person_is(words, j + 1)
    return Ref(RefKind.PERSON, (), tuple(words[i:end])), end


_PERSON_PLACES = (
    ("in", "front", "of"),
    ("on", "the", "other", "side", "of"),
    ("across", "from"),
    ("across",),
    ("opposite",),
    ("at",),
    ("by",),
)
_PERSON_POSES = W.word_set("sitting seated standing waiting who that is s")


def _where_person_is(words: Sequence[str], k: int) -> int:
    """'the guy sitting at the table', 'the lady in front of the robot': all one person."""
    j = _skip(words, k, _PERSON_POSES)
    for place in _PERSON_PLACES:
        if tuple(words[j : j + len(place)]) == place:
            m = _skip(words, j + len(place), W.word_set("the us me you"))
            if _at(words, m) in ("table", "robot"):
                return m + 1
            if m > j + len(place) and words[m - 1] in ("us", "me", "you"):
                return m
    return k


_HOME_NOUNS = W.word_set("spot place position location start")


def _home(words: Sequence[str], i: int) -> Match:
    """'its place', 'its original spot', 'their starting points', 'where it was'."""
    if words[i : i + 3] in (["where", "it", "was"], ["where", "it", "started"]):
        return Ref(RefKind.HOME, (), tuple(words[i : i + 3])), i + 3
    if _at(words, i) not in ("its", "their"):
        return None
    j = _skip(words, i + 1, W.word_set("original starting initial own"))
    noun = _at(words, j)
    if singular(noun, _HOME_NOUNS) is None:
        return None
    end = j + 2 if _at(words, j + 1) in ("point", "points", "position") else j + 1
    return Ref(RefKind.HOME, (), tuple(words[i:end]), plural=words[i] == "their"), end


def _water(words: Sequence[str], i: int) -> Match:
    j = _skip(words, i, W.word_set("the some its a fresh all"))
    if _at(words, j) in W.WATER_WORDS:
        return Ref(RefKind.WATER, (), tuple(words[i : j + 1])), j + 1
    return None


def _pronoun(words: Sequence[str], i: int) -> Match:
    if words[i] in W.PRONOUNS:
        return Ref(RefKind.PRONOUN, (), (words[i],), plural=W.PRONOUNS[words[i]]), i + 1
    return None


def _other_side(words: Sequence[str], i: int, sw: SceneWords, named: Named) -> Match:
    """'move the red block to the other side (of the table)': the side it is not on."""
    j = _skip(words, i, W.word_set("the"))
    if _at(words, j) not in ("other", "opposite") or _at(words, j + 1) not in W.SIDE_WORDS:
        return None
    end = j + 2 + 3 * (words[j + 2 : j + 5] == ["of", "the", "table"])
    where = sw.area[named.names[-1]] if named.names else None
    area = sw.cell.opposite(where) if where else None
    if area is None:
        raise TranslationError(
            f"'{' '.join(words[i:end])}': say which side (the thing named last is in the middle)"
        )
    return _area_ref(area, words[i:end], sw), end


def _area_ref(area: str, said: Sequence[str], sw: SceneWords, exact: bool = False) -> Ref:
    """An area; as where a thing is, a side word covers the areas on that side."""
    region = (area,) if exact else sw.cell.side(area)
    return Ref(RefKind.AREA, (area,), tuple(said), region=region)


def _area(words: Sequence[str], i: int, sw: SceneWords) -> Match:
    """'the left', 'the right side', 'the middle of the table', 'the left overlap area',
    'leftwards', 'move it left'."""
    if _at(words, i) in sw.cell.areas:
        return _area_ref(words[i], words[i : i + 1], sw, exact=True), i + 1
    if _at(words, i) in W.DIRECTION_WORDS:
        return _area_ref(sw.cell.end_area(words[i]) or "", words[i : i + 1], sw), i + 1
    bare = _at(words, i) in ("left", "right") and not _at(words, i + 1).isalpha()
    if bare and i > 0 and words[i - 1] not in ("the", "your", "his", "her", "its", "my"):
        area = sw.cell.end_area(words[i]) or ""
        return _area_ref(area, words[i : i + 1], sw), i + 1  # "move it left"
    j = i + 1 if _at(words, i) == "the" else i
    found = sw.cell.area_at(words, j)
    if found is None:
        _refuse_ambiguous_area(words, i, j, sw)
        return None
    area, k = found
    exact = _at(words, k) in ("area", "zone", "region", "section") or k > j + 1
    if _at(words, k) in W.SIDE_WORDS:
        k += 1
    elif words[k : k + 2] == ["hand", "side"]:
        k += 2
    elif (j == i or _at(words, k) in ("hand", "hands", "arm")) and k == j + 1:
        return None  # "left" alone is a hand or a direction, not an area
    if words[k : k + 3] == ["of", "the", "table"]:
        k += 3
    return _area_ref(area, words[i:k], sw, exact), k


def _refuse_ambiguous_area(words: Sequence[str], i: int, j: int, sw: SceneWords) -> None:
    """'the overlap area' on a cell with two overlaps: say which areas it could mean."""
    could = sw.cell.ambiguous_area(_at(words, j))
    if len(could) > 1 and _at(words, j + 1) in W.SIDE_WORDS:
        said = " ".join(words[i : j + 2])
        raise TranslationError(f"'{said}' could mean {listing(could, 'or')}; say which")


def _point(words: Sequence[str], i: int, sw: SceneWords) -> Match:
    """A point by its label, name or kind: 'the brown box', 'handover point 1', 'the tray'."""
    j = _skip(words, i, W.DETERMINERS)
    if words[j : j + 3] == ["in", "front", "of"]:
        return _in_front(words, i, j + 3, sw)
    for p in sw.scene.points:
        if _at(words, j) == p.name:
            return Ref(RefKind.POINT, (p.name,), tuple(words[i : j + 1])), j + 1
    best, found = 0, []
    spellings = [words, *_numbered(words, j)]
    for p in sw.scene.points:
        n = max(
            _phrase_run(spelled, j, phrase, point_heads(p))
            for phrase in sw.point_phrases[p.name]
            for spelled in spellings
        )
        if n > best:
            best, found = n, [p.name]
        elif n == best and n > 0:
            found.append(p.name)
    if not found:
        return None
    end = j + best
    if len(found) > 1:
        raise TranslationError(
            f"'{' '.join(words[i:end])}' could mean {listing(found, 'or')}; say which"
        )
    # "the store point of the brown box": a second name of the same point.
    if _at(words, end) in ("of", "on", "at"):
        more = _point(words, end + 1, sw)
        if more and more[0].names == tuple(found):
            end = more[1]
    return Ref(RefKind.POINT, tuple(found), tuple(words[i:end])), end


_ORDINALS = {"first": "1", "second": "2", "third": "3", "one": "1", "two": "2", "three": "3"}


def _numbered(words: Sequence[str], j: int) -> list[list[str]]:
    """'the first handover point' and 'handover point two' spelled as 'handover point 1' and
    'handover point 2', word for word, so a label with the number matches."""
    out = []
    if _at(words, j) in _ORDINALS and _at(words, j + 1) in W.POINT_KIND_WORDS["handover"]:
        k = j + 3 if _at(words, j + 2) == "point" else j + 2
        out.append([*words[:j], *words[j + 1 : k], _ORDINALS[words[j]], *words[k:]])
    for k in range(j + 1, min(j + 4, len(words))):
        if words[k] in _ORDINALS:
            out.append([*words[:k], _ORDINALS[words[k]], *words[k + 1 :]])
            break
    return out


_TRAILING = W.word_set("the of on in at to where is a an and")


def _phrase_run(words: Sequence[str], j: int, phrase: tuple[str, ...], heads: frozenset) -> int:
    """How many words from j on run along the phrase, ending after one of its head nouns."""
    best = 0
    if _at(words, j) in _TRAILING:
        return 0  # "on the brown box" is a preposition, then the point
    for s in range(len(phrase)):
        n = 0
        while s + n < len(phrase) and j + n < len(words) and phrase[s + n] == words[j + n]:
            n += 1
        while n and words[j + n - 1] in _TRAILING:
            n -= 1
        if n and heads & set(words[j : j + n]):
            best = max(best, n)
    return best


def _in_front(words: Sequence[str], i: int, k: int, sw: SceneWords) -> Match:
    """'in front of the person': the point there, a tray before a serve point."""
    person = _person(words, k)
    if person is None:
        return None
    front = [p for p in sw.scene.points if "in front of" in p.label]
    trays = [p for p in front if p.kind == PointKind.TRAY]
    chosen = trays if len(trays) == 1 else front
    if len(chosen) != 1:
        return None
    return Ref(RefKind.POINT, (chosen[0].name,), tuple(words[i : person[1]])), person[1]


# ---- objects ----------------------------------------------------------------------------


@dataclass
class _Phrase:
    start: int
    colour: str | None = None
    side: tuple[str, ...] = ()  # "the left cup": the areas of that side
    other: bool = False
    plural: bool = False
    head: str = ""
    water: bool | None = None  # "the full cup", "the cup with water", "the empty one"
    size: str | None = None  # "big" or "small": the scene says only which things are bulky
    colour_end: int = 0  # just after the colour word
    count: int | None = None  # "two blocks"


def _object(words: Sequence[str], i: int, sw: SceneWords, named: Named) -> Match:
    """[determiners] [colour, 'other', side, size words] noun | name | a bare colour."""
    if words[i] in sw.names and words[i] not in sw.point_phrases:
        return Ref(RefKind.OBJECT, (words[i],), (words[i],)), i + 1
    ph = _Phrase(start=i)
    j = i
    while _at(words, j) in W.DETERMINERS:
        ph.plural |= words[j] in ("both", "all", "these", "those", "their", "every", "each")
        j += 1
    j = _modifiers(words, j, sw, ph)
    word = _at(words, j)
    if word in _REST and j > i:
        return _rest(words, i, j + 1, sw, named)
    noun = singular(word, sw.all_nouns | W.GENERIC_NOUNS)
    if noun is None and word in ("one", "ones") and _one_is_said(words, j + 1, ph, sw):
        noun = "one"
    compound = singular(_at(words, j + 1), sw.all_nouns)
    if noun is not None and noun != "one" and compound is not None:
        j, word, noun = j + 1, words[j + 1], compound  # "the fruit bowl" is a bowl
    if noun is None:
        thing = singular(word, W.THING_NOUNS)
        if thing is not None:
            raise _missing(" ".join(words[_first_content(words, i, j) : j + 1]), thing, sw)
        if (
            ph.colour is None
            or ph.side
            or singular(word, W.POINT_NOUNS)
            or word in W.POINT_KIND_WORDS
        ):
            return None
        end, noun = ph.colour_end, ""  # a bare colour: "stack red on blue" ("purple next to")
    else:
        end = j + 1
        ph.plural |= word != noun and word != "one" or noun in W.MASS_NOUNS
    ph.head = noun
    try:
        names, end = _candidates(words, end, sw, ph, named)
    except TranslationError:
        if noun == "one" and ph.other and not ph.colour:
            return None  # "another one" may start another pile, not name a thing
        raise
    ref = Ref(RefKind.OBJECT, names, tuple(words[i:end]), plural=len(names) > 1, count=ph.count)
    return ref, end


_REST = W.word_set("rest others remainder")


def _rest(words: Sequence[str], i: int, end: int, sw: SceneWords, named: Named) -> Match:
    """'the rest (of the blocks)', 'the others': the things of that kind not named yet."""
    noun = None
    if _at(words, end) == "of":
        k = _skip(words, end + 1, W.DETERMINERS)
        noun = singular(_at(words, k), sw.all_nouns | W.GENERIC_NOUNS)
        end = k + 1 if noun or _at(words, k) == "them" else end
    objects = [o for o in sw.scene.objects if o.name not in named.names]
    if noun and noun not in W.GENERIC_NOUNS:
        objects = [o for o in objects if noun in sw.nouns[o.name]]
    elif named.names:
        objects = [o for o in objects if o.kind == sw.obj(named.names[-1]).kind]
    text = " ".join(words[i:end])
    if not objects:
        raise TranslationError(f"'{text}' names nothing: everything of that kind is named already")
    names = tuple(o.name for o in objects)
    return Ref(RefKind.OBJECT, names, tuple(words[i:end]), plural=True), end


def _one_is_said(words: Sequence[str], after: int, ph: _Phrase, sw: SceneWords) -> bool:
    """'the blue one', 'the empty one', 'the one in the middle', 'the one with water'."""
    if ph.colour or ph.other or ph.side or ph.water is not None or ph.size:
        return True
    return _area_after(words, after, sw) is not None or _water_after(words, after) is not None


def _modifiers(words: Sequence[str], j: int, sw: SceneWords, ph: _Phrase) -> int:
    while j < len(words):
        w = words[j]
        if w in sw.colours and ph.colour is None:
            ph.colour, ph.colour_end = w, j + 1
        elif w in ("other", "another"):
            ph.other = True
        elif w in ("remaining", "leftover"):
            ph.other = ph.plural = True
        elif w in ("left", "right", "middle") and _names_thing(words, j + 1, sw):
            area = sw.cell.area_phrases.get((w,))
            if area is None:
                raise TranslationError(f"'{w}': this cell has no {w} area; say which area")
            ph.side = sw.cell.side(area)
            j += 1 if _at(words, j + 1) in ("hand", "most") else 0  # "the right-hand cup"
        elif w in _SIDE_MOST and sw.cell.end_area(w):
            ph.side = sw.cell.side(sw.cell.end_area(w) or "")
        elif w in _WATER_ADJECTIVES:
            ph.water = _WATER_ADJECTIVES[w]
        elif w in _SIZES:
            ph.size = _SIZES[w]
        elif w in W.NUMBER_WORDS - {"one"}:
            ph.plural, ph.count = True, _NUMBERS.index(w) + 1
        elif w not in W.MODIFIERS or w in ("of", "water"):
            break
        j += 1
    return j


_NUMBERS = ("one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")
_SIDE_MOST = W.word_set("leftmost rightmost central")
_WATER_ADJECTIVES = {"full": True, "filled": True, "wet": True, "empty": False, "dry": False}
_SIZES = {
    **dict.fromkeys(("big", "large", "huge", "bigger", "larger", "biggest", "largest"), "big"),
    **dict.fromkeys(("small", "little", "tiny", "smaller", "smallest"), "small"),
}


def _names_thing(words: Sequence[str], j: int, sw: SceneWords) -> bool:
    """Whether a thing's noun follows: 'cup', 'one', 'hand cup' (right-hand), 'most block'."""
    if _at(words, j) in ("hand", "most"):
        j += 1
    return sw.is_object_noun(_at(words, j)) or _at(words, j) == "one"


def _first_content(words: Sequence[str], i: int, j: int) -> int:
    k = _skip(words, i, W.DETERMINERS)
    return min(k, j)


def _candidates(
    words: Sequence[str], end: int, sw: SceneWords, ph: _Phrase, named: Named
) -> tuple[tuple[str, ...], int]:
    """The objects the phrase fits, narrowed by water or an area said after it when it fits
    several, then by size."""
    text = " ".join(words[_first_content(words, ph.start, end) : end])
    names = tuple(o.name for o in _fitting(sw, ph, text, named))
    water = _water_after(words, end) if len(names) > 1 and not _fills(words, ph.start) else None
    if water is not None:
        wet, end = water
        names = tuple(n for n in names if _is_wet(sw.obj(n), wet))
        text = " ".join(words[_first_content(words, ph.start, end) : end])
    qualified = _area_after(words, end, sw) if len(names) > 1 else None
    if qualified and ph.plural and _at(words, qualified[1]) not in W.DESTINATION_PREPS:
        qualified = None  # "put the cups on the left": where to, unless a place follows
    if qualified:
        region, end = qualified
        names = tuple(n for n in names if sw.area[n] in region)
        text = " ".join(words[_first_content(words, ph.start, end) : end])
    if not names:
        raise _missing(text, ph.head, sw)
    if len(names) > 1 and ph.size and not ph.plural:
        names = _by_size(names, sw, ph.size, text)
    if len(names) > 1 and not ph.plural:
        raise TranslationError(
            f"'{text}' could mean {listing(names, 'or')}; say which (by colour, name or side)"
        )
    return names, end


def _fitting(sw: SceneWords, ph: _Phrase, text: str, named: Named) -> list[SceneObject]:
    mentioned = named.names
    """The objects the words before the noun, and the noun, fit."""
    objects = list(sw.scene.objects)
    if ph.head not in {"", "one"} | W.GENERIC_NOUNS:
        objects = [o for o in objects if ph.head in sw.nouns[o.name]]
    if ph.colour:
        coloured = [o for o in objects if o.color == ph.colour]
        if not coloured:
            raise _missing(text, ph.head or ph.colour, sw)
        objects = coloured
    if ph.other and ph.plural:  # "the other blocks", "the remaining cups"
        objects = [o for o in objects if o.name not in named.names]
    elif ph.other:
        objects = _other(objects, named)
    if ph.side:
        objects = [o for o in objects if sw.area[o.name] in ph.side]
    if ph.water is not None:
        objects = [o for o in objects if _is_wet(o, ph.water)]
    if ph.head == "one" and mentioned:  # "the blue one": of the kind just named, if any
        objects = [o for o in objects if o.kind == sw.obj(mentioned[-1]).kind] or objects
    return objects


def _other(objects: list[SceneObject], named: Named) -> list[SceneObject]:
    """'The other cup': the one not named yet, or the one of a pair not named since."""
    rest = named.other_of_group()
    paired = [o for o in objects if o.name == rest]
    return paired or [o for o in objects if o.name not in named.names] or objects


def _is_wet(o: SceneObject, wet: bool) -> bool:
    """Full: holds water; empty: a container without."""
    return o.has_water if wet else o.container and not o.has_water


def _by_size(names: tuple[str, ...], sw: SceneWords, size: str, text: str) -> tuple[str, ...]:
    """Big is bulky, small is not: the only size a scene records."""
    bulky = [n for n in names if sw.obj(n).bulky]
    chosen = bulky if size == "big" else [n for n in names if n not in bulky]
    if chosen and len(chosen) < len(names):
        return tuple(chosen)
    raise TranslationError(
        f"'{text}': the scene does not say which of {listing(names)} is {size} (it records only "
        "which things are bulky); say which by colour, name or side"
    )


_WATER_WORDS_AFTER = W.word_set(
    "that which is s has have contains containing holding with without no some of full filled "
    "empty water the"
)


def _water_after(words: Sequence[str], end: int) -> tuple[bool, int] | None:
    """'with water (in it)', 'full of water', 'that has no water', 'which is empty'."""
    k = end
    while _at(words, k) in _WATER_WORDS_AFTER:
        k += 1
    said = set(words[end:k])
    if not ("water" in said or said & {"full", "filled", "empty"} and said & {"is", "s"}):
        return None
    if words[k : k + 2] == ["in", "it"]:
        k += 2
    return not said & {"no", "without", "empty"}, k


def _fills(words: Sequence[str], start: int) -> bool:
    """'fill the cup with water': the water is what is poured, not which cup."""
    k = start - 1 if _at(words, start - 1) == "up" else start
    return k > 0 and words[k - 1] in W.FILL_VERBS


_RELATIVE = W.word_set("that which is are s sits sitting stands standing lies lying located")


def _area_after(
    words: Sequence[str], end: int, sw: SceneWords
) -> tuple[tuple[str, ...], int] | None:
    """'on the left', 'in the middle', 'from the right side', 'that is on the left' right
    after a noun."""
    if _at(words, end) in ("that", "which", "sitting", "standing", "lying", "located"):
        end = _skip(words, end, _RELATIVE)
    if _at(words, end) not in ("on", "in", "at", "from"):
        return None
    found = _area(words, end + 1, sw)
    return (found[0].region, found[1]) if found else None


def _missing(text: str, noun: str, sw: SceneWords) -> TranslationError:
    kind = [o.name for o in sw.scene.objects if noun in sw.nouns[o.name]]
    everything = [o.name for o in sw.scene.objects]
    if kind:
        has = f"the scene's {noun}s are {listing(kind)}"
    elif noun in W.COLOURS or noun in ("", "one"):
        has = f"the scene has {listing(everything)}"
    else:
        has = f"{noun}s: the scene has none; it has {listing(everything)}"
    return TranslationError(f"could not place: '{text}' ({has})")


def _refuse_unknown_adjective(words: Sequence[str], i: int, sw: SceneWords) -> None:
    """'the mauve cube': a word the reader does not know, right before a thing's noun."""
    word, after = words[i], _at(words, i + 1)
    if word.isalpha() and word not in sw.known and sw.is_object_noun(after):
        noun = singular(after, sw.all_nouns | W.GENERIC_NOUNS | W.THING_NOUNS) or after
        raise _missing(f"{word} {after}", noun, sw)


# ---- pronouns ---------------------------------------------------------------------------


def resolve_pronouns(items: Sequence[Item], sw: SceneWords) -> list[Item]:
    """'it' is the last single thing named; 'them' the last group ('the apple and the pear')."""
    out: list[Item] = []
    singles: list[Ref] = []  # object refs not part of a group, most recent last
    groups: list[tuple[str, ...]] = []
    last_object = -1
    clause_start = 0  # how many singles were named before this clause began
    for k, item in enumerate(items):
        if isinstance(item, str) and (item in W.CLAUSE_BREAKS or item in W.SENTENCE_ENDS):
            clause_start = len(singles)
        if isinstance(item, Ref) and item.kind in (RefKind.PRONOUN, RefKind.HOME, RefKind.WATER):
            # "put the banana in it": it is not the banana, named in the same clause
            earlier = singles[:clause_start] or singles
            if item.kind is RefKind.PRONOUN and not item.plural:
                earlier = _after_pour(items, k, earlier, sw) or _foreground(earlier, items)
            if item.kind is RefKind.PRONOUN and item.plural and not groups:
                item = _all_of_them(items, k, item, sw)
            if item.kind is not RefKind.OBJECT:
                item = _resolved(item, earlier, groups)
        if isinstance(item, Ref) and item.kind is RefKind.OBJECT:
            between = out[last_object + 1 :]
            if last_object >= 0 and between and all(w in (",", "and", "or") for w in between):
                previous = out[last_object]
                assert isinstance(previous, Ref)
                if singles and singles[-1] is previous:
                    singles.pop()
                groups[-1] = (*groups[-1], *item.names)
            else:
                groups.append(item.names)
                if not item.plural:
                    singles.append(item)
            last_object = len(out)
        out.append(item)
    return out


_SOURCE_WORDS = W.word_set("from using of")
_TIDY_WORDS = W.STORE_VERBS | W.BACK_WORDS


def _after_pour(items: Sequence[Item], k: int, singles: list[Ref], sw: SceneWords) -> list[Ref]:
    """'Pour the blue cup into the yellow one, then put it away': after a pour, 'it' that is
    put away or back is the cup poured from; 'it' that is served is the cup poured into."""
    before = [w for w in items[:k] if isinstance(w, str)]
    if not any(w in W.POUR_VERBS | W.FILL_VERBS for w in before):
        return []
    clause = _clause_around(items, k)
    words = {w for w in clause if isinstance(w, str)}
    store = sw.scene.points_of(PointKind.STORE)
    tidies = bool(words & _TIDY_WORDS) or any(
        isinstance(r, Ref) and r.kind is RefKind.POINT and {p.name for p in store} & set(r.names)
        for r in clause
    )
    serves = bool(words & W.SERVE_VERBS) or any(
        isinstance(r, Ref) and r.kind is RefKind.PERSON for r in clause
    )
    if tidies == serves:
        return []
    cups = [r for r in singles if len(r.names) == 1 and sw.obj(r.names[0]).container]
    wanted = [r for r in cups if sw.obj(r.names[0]).has_water == tidies]
    return wanted[-1:]


def _all_of_them(items: Sequence[Item], k: int, ref: Ref, sw: SceneWords) -> Ref:
    """'Stack them all on the tray: ...' with nothing named before: every thing that can be
    moved into place (not a container others go in)."""
    said_all = items[k + 1 : k + 2] == ["all"] or items[max(0, k - 2) : k] == ["all", "of"]
    things = [o.name for o in sw.scene.objects if not o.container]
    if not said_all or not things:
        return ref
    return Ref(RefKind.OBJECT, tuple(things), ref.words, plural=True, pronoun=True)


def _clause_around(items: Sequence[Item], k: int) -> list[Item]:
    def is_break(item: Item) -> bool:
        return isinstance(item, str) and (item in W.CLAUSE_BREAKS or item in W.SENTENCE_ENDS)

    start = next((j + 1 for j in range(k - 1, -1, -1) if is_break(items[j])), 0)
    end = next((j for j in range(k + 1, len(items)) if is_break(items[j])), len(items))
    return list(items[start:end])


def _foreground(singles: list[Ref], items: Sequence[Item]) -> list[Ref]:
    """'Fill the yellow cup with the blue cup's water, then hand it over': 'it' is the thing
    acted on, not one named as the source ('from the blue cup') or the owner of the water."""
    position = {id(item): k for k, item in enumerate(items)}

    def background(ref: Ref) -> bool:
        k = position.get(id(ref), -1)
        before = items[k - 1] if k > 0 else None
        after = items[k + 1] if 0 <= k < len(items) - 1 else None
        water_after = isinstance(after, Ref) and after.kind is RefKind.WATER
        return water_after or (isinstance(before, str) and before in _SOURCE_WORDS)

    kept = [r for r in singles if not background(r)]
    return kept or singles


def _resolved(ref: Ref, singles: list[Ref], groups: list[tuple[str, ...]]) -> Ref:
    if ref.kind is RefKind.WATER:
        if ref.words[0] != "its":
            return ref
        return replace(ref, names=singles[-1].names if singles else ())
    plural = ref.plural
    several = [g for g in groups if len(g) > 1]
    if plural and several:
        names = several[-1]
    elif not plural and singles:
        names = singles[-1].names
    elif groups:
        names = groups[-1]
    else:
        raise TranslationError(f"'{ref.text}' does not refer to anything named before it")
    if ref.kind is RefKind.HOME:
        return Ref(RefKind.POINT, tuple(spot_name(n) for n in names), ref.words, plural)
    return Ref(RefKind.OBJECT, names, ref.words, plural=len(names) > 1, pronoun=True)
