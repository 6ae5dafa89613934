"""The pages of runs the other tests do not make: the issue's own lockstep `snarpy run avoid
--view`, a foreign higher brain's and an asking brain's replays, and bad --view-ports."""

from __future__ import annotations

import json
import shlex
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from snarpy.resources import data_dir
from snarpy.view import replay

FOREIGN = Path(__file__).resolve().parent.parent / "run" / "foreign_brain.py"
RULES = data_dir("examples") / "asking" / "rules.snepslog"


def snarpy(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snarpy", *args], capture_output=True,
                          text=True, timeout=300)


def left_behind(out: Path) -> str:
    """Processes whose command line names ``out`` (both brains and their helpers do)."""
    return subprocess.run(["pgrep", "-af", str(out)], capture_output=True, text=True).stdout


def test_a_lockstep_run_shows_live_as_fast_as_it_goes(tmp_path, page, live):
    out = tmp_path / "lockstep"
    run = live("run", "avoid", "--seed", "3", "--duration", "300", "--out", str(out))
    page.open(run.url)
    assert page.wait_for(lambda: page.frame_index() > 5)
    first = page.canvas()
    assert page.wait_for(lambda: page.canvas() != first)
    assert page.wait_for(lambda: page.driver.execute_script(
        "return window.snarpyPlayer.ended"), timeout=120)
    assert run.finish() == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sim_seconds"] == pytest.approx(300, abs=0.5)
    assert page.shown_acts() == sum(summary["primitive_acts"].values())
    page.scrub_to_end()
    page.assert_pose_is(summary["final_pose"])
    assert page.errors() == []
    assert run.port_closed() and left_behind(out) == ""


def test_a_foreign_brains_replay_says_its_acts_are_not_seen(tmp_path, page):
    out = tmp_path / "foreign"
    result = snarpy("run", "--higher", shlex.join([sys.executable, str(FOREIGN), "20"]),
                    "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert "replay.html" in result.stdout
    summary = json.loads((out / "summary.json").read_text())
    page.open((out / "replay.html").as_uri())
    assert "not seen" in page.find("act-count").text and page.shown_acts() == 0
    page.scrub_to_end()
    page.assert_pose_is(summary["final_pose"])
    assert page.errors() == []


def test_an_asking_brains_replay_has_the_final_summary_and_no_timeline(tmp_path):
    out = tmp_path / "asking"
    result = snarpy("run", "--brain", "AskingAvoid", "--reasoner", str(RULES), "--duration",
                    "10", "--out", str(out))
    assert result.returncode == 0, result.stderr
    data = replay.read_data(out / "replay.html")
    summary = json.loads((out / "summary.json").read_text())
    assert data["summary"] == summary and summary["asks"] > 0
    assert "timeline" not in data and "reasoner" in data["unseen"]
    last = len(data["frames"]["t"]) - 1
    assert data["frames"]["x"][last] == round(summary["final_pose"]["x"] * 1000)


@pytest.mark.parametrize("command", [("run", "avoid"), ("brain", "Avoid")])
def test_a_bad_view_port_is_one_line_and_starts_nothing(tmp_path, command):
    out = tmp_path / "o"
    result = snarpy(*command, "--view", "--view-port", "70000", "--out", str(out))
    assert result.returncode == 2
    assert result.stderr.splitlines() == [
        "snarpy: error: --view-port must be a port number from 0 (any free one) to 65535, "
        "not 70000"]
    assert not (out / "summary.json").exists()


def test_a_taken_view_port_is_one_line_and_leaves_nothing(tmp_path):
    out = tmp_path / "taken"
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = snarpy("run", "avoid", "--view", "--view-port", str(port), "--out", str(out))
    assert result.returncode == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and f"--view: cannot serve on 127.0.0.1:{port}" in lines[0]
    assert not (out / "summary.json").exists() and left_behind(out) == ""


def test_a_bad_agent_with_view_is_one_line_and_serves_nothing(tmp_path):
    bad = tmp_path / "bad.snepslog"
    bad.write_text("this is not( snepslog\n")
    out = tmp_path / "o"
    result = snarpy("run", str(bad), "--view", "--out", str(out))
    assert result.returncode == 2
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and "bad.snepslog:1:" in lines[0]  # no live view was offered
    assert not (out / "summary.json").exists() and left_behind(out) == ""
