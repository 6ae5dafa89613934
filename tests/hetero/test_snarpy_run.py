"""`snarpy run FILE.lisp`, `snarpy run FILE.pl` and `snarpy run AGENT --kl sneps`: the
foreign higher brains run as a user runs them. Each run is real: the launcher, the lower
brain (PMLc, pybullet), the foreign brain, both mqI helpers and both queues; the
``clean_after`` fixture fails a test that leaves a process or a queue behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hetero.foreign import EXAMPLES
from run.conftest import ROOT_ENV, helpers_of, parent_of, processes, snarpy
from support import wait_until

from snarpy import cli

AVOID = {"lisp": EXAMPLES / "avoid-lisp" / "avoid.lisp",
         "prolog": EXAMPLES / "avoid-prolog" / "avoid.pl"}


def outputs_of(out) -> dict:
    """The run's summary, after checking that it wrote all three outputs."""
    assert (out / "trajectory.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "trajectory.csv").read_text().count("\n") > 10
    return json.loads((out / "summary.json").read_text())


@pytest.mark.parametrize("brain", ["lisp", "prolog"])
def test_snarpy_run_runs_a_foreign_file_as_the_python_agent_runs(
        brain, request, clean_after, python_agent):
    interpreter = request.getfixturevalue("sbcl" if brain == "lisp" else "swipl")
    out = clean_after / brain
    result = snarpy("run", str(AVOID[brain]), "--seed", "3", "--duration", "20",
                    "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    summary = outputs_of(out)
    assert json.loads(result.stdout) == summary
    assert summary["agent"] == "avoid" and summary["ended"] == "duration"
    assert summary["collisions"] == 0 and summary["higher_exit_status"] == 0
    assert summary["higher"].startswith(interpreter)
    assert "acts" not in summary and summary["directives"]["SLEEP"] == 80
    # the same decisions from the same readings: the Python agent's path, byte for byte
    assert (out / "trajectory.csv").read_text() == python_agent("avoid")


@pytest.mark.parametrize("brain", ["lisp", "prolog"])
def test_the_readmes_command_avoids_the_walls_for_ten_robot_minutes(
        brain, request, clean_after):
    request.getfixturevalue("sbcl" if brain == "lisp" else "swipl")
    out = clean_after / brain
    result = snarpy("run", str(AVOID[brain]), "--world", "walls", "--duration", "600",
                    "--seed", "1", "--out", str(out), timeout=900)
    assert result.returncode == 0, result.stderr
    summary = outputs_of(out)
    assert summary["sim_seconds"] == 600 and summary["ended"] == "duration"
    assert summary["collisions"] == 0
    assert summary["distance_m"] > 50  # it explored, it did not spin on the spot


def test_snarpy_run_with_kl_sneps_performs_the_agent_in_sneps_2_8(
        sneps_command, clean_after, python_agent):
    out = clean_after / "sneps"
    result = snarpy("run", "avoid", "--kl", "sneps", "--seed", "3", "--duration", "20",
                    "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    summary = outputs_of(out)
    assert summary["agent"] == "avoid" and summary["ended"] == "duration"
    assert "--core" in summary["higher"] and summary["higher"].endswith(" avoid")
    assert summary["collisions"] == 0 and summary["directives"]["SLEEP"] == 80
    assert (out / "trajectory.csv").read_text() == python_agent("avoid")


def test_a_lisp_brain_that_ends_the_run_itself_ends_it_done(sbcl, clean_after, python_agent):
    out = clean_after / "chacha"
    result = snarpy("run", str(EXAMPLES / "chacha-lisp" / "chacha.lisp"), "--seed", "1",
                    "--duration", "70", "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    summary = outputs_of(out)
    assert summary["ended"] == "done" and summary["directives"]["END"] == 1
    trajectory = (out / "trajectory.csv").read_text()
    assert trajectory == python_agent("chacha", seed=1, duration=70)


@pytest.mark.parametrize("name, text, where", [
    ("broken.lisp", '(format t "hi~%")\n(defun half (x)\n  (/ x 2)\n', "line: 2"),
    ("broken.pl", ":- initialization(main, main).\nmain :- halt.\nhalf(X, Y) :- Y is X/.\n",
     "broken.pl:3:"),
])
def test_a_broken_brain_file_fails_the_run_in_one_line_naming_where(
        name, text, where, request, clean_after):
    request.getfixturevalue("sbcl" if name.endswith(".lisp") else "swipl")
    agent = clean_after / name
    agent.write_text(text)
    out = clean_after / "out"
    result = snarpy("run", str(agent), "--out", str(out))
    assert result.returncode == 2
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith("snarpy: error: the higher brain (broken) failed: ")
    assert name in last and where in last and "exit status 1" in last
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "failed" and summary["error"] in last


def children_of(launcher: int) -> dict[str, int]:
    """The launcher's two brains by kind: the Lisp brain (sbcl) and the lower brain."""
    found = {}
    for pid, cmd in processes().items():
        if parent_of(pid) == launcher:
            found["lisp" if "sbcl" in cmd.split()[0] else "lower"] = pid
    return found


@pytest.mark.parametrize("stop", ["ctrl-c", "kill the lisp brain", "kill the lower brain"])
def test_a_lisp_run_stopped_or_broken_ends_both_brains_and_leaves_nothing(
        stop, sbcl, clean_after):
    out = clean_after / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "snarpy", "run", str(AVOID["lisp"]), "--duration", "100000",
         "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=ROOT_ENV, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        # both helpers up (the lower brain's, and the one the Lisp brain started itself)
        assert wait_until(lambda: len(helpers_of(proc.pid)) == 2, 60), proc.pid
        time.sleep(1.0)  # driving
        brains = children_of(proc.pid)
        if stop == "ctrl-c":
            proc.send_signal(signal.SIGINT)
        else:
            os.kill(brains["lisp" if "lisp" in stop else "lower"], signal.SIGKILL)
        _, stderr = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            proc.kill()
    summary = json.loads((out / "summary.json").read_text())
    if stop == "ctrl-c":
        assert proc.returncode == 130, stderr
        assert summary["ended"] == "interrupted" and summary["sim_seconds"] > 0
    else:
        assert proc.returncode == 2
        blamed = "the higher brain (avoid) failed" if "lisp" in stop else "the lower brain died"
        assert stderr.strip().splitlines() == [f"snarpy: error: {summary['error']}"]
        assert summary["ended"] == "failed" and blamed in summary["error"]
    assert wait_until(lambda: not Path(f"/proc/{brains['lisp']}").exists(), 10)
    # clean_after: the lower brain, both helpers and both queues are gone too


def fails_before_any_process(capsys, *args: str) -> str:
    """Run ``snarpy run ARGS`` here; the one error line (nothing started: no process,
    so no summary and no outputs)."""
    assert cli.main(["run", *args]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize("name, package", [("avoid.lisp", "sbcl"),
                                           ("avoid.pl", "swi-prolog-nox")])
def test_a_missing_interpreter_is_one_line_naming_the_package(
        name, package, capsys, monkeypatch, tmp_path):
    (tmp_path / name).write_text("")
    monkeypatch.setenv("PATH", str(tmp_path))  # neither sbcl nor swipl
    line = fails_before_any_process(capsys, str(tmp_path / name), "--out", str(tmp_path))
    assert line.endswith(f"which is not installed: apt-get install {package}")
    assert not (tmp_path / "summary.json").exists()


def test_kl_sneps_without_sneps_home_or_sbcl_is_one_line_saying_what_to_do(
        capsys, monkeypatch, tmp_path):
    monkeypatch.delenv("SNEPS_HOME", raising=False)
    line = fails_before_any_process(capsys, "avoid", "--kl", "sneps", "--out", str(tmp_path))
    assert line == ("snarpy: error: SNEPS_HOME is not set: unpack SNePS 2.8 "
                    "(github.com/SNePS/SNePS2) and point SNEPS_HOME at its folder")
    home = tmp_path / "SNePS2"
    home.mkdir()
    (home / "load-sneps.lisp").write_text("")
    monkeypatch.setenv("SNEPS_HOME", str(home))
    monkeypatch.setenv("PATH", os.path.dirname(sys.executable))  # no sbcl
    line = fails_before_any_process(capsys, "avoid", "--kl", "sneps", "--out", str(tmp_path))
    assert line.endswith("SNePS 2.8 runs under SBCL, which is not installed: apt-get install sbcl")
    assert not (tmp_path / "summary.json").exists()


@pytest.mark.parametrize("args, says", [
    (["nowhere/brain.lisp"], "cannot read nowhere/brain.lisp: No such file or directory"),
    (["chacha", "--kl", "sneps"], "chacha.snepslog cannot run under SNePS 2.8: it has no "
                                  "SNePS prologue (chacha.prologue.snepslog beside it)"),
    ([str(AVOID["lisp"]), "--kl", "sneps"], "has a brain of its own"),
    ([str(AVOID["prolog"]), "--act", "avoid"], "avoid.pl decides for itself"),
    (["--higher", "true", "--kl", "sneps"], "--higher has a brain of its own"),
    ([str(AVOID["lisp"]), "--remember"], "episodic memory; " + str(AVOID["lisp"]) + " keeps"),
    (["avoid", "--kl", "sneps", "--remember", "5"], "SNePS 2.8 (--kl sneps) keeps its own"),
    (["--brain", "AskingAvoid", "--reasoner", "x.snepslog", "--kl", "sneps"],
     "--brain and --reasoner ask snarpy's own KL"),
])
def test_what_cannot_run_is_one_line_before_any_process(args, says, capsys, tmp_path):
    line = fails_before_any_process(capsys, *args, "--out", str(tmp_path))
    assert line.startswith("snarpy: error: ") and says in line
