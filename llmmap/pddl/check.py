"""Check a problem against its domain: every name known, every atom of the right shape."""

from __future__ import annotations

from llmmap.errors import PddlError
from llmmap.pddl.model import Atom, Domain, Problem


def problem_errors(domain: Domain, problem: Problem) -> list[str]:
    """Return every mismatch between the problem and the domain, one readable line each."""
    errors: list[str] = []
    if problem.domain_name != domain.name:
        errors.append(f"problem is for domain {problem.domain_name!r}, expected {domain.name!r}")
    for name, typ in problem.objects.items():
        if typ not in domain.types:
            errors.append(f"object {name!r} has unknown type {typ!r}")
        if name in domain.constants:
            errors.append(f"object {name!r} is already a constant of the domain")
    objects = problem.all_objects(domain)
    for where, atoms in (("init", sorted(problem.init)), ("goal", problem.goal)):
        errors += [f"{where}: {e}" for a in atoms for e in atom_errors(domain, objects, a)]
    if not problem.goal:
        errors.append("goal: the goal is empty")
    return errors


def atom_errors(domain: Domain, objects: dict[str, str], atom: Atom) -> list[str]:
    """Return what is wrong with a ground atom: unknown predicate, arity, objects, types."""
    pred = domain.predicates.get(atom.predicate)
    if pred is None:
        known = ", ".join(sorted(domain.predicates))
        return [f"{atom}: unknown predicate {atom.predicate!r} (known: {known})"]
    if len(atom.args) != pred.arity:
        return [f"{atom}: {atom.predicate} takes {pred.arity} arguments, got {len(atom.args)}"]
    errors = []
    for arg, param in zip(atom.args, pred.params, strict=True):
        if arg not in objects:
            errors.append(f"{atom}: unknown object {arg!r}")
        elif not domain.is_subtype(objects[arg], param.type):
            errors.append(
                f"{atom}: {arg!r} has type {objects[arg]}, {atom.predicate} needs type {param.type}"
            )
    return errors


def check_problem(domain: Domain, problem: Problem) -> None:
    """Raise PddlError listing every mismatch, or return when the problem fits the domain."""
    errors = problem_errors(domain, problem)
    if errors:
        raise PddlError("the problem does not fit the domain:\n  " + "\n  ".join(errors))
