"""A reasoner session over the real bridge: `snarpy reasoner` in its own process, with
its own mqI helper, and a Client (agent 1) in the test's, with another."""

from __future__ import annotations

import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from support import require

from snarpy.reasoner import Client, ReasonerError
from snarpy.resources import data_dir, mqi_path

HERE = Path(__file__).resolve().parent


def serve(prefix: str) -> subprocess.Popen:
    """``snarpy reasoner`` serving session.snepslog on queues 700 and 701."""
    return subprocess.Popen(
        [sys.executable, "-m", "snarpy", "reasoner", str(HERE / "session.snepslog"),
         "--q1", "700", "--q2", "701", "--prefix", prefix],
        stderr=subprocess.PIPE, text=True)


@pytest.fixture
def session(prefix):
    """A reasoner serving session.snepslog, and a client connected to it."""
    server = serve(prefix)
    client = Client(700, 701, prefix=prefix)
    try:
        yield client, server
    finally:
        client.close()
        try:
            server.wait(timeout=10)
        finally:
            if server.poll() is None:
                server.kill()
                server.wait()


def test_tell_ask_askif_retract(session):
    kl, _ = session
    assert kl.ask("mortal(?x)?") == ["mortal(socrates)", "~mortal(zeus)"]
    assert kl.tell("man(plato)!") == ["mortal(plato)"]
    assert kl.tell("man(aristotle).") == []
    assert kl.askif("mortal(aristotle)") == "yes"
    assert kl.askif("mortal(zeus)") == "no"
    assert kl.askif("mortal(hermes)") == "unknown"  # the world is open
    assert kl.tell("man(zeus).") == []
    assert kl.askif("mortal(zeus)") == "both"  # derived now, and ~mortal(zeus) was told
    lost = kl.retract("man(plato)")
    assert "man(plato)" in lost and "mortal(plato)" in lost
    assert kl.askif("mortal(plato)") == "unknown"


def test_bad_input_names_line_and_column_and_changes_nothing(session):
    kl, _ = session
    before = kl.ask("man(?x)")
    with pytest.raises(ReasonerError, match=r"<ask>:1:\d+: expected"):
        kl.ask("mortal(?x")
    with pytest.raises(ReasonerError, match=r"<tell>:2:\d+: expected"):
        kl.tell("man(hermes).\nman(apollo")  # the first wff is not kept either
    with pytest.raises(ReasonerError, match=r"<tell>:2:1: TELL takes assertions"):
        kl.tell("man(hermes).\nperform tick.")
    with pytest.raises(ReasonerError, match="ASKIF takes a closed wff"):
        kl.askif("man(?x)")
    with pytest.raises(ReasonerError, match="<perform>:1:1: expected a wff"):
        kl.perform("")
    assert kl.ask("man(?x)") == before
    assert kl.ask("ticked(?n)") == []


def test_perform_runs_the_pmla_acts(session):
    kl, _ = session
    assert kl.perform("count3").endswith(" acts (done)")
    assert sorted(kl.ask("ticked(?n)")) == ["ticked(1)", "ticked(2)", "ticked(3)"]
    with pytest.raises(ReasonerError, match="nosuchact"):
        kl.perform("nosuchact")


def test_a_query_during_a_perform_is_answered_while_it_runs(session):
    kl, _ = session
    kl.perform("forever", wait=False)  # slowtick forever, until STOP
    seen = []
    while len(seen) < 3:  # the answers grow while the act goes on
        answers = kl.ask("ticked(?n)")
        if not seen or len(answers) > len(seen[-1]):
            seen.append(answers)
    assert kl.askif("ticked(1)") == "yes"
    with pytest.raises(ReasonerError, match="another act is performing"):
        kl.perform("count3")
    result = kl.stop()
    assert result.endswith("acts (stop)")
    assert kl.perform("count3").endswith("(done)")  # and the reasoner serves on


def test_bye_ends_the_reasoner_and_it_says_what_it_served(session):
    kl, server = session
    kl.ask("man(?x)")
    kl.close()
    assert server.wait(timeout=10) == 0
    assert "requests answered (bye)" in server.stderr.read()


