"""The built-in translator, kept under its old name: see llmmap.problem.reader."""

from llmmap.problem.reader import translate_goal

__all__ = ["translate_goal"]
