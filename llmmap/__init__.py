"""llmmap: bimanual robot task planning with an LLM as PDDL writer and a multi-agent planner."""

__version__ = "0.1.0"
