"""The semi-naive grounder against brute force, on a domain made to exercise its join paths:
constants, a variable repeated in one atom, a parameter no precondition mentions, a schema
without preconditions and a subtype."""

from itertools import product

from llmmap.pddl.grounding import ground, instantiate
from llmmap.pddl.parser import parse_domain, parse_problem

DOMAIN = """
(define (domain joins)
 (:requirements :strips :typing)
 (:types hand thing - object block - thing)
 (:constants left - hand home - thing)
 (:predicates (at ?t - thing ?p - thing) (same ?a - thing ?b - thing) (free ?h - hand)
              (held ?t - thing ?h - hand) (marked ?t - thing) (started))
 (:action start :parameters () :precondition (and) :effect (started))
 (:action grab :parameters (?h - hand ?t - block)
  :precondition (and (started) (free ?h) (at ?t home)) :effect (and (held ?t ?h) (not (free ?h))))
 (:action twin :parameters (?t - thing ?u - thing)
  :precondition (and (same ?t ?t) (at ?t ?u)) :effect (marked ?t))
 (:action tag :parameters (?t - block ?any - thing)
  :precondition (and (held ?t left)) :effect (and (marked ?any) (free left)))
 (:action stay :parameters (?t - thing) :precondition (and (marked ?t)) :effect (marked ?t)))
"""

PROBLEM = """
(define (problem joins1) (:domain joins)
 (:objects right - hand b1 b2 - block spot - thing)
 (:init (free left) (free right) (at b1 home) (at b2 spot) (same b1 b1) (same spot b2)
        (same spot spot) (at spot b1))
 (:goal (and (marked b2))))
"""


def _brute_force(domain, problem):
    objects = problem.all_objects(domain)
    reached = set(problem.init)
    found = {}
    changed = True
    while changed:
        changed = False
        for schema in domain.actions.values():
            choices = [
                [o for o, t in objects.items() if domain.is_subtype(t, p.type)]
                for p in schema.params
            ]
            for args in product(*choices):
                action = instantiate(domain, objects, schema, args)
                key = (schema.name, args)
                if key in found or not action.pre <= reached:
                    continue
                found[key] = action
                changed |= not action.add <= reached
                reached |= action.add
    return {a for a in found.values() if a.delete or not a.add <= a.pre}


def test_grounding_matches_brute_force():
    domain, problem = parse_domain(DOMAIN), parse_problem(PROBLEM)
    task = ground(domain, problem)
    assert set(task.actions) == _brute_force(domain, problem)
    names = {a.name for a in task.actions}
    assert {"start", "grab", "twin", "tag"} <= names and "stay" not in names
    # ?any is in no precondition: every thing is tagged.
    assert {a.args for a in task.actions if a.name == "tag"} == {
        ("b1", a) for a in ("b1", "b2", "home", "spot")
    }
    # (same ?t ?t) holds for b1 and spot only.
    assert {a.args[0] for a in task.actions if a.name == "twin"} == {"b1", "spot"}
