"""Episodic memory: the agent remembers what it perceived and did, as beliefs with times.

With ``snarpy run AGENT --remember [N]`` the higher brain's PMLb records, into the agent's
own KL, as hypotheses:

- ``saw(GROUP, DISTANCE, TIME)``: at robot second TIME a range query on the sensor group
  GROUP (``front``, ``left-front``, ...) read DISTANCE, in robot units to 0.01;
- ``did(ACT, TIME)``: at robot second TIME the agent began the primitive act ACT
  (``hardturn``; an act with arguments as ``f(a, b)``).

TIME is robot seconds since the run began (PMLb's sleeps, so simulated time in lockstep),
a number, so ``did(hardturn, ?t)?`` answers when it turned, and rules may compare times and
distances with ``less``/``greater`` (``snarpy.pml.numbers``). Answers come in no
particular order: "when did it last ..." is the largest TIME among them.

The bound: the last N *moments* (distinct times) are kept (default 1000: 250 robot
seconds of the avoid agent, which has a moment every 0.25 s). With ``--summarise`` what
leaves the window is first folded into a summary of everything before it, two beliefs
per act or sensor group, replaced as they change: ``times(ACT, COUNT)`` (ACT was begun
COUNT times before the window) and ``nearest(GROUP, DISTANCE, TIME)`` (the nearest
reading before the window, and when). A moment that falls out of the window is
*forgotten*: ``forget(kl, P)`` retracts P, and whatever rested on it stops
being believed, and then both are removed from the KL's memory as well (its intern
table, belief index and caches), so a long run's KL and its belief file stay the size of
the window: the paper's "forget ... more than merely disbelief".

At the end the launcher writes ``beliefs.snepslog``: every hypothesis the agent holds
(facts, rules, plans and the remembered episodes), one wff a line, loadable as it is
(``snarpy ask DIR/beliefs.snepslog "did(hardturn, ?t)?"``, ``snarpy kl DIR/beliefs.snepslog``).
Remembering is off by default: it is not part of the paper's agents, it costs time every
step, and without it a run's behaviour and speed stay as they were.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from snarpy.kl import KL, Atom, Mol, Term, text
from snarpy.kl.terms import number_name
from snarpy.pml.pmlb import PMLb

if TYPE_CHECKING:  # PMLa reaches the bridge only through PMLb
    from snarpy import robotipc

DEFAULT_MOMENTS = 1000


def forget(kl: KL, p: str | Term) -> list[Term]:
    """Retract the hypotheses matching ``p`` (``?x`` matches anything) and remove them, and
    what rested only on them, from belief *and* from the KL's memory; returns what was
    forgotten. A proposition still believed on other grounds is kept."""
    pattern = p if isinstance(p, Term) else kl.parse(p)
    hyps = kl.lookup(pattern)
    lost = [h for h in hyps if h.hyp] + [t for h in hyps for t in kl.retract(h) if t is not h]
    gone = [t for t in dict.fromkeys(lost) if not t.believed and not t.hyp]
    for t in gone:
        drop(kl, t)
    if gone:
        kl._parsed.clear()  # a remembered text must not bring a forgotten term back
    return gone


def drop(kl: KL, t: Term) -> None:
    """Remove a proposition nobody believes, and its negation, from the KL's tables (not
    its parts)."""
    beliefs = kl.beliefs
    for table in (beliefs._touched, beliefs._wide, beliefs.dependents):
        table.pop(t, None)
    for d in beliefs.dependents.values():
        d.pop(t, None)
    if t.wff:  # its wffN name stays used, naming nothing now
        kl.terms.numbered[t.wff - 1] = None
    neg = t._neg
    if neg is not None and not neg.believed and not neg.hyp:
        drop(kl, neg)
        kl.terms._table.pop(("andor", 0, 0, frozenset((t,))), None)
        t._neg = None
    if type(t) is Mol:
        kl.terms._table.pop(("m", t.functor, t.args), None)


def install(kl: KL) -> None:
    """Give ``kl`` the mental act ``forget(P)`` (``forget`` above, for P's matches)."""

    def forget_act(kl_: KL, p: object) -> None:
        forget(kl_, p if isinstance(p, Term) else str(p))

    kl.acting.define("forget", forget_act)


class Memory:
    """The episodic memory of one KL, keeping the last ``moments`` moments."""

    def __init__(self, kl: KL, moments: int = DEFAULT_MOMENTS, summarise: bool = False) -> None:
        if moments < 1:
            raise ValueError(f"--remember keeps at least 1 moment, not {moments}")
        self.kl, self.moments = kl, moments
        self.summary = Summary(kl) if summarise else None
        self.now = 0.0  # robot seconds
        self.window: deque[tuple[float, list[Term]]] = deque()
        self.forgotten = 0  # beliefs forgotten to keep the bound
        t = kl.terms
        self._saw, self._did = t.atom("saw"), t.atom("did")

    @classmethod
    def watching(cls, kl: KL, moments: int = DEFAULT_MOMENTS,
                 summarise: bool = False) -> Memory:
        """A memory of ``kl`` that already remembers its primitive acts (``watch_acts``)."""
        memory = cls(kl, moments, summarise)
        memory.watch_acts()
        return memory

    def pmlb(self, bridge: robotipc.Bridge, lockstep: bool = False) -> RememberingPMLb:
        """A PMLb on ``bridge`` whose readings and sleeps this memory records."""
        return RememberingPMLb(bridge, self, lockstep=lockstep)

    def write(self, path: str | Path) -> dict[str, int]:
        """Write the KL's belief state to ``path``; returns figures for the summary."""
        header = (f"The belief state of an agent at robot second {round(self.now, 3)}, "
                  f"remembering its last {self.moments} moments\n(saw(GROUP, DISTANCE, "
                  "TIME), did(ACT, TIME)); see snarpy/pml/memory.py.")
        written = write_beliefs(self.kl, path, header)
        return {"moments": len(self.window), "bound": self.moments,
                "forgotten": self.forgotten, "beliefs_written": written}

    def saw(self, group: str, distance: float) -> None:
        """Remember that ``group`` read ``distance`` (robot units) now."""
        t = self.kl.terms
        self._remember(t.mol(self._saw, (t.atom(group), _number(t, round(float(distance), 2)),
                                         self._time())))

    def did(self, act: Term) -> None:
        """Remember that the act ``act`` began now."""
        self._remember(self.kl.terms.mol(self._did, (act, self._time())))

    def advance(self, seconds: float) -> None:
        """Robot time has moved on ``seconds``."""
        self.now += seconds

    def _time(self) -> Atom:
        return _number(self.kl.terms, round(float(self.now), 3))

    def _remember(self, belief: Term) -> None:
        if not self.window or self.window[-1][0] != self.now:
            self.window.append((self.now, []))
            while len(self.window) > self.moments:
                for old in self.window.popleft()[1]:
                    if self.summary is not None:
                        self.summary.fold(old)
                    self.forgotten += len(forget(self.kl, old))
        self.kl.assert_hypothesis(belief)
        self.window[-1][1].append(belief)

    def watch_acts(self) -> None:
        """Remember every PMLa primitive act the KL performs from now on."""
        acting = self.kl.acting
        for name, fn in list(acting.primitives.items()):
            acting.define(name, self._remembering(name, fn))

    def _remembering(self, name: str, fn: Callable) -> Callable:
        terms = self.kl.terms

        def act(kl: KL, *args: object) -> object:
            parts = [_value_term(terms, a) for a in args]
            self.did(terms.mol(name, parts) if parts else terms.atom(name))
            return fn(kl, *args)

        return act


class Summary:
    """What the window forgot, kept as ``times(ACT, COUNT)`` and ``nearest(GROUP,
    DISTANCE, TIME)`` beliefs, one of each per act and per group."""

    def __init__(self, kl: KL) -> None:
        self.kl = kl
        self.facts: dict[Term, Term] = {}  # act or group -> its summary belief now
        self.counts: dict[Term, int] = {}
        self.nearest: dict[Term, float] = {}

    def fold(self, belief: Term) -> None:
        """Add a remembered ``saw``/``did`` belief, about to be forgotten, to the summary."""
        terms = self.kl.terms
        name = belief.functor.name
        if name == "did":
            act = belief.args[0]
            self.counts[act] = n = self.counts.get(act, 0) + 1
            self._replace(act, terms.mol("times", (act, _number(terms, n))))
        elif name == "saw":
            group, distance, when = belief.args
            d = float(distance.name)
            if d < self.nearest.get(group, float("inf")):
                self.nearest[group] = d
                self._replace(group, terms.mol("nearest", (group, distance, when)))

    def _replace(self, key: Term, fact: Term) -> None:
        old = self.facts.get(key)
        if old is not None:
            forget(self.kl, old)
        self.kl.assert_hypothesis(fact)
        self.facts[key] = fact


def _number(terms, x: float) -> Atom:
    return terms.atom(number_name(repr(x)))


def _value_term(terms, value: object) -> Term:
    if isinstance(value, Term):
        return value
    if isinstance(value, bool | int | float):
        return terms.atom(number_name(repr(value)))
    return terms.atom(str(value))


class RememberingPMLb(PMLb):
    """A PMLb whose range readings and sleeps go into a ``Memory`` as well."""

    def __init__(self, bridge: robotipc.Bridge, memory: Memory, **kwargs: Any) -> None:
        super().__init__(bridge, **kwargs)
        self.memory = memory

    def ask_distance(self, direction: str) -> float:
        distance = super().ask_distance(direction)
        self.memory.saw(direction, distance)
        return distance

    def ask_distances(self, *directions: str) -> list[float]:
        distances = super().ask_distances(*directions)
        for direction, distance in zip(directions, distances, strict=True):
            self.memory.saw(direction, distance)
        return distances

    def sleep(self, seconds: float, after: list[str] | None = None) -> None:
        super().sleep(seconds, after)
        self.memory.advance(float(seconds))


def belief_lines(kl: KL) -> Iterable[str]:
    """Every hypothesis of ``kl`` as a SNePSLOG assertion, in the order asserted."""
    for h in kl.beliefs.hyps:
        yield text(h) + "."


def write_beliefs(kl: KL, path: str | Path, header: str = "") -> int:
    """Write ``kl``'s belief state (its hypotheses) to ``path``; returns how many."""
    lines = list(belief_lines(kl))
    comment = [f"; {line}" for line in header.splitlines()]
    Path(path).write_text("\n".join([*comment, *lines]) + "\n", encoding="utf-8")
    return len(lines)
