"""The SNePSLOG commands a KL knows by default, and the replies commands return.

A command is a row in ``KL.commands``: how the reader reads its argument and the
function that runs it (``Command``). The acting layer adds ``perform`` and PMLa adds
``load-pmla`` the same way, with ``KL.register_command``. Choices where SNePS 2.8 leaves
room are listed in ``snarpy.kl.kb``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from snarpy.errors import SnarpyError
from snarpy.kl.matching import match, open_pattern, substitute
from snarpy.kl.revision import MODES, ORDERS, TIES
from snarpy.kl.syntax import Statement
from snarpy.kl.terms import PROPOSITION, All, Atom, Mol, Term, Var, text

if TYPE_CHECKING:
    from snarpy.kl.kb import KL


class Reply:
    """One line of output. ``kind``: asserted, derived, answer, info, note, contradiction.

    ``text`` is the line; for a reply about a term it defaults to the term's SNePSLOG
    text, made only when asked for (a large load makes many replies nobody reads)."""

    __slots__ = ("kind", "_text", "term", "bindings")

    def __init__(self, kind: str, text_: str | None = None, term: Term | None = None,
                 bindings: dict | None = None):
        self.kind, self._text, self.term, self.bindings = kind, text_, term, bindings

    @property
    def text(self) -> str:
        if self._text is None:
            self._text = text(self.term) if self.term is not None else ""
        return self._text

    def __str__(self) -> str:
        return self.text

    def __repr__(self) -> str:
        return f"Reply({self.kind!r}, {self.text!r})"


@dataclass
class Command:
    """A SNePSLOG command: how its argument is read (``arg``) and what runs it.

    ``arg`` is ``none``, ``line`` (rest of the line as ``st.text``), ``term`` (one wff as
    ``st.term``), ``terms`` (an optional term set as ``st.arg``) or ``file``.
    ``run(kl, st)`` returns the replies to print."""

    arg: str
    run: Callable[[KL, Statement], list[Reply]]
    help: str = ""


class CommandSpecs:
    """What the reader needs from the command table: name -> how its argument reads."""

    def __init__(self, commands: dict[str, Command]):
        self._c = commands

    def __contains__(self, name: str) -> bool:
        return name in self._c

    def __getitem__(self, name: str) -> str:
        return self._c[name].arg



def _clearkb(kl: KL, st: Statement) -> list[Reply]:
    kl.clear()
    return [Reply("info", "Knowledge Base Cleared")]


def _set_mode(n: int):
    def run(kl: KL, st: Statement) -> list[Reply]:
        kl.clear()
        kl.frames_defined.clear()
        kl.mode = n
        if n == 3:  # as SNePS 2.8's set-mode-3: automatic belief revision, ties auto
            kl.revision.mode, kl.revision.tie = "auto", "auto"
        if st.text.strip().lower() == "t":
            return []
        return [Reply("info", f"Net reset; SNePSLOG mode {n} (all modes are one here)")]

    return run


def _define_frame(kl: KL, st: Statement) -> list[Reply]:
    m = re.match(r'\s*(\S+)\s*(\([^)]*\))?\s*("(?:[^"\\]|\\.)*")?\s*$', st.text)
    if not m or not m.group(2):
        raise SnarpyError(
            f"{st.source}:{st.line}: define-frame needs a name and a relation list, "
            f"e.g. define-frame say (action object1 object2)"
        )
    gloss = m.group(3)[1:-1] if m.group(3) else ""
    kl.frames_defined[m.group(1)] = (m.group(2), gloss)
    return []


def _list_asserted(kl: KL, st: Statement) -> list[Reply]:
    show = kl.labelled if kl.labels else text
    return [Reply("info", show(t), t) for t in list(kl.beliefs.believed)]


def _list_wffs(kl: KL, st: Statement) -> list[Reply]:
    seen = dict.fromkeys(kl.beliefs.believed)
    seen.update(dict.fromkeys(kl.beliefs.touched))
    return [Reply("info", kl.labelled(t), t) for t in seen if t.kind == PROPOSITION]


def _matching_closed(kl: KL, st: Statement) -> list[Term]:
    pats = list(st.arg) if st.arg else None
    out = []
    for t in list(kl.terms):
        if type(t) in (Atom, Var) or t.vars:
            continue
        if pats is None or any(kl.match(p, t) for p in pats):
            out.append(t)
    return out


def _describe(kl: KL, t: Term) -> str:
    if type(t) is Mol and type(t.functor) is Atom and t.functor.name in kl.frames_defined:
        rels, gloss = kl.frames_defined[t.functor.name]
        if gloss:
            names = rels.strip("()").split()[1:]
            out = gloss
            for rel, arg in zip(names, t.args, strict=False):
                if type(arg) is frozenset:
                    filler = " and ".join(sorted(_describe(kl, x) for x in arg))
                else:
                    filler = _describe(kl, arg)
                out = out.replace(f"[{rel}]", filler)
            return out[:1].upper() + out[1:] if t.kind == PROPOSITION else out
    return text(t)


def _describe_terms(kl: KL, st: Statement) -> list[Reply]:
    return [Reply("info", f"{kl.wff_name(t)}: {_describe(kl, t)}", t)
            for t in _matching_closed(kl, st) if type(t) is not All]


def _list_terms(kl: KL, st: Statement) -> list[Reply]:
    return [Reply("info", kl.labelled(t), t) for t in _matching_closed(kl, st)]



def _show(kl: KL, st: Statement) -> list[Reply]:
    pats = list(st.arg) if st.arg else None
    roots = None if pats is None else _matching_closed(kl, st)
    return [Reply("info", kl.to_dot(roots))]


def _load(kl: KL, st: Statement) -> list[Reply]:
    kl.loading(Path(st.arg))
    replies = kl.run(st.body)
    return [r for r in replies if r.kind in ("contradiction", "note")]


def _ask(polarity: str):
    def run(kl: KL, st: Statement) -> list[Reply]:
        pos, neg = kl.answers(st.term)
        return [Reply("answer", term=a) for a in (pos if polarity == "+" else neg)]

    return run


def _askwh(polarity: str):
    def run(kl: KL, st: Statement) -> list[Reply]:
        t = st.term
        opened, mapping = open_pattern(kl.terms, t)
        pos, neg = kl.answers(t)
        target = opened if polarity == "+" else kl.terms.complement(opened)
        out = []
        for a in pos if polarity == "+" else neg:
            for s in match(target, a, {})[:1]:
                b = {q: substitute(kl.terms, c, s) for q, c in mapping.items()}
                words = ", ".join(f"{text(q)} = {text(v)}" for q, v in b.items())
                out.append(Reply("answer", "{" + words + "}", a, b))
        return out

    return run


def _no_acting(kl: KL, st: Statement) -> list[Reply]:
    raise SnarpyError(f"{st.source}:{st.line}: perform needs the acting layer, "
                      "which is not loaded in this KL")


def _revision(what: str, allowed: tuple):
    def run(kl: KL, st: Statement) -> list[Reply]:
        value = st.text.strip().lower()
        if not value:  # as in SNePS: say what it is now
            return [Reply("info", f"{st.command}: {getattr(kl.revision, what)}")]
        try:
            kl.revision.set(what, value, allowed)
        except SnarpyError as e:
            raise SnarpyError(f"{st.source}:{st.line}: {st.command}: {e}") from None
        return []

    return run


def _labels(on: bool):
    def run(kl: KL, st: Statement) -> list[Reply]:
        kl.labels = on
        return []

    return run


def _accepted(kl: KL, st: Statement) -> list[Reply]:
    return []


def _clear_infer(kl: KL, st: Statement) -> list[Reply]:
    # Tables live for one query here, so there is nothing left over to clear.
    return []


DEFAULT_COMMANDS: dict[str, Command] = {
    "clearkb": Command("none", _clearkb, "empty the knowledge base"),
    "resetnet": Command("line", _clearkb, "empty the knowledge base (SNePSUL's name)"),
    "set-mode-1": Command("line", _set_mode(1), "clear the KB (mode 1)"),
    "set-mode-2": Command("line", _set_mode(2), "clear the KB (mode 2)"),
    "set-mode-3": Command("line", _set_mode(3), "clear the KB (mode 3)"),
    "define-frame": Command("line", _define_frame, "record a frame and its gloss"),
    "list-asserted-wffs": Command("line", _list_asserted, "list believed propositions"),
    "list-wffs": Command("none", _list_wffs, "list propositions, believed ones with !"),
    "list-terms": Command("terms", _list_terms, "list closed functional terms"),
    "describe-terms": Command("terms", _describe_terms, "describe terms by their frames"),
    "clear-infer": Command("none", _clear_infer, "forget inference tables"),
    "load": Command("file", _load, "run a SNePSLOG file silently"),
    "ask": Command("term", _ask("+"), "infer and print positive instances"),
    "askifnot": Command("term", _ask("-"), "infer and print negative instances"),
    "askwh": Command("term", _askwh("+"), "infer and print substitutions"),
    "askwhnot": Command("term", _askwh("-"), "substitutions for negative instances"),
    "perform": Command("term", _no_acting, "perform an act (acting layer)"),
    "show": Command("terms", _show, "the network as Graphviz dot text"),
}
DEFAULT_COMMANDS["normal"] = Command("line", _labels(True), "print replies labelled wffN!:")
DEFAULT_COMMANDS["expert"] = Command("line", _labels(True), "print replies labelled wffN!:")
DEFAULT_COMMANDS["unlabeled"] = Command("line", _labels(False), "print replies unlabelled")
DEFAULT_COMMANDS["br-mode"] = Command("line", _revision("mode", MODES),
                                      "belief revision: auto, manual (off: report only)")
DEFAULT_COMMANDS["set-order"] = Command("line", _revision("order", ORDERS),
                                        "entrenchment: null-order, explicit, source, fluent")
DEFAULT_COMMANDS["br-tie-mode"] = Command("line", _revision("tie", TIES),
                                          "entrenchment ties: auto or manual")
for _name in ("trace", "untrace", "copyright"):
    DEFAULT_COMMANDS[_name] = Command("line", _accepted, "accepted; has no effect here")
