"""Issue 11 item 3, the ``fluent`` order: a hypothesis whose predicate is a fluent is less
entrenched than one whose is not. The acceptance case is SNePS 2's demo ``agents``,
which SNePS 2.8 runs here (the test runs it) and this KL runs with its Lisp block done
in Python: ``*fluents*`` is ``kl.revision.fluents``, the ``turn`` act a Python function.
"""

from __future__ import annotations

import re

from sneps28 import demo, norm, sneps_replies

from snarpy.kl import KL
from snarpy.kl.acting import install


def _sneps_lists() -> list[list[str]]:
    """SNePS 2.8's replies to each ``list-asserted-wffs`` of agents.snlog."""
    lists = [w for st, w in sneps_replies(demo("agents.snlog")) if st == "list-asserted-wffs"]
    # SNePS writes nexists(...)(d)[{A}:{C}]; this reader reads nexists(...)(d)({A}: {C})
    return [sorted(norm(re.sub(r"\)\[(.*)\]$", r")(\1)", w)) for w in ws) for ws in lists]


def _ours(fluents: set[str], order: str = "fluent") -> tuple[list[list[str]], list[str]]:
    kl = KL()
    install(kl)
    kl.revision.fluents = fluents
    turned: list[str] = []
    kl.acting.define("turn", lambda _kl, d: turned.append(str(d)))
    text = re.sub(r"\^\^.*?\^\^", "", demo("agents.snlog").read_text(), flags=re.S)
    text = text.replace("set-order fluent", f"set-order {order}")
    lists, current = [], None
    for st in kl.reader.program(text):
        replies = kl.run([st])
        if st.kind == "cmd" and st.command == "list-asserted-wffs":
            current = sorted(norm(r.text) for r in replies)
            lists.append(current)
    return lists, turned


def test_agents_ends_with_sneps_beliefs_the_fluent_dropped():
    sneps = _sneps_lists()
    ours, turned = _ours({"Facing"})
    assert turned == ["south"]
    # After turning south: SNePS 2.8 and this KL both drop Facing(west), the fluent, and
    # keep the non-fluent rules and directions.
    assert ours[1] == sneps[1]
    assert "facing(south)" in ours[1] and "~facing(west)" in ours[1]  # norm: lower case
    # Before it: SNePS 2.8's forward inference from believe(Facing(west)) gives
    # ~Facing(south) and ~Facing(east) only; here nexists(_,1,_) gives ~Facing(north) too.
    assert sorted(set(ours[0]) - set(sneps[0])) == ["~facing(north)"]
    assert set(sneps[0]) <= set(ours[0])


def test_without_fluents_the_order_has_nothing_to_go_on():
    ours, _ = _ours(set())
    assert ours[1] != _sneps_lists()[1]  # some other hypothesis is the culprit
    kl = KL()
    kl.tell("set-order fluent")
    assert kl.revision.order == "fluent"
