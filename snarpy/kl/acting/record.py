"""What a performance did: acts counted by name, a bounded log, and why it ended.

A run of ``ActPlan(avoid, snsequence(avoidstep, avoid))`` may perform millions of acts,
so the record keeps counts (one integer per act name) and only the last ``log_size``
acts in order; its memory does not grow with the length of the run.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import NamedTuple

from snarpy.kl.terms import Atom, Term, number_name, text

#: Why a performance ended.
DONE, MAX_ACTS, DEADLINE, STOPPED, ERROR = "done", "max_acts", "deadline", "stop", "error"
INTERRUPTED = "interrupted"  # Ctrl-C (KeyboardInterrupt) while performing


@dataclass(frozen=True)
class ActRecord:
    """One act performed: its place in the run (1 = first), name and arguments."""

    order: int
    name: str
    args: tuple
    kind: str  # "primitive", "control", "mental" or "plan" (an act done by its ActPlan)

    def __str__(self) -> str:
        if not self.args:
            return f"{self.order}: {self.name}"
        return f"{self.order}: {self.name}({', '.join(map(str, self.args))})"


class ActEvent(NamedTuple):
    """What an observer of the acting system is told (``Acting.add_observer``).

    ``what`` is ``act`` (an act was performed: ``name`` is the act's name, ``term`` the
    act, ``kind`` one of ``primitive``, ``control``, ``mental``, ``plan``) or ``believe``
    / ``disbelieve`` (while performing, ``term`` became a hypothesis or stopped being
    one; ``kind`` is ``mental``). ``time`` is ``time.monotonic()`` seconds. (A tuple: an
    observed avoid step makes 17 of them, and a frozen dataclass costs four times as
    much to make.)"""

    what: str
    name: str
    term: Term
    kind: str
    time: float

    @property
    def primitive(self) -> bool:
        """True for a PMLa primitive act."""
        return self.kind == "primitive"


@dataclass
class Performance:
    """The record of one ``perform``.

    ``acts`` counts every act done (primitive, control, mental, and named acts done by a
    plan); ``counts`` splits it by act name, ``primitives`` counts only PMLa acts.
    ``log`` holds the last ``log_size`` acts as ``ActRecord``s. ``stopped`` says why the
    performance ended: ``done``, ``max_acts``, ``deadline``, ``stop``, ``error`` or
    ``interrupted``;
    ``seconds`` is its wall-clock length.
    """

    act: str
    log_size: int = 1000
    acts: int = 0
    counts: dict[str, int] = field(default_factory=dict)
    primitives: dict[str, int] = field(default_factory=dict)
    stopped: str = DONE
    seconds: float = 0.0
    _log: deque = field(default_factory=deque, repr=False)

    def __post_init__(self) -> None:
        self._log = deque(maxlen=max(0, self.log_size))

    def note(self, name: str, term: Term, kind: str, primitive: bool) -> None:
        """Count one act (called by the executor for every act it does)."""
        self.acts += 1
        counts = self.counts
        counts[name] = counts.get(name, 0) + 1
        if primitive:
            p = self.primitives
            p[name] = p.get(name, 0) + 1
        if self._log.maxlen:
            self._log.append((self.acts, name, term, kind))

    @property
    def log(self) -> list[ActRecord]:
        """The last ``log_size`` acts, oldest first."""
        return [ActRecord(n, name, act_args(term), kind) for n, name, term, kind in self._log]

    def names(self) -> list[str]:
        """The names of the logged acts, oldest first (handy in tests)."""
        return [name for _, name, _, _ in self._log]

    def summary(self) -> dict:
        """A JSON-ready summary: act counts by name, primitive counts, why it stopped."""
        return {
            "act": self.act,
            "acts": self.acts,
            "counts": dict(sorted(self.counts.items())),
            "primitives": dict(sorted(self.primitives.items())),
            "stopped": self.stopped,
            "seconds": round(self.seconds, 6),
        }


def act_args(term: Term) -> tuple:
    """An act's arguments as SNePSLOG text (``say("Hi", Stu)`` -> ``('Hi', 'Stu')``)."""
    args = getattr(term, "args", None)
    if args is None or type(args) is not tuple:
        return ()
    return tuple(text(a) if isinstance(a, Term) and type(a) is not Atom else python_value(a)
                 for a in args)


def python_value(a):
    """A term as a PMLa act receives it: an atom as ``str`` (a number as ``int`` or
    ``float``), a set as a ``frozenset`` of such values, any other term as itself."""
    if type(a) is frozenset:
        return frozenset(python_value(x) for x in a)
    if type(a) is not Atom:
        return a
    return _number(a.name)


def _number(name: str):
    # The KL reads numbers to their canonical text (007 -> 7), so only that is a number;
    # a string such as "007" stays a string.
    if not name.lstrip("-")[:1].isdigit():
        return name
    try:
        if number_name(name) != name:
            return name
    except ValueError:
        return name
    return float(name) if "." in name or "e" in name.lower() else int(name)
