"""What the foreign-brain tests share: where things are, the bridge environment, a
running pair of brains, and a look for helpers left running."""

from __future__ import annotations

import json
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

from snarpy.foreign import bridge_environment
from snarpy.resources import data_dir

EXAMPLES = data_dir("examples")
HERE = Path(__file__).resolve().parent
Q1, Q2 = 500, 501


def bridge_env(prefix: str) -> dict[str, str]:
    """The environment a foreign higher brain finds its side of the bridge in."""
    return {**os.environ, **bridge_environment(Q1, Q2, prefix)}


@dataclass
class Pair:
    lower: subprocess.Popen
    higher: subprocess.Popen
    out: Path

    def wait(self, timeout: float = 120) -> tuple[int, int]:
        return self.higher.wait(timeout=timeout), self.lower.wait(timeout=timeout)

    def summary(self) -> dict:
        return json.loads((self.out / "summary.json").read_text())

    def higher_said(self) -> str:
        return self.higher.stderr.read().decode(errors="replace")


def helpers_of(prefix: str) -> list[int]:
    """Pids of mqI helpers still running on this prefix's queues."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            argv = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if Path(argv[0].decode(errors="replace")).name == "mqi" and prefix.encode() in argv:
            found.append(int(entry.name))
    return found
