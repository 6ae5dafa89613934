"""A run's two sides on CPUs of their own.

The two brains of a run take turns: the lower brain moves the world while the higher one
waits for its answers, then the higher one decides while the lower one waits, and each
hand-over wakes the two mqI helpers on its way. Left alone, the scheduler wakes a
process on the CPU it last ran on or its waker's; with two CPUs that is often the one
the other brain is busy on, while the other CPU idles, and the hand-over waits for that
brain to give way (``perf sched`` on 2 vCPUs: the lower brain's helper woken 0.3 ms
before it ran, twice an avoid step). So ``snarpy run`` keeps the higher brain (and its
helper, which inherits its CPUs) on one half of the CPUs it may use and the lower brain
(and its helper) on the other, for the run's length. A placed lower brain, its CPUs its
own, polls its bridge for a while before it sleeps when it waits for the higher brain in
lockstep (``snarpy.pml.directives.POLL_S``): its CPU then never goes to sleep between an
avoid step's hand-overs, which on a virtual machine costs a slow wake-up and a cold
cache each time.

A sweep runs several runs at once, whose halves would pile onto the same CPUs: its runs
leave the scheduler all of them, and so does any run with ``SNARPY_PIN=0``. Runs started
by hand side by side would pile up the same way, so only one placed run at a time holds
the user's placement lock (``LOCK``, in the temporary directory; the kernel lets go of it
when that run's launcher ends, however it ends): a run that finds it held leaves its
CPUs to the scheduler. Where the system cannot set CPUs (not Linux, a container that
forbids it) a run goes as it would.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import tempfile
from collections.abc import Callable

OFF = "SNARPY_PIN"  # "0": leave the CPUs to the scheduler
LOCK = "snarpy-{uid}.placed"  # held by the run placed now, in tempfile.gettempdir()


def halves() -> tuple[set[int], set[int]] | None:
    """The CPUs this thread may use, split in two, (higher brain's, lower brain's): the
    lower brain, the busier, gets the larger half. None where there is nothing to split
    (fewer than two CPUs, ``SNARPY_PIN=0``, a system that cannot say)."""
    if os.environ.get(OFF) == "0" or not hasattr(os, "sched_getaffinity"):
        return None
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) < 2:
        return None
    half = len(cpus) // 2
    return set(cpus[:half]), set(cpus[half:])


def _place(pid: int, cpus: set[int]) -> None:
    """Put every thread of process ``pid`` on ``cpus``; a thread gone meanwhile, or a
    system that refuses, is let be."""
    try:
        threads = [int(tid) for tid in os.listdir(f"/proc/{pid}/task")]
    except OSError:
        threads = [pid]
    for tid in threads:
        with contextlib.suppress(OSError):
            os.sched_setaffinity(tid, cpus)


def _claim() -> int | None:
    """The placement lock, taken (its descriptor: closing it lets go), -1 where there
    is no lock to take (a temporary directory this user cannot write), or None while
    another run holds it."""
    path = os.path.join(tempfile.gettempdir(), LOCK.format(uid=os.getuid()))
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
    except OSError:
        return -1
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    return fd


def unplaced() -> None:
    """What ``place_sides`` gives back for a run it did not place: nothing."""


def place_sides(lower_pid: int) -> Callable[[], None]:
    """Put the lower brain's process (``lower_pid``, before it starts its helper) on one
    half of the CPUs and this thread (the higher brain's: what it starts from now on
    inherits the other half) on the other, unless another run is placed already; what
    gives this thread its CPUs back (and the lock): ``unplaced`` if it placed nothing."""
    split = halves()
    claim = None if split is None else _claim()
    if claim is None:
        return unplaced
    mine = os.sched_getaffinity(0)
    higher, lower = split
    _place(lower_pid, lower)
    with contextlib.suppress(OSError):
        os.sched_setaffinity(0, higher)

    def give_back() -> None:
        nonlocal claim
        with contextlib.suppress(OSError):
            os.sched_setaffinity(0, mine)
        if claim >= 0:  # once only: the descriptor may be another's after
            os.close(claim)
            claim = -1

    return give_back
