"""The paper's second architecture from the CLI: `snarpy run --brain AskingAvoid --reasoner
FILE` starts the asking brain in the simulator (process B, its own mqI helper) and serves
FILE's KL in the launcher (process A, another helper)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from support import wait_until

from snarpy.resources import data_dir

PREFIX = f"snarpyask{os.getpid()}"
ENV = {**os.environ, "PYTHONUNBUFFERED": "1", "SNARPY_PREFIX": PREFIX}
RULES = data_dir("examples") / "asking" / "rules.snepslog"
NOTING = Path(__file__).with_name("noting_brain.py")


def snarpy(*args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snarpy", *args], capture_output=True,
                          text=True, timeout=timeout, env=ENV)


def ask_run(out, *more: str, rules=RULES) -> dict:
    result = snarpy("run", "--brain", "AskingAvoid", "--reasoner", str(rules), "--world",
                    "walls", "--out", str(out), "--json", *more)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def left_behind(marker: str) -> list[str]:
    """Processes whose command line names ``marker``, and helpers on this file's queues."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            cmd = open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if int(pid) != os.getpid() and (marker in cmd or f" -p {PREFIX} " in cmd):
            found.append(cmd)
    return found


def queues() -> set[str]:
    if not os.path.ismount("/dev/mqueue"):
        return set()
    return {n for n in os.listdir("/dev/mqueue") if n.startswith(f"{PREFIX}.")}


@pytest.fixture
def clean_after(tmp_path):
    """Fail the test if a run leaves a process or a queue behind."""
    yield tmp_path
    assert wait_until(lambda: not left_behind(str(tmp_path)), timeout=10), \
        left_behind(str(tmp_path))
    assert not queues(), f"queues left: {queues()}"


def test_the_asking_brain_avoids_the_walls_for_ten_robot_minutes(clean_after):
    summary = ask_run(clean_after / "ten", "--duration", "600")
    assert summary["brain"] == "AskingAvoid" and summary["ended"] == "duration"
    assert summary["sim_seconds"] == pytest.approx(600, abs=0.2)
    assert summary["collisions"] == 0
    assert summary["distance_m"] > 50
    # every step (10 a robot second) told, asked and retracted; then the brain said BYE
    assert summary["requests"] == {"TELL": 6000, "ASK": 6000, "RETRACT": 6000, "BYE": 1}
    assert summary["reasoner_ended"] == "bye"


def test_it_drives_exactly_as_avoid_does_the_rules_being_avoids(clean_after):
    asked = ask_run(clean_after / "asked", "--duration", "30", "--seed", "4")
    alone = snarpy("brain", "Avoid", "--world", "walls", "--duration", "30", "--seed", "4",
                   "--out", str(clean_after / "alone"))
    assert alone.returncode == 0, alone.stderr
    assert asked["distance_m"] > 3
    assert ((clean_after / "asked" / "trajectory.csv").read_text()
            == (clean_after / "alone" / "trajectory.csv").read_text())


def test_editing_a_rule_in_the_text_file_changes_what_the_robot_does(clean_after):
    rules = clean_after / "rules.snepslog"
    text = RULES.read_text()
    rule = "{~near(front), ~near(left), ~near(right)} &=> shouldgo(straight)."
    assert rule in text
    rules.write_text(text.replace(rule, rule.replace("straight", "hardturn")))
    before = ask_run(clean_after / "before", "--duration", "20")
    after = ask_run(clean_after / "after", "--duration", "20", rules=rules)

    def straight_on(run):  # trajectory rows driving at straight's 0.5
        rows = (clean_after / run / "trajectory.csv").read_text().splitlines()[1:]
        return sum(row.split(",")[4] == "0.500" for row in rows)

    assert straight_on("before") > 50 and straight_on("after") == 0
    assert after["distance_m"] < before["distance_m"] / 3  # it turns on the spot instead
    assert after["collisions"] == 0


def test_a_bad_rules_file_is_one_line_naming_where_and_starts_nothing(clean_after):
    rules = clean_after / "bad.snepslog"
    rules.write_text("near(front) => shouldgo(hardturn).\nnear(left) => shouldgo(right\n")
    result = snarpy("run", "--brain", "AskingAvoid", "--reasoner", str(rules),
                    "--out", str(clean_after / "o"))
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"snarpy: error: {rules}:2:29: expected ',' or ')', found end of input"]


def test_a_rule_the_brain_cannot_use_stops_the_robot_and_the_run_goes_on(clean_after):
    rules = clean_after / "odd.snepslog"
    rules.write_text("shouldgo(dance).\n")  # no move for it: the brain stands still
    summary = ask_run(clean_after / "odd", "--duration", "5", rules=rules)
    assert summary["ended"] == "duration" and summary["distance_m"] < 0.05


