from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.pddl.model import Domain, Problem
from llmmap.pddl.parser import parse_problem

FIXTURES = Path(__file__).parent / "fixtures"


@pytest.fixture
def domain() -> Domain:
    return bimanual_domain()


@pytest.fixture
def handover_problem() -> Problem:
    return parse_problem((FIXTURES / "handover_two_blocks.pddl").read_text())
