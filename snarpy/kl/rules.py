"""Rules compiled to clauses ``head <- body``, indexed by head and by body literal.

See ``snarpy.kl.inference`` for the rules of inference each connective compiles to.
"""

from __future__ import annotations

from itertools import combinations
from math import comb

from snarpy.kl.matching import has_logical_vars, rename
from snarpy.kl.terms import (
    All,
    AndOr,
    Atom,
    Entail,
    Mol,
    NExists,
    Term,
    Terms,
    Thresh,
    Var,
    is_negation,
    negated,
)

#: A connective whose rule of inference has at most this many premises in all its ways
#: to choose them (ways times premises per way) compiles to one Horn clause per way;
#: past it, to one clause with a *group* ("k of these literals"), which inference counts
#: instead of enumerating subsets (and whose literals all a connective's clauses share).
SMALL = 8


def _small(ways: int, each: int) -> bool:
    return ways * max(each, 1) <= SMALL


class Members:
    """The literals one rule's groups count over (a connective's members, or their
    negations; an entailment's antecedents), built once and shared by all the clauses
    that count them, so inference keeps one tally per instance, not one per clause.
    ``clauses`` are those clauses (forward inference starts them from a member);
    ``vars`` the rule variables in the literals (a tally's key)."""

    __slots__ = ("lits", "clauses", "vars")

    def __init__(self, lits: tuple):
        self.lits = lits
        self.clauses: list[Clause] = []
        self.vars = tuple(dict.fromkeys(v for x in lits for v in x.vars))


class Group:
    """A clause's group: the ``members`` less member ``skip`` (-1: none), of which the
    clause needs some number (``Clause.groups`` pairs it with that number)."""

    __slots__ = ("members", "skip")

    def __init__(self, members: Members, skip: int = -1):
        self.members, self.skip = members, skip

    @property
    def literals(self) -> tuple:
        lits, k = self.members.lits, self.skip
        return lits if k < 0 else lits[:k] + lits[k + 1:]


class Clause:
    """``head <- body, groups``: compiled from the believed proposition ``rule``.

    Every literal of ``body`` is needed; each group ``(g, k)`` (a ``Group`` or a
    ``Domain``) needs any ``k`` of its literals. ``vars`` are the rule's renamed-apart
    variables (for UVBR). A clause made for goal introduction has ``rule`` None."""

    __slots__ = ("head", "body", "rule", "vars", "groups", "_skip")

    def __init__(self, head: Term, body: tuple, rule: Term | None, vars_: tuple,
                 groups: tuple = ()):
        self.head, self.body, self.rule, self.vars = head, body, rule, vars_
        self.groups = groups
        self._skip: dict[int, Clause] = {}

    def literals(self) -> list[Term]:
        """The body's literals, then every ``Domain`` group's (the order ``literal``
        counts in); a ``Group``'s literals are indexed once, by their ``Members``."""
        return [*self.body, *(x for g, _ in self.groups if type(g) is Domain
                              for x in g.literals)]

    def literal(self, k: int) -> Term:
        """Literal ``k`` of ``literals()``."""
        if k < len(self.body):
            return self.body[k]
        return self.literals()[k]

    def without(self, k: int) -> Clause:
        """This clause with body literal ``k`` removed (cached; for forward chaining)."""
        c = self._skip.get(k)
        if c is None:
            c = self._skip[k] = Clause(self.head, self.body[:k] + self.body[k + 1:],
                                       self.rule, self.vars, self.groups)
        return c

    def __repr__(self) -> str:
        groups = "".join(f", {k} of {{{', '.join(map(str, g.literals))}}}"
                         for g, k in self.groups)
        return f"{self.head} <- {', '.join(map(str, self.body))}{groups}"


def is_rule(t: Term) -> bool:
    """True if believing ``t`` licenses inferences (it compiles to clauses)."""
    c = type(t)
    if c is AndOr:
        return not is_negation(t)
    return c is Thresh or c is Entail or c is All or c is NExists


def literal_key(t: Term) -> tuple | None:
    """Which clause-head bucket a literal belongs in (None: every bucket)."""
    tag = "p"
    if is_negation(t) and type(negated(t)) in (Mol, Atom):
        tag, t = "n", negated(t)
    if type(t) is Atom:
        return (tag, t, -1)
    if type(t) is Mol:
        if type(t.functor) is Var:
            return None
        return (tag, t.functor, len(t.args))
    if type(t) is Var:
        return None
    return ("c", type(t).__name__)


