"""The nicol regression of issue #11: with hands as objects and joint skills naming their two
hands, the 80 paper instances keep the makespans and action counts the default planner found
before the change, under both step rules (figures in fixtures/paper80_nicol.json)."""

import json
from pathlib import Path

import pytest

from llmmap.pipeline import plan_task
from llmmap.tasks.registry import generate

RECORDED = json.loads((Path(__file__).parent / "fixtures" / "paper80_nicol.json").read_text())
FAMILIES = ("servewater", "servefruit", "stackblock-4", "stackblock-5")


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["free", "safe"])
@pytest.mark.parametrize("family", FAMILIES)
def test_the_paper_instances_keep_their_makespans_and_action_counts(family, mode):
    changed = []
    for seed in range(20):
        run = plan_task(generate(family, seed), parallel=mode)
        plan, (makespan, actions) = run.plan, RECORDED[mode][f"{family}/{seed}"]
        assert run.report.success and plan.stats.makespan_optimal, (family, seed)
        count = len(plan.actions)
        # The fewest-actions search is budgeted in time: a plan whose count is not proven
        # fewest may have more actions on a busy machine, never fewer than the proven count.
        same = count == actions if plan.stats.actions_minimal else count >= actions
        if plan.makespan != makespan or not same:
            changed.append(f"{family}/{seed}: {plan.makespan}/{count}, was {makespan}/{actions}")
    assert not changed, changed


def test_the_recorded_figures_cover_the_80_instances():
    for mode in ("free", "safe"):
        assert len(RECORDED[mode]) == 80
        assert {k.rsplit("/", 1)[0] for k in RECORDED[mode]} == set(FAMILIES)
