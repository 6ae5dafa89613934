"""Belief revision (SNeBR, SNePS 2.8 manual ch. 7): when P and ~P are both believed, drop
a culprit hypothesis, and with it whatever rested on it.

Off by default: a contradiction is reported and both sides stay believed, as SNePS's
paraconsistent logic allows, because an agent's KB (the paper's avoid loop) should not
lose beliefs behind its back. ``br-mode auto`` (or ``kl.revision.mode = "auto"``) turns it
on; ``br-mode manual`` asks which hypothesis to drop (the REPL asks at the terminal; from
Python ``kl.revision.choose(candidates, contradiction)`` decides; without a chooser the
automatic rule does). After each statement, for each contradiction it found:

1. the *culprit set* is one origin set of P joined with one of ~P (hypotheses all);
2. the candidates are its least entrenched members under ``set-order``: ``null-order``
   (all equal), ``explicit`` (``IsLessEntrenched(x, y)``: x is less entrenched; ``y`` may
   be a set), ``source`` (``HasSource(h, s)`` and ``IsBetterSource(s1, s2)``: h1 is
   less entrenched than h2 when a source of h2 is better than every source of h1), or
   ``fluent`` (a hypothesis whose predicate is in ``kl.revision.fluents``, e.g.
   ``{"Facing"}``, is less entrenched than one whose predicate is not; SNePS sets its
   ``*fluents*`` in Lisp). Hypotheses the order says nothing about are more entrenched
   than those it ranks;
3. one candidate is dropped; a tie (``br-tie-mode``) is broken by asking (``manual``)
   or (``auto``) by keeping the newest hypothesis, then dropping the one fewest
   derivations of P and ~P rest on, then the oldest;
4. ~culprit is believed, supported by the rest of the culprit set (which is inconsistent
   with the culprit), and the contradiction is checked again until it is gone.

Every culprit set of a contradiction is settled at once, and a chosen hypothesis whose
going is not needed stays. Manual mode first asks, as SNePS does, [a] automatic,
[c] continue, [r] revise by hand (choose from each whole set) or [d] discard the newest;
answers may be typed into the input, one a line (``reply`` statements). The proposition
the ``believe`` act is believing is never a culprit. ``set-mode-3`` turns revision on
(auto), as SNePS 2.8's does; ``set-order`` or ``br-tie-mode`` turn it on in SNePS's
default mode, manual.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import contextmanager
from typing import TYPE_CHECKING

from snarpy.errors import SnarpyError
from snarpy.kl.beliefs import Contradiction
from snarpy.kl.terms import Term, text

if TYPE_CHECKING:
    from snarpy.kl.kb import KL

MODES = ("off", "auto", "manual")
ORDERS = ("null-order", "explicit", "source", "fluent")
TIES = ("auto", "manual")
MAX_ROUNDS = 50  # revisions of one contradiction (each drops at least one hypothesis)


def _enough(chosen: list[Term], sets: list[list[Term]]) -> list[Term]:
    """``chosen`` (one per culprit set, in order) less those whose going is not needed:
    each set must still lose one of its members."""
    keep = list(dict.fromkeys(chosen))
    for h in list(keep):
        rest = [x for x in keep if x is not h]
        if all(any(x in m for x in rest) for m in sets):
            keep = rest
    return keep


class Revision:
    """The belief-revision settings and work of one KL (``kl.revision``)."""

    def __init__(self, kl: KL):
        self.kl = kl
        self.mode = "off"
        self.order = "null-order"
        self.tie = "auto"
        #: ``choose(candidates, contradiction) -> Term``: the manual choice, or None
        self.choose: Callable[[list[Term], Contradiction], Term] | None = None
        #: ``decide(contradiction) -> "a" | "c" | "r" | "d"``: manual mode's first answer
        self.decide: Callable[[Contradiction], str] | None = None
        self.answers: list = []  # reply statements still to be asked for (``expect``)
        #: predicates (functor names, any case) whose propositions are fluents
        self.fluents: set[str] = set()
        self._kept: list[Term] = []  # hypotheses the agent is believing right now
        self.dropped: list[Term] = []  # every culprit dropped so far, in order

    def set(self, what: str, value: str, allowed: tuple) -> None:
        """Set ``mode``, ``order`` or ``tie`` to ``value`` (one of ``allowed``)."""
        if value not in allowed:
            raise SnarpyError(f"{what} must be one of {', '.join(allowed)}, not {value!r}")
        setattr(self, what, value)
        if what != "mode" and self.mode == "off":
            self.mode = "manual"  # ordering culprits asks for revision: SNePS's default

    def revise(self, contradictions: list[Contradiction]) -> list[Term]:
        """Restore consistency for each of ``contradictions``; returns the culprits."""
        out: list[Term] = []
        for c in contradictions:
            for _ in range(MAX_ROUNDS):
                sets = self.culprit_sets(c)
                if not sets:
                    break  # consistent again, or theorems on both sides
                how = self._option(c) if self.mode == "manual" else "a"
                if how == "c":
                    break
                if how == "d":  # discard the newest hypothesis, the one just asserted
                    chosen = [max(frozenset().union(*sets), key=self._age)]
                else:
                    chosen = [self.culprit(m, c, ask=how == "r") for m in sets]
                removed = _enough(chosen, sets)
                for h in removed:
                    rest = frozenset().union(*(m for m in sets if h in m)) - set(removed)
                    self.drop(h, rest)
                self.dropped += removed
                out += removed
        return out

    @contextmanager
    def keeping(self, t: Term):
        """While ``t`` is being believed (the ``believe`` act), it is no culprit."""
        self._kept.append(t)
        try:
            yield
        finally:
            self._kept.remove(t)

    def since(self, mark: int) -> None:
        """Revise (when on) the contradictions the KL found since ``mark``."""
        found = self.kl.beliefs.contradictions
        if len(found) > mark and self.mode != "off":
            self.revise(found[mark:])

    def culprit_sets(self, c: Contradiction) -> list[list[Term]]:
        """Each minimal set of hypotheses under both P and ~P (newest derivations first),
        oldest hypothesis first; empty when P and ~P are not both believed."""
        if not (c.positive.believed and c.negative.believed):
            return []
        kl = self.kl
        sets: list[frozenset] = []
        for sp in reversed(kl.supports(c.positive)):
            for sn in reversed(kl.supports(c.negative)):
                u = sp | sn
                if u and u not in sets:
                    sets.append(u)
        if self._kept:
            sets = [u - set(self._kept) for u in sets]
            sets = [u for i, u in enumerate(sets) if u and u not in sets[:i]]
        minimal = [u for u in sets if not any(o < u for o in sets)]
        return [sorted(u, key=self._age) for u in minimal]

    # -- answers from the input, as SNePS reads them --------------------------------
    def expect(self, statements: list, start: int) -> None:
        """The ``reply`` statements from ``start`` on answer the questions that running
        the statement before them may ask (manual revision in a file)."""
        if statements[start - 1].kind == "reply":
            return  # the answers were handed over with the statement before them
        self.answers = []
        for st in statements[start:]:
            if st.kind != "reply":
                break
            self.answers.append(st)

    def unanswered(self) -> None:
        """Raise if an answer given in the input was not asked for."""
        if self.answers:
            st = self.answers[0]
            self.answers = []
            raise SnarpyError(f"{st.source}:{st.line}: {st.text!r} answers no question "
                              "(only manual belief revision asks)")

    def _answer(self) -> str | None:
        return self.answers.pop(0).text if self.answers else None

    def _option(self, c: Contradiction) -> str:
        """Manual mode's first question: [a]utomatic, [c]ontinue, [r]evise, [d]iscard."""
        answer = self._answer()
        if answer is None and self.decide is not None:
            answer = self.decide(c)
        answer = (answer or "a").strip().lower()[:1]
        if answer not in "acrd":
            raise SnarpyError(f"belief revision: answer a, c, r or d, not {answer!r}")
        return answer

    def drop(self, h: Term, rest: frozenset) -> list[Term]:
        """Retract the culprit ``h`` (and what rested on it); believe ~h on ``rest``, the
        hypotheses that with ``h`` were inconsistent. Returns what stopped being believed."""
        kl = self.kl
        lost = kl.retract_hypothesis(h)
        comp = kl.terms.complement(h)
        if rest and not h.believed and comp not in rest:
            kl.beliefs.add_derived(comp, rest)
        return lost

    def culprit(self, members: list[Term], c: Contradiction, ask: bool = False) -> Term:
        """The hypothesis of the culprit set ``members`` to drop (see module doc);
        ``ask``: the user chooses among them all (manual revision's [r])."""
        candidates = members if ask else self._least(members)
        if len(candidates) == 1:
            return candidates[0]
        if ask or self.tie == "manual":
            return self._asked(candidates, c)
        return self.auto(candidates, c)

    def _asked(self, candidates: list[Term], c: Contradiction) -> Term:
        answer = self._answer()
        if answer is not None:
            if not answer.isdigit() or not 1 <= int(answer) <= len(candidates):
                raise SnarpyError(f"belief revision: answer a number from 1 to "
                                  f"{len(candidates)}, not {answer!r}")
            return candidates[int(answer) - 1]
        if self.choose is None:
            return self.auto(candidates, c)
        h = self.choose(candidates, c)
        if h not in candidates:
            raise SnarpyError(f"belief revision: {h} is not one of the culprits "
                              f"{', '.join(map(text, candidates))}")
        return h

    def _least(self, members: list[Term]) -> list[Term]:
        if self.order == "null-order":
            return members
        if self.order == "fluent":
            return [h for h in members if self.is_fluent(h)] or members
        ranked = [h for h in members if self._ranked(h)]
        if not ranked:
            return members
        return [h for h in ranked if not any(self._less(o, h) for o in ranked if o is not h)]

    def auto(self, candidates: list[Term], c: Contradiction) -> Term:
        """The automatic choice among equally entrenched ``candidates`` (module doc)."""
        newest = max(candidates, key=self._age)
        rest = [h for h in candidates if h is not newest] or candidates
        derivations = [*self.kl.supports(c.positive), *self.kl.supports(c.negative)]
        return min(rest, key=lambda h: (sum(h in o for o in derivations), self._age(h)))

    def _age(self, h: Term) -> int:
        return self.kl.beliefs.age(h)

    # -- the orders ---------------------------------------------------------------
    def is_fluent(self, h: Term) -> bool:
        """True if ``h``'s predicate is one of ``fluents`` (compared in any case, as
        SNePS reads symbols in upper case)."""
        functor = getattr(h, "functor", None)
        name = getattr(functor, "name", None)
        return isinstance(name, str) and name.lower() in {f.lower() for f in self.fluents}

    def _ranked(self, h: Term) -> bool:
        kl = self.kl
        if self.order == "explicit":
            return bool(kl.ask_bindings(kl.terms.mol("IsLessEntrenched", [h, _Q(kl)]))
                        or kl.ask_bindings(kl.terms.mol("IsLessEntrenched", [_Q(kl), h])))
        return bool(self._sources(h))

    def _less(self, h1: Term, h2: Term) -> bool:
        kl = self.kl
        if self.order == "explicit":
            return bool(kl.ask_bindings(kl.terms.mol("IsLessEntrenched", [h1, h2])))
        better = kl.terms.atom("IsBetterSource")
        s1 = self._sources(h1)
        return any(all(kl.ask_bindings(kl.terms.mol(better, [s2, s])) for s in s1)
                   for s2 in self._sources(h2)) and bool(s1)

    def _sources(self, h: Term) -> list[Term]:
        kl = self.kl
        q = _Q(kl)
        return [b[q] for b in kl.ask_bindings(kl.terms.mol("HasSource", [h, q]))]


def _Q(kl: KL) -> Term:
    return kl.terms.var("snarpy:revision", "q")  # a name the reader cannot produce