class Compiler:
    """Turns a believed rule into clauses; rule variables are renamed apart."""

    def __init__(self, terms: Terms):
        self.terms = terms
        self._fresh = 0

    def compile(self, rule: Term) -> list[Clause]:
        """The clauses of ``rule`` (see ``snarpy.kl.inference``)."""
        self._out: list[Clause] = []
        self._expand(rule, rule, (), (), ())
        return self._out

    def _conclude(self, rule, c, body, groups, rvars):
        if type(c) is not Var:
            cl = Clause(c, body, rule, rvars, groups)
            self._out.append(cl)
            for g, _ in groups:
                if type(g) is Group:
                    g.members.clauses.append(cl)
        if is_rule(c):
            self._expand(rule, c, body, groups, rvars)

    def _flat(self, t: Term) -> tuple:
        if type(t) is AndOr and t.min == t.max == len(t.args) and len(t.args) > 1:
            out: tuple = ()
            for x in sorted(t.args, key=str):
                out += self._flat(x)
            return out
        return (t,)

    def _expand(self, rule, t, body, groups, rvars):
        c = type(t)
        if c is All:
            self._fresh += 1
            scope = f"r{self._fresh}"
            mapping = {v: self.terms.var(v.name, scope) for v in t.bound}
            inner = rename(self.terms, t.body, mapping)
            self._expand(rule, inner, body, groups, rvars + tuple(mapping.values()))
        elif c is Entail:
            ants = sorted(t.ants, key=str)
            csqs = sorted(t.csqs, key=str)
            if not _small(comb(len(ants), t.need), t.need):
                g = groups + ((Group(Members(tuple(ants))), t.need),)
                for q in csqs:
                    self._conclude(rule, q, body, g, rvars)
                return
            for combo in combinations(ants, t.need):
                b = body
                for a in combo:
                    b += self._flat(a)
                for q in csqs:
                    self._conclude(rule, q, b, groups, rvars)
        elif c is AndOr or c is Thresh:
            self._connective(rule, t, body, groups, rvars)
        elif c is NExists:
            self._nexists(rule, t, body, groups, rvars)

    def _nexists(self, rule, t, body, groups, rvars):
        """``nexists(i,j,k)(x)({A(x)}: {C(x)})``: C(x) from A(x) and k-i others known
        not to be C; ~C(x) from A(x) and j others known to be C (the others: the
        answers of A(y) other than x, a ``Domain`` group)."""
        terms = self.terms
        self._fresh += 1
        scope = f"r{self._fresh}"
        xs = {v: terms.var(v.name, scope) for v in t.bound}
        ys = {v: terms.var(v.name + "'", scope) for v in t.bound}
        ants = sorted(t.ants, key=str)
        b = body
        for a in ants:
            b += self._flat(rename(terms, a, xs))
        rv = rvars + tuple(xs.values())
        for c in sorted(t.csqs, key=str):
            cx, cy = rename(terms, c, xs), rename(terms, c, ys)
            others = [rename(terms, a, ys) for a in ants]
            rules = []
            if t.min is not None and t.total is not None:
                rules.append((cx, terms.complement(cy), t.total - t.min))
            if t.max is not None:
                rules.append((terms.complement(cx), cy, t.max))
            for head, lit, need in rules:
                dom = Domain(tuple(others), lit, tuple(xs.values()), tuple(ys.values()))
                g = groups + ((dom, need),) if need > 0 else groups
                self._conclude(rule, head, b, g, rv)

    def _connective(self, rule, t, body, groups, rvars):
        """``andor``/``thresh``: each member, and each member's negation, from how many
        of the others are true and how many false (see ``snarpy.kl.inference``)."""
        terms = self.terms
        args = sorted(t.args, key=str)
        n = len(args)
        lo, hi = t.min, t.max
        if type(t) is AndOr:
            pos_need, neg_need = (0, n - lo), (hi, 0)
        else:
            pos_need, neg_need = (lo, n - hi - 1), (lo - 1, n - hi)
        shared = _members(terms, args)
        for k, x in enumerate(args):
            others = args[:k] + args[k + 1:]
            for (npos, nneg), head in ((pos_need, x), (neg_need, terms.complement(x))):
                if npos < 0 or nneg < 0 or npos + nneg > n - 1:
                    continue
                if not _small(comb(n - 1, npos) * comb(n - 1 - npos, nneg), npos + nneg):
                    g = groups + _groups(shared, npos, nneg, k)
                    self._conclude(rule, head, body, g, rvars)
                    continue
                for ptrue in combinations(others, npos):
                    rest = [y for y in others if y not in ptrue]
                    for pfalse in combinations(rest, nneg):
                        b = body
                        for y in ptrue:
                            b += self._flat(y)
                        b += tuple(terms.complement(y) for y in pfalse)
                        self._conclude(rule, head, b, groups, rvars)

    def introductions(self, goal: Term) -> list[Clause]:
        """Clauses that derive a compound ``goal`` from its parts (introduction rules)."""
        c = type(goal)
        terms = self.terms
        out: list[Clause] = []
        if c is not AndOr and c is not Thresh:
            return out
        args = sorted(goal.args, key=str)
        n = len(args)
        if c is AndOr and goal.min == goal.max == n:
            return [Clause(goal, tuple(args), None, ())]
        if has_logical_vars(goal) or is_negation(goal):
            return out
        if c is AndOr:
            families = [(goal.min, n - goal.max)]
        else:
            families = [(0, n - goal.min + 1), (goal.max + 1, 0)]
        for npos, nneg in families:
            if npos + nneg > n:
                continue
            if not _small(comb(n, npos) * comb(n - npos, nneg), npos + nneg):
                groups = _groups(_members(terms, args), npos, nneg)
                out.append(Clause(goal, (), None, (), groups))
                continue
            for ptrue in combinations(args, npos):
                rest = [y for y in args if y not in ptrue]
                for pfalse in combinations(rest, nneg):
                    body = tuple(ptrue) + tuple(terms.complement(y) for y in pfalse)
                    out.append(Clause(goal, body, None, ()))
        return out


