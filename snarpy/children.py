"""The launcher's children: what each does before it runs, and process B started early.

A base module (of snarpy's, it imports only ``snarpy.signals``), so that ``snarpy run``
can start the lower brain's process before it loads anything else. The launcher's
imports and the agent's KL file then load while that process loads Python, pybullet,
numpy and the SAL, on the other core, and the run begins sooner. ``EarlyLower`` is that
process, waiting for its command line (``python -m snarpy.sim --args-on-stdin``); the
launcher's ``LowerBrain`` takes it over once the run is known.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any, BinaryIO, NoReturn, TextIO

from snarpy import early
from snarpy.early import ARGS_ON_STDIN  # noqa: F401 - python -m snarpy.sim's flag
from snarpy.signals import STOPPING, held

_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def child_preexec(launcher: int, on_parent_death: int = signal.SIGTERM,
                  sigint: Any = signal.SIG_DFL) -> Callable[[], None]:
    """What a child of ``launcher`` (process B, a foreign higher brain, a sweep's run) does
    before it runs, in the forked child; ``on_parent_death`` is the signal the kernel sends
    it if ``launcher`` dies first. ``sigint``: its SIGINT handler until it runs (a child
    forked to go on in Python, not to start a program, takes Python's own:
    ``signal.default_int_handler``, set before a Ctrl-C held back meanwhile arrives)."""

    def prepare() -> None:
        # SIGINT means KeyboardInterrupt even when the launcher itself was started with
        # SIGINT ignored (as background jobs are): it is how the launcher asks B to stop
        # and still write its outputs.
        signal.signal(signal.SIGINT, sigint)
        # The launcher holds them back while it forks (held); the child must not.
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOPPING)
        _end_with(launcher, on_parent_death)

    return prepare


def _end_with(launcher: int, on_parent_death: int = signal.SIGTERM) -> None:
    """If ``launcher`` (our parent) dies before B's bridge has met its own (so B cannot
    learn of it from the bridge), the kernel sends us ``on_parent_death``, which B ends on
    cleanly; if it is gone already, before prctl took, we end now."""
    try:
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, on_parent_death, 0, 0, 0)
    except (OSError, AttributeError):
        pass
    if os.getppid() != launcher:
        os._exit(1)


def watch_launcher() -> None:
    """In B spawned ahead (``snarpy.early``), first thing: what ``child_preexec`` does in
    a child before it runs, for the launcher its environment names (taken out of it, so
    that B's own children are not told)."""
    launcher = os.environ.pop(early.LAUNCHER_ENV, None)
    if launcher is not None and launcher.isdigit():
        _end_with(int(launcher))


# In a process that has loaded process B's modules already (a sweep's warm run:
# ``snarpy.sweep.warm``), what B runs (``python -m snarpy.sim --args-on-stdin``'s main):
# ``EarlyLower`` then forks B from this process rather than start Python afresh.
warm_lower: Callable[[], int] | None = None


def until_gone(pid: int, timeout: float, running: Callable[[], bool]) -> None:
    """Wait up to ``timeout`` s for process ``pid`` (a child or not) to end, woken as it
    does, by a pidfd; where there are none (old kernels), asking ``running()`` every
    10 ms."""
    try:
        fd = os.pidfd_open(pid)
    except (OSError, AttributeError):  # gone already (then running() says so), or no pidfds
        deadline = time.monotonic() + timeout
        while running() and time.monotonic() < deadline:
            time.sleep(0.01)
        return
    try:
        select.select([fd], [], [], timeout)
    finally:
        os.close(fd)


class Forked:
    """A child forked without a new program (``EarlyLower`` in a warm process): what of
    ``subprocess.Popen`` the launcher uses of process B."""

    def __init__(self, pid: int, stdin: BinaryIO, args: list[str]) -> None:
        self.pid, self.stdin, self.args = pid, stdin, args
        self.returncode: int | None = None

    def _reap(self, flags: int) -> int | None:
        if self.returncode is None:
            try:
                pid, status = os.waitpid(self.pid, flags)
            except ChildProcessError:  # reaped elsewhere: its status is lost
                pid, status = self.pid, 255 << 8
            if pid == self.pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def poll(self) -> int | None:
        return self._reap(os.WNOHANG)

    def wait(self, timeout: float | None = None) -> int:
        if timeout is not None and self.poll() is None:
            until_gone(self.pid, timeout, lambda: self.poll() is None)
            if self.poll() is None:
                raise subprocess.TimeoutExpired(self.args, timeout)
        return self._reap(0)

    def send_signal(self, sig: int) -> None:
        if self.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.pid, sig)

    def kill(self) -> None:
        self.send_signal(signal.SIGKILL)


