"""Process B forked warm, for a process that runs one run after another.

``snarpy run`` is one run, and spawns its process B in its first milliseconds
(``snarpy.early``). A Python process that calls ``run_agent`` (or ``run_asking``) again
and again would start each run's B afresh, Python, numpy and pybullet loading while the
higher brain waits: 0.12-0.25 s of every run here, a quarter of a 300-robot-second one.
So its first such run, which spawns its B as ever, also starts a warm process (``python
-m snarpy.sim.warm``, which says how it works); every later run takes its B from it: B
is forked, loaded, with a physics client open, and the run's own work (the world, the
robot) is all that is left before it meets its higher brain. No run waits for the warm
process to load: one that comes before it is ready spawns its B.

The warm process is this process's child, idle between runs, and ends with it (when its
socket's other end here closes: at exit, on ``close()``, or when this process dies,
however). Each B it forks is a run's process B as any other (``LowerBrain`` over an
``EarlyLower``): in this process's directory, environment, umask, CPUs, niceness and
resource limits as they are when the run starts; placed, signalled (by a pidfd the warm
process hands over), stopped and waited for the same way; gone when its run is. It ends cleanly
(SIGTERM: its outputs are written) should the warm process go first. What a process
takes in only as it starts cannot follow: the warm process is started anew when one of
``FROZEN`` in the environment has changed since it was, and ``close()`` ends it (so
that the next runs load snarpy's code afresh, after an edit in a notebook, say).
``SNARPY_WARM=0`` spawns each B afresh instead, as does a run whose B would need more
than a forked one has (a window: ``--gui``; the live view's pipe: ``--view``). A warm
process that has died is started anew; where two died as they loaded, or one cannot
be started at all, every run spawns its B. A child forked from this process
(``multiprocessing``) does not share it: it starts one of its own.
"""

from __future__ import annotations

import atexit
import contextlib
import errno
import json
import os
import select
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, BinaryIO

from snarpy.children import EarlyLower, Forked, until_gone
from snarpy.signals import held

