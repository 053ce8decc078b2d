"""The command-line options of a model, shared by `llmmap plan` and `llmmap bench`."""

from __future__ import annotations

import argparse

from llmmap.errors import InputError
from llmmap.llm.openai_backend import DEFAULT_TIMEOUT_S
from llmmap.llm.registry import LlmOptions
from llmmap.problem.repair import DEFAULT_MAX_REPAIRS

SPEC_HELP = "builtin (default, offline) | openai:MODEL | local:PATH.gguf | replay:FILE"


def add_model_arguments(p: argparse.ArgumentParser) -> argparse._ArgumentGroup:
    """Add the options of how a model is reached and how its answers are repaired."""
    g = p.add_argument_group("problem writing by an LLM")
    g.add_argument(
        "--base-url",
        metavar="URL",
        help="OpenAI-compatible server (default: $LLMMAP_BASE_URL, else OpenAI)",
    )
    g.add_argument(
        "--llm-timeout",
        type=float,
        default=DEFAULT_TIMEOUT_S,
        metavar="SECONDS",
        help="abandon a request after this long (default %(default)s)",
    )
    g.add_argument(
        "--max-repairs",
        type=int,
        default=DEFAULT_MAX_REPAIRS,
        metavar="N",
        help="send errors back to the model at most N times (default %(default)s)",
    )
    g.add_argument(
        "--llm-mode",
        choices=("problem", "goal"),
        default="problem",
        help="the model writes the whole problem (as in the paper) or only the goal",
    )
    g.add_argument(
        "--llm-constrain",
        choices=("auto", "none", "grammar", "json"),
        default="auto",
        help="constrain the answer with a grammar or JSON schema (default auto)",
    )
    g.add_argument("--threads", type=int, default=1, help="threads for a local model (default 1)")
    return g


def model_options(args: argparse.Namespace, record: str | None = None) -> LlmOptions:
    """Return the options given on the command line, refusing impossible values."""
    if args.max_repairs < 0 or args.threads < 1 or args.llm_timeout <= 0:
        raise InputError("--max-repairs must be >= 0, --threads >= 1, --llm-timeout > 0")
    return LlmOptions(
        base_url=args.base_url,
        timeout_s=args.llm_timeout,
        threads=args.threads,
        constrain=args.llm_constrain,
        record=record,
    )
