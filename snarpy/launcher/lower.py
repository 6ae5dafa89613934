"""Process B, the lower brain (``python -m snarpy.sim PMLc``), as the launcher starts and
stops it (what every child of the launcher does before it runs is ``snarpy.children``'s)."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import tempfile
import time

from snarpy.children import EarlyLower, child_preexec, ended_how, until_gone

START_TIMEOUT_S = 60.0  # pybullet and the world load in about a second here
END_TIMEOUT_S = 30.0  # the lower brain writes its outputs, then exits


def _exited(proc: subprocess.Popen, timeout: float) -> None:
    """Wait up to ``timeout`` s for ``proc`` to exit, woken as it does (by a pidfd):
    ``Popen.wait`` with a timeout polls, and sleeps up to 50 ms past the exit, which
    every run's end paid while the lower brain wrote its outputs."""
    if proc.poll() is None:
        until_gone(proc.pid, timeout, lambda: proc.poll() is None)


class LowerBrain:
    """Process B: the PMLc brain in the simulator, started and stopped by the launcher.

    ``gated``: it loads (Python, pybullet, the world) and then waits, having opened no
    bridge and written nothing, until ``release()`` lets it go on or ``close()`` calls it
    off; so its start-up overlaps the higher brain's loading, and a higher brain that
    fails to load still costs nothing. ``brain``: the lower brain's brain (PMLc, or one
    that asks a reasoner); ``feed_fd``: the write end of a pipe for B's live-view feed
    (``--view``), which B inherits. ``early``: the process to use, started before the run
    was known (``snarpy.children.EarlyLower``, as ``snarpy run`` does); with a
    ``feed_fd`` it cannot inherit, it is called off and B started anew.
    """

    patience = START_TIMEOUT_S  # wall seconds it may take to answer its first directive

    def __init__(self, args: list[str], brain: str = "PMLc", gated: bool = False,
                 feed_fd: int | None = None, early: EarlyLower | None = None) -> None:
        self.gated = gated
        argv = [brain, *args, *(["--set", "gate=stdin"] if gated else [])]
        if feed_fd is not None:
            argv += ["--feed-fd", str(feed_fd)]
            if early is not None:
                early.close()
                early = None
        if early is not None:
            early.send(argv)
            self.proc, self.stderr = early.proc, early.stderr
            if not gated:  # nothing more is to come down its stdin
                with contextlib.suppress(OSError):  # it died: the handshake says why
                    self.proc.stdin.close()
            return
        self.stderr = tempfile.TemporaryFile()
        fds = () if feed_fd is None else (feed_fd,)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "snarpy.sim", *argv],
            stdin=subprocess.PIPE if gated else subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, stderr=self.stderr,
            process_group=0,  # Ctrl-C is the launcher's to pass on, so outputs get written
            preexec_fn=child_preexec(os.getpid()), pass_fds=fds,
        )

    def release(self, placed: bool = False) -> None:
        """Let a gated lower brain open its bridge and run, told whether it is ``placed``
        on CPUs of its own (``snarpy.placement``); it may have died meanwhile: the
        handshake then says why."""
        if self.gated:
            self.gated = False
            try:
                self.proc.stdin.write(b"go placed\n" if placed else b"go\n")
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
        lost = getattr(self.proc, "lost", None)  # forked warm (snarpy.launcher.warm)
        if lost:
            return lost
        if status is not None and status < 0:  # a signal: it had no say
            how = ended_how(status)
            return f"{lines[-1].removeprefix('snarpy: error: ')} ({how})" if lines else how
        said = lines[-1].removeprefix("snarpy: error: ") if lines else "no message"
        return f"{said} ({ended_how(status) if status is not None else 'still running'})"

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
            # what it never read (its command line, if it died first): nothing to lose
            with contextlib.suppress(OSError):
                self.proc.stdin.close()
        self.stderr.close()


class RemoteLower:
    """A lower brain on another machine (``snarpy lower --listen``), reached over the
    bridge alone: nothing of it is a process of ours, so there is nothing to stop here.
    It writes its outputs where it runs; it is gone when the bridge says so."""

    def __init__(self, endpoint: str, wait: float) -> None:
        self.endpoint, self.patience = endpoint, wait

    def release(self, placed: bool = False) -> None:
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
