"""Rule introduction: answering ``A => C?`` by deriving C from A (SNePS 2.8's SNIP).

To prove a closed entailment ``{A...} i=> {C...}``, inference assumes antecedents as
hypotheses for a moment and asks for every consequent:

- ``=>`` and ``&=>``: all the antecedents together;
- ``v=>``: each antecedent alone (every one must lead to the consequents);
- ``i=>``: every set of ``i`` antecedents (up to ``MAX_SETS`` sets; past it the rule is
  not introduced and the episode says it was truncated).

Each consequent found gives an origin set; the rule is believed with their union less
the assumptions (so ``(q and p) => p`` is a theorem: believed on no hypothesis at all).
Then the assumptions are retracted again, and with them whatever rested on them, and
contradictions met under the assumptions are forgotten. Nested rules work the same way:
``(p => (q => r)) => ((q and p) => r)`` assumes the first, then proves the second by
introduction in turn.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from itertools import combinations

from snarpy.kl.beliefs import Beliefs
from snarpy.kl.terms import Entail, Term

MAX_SETS = 64  # antecedent sets tried for one i=> rule


def introduce(rule: Entail, beliefs: Beliefs,
              solve: Callable[[Term], list[Term]]) -> tuple[frozenset | None, bool]:
    """An origin set for the closed ``rule`` proved by introduction, or None; and True
    if the attempt was cut short. ``solve(c)`` runs backward inference on ``c`` in a
    fresh episode and returns its believed instances."""
    ants = sorted(rule.ants, key=str)
    if rule.need == len(ants):
        sets: Iterable = [ants]
    elif rule.need == 1:
        sets = [[a] for a in ants]
    else:
        sets = combinations(ants, rule.need)
    origin: set = set()
    for n, assumed in enumerate(sets):
        if n >= MAX_SETS:
            return None, True
        found = _under(assumed, rule.csqs, beliefs, solve)
        if found is None:
            return None, False
        origin |= found
    return frozenset(origin), False


def _under(assumed: list[Term], csqs: frozenset, beliefs: Beliefs,
           solve: Callable[[Term], list[Term]]) -> frozenset | None:
    """The hypotheses (other than ``assumed``) the ``csqs`` rest on once ``assumed`` are
    hypotheses too, or None if some consequent does not follow."""
    added = [a for a in assumed if not a.hyp]
    mark = len(beliefs.contradictions)
    for a in added:
        beliefs.assert_hyp(a)
    try:
        origin: set = set()
        for c in sorted(csqs, key=str):
            if not c.believed:
                solve(c)
            if not c.believed:
                return None
            origin |= _one_support(c)
        return frozenset(origin - set(assumed))
    finally:
        for a in reversed(added):
            beliefs.retract(a)
        del beliefs.contradictions[mark:]


def _one_support(t: Term) -> frozenset:
    """The smallest origin set of the believed ``t`` (``{t}`` for a hypothesis)."""
    if t.hyp:
        return frozenset((t,))
    return min(t.origins, key=len)
