"""Episodic memory: what the agent saw and did, as beliefs with times, bounded, forgotten
for real, written at the end of a run and answerable afterwards."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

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


def test_a_remembering_run_writes_a_bounded_answerable_belief_file(tmp_path):
    out = tmp_path / "avoid-walls"
    result = snarpy("run", "avoid", "--world", "walls", "--duration", "600", "--remember",
                    "400", "--out", str(out), "--json")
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
