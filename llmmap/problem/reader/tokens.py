"""An instruction as words: lower case, scene names kept whole, English only."""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Collection

from llmmap.errors import TranslationError
from llmmap.problem.reader.words import word_set

_TOKEN = re.compile(r"[a-z][a-z0-9_]*|\d+|[,;:.!?]")
# Function words of other languages that English sentences do not use.
_FOREIGN = word_set(
    "der die das und auf den dem ein eine nicht mit bitte stelle lege le la les et sur dans "
    "une des du mettez mets el los las y en pon sobre il lo gli sul metti della nella"
)
_ENGLISH = word_set("the and on in to of with from then put please it into onto")


def words_of(text: str, names: Collection[str]) -> list[str]:
    """Return the instruction's words and punctuation; a scene name like red_block stays whole."""
    refuse_non_english(text)
    plain = unicodedata.normalize("NFKC", text).lower().replace("\u2019", "'")
    plain = re.sub(r"'s\b", "", plain).replace("-", " ")
    plain = re.sub(r"\btop(s|ping|ped)? up\b", "fill up", plain)  # "top up the cup"
    words: list[str] = []
    for token in _TOKEN.findall(plain):
        if "_" in token and token not in names:
            words += [part for part in token.split("_") if part]
        else:
            words.append(token)
    return words


# A goal says what must hold at the end; these say what must not, or only when.
_NOT_GOALS = {
    "not": "not",
    "don": "don't",
    "dont": "don't",
    "never": "never",
    "doesn": "doesn't",
    "shouldn": "shouldn't",
    "mustn": "mustn't",
    "unless": "unless",
    "except": "except",
    "instead": "instead",
    "avoid": "avoid",
}


def refuse_conditions(words: Collection[str]) -> None:
    """'Don't touch the red block', 'unless it is there': the reader reads only what to do."""
    said = [_NOT_GOALS[w] for w in words if w in _NOT_GOALS]
    if said:
        raise TranslationError(
            f"could not place: '{said[0]}' -- the built-in reader reads what should be done, "
            "not what should not, nor conditions; say only the goal"
        )


def refuse_non_english(text: str) -> None:
    """The reader knows English words only; say so instead of failing on every word."""
    letters = [c for c in text if c.isalpha()]
    foreign = [c for c in letters if not c.isascii()]
    if letters and len(foreign) > max(2, len(letters) // 10):
        raise TranslationError(
            "the instruction is not in English (non-Latin letters); the built-in reader reads "
            "English only"
        )
    words = set(re.findall(r"[a-z]+", text.lower()))
    if len(words & _FOREIGN) >= 2 and len(words & _FOREIGN) > len(words & _ENGLISH):
        found = ", ".join(sorted(words & _FOREIGN))
        raise TranslationError(
            f"the instruction does not look like English ({found}); the built-in reader reads "
            "English only"
        )
