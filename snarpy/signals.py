"""Ctrl-C and SIGTERM while a run is on: each ends the run cleanly, and none is lost.

A base module: ``snarpy run`` takes both before it loads anything (``snarpy.cli``), and
the launcher while the run is on (``snarpy.launcher``).
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

STOPPING = (signal.SIGINT, signal.SIGTERM)  # the signals that end a run


class Interrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) or SIGTERM reached the launcher; ``ended`` says which."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.ended = "terminated" if signum == signal.SIGTERM else "interrupted"


class Signals:
    """While a run is on, SIGINT and SIGTERM raise ``Interrupted``, and are remembered:
    if the raise is lost (it can be, inside a finalizer or a weakref callback, such as
    an import lock's), ``check()`` raises it again at the next step, so a Ctrl-C is never
    lost, and Python's report of the lost one ("Exception ignored in ...", a traceback
    on stderr) is not printed. A context manager; restores the handlers and the hook."""

    def __init__(self) -> None:
        self.received: int | None = None
        self.quiet = False  # while finishing: remember, do not raise
        self._saved: dict[int, Any] = {}
        self._hook = sys.unraisablehook

    def _handle(self, signum: int, frame: object) -> None:
        first = self.received is None
        self.received = self.received or signum
        if first and not self.quiet:
            raise Interrupted(signum)

    def check(self) -> None:
        """Raise ``Interrupted`` if a signal came (and its raise may have been lost)."""
        if self.received is not None and not self.quiet:
            raise Interrupted(self.received)

    def _unraisable(self, unraisable: Any) -> None:
        # a stop raised where Python cannot pass it on is remembered (check raises it)
        if not isinstance(unraisable.exc_value, Interrupted):
            self._hook(unraisable)

    def __enter__(self) -> Signals:
        self._hook, sys.unraisablehook = sys.unraisablehook, self._unraisable
        for signum in STOPPING:
            self._saved[signum] = signal.signal(signum, self._handle)
        # inside another (``snarpy run``'s, around the launcher's): a signal the outer one
        # took, whose raise was lost, is this one's to raise at the next check
        outer = getattr(self._saved[signal.SIGINT], "__self__", None)
        if isinstance(outer, Signals):
            self.received = self.received or outer.received
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._saved.items():
            signal.signal(signum, handler)
        sys.unraisablehook = self._hook


def stop_within(error: BaseException) -> KeyboardInterrupt | None:
    """The Ctrl-C or SIGTERM that ``error`` is, or that caused it: Python 3.11 wraps what a
    class body's ``__set_name__`` raises in a RuntimeError, so a signal's raise in the
    middle of an import can come out as one. None when no stop is in it."""
    seen: BaseException | None = error
    while seen is not None:
        if isinstance(seen, KeyboardInterrupt):
            return seen
        seen = seen.__cause__
    return None


def stopped(stop: KeyboardInterrupt) -> tuple[str, int]:
    """The one line ``snarpy`` says for a Ctrl-C or SIGTERM that stopped it before a run
    began, and its exit status (130 or 143, as a shell reports them)."""
    if getattr(stop, "ended", None) == "terminated":
        return "snarpy: stopped by SIGTERM", 143
    return "snarpy: interrupted", 130


@contextmanager
def held() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM back while a child is started: one that comes meanwhile is
    raised as the block ends, once the child is known (so it can be stopped), never between
    the fork and the assignment. The child unblocks them itself
    (``snarpy.children.child_preexec``)."""
    before = signal.pthread_sigmask(signal.SIG_BLOCK, STOPPING)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)