def test_a_bad_file_is_one_line_and_no_bridge(prefix, tmp_path):
    bad = tmp_path / "bad.snepslog"
    bad.write_text("man(socrates).\nman(plato\n")
    done = subprocess.run([sys.executable, "-m", "snarpy", "reasoner", str(bad), "--prefix",
                           prefix], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "serving" not in done.stderr
    assert done.stderr.strip().splitlines()[-1].startswith(f"snarpy: error: {bad}:2:10: expected")


PROLOG_BRAIN = """
:- use_module('{clients}/robotipc.pl').
:- use_module('{clients}/reasoner.pl').
:- initialization(main, main).

show(Lines) :- forall(member(Line, Lines), writeln(Line)).

main :-
    robotipc:initialize([agent(1), q1(700), q2(701), prefix('{prefix}'), mqi('{mqi}')]),
    kl_ask("mortal(?x)?", Mortal), show(Mortal),
    kl_tell("man(plato)!", Derived), show(Derived),
    kl_askif("mortal(hermes)", Verdict), writeln(Verdict),
    kl_perform("count3", Done), writeln(Done),
    kl_retract("man(plato)", Lost), length(Lost, N), writeln(lost(N)),
    catch(kl_ask("mortal(?x", _), reasoner(refused(Why)), (write('refused: '), writeln(Why))),
    kl_bye,
    robotipc:shutdown.
"""


def test_a_prolog_brain_speaks_it_too(prefix, tmp_path):
    require(shutil.which("swipl") is not None, "SWI-Prolog", "apt-get install swi-prolog-nox")
    brain = tmp_path / "asks.pl"
    brain.write_text(PROLOG_BRAIN.format(clients=data_dir("clients") / "prolog",
                                         prefix=prefix, mqi=mqi_path()))
    server = serve(prefix)
    try:
        done = subprocess.run(["swipl", str(brain)], capture_output=True, text=True,
                              timeout=120)
        assert done.returncode == 0, done.stderr
        said = done.stdout.splitlines()
        assert said[:4] == ["mortal(socrates)", "~mortal(zeus)", "mortal(plato)", "unknown"]
        assert said[4].endswith(" acts (done)"), said
        assert said[5] == "lost(2)"  # man(plato), and mortal(plato) that rested on it
        assert said[6].startswith("refused: <ask>:1:") and "expected" in said[6]
        assert server.wait(timeout=30) == 0
        assert "requests answered (bye)" in server.stderr.read()
    finally:
        if server.poll() is None:
            server.kill()
            server.wait()


def test_a_reasoner_kept_busy_still_asks_whether_to_stop(prefix):
    """serve(idle) asks idle() every 0.2 s even while requests never stop coming (a run
    in charge asks all the time): else a Ctrl-C remembered by the launcher would wait for
    a lull that never comes."""
    from snarpy import robotipc
    from snarpy.kl import KL
    from snarpy.pml.reasoner_protocol import request
    from snarpy.reasoner import Reasoner

    served = robotipc.open_bridge(0, 702, 703, prefix=prefix)
    asking = robotipc.open_bridge(1, 702, 703, prefix=prefix)
    stop, ended = threading.Event(), []
    reasoner = Reasoner(KL(), served)
    server = threading.Thread(target=lambda: ended.append(reasoner.serve(stop.is_set)))
    server.start()
    try:
        answers, unanswered = 0, False
        deadline = time.monotonic() + 30  # (without the busy check it would never stop)
        while not unanswered and time.monotonic() < deadline:
            asking.send(request("ASKIF", "a"))
            if answers == 20:
                stop.set()  # mid-stream: the requests go on as fast as they are answered
            try:
                asking.receive(timeout=1)
                answers += 1
            except robotipc.ReceiveTimeout:  # the request it did not take, having stopped
                unanswered = True
        server.join(timeout=5)
        assert unanswered and ended == ["stopped"] and answers > 20
    finally:
        stop.set()
        asking.shutdown()
        server.join(timeout=5)
        served.shutdown()
