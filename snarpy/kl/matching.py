"""Substitution, matching and unification over interned terms.

- ``substitute(terms, t, s)``: ``t`` with the variables bound in ``s`` replaced,
  following chains (``x -> y -> a``);
- ``rename(terms, t, mapping)``: all variables replaced at once (a swap works);
- ``match(p, t, s)``: every way pattern ``p`` equals the constant ``t``, with reduction
  inference on set arguments (a pattern's set matches any non-empty subset, a single
  term any member);
- ``unify(a, b, s)``: a most general unifier, with an occurs check; sets unify member
  by member (up to 6 members, past which two sets with variables do not unify);
- ``open_pattern``: a query's ``?x`` variables turned into logical ones.

Only *logical* variables (canonical goal variables and rule copies) are bound, and
``?x`` ones when ``qvars`` is true; to inference, ``?x`` inside an asserted act is a
constant.
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import permutations

from snarpy.kl.terms import All, AndOr, Entail, Mol, Term, Terms, Thresh, Var, parts, text


def _isvar(t: Term, qvars: bool) -> bool:
    return type(t) is Var and (t.logical or (qvars and t.scope == "q"))


def has_logical_vars(t: Term) -> bool:
    """True if ``t`` has variables that inference binds (canonical or rule copies)."""
    return any(v.logical for v in t.vars)


def substitute(terms: Terms, t: Term, s: dict) -> Term:
    """``t`` with every variable bound in ``s`` replaced, following chains."""
    if not t.vars or not s:
        return t
    if type(t) is Var:
        v = s.get(t)
        if v is None:
            return t
        while type(v) is Var and v in s:
            v = s[v]
        return substitute(terms, v, s) if v.vars else v
    return _rebuild(terms, t, lambda x: substitute(terms, x, s))


def rename(terms: Terms, t: Term, mapping: dict) -> Term:
    """``t`` with variables replaced all at once by ``mapping`` (no chains followed, so
    swapping two variables works)."""
    if not t.vars:
        return t
    if type(t) is Var:
        return mapping.get(t, t)
    return _rebuild(terms, t, lambda x: rename(terms, x, mapping))


def _rebuild(terms: Terms, t: Term, each: Callable[[Term], Term]) -> Term:
    """``t`` rebuilt from its parts, each (and each member of a set part) mapped by ``each``."""
    out = [frozenset(map(each, p)) if type(p) is frozenset else each(p) for p in parts(t)]
    return terms.rebuild(t, out)


def match(p: Term, t: Term, s: dict, qvars: bool = False) -> list[dict]:
    """All extensions of ``s`` that make pattern ``p`` equal to ``t`` (or a reduction
    of it: a set argument of ``t`` matches any non-empty subset, and a single term any
    element). ``t`` is taken as a constant. ``s`` is never changed."""
    if p is t:
        return [s]
    cp = type(p)
    if cp is Var and (p.logical or (qvars and p.scope == "q")):
        b = s.get(p)
        if b is None:
            s2 = dict(s)
            s2[p] = t
            return [s2]
        return [s] if b is t else []
    if not p.vars or cp is not type(t):
        if cp is Mol and type(t) is Mol and not p.vars:
            return _match_mol(p, t, s, qvars)
        return []
    if cp is Mol:
        return _match_mol(p, t, s, qvars)
    if cp is AndOr or cp is Thresh:
        if p.min != t.min or p.max != t.max or len(p.args) != len(t.args):
            return []
        return _match_set(list(p.args), list(t.args), s, qvars, exact=True)
    if cp is Entail:
        if p.need != t.need:
            return []
        out = []
        for s1 in _match_set(list(p.ants), list(t.ants), s, qvars, exact=True):
            out.extend(_match_set(list(p.csqs), list(t.csqs), s1, qvars, exact=True))
        return out
    if cp is All:
        if p.bound != t.bound:
            return []
        return match(p.body, t.body, s, qvars)
    return []


def _match_mol(p: Mol, t: Mol, s: dict, qvars: bool) -> list[dict]:
    if len(p.args) != len(t.args):
        return []
    ss = match(p.functor, t.functor, s, qvars) if p.functor is not t.functor else [s]
    for pa, ta in zip(p.args, t.args, strict=True):
        if not ss:
            return ss
        if pa is ta:
            continue
        nxt: list[dict] = []
        tset = type(ta) is frozenset
        if type(pa) is frozenset:
            if not tset:
                return []
            for s1 in ss:
                nxt.extend(_match_set(list(pa), list(ta), s1, qvars, exact=False))
        elif tset:
            members = sorted(ta, key=text)  # answers in a stable order, run to run
            for s1 in ss:
                for x in members:
                    nxt.extend(match(pa, x, s1, qvars))
        else:
            for s1 in ss:
                nxt.extend(match(pa, ta, s1, qvars))
        ss = nxt
    return ss


def _match_set(ps: list, ts: list, s: dict, qvars: bool, exact: bool) -> list[dict]:
    """Injective matches of every pattern in ``ps`` to distinct members of ``ts``."""
    if exact and len(ps) != len(ts):
        return []
    if len(ps) > len(ts):
        return []
    if not ps:
        return [s]
    tset = set(ts)
    rest = []
    for x in ps:  # ground members must be present as themselves
        if not x.vars or not any(v.logical or (qvars and v.scope == "q") for v in x.vars):
            if x not in tset:
                return []
            tset.discard(x)
        else:
            rest.append(x)
    if not rest:
        return [s]
    out: list[dict] = []
    first, others = rest[0], rest[1:]
    for cand in sorted(tset, key=text):
        for s1 in match(first, cand, s, qvars):
            out.extend(_match_set(others, [y for y in tset if y is not cand], s1, qvars, False))
    return out


def unify(a: Term, b: Term, s: dict, qvars: bool = False) -> dict | None:
    """A most general extension of ``s`` making ``a`` and ``b`` equal, or None.

    Only logical variables (and ``?x`` ones when ``qvars``) are bound. ``s`` may be
    extended in place: pass a copy if you need the original."""
    while type(a) is Var and a in s:
        a = s[a]
    while type(b) is Var and b in s:
        b = s[b]
    if a is b:
        return s
    if _isvar(a, qvars):
        return _bind(a, b, s)
    if _isvar(b, qvars):
        return _bind(b, a, s)
    if (not a.vars and not b.vars) or type(a) is not type(b):
        return None
    c = type(a)
    if c is Mol:
        if len(a.args) != len(b.args):
            return None
        s = unify(a.functor, b.functor, s, qvars)
        for x, y in zip(a.args, b.args, strict=True):
            if s is None:
                return None
            if type(x) is frozenset or type(y) is frozenset:
                s = _unify_sets(x, y, s, qvars)
            else:
                s = unify(x, y, s, qvars)
        return s
    if c is AndOr or c is Thresh:
        if a.min != b.min or a.max != b.max:
            return None
        return _unify_sets(a.args, b.args, s, qvars)
    if c is Entail:
        if a.need != b.need:
            return None
        s = _unify_sets(a.ants, b.ants, s, qvars)
        return None if s is None else _unify_sets(a.csqs, b.csqs, s, qvars)
    if c is All:
        return unify(a.body, b.body, s, qvars) if a.bound == b.bound else None
    return None


def _bind(v: Var, t: Term, s: dict) -> dict | None:
    if v in t.vars and t is not v:
        return None  # occurs check
    s[v] = t
    return s


def _unify_sets(x, y, s: dict, qvars: bool) -> dict | None:
    xs = x if type(x) is frozenset else frozenset((x,))
    ys = y if type(y) is frozenset else frozenset((y,))
    if len(xs) != len(ys):
        return None
    if xs == ys:
        return s
    xl, yl = sorted(xs, key=id), list(ys)
    if len(xl) > 6:
        return None
    for perm in permutations(yl):
        s1: dict | None = dict(s)
        for p, q in zip(xl, perm, strict=True):
            s1 = unify(p, q, s1, qvars)
            if s1 is None:
                break
        if s1 is not None:
            s.clear()
            s.update(s1)
            return s
    return None




def open_pattern(terms: Terms, pattern: Term) -> tuple[Term, dict[Var, Var]]:
    """``pattern`` with its ``?x`` variables turned into logical ones for inference;
    also the map from each ``?x`` to its logical stand-in (kept: do not change it)."""
    opened = terms.opened.get(pattern)
    if opened is None:
        qv = [v for v in pattern.vars if type(v) is Var and v.scope == "q"]
        mapping = {v: terms.var("q" + v.name, "c") for v in qv}
        opened = terms.opened[pattern] = (rename(terms, pattern, mapping), mapping)
    return opened


