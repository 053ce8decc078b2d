"""Physics execution: a plan carried out by two simulated Franka Panda arms in MuJoCo.

The last stage of the pipeline, after `execute`: it reads the task's scene and the plan and
judges the true goal from the objects' poses.  Nothing earlier imports it.  It needs the
optional extra `llmmap[sim]`; `simulator()` says so in one line when it is missing."""

from __future__ import annotations

import importlib.util
from types import ModuleType

from llmmap.errors import SimulatorMissing
from llmmap.simulate.render import gl_backend

gl_backend()  # before anything imports mujoco, which fixes its GL backend on import

PIP_SIM = "pip install 'llmmap[sim]'"
NEEDED = ("mujoco", "mink", "gymnasium_robotics")
RENDER_NEEDS = ("imageio", "imageio_ffmpeg", "PIL")


def simulator(render: bool = False) -> ModuleType:
    """Return the runner module once what it needs is there; choose the headless GL first."""
    needed = NEEDED + (RENDER_NEEDS if render else ())
    missing = [name for name in needed if importlib.util.find_spec(name) is None]
    if missing:
        raise SimulatorMissing(
            f"the simulator needs {', '.join(missing)}, which is not installed: {PIP_SIM}"
        )
    from llmmap.simulate import runner

    return runner
