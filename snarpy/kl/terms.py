"""Terms: the nodes of the KL's network, interned so that one term is one node.

Every well-formed SNePSLOG expression is a term (SNePS 2.8 manual, ch. SNePSLOG):

- ``Atom``: an individual constant or function symbol. Symbols, "strings" and numbers
  all become atoms named by their text, as SNePSLOG coerces them (``"Stu"`` is ``Stu``;
  ``007`` is ``7``).
- ``Var``: a variable. ``?x`` in a query or act is a free (*q*) variable; ``x`` inside
  ``all(x)(...)`` is a bound (*b*) variable. Inference uses two more scopes of its own
  (rule copies and canonical goal variables) that the reader can never produce.
- ``Mol``: a molecular (functional) term ``f(a, {b, c})``. An argument is a term or a
  set of terms (a ``frozenset`` of two or more; ``{a}`` is ``a``).
- ``AndOr(i, j, {P...})``: at least *i* and at most *j* of the P are true. ``~P`` is
  ``andor(0,0){P}``; ``and``, ``or``, ``nand``, ``nor``, ``xor`` are abbreviations.
- ``Thresh(i, j, {P...})``: fewer than *i* or more than *j* are true (``iff``, ``<=>``).
- ``Entail(need, {A...}, {C...})``: if any *need* of the A are true, so are all the C
  (``=>`` and ``v=>`` are need 1, ``&=>`` is need = |A|, ``i=>`` is need i).
- ``All((x, ...), body)``: the universally quantified proposition.

Terms are built only through a ``Terms`` table (one per KL), which interns them: the
same expression always gives the same Python object, so ``is`` and ``==`` agree and a
term's hash is its identity. A term also carries its belief state (``hyp``, ``origins``,
``believed``), owned by ``snarpy.kl.beliefs``: that is what keeps asserting and retracting
the same ground atom cheap and memory-flat.

Kinds. Every term has one of the paper's four kinds: proposition, act, policy, thing.
A functor registered as a *frame* (``FRAMES``: ActPlan, ifdo, snsequence, withsome, ...)
gives its terms a kind and gives its arguments kinds by position: the first argument
of ``ActPlan`` is an act, ``ifdo(...)`` is a policy, the first argument of ``ifdo`` is a
proposition. Connectives are propositions and so are their arguments. Anything asserted
or asked becomes a proposition (or stays a policy). Everything else is a thing until a
position or a use says otherwise; a kind, once set to other than thing, is kept.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from snarpy.kl.frames import ACT as ACT  # re-exported: the kinds are part of terms
from snarpy.kl.frames import FRAMES, KINDS, PROPOSITION, THING
from snarpy.kl.frames import POLICY as POLICY
from snarpy.kl.names import KEYWORDS as KEYWORDS  # re-exported: the reader's words
from snarpy.kl.names import SYMBOL_CHARS as SYMBOL_CHARS
from snarpy.kl.names import atom_text
from snarpy.kl.names import number_name as number_name


class Term:
    """A node. Built only by a ``Terms`` table; compare with ``is``."""

    __slots__ = (
        "kind", "vars", "_text", "hyp", "origins", "believed", "_neg", "_rules", "_keys",
        "wff", "__weakref__",
    )

    def _init(self, kind: str, vars_: tuple) -> None:
        self.kind = kind
        self.vars = vars_  # free variables, in order of first occurrence
        self._text = None
        self.hyp = False  # asserted as a hypothesis
        self.origins = None  # list of frozensets of hypotheses it was derived from
        self.believed = False
        self._neg = None  # the interned ~self, once built
        self._rules = None  # compiled clauses, once this is used as a rule
        self._keys = None  # belief-index keys, once this is believed
        self.wff = 0  # wffN number (Terms.number), 0 for atoms and open terms so far

    @property
    def ground(self) -> bool:
        """True if the term has no free variables."""
        return not self.vars

    def __repr__(self) -> str:
        return text(self)

    __str__ = __repr__


class Atom(Term):
    """An individual constant or function symbol, named by its text."""

    __slots__ = ("name",)


class Var(Term):
    """A variable. ``scope`` is ``q`` (``?x``), ``b`` (bound by ``all``) or internal.

    ``logical`` is True for the variables inference binds: canonical goal variables
    (scope ``c``) and rule copies (scope ``r<n>``). To inference, ``?x`` inside an
    asserted term (an act such as ``withsome(?x, ...)``) is a constant.
    """

    __slots__ = ("name", "scope", "logical")


class Mol(Term):
    """A molecular term ``functor(args...)``; an arg is a Term or a frozenset of Terms."""

    __slots__ = ("functor", "args")


class AndOr(Term):
    """``andor(min, max){args}``: at least ``min``, at most ``max`` of ``args`` are true."""

    __slots__ = ("min", "max", "args")


class Thresh(Term):
    """``thresh(min, max){args}``: fewer than ``min`` or more than ``max`` are true."""

    __slots__ = ("min", "max", "args")


class Entail(Term):
    """``{ants} need=> {csqs}``: any ``need`` of ``ants`` true makes every csq true."""

    __slots__ = ("need", "ants", "csqs")


class All(Term):
    """``all(bound...)(body)``."""

    __slots__ = ("bound", "body")


class NExists(Term):
    """``nexists(min,max,total)(bound...)({ants}: {csqs})``: of the ``total`` things
    satisfying every ant, at least ``min`` and at most ``max`` also satisfy every csq.
    A number may be None (written ``_``: not said)."""

    __slots__ = ("min", "max", "total", "bound", "ants", "csqs")


Arg = Term | frozenset


def is_negation(t: Term) -> bool:
    """True for ``~P``, i.e. ``andor(0,0){P}`` with one argument."""
    return type(t) is AndOr and t.max == 0 and len(t.args) == 1


def negated(t: Term) -> Term:
    """P for ``~P`` (call only when ``is_negation(t)``)."""
    return next(iter(t.args))


def _collect_vars(parts: Iterable, out: dict) -> None:
    for p in parts:
        if type(p) is frozenset:
            _collect_vars(p, out)
        elif type(p) is Var:
            out[p] = None
        else:
            for v in p.vars:
                out[v] = None


class Terms:
    """The intern table of one KL: build every term through it.

    ``frames`` maps functor names to (kind, argument kinds), initially ``FRAMES``; the
    acting layer may add its own with ``register_frame``.
    """

    def __init__(self) -> None:
        self._table: dict[tuple, Term] = {}
        self.numbered: list[Term] = []  # wff1, wff2, ... in the order they were built
        #: While True (the reader is reading), closed compound terms are numbered as
        #: they are built; terms inference builds get a number when first believed.
        self.numbering = False
        self.frames: dict[str, tuple[str, tuple]] = dict(FRAMES)
        #: Renamings asked for again and again (an act's query, each step), kept: a
        #: term's canonical goal form, and a query with its ?x turned logical.
        self.canonical: dict[Term, Term] = {}
        self.opened: dict[Term, tuple[Term, dict]] = {}

    def __len__(self) -> int:
        return len(self._table)

    def number(self, t: Term) -> int:
        """Give ``t`` the next ``wffN`` number if it has none (SNePS numbers every closed
        molecular node as it is built, inner ones first); returns its number."""
        if not t.wff:
            self.numbered.append(t)
            t.wff = len(self.numbered)
        return t.wff

    def numbered_term(self, n: int) -> Term | None:
        """The term numbered ``wffN``, or None."""
        return self.numbered[n - 1] if 0 < n <= len(self.numbered) else None

    def __iter__(self) -> Iterator[Term]:
        """Every term built so far, oldest first."""
        return iter(self._table.values())

    def register_frame(self, functor: str, kind: str, arg_kinds: tuple = ()) -> None:
        """Say that terms ``functor(...)`` are of ``kind`` and their args of ``arg_kinds``."""
        if kind not in KINDS:
            raise ValueError(f"unknown kind {kind!r}")
        self.frames[functor] = (kind, tuple(arg_kinds))

    # -- constructors -------------------------------------------------------------
    def atom(self, name: str) -> Atom:
        """The atom named ``name`` (a symbol, a string's contents, or a number's text)."""
        key = ("a", name)
        t = self._table.get(key)
        if t is None:
            t = Atom()
            t._init(THING, ())
            t.name = name
            self._table[key] = t
        return t

    def var(self, name: str, scope: str = "q") -> Var:
        """The variable ``name`` in ``scope`` (``q`` for ``?x``, ``b`` for ``all(x)``)."""
        key = ("v", name, scope)
        t = self._table.get(key)
        if t is None:
            t = Var()
            t.name = name
            t.scope = scope
            t.logical = scope == "c" or scope[0] == "r"
            t._init(THING, (t,))
            t.vars = (t,)
            self._table[key] = t
        return t

    def mol(self, functor: Term | str, args: Iterable) -> Mol:
        """The molecular term ``functor(args)``; set arguments may be any iterable set."""
        if type(functor) is str:
            functor = self.atom(functor)
        norm = []
        for a in args:
            if isinstance(a, (set, frozenset)):
                a = frozenset(a)
                if len(a) == 1:
                    a = next(iter(a))
            norm.append(a)
        targs = tuple(norm)
        key = ("m", functor, targs)
        t = self._table.get(key)
        if t is None:
            t = Mol()
            t.functor = functor
            t.args = targs
            seen: dict = {}
            _collect_vars((functor,) + targs, seen)
            t._init(THING, tuple(seen))
            self._table[key] = t
            if self.numbering and not t.vars:
                self.number(t)
            if type(functor) is Atom:
                frame = self.frames.get(functor.name)
                if frame is not None:
                    t.kind = frame[0]
                    self._kind_args(targs, frame[1])
        return t

    def ground_mol(self, functor: Atom, args: tuple) -> Mol:
        """``mol`` for a tuple of atoms (no sets, no variables): the reader's fast path."""
        key = ("m", functor, args)
        t = self._table.get(key)
        if t is None:
            t = Mol()
            t.functor = functor
            t.args = args
            t._init(THING, ())
            self._table[key] = t
            if self.numbering:
                self.number(t)
            frame = self.frames.get(functor.name)
            if frame is not None:
                t.kind = frame[0]
                self._kind_args(args, frame[1])
        return t

    def _kind_args(self, args: tuple, kinds: tuple) -> None:
        last = None
        for i, a in enumerate(args):
            if i < len(kinds) and kinds[i] is not ...:
                k = kinds[i]
                last = k
            elif kinds and kinds[-1] is ...:
                k = last
            else:
                k = None
            if k is not None:
                for x in a if type(a) is frozenset else (a,):
                    set_kind(x, k)

    def _connective(self, cls: type, key: tuple, fields: dict, parts: Iterable) -> Term:
        t = self._table.get(key)
        if t is None:
            t = cls()
            for name, value in fields.items():
                setattr(t, name, value)
            seen: dict = {}
            _collect_vars(parts, seen)
            t._init(PROPOSITION, tuple(seen))
            for p in parts:
                for x in p if type(p) is frozenset else (p,):
                    set_kind(x, PROPOSITION)
            self._table[key] = t
            if self.numbering and not t.vars:
                self.number(t)
        return t

    def andor(self, lo: int, hi: int, args: Iterable[Term]) -> AndOr:
        """``andor(lo,hi){args}``."""
        fs = frozenset(args)
        t = self._connective(
            AndOr, ("andor", lo, hi, fs), {"min": lo, "max": hi, "args": fs}, (fs,)
        )
        if hi == 0 and len(fs) == 1:
            next(iter(fs))._neg = t  # however ~P was built, P knows it
        return t

    def thresh(self, lo: int, hi: int, args: Iterable[Term]) -> Thresh:
        """``thresh(lo,hi){args}``."""
        fs = frozenset(args)
        return self._connective(
            Thresh, ("thresh", lo, hi, fs), {"min": lo, "max": hi, "args": fs}, (fs,)
        )

    def entail(self, need: int, ants: Iterable[Term], csqs: Iterable[Term]) -> Entail:
        """``{ants} need=> {csqs}``."""
        a, c = frozenset(ants), frozenset(csqs)
        return self._connective(
            Entail, ("entail", need, a, c), {"need": need, "ants": a, "csqs": c}, (a, c)
        )

    def all(self, bound: Iterable[Var], body: Term) -> All:
        """``all(bound)(body)``; the free variables exclude ``bound``."""
        bound = tuple(bound)
        key = ("all", bound, body)
        t = self._table.get(key)
        if t is None:
            t = All()
            t.bound = bound
            t.body = body
            t._init(PROPOSITION, tuple(v for v in body.vars if v not in bound))
            set_kind(body, PROPOSITION)
            self._table[key] = t
            if self.numbering and not t.vars:
                self.number(t)
        return t

    def nexists(self, lo: int | None, hi: int | None, total: int | None,
                bound: Iterable[Var], ants: Iterable[Term], csqs: Iterable[Term]) -> NExists:
        """``nexists(lo,hi,total)(bound)({ants}: {csqs})``; None is ``_``."""
        bound, a, c = tuple(bound), frozenset(ants), frozenset(csqs)
        key = ("nexists", lo, hi, total, bound, a, c)
        t = self._table.get(key)
        if t is None:
            t = NExists()
            t.min, t.max, t.total, t.bound, t.ants, t.csqs = lo, hi, total, bound, a, c
            seen: dict = {}
            _collect_vars((a, c), seen)
            t._init(PROPOSITION, tuple(v for v in seen if v not in bound))
            for x in (*a, *c):
                set_kind(x, PROPOSITION)
            self._table[key] = t
            if self.numbering and not t.vars:
                self.number(t)
        return t

    def neg(self, t: Term) -> AndOr:
        """``~t``, cached on ``t`` so that looking up a negation costs nothing."""
        n = t._neg
        if n is None:
            n = t._neg = self.andor(0, 0, (t,))
        return n

    def complement(self, t: Term) -> Term:
        """``P`` for ``~P``, else ``~t``: the literal that contradicts ``t``."""
        return negated(t) if is_negation(t) else self.neg(t)

    # -- rebuilding ---------------------------------------------------------------
    def rebuild(self, t: Term, parts: list) -> Term:
        """A term of the same form as ``t`` with its parts replaced (see ``parts``)."""
        c = type(t)
        if c is Mol:
            return self.mol(parts[0], parts[1:])
        if c is AndOr:
            return self.andor(t.min, t.max, parts[0])
        if c is Thresh:
            return self.thresh(t.min, t.max, parts[0])
        if c is Entail:
            return self.entail(t.need, parts[0], parts[1])
        if c is All:
            return self.all(t.bound, parts[0])
        if c is NExists:
            return self.nexists(t.min, t.max, t.total, t.bound, parts[0], parts[1])
        return t


