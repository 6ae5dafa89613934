"""Issue 11 item 5: rule introduction. Asking ``A => C?`` derives the rule when C follows
from A. Expected answers are SNePS 2.8's on its demos ruleintro and theorems, except
where SNePS 2.8 stops short (said so at each such case)."""

from __future__ import annotations

from sneps28 import answers

from snarpy.kl import KL


def test_entailment_introduction_as_in_ruleintro():
    # SNePS 2.8 answers ROBIN() => ANIMAL() and leaves nothing else believed.
    kl = KL()
    assert answers("robin() => bird().\nbird() => animal().\nrobin() => animal()?\n",
                   kl) == [{"robin() => animal()"}]
    assert kl.ask("animal()") == [] and not kl.believes("robin()")  # assumption gone
    assert kl.supports(kl.parse("robin() => animal()")) == [frozenset(
        {kl.parse("robin() => bird()"), kl.parse("bird() => animal()")})]


def test_an_or_entailment_needs_every_antecedent_to_lead_there():
    # SNePS 2.8 (ruleintro, "This should not work"): no answer.
    text = "robin() => bird().\nbird() => animal().\n{robin(),sparrow()} v=> {animal()}?\n"
    assert answers(text) == [set()]
    # Both antecedents lead there. SNePS 2.8 gives no answer; its demo says "This should
    # work, but the code doesn't support it": here it works.
    both = ("robin() => bird().\nsparrow() => bird().\nbird() => animal().\n"
            "{robin(),sparrow()} v=> {animal()}?\n")
    assert answers(both) == [{"{robin(),sparrow()} v=> animal()"}]


def test_and_entailment_introduction_as_in_ruleintro():
    text = ("robin() => bird().\nnestling() or adult().\n{bird(), adult()} &=> laysEggs().\n"
            "{robin(), ~nestling()} &=> laysEggs()?\n"
            "{robin(), ~nestling()} &=> {laysEggs(), animal()}?\n")
    # SNePS 2.8: {~NESTLING(),ROBIN()} &=> {LAYSEGGS()}; the second has no answer until
    # bird() => animal() is believed.
    assert answers(text) == [{"{robin(),~nestling()} &=> laysEggs()"}, set()]
    more = text.replace("robin() => bird().\n", "robin() => bird().\nbird() => animal().\n")
    assert answers(more)[1] == {"{robin(),~nestling()} &=> {animal(),laysEggs()}"}


def test_theorems_believed_on_no_hypothesis():
    # SNePS 2.8 (theorems): (P and Q) => P, (P and Q) => Q and
    # (P => (Q => R)) => ((Q and P) => R), each {<der,{}>}: derived from nothing.
    kl = KL()
    for rule in ("(p and q) => p", "(p and q) => q", "(p => (q => r)) => ((q and p) => r)"):
        t = kl.parse(rule)
        assert kl.ask(rule + "?") == [str(t)]
        assert kl.supports(t) == [frozenset()]
    assert kl.tell("list-asserted-wffs") == [
        "and{p,q} => p", "and{p,q} => q", "(p => (q => r)) => (and{p,q} => r)"]


def test_what_does_not_follow_is_not_introduced():
    assert answers("p => q.\nq => p?\n") == [set()]
    assert answers("(p or q) => p?\n") == [set()]
