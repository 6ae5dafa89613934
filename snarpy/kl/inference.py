"""Inference: rules compiled to clauses (``rules``), and a tabled agenda (here).

How it works
------------
Every believed rule (``=>``, ``v=>``, ``&=>``, ``i=>``, ``andor``, ``thresh``, ``all``, and
compounds of them) is compiled once into Horn-like *clauses* ``head <- body`` over
literals (``P`` or ``~P``), following the manual's rules of inference:

- ``{A...} i=> {C...}``: for each i of the A, each C follows from them;
- ``andor(i,j){P...}`` (and, or, nand, nor, xor, ~): ``Pk`` follows from n-i of the
  others being false, ``~Pk`` from j of the others being true (so ``xor{p,q}`` and ``p``
  give ``~q``, and ``and{p,q}`` gives ``p`` outright);
- ``thresh(i,j){P...}`` (iff): ``Pk`` from i others true and n-j-1 false, ``~Pk`` from
  i-1 others true and n-j false;
- ``all(x...)(R)``: R's clauses with x renamed apart (a fresh copy per rule);
- a compound consequent both is derivable and contributes its own clauses with the
  antecedents prefixed, so ``p => (q or r)`` with ``p`` and ``~q`` gives ``r``.

When a rule has only a few ways to choose its premises (``xor{p,q}``, ``p => q``), each way
is a Horn clause. Past ``rules.SMALL`` premises in all (``andor(2,2)`` over 8 members,
``5=>`` over 10 antecedents, ``xor`` over 10) the clause holds a *group*, "any k of these
literals", and the agenda counts: each literal is a goal, and a counter derives the head
when k of them are answered. So no premise set is ever left out. A connective's clauses
share its members' literals and, per instance, one tally of which are answered: every
clause waits on it, so ``andor`` over 50 members costs 100 goals and 100 counters per
query (time in proportion to n), not 50 times 49 subscriptions.

Queries run on an agenda with tables (like SNePS's active connection graph): each goal
pattern, up to variable renaming, is expanded once (facts from the belief index, then
clauses whose head unifies), every answer is recorded in its goal's table and passed to
every consumer, and consumers that join conjunctive bodies subscribe to the next
literal's goal. Recursive rules (ancestor, transitivity) therefore terminate, without
Python recursion, and each answer is derived once per query. Derived propositions are
believed with the union of the origin sets used (supports), and stay believed after the
query until a hypothesis they rest on is retracted. Answers must be ground: a clause
whose head keeps an unbound variable derives nothing.

Also: the Unique Variable Binding Rule (UVBR) of SNePS holds for rule variables: two
different variables of one rule are never bound to the same term. Goals that are
themselves compound are derived by introduction when ground (``and`` also with
variables, as a join). Set arguments obey reduction inference: ``Person({Stu, Bill})``
answers ``Person(Stu)``.

Also: ``nexists`` (a ``Domain`` group counts "the others"), and rule introduction for
closed entailments (``snarpy.kl.introduction``). Not implemented (SNePS 2.8 has them):
reduction by arity (``p(a,b,c)`` giving ``p(a,b)``), path-based inference, introduction
of quantified rules (``all(x)(p(x) => q(x))?``), contradiction detection beyond P and
~P (``nor{P, ...}`` with P believed is not flagged), and forward-in-backward chaining:
tables live for one query or one ``!``, so an unanswered goal does not wait for later
assertions (``clear-infer`` has nothing to do).

Forward inference (``!``) starts from a new belief, finds every clause with a body
literal it matches, proves the rest of that body backward (bi-directional inference),
and repeats with each newly derived proposition, up to ``MAX_FORWARD`` derivations.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from itertools import combinations

from snarpy.kl.beliefs import EMPTY, MAX_SUPPORTS, Beliefs, support_of
from snarpy.kl.introduction import introduce
from snarpy.kl.matching import has_logical_vars, match, rename, substitute, unify
from snarpy.kl.rules import Clause, Domain, Members, Rules, is_rule
from snarpy.kl.terms import AndOr, Entail, Mol, Term, Terms, Thresh

MAX_FORWARD = 100_000  # derivations per forward-inference run
#: Agenda steps per inference episode. Rules that build ever deeper terms
#: (``nat(x) => nat(s(x))``) have infinitely many answers; past this budget an episode
#: stops with what it has and says so (``Engine.truncated``).
MAX_STEPS = 1_000_000
#: Choices of literals per group whose literals keep unbound variables (rare: a rule
#: such as ``all(x,y)(andor(2,2){p(x), q(y), ...})``); past it, ``truncated`` is set.
MAX_CHOICES = 10_000
MAX_ASSUMING = 8  # nested rule introductions ((p => (q => r)) => ...)


class Goal:
    """A table: one goal pattern (canonical), its answers so far, who is waiting."""

    __slots__ = ("pattern", "answers", "consumers")

    def __init__(self, pattern: Term):
        self.pattern = pattern
        self.answers: dict[Term, None] = {}
        self.consumers: list = []


class Engine:
    """One inference episode (a query, or a forward-inference run) with its tables.

    ``wonder(pattern)`` is called for every new goal before it is expanded (the acting
    layer's ``ifdo``); ``derived(term)`` for every proposition this episode newly
    believes."""

    def __init__(self, terms: Terms, beliefs: Beliefs, rules: Rules,
                 wonder: Callable[[Term], None] | None = None):
        self.terms, self.beliefs, self.rules = terms, beliefs, rules
        self.wonder = wonder
        self.goals: dict[Term, Goal] = {}
        self.agenda: deque = deque()
        self.derived: list[Term] = []
        self.forward_queue: deque | None = None
        self._canon = terms.canonical  # a pure function of the term: shared by episodes
        self._tallies: dict[tuple, _Tally | None] = {}
        self._started: set[tuple] = set()  # tallies forward inference started
        self.budget = MAX_STEPS
        self.depth = 0  # rule introductions this episode is nested in
        self.truncated = False  # True if the episode ran out of steps

    # canonical variants: goals equal up to renaming of logical variables share a table
    def canonical(self, p: Term) -> Term:
        if not p.vars:
            return p
        c = self._canon.get(p)
        if c is None:
            lv = [v for v in p.vars if v.logical]
            if not lv:
                c = p
            else:
                mapping = {v: self.terms.var(str(i), "c") for i, v in enumerate(lv)}
                c = rename(self.terms, p, mapping)
            self._canon[p] = c
        return c

    def goal(self, pattern: Term) -> Goal:
        """The table for ``pattern`` (with logical variables), expanded by ``run``."""
        key = self.canonical(pattern)
        g = self.goals.get(key)
        if g is None:
            g = self.goals[key] = Goal(key)
            self.agenda.append((0, g))
        return g

    def run(self) -> None:
        agenda = self.agenda
        budget = self.budget
        while agenda:
            if budget <= 0:
                self.truncated = True
                agenda.clear()
                break
            budget -= 1
            task = agenda.popleft()
            if task[0] == 0:
                self._expand(task[1])
            else:
                self._deliver(task[1], task[2])
        self.budget = budget

    def _expand(self, g: Goal, wonder: bool = True) -> None:
        pat = g.pattern
        if wonder and self.wonder is not None:
            self.wonder(pat)
        for inst in self._facts(pat):
            self._answer(g, inst)
        for cl in self.rules.for_goal(pat):
            s = unify(pat, cl.head, {})
            if s is not None:
                self._advance(cl, 0, s, support_of(cl.rule), g)
        if type(pat) in (AndOr, Thresh):
            for cl in self.rules.compiler.introductions(pat):
                self._advance(cl, 0, {}, EMPTY, g)
        elif type(pat) is Entail and not pat.vars and self.depth < MAX_ASSUMING:
            self._introduce(g)

    def _introduce(self, g: Goal) -> None:
        """``A => C?``: derive the rule by assuming A (``snarpy.kl.introduction``)."""
        rule = g.pattern
        if rule.believed:
            return

        def solve(c: Term) -> list[Term]:
            sub = Engine(self.terms, self.beliefs, self.rules, self.wonder)
            sub.depth = self.depth + 1
            found = sub.solve(c)
            self.truncated = self.truncated or sub.truncated
            return found

        origin, cut = introduce(rule, self.beliefs, solve)
        self.truncated = self.truncated or cut
        if origin is not None:
            if self.beliefs.add_derived(rule, origin):
                self.derived.append(rule)
            self._answer(g, rule)

    def _facts(self, pat: Term) -> list[Term]:
        """Believed instances of ``pat`` from the index; reductions of set arguments
        (``Person(Stu)`` from ``Person({Stu, Bill})``) are believed on the way."""
        beliefs = self.beliefs
        out = []
        for f in list(beliefs.candidates(pat)):
            if not f.believed:
                continue
            for s in match(pat, f, {}):
                inst = substitute(self.terms, pat, s) if s else pat
                if inst is not f and not inst.believed:
                    if beliefs.add_derived(inst, support_of(f)):
                        self.derived.append(inst)
                out.append(inst)
        return out

    def solve(self, pattern: Term) -> list[Term]:
        """Believed instances of ``pattern`` after backward inference, in the order
        found. A goal no rule concludes is answered from the index without tables."""
        key = self.canonical(pattern)
        if (key not in self.goals and type(key) is Mol and not self.agenda
                and not self.rules.for_goal(key)):
            if self.wonder is not None:
                self.wonder(key)
                if self.rules.for_goal(key):  # the hook believed a rule: go the long way
                    g = self.goals[key] = Goal(key)
                    self._expand(g, wonder=False)
                    self.run()
                    return [a for a in g.answers if a.believed]
            return [a for a in dict.fromkeys(self._facts(key)) if a.believed]
        g = self.goal(key)
        self.run()
        return [a for a in g.answers if a.believed]

    def _answer(self, g: Goal, a: Term) -> None:
        if a in g.answers:
            return
        g.answers[a] = None
        for c in g.consumers:
            self.agenda.append((1, c, a))

    def _deliver(self, cons: tuple, a: Term) -> None:
        if len(cons) == 2:
            self._hit(cons[0], cons[1], a)
            return
        if len(cons) == 5:
            self._member(*cons, a)
            return
        cl, k, s, os, pat, sink = cons
        if not a.believed:
            return
        sa = support_of(a)
        for s2 in match(pat, a, s):
            self._advance(cl, k + 1, s2, (os, sa), sink)

    def _advance(self, cl: Clause, k: int, s: dict, os, sink) -> None:
        if k == len(cl.body):
            if cl.groups:
                self._count(cl, 0, s, os, sink)
            else:
                self._produce(cl, s, os, sink)
            return
        pat = substitute(self.terms, cl.body[k], s)
        self._subscribe(pat, (cl, k, s, os, pat, sink))

    def _subscribe(self, pat: Term, cons: tuple) -> None:
        """Have ``cons`` told every answer of the goal ``pat``, past and future."""
        key = self.canonical(pat)
        g = self.goals.get(key)
        if g is None:
            g = self.goals[key] = Goal(key)
            g.consumers.append(cons)
            self.agenda.append((0, g))
        else:
            g.consumers.append(cons)
            for a in g.answers:
                self.agenda.append((1, cons, a))

    # -- groups: "k of these literals", counted -----------------------------------
    def _count(self, cl: Clause, gi: int, s: dict, os, sink) -> None:
        """Prove group ``gi`` of ``cl`` (and then the next) under ``s``: a counter waits
        on the group's tally for ``k`` of its literals to be answered."""
        if gi == len(cl.groups):
            self._produce(cl, s, os, sink)
            return
        g, need = cl.groups[gi]
        if type(g) is Domain:
            self._domain(cl, gi, g, need, s, os, sink)
            return
        tally = self._tally(g.members, s)
        if tally is None:
            pats = [substitute(self.terms, x, s) for x in g.literals]
            self._choose(cl, gi, pats, need, s, os, sink)
            return
        tally.wait(_Counter(cl, gi, s, os, sink, need, g.skip), self)

    def _key(self, m: Members, s: dict) -> tuple:
        return (m, *(substitute(self.terms, v, s) for v in m.vars))

    def _tally(self, m: Members, s: dict) -> _Tally | None:
        """The one tally of ``m``'s literals under ``s`` this episode (every clause of a
        connective counts on it: ``andor`` over 50 members costs 100 goals, not 50
        times 49), or None if the literals keep unbound variables."""
        key = self._key(m, s)
        tally = self._tallies.get(key, False)
        if tally is False:
            pats = [substitute(self.terms, x, s) for x in m.lits]
            tally = None if any(has_logical_vars(p) for p in pats) else _Tally()
            self._tallies[key] = tally
            if tally is not None:
                for i, p in enumerate(pats):
                    self._subscribe(p, (tally, i))
        return tally

    def _start(self, m: Members, s: dict) -> None:
        """Forward from a member of ``m`` under ``s``: every clause counting on ``m``
        waits on its tally, once per instance (later members are counted by it)."""
        key = self._key(m, s)
        if key in self._started:
            return
        self._started.add(key)
        for c in m.clauses:
            if c.rule.believed:
                self._advance(c, 0, s, support_of(c.rule), None)

    def _hit(self, tally: _Tally, i: int, a: Term) -> None:
        if i not in tally.hits and a.believed:
            tally.hit(i, support_of(a), self)

    def _fire(self, c: _Counter, support: frozenset) -> None:
        """The counter ``c`` has its ``k`` answers: go on to the clause's next group."""
        self._count(c.clause, c.group + 1, c.s, (c.os, support), c.sink)

    def _domain(self, cl: Clause, gi: int, dom: Domain, need: int, s: dict, os,
                sink) -> None:
        """A ``nexists`` group: count ``dom.lit`` over the answers of ``dom.ants`` other
        than the individual ``s`` binds (the first antecedent gives the answers)."""
        terms = self.terms
        xs = tuple(substitute(terms, x, s) for x in dom.xs)
        if any(has_logical_vars(x) for x in xs):
            return  # "the others" of an individual not yet known
        pat = substitute(terms, dom.ants[0], s)
        tally = _Tally()
        tally.wait(_Counter(cl, gi, s, os, sink, need), self)
        self._subscribe(pat, (tally, dom, pat, xs, s))

    def _member(self, tally: _Tally, dom: Domain, pat: Term, xs: tuple, s: dict,
                a: Term) -> None:
        if not tally.waiting[tally.need] or not a.believed:
            return
        terms = self.terms
        for b in match(pat, a, {}):
            # the other's variables: bound by s when forward inference started from it
            ys = tuple(substitute(terms, substitute(terms, y, s), b) for y in dom.ys)
            if ys == xs or any(has_logical_vars(y) for y in ys):
                continue
            lit = substitute(terms, dom.lit, s)
            lit = substitute(terms, lit, dict(zip(dom.ys, ys, strict=True)))
            self._subscribe(lit, (tally, ys))

    def _choose(self, cl: Clause, gi: int, pats: list, need: int, s: dict, os,
                sink) -> None:
        """A group whose literals still have unbound variables: each answer may bind
        them differently, so choose ``need`` literals at a time and join them, up to
        ``MAX_CHOICES`` choices (past which the episode says it is truncated)."""
        rest = cl.groups[gi + 1:]
        for n, chosen in enumerate(combinations(pats, need)):
            if n >= MAX_CHOICES:
                self.truncated = True
                return
            self._advance(Clause(cl.head, chosen, cl.rule, cl.vars, rest), 0, s, os, sink)

    def _produce(self, cl: Clause, s: dict, os, sink) -> None:
        head = substitute(self.terms, cl.head, s)
        if has_logical_vars(head):
            return
        if len(cl.vars) > 1:  # UVBR
            vals = [substitute(self.terms, v, s) for v in cl.vars if v in s]
            if len(set(vals)) < len(vals):
                return
        full = head.origins is not None and len(head.origins) >= MAX_SUPPORTS
        if not full and self.beliefs.add_derived(head, _union(os)):
            self.derived.append(head)
            if self.forward_queue is not None:
                self.forward_queue.append(head)
        if sink is not None and head.believed:
            self._answer(sink, head)

    # -- forward inference --------------------------------------------------------
    def forward(self, start: list[Term]) -> list[Term]:
        """Infer forward from ``start``; returns what became newly believed."""
        queue = self.forward_queue = deque(start)
        count = 0
        while queue and count < MAX_FORWARD and not self.truncated:
            t = queue.popleft()
            count += 1
            if not t.believed:
                continue
            g = self.goals.get(t)
            if g is not None:  # a table made before t was believed hears of it now
                self._answer(g, t)
            st = support_of(t)
            for cl, k in self.rules.using(t):
                if type(cl) is Members:
                    for s in match(cl.lits[k], t, {}):
                        self._start(cl, s)
                    continue
                if cl.rule is not None and not cl.rule.believed:
                    continue
                if k >= len(cl.body):  # in a group: prove the whole clause, t counts
                    for s in match(cl.literal(k), t, {}):
                        self._advance(cl, 0, s, support_of(cl.rule), None)
                    continue
                for s in match(cl.body[k], t, {}):
                    self._advance(cl.without(k), 0, s, (support_of(cl.rule), st), None)
            if is_rule(t) and t._rules:
                for cl in t._rules:
                    self._advance(cl, 0, {}, st, None)
            self.run()
        if queue:
            self.truncated = True
        self.forward_queue = None
        return self.derived


class _Counter:
    """One clause instance waiting for ``need`` answers of one group (all but the
    member ``skip``)."""

    __slots__ = ("clause", "group", "s", "os", "sink", "need", "skip")

    def __init__(self, clause: Clause, group: int, s: dict, os, sink, need: int,
                 skip: int = -1):
        self.clause, self.group, self.s, self.os, self.sink = clause, group, s, os, sink
        self.need, self.skip = need, skip


class _Tally:
    """Which literals of one ``Members`` instance are answered (each with one support),
    and the counters waiting on them, by how many they need. A counter is looked at
    when its count reaches its need (or one more, if its own member was answered), so
    a connective's tally costs time in proportion to its members and clauses."""

    __slots__ = ("hits", "waiting", "need")

    def __init__(self):
        self.hits: dict = {}  # member index (a nexists group's: the other's values)
        self.waiting: dict[int, list[_Counter]] = {}
        self.need = 0  # the need of the last counter to wait (a nexists group's one)

    def count(self, c: _Counter) -> int:
        return len(self.hits) - (c.skip in self.hits)

    def wait(self, c: _Counter, engine: Engine) -> None:
        self.need = c.need
        if self.count(c) >= c.need:
            engine._fire(c, self.support(c))
        else:
            self.waiting.setdefault(c.need, []).append(c)

    def hit(self, i: int, support: frozenset, engine: Engine) -> None:
        self.hits[i] = support
        n = len(self.hits)
        for need in (n - 1, n):
            waiting = self.waiting.get(need)
            if not waiting:
                continue
            ready = [c for c in waiting if self.count(c) >= need]
            if ready:
                self.waiting[need] = [c for c in waiting if self.count(c) < need]
                for c in ready:
                    engine._fire(c, self.support(c))

    def support(self, c: _Counter) -> frozenset:
        """The union of the first ``need`` answers' supports, ``c``'s own member aside
        (one support is enough)."""
        parts = []
        for i, sup in self.hits.items():
            if i != c.skip:
                parts.append(sup)
                if len(parts) == c.need:
                    break
        return frozenset().union(*parts)


def _union(chain) -> frozenset:
    """The origin set a join built up: joins pass ``(chain, support)`` pairs rather than
    unions, so that re-deriving something already well supported costs no set work."""
    if type(chain) is frozenset:
        return chain
    parts = []
    while type(chain) is tuple:
        chain, x = chain
        parts.append(x)
    parts.append(chain)
    return frozenset().union(*parts)


__all__ = ["Engine", "Goal", "MAX_FORWARD", "MAX_STEPS"]