class Domain:
    """A group over "the others": each answer of ``ants`` (over the variables ``ys``)
    other than the individual ``xs`` gives a literal ``lit`` (over ``ys``) to count."""

    __slots__ = ("ants", "lit", "xs", "ys", "literals")

    def __init__(self, ants: tuple, lit: Term, xs: tuple, ys: tuple):
        self.ants, self.lit, self.xs, self.ys = ants, lit, xs, ys
        self.literals = (lit,)

    def __repr__(self) -> str:
        return f"{self.lit} for the others of {', '.join(map(str, self.ants))}"


def _members(terms: Terms, args: list) -> tuple[Members, Members]:
    """A connective's members, and their negations, each as one shared ``Members``."""
    return Members(tuple(args)), Members(tuple(terms.complement(y) for y in args))


def _groups(shared: tuple[Members, Members], ntrue: int, nfalse: int,
            skip: int = -1) -> tuple:
    """Groups needing ``ntrue`` of the members true and ``nfalse`` of them false, all
    but member ``skip``."""
    out: tuple = ()
    if ntrue:
        out += ((Group(shared[0], skip), ntrue),)
    if nfalse:
        out += ((Group(shared[1], skip), nfalse),)
    return out


class Rules:
    """The clauses of the believed rules, indexed by head and by body literal."""

    def __init__(self, terms: Terms):
        self.compiler = Compiler(terms)
        self.clear()

    def clear(self) -> None:
        self.by_head: dict[tuple | None, list[Clause]] = {}
        self.by_body: dict[tuple | None, list[tuple[Clause, int]]] = {}
        self.active: dict[Term, None] = {}

    def add(self, rule: Term) -> None:
        if rule in self.active:
            return
        if rule._rules is None:
            rule._rules = self.compiler.compile(rule)
        self.active[rule] = None
        counted: dict[Members, None] = {}
        for cl in rule._rules:
            self.by_head.setdefault(literal_key(cl.head), []).append(cl)
            for k, lit in enumerate(cl.literals()):
                self.by_body.setdefault(literal_key(lit), []).append((cl, k))
            counted.update((g.members, None) for g, _ in cl.groups if type(g) is Group)
        for m in counted:
            for k, lit in enumerate(m.lits):
                self.by_body.setdefault(literal_key(lit), []).append((m, k))

    def remove(self, rule: Term) -> None:
        if rule not in self.active:
            return
        del self.active[rule]
        gone = set(map(id, rule._rules))
        gone.update(id(g.members) for cl in rule._rules for g, _ in cl.groups
                    if type(g) is Group)
        for key, cls in list(self.by_head.items()):
            self.by_head[key] = [c for c in cls if id(c) not in gone]
        for key, uses in list(self.by_body.items()):
            self.by_body[key] = [u for u in uses if id(u[0]) not in gone]

    def for_goal(self, goal: Term) -> list[Clause]:
        key = literal_key(goal)
        if key is None:
            return [c for cs in self.by_head.values() for c in cs]
        own = self.by_head.get(key, [])
        anyhead = self.by_head.get(None)
        return own + anyhead if anyhead else own

    def using(self, lit: Term) -> list[tuple[Clause | Members, int]]:
        key = literal_key(lit)
        own = self.by_body.get(key, [])
        anybody = self.by_body.get(None)
        return own + anybody if anybody else own
