"""What several test folders share: peer brain processes and small waiting helpers."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import posix_ipc
import pytest

TESTS = Path(__file__).resolve().parent
# The two "machines" of the namespace tests (the ``namespaces`` fixture): addresses that
# exist only on the veth pair the test makes, inside its own namespaces.
LOWER_IP, HIGHER_IP = "10.77.0.1", "10.77.0.2"


def ip(*args: str) -> subprocess.CompletedProcess:
    """Run the ``ip`` command (iproute2)."""
    return subprocess.run(["ip", *args], capture_output=True, text=True, timeout=30)


def require(available: bool, what: str, install: str) -> None:
    """Skip the test when ``what`` is missing, saying how to install it; under
    ``SNARPY_REQUIRE_ALL=1`` (as .ci/run sets it) fail instead, so CI never skips.

    ``install`` is the command a user runs, e.g. ``apt-get install sbcl``.
    """
    if available:
        return
    message = f"needs {what}: {install}"
    if os.environ.get("SNARPY_REQUIRE_ALL") == "1":
        pytest.fail(f"{message} (SNARPY_REQUIRE_ALL=1: CI runs every test)")
    pytest.skip(message)


def queue_exists(name: str) -> bool:
    """Whether the POSIX queue ``name`` exists (works without /dev/mqueue mounted)."""
    try:
        posix_ipc.MessageQueue(name).close()
        return True
    except posix_ipc.ExistentialError:
        return False


def processes() -> dict[int, tuple[int, str]]:
    """Every process's parent and command line (its words joined by spaces), by pid."""
    found = {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            cmd = open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode()
            parent = int(open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        found[int(pid)] = (parent, cmd)
    return found


def wait_until(condition, timeout: float = 5.0) -> bool:
    """Poll ``condition`` until it is true or ``timeout`` seconds pass."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.01)
    return False


class Peer:
    """A peer brain process (tests/ipc/peer.py) with its own robotipc side."""

    def __init__(self, mode: str, agent: int, q1: int, q2: int, prefix: str, backend: str):
        self.proc = subprocess.Popen(
            [sys.executable, str(TESTS / "ipc" / "peer.py"), mode, str(agent), str(q1),
             str(q2), prefix, backend],
            stdin=subprocess.PIPE, text=True,
        )

    def go(self) -> None:
        """Release a peer in ``wait`` mode."""
        self.proc.stdin.write("go\n")
        self.proc.stdin.flush()

    def finish(self, timeout: float = 10) -> int:
        """Wait for the peer to end by itself; kill it if it does not."""
        try:
            return self.proc.wait(timeout=timeout)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
