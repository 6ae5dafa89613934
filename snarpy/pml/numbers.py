"""Comparing numbers in SNePSLOG: ``less(x, y)`` and ``greater(x, y)`` known without telling.

SNePS reasons about symbols, not magnitudes, yet the rules an asking brain or a curious
user writes need them ("left is nearer than right", "a wall closer than 0.3"). When
inference wonders about ``less(0.42, 0.5)`` (a goal of two numbers), the comparison is
computed and believed, as a theorem: supported by no hypothesis, so no retraction ever
takes it back, and ``~less(0.5, 0.42)`` for a false one (the world stays open for
anything that is not two numbers). So a rule reads::

    all(f)(reading(front, f) => (less(f, 0.5) => near(front))).

"If the front reads f, then if f is less than 0.5, the front is near": the nested ``=>``
proves ``reading(front, f)`` first, which gives ``f`` its number, then compares. (In
``{reading(front, f), less(f, 0.5)} &=> near(front)`` the set has no order, and a
comparison wondered about before ``f`` has a number cannot be made.)

A KL keeps the last ``MAX_THEOREMS`` comparisons it made; older ones are dropped from
belief and from memory (``snarpy.pml.memory``), and made again if asked again, so a
reasoner answering a brain's fresh readings for hours stays the same size.

This is the paper's ``ifdo`` idea ("to know whether P, do A") with a computation for A.
``install(kl)`` adds it to a KL; every KL made by ``snarpy.pml.pmla`` (``snarpy kl``,
``snarpy ask``, agents) and the reasoner has it.
"""

from __future__ import annotations

import operator
from collections import deque

from snarpy.kl import KL, Atom, Mol, Term
from snarpy.kl.acting.record import python_value
from snarpy.kl.beliefs import EMPTY
from snarpy.kl.terms import is_negation, negated

#: The computed relations: name -> the comparison it makes of its two numbers.
RELATIONS = {"less": operator.lt, "greater": operator.gt}
MAX_THEOREMS = 10_000


def _number(t: Term) -> float | None:
    if type(t) is not Atom:
        return None
    value = python_value(t)
    return value if isinstance(value, int | float) else None


def install(kl: KL) -> None:
    """Make ``kl`` know ``less``/``greater`` of two numbers when inference asks (once)."""
    if "numbers" in kl.extensions:
        return
    kl.extend("numbers", RELATIONS)
    terms = kl.terms
    made: deque[Term] = deque()

    def wondered(pattern: Term) -> None:
        if type(pattern) is not Mol or len(pattern.args) != 2 or type(pattern.functor) is not Atom:
            return
        compare = RELATIONS.get(pattern.functor.name)
        if compare is None or pattern.believed:
            return
        x, y = (_number(a) for a in pattern.args)
        if x is None or y is None:
            return
        fact = pattern if compare(x, y) else terms.complement(pattern)
        if not fact.believed and kl.beliefs.add_derived(fact, EMPTY):
            made.append(fact)
            if len(made) > MAX_THEOREMS:
                _unmake(kl, made.popleft())

    kl.add_wonder_hook(wondered)


def _unmake(kl: KL, fact: Term) -> None:
    """Drop an old comparison: it rests on nothing, so nothing rests on it."""
    from snarpy.pml.memory import drop

    if fact.believed and not fact.hyp and fact.origins == [EMPTY]:
        fact.origins = None
        kl.beliefs._lose(fact)
        drop(kl, negated(fact) if is_negation(fact) else fact)
