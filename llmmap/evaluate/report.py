"""The bench report: Markdown and one self-contained HTML page, tables and figures.

Every number comes from the store through `metrics`, and `metrics.json` holds them all, so
any table can be recomputed from `results.jsonl`.  The tables are built once as `Grid`s and
rendered twice (Markdown, HTML), so the two pages cannot disagree."""

from __future__ import annotations

import html
import io
import statistics
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; never a window
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
from rich.table import Table  # noqa: E402

from llmmap.errors import InputError  # noqa: E402
from llmmap.evaluate import metrics as m  # noqa: E402
from llmmap.evaluate.store import RESULTS, InstanceRecord, read_records  # noqa: E402
from llmmap.scene.model import Frozen  # noqa: E402

TITLES = {
    "servewater": "ServeWater",
    "servefruit": "ServeFruit",
    "stackblock-4": "StackBlock-4",
    "stackblock-5": "StackBlock-5",
    "rearrange": "Rearrange",
    "serve-both": "ServeBoth",
    "stack-and-serve": "StackAndServe",
}
PLANNER_METHODS = (m.LLM_MAP, m.LLM_P)
NONE = "None."  # a table without rows, e.g. the failures of a bench where nothing failed
INDENT = "\u00a0" * 4  # no-break spaces: Markdown would drop plain leading ones
# Reproducible SVG: fixed ids, no date; text kept as text, so the page stays small.
plt.rcParams.update({"svg.hashsalt": "llmmap", "svg.fonttype": "none", "figure.dpi": 100})


class Grid(Frozen):
    title: str
    note: str = ""
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


class Metrics(Frozen):
    """Everything the report shows, as computed from the store: what metrics.json holds."""

    store: str
    records: int
    success: tuple[m.RateCell, ...]
    sim_success: tuple[m.RateCell, ...] = ()  # with `bench --execute sim`
    times: tuple[m.TimeCell, ...]
    debits: tuple[m.Debit, ...]
    reductions: tuple[m.Reduction, ...]
    failures: tuple[m.FailureCount, ...]


def compute(root: str | Path, records: Sequence[InstanceRecord]) -> Metrics:
    return Metrics(
        store=str(root),
        records=len(records),
        success=tuple(m.success_rates(records)),
        sim_success=tuple(m.sim_success_rates(records)),
        times=tuple(m.planning_times(records)),
        debits=tuple(m.group_debits(records)),
        reductions=tuple(m.reductions(records)),
        failures=tuple(m.failures(records)),
    )


def title(family: str) -> str:
    return TITLES.get(family, family)


def _cell(value: object | None) -> str:
    return "–" if value is None else str(value)


def time_grid(metrics: Metrics, comps: Sequence[m.Competitor], fams: Sequence[str]) -> Grid:
    cells = {(c.competitor, c.family): c for c in metrics.times}
    rows = []
    for comp in comps:
        found = [cells.get((comp, f)) for f in fams]
        rows.append((comp.label, *(_cell(c and c.total) for c in found)))
        if comp.method in PLANNER_METHODS:
            rows.append((f"{INDENT}∈ LLM", *(_cell(c and c.llm) for c in found)))
            rows.append((f"{INDENT}∈ planner", *(_cell(c and c.planner) for c in found)))
    return Grid(
        title="Planning time (s), mean ± std (Table III)",
        note="PT = LLM s + planner s per run, over every run of the family, failed ones "
        "included; std is the sample standard deviation.",
        header=("Method (model)", *map(title, fams)),
        rows=tuple(rows),
    )


def _rate_grid(
    rates: Sequence[m.RateCell],
    comps: Sequence[m.Competitor],
    fams: Sequence[str],
    heading: str,
    note: str,
) -> Grid:
    cells = {(c.competitor, c.family): c.rate for c in rates}
    rows = [
        (
            comp.label,
            *(f"{r} ({r.successes}/{r.n})" if (r := cells.get((comp, f))) else "–" for f in fams),
        )
        for comp in comps
    ]
    header = ("Method (model)", *map(title, fams))
    return Grid(title=heading, note=note, header=header, rows=tuple(rows))


