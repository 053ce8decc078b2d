"""Hand-made bench records, for tests that must not depend on a planner's speed."""

from llmmap.evaluate.store import InstanceRecord


def record(
    method: str,
    family: str = "servewater",
    seed: int = 0,
    steps: int | None = 6,
    success: bool = True,
    model: str = "m",
    llm_s: float | None = 1.0,
    planner_s: float | None = 0.5,
    kind: str | None = None,
) -> InstanceRecord:
    return InstanceRecord(
        method=method,
        model=model,
        family=family,
        seed=seed,
        planner=None if method == "llm-direct" else "optimal",
        success=success,
        failure_kind=None if success else kind or "execution/goal",
        failure=None if success else f"{kind or 'execution/goal'} on seed {seed}",
        llm_s=llm_s,
        planner_s=planner_s,
        total_s=(llm_s or 0) + (planner_s or 0) + 0.01,
        steps=steps,
        actions=steps,
    )
