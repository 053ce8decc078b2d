"""llmmap: bimanual robot task planning with an LLM as PDDL writer and a multi-agent planner."""

__version__ = "0.1.0"


def __getattr__(name: str):
    # llmmap.solve and llmmap.check (from llmmap.solving) load the planner when first used,
    # so that `import llmmap` stays cheap.
    if name in {"solve", "check"}:
        from llmmap import solving as module

        return getattr(module, name)
    raise AttributeError(f"module 'llmmap' has no attribute {name!r}")