OFF = "SNARPY_WARM"  # "0": every run spawns its B afresh
COMMAND = ["-m", "snarpy.sim.warm"]  # the warm process (its socket's number follows)
FORK_TIMEOUT_S = 10.0  # a ready warm process forks a B in a few ms; beyond this it is stuck
LOST = 255  # the status of a B whose warm process died before it could say
# What the interpreter and the libraries take in only as a process starts
FROZEN = ("PYTHONPATH", "PYTHONHOME", "PYTHONHASHSEED", "PYTHONOPTIMIZE", "PYTHONWARNINGS",
          "PYTHONSAFEPATH", "PYTHONUTF8", "PYTHONIOENCODING", "PYTHONFAULTHANDLER",
          "PYTHONDEVMODE", "LANG", "LC_ALL", "LC_CTYPE", "LD_PRELOAD", "LD_LIBRARY_PATH",
          "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
RLIMITS = ("RLIMIT_NOFILE", "RLIMIT_CORE", "RLIMIT_FSIZE", "RLIMIT_CPU", "RLIMIT_AS",
           "RLIMIT_DATA", "RLIMIT_STACK", "RLIMIT_NPROC")
_SLICE_S = 0.05  # the longest a wait for a B's end holds the replies to itself


class WarmGone(Exception):
    """The warm process has ended, or is stuck: it is replaced, and this run spawns B."""


class Declined(Exception):
    """This run cannot have a B forked warm (its request is too large, the warm process
    could not fork, the directory is gone): it spawns its B; the warm process stays."""


class WarmB(Forked):
    """A process B forked by the warm process: what of ``subprocess.Popen`` the launcher
    uses. Its exit status comes from the warm process, its parent; it is signalled by
    the pidfd the warm process handed over (so never a process that came after it with
    its pid), where there are pidfds."""

    def __init__(self, warm: Warm, pid: int, pidfd: int | None, stdin: BinaryIO,
                 args: list[str]) -> None:
        super().__init__(pid, stdin, args)
        self.warm, self.pidfd = warm, pidfd

    @property
    def lost(self) -> str | None:
        """Why it ended, if its warm process died first (the kernel then stopped it,
        and its status, if known at all, says only that); else None."""
        if self.returncode is not None and self.pid in self.warm.orphaned:
            return "its warm process died first, and it was stopped with it"
        return None

    def poll(self) -> int | None:
        if self.returncode is None:
            self._settle(self.warm.status(self, 0.0))
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        if self.poll() is None:
            self._settle(self.warm.status(self, timeout))  # None: not within timeout
            if self.returncode is None:
                raise subprocess.TimeoutExpired(self.args, timeout)
        return self.returncode

    def _settle(self, status: int | None) -> None:
        if status is not None and self.returncode is None:
            self.returncode = status
            if self.pidfd is not None:
                os.close(self.pidfd)
                self.pidfd = None

    def send_signal(self, sig: int) -> None:
        if self.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                if self.pidfd is not None:
                    signal.pidfd_send_signal(self.pidfd, sig)
                else:
                    os.kill(self.pid, sig)


class Warm:
    """This process's warm process: ``fork`` gives a B from it, once it is ``ready``."""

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
        self.link, self.frozen = here, frozen()
        self.ready = self.gone = False
        self._lock = threading.Lock()  # one request at a time; one reader of the replies
        self._ended: dict[int, int] = {}  # pid -> status, for Bs not yet asked about
        self.orphaned: set[int] = set()  # Bs that ended after the warm process had

    def is_ready(self, timeout: float = 0.0) -> bool:
        """Whether it has loaded (and is still there), waiting up to ``timeout`` s."""
        deadline = time.monotonic() + timeout
        with self._lock:
            while not self.ready and not self.gone:
                left = deadline - time.monotonic()
                if self._next(max(0.0, left)) is None and left <= 0:
                    break
        return self.ready and not self.gone

    def fork(self, label: list[str]) -> EarlyLower:
        """A B, waiting for its command line (``EarlyLower``'s ``send``); ``label``: the
        command line it shows in ps. ``WarmGone`` if the warm process has ended or is
        stuck, ``Declined`` if this run's B cannot come from it."""
        try:
            request = _request(label)
        except OSError as error:  # no current directory: B is spawned, and says so
            raise Declined(str(error)) from error
        stderr = tempfile.TemporaryFile()
        read, write = os.pipe()
        sent = False
        try:
            with self._lock:
                if self.gone:
                    raise WarmGone("ended")
                try:
                    socket.send_fds(self.link, [json.dumps(request).encode()],
                                    [read, stderr.fileno()], socket.MSG_NOSIGNAL)
                except OSError as error:
                    if error.errno == errno.EMSGSIZE:  # a huge environment: this run only
                        raise Declined(str(error)) from error
                    self.gone = True
                    raise WarmGone(str(error)) from error
                sent = True
                pid, pidfd = self._started(time.monotonic() + FORK_TIMEOUT_S)
        except BaseException as error:
            if sent and not isinstance(error, Declined):  # its answer (a B, waiting on
                self.gone = True  # the pipe closed now) would come to the next request
            os.close(write)
            stderr.close()
            raise
        finally:
            os.close(read)
        return EarlyLower.taking(WarmB(self, pid, pidfd, os.fdopen(write, "wb"), label),
                                 stderr)

    def _started(self, deadline: float) -> tuple[int, int | None]:
        """The pid (and pidfd) in the reply to the request just sent."""
        while True:
            reply = self._next(max(0.0, deadline - time.monotonic()))
            if reply is None:
                self.gone = True
                raise WarmGone("it did not answer")
            word, rest, fds = reply
            if word == "started":
                pid = int(rest)
                self._ended.pop(pid, None)  # an earlier B's with this pid, never asked for
                return pid, (fds[0] if fds else None)
            if word == "failed":
                raise Declined(rest)

    def status(self, b: WarmB, timeout: float | None) -> int | None:
        """B ``b``'s exit status, waiting up to ``timeout`` s for it (None: for as long
        as it takes); None if it has not ended. A B whose warm process is gone is waited
        for by its pidfd (``_orphan_status``). (The replies are read in slices, so that
        nothing else waits on this wait.)"""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            with self._lock:
                if b.pid not in self._ended and not self.gone:
                    self._next(_SLICE_S if deadline is None
                               else max(0.0, min(_SLICE_S, deadline - time.monotonic())))
                if b.pid in self._ended:
                    return self._ended.pop(b.pid)
            if self.gone:
                left = None if deadline is None else max(0.0, deadline - time.monotonic())
                status = _orphan_status(b, left)
                if status is not None:
                    self.orphaned.add(b.pid)
                return status
            if deadline is not None and time.monotonic() >= deadline:
                return None

    def _next(self, timeout: float | None) -> tuple[str, str, list[int]] | None:
        """The next reply (its word, the rest, its descriptors); an exit is kept for
        ``status``, ``ready`` noted. None on timeout, or (``gone`` set) at the end."""
        ready, _, _ = select.select([self.link], [], [], timeout)
        if not ready:
            return None
        with held():  # a reply read is a reply kept: a stop comes after
            try:
                packet, fds, _, _ = socket.recv_fds(self.link, 4096, 1)
            except OSError:
                packet, fds = b"", []
            if not packet:
                self.gone = True
                return None
            for fd in fds:
                os.set_inheritable(fd, False)
            word, _, rest = packet.decode().partition(" ")
            if word == "exit":
                pid, status = rest.split()
                self._ended[int(pid)] = int(status)
            elif word == "ready":
                self.ready = True
        return word, rest, fds

    def close(self) -> None:
        """End the warm process (its Bs, should any still run, are sent SIGTERM); one
        still loading, which would see its socket's end only once loaded, is killed."""
        self.gone = True
        with contextlib.suppress(OSError):
            self.link.close()
        if not self.ready and self.proc.poll() is None:
            self.proc.kill()  # it has forked nothing: nothing of it is lost
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.proc.wait(timeout=5)
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.stderr.close()


def frozen() -> dict[str, str | None]:
    """What of the environment a warm process took in as it started (``FROZEN``)."""
    return {name: os.environ.get(name) for name in FROZEN}


def _request(label: list[str]) -> dict[str, Any]:
    """What a B needs of this process as it is now (``snarpy.sim.warm``'s request)."""
    import resource

    cwd = os.getcwd()
    mask = os.umask(0o022)
    os.umask(mask)
    limits = {name: resource.getrlimit(getattr(resource, name))
              for name in RLIMITS if hasattr(resource, name)}
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    return {"cwd": cwd, "env": dict(os.environ), "label": label, "umask": mask,
            "cpus": cpus, "nice": os.nice(0), "rlimits": limits}


def _orphan_status(b: WarmB, timeout: float | None) -> int | None:
    """The status of B ``b``, whose warm process has gone: None if it has not ended
    within ``timeout`` s (None: however long it takes). The kernel gave it a new parent;
    where that is this process (a subreaper, as some containers' first process is), it
    is collected here, with its own status; elsewhere it is ``LOST``."""
    if b.pidfd is not None:  # readable once it has exited
        ended = bool(select.select([b.pidfd], [], [], timeout)[0])
    else:  # an old kernel, with no pidfds: until_gone looks every 10 ms
        until_gone(b.pid, 1e9 if timeout is None else timeout, lambda: _running(b.pid))
        ended = not _running(b.pid)
    if not ended:
        return None
    try:
        done, status = os.waitpid(b.pid, os.WNOHANG)
    except ChildProcessError:  # not ours to collect
        return LOST
    return os.waitstatus_to_exitcode(status) if done == b.pid else LOST


def _running(pid: int) -> bool:
    """Whether ``pid`` is there and not a zombie (which has ended, collected or not)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as stat:
            return stat.read().rsplit(b")", 1)[1].split()[0] != b"Z"
    except (OSError, IndexError):
        return False


_warm: Warm | None = None
_warm_lock = threading.Lock()
_unavailable = False  # warm processes died before they were ready: none is tried again
_failed_starts = 0  # how many did (one killed as it loaded is not yet the install's fault)
MOST_FAILED_STARTS = 2


def early_lower(label: list[str]) -> EarlyLower | None:
    """Process B for a run, forked from this process's warm process; None (the run then
    spawns its B) where there is none yet (it is started now), it is still loading, or
    it cannot be had (``SNARPY_WARM=0``, an install where it cannot start)."""
    global _warm, _unavailable, _failed_starts
    if os.environ.get(OFF) == "0" or _unavailable:
        return None
    with _warm_lock:
        if _warm is not None and (not _warm.is_ready() or _warm.frozen != frozen()):
            if _warm.gone and not _warm.ready:  # it died as it loaded: twice, and this
                _failed_starts += 1  # install cannot have one (each B spawned says why)
                _unavailable = _failed_starts >= MOST_FAILED_STARTS
            if _warm.gone or _warm.ready:  # died, or it took in another environment
                _warm.close()
                _warm = None
            if _unavailable or _warm is not None:  # (still loading: not waited for)
                return None
        if _warm is None:
            try:
                _warm = Warm()
            except WarmGone:
                _unavailable = True
            return None  # this run spawns its B; the next takes one from it
        try:
            return _warm.fork(label)
        except Declined:
            return None
        except WarmGone:
            _warm.close()
            _warm = None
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
    the parent's, and its replies the parent's to read; the child starts its own."""
    global _warm, _warm_lock
    if _warm is not None:
        with contextlib.suppress(OSError):
            _warm.link.close()  # the child's copy only: the parent's stays open
        _warm = None
    _warm_lock = threading.Lock()


os.register_at_fork(after_in_child=_forget_in_child)
