"""Sweeps as a user starts them: real ``snarpy sweep`` processes, real Dask workers, real
runs with their brains and mqI helpers, under a queue prefix of each test's own.

Everything a sweep starts inherits its environment, so a process left behind is found by
its ``SNARPY_PREFIX``, whatever its command line says (Dask's workers say little), or,
for a run forked warm, by its command line, which names the place.
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from support import require, wait_until

_counter = itertools.count(1)


def with_prefix(prefix: str, path: Path | None = None) -> list[str]:
    """Command lines of the processes (other than this one) that carry ``prefix``, or
    whose command line names ``path`` (a run forked from a sweep's warm process shows in
    ps as the command it stands for, which moves its environment out of /proc's view)."""
    marker = f"SNARPY_PREFIX={prefix}".encode()
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            cmd = (open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ")
                   .decode(errors="replace"))
            if (marker in open(f"/proc/{pid}/environ", "rb").read().split(b"\0")
                    or (path is not None and str(path) in cmd)):
                found.append(cmd)
        except OSError:
            continue
    return found


def queues(prefix: str) -> list[str]:
    return sorted(n for n in os.listdir("/dev/mqueue") if n.startswith(f"{prefix}."))


@dataclass
class Place:
    """A directory to work in, a prefix of its own, and the environment that carries it."""

    prefix: str
    env: dict[str, str]
    path: Path

    def snarpy(self, *args: str, timeout: float = 300, **kwargs) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "snarpy", *args], capture_output=True,
                              text=True, timeout=timeout, env=self.env, cwd=self.path,
                              **kwargs)

    def left_behind(self) -> tuple[list[str], list[str]]:
        """Processes and queues of this place's still there after a short grace."""
        wait_until(lambda: not with_prefix(self.prefix, self.path)
                   and not queues(self.prefix), 15)
        return with_prefix(self.prefix, self.path), queues(self.prefix)


def make_place(path: Path) -> Place:
    require(os.path.ismount("/dev/mqueue"), "the mqueue file system (to list queues)",
            "mount -t mqueue none /dev/mqueue")
    prefix = f"snarpysweep{os.getpid()}x{next(_counter)}"
    env = {**os.environ, "SNARPY_PREFIX": prefix, "PYTHONUNBUFFERED": "1"}
    return Place(prefix, env, path)