def success_grid(metrics: Metrics, comps: Sequence[m.Competitor], fams: Sequence[str]) -> Grid:
    return _rate_grid(
        metrics.success,
        comps,
        fams,
        "Success rate (%) (Table IV)",
        "A run succeeds when the executor, running its plan from the true scene, "
        "reaches the true goal.",
    )


def sim_success_grid(metrics: Metrics, comps: Sequence[m.Competitor], fams: Sequence[str]) -> Grid:
    return _rate_grid(
        metrics.sim_success,
        comps,
        fams,
        "Success rate on the simulated arms (%)",
        "The same plans run on two Franka Panda arms in MuJoCo (`--execute sim`): the "
        "true goal judged from the objects' poses, with no arm-arm contact, reach failure or "
        "dropped object. Out of the plans that were simulated.",
    )


def debit_grid(metrics: Metrics, comps: Sequence[m.Competitor], fams: Sequence[str]) -> Grid:
    values: dict[tuple[m.Competitor, str], list[int]] = {}
    for d in metrics.debits:
        values.setdefault((d.competitor, d.family), []).append(d.debit)

    def cell(debits: list[int] | None) -> str:
        if not debits:
            return "–"
        wins = sum(d == 0 for d in debits)
        return f"{m.stat(debits)} (champion {wins}/{len(debits)})"

    return Grid(
        title="Group debits, mean ± std (Fig. 4)",
        note="Per instance, among the competitors that succeeded, the one with the fewest "
        "steps gets 0 and every other one its steps minus the champion's (ties share the 0); "
        "failed runs get no debit.",
        header=("Method (model)", *map(title, fams)),
        rows=tuple((c.label, *(cell(values.get((c, f))) for f in fams)) for c in comps),
    )


def psrr_grid(metrics: Metrics, fams: Sequence[str]) -> Grid:
    models = list(dict.fromkeys(r.model for r in metrics.reductions))
    rows = []
    for model in models:
        row = [model]
        for family in fams:
            values = [
                r.percent for r in metrics.reductions if r.model == model and r.family == family
            ]
            s = m.stat(values)
            row.append("–" if s is None else f"{s.mean:.1f} ± {s.std:.1f} (n={s.n})")
        rows.append(tuple(row))
    return Grid(
        title="Planning step reduction rate PSRR (%), mean ± std (Fig. 5)",
        note="PSRR = (N+P − N+MAP) / N+P × 100 %, on the instances where LLM+P and LLM+MAP "
        "with the same model both succeeded.",
        header=("Model", *map(title, fams)),
        rows=tuple(rows),
    )


def steps_grid(
    records: Sequence[InstanceRecord], comps: Sequence[m.Competitor], fams: Sequence[str]
) -> Grid:
    def cell(comp: m.Competitor, family: str) -> str:
        rs = [
            r
            for r in records
            if m.competitor(r) == comp and r.family == family and r.success and r.steps is not None
        ]
        s = m.stat(r.steps for r in rs)
        if s is None:
            return "–"
        optimal = sum(r.makespan_optimal for r in rs)
        return f"{s} (optimal {optimal}/{s.n})"

    return Grid(
        title="Plan steps of successful runs, mean ± std",
        note="Steps are parallel steps (the makespan); 'optimal' counts the plans whose "
        "planner proved no plan has fewer steps (for LLM+P: fewer actions).",
        header=("Method (model)", *map(title, fams)),
        rows=tuple((c.label, *(cell(c, f) for f in fams)) for c in comps),
    )


def planner_time_grid(
    records: Sequence[InstanceRecord], comps: Sequence[m.Competitor], fams: Sequence[str]
) -> Grid:
    def cell(comp: m.Competitor, family: str) -> str:
        values = sorted(
            r.planner_s
            for r in records
            if m.competitor(r) == comp and r.family == family and r.planner_s is not None
        )
        if not values:
            return "–"
        q = statistics.quantiles(values, n=10, method="inclusive") if len(values) > 1 else values
        return f"{statistics.median(values):.2f} / {q[-1]:.2f} / {values[-1]:.2f}"

    return Grid(
        title="Planner time (s): median / 90th percentile / max",
        note="Over every run with a known planner time, failed ones included.",
        header=("Method (model)", *map(title, fams)),
        rows=tuple(
            (c.label, *(cell(c, f) for f in fams)) for c in comps if c.method in PLANNER_METHODS
        ),
    )


