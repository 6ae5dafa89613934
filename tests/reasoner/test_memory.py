"""Episodic memory: what the agent saw and did, as beliefs with times, bounded, forgotten
for real, written at the end of a run and answerable afterwards."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from snarpy.kl import KL
from snarpy.pml import pmla
from snarpy.pml.memory import Memory, forget

ENV = {**os.environ, "PYTHONUNBUFFERED": "1", "SNARPY_PREFIX": f"snarpymem{os.getpid()}"}


def snarpy(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snarpy", *args], capture_output=True,
                          text=True, timeout=timeout, env=ENV)


def test_forget_removes_a_belief_and_what_rested_on_it_from_memory_too():
    kl = pmla.agent_kl()
    kl.tell("all(x)(wall(x) => obstacle(x)). wall(w1). wall(w2).")
    assert kl.ask("obstacle(?x)") == ["obstacle(w1)", "obstacle(w2)"]
    kept = kl.parse("obstacle(w2)")
    gone = forget(kl, "wall(w1)")
    assert {str(t) for t in gone} == {"wall(w1)", "obstacle(w1)"}
    assert not (set(gone) & set(kl.terms._table.values()))  # not only disbelieved: gone
    assert kl.parse("obstacle(w2)") is kept and kept.believed
    assert kl.ask("obstacle(?x)") == ["obstacle(w2)"]
    kl.tell("wall(w1).")  # told again, it is a new belief like any other
    assert sorted(kl.ask("obstacle(?x)")) == ["obstacle(w1)", "obstacle(w2)"]


def test_forget_is_an_act_an_agent_can_perform():
    kl = pmla.agent_kl()
    kl.tell("saw(front, 0.4, 1.0). saw(front, 0.9, 1.25). did(hardturn, 1.0).")
    kl.perform("forget(saw(front, ?d, ?t))")
    assert kl.ask("saw(?s, ?d, ?t)") == []
    assert kl.lookup(kl.parse("did(?a, ?t)")) == [kl.parse("did(hardturn, 1.0)")]


def test_memory_keeps_the_last_moments_and_answers_when():
    kl = pmla.agent_kl()
    memory = Memory(kl, moments=4)
    for step in range(10):
        memory.saw("front", 0.2 + step / 10)
        memory.did(kl.terms.atom("straight" if step % 3 else "hardturn"))
        memory.advance(0.25)
    times = sorted(float(a.split(",")[1].strip(' )"')) for a in kl.ask("did(?a, ?t)"))
    assert times == [1.5, 1.75, 2.0, 2.25]  # the last four moments
    assert [a.split(",")[1].strip(' )"') for a in kl.ask("did(hardturn, ?t)")] == ["1.5", "2.25"]
    assert memory.forgotten == 12  # six moments of a reading and an act each


def test_summarising_keeps_how_often_and_how_near_what_was_forgotten():
    kl = pmla.agent_kl()
    memory = Memory(kl, moments=2, summarise=True)
    for distance, act in [(0.9, "straight"), (0.3, "hardturn"), (0.5, "hardturn"),
                          (0.8, "straight"), (0.7, "left")]:
        memory.saw("front", distance)
        memory.did(kl.terms.atom(act))
        memory.advance(0.25)
    # the window holds robot seconds 0.75 and 1.0; 0, 0.25 and 0.5 are summarised
    def held(pattern):
        return kl.lookup(kl.parse(pattern))

    assert held("times(?a, ?n)") == [kl.parse("times(straight, 1)"),
                                     kl.parse("times(hardturn, 2)")]
    assert held("nearest(?g, ?d, ?t)") == [kl.parse("nearest(front, 0.3, 0.25)")]
    assert len(held("did(?a, ?t)")) == 2 and len(held("saw(?g, ?d, ?t)")) == 2


def test_comparisons_made_long_ago_are_dropped_and_made_again(monkeypatch):
    from snarpy.pml import numbers

    monkeypatch.setattr(numbers, "MAX_THEOREMS", 50)
    kl = pmla.agent_kl()
    kl.tell("all(d)(reading(d) => (less(d, 0.5) => near(d))).")
    size = None
    for i in range(300):  # a fresh reading each time, as a brain tells them
        kl.tell(f"reading({i / 1000}).")
        assert [kl.parse(a) for a in kl.ask("near(?d)")] == [kl.parse(f"near({i / 1000})")]
        kl.retract("reading(?d)")
        if i == 100:
            size = len(kl.terms)
    assert len(kl.terms) < size + 3 * 200  # not 200 comparisons more: the old ones went
    first = kl.parse("less(0.001, 0.5)")
    assert not first.believed  # long dropped, and made again when asked:
    assert kl.lookup(first) == [] and len(kl.ask(first)) == 1 and first.believed


def test_a_remembering_run_writes_a_bounded_answerable_belief_file(tmp_path):
    out = tmp_path / "avoid-walls"
    result = snarpy("run", "avoid", "--world", "walls", "--duration", "600", "--remember",
                    "400", "--summarise", "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["collisions"] == 0 and summary["memory"]["moments"] == 400
    beliefs = out / "beliefs.snepslog"
    lines = [line for line in beliefs.read_text().splitlines() if not line.startswith(";")]
    times = {line.rsplit(",", 1)[1] for line in lines if line.startswith(("saw(", "did("))}
    assert len(times) == 400  # 2400 moments in 600 robot s; the last 400 kept
    assert summary["memory"]["beliefs_written"] == len(lines)
    for act in ("decidedirection", "hardturn", "straight"):  # when did it do each?
        when = snarpy("ask", str(beliefs), f"did({act}, ?t)?").stdout.split()
        assert all(w.startswith(f"did({act},") for w in when)
        assert len(when) == sum(line.startswith(f"did({act},") for line in lines)
    assert len(when) > 0 and len(snarpy("ask", str(beliefs), "did(decidedirection, ?t)?")
                                 .stdout.split()) == 400  # one decision a moment
    # and what was forgotten, summarised: 2000 decisions before the window
    summary_kl = KL()
    assert [summary_kl.parse(a) for a in
            snarpy("ask", str(beliefs), "times(decidedirection, ?n)?").stdout.split()] == [
        summary_kl.parse("times(decidedirection, 2000)")]
    # a rule the user adds: when did you last see a wall closer than 0.6 (robot units)?
    mine = tmp_path / "mine.snepslog"
    mine.write_text(f"load {beliefs}\n"
                    "all(s, d, t)(saw(s, d, t) => (less(d, 0.6) => sawclose(t))).\n")
    close = snarpy("ask", str(mine), "sawclose(?t)?")
    assert close.returncode == 0, close.stderr
    seen = sorted(float(line.split("(")[1].strip(')"')) for line in close.stdout.split())
    readings = [line[4:-2].replace('"', "").split(",") for line in lines
                if line.startswith("saw(")]
    assert seen == sorted({float(t) for _, d, t in readings if float(d) < 0.6})
    assert seen and seen[0] >= 600 - 100  # all within the window of 400 moments (100 s)
    # the last of them is the answer: the largest time
    opened = subprocess.run([sys.executable, "-m", "snarpy", "kl", str(beliefs)],
                            input="possibledirection(?x)?\n", capture_output=True, text=True,
                            timeout=60, env=ENV)
    assert "possibledirection(hardturn)" in opened.stdout


@pytest.mark.parametrize("bad", ["0", "-3", "many"])
def test_a_bad_bound_is_one_clear_line(bad, tmp_path):
    result = snarpy("run", "avoid", "--remember", bad, "--out", str(tmp_path))
    assert result.returncode == 2
    assert "--remember" in result.stderr


def test_a_run_that_does_not_remember_leaves_no_old_belief_file(tmp_path):
    out = tmp_path / "o"
    assert snarpy("run", "avoid", "--duration", "2", "--remember", "--out", str(out)
                  ).returncode == 0
    assert (out / "beliefs.snepslog").is_file()
    again = snarpy("run", "avoid", "--duration", "2", "--out", str(out))
    assert again.returncode == 0 and "beliefs.snepslog" not in again.stdout
    assert not (out / "beliefs.snepslog").exists()  # the out dir holds this run's only


def test_remembering_is_the_kls_so_a_foreign_brain_is_told(tmp_path):
    result = snarpy("run", "--higher", "sbcl --script brain.lisp", "--remember",
                    "--out", str(tmp_path))
    assert result.returncode == 2
    assert result.stderr.strip() == ("snarpy: error: --remember is the KL's episodic memory; "
                                     "a --higher program keeps its own")
