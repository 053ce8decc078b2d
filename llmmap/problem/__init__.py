"""Problem writing: the initial state from the scene, the goal from the instruction."""
