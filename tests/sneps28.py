"""Running SNePSLOG the way the SNePS 2.8 comparisons need: the answers of each query.

The expected answers in ``tests/kl/test_kl_sneps28_*.py`` were produced by SNePS 2.8 itself
(SBCL, the vendor snapshot), written here in this KL's spelling (SNePS prints symbols in
upper case: its ``P(A)`` is ``p(a)``). ``sneps_replies`` runs SNePS 2.8 on a file here and
now (``sneps28_run.lisp``, on the core ``snarpy sneps-build`` makes); the demo tests and
the README's table compare with it. ``python tests/sneps28.py`` prints the table's numbers;
``python tests/sneps28.py FILE`` what SNePS 2.8 replies to each statement of FILE (how the
recorded answers were produced).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from support import require

from snarpy.kl import KL

QUERY_COMMANDS = {"ask", "askifnot", "askwh", "askwhnot"}


def answers(text: str, kl: KL | None = None) -> list[set[str]]:
    """Run ``text``; for each query in it (``?``, ``ask``...), the set of its answers."""
    kl = kl if kl is not None else KL()
    out = []
    for st in kl.reader.program(text):
        replies = kl.run([st])
        if (st.kind == "wff" and st.punct in ("?", "??")) or (
                st.kind == "cmd" and st.command in QUERY_COMMANDS):
            out.append({r.text for r in replies if r.kind == "answer"})
    return out


def demo(name: str) -> Path:
    """SNePS 2.8's own SNePSLOG demo ``name`` (under ``$SNEPS_HOME/demo/snepslog``)."""
    home = os.environ.get("SNEPS_HOME")
    path = Path(home or "/nonexistent") / "demo" / "snepslog" / name
    require(path.is_file(), "SNePS 2.8's demos (SNEPS_HOME)",
            "tar xzf vendor/SNePS2-*.tar.gz and set SNEPS_HOME to its SNePS2 folder")
    return path


# -- SNePS 2.8 itself -------------------------------------------------------------------
RUN_LISP = Path(__file__).resolve().with_name("sneps28_run.lisp")
_PROMPT = re.compile(r"(?m)^\*?: ")
_ANSWER = re.compile(r"^  WFF\d+!?:  (.*?)(?:  \{<.*)?\s*$")
_ASK = re.compile(r"^(ask|askwh|askifnot|askwhnot)\b")
_ERROR = "snarpy: SNePS error: "


def sneps_transcript(path: Path) -> str:
    """What SNePS 2.8 prints running ``path`` (``sneps28_run.lisp``: each statement
    echoed before its reply, as its ``demo`` command shows them)."""
    require(shutil.which("sbcl") is not None, "SBCL (Common Lisp)", "apt-get install sbcl")
    from snarpy import sneps

    done = subprocess.run([sneps.sbcl(), "--core", str(sneps.build()), "--script",
                           str(RUN_LISP), str(path)], capture_output=True, text=True,
                          encoding="latin-1", timeout=300, stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def sneps_replies(path: Path) -> list[tuple[str, list[str]]]:
    """Each statement SNePS 2.8 read in ``path`` (its text, comments left out) with the
    wffs it printed in reply (``WFFn!:`` lines, without labels and supports), in order;
    one it refused (its error message) has none."""
    found = []
    for chunk in _PROMPT.split(sneps_transcript(path))[1:]:
        echo, error, _ = chunk.partition(_ERROR)
        lines = echo.splitlines()
        answers = [m.group(1) for x in lines if not error and (m := _ANSWER.match(x))]
        text = []
        for x in lines:  # the statement: what the reader echoed, up to the reply
            if not x.strip() and text or _ANSWER.match(x):
                break
            if x.strip() and not x.lstrip().startswith(";"):
                text.append(x.strip())
        found.append((" ".join(text), answers))
    return found


def sneps_queries(path: Path) -> list[tuple[str, list[str]]]:
    """The queries among ``sneps_replies(path)`` (``...?``, ``ask ...``)."""
    return [(st, a) for st, a in sneps_replies(path) if st.endswith("?") or _ASK.match(st)]


# -- this KL against SNePS 2.8 on SNePS's own demos ----------------------------------------
#: SNePS 2's SNePSLOG demos this KL refuses as a whole, and why (the README says so too)
REFUSED = {
    "example1.snlog": "no end punctuation: SNePS 2.8 refuses each of its statements too",
    "freeman.snlog": "no end punctuation: SNePS 2.8 refuses each of its statements too",
    "chap4.snlog": "Lisp (^^ ... ^^): primitive acts are Python here",
    "agents.snlog": "Lisp (^^ ... ^^): primitive acts are Python here",
}
_NORM = KL()


def norm(answer: str) -> str:
    """An answer (SNePS's upper case, ``|1|`` escapes, ``WFFn!:`` labels, or ours) in
    this KL's spelling; a quantifier's variables sorted (SNePS lists them its own way)."""
    bare = re.sub(r"^wff\d+!?:\s*", "", answer.strip().lower()).replace("|", "")
    bare = re.sub(r"\ball\(([\w, ]+)\)",
                  lambda m: f"all({','.join(sorted(m.group(1).replace(' ', '').split(',')))})",
                  bare)
    return str(_NORM.parse(bare))


def demos() -> list[str]:
    """The names of SNePS 2's SNePSLOG demos (``$SNEPS_HOME/demo/snepslog/*.snlog``)."""
    return sorted(p.name for p in demo("socrates.snlog").parent.glob("*.snlog"))


def our_answers(name: str) -> dict[int, list[str]]:
    """Each query of the demo ``name`` run here (by line) with its answers, sorted."""
    from snarpy.kl.acting import install

    kl = KL()
    install(kl)
    out = {}
    for st in kl.reader.file(demo(name)):
        replies = kl.run([st])
        if (st.kind == "wff" and st.punct in ("?", "??")) or (
                st.kind == "cmd" and st.command in QUERY_COMMANDS):
            out[st.line] = sorted({norm(r.text) for r in replies if r.kind == "answer"})
    return out


def compare(name: str) -> dict[int, tuple[list[str], list[str]]]:
    """Each query of the demo ``name`` (by line): (this KL's answers, SNePS 2.8's)."""
    ours = our_answers(name)
    theirs = sneps_queries(demo(name))
    assert len(theirs) == len(ours), (name, sorted(ours), [q for q, _ in theirs])
    return {line: (ours[line], sorted({norm(a) for a in answers}))
            for line, (_, answers) in zip(sorted(ours), theirs, strict=True)}


def table() -> dict[str, tuple[int, int]]:
    """Per demo that runs in both: (queries, agreeing)."""
    out = {}
    for name in demos():
        if name not in REFUSED:
            pairs = compare(name).values()
            out[name] = (len(pairs), sum(a == b for a, b in pairs))
    return out


def main(argv: list[str]) -> None:
    """``python tests/sneps28.py [FILE]``: the README table's numbers, or SNePS 2.8's
    replies to each statement of FILE."""
    if argv:
        for st, wffs in sneps_replies(Path(argv[0])):
            print(f": {st}" + "".join(f"\n    {w}" for w in wffs))
        return
    rows = table()
    for name, (queries, agreeing) in rows.items():
        print(f"{name:24} {queries:3} queries, {agreeing:3} agreeing")
    print(f"in all: {sum(q for q, _ in rows.values())} queries in "
          f"{sum(q > 0 for q, _ in rows.values())} demos, "
          f"{sum(a for _, a in rows.values())} agreeing")


if __name__ == "__main__":
    main(sys.argv[1:])
