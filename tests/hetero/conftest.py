"""Foreign higher brains (SBCL, SWI-Prolog, SNePS 2.8) against the real lower brain.

``two_process`` starts process B, the lower brain (``python -m snarpy.sim PMLc``, with its
own mqI helper), and process A, the foreign higher brain, with the environment contract
of DESIGN 7 (SNARPY_MQI, SNARPY_AGENT, SNARPY_Q1, SNARPY_Q2, SNARPY_PREFIX), and stops
both whatever happens.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys

import pytest
from hetero.foreign import Q1, Q2, Pair, bridge_env
from run.conftest import clean_after  # noqa: F401 (the leak check, for `snarpy run` tests)
from support import require


@pytest.fixture
def sbcl() -> str:
    require(shutil.which("sbcl") is not None, "SBCL (Common Lisp)", "apt-get install sbcl")
    return shutil.which("sbcl")


@pytest.fixture
def swipl() -> str:
    require(shutil.which("swipl") is not None, "SWI-Prolog", "apt-get install swi-prolog-nox")
    return shutil.which("swipl")


@pytest.fixture(scope="session")
def sneps_command():
    """A function giving the command that runs an agent in real SNePS 2.8 (core built)."""
    from snarpy import sneps

    require(shutil.which("sbcl") is not None, "SBCL (Common Lisp)", "apt-get install sbcl")
    require(bool(os.environ.get("SNEPS_HOME")), "SNePS 2.8 in SNEPS_HOME",
            "unpack github.com/SNePS/SNePS2 and set SNEPS_HOME to its folder")
    sneps.build()
    return sneps.higher_command


@pytest.fixture
def two_process(prefix, tmp_path):
    """Start a lower brain and a foreign higher brain; both are gone after the test."""
    started: list[subprocess.Popen] = []

    def start(higher: list[str], seed: int = 3, duration: float = 20.0,
              robot: str = "pioneer", world: str = "walls") -> Pair:
        out = tmp_path / "out"
        lower = subprocess.Popen(
            [sys.executable, "-m", "snarpy.sim", "PMLc", "--world", world, "--robot", robot,
             "--seed", str(seed), "--duration", str(duration), "--out", str(out),
             "--set", f"q1={Q1}", "--set", f"q2={Q2}", "--set", f"prefix={prefix}"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        started.append(lower)
        brain = subprocess.Popen(higher, env=bridge_env(prefix), stdin=subprocess.DEVNULL,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        started.append(brain)
        return Pair(lower, brain, out)

    yield start
    for proc in started:
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
        proc.wait()


@pytest.fixture(scope="session")
def python_agent(tmp_path_factory):
    """The trajectory.csv text of the Python agent's run (the launcher's), cached per
    (agent, robot, seed, duration): what a foreign brain making the same decisions from
    the same readings must reproduce byte for byte."""
    from snarpy.launcher import run_agent

    done: dict[tuple, str] = {}
    prefix = f"snarpyhet{os.getpid()}"

    def trajectory(agent: str, robot: str = "pioneer", seed: int = 3,
                   duration: float = 20.0) -> str:
        key = (agent, robot, seed, duration)
        if key not in done:
            out = tmp_path_factory.mktemp(f"{agent}-{robot}")
            run_agent(agent, world="walls", robot=robot, seed=seed, duration=duration,
                      out_dir=out, prefix=prefix)
            done[key] = (out / "trajectory.csv").read_text()
        return done[key]

    return trajectory
