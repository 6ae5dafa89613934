"""Process B forked warm, for a process that runs one run after another.

``snarpy run`` is one run, and spawns its process B in its first milliseconds
(``snarpy.early``). A Python process that calls ``run_agent`` (or ``run_asking``) again
and again would start each run's B afresh, Python, numpy and pybullet loading while the
higher brain waits: 0.12-0.25 s of every run here, a quarter of a 300-robot-second one.
So the first such run starts a warm process (``python -m snarpy.sim.warm``, which says
how it works) and takes its B from it, and so does every later one: B is forked, loaded,
with a physics client open, and the run's own work (the world, the robot) is all that is
left before it meets its higher brain.

The warm process is this process's child, idle between runs, and ends with it (when its
socket's other end here closes: at exit, on ``close()``, or when this process dies,
however). Each B it forks is a run's process B as any other (``LowerBrain`` over an
``EarlyLower``): in this process's directory and environment as they are when the run
starts, placed, stopped and waited for the same way, and gone when its run is; it ends
cleanly (SIGTERM: its outputs are written) should the warm process go first.
``SNARPY_WARM=0`` spawns each B afresh instead, as does a run whose B would need more
than a forked one has (a window: ``--gui``; the live view's pipe: ``--view``). A warm
process that has died is started anew for the next run; where one cannot start, every
run spawns its B. A child forked from this process (``multiprocessing``) does not share
it: its first run starts one of its own.
"""

from __future__ import annotations

import atexit
import contextlib
import json
import os
import select
import socket
import subprocess
import sys
import tempfile
import threading
import time
from typing import BinaryIO

from snarpy.children import EarlyLower, Forked

OFF = "SNARPY_WARM"  # "0": every run spawns its B afresh
COMMAND = ["-m", "snarpy.sim.warm"]  # the warm process (its socket's number follows)
START_TIMEOUT_S = 60.0  # the warm process loads in about 0.2 s here
LOST = 255  # the status of a B whose warm process died before it could say
_SLICE_S = 0.05  # the longest a wait for a B's end holds the replies to itself


class WarmGone(Exception):
    """The warm process has ended (or never started): spawn B the ordinary way."""


class WarmB(Forked):
    """A process B forked by the warm process: what of ``subprocess.Popen`` the launcher
    uses (signalled as ``Forked`` is). Its exit status comes from the warm process, its
    parent."""

    def __init__(self, warm: Warm, pid: int, stdin: BinaryIO, args: list[str]) -> None:
        super().__init__(pid, stdin, args)
        self.warm = warm

    @property
    def lost(self) -> str | None:
        """Why it ended, if its warm process died first (the kernel then stopped it,
        and its status, if known at all, says only that); else None."""
        if self.returncode is not None and self.pid in self.warm.orphaned:
            return "its warm process died first, and it was stopped with it"
        return None

    def poll(self) -> int | None:
        if self.returncode is None:
            self.returncode = self.warm.status(self.pid, 0.0)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.poll() is None:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                raise subprocess.TimeoutExpired(self.args, timeout)
            self.returncode = self.warm.status(self.pid, left)
        return self.returncode


