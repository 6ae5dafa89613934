"""What the two-process run tests share: a queue prefix of this session's own, the
``snarpy`` command, a look at the processes, and the leak check ``clean_after``."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from support import wait_until

from snarpy.resources import data_dir

# This session's runs use queues of their own, so the leak check sees only what this
# suite started, even with another suite (or a user's run) going on beside it.
PREFIX = f"snarpyrun{os.getpid()}"
ROOT_ENV = {**os.environ, "PYTHONUNBUFFERED": "1", "SNARPY_PREFIX": PREFIX}
AVOID = data_dir("examples") / "avoid" / "avoid.snepslog"


def snarpy(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snarpy", *args], capture_output=True,
                          text=True, timeout=timeout, env=ROOT_ENV)


def processes() -> dict[int, str]:
    found = {}
    for pid in os.listdir("/proc"):
        if pid.isdigit() and int(pid) != os.getpid():
            try:
                found[int(pid)] = (
                    open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode()
                )
            except OSError:
                continue
    return found


def leftovers(marker: str) -> list[str]:
    """The brains whose command line mentions ``marker`` (a run's out dir), and mqI
    helpers on the queue prefix the tests' runs use."""
    return [cmd for cmd in processes().values()
            if marker in cmd or ("/bin/mqi " in cmd and f" -p {PREFIX} " in cmd)]


def snarpy_queues() -> set[str]:
    if not os.path.ismount("/dev/mqueue"):
        return set()
    return {n for n in os.listdir("/dev/mqueue") if n.startswith(f"{PREFIX}.")}


@pytest.fixture
def clean_after(tmp_path):
    """Fail the test if a run leaves a process or a /snarpy.N queue behind."""
    before = snarpy_queues()
    yield tmp_path
    assert wait_until(lambda: not leftovers(str(tmp_path)), timeout=10), leftovers(str(tmp_path))
    assert snarpy_queues() <= before, f"queues left: {snarpy_queues() - before}"


def parent_of(pid: int) -> int:
    """A process's parent's pid (0 once it is gone)."""
    try:
        return int(open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return 0


def helpers_of(launcher: int) -> list[str]:
    """The two mqI helpers of the run whose launcher has this pid: its own, and the one
    of its child, the lower brain (queue numbers are random, so go by parentage)."""
    return [cmd for pid, cmd in processes().items()
            if "/bin/mqi " in cmd and launcher in (parent_of(pid), parent_of(parent_of(pid)))]


@pytest.fixture
def start_run(clean_after):
    """Start an endless avoid run; return once the agent has acted and moved the robot
    (its PMLa says so: driving_avoid.py), so both brains and both helpers are up."""
    started: list[subprocess.Popen] = []

    def start(out) -> subprocess.Popen:
        agent = out.with_name(f"{out.name}-agent")
        agent.mkdir()
        (agent / "avoid.snepslog").write_text(AVOID.read_text())
        shutil.copy(Path(__file__).with_name("driving_avoid.py"), agent / "avoid.py")
        driving = agent / "driving"
        proc = subprocess.Popen(
            [sys.executable, "-m", "snarpy", "run", str(agent / "avoid.snepslog"),
             "--duration", "100000", "--out", str(out)], stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, text=True,
            env={**ROOT_ENV, "SNARPY_TEST_DRIVING": str(driving)},
            # as at a terminal, even if this test runs with SIGINT ignored (a background job)
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )
        started.append(proc)
        wait_until(lambda: driving.exists() or proc.poll() is not None, timeout=120)
        if proc.poll() is not None or not driving.exists():
            proc.kill()
            pytest.fail(f"the agent never moved the robot: {proc.communicate(timeout=60)}")
        return proc

    yield start
    for proc in started:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for pid, cmd in processes().items():
            if " -m snarpy.sim " in cmd and str(clean_after) in cmd:
                os.kill(pid, signal.SIGKILL)
