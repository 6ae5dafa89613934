"""Process B, the lower brain (``python -m snarpy.sim PMLc``), as the launcher starts and
stops it; and what every child of the launcher does before it runs."""

from __future__ import annotations

import ctypes
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

from snarpy.launcher.signals import STOPPING

START_TIMEOUT_S = 60.0  # pybullet and the world load in about a second here
END_TIMEOUT_S = 30.0  # the lower brain writes its outputs, then exits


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
        # The launcher holds them back while it forks (signals.held); the child must not.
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


def _exited(proc: subprocess.Popen, timeout: float) -> None:
    """Wait up to ``timeout`` s for ``proc`` to exit, woken as it does (by a pidfd):
    ``Popen.wait`` with a timeout polls, and sleeps up to 50 ms past the exit, which
    every run's end paid while the lower brain wrote its outputs."""
    if proc.poll() is not None or not hasattr(os, "pidfd_open"):
        return
    try:
        fd = os.pidfd_open(proc.pid)
    except OSError:
        return
    try:
        select.select([fd], [], [], timeout)
    finally:
        os.close(fd)


class LowerBrain:
    """Process B: the PMLc brain in the simulator, started and stopped by the launcher.

    ``gated``: it loads (Python, pybullet, the world) and then waits, having opened no
    bridge and written nothing, until ``release()`` lets it go on or ``close()`` calls it
    off; so its start-up overlaps the higher brain's loading, and a higher brain that
    fails to load still costs nothing. ``brain``: the lower brain's brain (PMLc, or one
    that asks a reasoner); ``feed_fd``: the write end of a pipe for B's live-view feed
    (``--view``), which B inherits.
    """

    patience = START_TIMEOUT_S  # wall seconds it may take to answer its first directive

    def __init__(self, args: list[str], brain: str = "PMLc", gated: bool = False,
                 feed_fd: int | None = None) -> None:
        self.stderr = tempfile.TemporaryFile()
        self.gated = gated
        fds = () if feed_fd is None else (feed_fd,)
        if feed_fd is not None:
            args = [*args, "--feed-fd", str(feed_fd)]
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "snarpy.sim", brain, *args,
             *(["--set", "gate=stdin"] if gated else [])],
            stdin=subprocess.PIPE if gated else subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=self.stderr,
            process_group=0,  # Ctrl-C is the launcher's to pass on, so outputs get written
            preexec_fn=child_preexec(os.getpid()), pass_fds=fds,
        )

    def release(self) -> None:
        """Let a gated lower brain open its bridge and run (it may have died meanwhile:
        the handshake then says why)."""
        if self.gated:
            self.gated = False
            try:
                self.proc.stdin.write(b"go\n")
                self.proc.stdin.close()
            except OSError:
                pass

    def alive(self) -> bool:
        return self.proc.poll() is None

    def complaint(self) -> str:
        """Why it stopped, in its own words (its last stderr line)."""
        self.stderr.seek(0)
        lines = self.stderr.read().decode(errors="replace").strip().splitlines()
        status = self.proc.poll()
        said = lines[-1].removeprefix("snarpy: error: ") if lines else "no message"
        return f"{said} (exit status {status})"

    def silent(self) -> str:
        """Why the run could not start: it never answered within ``patience`` seconds."""
        return f"the lower brain did not answer within {self.patience:.0f} s"

    def ended_by_itself(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for it to exit; True if it did, with status 0."""
        deadline = time.monotonic() + timeout
        _exited(self.proc, timeout)
        try:
            return self.proc.wait(timeout=max(0.0, deadline - time.monotonic())) == 0
        except subprocess.TimeoutExpired:
            return False

    def stop(self, sig: int = signal.SIGTERM, timeout: float = END_TIMEOUT_S) -> None:
        """Ask it to stop (SIGINT lets it write its outputs), then make sure it has; one
        still gated is called off, and writes nothing."""
        if self.gated:
            self.close()
        elif self.alive():
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()

    def close(self) -> None:
        """Make sure it has gone (a gated one still waiting has nothing to lose: kill it)."""
        if self.alive():
            self.proc.kill()
            self.proc.wait()
        if self.proc.stdin is not None and not self.proc.stdin.closed:
            self.proc.stdin.close()
        self.stderr.close()


class RemoteLower:
    """A lower brain on another machine (``snarpy lower --listen``), reached over the
    bridge alone: nothing of it is a process of ours, so there is nothing to stop here.
    It writes its outputs where it runs; it is gone when the bridge says so."""

    def __init__(self, endpoint: str, wait: float) -> None:
        self.endpoint, self.patience = endpoint, wait

    def release(self) -> None:
        """It runs already, there."""

    def alive(self) -> bool:
        return True  # as far as we can know: the bridge tells us when it is not

    def complaint(self) -> str:
        return f"the lower brain at {self.endpoint} went away"

    def silent(self) -> str:
        """Why the run could not start: it never answered within ``patience`` seconds."""
        return (f"no lower brain answered at {self.endpoint} within {self.patience:g} s "
                "(is `snarpy lower --listen` running there, and reachable from here?)")

    def ended_by_itself(self, timeout: float) -> bool:
        return True

    def stop(self, sig: int = signal.SIGTERM, timeout: float = END_TIMEOUT_S) -> None:
        """Nothing to stop: shutting our side of the bridge down ends it there."""

    def close(self) -> None:
        """Nothing of it is here."""