class Warm:
    """This process's warm process: ``fork`` gives a B from it."""

    def __init__(self) -> None:
        here, there = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.stderr = tempfile.TemporaryFile()  # why it died, should it
        # no pool of BLAS threads in a process that forks (unless the user chose one)
        env = {"OPENBLAS_NUM_THREADS": "1", **os.environ}
        try:
            self.proc = subprocess.Popen(
                [sys.executable, *COMMAND, str(there.fileno())],
                pass_fds=(there.fileno(),), stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL, stderr=self.stderr, env=env,
                process_group=0)  # a Ctrl-C at the terminal is the launcher's to pass on
        except OSError as error:
            here.close()
            self.stderr.close()
            raise WarmGone(str(error)) from error
        finally:
            there.close()
        self.link = here
        self.gone = False
        self._lock = threading.Lock()  # one request at a time; one reader of the replies
        self._ended: dict[int, int] = {}  # pid -> status, for Bs not yet asked about
        self.orphaned: set[int] = set()  # Bs that ended after the warm process had

    def fork(self, label: list[str]) -> EarlyLower:
        """A B, waiting for its command line (``EarlyLower``'s ``send``); ``label``: the
        command line it shows in ps. ``WarmGone`` if the warm process has ended."""
        stderr = tempfile.TemporaryFile()
        read, write = os.pipe()
        request = {"cwd": os.getcwd(), "env": dict(os.environ), "label": label}
        try:
            with self._lock:
                if self.gone:
                    raise WarmGone("ended")
                try:
                    socket.send_fds(self.link, [json.dumps(request).encode()],
                                    [read, stderr.fileno()])
                except OSError as error:
                    self.gone = True
                    raise WarmGone(str(error)) from error
                pid = self._started(time.monotonic() + START_TIMEOUT_S)
        except BaseException:
            os.close(write)
            stderr.close()
            raise
        finally:
            os.close(read)
        return EarlyLower.taking(WarmB(self, pid, os.fdopen(write, "wb"), label), stderr)

    def _started(self, deadline: float) -> int:
        """The pid in the reply to the request just sent (exits said meanwhile are kept)."""
        while True:
            line = self._next(deadline - time.monotonic())
            if line is None:
                self.gone = True
                raise WarmGone("it did not answer")
            word, _, rest = line.partition(" ")
            if word == "started":
                return int(rest)
            if word == "failed":
                raise WarmGone(rest)

    def status(self, pid: int, timeout: float | None) -> int | None:
        """B ``pid``'s exit status, waiting up to ``timeout`` s for it (None: for as long
        as it takes); None if it has not ended. A B whose warm process is gone is waited
        for by its pid; its status is then ``LOST``. (The replies are read in slices, so
        that another run's request is not held up meanwhile.)"""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            with self._lock:
                if pid not in self._ended and not self.gone:
                    self._next(_SLICE_S if deadline is None
                               else max(0.0, min(_SLICE_S, deadline - time.monotonic())))
                if pid in self._ended:
                    return self._ended.pop(pid)
            if self.gone:
                left = None if deadline is None else max(0.0, deadline - time.monotonic())
                status = _orphan_status(pid, left)
                if status is not None:
                    self.orphaned.add(pid)
                return status
            if deadline is not None and time.monotonic() >= deadline:
                return None

    def _next(self, timeout: float | None) -> str | None:
        """The next reply, as a line; an exit is kept for ``status``. None on timeout,
        or (with ``gone`` set) at the socket's end."""
        ready, _, _ = select.select([self.link], [], [], timeout)
        if not ready:
            return None
        try:
            packet = self.link.recv(4096)
        except OSError:
            packet = b""
        if not packet:
            self.gone = True
            return None
        line = packet.decode()
        word, _, rest = line.partition(" ")
        if word == "exit":
            pid, status = rest.split()
            self._ended[int(pid)] = int(status)
        return line

    def close(self) -> None:
        """End the warm process (its Bs, should any still run, are sent SIGTERM)."""
        self.gone = True
        with contextlib.suppress(OSError):
            self.link.close()
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.proc.wait(timeout=5)
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.stderr.close()


def _orphan_status(pid: int, timeout: float | None) -> int | None:
    """The status of B ``pid``, whose warm process has gone: None if it has not ended
    within ``timeout`` s (None: however long it takes). The kernel gave it a new parent;
    where that is this process (a subreaper, as some containers' first process is), it
    is collected here, with its own status; elsewhere it is ``LOST``."""
    try:
        fd = os.pidfd_open(pid)
    except ProcessLookupError:
        return LOST  # ended, and collected by its new parent
    except (OSError, AttributeError):  # no pidfds (old kernels): look every 10 ms
        fd = None
    deadline = None if timeout is None else time.monotonic() + timeout
    try:
        while True:
            if fd is not None:
                ended = bool(select.select([fd], [], [], timeout)[0])  # readable: it exited
            else:
                ended = not _running(pid)
            if ended:
                try:
                    done, status = os.waitpid(pid, os.WNOHANG)
                except ChildProcessError:  # not ours to collect
                    return LOST
                return os.waitstatus_to_exitcode(status) if done == pid else LOST
            if fd is not None or (deadline is not None and time.monotonic() >= deadline):
                return None
            time.sleep(0.01)
    finally:
        if fd is not None:
            os.close(fd)


def _running(pid: int) -> bool:
    """Whether ``pid`` is there and not a zombie (which has ended, collected or not)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as stat:
            return stat.read().rsplit(b")", 1)[1].split()[0] != b"Z"
    except (OSError, IndexError):
        return False


_warm: Warm | None = None
_warm_lock = threading.Lock()
_unavailable = False  # a warm process failed before it forked anything: none is tried again


def early_lower(label: list[str]) -> EarlyLower | None:
    """Process B for a run, forked from this process's warm process (started now if it
    is not running); None where it cannot be (``SNARPY_WARM=0``, no warm process to be
    had): the run then spawns its B."""
    global _warm, _unavailable
    if os.environ.get(OFF) == "0" or _unavailable:
        return None
    with _warm_lock:
        for _ in range(2):  # one that died since the last run is started anew, once
            fresh = _warm is None or _warm.gone
            try:
                if fresh:
                    if _warm is not None:
                        _warm.close()
                    _warm = Warm()
                return _warm.fork(label)
            except WarmGone:
                if _warm is not None:
                    _warm.close()
                    _warm = None
                if fresh:  # it never started: this install cannot have one (B says why)
                    _unavailable = True
                    return None
    return None


@atexit.register
def close() -> None:
    """End this process's warm process, if it has one (the next run starts another)."""
    global _warm
    with _warm_lock:
        if _warm is not None:
            _warm.close()
            _warm = None


def _forget_in_child() -> None:
    """In a child forked from this process (multiprocessing, say): the warm process is
    the parent's, and its replies the parent's to read; the child's first run starts one
    of its own."""
    global _warm, _warm_lock
    if _warm is not None:
        with contextlib.suppress(OSError):
            _warm.link.close()  # the child's copy only: the parent's stays open
        _warm = None
    _warm_lock = threading.Lock()


os.register_at_fork(after_in_child=_forget_in_child)
