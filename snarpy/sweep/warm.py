"""A sweep's runs started warm: forked from a process that has loaded snarpy already.

A sweep starts many ordinary runs, and each ``snarpy run`` would start Python afresh and
import the launcher, the KL and, in its process B, numpy, pybullet and the SAL: about
0.3 s of CPU a run here, much of a 60-robot-second run's whole cost. A warm process
(``python -m snarpy.sweep.warm_process``, one per worker process, started on its first
run; this module is the worker's side, ``Warm``) has imported all that once, and forks
each run from itself. The run is still ``snarpy run`` with the command line a user would
type, parsed and done by the same code (``snarpy.cli.main``), in a process of its own
with a process B of its own (itself forked warm: ``snarpy.children.EarlyLower``): only
the loading is shared.

The warm process and its worker talk in lines on its stdin and stdout: the worker sends
``{"argv": [...], "stderr": PATH, "cwd": DIR}`` (JSON) to start a run, and reads back
``started PID``, then ``exit PID STATUS`` when that run ends (STATUS as ``Popen``'s
``returncode``: negative for a signal). A run forked so takes SIGINT as a Ctrl-C, and is
sent one if the warm process dies; the warm process ends when its stdin does (the worker
closed it, or died: it also gets SIGTERM then), and its runs then get that SIGINT.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading

from snarpy import placement
from snarpy.children import child_preexec, until_gone


class WarmRun:
    """A run the warm process forked: what ``Popen`` offers that a sweep uses."""

    def __init__(self, pid: int) -> None:
        self.pid = pid
        self.returncode: int | None = None
        self._ended = threading.Event()

    def _end(self, status: int) -> None:
        self.returncode = status
        self._ended.set()

    def wait(self, timeout: float | None = None) -> int:
        if not self._ended.wait(timeout):
            raise subprocess.TimeoutExpired(f"snarpy run (pid {self.pid})", timeout)
        return self.returncode

    def poll(self) -> int | None:
        return self.returncode

    def send_signal(self, sig: int) -> None:
        if self.returncode is None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.pid, sig)


class Warm:
    """The warm process of this worker process: ``start`` forks a run from it."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._runs: dict[int, WarmRun] = {}
        self._started: list[WarmRun] = []
        self._replied = threading.Condition(self._lock)
        self.stderr = tempfile.TemporaryFile()  # why it died, should it
        # no pool of BLAS threads in a process that forks (unless the user chose one); runs
        # side by side leave their CPUs to the scheduler (snarpy.placement)
        env = {"OPENBLAS_NUM_THREADS": "1", **os.environ, placement.OFF: "0"}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "snarpy.sweep.warm_process"], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=self.stderr, env=env,
            preexec_fn=child_preexec(os.getpid()))
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def alive(self) -> bool:
        return self.proc.poll() is None

    def start(self, argv: list[str], stderr: str) -> WarmRun:
        """Fork ``snarpy ARGV`` (its stderr to the file ``stderr``); its handle."""
        request = json.dumps({"argv": argv, "stderr": stderr, "cwd": os.getcwd()})
        with self._lock:
            try:
                self.proc.stdin.write(request.encode() + b"\n")
                self.proc.stdin.flush()
            except (OSError, ValueError):
                raise OSError(self.gone()) from None
            while not self._started:
                if not self._replied.wait(timeout=1.0) and not self.alive():
                    raise OSError(self.gone())
            return self._started.pop(0)

    def gone(self) -> str:
        """Why it cannot start runs: it is gone, in its own last words."""
        self.stderr.seek(0)
        lines = self.stderr.read().decode(errors="replace").strip().splitlines()
        return "the sweep's warm process is gone" + (f": {lines[-1]}" if lines else "")

    def _read(self) -> None:
        for line in self.proc.stdout:
            words = line.decode().split()
            with self._lock:
                if words[:1] == ["started"]:  # known at once, so its exit is never missed
                    run = WarmRun(int(words[1]))
                    self._runs[run.pid] = run
                    self._started.append(run)
                    self._replied.notify_all()
                elif words[:1] == ["exit"]:
                    run = self._runs.pop(int(words[1]), None)
                    if run is not None:
                        run._end(int(words[2]))
        with self._lock:  # it is gone: its runs were sent SIGINT, and end as on a Ctrl-C
            left, self._runs = list(self._runs.values()), {}
            self._replied.notify_all()
        for run in left:  # (not its children: they are told only when each is gone)
            _gone(run.pid)
            run._end(-signal.SIGINT)

    def close(self) -> None:
        """End it (its runs, if any still go, are sent SIGINT) and wait for it; one with
        no run (still loading, say) has nothing to lose, and is killed."""
        with self._lock:
            idle = not self._runs and not self._started
        if idle:
            self.proc.kill()
        with contextlib.suppress(OSError, ValueError):
            self.proc.stdin.close()
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self._reader.join(timeout=5)
        self.stderr.close()


def _gone(pid: int, timeout: float = 60.0) -> None:
    """Wait up to ``timeout`` s for process ``pid`` (not a child of ours) to be gone."""
    until_gone(pid, timeout, lambda: _exists(pid))


def _exists(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's, by now: ours is gone
        return False
    return True


_warm: Warm | None = None
_warm_lock = threading.Lock()


def warm() -> Warm:
    """This process's warm process, started on first use (again, should it have died)."""
    global _warm
    with _warm_lock:
        if _warm is None or not _warm.alive():
            _warm = Warm()
        return _warm


def close() -> None:
    """End this process's warm process, if it has one."""
    global _warm
    with _warm_lock:
        if _warm is not None:
            _warm.close()
            _warm = None
