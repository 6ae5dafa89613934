"""Issue 11 item 3: belief revision (SNeBR). Off by default (report, keep both); with
br-mode auto or manual a culprit hypothesis is dropped. Expected answers and final
beliefs are SNePS 2.8's."""

from __future__ import annotations

import io

import pytest
from sneps28 import answers, demo, norm, sneps_replies

from snarpy.errors import SnarpyError
from snarpy.kl import KL
from snarpy.kl.acting import install
from snarpy.kl.repl import repl

TWEETY = "bird(tweety).\nall(x)(bird(x) => flies(x)).\n~flies(tweety).\nflies(tweety)?\n"


def test_off_by_default_both_stay_believed():
    assert answers(TWEETY) == [{"flies(tweety)", "~flies(tweety)"}]


def test_auto_revision_answers_as_sneps():
    # SNePS 2.8 (br-mode auto): flies(tweety)? answers ~FLIES(TWEETY) only.
    kl = KL()
    assert answers("br-mode auto\n" + TWEETY, kl) == [{"~flies(tweety)"}]
    assert kl.revision.dropped == [kl.parse("bird(tweety)")]
    assert not kl.believes("flies(tweety)") and kl.believes("~bird(tweety)")


def test_null_order_ties_as_in_blackbeard3():
    # SNePS 2.8's final beliefs: both rules dropped (their negations believed on the
    # rest), the new belief and the conjunction kept.
    text = ("br-mode auto\nset-order null-order\nbr-tie-mode auto\n"
            "all(x)(Pirate(x) => ~Educated(x)).\nall(x)(Criminal(x) => ~Educated(x)).\n"
            "and{Pirate(Blackbeard), Criminal(Blackbeard)}!\nEducated(Blackbeard).\n")
    kl = KL()
    kl.tell(text)
    assert sorted(kl.tell("list-asserted-wffs")) == [
        "Criminal(Blackbeard)", "Educated(Blackbeard)", "Pirate(Blackbeard)",
        "and{Criminal(Blackbeard),Pirate(Blackbeard)}",
        "~all(x)(Criminal(x) => ~Educated(x))", "~all(x)(Pirate(x) => ~Educated(x))"]


@pytest.mark.parametrize("name", ["meetings.snlog", "sourcedMeetings.snlog"])
def test_explicit_and_source_orders_as_in_the_meetings_demos(name):
    # SNePS 2.8: in(w,?when)? answers IN(W,MORNING) and ~IN(W,AFTERNOON) after revision,
    # having dropped the rule that put the meeting in the afternoon.
    kl = KL()
    found = answers(demo(name).read_text(), kl)
    assert {a.split(":  ")[-1] for a in found[-1]} == {"in(w,morning)", "~in(w,afternoon)"}
    dropped = [str(h) for h in kl.revision.dropped]
    assert dropped in (["all(m)(attends(m,John) => in(m,afternoon))"],
                       ["all(m)(meeting(m) => in(m,afternoon))"])


def test_explicit_order_in_a_small_kb():
    kl = KL()
    kl.tell("br-mode auto\nset-order explicit\np.\np => q.\n~q.\n"
            "IsLessEntrenched(p, {p => q, ~q}).\n")
    assert kl.ask("q") == ["~q"]
    assert kl.revision.dropped == [kl.parse("p")]
    assert kl.believes("~p") and kl.believes("p => q")


def test_manual_revision_asks_a_python_callback():
    kl = KL()
    asked = []

    def choose(candidates, contradiction):
        asked.append([str(h) for h in candidates])
        return candidates[1]

    kl.revision.choose = choose
    kl.revision.decide = lambda contradiction: "r"  # revise by hand
    kl.tell("br-mode manual\n" + TWEETY)
    assert asked == [["bird(tweety)", "all(x)(bird(x) => flies(x))", "~flies(tweety)"]]
    assert kl.believes("bird(tweety)") and not kl.believes("flies(tweety)")


def test_manual_revision_at_the_repl_reads_the_answer():
    out = io.StringIO()
    repl(KL(), inp=io.StringIO("br-mode manual\n" + TWEETY + "r\n3\nlist-asserted-wffs\n"),
         out=out)
    text = out.getvalue()
    assert "Which hypothesis should stop being believed?" in text
    assert "belief revision: dropped ~flies(tweety)" in text
    assert text.rstrip().splitlines()[-3:] == [
        "bird(tweety)", "all(x)(bird(x) => flies(x))", "flies(tweety)"]


def test_bad_settings_say_what_is_allowed():
    with pytest.raises(SnarpyError, match="set-order: order must be one of null-order"):
        KL().tell("set-order by-age")


@pytest.mark.parametrize("name, kept, gone", [
    # SNePS 2.8's final beliefs: answers a, 1, 1 drop both rules; a, 1, 3 only the new
    # belief (one of the choices is enough for both culprit sets).
    ("blackbeard1.snlog", ["Educated(Blackbeard)"],
     ["all(x)(Pirate(x) => ~Educated(x))", "all(x)(Criminal(x) => ~Educated(x))"]),
    ("blackbeard2.snlog", ["all(x)(Pirate(x) => ~Educated(x))",
                           "all(x)(Criminal(x) => ~Educated(x))", "~Educated(Blackbeard)"],
     ["Educated(Blackbeard)"]),
])
def test_manual_answers_written_in_the_file_as_sneps_reads_them(name, kept, gone):
    kl = KL()
    kl.execute(demo(name).read_text())
    assert all(kl.believes(p) for p in kept) and not any(kl.believes(p) for p in gone)


@pytest.mark.parametrize("name", ["blackbeard1.snlog", "blackbeard2.snlog",
                                  "blackbeard3.snlog", "duck.snlog"])
def test_the_revision_demos_end_with_sneps_beliefs(name):
    # SNePS 2.8 runs the demo here too, reading the manual answers from the file as
    # this KL does; its last list-asserted-wffs is the expected one.
    theirs = [w for st, w in sneps_replies(demo(name)) if st == "list-asserted-wffs"][-1]
    kl = KL()
    install(kl)  # duck performs believe(~Isa(duck)): its proposition is never the culprit
    kl.execute(demo(name).read_text())
    kl.labels = False
    assert sorted(map(norm, kl.tell("list-asserted-wffs"))) == sorted(map(norm, theirs))


def test_set_mode_3_revises_automatically_as_in_sneps():
    kl = KL()
    kl.tell("set-mode-3")
    assert (kl.revision.mode, kl.revision.tie) == ("auto", "auto")
    assert kl.tell("br-mode") == ["br-mode: auto"]


def test_an_answer_nobody_asked_for_is_an_error():
    with pytest.raises(SnarpyError, match="answers no question"):
        KL().tell("p(a).\n1\n")