def failure_grid(metrics: Metrics) -> Grid:
    return Grid(
        title="Failures",
        note="execution/RULE: the executor rejected the plan; RepairFailed/STAGE: no usable "
        "answer within the repairs; crash/TYPE: an unexpected error.",
        header=("Method (model)", "Family", "Kind", "Runs", "First reason"),
        rows=tuple(
            (f.competitor.label, title(f.family), f.kind, str(f.count), f.example[:160])
            for f in metrics.failures
        ),
    )


# --- figures ---------------------------------------------------------------------------


def _axes_row(count: int, height: float = 3.0) -> tuple[Figure, list]:
    fig, axes = plt.subplots(1, count, figsize=(3.4 * count, height), squeeze=False)
    return fig, list(axes[0])


def _empty(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="grey")
    ax.set_xticks([])
    ax.set_yticks([])


def _two_lines(comp: m.Competitor) -> str:
    return f"{comp.method}\n{comp.model}"


def debit_figure(metrics: Metrics, comps: Sequence[m.Competitor], fams: Sequence[str]) -> Figure:
    histogram = m.debit_histogram(metrics.debits)
    fig, axes = _axes_row(len(fams), height=3.4)
    width = 0.8 / max(1, len(comps))
    for ax, family in zip(axes, fams, strict=True):
        ax.set_title(title(family))
        debits = [d.debit for d in metrics.debits if d.family == family]
        if not debits:
            _empty(ax, "no successful runs")
            continue
        xs = range(max(debits) + 1)
        for i, comp in enumerate(comps):
            counts = histogram.get((comp, family), {})
            ax.bar(
                [x + (i - (len(comps) - 1) / 2) * width for x in xs],
                [counts.get(x, 0) for x in xs],
                width,
                color=f"C{i}",
                label=comp.label,
            )
        ax.set_xlabel("debit (steps over the champion)")
        ax.set_xticks(list(xs))
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    axes[0].set_ylabel("successful runs")
    handles = [Patch(color=f"C{i}", label=c.label) for i, c in enumerate(comps)]
    fig.legend(handles=handles, loc="lower center", ncols=min(4, len(comps)), fontsize="small")
    fig.suptitle("Group Debits among successful runs (smaller is better)")
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


def psrr_figure(metrics: Metrics, fams: Sequence[str]) -> Figure:
    models = list(dict.fromkeys(r.model for r in metrics.reductions))
    fig, ax = plt.subplots(figsize=(1.8 * len(fams) + 2.5, 3.4))
    width = min(0.5, 0.8 / max(1, len(models)))
    for i, model in enumerate(models):
        offset = (i - (len(models) - 1) / 2) * width
        for x, family in enumerate(fams):
            values = [
                r.percent for r in metrics.reductions if r.model == model and r.family == family
            ]
            s = m.stat(values)
            if s is None:
                continue
            ax.bar(x + offset, s.mean, width, yerr=s.std, capsize=4, color=f"C{i}", alpha=0.7)
            ax.annotate(
                f"{s.mean:.1f}",
                (x + offset, s.mean + s.std),
                ha="center",
                va="bottom",
                xytext=(0, 2),
                textcoords="offset points",
                fontsize="small",
            )
            # Every instance as a dot, spread sideways so that equal values stay visible.
            spread = [x + offset + width * 0.35 * ((k % 7) / 3 - 1) for k in range(len(values))]
            ax.scatter(spread, values, s=8, color="black", zorder=3)
    for x, family in enumerate(fams):
        if not any(r.family == family for r in metrics.reductions):
            ax.text(x, 0, "no pair\nsucceeded", ha="center", va="bottom", color="grey")
    ax.set_xticks(range(len(fams)), [title(f) for f in fams])
    ax.set_xlim(-0.6, len(fams) - 0.4)
    ax.set_ylabel("PSRR (%)")
    ax.set_title("PSRR of LLM+MAP over LLM+P (bars: mean ± std, dots: runs)")
    ax.margins(y=0.12)
    if models:
        ax.legend(
            handles=[Patch(color=f"C{i}", alpha=0.7, label=n) for i, n in enumerate(models)],
            fontsize="small",
        )
    fig.tight_layout()
    return fig


