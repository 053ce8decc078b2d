"""The multi-agent view of the bimanual domain: each hand an agent, for multi-agent planners.

Built from the parsed Domain and Problem, never from a second domain file:

* Every object or constant of type `hand` becomes an agent of the same (lower-case) name,
  however many hands the robot cell has.
* A skill with one hand parameter becomes an action of each agent, the hand fixed to it.
* A joint skill (co_hold, co_move_to: two hand parameters, ?h1 ?h2) is an action of its first
  hand's agent, one per second hand, named `co_hold_with_right`: unified-planning (UP) cannot
  express an action of two agents (upstream issue #631), nor a parameter ranging over agents.
  A predicate that names two hands (partners) must be static: it is decided while the view is
  built (an action whose pair is not partners is left out) and is not a fluent of the view.
  A skill with no hand parameter (hands named as constants) belongs to the first agent.
* A predicate that names one hand goes one of three ways, decided by what the joint skills do
  with the OTHER hand:
  - written (available, lifting): a shared fluent of `ma_environment` that keeps its hand
    argument, over objects `left_hand`/`right_hand`.  UP refuses an effect on another
    agent's fluent (`Effect` rejects a `Dot`), so co_hold could not otherwise make the
    second hand hold; and UP forbids an object named like an agent, hence the suffix.
  - only read (control, arm_access): a public fluent of each agent with the hand argument
    dropped, read by the joint skill as `Dot(right, arm_access(a))`.
  - neither (arm_at): a private fluent of each agent, hand argument dropped.
  Every other predicate is a shared fluent of `ma_environment`.
* PDDL's root type `object` is called `thing` in the view: FMAP's MA-PDDL parser recurses
  forever on a user type named `object` (a StackOverflowError, after which FMAP hangs).

Measured with FMAP on 4- and 5-block stacking, the fully shared variant (every hand
predicate on the environment) and a variant without joint skills (all hand predicates
private) were no faster than this one; FMAP's time goes into its search, not the privacy.

A plan of the view maps back to our ground actions by putting the agent (and a joint skill's
second hand) back as the hand arguments (`to_ground_action`), so the same executor checks it.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from itertools import product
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
    hand_arg: Mapping[str, int]  # predicate naming one hand -> index of that argument
    shared: frozenset[str]  # kept whole on the environment, over hand objects
    public: frozenset[str]  # agent fluents other agents may read
    static_pairs: frozenset[str] = frozenset()  # predicates naming two hands: never change

    @property
    def private(self) -> frozenset[str]:
        return frozenset(self.hand_arg) - self.shared - self.public

    def hand_object(self, hand: str) -> str:
        """The environment object standing for a hand: UP forbids an object named as an agent."""
        return f"{hand}_hand"


@dataclass(frozen=True)
class ViewAction:
    """An action of one agent in the view: a skill with its hand parameters fixed."""

    name: str  # the skill's name, or `co_hold_with_right` for a joint skill's second hand
    schema: ActionSchema
    owner: str  # the agent that does it
    hands: Mapping[str, str]  # hand parameter -> the hand it is fixed to (the owner's too)


def hand_split(domain: Domain, problem: Problem) -> HandSplit:
    """Return the agents and how each predicate splits between agents and environment."""
    objects = problem.all_objects(domain)
    hands = tuple(n for n, t in objects.items() if domain.is_subtype(t, domain.agent_type))
    if not hands:
        raise PddlError("multi-agent view: the problem has no hands")
    hand_arg: dict[str, int] = {}
    pairs: set[str] = set()
    for pred in domain.predicates.values():
        where = _hand_places(domain, pred.params)
        if len(where) > 1:
            pairs.add(pred.name)
        elif where:
            hand_arg[pred.name] = where[0]
    changed = {a.predicate for s in domain.actions.values() for a in (*s.add, *s.delete)}
    if pairs & changed:
        raise PddlError(
            f"multi-agent view: predicate {sorted(pairs & changed)[0]} names two hands and "
            "changes; only a static one (such as partners) can be decided for the view"
        )

    read: set[str] = set()
    written: set[str] = set()
    for schema in domain.actions.values():
        places = _hand_places(domain, schema.params)
        if len(places) == 1:
            continue
        # A joint skill, done by its first hand (or by the first agent): what it does with the
        # other hands decides where their predicates go.
        mine = schema.params[places[0]].name if places else hands[0]

        def about_other(atom: Atom, mine: str = mine) -> bool:
            i = hand_arg.get(atom.predicate)
            return i is not None and atom.args[i] != mine

        read |= {a.predicate for a in schema.precondition if about_other(a)}
        written |= {a.predicate for a in (*schema.add, *schema.delete) if about_other(a)}
    public = frozenset(read - written)
    return HandSplit(hands, hand_arg, frozenset(written), public, frozenset(pairs))


def _hand_places(domain: Domain, params: Sequence[Any]) -> list[int]:
    """The positions of the parameters of the agent type."""
    return [i for i, p in enumerate(params) if domain.is_subtype(p.type, domain.agent_type)]


def view_actions(domain: Domain, problem: Problem, split: HandSplit) -> list[ViewAction]:
    """Every action of every agent: one per agent for a one-hand skill; for a joint skill, one
    per first hand and further hands whose static pair facts (partners) hold at the start."""
    typed = problem.all_objects(domain)
    actions: list[ViewAction] = []
    for schema in domain.actions.values():
        places = _hand_places(domain, schema.params)
        if not places:  # hands named as constants: the first agent does it
            actions.append(ViewAction(schema.name, schema, split.hands[0], {}))
            continue
        choices = [
            [h for h in split.hands if domain.is_subtype(typed[h], schema.params[i].type)]
            for i in places
        ]
        for chosen in product(*choices):
            hands = {schema.params[i].name: h for i, h in zip(places, chosen, strict=True)}
            if not _pairs_hold(schema, hands, split, problem):
                continue
            name = schema.name if len(chosen) == 1 else f"{schema.name}_with_{'_'.join(chosen[1:])}"
            actions.append(ViewAction(name, schema, chosen[0], hands))
    taken = {a.name for a in actions if a.name != a.schema.name} & set(domain.actions)
    if taken:
        raise PddlError(f"multi-agent view: the action name {sorted(taken)[0]!r} is taken")
    return actions


def _pairs_hold(
    schema: ActionSchema, hands: Mapping[str, str], split: HandSplit, problem: Problem
) -> bool:
    """Whether the skill's static facts about two hands hold for these hands at the start."""
    for atom in schema.precondition:
        if atom.predicate not in split.static_pairs:
            continue
        if any(a.startswith("?") and a not in hands for a in atom.args):
            raise PddlError(
                f"multi-agent view: {schema.name}: {atom} names a parameter that is not a hand"
            )
        ground = Atom(atom.predicate, tuple(hands.get(a, a) for a in atom.args))
        if ground not in problem.init:
            return False
    return True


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
        if pred.name in split.static_pairs:
            continue  # decided while the actions are built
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

    def term(arg: str, binding: Mapping[str, Any]) -> Any:
        return binding[arg] if arg.startswith("?") else objects[arg]

    def expression(
        atom: Atom,
        owner: str | None,
        binding: Mapping[str, Any],
        hands: Mapping[str, str] | None = None,
    ) -> Any:
        """Our atom as an expression of the view; `owner` is the agent that acts, if any, and
        `hands` what the skill's hand parameters are fixed to."""
        fluent = fluents[atom.predicate]
        at = split.hand_arg.get(atom.predicate)
        if at is None:
            return em.FluentExp(fluent, [term(a, binding) for a in atom.args])
        hand = (hands or {}).get(atom.args[at], atom.args[at])
        if hand not in agents:
            raise PddlError(f"multi-agent view: {atom} names an unknown hand {hand!r}")
        rest = [term(a, binding) for i, a in enumerate(atom.args) if i != at]
        if atom.predicate in split.shared:
            return em.FluentExp(fluent, [*rest[:at], objects[hand], *rest[at:]])
        exp = em.FluentExp(fluent, rest)
        return exp if hand == owner else em.Dot(agents[hand], exp)

    refuse_either_parameters(domain, "the multi-agent view")
    for view_action in view_actions(domain, problem, split):
        schema, owner, hands = view_action.schema, view_action.owner, view_action.hands
        params = OrderedDict(
            (p.name.lstrip("?"), user_type(p.type)) for p in schema.params if p.name not in hands
        )
        action = InstantaneousAction(view_action.name, params, env)
        binding = {
            p.name: action.parameter(p.name.lstrip("?"))
            for p in schema.params
            if p.name not in hands
        }
        for atom in schema.precondition:
            if atom.predicate not in split.static_pairs:  # those hold: view_actions checked
                action.add_precondition(expression(atom, owner, binding, hands))
        for atom in schema.delete:
            if atom not in schema.add:
                action.add_effect(expression(atom, owner, binding, hands), False)
        for atom in schema.add:
            action.add_effect(expression(atom, owner, binding, hands), True)
        agents[owner].add_action(action)

    for atom in sorted(problem.init):
        if atom.predicate not in split.static_pairs:
            ma.set_initial_value(expression(atom, None, {}), True)
    for atom in problem.goal:
        if atom.predicate in split.static_pairs:
            if atom not in problem.init:
                raise PddlError(f"multi-agent view: the goal {atom} can never hold")
            continue
        ma.add_goal(expression(atom, None, {}))
    return ma


def to_ground_action(
    domain: Domain, problem: Problem, action: str, agent: str, args: Sequence[str]
) -> GroundAction:
    """Return our ground action for an action of the view done by `agent`."""
    split = hand_split(domain, problem)
    found = [
        a for a in view_actions(domain, problem, split) if a.name == action and a.owner == agent
    ]
    if not found:
        raise PlannerCrashed(f"the multi-agent plan has an unknown action {action!r} of {agent!r}")
    schema, hands = found[0].schema, found[0].hands
    rest = iter(args)
    try:
        full = tuple(hands[p.name] if p.name in hands else next(rest) for p in schema.params)
        return instantiate(domain, problem.all_objects(domain), schema, full)
    except (PddlError, StopIteration) as e:
        raise PlannerCrashed(f"the multi-agent plan has an action that does not fit: {e}") from e
