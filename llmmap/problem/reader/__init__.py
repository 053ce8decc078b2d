"""The built-in reader: the goal an English instruction asks for, in the scene's names.

One reader for every task, built from three steps:

1. `references` finds the phrases that name scene things ("the cup on the left", "the
   brown box", "it") and resolves them against the scene;
2. `segments` cuts the instruction into clauses, and hands tower descriptions to `towers`;
   `clauses` reads every other clause for a request (pour, serve, put, push, lift ...) from
   its verb and the roles of what it names;
3. `goals` turns the requests into goal atoms by the project's goal conventions.

It is deterministic and errs loudly: a thing the scene lacks, a name that fits several
things, or words it cannot place raise a TranslationError that says so in one line.
"""

from __future__ import annotations

from llmmap.errors import TranslationError
from llmmap.pddl.model import Atom
from llmmap.problem.reader import goals as G
from llmmap.problem.reader.clauses import read_clause, with_places
from llmmap.problem.reader.references import SceneWords, chunk, resolve_pronouns
from llmmap.problem.reader.segments import READS, cannot_read, clauses, split_towers
from llmmap.problem.reader.tokens import refuse_conditions, words_of
from llmmap.problem.reader.towers import read_piles
from llmmap.scene.model import Scene

__all__ = ["READS", "translate_goal"]


def translate_goal(scene: Scene, instruction: str) -> tuple[Atom, ...]:
    """Return the goal atoms the instruction asks for, in the scene's names."""
    sw = SceneWords(scene)
    words = words_of(instruction, sw.names)
    if not any(w.isalpha() for w in words):
        raise TranslationError("the instruction has no words to read")
    refuse_conditions(words)
    items = resolve_pronouns(chunk(words, sw), sw)
    towers, rest = split_towers(items, sw)
    requests: list[G.Request] = [G.Tower(p) for t in towers for p in read_piles(t)]
    for clause in with_places(clauses(rest), sw):
        requests += read_clause(clause, sw)
    if not requests:
        unknown = [w for w in words if w.isalpha() and w not in sw.known]
        raise cannot_read(unknown or [w for w in words if w.isalpha()])
    return G.goal_atoms(requests, sw)
