"""The launcher's children: what each does before it runs, and process B started early.

A base module (of snarpy's, it imports only ``snarpy.signals``), so that ``snarpy run``
can start the lower brain's process before it loads anything else. The launcher's
imports and the agent's KL file then load while that process loads Python, pybullet,
numpy and the SAL, on the other core, and the run begins sooner. ``EarlyLower`` is that
process, waiting for its command line (``python -m snarpy.sim --args-on-stdin``); the
launcher's ``LowerBrain`` takes it over once the run is known.
"""

from __future__ import annotations

import ctypes
import json
import os
import signal
import subprocess
import sys
import tempfile
from collections.abc import Callable, Sequence
from typing import TextIO

from snarpy.signals import STOPPING, held

ARGS_ON_STDIN = "--args-on-stdin"  # python -m snarpy.sim's: the command line comes later

_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def child_preexec(launcher: int, on_parent_death: int = signal.SIGTERM) -> Callable[[], None]:
    """What a child of ``launcher`` (process B, a foreign higher brain, a sweep's run) does
    before it runs, in the forked child; ``on_parent_death`` is the signal the kernel sends
    it if ``launcher`` dies first."""

    def prepare() -> None:
        # SIGINT means KeyboardInterrupt even when the launcher itself was started with
        # SIGINT ignored (as background jobs are): it is how the launcher asks B to stop
        # and still write its outputs.
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        # The launcher holds them back while it forks (held); the child must not.
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOPPING)
        # If the launcher dies before B's bridge has met its own (so B cannot learn of it
        # from the bridge), the kernel sends B that signal, which B ends on cleanly.
        try:
            ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, on_parent_death, 0, 0, 0)
        except (OSError, AttributeError):
            pass
        if os.getppid() != launcher:  # it died already, before prctl took
            os._exit(1)

    return prepare


class EarlyLower:
    """Process B, started before its run is known. It loads, then reads its command line
    (a JSON list: ``python -m snarpy.sim``'s arguments) from its stdin, which stays its
    gate afterwards. ``label``: words its own command line ends with, that say whose it
    is (``snarpy run ... --out DIR``). ``send`` gives it the line; ``close`` calls off one
    never sent it (killed: it has opened nothing and written nothing). Should this
    process end first, B reads the end of its stdin and exits, having done nothing."""

    def __init__(self, label: Sequence[str] = ()) -> None:
        self.stderr = tempfile.TemporaryFile()
        self.sent = False
        with held():  # a Ctrl-C comes once self.proc is known, for close() to stop
            self.proc = subprocess.Popen(
                # the label (the command it is for) only tells ps, and the tests, whose it is
                [sys.executable, "-m", "snarpy.sim", ARGS_ON_STDIN, *label],
                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self.stderr,
                process_group=0,  # Ctrl-C is the launcher's to pass on, so outputs get written
                preexec_fn=child_preexec(os.getpid()),
            )

    def send(self, argv: list[str]) -> None:
        """Give it its command line; it is then the caller's (a ``LowerBrain``)."""
        self.sent = True
        try:
            self.proc.stdin.write(json.dumps(argv).encode() + b"\n")
            self.proc.stdin.flush()
        except OSError:
            pass  # it died meanwhile: the handshake says why, from its stderr

    def close(self) -> None:
        """Call it off, unless it was sent its command line (then it is not ours)."""
        if self.sent:
            return
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        self.proc.stdin.close()
        self.stderr.close()


def read_args(stream: TextIO) -> list[str] | None:
    """B's side: the command line an ``EarlyLower`` was sent, or None if its launcher
    called the run off (the stream ended first)."""
    line = stream.readline()
    if not line.strip():
        return None
    try:
        argv = json.loads(line)
    except ValueError:
        argv = None
    if not isinstance(argv, list) or not all(isinstance(a, str) for a in argv):
        raise ValueError(f"{ARGS_ON_STDIN}: expected a JSON list of strings on stdin, got "
                         f"{line.strip()[:80]!r}")
    return argv
