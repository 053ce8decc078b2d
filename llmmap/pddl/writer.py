"""Write the typed model back to PDDL text that any planner reads."""

from __future__ import annotations

from collections.abc import Iterable

from llmmap.pddl.model import Atom, Problem


def atoms_to_pddl(atoms: Iterable[Atom], indent: str = "    ") -> str:
    return "\n".join(indent + str(a) for a in atoms)


def goal_to_pddl(goal: Iterable[Atom]) -> str:
    atoms = list(goal)
    if len(atoms) == 1:
        return str(atoms[0])
    return "(and " + " ".join(str(a) for a in atoms) + ")"


def problem_to_pddl(problem: Problem) -> str:
    """Return the problem as PDDL, objects grouped by type and atoms sorted for stable diffs."""
    by_type: dict[str, list[str]] = {}
    for name, typ in problem.objects.items():
        by_type.setdefault(typ, []).append(name)
    objects = "\n".join(f"    {' '.join(names)} - {typ}" for typ, names in by_type.items())
    goal = "\n".join(f"      {a}" for a in problem.goal)
    return (
        f"(define (problem {problem.name})\n"
        f"  (:domain {problem.domain_name})\n"
        f"  (:objects\n{objects}\n  )\n"
        f"  (:init\n{atoms_to_pddl(sorted(problem.init))}\n  )\n"
        f"  (:goal\n    (and\n{goal}\n    )\n  )\n"
        ")\n"
    )