def start_driving(out, *more: str) -> subprocess.Popen:
    """A long asking run (NotingAvoid: AskingAvoid that says when it drives), once the
    reasoner has answered the brain and robot time has passed."""
    driving = out.with_name(f"{out.name}.driving")
    launcher = subprocess.Popen(
        [sys.executable, "-m", "snarpy", "run", "--brain", str(NOTING), "--reasoner",
         str(RULES), "--duration", "600", "--out", str(out), *more],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        env={**ENV, "SNARPY_TEST_DRIVING": str(driving)},
        # as at a terminal, even if this test runs with SIGINT ignored (a background job)
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    wait_until(lambda: driving.exists() or launcher.poll() is not None, 120)
    if launcher.poll() is not None or not driving.exists():
        launcher.kill()
        pytest.fail(f"the brains never drove: {launcher.communicate()}")
    return launcher


def test_killing_the_lower_brain_ends_the_run_with_one_line_and_leaves_nothing(clean_after):
    out = clean_after / "killed"
    launcher = start_driving(out)
    lower = [int(p) for p in filter(str.isdigit, os.listdir("/proc"))
             if _cmd(p).startswith(f"{sys.executable} -m snarpy.sim ") and str(out) in _cmd(p)]
    os.kill(lower[0], signal.SIGKILL)
    _, err = launcher.communicate(timeout=60)
    assert launcher.returncode == 2
    assert len(err.strip().splitlines()) == 1 and "lower brain" in err


@pytest.mark.parametrize(("sig", "status", "ended"), [
    (signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_ctrl_c_or_sigterm_ends_both_keeps_the_outputs_and_leaves_nothing(
        clean_after, sig, status, ended):
    out = clean_after / "stopped"
    launcher = start_driving(out, "--json")
    launcher.send_signal(sig)
    printed, err = launcher.communicate(timeout=60)
    assert launcher.returncode == status, err
    summary = json.loads(printed)
    assert summary["ended"] == ended and summary["reasoner_ended"] == ended
    assert 0 < summary["sim_seconds"] < 600 and summary["asks"] > 0
    assert (out / "trajectory.png").is_file()


def test_ctrl_c_while_the_brain_starts_is_interrupted_in_one_line(clean_after):
    out = clean_after / "early"
    launcher = subprocess.Popen(
        [sys.executable, "-m", "snarpy", "run", "--brain", "AskingAvoid", "--reasoner",
         str(RULES), "--out", str(out)], stderr=subprocess.PIPE, stdout=subprocess.PIPE,
        text=True, env=ENV, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:  # the brain's process is there, still starting Python and importing
        assert wait_until(lambda: any(str(out) in _cmd(p) and " snarpy.sim " in _cmd(p)
                                      for p in filter(str.isdigit, os.listdir("/proc"))), 60)
        launcher.send_signal(signal.SIGINT)
        printed, err = launcher.communicate(timeout=60)
    finally:
        if launcher.poll() is None:
            launcher.kill()
    assert launcher.returncode == 130, err
    lines = err.strip().splitlines()
    if (out / "summary.json").exists():
        summary = json.loads((out / "summary.json").read_text())
        assert summary["ended"] == "interrupted"
        # stopped while serving, or as the two met, before the reasoner served
        assert summary["reasoner_ended"] in ("interrupted", "not started")
        if "sim_seconds" not in summary:  # the brain had not begun the run
            assert lines == [f"snarpy: interrupted before the run began; wrote {out}/summary.json"]
        else:
            assert "ended: interrupted" in printed
    else:  # stopped before the reasoner began serving
        assert lines == ["snarpy: interrupted"]


@pytest.mark.parametrize(("args", "said"), [
    (("--reasoner", str(RULES)), "--reasoner FILE needs --brain BRAIN"),
    (("--brain", "AskingAvoid"), "--brain AskingAvoid needs --reasoner FILE"),
    (("avoid", "--brain", "AskingAvoid", "--reasoner", str(RULES)), "not both: 'avoid'"),
    (("--brain", "AskingAvoid", "--reasoner", str(RULES), "--remember"), "--remember is for"),
    (("--brain", "AskingAvoid", "--reasoner", str(RULES), "--higher", "sbcl"), "--higher is"),
    (("--brain", "NoSuchBrain", "--reasoner", str(RULES)), "no bundled brain 'NoSuchBrain'"),
])
def test_a_mixed_up_command_is_one_line_and_starts_nothing(clean_after, args, said):
    result = snarpy("run", *args, "--out", str(clean_after / "never"))
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and said in result.stderr
    assert not (clean_after / "never" / "summary.json").exists()


def test_the_python_api_runs_it_with_the_launchers_options(clean_after):
    from snarpy.asking import run_asking

    summary = run_asking("AskingAvoid", RULES, world="walls", duration=5, seed=2,
                         out_dir=clean_after / "api", prefix=PREFIX)
    assert summary["ended"] == "duration" and summary["agent"] == "AskingAvoid"
    assert summary["requests"]["ASK"] == 50 and summary["reasoner_ended"] == "bye"
    assert json.loads((clean_after / "api" / "summary.json").read_text()) == summary


def _cmd(pid: str) -> str:
    try:
        return open(f"/proc/{pid}/cmdline", "rb").read().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def test_the_readme_shows_the_asking_brain_as_it_is():
    brain = (data_dir("brains") / "AskingAvoid.py").read_text()
    code = brain[brain.index("from snarpy.pml.reasoner_protocol"):]
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert f"```python\n{code}```" in readme