def parts(t: Term) -> list:
    """The replaceable parts of a compound term, in the order ``Terms.rebuild`` takes."""
    c = type(t)
    if c is Mol:
        return [t.functor, *t.args]
    if c is AndOr or c is Thresh:
        return [t.args]
    if c is Entail or c is NExists:
        return [t.ants, t.csqs]
    if c is All:
        return [t.body]
    return []


def set_kind(t: Term, kind: str) -> None:
    """Give ``t`` a kind if it has none yet (thing); a known kind is kept."""
    if t.kind == THING and type(t) is not Var:
        t.kind = kind


# -- printing ---------------------------------------------------------------------
def _set_text(s: Iterable[Term]) -> str:
    return "{" + ",".join(sorted(text(x) for x in s)) + "}"


def _arg_text(a: Arg) -> str:
    return _set_text(a) if type(a) is frozenset else text(a)


def _side_text(s: frozenset) -> str:
    if len(s) == 1:
        x = next(iter(s))
        return f"({text(x)})" if type(x) is Entail else text(x)
    return _set_text(s)


def text(t: Term) -> str:
    """The SNePSLOG text of ``t``; reading it back gives the same term (cached)."""
    s = t._text
    if s is not None:
        return s
    c = type(t)
    if c is Atom:
        s = atom_text(t.name)
    elif c is Var:
        s = t.name if t.scope == "b" else "?" + t.name
    elif c is Mol:
        s = text(t.functor) + "(" + ",".join(_arg_text(a) for a in t.args) + ")"
    elif c is AndOr:
        n, lo, hi = len(t.args), t.min, t.max
        if lo == hi == 0 and n == 1:
            x = negated(t)
            inner = text(x)
            s = f"~({inner})" if type(x) is Entail else "~" + inner
        else:
            body = _set_text(t.args)
            if lo == hi == 0:
                s = "nor" + body
            elif lo == hi == n:
                s = "and" + body
            elif lo == 1 and hi == n:
                s = "or" + body
            elif lo == 0 and hi == n - 1:
                s = "nand" + body
            elif lo == hi == 1:
                s = "xor" + body
            else:
                s = f"andor({lo},{hi})" + body
    elif c is Thresh:
        n = len(t.args)
        body = _set_text(t.args)
        s = "iff" + body if (t.min == 1 and t.max == n - 1) else f"thresh({t.min},{t.max})" + body
    elif c is Entail:
        n = len(t.ants)
        if t.need == 1 and n == 1:
            op = "=>"
        elif t.need == 1:
            op = "v=>"
        elif t.need == n:
            op = "&=>"
        else:
            op = f"{t.need}=>"
        s = f"{_side_text(t.ants)} {op} {_side_text(t.csqs)}"
    elif c is All:
        s = "all(" + ",".join(v.name for v in t.bound) + ")(" + text(t.body) + ")"
    elif c is NExists:
        nums = ",".join("_" if x is None else str(x) for x in (t.min, t.max, t.total))
        s = (f"nexists({nums})(" + ",".join(v.name for v in t.bound) + ")("
             f"{_set_text(t.ants)}: {_set_text(t.csqs)})")
    else:  # pragma: no cover - every term class is above
        raise TypeError(t)
    t._text = s
    return s