def _fork(body: Callable[[], int], args: list[str], stderr: int) -> Forked:
    """Fork a child that runs ``body`` with a pipe for its stdin (ours to write), nothing
    for its stdout and ``stderr``, as ``child_preexec`` would have it; it exits with
    ``body``'s status and never returns here."""
    launcher = os.getpid()
    read, write = os.pipe()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):
            stream.flush()  # or the child writes our buffered output again
    pid = os.fork()
    if pid == 0:
        live_out(lambda: _become_b(body, read, stderr, launcher, args))
    os.close(read)
    return Forked(pid, os.fdopen(write, "wb"), args)


def _become_b(body: Callable[[], int], read: int, stderr: int, launcher: int,
              args: list[str]) -> int:
    """In ``_fork``'s child: settled as B, then ``body``."""
    settle(read, stderr, launcher)
    atexit._clear()  # the launcher's are the launcher's
    name_process(args)
    return body()


def settle(stdin: int | None, stderr: int, parent: int,
           on_parent_death: int = signal.SIGTERM) -> None:
    """Make a child forked to go on in Python (B forked warm, a sweep's run) what a
    program its parent started would be: its stdin from ``stdin`` (None: nothing), its
    stdout to nothing and its stderr to ``stderr``, no other file of its parent's, a
    process group of its own (a Ctrl-C at a terminal is the parent's to pass on); SIGTERM
    and SIGCHLD as a fresh Python has them (SIGPIPE stays ignored, as Python starts with
    it); then as ``child_preexec`` makes a child, with Python's SIGINT handler, so that a
    Ctrl-C held back since the fork comes as KeyboardInterrupt."""
    null = os.open(os.devnull, os.O_RDWR)
    os.dup2(null if stdin is None else stdin, 0)
    os.dup2(null, 1)
    os.dup2(stderr, 2)
    os.closerange(3, os.sysconf("SC_OPEN_MAX"))
    os.setpgid(0, 0)
    for sig in (signal.SIGTERM, signal.SIGCHLD):
        signal.signal(sig, signal.SIG_DFL)
    child_preexec(parent, on_parent_death, sigint=signal.default_int_handler)()


def live_out(body: Callable[[], int]) -> NoReturn:
    """In a child forked to go on in Python: run ``body`` (its setting up too), then end
    the child with its status, never returning into the parent's code. ``SystemExit``
    ends it as ``sys.exit`` would; a Ctrl-C held back since the fork with 130 and the
    line ``snarpy run`` says for one; anything else with 1 and its traceback told."""
    status = 1
    try:
        status = body()
    except SystemExit as stop:
        status = exit_status(stop)
    except KeyboardInterrupt:  # stopped before it began
        print("snarpy: interrupted", file=sys.stderr)
        status = 130
    except BaseException:  # noqa: BLE001 - whatever it was, it is told
        import traceback

        traceback.print_exc()
    finally:
        try:
            exit_now(status, forked=True)
        finally:
            os._exit(status)  # whatever came meanwhile (a Ctrl-C), never return


def name_process(argv: Sequence[str]) -> None:
    """Show a forked process in ps (and /proc/PID/cmdline) as ``argv``, the command it
    would have been started with, where setproctitle is installed (``snarpy[sweep]``);
    else it goes on showing its parent's."""
    try:
        from setproctitle import setproctitle
    except ImportError:
        return
    setproctitle(" ".join(argv))


