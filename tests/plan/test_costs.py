"""Least total cost at the minimal makespan, when the problem asks for it."""

import dataclasses
from pathlib import Path

from llmmap.pddl.parser import parse_domain, parse_problem
from llmmap.plan.optimal import OptimalPlanner

FIXTURES = Path(__file__).parent / "fixtures"


def _costed():
    domain = parse_domain((FIXTURES / "costed_domain.pddl").read_text())
    return domain, parse_problem((FIXTURES / "costed_problem.pddl").read_text(), domain)


def test_at_the_minimal_makespan_the_least_cost_wins_over_the_fewest_actions():
    domain, problem = _costed()
    plan = OptimalPlanner().solve(domain, problem, 30)
    assert plan.makespan == 2 and plan.stats.makespan_optimal
    assert sorted(a.action for a in plan.actions) == ["b1", "b2", "first", "second"]
    assert plan.stats.cost == 4 and plan.stats.cost_minimal
    assert not plan.stats.actions_minimal  # fewer actions exist, at a higher cost


def test_without_the_metric_the_fewest_actions_win():
    domain, problem = _costed()
    plan = OptimalPlanner().solve(domain, dataclasses.replace(problem, minimize_cost=False), 30)
    assert plan.makespan == 2
    assert sorted(a.action for a in plan.actions) == ["b1", "b2", "direct"]
    assert plan.stats.actions_minimal and plan.stats.cost is None


def test_branch_and_bound_alone_finds_and_proves_the_least_cost(monkeypatch):
    # As when the core-guided proof does not finish (here it is not run at all), the rounds of
    # branch-and-bound ask for less cost, or as much with fewer actions, than the best plan so
    # far; the round that finds none proves cost 4.
    from llmmap.plan import optimal

    solve = optimal.StepSolver.solve
    strategies = []

    def no_core_guided_proof(self, horizon, deadline, conflicts=None):
        if self.minimising:
            strategies.append(str(self.ctl.configuration.solver.opt_strategy).split(",")[0])
            if strategies[-1] == "usc":
                return optimal.Outcome.UNKNOWN, None
        return solve(self, horizon, deadline, conflicts)

    monkeypatch.setattr(optimal.StepSolver, "solve", no_core_guided_proof)
    domain, problem = _costed()
    plan = OptimalPlanner().solve_here(domain, problem, 30)
    assert plan.makespan == 2 and plan.stats.makespan_optimal
    assert sorted(a.action for a in plan.actions) == ["b1", "b2", "first", "second"]
    assert plan.stats.cost == 4 and plan.stats.cost_minimal
    assert strategies[0] == "usc" and set(strategies[1:]) == {"bb"}
