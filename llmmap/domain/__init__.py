"""The bimanual domain, read once from the package's own PDDL file."""

from __future__ import annotations

from functools import cache
from importlib.resources import files

from llmmap.pddl.model import Domain
from llmmap.pddl.parser import parse_domain


def domain_text() -> str:
    """Return the PDDL text of the bimanual domain exactly as shipped."""
    return files("llmmap.domain").joinpath("bimanual.pddl").read_text()


@cache
def bimanual_domain() -> Domain:
    """Return the parsed bimanual domain."""
    return parse_domain(domain_text())