def planner_time_figure(
    records: Sequence[InstanceRecord], comps: Sequence[m.Competitor], fams: Sequence[str]
) -> Figure:
    planned = [c for c in comps if c.method in PLANNER_METHODS]
    fig, axes = _axes_row(len(fams), height=3.4)
    for ax, family in zip(axes, fams, strict=True):
        data = [
            [
                r.planner_s
                for r in records
                if m.competitor(r) == c and r.family == family and r.planner_s is not None
            ]
            for c in planned
        ]
        ax.boxplot(data, showmeans=True)
        ax.set_xticks(range(1, len(planned) + 1), [_two_lines(c) for c in planned])
        ax.set_title(title(family))
        ax.tick_params(axis="x", labelsize="small")
    axes[0].set_ylabel("planner time (s)")
    fig.suptitle("Planner time per run (box: quartiles, line: median, triangle: mean)")
    fig.tight_layout()
    return fig


def failure_figure(metrics: Metrics, comps: Sequence[m.Competitor]) -> Figure:
    kinds = list(dict.fromkeys(f.kind for f in metrics.failures))
    fig, ax = plt.subplots(figsize=(7, 0.5 * len(comps) + 1.5))
    left = [0] * len(comps)
    for i, kind in enumerate(kinds):
        counts = [
            sum(f.count for f in metrics.failures if f.competitor == c and f.kind == kind)
            for c in comps
        ]
        ax.barh([c.label for c in comps], counts, left=left, label=kind, color=f"C{i}")
        left = [a + b for a, b in zip(left, counts, strict=True)]
    ax.invert_yaxis()  # the first competitor on top, as in the tables
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("failed runs, all families")
    ax.set_title("Failure reasons")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig


# --- pages -----------------------------------------------------------------------------


class Figured(Frozen):
    name: str
    caption: str
    svg: str


def _save(fig: Figure, out: Path, name: str, caption: str) -> Figured:
    fig.savefig(out / f"{name}.png", dpi=120)
    buffer = io.StringIO()
    fig.savefig(buffer, format="svg", metadata={"Date": None})
    plt.close(fig)
    (out / f"{name}.svg").write_text(buffer.getvalue())
    svg = buffer.getvalue()
    return Figured(name=name, caption=caption, svg=svg[svg.index("<svg") :])


def _markdown_grid(grid: Grid) -> str:
    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    lines = [f"## {grid.title}", ""]
    if grid.rows:
        lines += [line(grid.header), line(["---"] * len(grid.header))]
        lines += [line(row) for row in grid.rows]
    else:
        lines.append(NONE)
    if grid.note:
        lines += ["", grid.note]
    return "\n".join(lines) + "\n"


def _html_grid(grid: Grid) -> str:
    def row(cells: Sequence[str], tag: str) -> str:
        return "<tr>" + "".join(f"<{tag}>{html.escape(c)}</{tag}>" for c in cells) + "</tr>"

    body = "\n".join(row(r, "td") for r in grid.rows)
    note = f"<p class='note'>{html.escape(grid.note)}</p>" if grid.note else ""
    if not grid.rows:
        return f"<h2>{html.escape(grid.title)}</h2>\n<p>{NONE}</p>\n{note}\n"
    return (
        f"<h2>{html.escape(grid.title)}</h2>\n<table>\n<thead>{row(grid.header, 'th')}</thead>\n"
        f"<tbody>\n{body}\n</tbody>\n</table>\n{note}\n"
    )


CSS = """
body { font-family: system-ui, sans-serif; max-width: 1400px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
td:first-child, th:first-child { text-align: left; white-space: pre; }
.note { color: #555; font-size: 0.9em; }
figure { margin: 1em 0; } figure svg { max-width: 100%; height: auto; }
"""


class Written(Frozen):
    markdown: Path
    html: Path
    metrics: Path
    figures: tuple[Path, ...]


