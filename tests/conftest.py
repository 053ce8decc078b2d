import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import pytest

from llmmap.domain import bimanual_domain
from llmmap.pddl.model import Domain, Problem
from llmmap.pddl.parser import parse_problem

FIXTURES = Path(__file__).parent / "fixtures"
# The IPC benchmarks live beside the repository (../shared/benchmarks/ipc), not in it.
IPC_DIR = Path(
    os.environ.get("LLMMAP_IPC_DIR", Path(__file__).parents[2] / "shared" / "benchmarks" / "ipc")
)
needs_ipc = pytest.mark.skipif(not IPC_DIR.is_dir(), reason=f"no IPC benchmarks at {IPC_DIR}")


def processes_with(*markers: str) -> list[str]:
    """Return the command lines of running processes that contain every marker."""
    out = []
    for entry in Path("/proc").iterdir():
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if all(m in cmdline for m in markers):
            out.append(cmdline)
    return out


@pytest.fixture
def own_processes(tmp_path, monkeypatch) -> Callable[..., list[str]]:
    """Put this test's temporary folders (a planner's work folder among them) in its tmp_path,
    and return a lister of the running processes whose command line names that folder and every
    marker: the children this test left behind, not those of tests beside it (`pytest -n`)."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    return lambda *markers: processes_with(str(tmp_path), *markers)


@pytest.fixture
def domain() -> Domain:
    return bimanual_domain()


@pytest.fixture
def handover_problem() -> Problem:
    return parse_problem((FIXTURES / "handover_two_blocks.pddl").read_text())
