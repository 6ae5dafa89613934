"""Issue 11 item 4: nexists(i,j,k)(x)({P(x)}: {Q(x)}) and its '_' forms, in both
directions. Expected answers are SNePS 2.8's (run on the same inputs)."""

from __future__ import annotations

from sneps28 import answers, demo

from snarpy.kl import KL, text


def test_at_most_one_of_a_fluent_as_in_agents():
    text_ = ("Direction({north, south, east}).\n"
             "nexists(_,1,_)(d)(Direction(d): Facing(d)).\n"
             "Facing(north).\nFacing(south)?\nFacing(east)?\n")
    # SNePS 2.8: ~FACING(SOUTH), ~FACING(EAST)
    assert answers(text_) == [{"~Facing(south)"}, {"~Facing(east)"}]


def test_at_least_as_many_as_said_from_the_others_being_false():
    text_ = ("Item({a,b,c,d}).\nnexists(3,3,4)(x)({Item(x)}: {Red(x)}).\n~Red(a).\n"
             "Red(b)?\nRed(c)?\n")
    assert answers(text_) == [{"Red(b)"}, {"Red(c)"}]  # SNePS 2.8: RED(B), RED(C)
    exactly_one = ("Item({a,b,c}).\nnexists(1,1,3)(x)({Item(x)}: {Red(x)}).\nRed(a).\n"
                   "Red(b)?\n")
    assert answers(exactly_one) == [{"~Red(b)"}]  # SNePS 2.8: ~RED(B)


def test_what_is_not_said_is_not_concluded():
    # At most one: one known Red says nothing about a non-Item, nor with none known.
    base = "Item({a,b}).\nnexists(_,1,_)(x)({Item(x)}: {Red(x)}).\n"
    assert answers(base + "Red(a).\nRed(z)?\n") == [set()]
    assert answers(base + "Red(b)?\n") == [set()]


def test_it_reads_and_prints_back():
    kl = KL()
    t = kl.parse("nexists(2,_,8)(j)({Job(j)}: {hasJob(p,j)})")
    assert text(t) == "nexists(2,_,8)(j)({Job(j)}: {hasJob(p,j)})"
    assert kl.parse(text(t)) is t


JOBS = ["hasJob(Pete,actor)", "hasJob(Pete,telephoneOperator)", "hasJob(Roberta,guard)",
        "hasJob(Roberta,teacher)", "hasJob(Steve,nurse)", "hasJob(Steve,policeOfficer)",
        "hasJob(Thelma,boxer)", "hasJob(Thelma,chef)"]  # SNePS 2.8's answer to the puzzle


def test_the_jobs_puzzle_finds_all_eight_jobs():
    kl = KL()
    replies = kl.execute(demo("jobspuzzle.snlog").read_text())
    assert sorted(r.text for r in replies if r.kind == "answer") == JOBS


def test_forward_from_one_fluent_makes_the_others_false():
    kl = KL()
    kl.tell("Direction({north, south, east, west}).\n"
            "nexists(_,1,_)(d)(Direction(d): Facing(d)).")
    derived = kl.tell("Facing(west)!")
    # SNePS 2.8 (python tests/sneps28.py FILE): ~FACING(SOUTH), ~FACING(EAST) and the
    # four Direction(...); it leaves out ~FACING(NORTH), which nexists(_,1,_) gives too.
    assert {"~Facing(south)", "~Facing(east)", "~Facing(north)"} <= set(derived)
    assert "~Facing(west)" not in derived
