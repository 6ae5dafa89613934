"""`snarpy run --higher 'CMD ARGS...'`: a higher brain in another process, in any language.

The higher brain here is tests/run/foreign_brain.py, a program that knows nothing of
snarpy: it starts the mqI helper named in its environment and speaks the directive
protocol itself. The runs are real: the launcher, the lower brain (PMLc and the Pioneer),
the foreign brain, both mqI helpers and both queues.
"""

from __future__ import annotations

import json
import os
import shlex
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from run.conftest import ROOT_ENV, processes, snarpy
from support import wait_until

BRAIN = Path(__file__).with_name("foreign_brain.py")


def higher(*mode: str) -> str:
    return shlex.join([sys.executable, str(BRAIN), *mode])


def test_a_foreign_brain_that_exits_ends_the_run_done(clean_after):
    out = clean_after / "done"
    result = snarpy("run", "--higher", higher("8"), "--duration", "60", "--out", str(out),
                    "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary == json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "done" and summary["agent"] == "foreign_brain"
    assert summary["sim_seconds"] == pytest.approx(2.0, abs=0.06)  # 8 sleeps of 0.25 s
    assert summary["directives"] == {"DISTANCEQ": 8, "MOVE": 8, "SLEEP": 8}
    assert "acts" not in summary and summary["higher_exit_status"] == 0
    assert summary["higher"].endswith("foreign_brain.py 8")
    assert summary["distance_m"] > 0.3  # it drove at 0.4 of full speed for two seconds
    assert (out / "trajectory.csv").read_text().count("\n") > 10
    assert (out / "trajectory.png").read_bytes()[:4] == b"\x89PNG"


def test_the_lower_brain_ends_a_foreign_brains_run_at_its_duration(clean_after):
    result = snarpy("run", "--higher", higher("ever"), "--duration", "5",
                    "--out", str(clean_after / "d"), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["ended"] == "duration" and summary["higher_exit_status"] == 0
    assert summary["sim_seconds"] == pytest.approx(5.0, abs=0.06)
    assert summary["directives"]["SLEEP"] >= 19


def test_a_failing_foreign_brain_is_one_line_and_the_summary_says_so(clean_after):
    out = clean_after / "failed"
    result = snarpy("run", "--higher", higher("fail"), "--out", str(out))
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if not line.startswith("foreign")]
    assert len(lines) == 1, result.stderr
    assert "the higher brain (foreign_brain) failed: foreign brain: giving up" in lines[0]
    assert "exit status 3" in lines[0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "failed" and summary["directives"]["SLEEP"] == 1


def test_a_missing_program_is_one_line_and_starts_nothing(clean_after):
    result = snarpy("run", "--higher", "no-such-brain --fast", "--out", str(clean_after / "o"))
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "snarpy: error: cannot run the higher brain: 'no-such-brain' is not an executable "
        "program here"]
    assert not (clean_after / "o" / "summary.json").exists()


def start_foreign(out) -> subprocess.Popen:
    """An endless foreign brain's run, once both brains are driving (a round is done)."""
    driving = out.with_name(f"{out.name}.driving")
    proc = subprocess.Popen(
        [sys.executable, "-m", "snarpy", "run", "--higher", higher("ever", str(driving)),
         "--duration", "100000", "--out", str(out)], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, env=ROOT_ENV,
        # as at a terminal, even if this test runs with SIGINT ignored (a background job)
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    wait_until(lambda: driving.exists() or proc.poll() is not None, 120)
    if proc.poll() is not None or not driving.exists():
        proc.kill()
        pytest.fail(f"the brains never drove: {proc.communicate()}")
    return proc


def test_ctrl_c_ends_a_foreign_brains_run_and_keeps_the_outputs(clean_after):
    out = clean_after / "stopped"
    proc = start_foreign(out)
    try:
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "interrupted" and summary["sim_seconds"] > 0
    assert wait_until(lambda: not any(str(BRAIN) in c for c in processes().values()), 10)
    # clean_after: its helper, the lower brain and the queues are gone too


def test_ctrl_c_before_the_lower_brain_began_is_interrupted_with_a_summary(clean_after):
    out = clean_after / "early"
    proc = subprocess.Popen(
        [sys.executable, "-m", "snarpy", "run", "--higher", higher("ever"), "--duration",
         "100000", "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, env=ROOT_ENV, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:  # both brains' processes are there, the lower one most likely still importing
        assert wait_until(lambda: any(c.split()[1:2] == [str(BRAIN)]
                                      for c in processes().values()), 60)
        proc.send_signal(signal.SIGINT)
        printed, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    lines = stderr.strip().splitlines()
    if not (out / "summary.json").exists():  # the launcher was still starting the brains
        assert lines == ["snarpy: interrupted"]
        return
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "interrupted" and summary["agent"] == "foreign_brain"
    if "sim_seconds" not in summary:  # the lower brain had not begun the run: one line
        assert printed == ""
        assert lines == [f"snarpy: interrupted before the run began; wrote {out}/summary.json"]
        assert not (out / "trajectory.csv").exists()
    else:  # it had begun, so it wrote the outputs of the run so far
        assert "ended: interrupted" in printed and (out / "trajectory.csv").is_file()


# A Ctrl-C that lands while the launcher starts the higher brain (here, on purpose, just
# after the program was started, before the two sides met).
STOPPED_WHILE_STARTING = """
import os, signal, sys, time
from snarpy.launcher import run_agent
from snarpy.launcher.higher import ChildBrain

class StoppedWhileStarting(ChildBrain):
    def start(self, run, lower, check):
        super().start(run, lower, check)
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(30)

brain = StoppedWhileStarting([sys.executable, sys.argv[1], "ever"])
print(run_agent("ever", higher=brain, duration=100000, out_dir=sys.argv[2])["ended"])
"""


def test_ctrl_c_while_the_higher_brain_starts_still_finishes_the_run(clean_after):
    out = clean_after / "starting"
    result = subprocess.run(
        [sys.executable, "-c", STOPPED_WHILE_STARTING, str(BRAIN), str(out)],
        capture_output=True, text=True, env=ROOT_ENV, timeout=120,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert result.returncode == 0, result.stderr  # not a KeyboardInterrupt out of run_agent
    assert result.stdout.strip() == "interrupted"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "interrupted" and summary["agent"] == "foreign_brain"
    assert wait_until(lambda: not any(str(BRAIN) in c for c in processes().values()), 10)


@pytest.mark.parametrize("victim", ["higher", "lower"])
def test_either_brain_dying_ends_a_foreign_run_in_one_line(clean_after, victim):
    out = clean_after / victim
    proc = start_foreign(out)
    try:
        if victim == "higher":  # the program itself, not the launcher that names it
            pids = [pid for pid, cmd in processes().items() if cmd.split()[1:2] == [str(BRAIN)]]
        else:
            pids = [pid for pid, cmd in processes().items()
                    if " -m snarpy.sim " in cmd and str(out) in cmd]
        assert len(pids) == 1
        os.kill(pids[0], signal.SIGKILL)
        _, stderr = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 2
    assert len(stderr.strip().splitlines()) == 1, stderr
    blamed = "the higher brain (foreign_brain) failed" if victim == "higher" else \
        "the lower brain died"
    assert blamed in stderr
    assert wait_until(lambda: not any(str(BRAIN) in c for c in processes().values()), 10)
