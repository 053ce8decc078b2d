"""The report on a small hand-made store: its files, and numbers that match a recomputation."""

import json
import statistics

from llmmap.cli import main
from llmmap.evaluate.store import StoreWriter

from .records import record

RECORDS = [
    # servewater: three seeds; LLM+P fails seed 2, LLM-direct fails seed 1
    record("llm+map", seed=0, steps=6, llm_s=1.0, planner_s=0.2),
    record("llm+map", seed=1, steps=7, llm_s=1.5, planner_s=0.3),
    record("llm+map", seed=2, steps=6, llm_s=2.0, planner_s=0.7),
    record("llm+p", seed=0, steps=8, llm_s=1.0, planner_s=0.4),
    record("llm+p", seed=1, steps=10, llm_s=1.5, planner_s=0.5),
    record("llm+p", seed=2, success=False, steps=None, kind="PlannerTimeout", planner_s=60.0),
    record("llm-direct", seed=0, steps=6, llm_s=4.0, planner_s=0.0),
    record("llm-direct", seed=1, success=False, steps=9, llm_s=5.0, planner_s=0.0),
    record("llm-direct", seed=2, steps=9, llm_s=6.0, planner_s=0.0),
    # stackblock-4: one seed, every method succeeds
    record("llm+map", family="stackblock-4", steps=9, llm_s=2.0, planner_s=1.0),
    record("llm+p", family="stackblock-4", steps=12, llm_s=2.0, planner_s=3.0),
    record("llm-direct", family="stackblock-4", steps=11, llm_s=8.0, planner_s=0.0),
]


def pm(values) -> str:
    values = list(values)
    std = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.fmean(values):.2f} ± {std:.2f}"


def table_rows(markdown: str, heading: str) -> dict[str, list[str]]:
    """The rows of the table under a heading, by their first cell (the last of equal ones)."""
    section = markdown.split(f"## {heading}", 1)[1].split("\n## ", 1)[0]
    rows = [line.strip("|").split(" | ") for line in section.splitlines() if line.startswith("|")]
    return {row[0].strip(): [c.strip() for c in row[1:]] for row in rows[2:]}


def test_the_report_writes_its_files_and_its_numbers_match_the_store(tmp_path):
    store, out = tmp_path / "store", tmp_path / "report"
    with StoreWriter(store) as writer:
        for r in RECORDS:
            writer.append(r)
    assert main(["report", str(store), "-o", str(out)]) == 0
    for name in ("group_debits", "psrr", "planner_time", "failures"):
        for ext in ("png", "svg"):
            assert (out / "figures" / f"{name}.{ext}").stat().st_size > 1000
    md = (out / "report.md").read_text()

    def sw(method, field):  # servewater values of one method, straight from the records
        return [
            getattr(r, field) for r in RECORDS if r.method == method and r.family == "servewater"
        ]

    pt = {
        m: [a + b for a, b in zip(sw(m, "llm_s"), sw(m, "planner_s"), strict=True)]
        for m in ("llm+map", "llm+p", "llm-direct")
    }
    times = table_rows(md, "Planning time (s)")
    assert times["llm+map (m)"][0] == pm(pt["llm+map"])
    assert times["llm-direct (m)"][0] == pm(pt["llm-direct"])
    assert times["llm+p (m)"][0] == pm(pt["llm+p"])  # the failed run counts too
    # The two rows under LLM+MAP's (the last one): its LLM and its planner seconds.
    assert times["∈ LLM"][0] == pm(sw("llm+map", "llm_s"))
    assert times["∈ planner"][0] == pm(sw("llm+map", "planner_s"))

    rates = table_rows(md, "Success rate (%)")
    assert rates["llm+p (m)"] == ["66.7 (2/3)", "100.0 (1/1)"]
    assert rates["llm-direct (m)"] == ["66.7 (2/3)", "100.0 (1/1)"]

    # Group debits by hand.  servewater: seed 0 map 6, p 8, direct 6 -> 0, 2, 0;
    # seed 1 map 7, p 10 (direct failed) -> 0, 3; seed 2 map 6, direct 9 (p failed) -> 0, 3.
    # stackblock-4: map 9, p 12, direct 11 -> 0, 3, 2.
    debits = table_rows(md, "Group debits")
    assert debits["llm+map (m)"] == [f"{pm([0, 0, 0])} (champion 3/3)", f"{pm([0])} (champion 1/1)"]
    assert debits["llm+p (m)"] == [f"{pm([2, 3])} (champion 0/2)", f"{pm([3])} (champion 0/1)"]
    assert debits["llm-direct (m)"][0] == f"{pm([0, 3])} (champion 1/2)"

    # PSRR where both succeeded: servewater seeds 0 and 1; stackblock-4 seed 0.
    psrr = table_rows(md, "Planning step reduction rate")
    sw_psrr = [(8 - 6) / 8 * 100, (10 - 7) / 10 * 100]
    assert psrr["m"][0] == (
        f"{statistics.fmean(sw_psrr):.1f} ± {statistics.stdev(sw_psrr):.1f} (n=2)"
    )
    assert psrr["m"][1] == f"{(12 - 9) / 12 * 100:.1f} ± 0.0 (n=1)"

    failures = table_rows(md, "Failures")
    assert failures["llm+p (m)"][:3] == ["ServeWater", "PlannerTimeout", "1"]

    page = (out / "report.html").read_text()
    assert page.count("<svg") == 4 and "src=" not in page  # figures inline: self-contained
    assert pm(pt["llm+map"]) in page
    data = json.loads((out / "metrics.json").read_text())
    assert data["records"] == len(RECORDS) and len(data["reductions"]) == 3
