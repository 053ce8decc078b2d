"""Execution and checking: run a plan against the true scene and the true goal."""