class EarlyLower:
    """Process B, started before its run is known. It loads, then reads its command line
    (a JSON list: ``python -m snarpy.sim``'s arguments) from its stdin, which stays its
    gate afterwards. ``label``: words its own command line ends with, that say whose it
    is (``snarpy run ... --out DIR``). ``send`` gives it the line; ``close`` calls off one
    never sent it (killed: it has opened nothing and written nothing). Should this
    process end first, B reads the end of its stdin and exits, having done nothing."""

    def __init__(self, label: Sequence[str] = ()) -> None:
        self.sent = False
        self.proc: subprocess.Popen | Forked | None = None
        ahead = early.take(label)  # spawned in our first milliseconds (snarpy.early)
        if ahead is not None:
            pid, stdin, stderr, command = ahead
            self.stderr: BinaryIO = os.fdopen(stderr, "w+b")
            self.proc = Forked(pid, os.fdopen(stdin, "wb"), command)
            return
        import tempfile  # the launcher's side only: B need not load it

        self.stderr = tempfile.TemporaryFile()
        # the label (the command it is for) only tells ps, and the tests, whose it is
        command = early.command(label)
        try:
            with held():  # a Ctrl-C comes once self.proc is known, for close() to stop
                if warm_lower is not None and threading.active_count() == 1:
                    self.proc = _fork(warm_lower, command, self.stderr.fileno())
                else:
                    self.proc = subprocess.Popen(
                        command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                        stderr=self.stderr,
                        process_group=0,  # Ctrl-C is the launcher's to pass on
                        preexec_fn=child_preexec(os.getpid()),
                    )
        except BaseException:  # that Ctrl-C (or a failed start): nothing is left of it
            self.close()
            raise

    @classmethod
    def taking(cls, proc: Any, stderr: BinaryIO) -> EarlyLower:
        """One started elsewhere (forked by a warm process: ``snarpy.launcher.warm``):
        ``proc`` has what of ``Popen`` the launcher uses, ``stderr`` is its stderr."""
        self = cls.__new__(cls)
        self.sent, self.proc, self.stderr = False, proc, stderr
        return self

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
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait()
            with contextlib.suppress(OSError):  # what it never read: nothing to lose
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


def ended_how(status: int) -> str:
    """How a process with this exit status ended, in words: "exit status 1", "killed by
    SIGKILL" (a negative status, as ``subprocess`` gives a signal's), "killed by signal
    40" (a real-time signal, which has no name)."""
    if status >= 0:
        return f"exit status {status}"
    try:
        return f"killed by {signal.Signals(-status).name}"
    except ValueError:
        return f"killed by signal {-status}"


def exit_status(stop: SystemExit) -> int:
    """The status ``sys.exit(code)`` would end with: 0 for None, a number as it is, else
    1, its message told on stderr (as the interpreter does)."""
    if stop.code is None:
        return 0
    if isinstance(stop.code, int):
        return stop.code
    print(stop.code, file=sys.stderr)
    return 1


def exit_now(status: int, forked: bool = False) -> None:
    """End this process with ``status`` once its work is done, without the interpreter's
    teardown (freeing every module and object one by one: 20-30 ms of every run's end,
    for memory the system takes back at once anyway): the ``atexit`` functions run and
    buffered output is flushed first. A thread other than a daemon still going is
    waited for as a normal exit would (``sys.exit``, which then does the teardown too),
    or, in a child forked to run Python code (``forked``: it must never return into its
    parent's code), as the interpreter's shutdown does (``threading._shutdown``)."""
    others = [t for t in threading.enumerate()
              if t is not threading.main_thread() and not t.daemon and t.is_alive()]
    if others and not forked:
        sys.exit(status)
    signal.pthread_sigmask(signal.SIG_BLOCK, STOPPING)  # nothing may cut the end short now
    if others:
        threading._shutdown()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # closed, or its reader went away
            pass
    os._exit(status)
