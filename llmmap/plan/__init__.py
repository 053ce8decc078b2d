"""Multi-agent planning: from a PDDL problem to a parallel two-hand plan."""
