"""The paper's task families as seeded generators of tasks."""
