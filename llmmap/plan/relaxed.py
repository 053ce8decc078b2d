"""Reachability when deletes are ignored: which actions can ever fire, and how soon."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from llmmap.pddl.grounding import GroundAction
from llmmap.pddl.model import Atom


@dataclass(frozen=True)
class Layers:
    """The first relaxed layer of every reachable fact and action (actions of layer t fire at
    step t + 1; facts of layer 0 are the initial ones)."""

    fact_layer: dict[Atom, int]
    action_layer: dict[int, int]  # index into the action sequence -> layer

    def depth(self, goal: Iterable[Atom]) -> int | None:
        """Return the layer at which every goal fact is reached, or None if one never is.

        No plan of fewer parallel steps exists: whatever holds after t steps of the real task
        lies within the first t relaxed layers."""
        layers = [self.fact_layer.get(g) for g in goal]
        if any(t is None for t in layers):
            return None
        return max((t for t in layers if t is not None), default=0)


def relaxed_layers(actions: Sequence[GroundAction], init: Iterable[Atom]) -> Layers:
    """Run the delete relaxation layer by layer from the initial facts."""
    waiting = [len(a.pre) for a in actions]
    needed_by: dict[Atom, list[int]] = defaultdict(list)
    for i, a in enumerate(actions):
        for f in a.pre:
            needed_by[f].append(i)
    fact_layer = {f: 0 for f in init}
    action_layer: dict[int, int] = {}
    ready = [i for i, n in enumerate(waiting) if n == 0]
    for f in fact_layer:
        ready += _release(f, needed_by, waiting)
    t = 0
    # Actions share their add sets (grounding makes each once): one seen before adds nothing.
    seen: set[frozenset[Atom]] = set()
    while ready:
        new: list[Atom] = []
        for i in ready:
            action_layer[i] = t
            add = actions[i].add
            if add in seen:
                continue
            seen.add(add)
            for f in add:
                if f not in fact_layer:
                    fact_layer[f] = t + 1
                    new.append(f)
        ready = [b for f in new for b in _release(f, needed_by, waiting)]
        t += 1
    return Layers(fact_layer, action_layer)


def _release(fact: Atom, needed_by: dict[Atom, list[int]], waiting: list[int]) -> list[int]:
    """Count a fact as reached; return the actions whose last missing precondition it was."""
    out = []
    for i in needed_by.get(fact, ()):
        waiting[i] -= 1
        if waiting[i] == 0:
            out.append(i)
    return out
