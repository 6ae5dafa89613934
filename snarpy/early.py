"""Process B started in the launcher's first milliseconds, before the rest of it loads.

``snarpy run`` starts process B first (``snarpy.children.EarlyLower``): B's loading
(numpy, pybullet, the SAL) is the longer one, and runs meanwhile on the other core. Even
that first moment came after the command line's own imports (argparse, subprocess, ctypes,
tempfile: 30-45 ms here). ``start`` spawns B before any of them, with what Python has
loaded anyway (``os``), when the words of the command line say it is a run that starts a
lower brain here; ``EarlyLower`` then takes it (``take``) instead of starting one, and
``call_off`` ends one nobody took (a run that failed its checks, ``--help``).

B is spawned as ``EarlyLower`` would start it: its stdin a pipe that brings its command
line, its stdout nothing, its stderr a memory file the launcher reads should it fail, no
other descriptor of the launcher's (as Popen's ``close_fds``), a process group of its
own, SIGINT (and SIGPIPE, SIGXFSZ) at their defaults and no signal blocked. What
``EarlyLower`` does in the child before B runs (the kernel's SIGTERM should the launcher
die) B does itself, first thing, told its launcher by ``SNARPY_LAUNCHER``
(``snarpy.children.watch_launcher``).
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Sequence

from snarpy.signals import held

LAUNCHER_ENV = "SNARPY_LAUNCHER"
ARGS_ON_STDIN = "--args-on-stdin"  # snarpy.children's: B reads its command line from stdin
# a run with these starts no lower brain here, or one of its own (the live view's pipe)
_NOT_HERE = ("--connect", "--view", "-h", "--help")

_ahead: tuple[int, int, int, list[str]] | None = None  # pid, stdin, stderr, command


def command(label: Sequence[str]) -> list[str]:
    """B's command line: ``label`` only tells ps (and the tests) whose it is."""
    return [sys.executable, "-m", "snarpy.sim", ARGS_ON_STDIN, *label]


def wanted(argv: Sequence[str]) -> bool:
    """Whether ``snarpy ARGV`` is a run that starts its lower brain here, by its words."""
    return (len(argv) > 1 and argv[0] == "run"
            and not any(a.split("=", 1)[0] in _NOT_HERE for a in argv))


def start(argv: Sequence[str]) -> None:
    """Spawn B now if ``snarpy ARGV`` will want one; where that fails, nothing is left
    of it and ``EarlyLower`` starts B the ordinary way."""
    global _ahead
    if _ahead is not None or not wanted(argv):
        return
    fds: list[int] = []
    try:
        read, write = os.pipe()
        fds += [read, write]
        stderr = os.memfd_create("snarpy-lower-stderr")
        fds.append(stderr)
        line = command(["snarpy", *argv])
        actions = [(os.POSIX_SPAWN_DUP2, read, 0),
                   (os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0),
                   (os.POSIX_SPAWN_DUP2, stderr, 2)]
        # as Popen's close_fds: none of what our own parent handed down reaches B
        actions += [(os.POSIX_SPAWN_CLOSE, fd) for fd in _inherited()]
        with held():  # a Ctrl-C meanwhile comes once B is known, for call_off to end it
            pid = os.posix_spawn(
                sys.executable, line, {**os.environ, LAUNCHER_ENV: str(os.getpid())},
                file_actions=actions,
                setpgroup=0, setsigmask=(),
                setsigdef=(signal.SIGINT, signal.SIGPIPE, signal.SIGXFSZ))
            _ahead = (pid, write, stderr, line)
    except (OSError, AttributeError, ValueError):  # no memfd, no posix_spawn: the usual way
        for fd in fds:
            os.close(fd)
        return
    os.close(read)


def _inherited() -> list[int]:
    """Our descriptors above 2 that a program we start would inherit."""
    found = []
    for name in os.listdir("/proc/self/fd"):
        fd = int(name)
        try:
            if fd > 2 and os.get_inheritable(fd):
                found.append(fd)
        except OSError:  # the listing's own descriptor, closed by now
            pass
    return found


def take(label: Sequence[str]) -> tuple[int, int, int, list[str]] | None:
    """The B spawned ahead, if it was for ``label``'s command line: (pid, the write end
    of its stdin, its stderr's file, its command), the caller's from now on. One for
    another command line is called off."""
    global _ahead
    ahead, _ahead = _ahead, None
    if ahead is not None and ahead[3] != command(label):
        _end(ahead)
        return None
    return ahead


def call_off() -> None:
    """End the B spawned ahead that nobody took (it has opened and written nothing)."""
    global _ahead
    ahead, _ahead = _ahead, None
    if ahead is not None:
        _end(ahead)


def _end(ahead: tuple[int, int, int, list[str]]) -> None:
    pid, write, stderr, _ = ahead
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:
        pass
    os.close(write)
    os.close(stderr)
