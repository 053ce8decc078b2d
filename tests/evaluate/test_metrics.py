"""The paper's metrics on hand-made records: champions, ties, failures, PSRR pairs."""

import statistics

import pytest

from llmmap.evaluate import metrics as m

from .records import record

MAP, P, DIRECT = m.LLM_MAP, m.LLM_P, m.LLM_DIRECT


def debits_of(records) -> dict[tuple[str, str, int], int]:
    return {(d.competitor.method, d.family, d.seed): d.debit for d in m.group_debits(records)}


def test_the_champion_gets_zero_and_the_others_their_excess_steps():
    records = [record(MAP, steps=6), record(P, steps=9), record(DIRECT, steps=8)]
    assert debits_of(records) == {
        (MAP, "servewater", 0): 0,
        (P, "servewater", 0): 3,
        (DIRECT, "servewater", 0): 2,
    }


def test_tied_champions_all_get_zero():
    records = [record(MAP, steps=6), record(DIRECT, steps=6), record(P, steps=7)]
    assert debits_of(records) == {
        (MAP, "servewater", 0): 0,
        (DIRECT, "servewater", 0): 0,
        (P, "servewater", 0): 1,
    }


def test_a_failed_method_gets_no_debit_and_cannot_be_champion():
    records = [
        record(DIRECT, steps=3, success=False),  # fewer steps, but its plan failed
        record(MAP, steps=6),
        record(P, steps=9),
    ]
    assert debits_of(records) == {(MAP, "servewater", 0): 0, (P, "servewater", 0): 3}


def test_debits_compare_within_one_instance_only():
    records = [
        record(MAP, seed=0, steps=10),
        record(P, seed=1, steps=7),  # alone on seed 1: its own champion
        record(MAP, family="servefruit", seed=0, steps=4),
    ]
    assert debits_of(records) == {
        (MAP, "servewater", 0): 0,
        (P, "servewater", 1): 0,
        (MAP, "servefruit", 0): 0,
    }
    histogram = m.debit_histogram(m.group_debits([record(MAP), record(P, steps=8)]))
    assert histogram[m.Competitor(method=P, model="m"), "servewater"] == {2: 1}


def test_models_compete_as_separate_competitors():
    records = [record(DIRECT, model="a", steps=7), record(DIRECT, model="b", steps=9)]
    debits = {d.competitor.model: d.debit for d in m.group_debits(records)}
    assert debits == {"a": 0, "b": 2}


def test_psrr_only_where_both_succeeded_with_the_same_model():
    records = [
        record(P, seed=0, steps=12),
        record(MAP, seed=0, steps=9),  # (12 - 9) / 12 = 25 %
        record(P, seed=1, steps=10, success=False),
        record(MAP, seed=1, steps=5),  # LLM+P failed: no pair
        record(P, seed=2, steps=10),
        record(MAP, seed=2, steps=5, success=False),  # LLM+MAP failed: no pair
        record(P, seed=3, steps=8, model="other"),
        record(MAP, seed=3, steps=4),  # different models: no pair
        record(P, seed=4, steps=8),
        record(MAP, seed=4, steps=6),  # 25 %
        record(P, seed=5, steps=10),
        record(MAP, seed=5, steps=5),  # 50 %
    ]
    reductions = m.reductions(records)
    assert sorted((r.seed, r.percent) for r in reductions) == [(0, 25.0), (4, 25.0), (5, 50.0)]
    s = m.stat(r.percent for r in reductions)
    assert s.mean == pytest.approx(100 / 3) and s.std == pytest.approx(
        statistics.stdev([25, 25, 50])
    )


def test_success_rate_counts_every_run():
    records = [record(MAP, seed=s, success=s != 1) for s in range(3)]
    (cell,) = m.success_rates(records)
    assert (cell.rate.successes, cell.rate.n, str(cell.rate)) == (2, 3, "66.7")


def test_planning_time_is_llm_plus_planner_over_every_run_with_a_known_split():
    records = [
        record(MAP, seed=0, llm_s=1.0, planner_s=2.0),
        record(MAP, seed=1, llm_s=3.0, planner_s=2.0, success=False),  # failed: counted
        record(MAP, seed=2, llm_s=None, planner_s=None, success=False, kind="crash/KeyError"),
    ]
    (cell,) = m.planning_times(records)
    assert (cell.total.mean, cell.total.n) == (4.0, 2)
    assert cell.total.std == pytest.approx(statistics.stdev([3.0, 5.0]))
    assert (cell.llm.mean, cell.planner.mean, cell.planner.std) == (2.0, 2.0, 0.0)
    assert str(cell.total) == "4.00 ± 1.41"


def test_a_single_value_has_zero_spread_and_no_values_no_stat():
    assert m.stat([2.5]) == m.Stat(mean=2.5, std=0.0, n=1)
    assert m.stat([]) is None


def test_failures_are_counted_by_kind_with_an_example():
    records = [
        record(MAP, seed=0, success=False, kind="PlannerTimeout"),
        record(MAP, seed=1, success=False, kind="PlannerTimeout"),
        record(MAP, seed=2, success=False, kind="execution/goal"),
        record(MAP, seed=3),
    ]
    found = {(f.kind, f.count) for f in m.failures(records)}
    assert found == {("PlannerTimeout", 2), ("execution/goal", 1)}
    assert m.failures(records)[0].example == "PlannerTimeout on seed 0"


def test_competitors_list_baselines_first_and_families_in_the_paper_order():
    records = [record(MAP, family="stackblock-5"), record(DIRECT, family="servewater"), record(P)]
    assert [c.method for c in m.competitors(records)] == [DIRECT, P, MAP]
    assert m.families(records) == ["servewater", "stackblock-5"]
