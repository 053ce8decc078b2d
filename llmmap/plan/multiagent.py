"""The multi-agent view of the bimanual domain: each hand an agent, for multi-agent planners.

Built from the parsed Domain and Problem, never from a second domain file:

* Every object or constant of type `hand` becomes an agent of the same (lower-case) name.
* A skill with one hand parameter becomes an action of each agent, the hand fixed to it.
* A joint skill (co_hold, co_move_to: no hand parameter, both hands named as constants) is an
  action of the first agent only: unified-planning (UP) cannot express an action of two
  agents (upstream issue #631).
* A predicate that names a hand goes one of three ways, decided by what the joint skills do
  with the OTHER hand:
  - written (available, lifting): a shared fluent of `ma_environment` that keeps its hand
    argument, over objects `left_hand`/`right_hand`.  UP refuses an effect on another
    agent's fluent (`Effect` rejects a `Dot`), so co_hold could not otherwise make the
    right hand hold; and UP forbids an object named like an agent, hence the suffix.
  - only read (control, arm_access): a public fluent of each agent with the hand argument
    dropped, read by the joint skill as `Dot(right, arm_access(a))`.
  - neither (arm_at): a private fluent of each agent, hand argument dropped.
  Every other predicate is a shared fluent of `ma_environment`.
* PDDL's root type `object` is called `thing` in the view: FMAP's MA-PDDL parser recurses
  forever on a user type named `object` (a StackOverflowError, after which FMAP hangs).

Measured with FMAP on 4- and 5-block stacking, the fully shared variant (every hand
predicate on the environment) and a variant without joint skills (all hand predicates
private) were no faster than this one; FMAP's time goes into its search, not the privacy.

A plan of the view maps back to our ground actions by putting the agent back as the hand
argument (`to_ground_action`), so the same executor checks it.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from llmmap.errors import PddlError, PlannerCrashed
from llmmap.pddl.grounding import GroundAction, instantiate
from llmmap.pddl.model import ROOT_TYPE, ActionSchema, Atom, Domain, Problem
from llmmap.plan.unified import refuse_either_parameters, up_environment

if TYPE_CHECKING:
    from unified_planning.model.multi_agent import MultiAgentProblem

ROOT_ALIAS = "thing"  # the view's name for PDDL's root type "object"


@dataclass(frozen=True)
class HandSplit:
    """The agents, and where each predicate that names a hand goes in the view."""

    hands: tuple[str, ...]
    hand_arg: Mapping[str, int]  # predicate naming a hand -> index of that argument
    shared: frozenset[str]  # kept whole on the environment, over hand objects
    public: frozenset[str]  # agent fluents other agents may read

    @property
    def private(self) -> frozenset[str]:
        return frozenset(self.hand_arg) - self.shared - self.public

    def hand_object(self, hand: str) -> str:
        """The environment object standing for a hand: UP forbids an object named as an agent."""
        return f"{hand}_hand"


def hand_split(domain: Domain, problem: Problem) -> HandSplit:
    """Return the agents and how each predicate splits between agents and environment."""
    objects = problem.all_objects(domain)
    hands = tuple(n for n, t in objects.items() if domain.is_subtype(t, domain.agent_type))
    hand_arg: dict[str, int] = {}
    for pred in domain.predicates.values():
        agent = domain.agent_type
        where = [i for i, p in enumerate(pred.params) if domain.is_subtype(p.type, agent)]
        if len(where) > 1:
            raise PddlError(f"multi-agent view: predicate {pred.name} names two hands")
        if where:
            hand_arg[pred.name] = where[0]
    if not hands:
        raise PddlError("multi-agent view: the problem has no hands")

    def about_other(atom: Atom) -> bool:
        i = hand_arg.get(atom.predicate)
        return i is not None and atom.args[i] != hands[0]

    read: set[str] = set()
    written: set[str] = set()
    for schema in domain.actions.values():
        if _hand_param(domain, schema) is None:  # a joint skill, done by the first hand
            read |= {a.predicate for a in schema.precondition if about_other(a)}
            written |= {a.predicate for a in (*schema.add, *schema.delete) if about_other(a)}
    return HandSplit(hands, hand_arg, frozenset(written), frozenset(read - written))


def _hand_param(domain: Domain, schema: ActionSchema) -> int | None:
    where = [i for i, p in enumerate(schema.params) if domain.is_subtype(p.type, domain.agent_type)]
    if len(where) > 1:
        raise PddlError(f"multi-agent view: skill {schema.name} takes two hand parameters")
    return where[0] if where else None


def build_ma_problem(domain: Domain, problem: Problem) -> MultiAgentProblem:
    """Return the multi-agent view of the problem as a unified-planning MultiAgentProblem."""
    env = up_environment()
    from unified_planning.model import Fluent, InstantaneousAction, Object
    from unified_planning.model.multi_agent import Agent, MultiAgentProblem

    split = hand_split(domain, problem)
    em, tm = env.expression_manager, env.type_manager
    ma = MultiAgentProblem(problem.name, environment=env)

    types: dict[str, Any] = {}

    def user_type(name: str) -> Any:
        if name not in types:
            parent = domain.types.get(name, ROOT_TYPE)
            father = None if parent in (name, ROOT_TYPE) else user_type(parent)
            # A user type called "object" would be its own parent in MA-PDDL, and FMAP's
            # parser recurses on it until the stack overflows.
            renamed = ROOT_ALIAS if name == ROOT_TYPE else name
            if renamed == ROOT_ALIAS and ROOT_ALIAS in domain.types:
                raise PddlError(f"multi-agent view: the type name {ROOT_ALIAS!r} is taken")
            types[name] = tm.UserType(renamed, father)
        return types[name]

    fluents: dict[str, Any] = {}
    for pred in domain.predicates.values():
        drop = None if pred.name in split.shared else split.hand_arg.get(pred.name)
        sig = OrderedDict(
            (q.name.lstrip("?"), user_type(domain.widened(q.type)))
            for i, q in enumerate(pred.params)
            if i != drop
        )
        fluents[pred.name] = Fluent(pred.name, tm.BoolType(), sig, environment=env)
        if pred.name not in split.hand_arg or pred.name in split.shared:
            ma.ma_environment.add_fluent(fluents[pred.name], default_initial_value=False)

    agents = {h: Agent(h, ma) for h in split.hands}
    for agent in agents.values():
        for name in split.public:
            agent.add_public_fluent(fluents[name], default_initial_value=False)
        for name in split.private:
            agent.add_private_fluent(fluents[name], default_initial_value=False)
        ma.add_agent(agent)

    objects = {
        n: Object(n, user_type(t), env)
        for n, t in problem.all_objects(domain).items()
        if not domain.is_subtype(t, domain.agent_type)
    }
    if split.shared:
        for hand in split.hands:
            if split.hand_object(hand) in objects:
                raise PddlError(f"multi-agent view: object {split.hand_object(hand)!r} is taken")
            objects[hand] = Object(split.hand_object(hand), user_type(domain.agent_type), env)
    ma.add_objects(objects.values())

    typed = problem.all_objects(domain)

    def term(arg: str, binding: Mapping[str, Any]) -> Any:
        return binding[arg] if arg.startswith("?") else objects[arg]

    def expression(atom: Atom, owner: str | None, binding: Mapping[str, Any]) -> Any:
        """Our atom as an expression of the view; `owner` is the agent that acts, if any."""
        fluent = fluents[atom.predicate]
        at = split.hand_arg.get(atom.predicate)
        if at is None:
            return em.FluentExp(fluent, [term(a, binding) for a in atom.args])
        # A skill's hand parameter is fixed to the agent doing it.
        hand = owner if atom.args[at].startswith("?") else atom.args[at]
        if hand not in agents:
            raise PddlError(f"multi-agent view: {atom} names an unknown hand {hand!r}")
        rest = [term(a, binding) for i, a in enumerate(atom.args) if i != at]
        if atom.predicate in split.shared:
            return em.FluentExp(fluent, [*rest[:at], objects[hand], *rest[at:]])
        exp = em.FluentExp(fluent, rest)
        return exp if hand == owner else em.Dot(agents[hand], exp)

    refuse_either_parameters(domain, "the multi-agent view")
    for schema in domain.actions.values():
        hand_at = _hand_param(domain, schema)
        owners = split.hands[:1]
        if hand_at is not None:  # the agents whose type fits the parameter's
            kind = schema.params[hand_at].type
            owners = tuple(h for h in split.hands if domain.is_subtype(typed[h], kind))
        for owner in owners:
            params = OrderedDict(
                (p.name.lstrip("?"), user_type(p.type))
                for i, p in enumerate(schema.params)
                if i != hand_at
            )
            action = InstantaneousAction(schema.name, params, env)
            binding = {
                p.name: action.parameter(p.name.lstrip("?"))
                for i, p in enumerate(schema.params)
                if i != hand_at
            }
            for atom in schema.precondition:
                action.add_precondition(expression(atom, owner, binding))
            for atom in schema.delete:
                if atom not in schema.add:
                    action.add_effect(expression(atom, owner, binding), False)
            for atom in schema.add:
                action.add_effect(expression(atom, owner, binding), True)
            agents[owner].add_action(action)

    for atom in sorted(problem.init):
        ma.set_initial_value(expression(atom, None, {}), True)
    for atom in problem.goal:
        ma.add_goal(expression(atom, None, {}))
    return ma


def to_ground_action(
    domain: Domain, problem: Problem, action: str, agent: str, args: Sequence[str]
) -> GroundAction:
    """Return our ground action for an action of the view done by `agent`."""
    schema = domain.actions.get(action)
    if schema is None:
        raise PlannerCrashed(f"the multi-agent plan has an unknown action {action!r}")
    full = list(args)
    hand_at = _hand_param(domain, schema)
    if hand_at is not None:
        full.insert(hand_at, agent)
    try:
        return instantiate(domain, problem.all_objects(domain), schema, tuple(full))
    except PddlError as e:
        raise PlannerCrashed(f"the multi-agent plan has an action that does not fit: {e}") from e
