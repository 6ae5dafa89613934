"""Beliefs: hypotheses, supports (origin sets), the belief index, contradictions.

SNeBR's model (SNePS 2.8 manual, ch. SNeBR), in one context:

- A proposition is *believed* when it is a hypothesis (asserted by the user or by the
  ``believe`` act) or has at least one *support*: an origin set of hypotheses it was
  derived from, all still hypotheses. Origin sets hold only hypotheses, so retracting a
  hypothesis H drops every support that mentions H at once, and whatever is left with
  no support stops being believed ("retracting a hypothesis retracts what was derived
  only from it"). A proposition keeps at most ``MAX_SUPPORTS`` origin sets.
- Open world: P may be believed, ~P believed, neither, or both. When P and ~P are both
  believed, a ``Contradiction`` is recorded naming the culprits, the union of one origin
  set of each side (hypotheses one of which must go to restore consistency). Nothing is
  retracted automatically, and no inference rule here derives arbitrary propositions from
  a contradiction (the logic is paraconsistent, as SNePS's is).
- Believed propositions are indexed by predicate, arity and each argument, so retrieving
  ``p(a, ?x)`` costs the size of the smallest matching bucket, not the size of the KB.

State lives on the interned terms (``hyp``, ``origins``, ``believed``), so asserting and
retracting a ground atom is a few dictionary operations and memory stays flat.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

from snarpy.kl.terms import Atom, Mol, Term, Terms, Var, is_negation, negated, text

MAX_SUPPORTS = 8
#: Origin sets up to this size are indexed by each of their hypotheses; larger ones (a
#: long derivation chain) go on one list that retraction scans, so that deriving the
#: k-th step of a chain costs O(1) dictionary work rather than O(k).
INDEXED_ORIGIN = 16
EMPTY: frozenset = frozenset()


@dataclass(frozen=True)
class Contradiction:
    """P and ~P both believed; ``culprits`` are hypotheses that support them."""

    positive: Term
    negative: Term
    culprits: frozenset

    def __str__(self) -> str:
        names = ", ".join(sorted(text(h) for h in self.culprits))
        return (
            f"contradiction: {text(self.positive)} and {text(self.negative)} are both "
            f"believed; culprits: {{{names}}}"
        )


def index_keys(t: Term) -> tuple:
    """The belief-index buckets ``t`` goes in (see ``Beliefs.candidates``)."""
    tag = "p"
    if is_negation(t) and type(negated(t)) in (Mol, Atom):
        tag, t = "n", negated(t)
    if type(t) is Atom:
        return ((tag, t, -1),)
    if type(t) is Mol and type(t.functor) is Atom:
        f, n = t.functor, len(t.args)
        keys = [(tag, f, n)]
        for i, a in enumerate(t.args):
            if type(a) is frozenset:
                keys.extend((tag, f, n, i, x) for x in a)
            else:
                keys.append((tag, f, n, i, a))
        return tuple(keys)
    return (("c", type(t).__name__),)


def support_of(t: Term) -> frozenset:
    """One origin set of a believed ``t``: ``{t}`` for a hypothesis, else its first."""
    if t.hyp:
        return frozenset((t,))
    return t.origins[0] if t.origins else EMPTY


class Beliefs:
    """The belief space of one KL.

    ``on_gain(t)`` is called after ``t`` becomes believed, ``on_lose(t)`` after it stops.
    """

    def __init__(self, terms: Terms,
                 on_gain: Callable[[Term], None] | None = None,
                 on_lose: Callable[[Term], None] | None = None):
        self.terms = terms
        self.on_gain = on_gain
        self.on_lose = on_lose
        self.clear()

    def clear(self) -> None:
        """Forget every belief (terms stay interned)."""
        for t in getattr(self, "believed", {}):
            t.hyp, t.origins, t.believed = False, None, False
        for t in getattr(self, "_touched", ()):
            t.hyp, t.origins, t.believed = False, None, False
        self.index: dict[tuple, dict[Term, None]] = {}
        self.believed: dict[Term, None] = {}
        self.hyps: dict[Term, None] = {}
        self.dependents: dict[Term, dict[Term, None]] = {}
        if hasattr(self, "contradictions"):
            self.contradictions.clear()  # in place: callers hold on to this list
        else:
            self.contradictions: list[Contradiction] = []
        self._touched: dict[Term, None] = {}
        self._wide: dict[Term, None] = {}  # beliefs with an origin set too big to index

    # -- queries ------------------------------------------------------------------
    @property
    def touched(self) -> dict[Term, None]:
        """Every proposition ever derived (believed now or not), oldest first."""
        return self._touched

    def candidates(self, pattern: Term) -> Iterable[Term]:
        """Believed propositions that might match ``pattern`` (a superset of them)."""
        tag, p = "p", pattern
        if is_negation(p) and type(negated(p)) in (Mol, Atom):
            tag, p = "n", negated(p)
        c = type(p)
        if c is Atom:
            return self.index.get((tag, p, -1), ())
        if c is Mol and type(p.functor) is Atom:
            f, n = p.functor, len(p.args)
            best = self.index.get((tag, f, n))
            if not best:
                return ()
            for i, a in enumerate(p.args):
                if type(a) is frozenset:
                    probe = next((x for x in a if not _open(x)), None)
                    if probe is None:
                        continue
                elif _open(a):
                    continue
                else:
                    probe = a
                bucket = self.index.get((tag, f, n, i, probe))
                if not bucket:
                    return ()
                if len(bucket) < len(best):
                    best = bucket
            return best
        if c is Var or (c is Mol and type(p.functor) is Var):
            return self.believed
        return self.index.get(("c", c.__name__), ())

    def age(self, h: Term) -> int:
        """The place of the hypothesis ``h`` in assertion order (0 = oldest; -1 if ``h``
        is not a hypothesis). Linear in the number of hypotheses: for belief revision,
        which is rare."""
        for i, t in enumerate(self.hyps):
            if t is h:
                return i
        return -1

    # -- changes ------------------------------------------------------------------
    def assert_hyp(self, t: Term) -> bool:
        """Make ``t`` a hypothesis; True if it was not believed before."""
        if t.hyp:
            return False
        t.hyp = True
        self.hyps[t] = None
        if t.believed:
            return False
        self._gain(t)
        return True

    def add_derived(self, t: Term, origin: frozenset) -> bool:
        """Record that ``t`` follows from the hypotheses ``origin``; True if newly believed."""
        if t in origin:
            return False  # circular: t supports itself
        os = t.origins
        if os is None:
            t.origins = [origin]
        else:
            for o in os:
                if o <= origin:
                    return False
            if len(os) >= MAX_SUPPORTS:
                return False
            os.append(origin)
        self._touched[t] = None
        if len(origin) > INDEXED_ORIGIN:
            self._wide[t] = None
        else:
            deps = self.dependents
            for h in origin:
                d = deps.get(h)
                if d is None:
                    deps[h] = {t: None}
                else:
                    d[t] = None
        if t.believed:
            return False
        self._gain(t)
        return True

    def retract(self, h: Term) -> list[Term]:
        """Remove the hypothesis ``h``; returns what stopped being believed."""
        if not h.hyp:
            return []
        h.hyp = False
        del self.hyps[h]
        lost = []
        if h.believed and not h.origins:
            self._lose(h)
            lost.append(h)
        suspects = list(self.dependents.pop(h, ()))
        if self._wide:
            for d in list(self._wide):
                os = d.origins
                if not os or all(len(o) <= INDEXED_ORIGIN for o in os):
                    del self._wide[d]
                elif any(h in o for o in os):
                    suspects.append(d)
        for d in suspects:
            os = d.origins
            if os:
                kept = [o for o in os if h not in o]
                d.origins = kept or None
            if d.believed and not d.hyp and not d.origins:
                self._lose(d)
                lost.append(d)
        return lost

    def _gain(self, t: Term) -> None:
        t.believed = True
        self.believed[t] = None
        keys = t._keys
        if keys is None:
            keys = t._keys = index_keys(t)
        index = self.index
        for k in keys:
            b = index.get(k)
            if b is None:
                index[k] = {t: None}
            else:
                b[t] = None
        comp = negated(t) if is_negation(t) else t._neg
        if comp is not None and comp.believed:
            pos, neg = (comp, t) if is_negation(t) else (t, comp)
            self.contradictions.append(
                Contradiction(pos, neg, support_of(pos) | support_of(neg))
            )
        if self.on_gain is not None:
            self.on_gain(t)

    def _lose(self, t: Term) -> None:
        t.believed = False
        del self.believed[t]
        index = self.index
        for k in t._keys:
            b = index.get(k)
            if b is not None:
                b.pop(t, None)
        if self.on_lose is not None:
            self.on_lose(t)


def _open(t: Term) -> bool:
    """True if ``t`` has variables inference may bind."""
    return any(v.logical for v in t.vars)