def write_report(root: str | Path, out: str | Path) -> Written:
    """Read the store at `root` and write report.md, report.html, metrics.json and figures/."""
    root, out = Path(root), Path(out)
    records = read_records(root)
    if not records:
        raise InputError(f"{root / RESULTS} holds no records yet: nothing to report")
    metrics = compute(root, records)
    comps, fams = m.competitors(records), m.families(records)
    figures_dir = out / "figures"
    figures_dir.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(metrics.model_dump_json(indent=1))

    planned = any(c.method in PLANNER_METHODS for c in comps)
    ablation = {m.LLM_MAP, m.LLM_P} <= {c.method for c in comps}  # PSRR needs both
    items: list[Grid | Figured | None] = [
        time_grid(metrics, comps, fams),
        success_grid(metrics, comps, fams),
        sim_success_grid(metrics, comps, fams) if metrics.sim_success else None,
        debit_grid(metrics, comps, fams),
        _save(
            debit_figure(metrics, comps, fams),
            figures_dir,
            "group_debits",
            "Group Debits per family (Fig. 4)",
        ),
        psrr_grid(metrics, fams) if ablation else None,
        _save(
            psrr_figure(metrics, fams),
            figures_dir,
            "psrr",
            "PSRR of LLM+MAP over LLM+P per family (Fig. 5)",
        )
        if ablation
        else None,
        steps_grid(records, comps, fams),
        planner_time_grid(records, comps, fams) if planned else None,
        _save(
            planner_time_figure(records, comps, fams),
            figures_dir,
            "planner_time",
            "Planner time distributions",
        )
        if planned
        else None,
        failure_grid(metrics),
        _save(failure_figure(metrics, comps), figures_dir, "failures", "Failure reasons")
        if metrics.failures
        else None,
    ]
    shown = [item for item in items if item is not None]

    stamp = datetime.now(UTC).isoformat(timespec="seconds")
    intro = (
        f"Store `{root / RESULTS}`: {len(records)} records, generated {stamp}. Every number "
        "is computed from the store by `llmmap.evaluate.metrics`; `metrics.json` holds them."
    )
    md = ["# llmmap bench report", "", intro, ""]
    page = [f"<h1>llmmap bench report</h1>\n<p>{html.escape(intro)}</p>"]
    for item in shown:
        if isinstance(item, Grid):
            md.append(_markdown_grid(item))
            page.append(_html_grid(item))
        else:
            md.append(f"![{item.caption}](figures/{item.name}.png)\n\n*{item.caption}*\n")
            page.append(
                f"<figure>{item.svg}<figcaption>{html.escape(item.caption)}</figcaption></figure>"
            )
    (out / "report.md").write_text("\n".join(md))
    (out / "report.html").write_text(
        "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>llmmap bench report</title>"
        f"<style>{CSS}</style></head><body>\n" + "\n".join(page) + "\n</body></html>\n"
    )
    figures = tuple(
        figures_dir / f"{f.name}.{ext}"
        for f in shown
        if isinstance(f, Figured)
        for ext in ("png", "svg")
    )
    return Written(
        markdown=out / "report.md",
        html=out / "report.html",
        metrics=out / "metrics.json",
        figures=figures,
    )


def summary_tables(records: Sequence[InstanceRecord]) -> tuple[Table, Table]:
    """The bench's closing tables, as in the paper: success rate, then planning time."""
    fams, comps = m.families(records), m.competitors(records)
    rates = {(c.competitor, c.family): c.rate for c in m.success_rates(records)}
    simulated = {(c.competitor, c.family): c.rate for c in m.sim_success_rates(records)}
    times = {(c.competitor, c.family): c.total for c in m.planning_times(records)}
    success = Table("method (model)", *map(title, fams), title="success rate (%) (runs)")
    timing = Table("method (model)", *map(title, fams), title="planning time (s), mean ± std")
    for comp in comps:
        cells = [rates.get((comp, f)) for f in fams]
        success.add_row(comp.label, *("–" if r is None else f"{r} ({r.n})" for r in cells))
        if any((comp, f) in simulated for f in fams):
            sims = [simulated.get((comp, f)) for f in fams]
            success.add_row(
                f"{comp.label}, simulated", *("–" if r is None else f"{r} ({r.n})" for r in sims)
            )
        timing.add_row(comp.label, *(_cell(times.get((comp, f))) for f in fams))
    return success, timing
