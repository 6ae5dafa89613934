"""replay.html in a real browser: every run writes one, and it shows the run."""

from __future__ import annotations

import json
import subprocess
import sys

from snarpy.view import replay


def snarpy(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snarpy", *args], capture_output=True,
                          text=True, timeout=300, cwd=cwd, check=True)


def test_a_brain_run_writes_a_replay_that_plays_and_ends_on_the_final_pose(tmp_path, page):
    out = tmp_path / "avoid"
    snarpy("brain", "Avoid", "--world", "walls", "--seed", "2", "--duration", "30",
           "--out", str(out))
    summary = json.loads((out / "summary.json").read_text())
    html = out / "replay.html"
    page.open(html.as_uri())
    first = page.canvas()
    page.select("speed", "16")
    page.find("play").click()
    assert page.wait_for(lambda: page.frame_index() > 20)
    assert page.canvas() != first  # the robot moved on the canvas
    page.scrub_to_end()
    assert page.frame_index() == len(replay.read_data(html)["frames"]["t"]) - 1
    page.assert_pose_is(summary["final_pose"])
    assert "no higher brain" in page.find("act-count").text
    assert page.shown_acts() == 0
    assert page.errors() == []


def test_no_replay_writes_none(tmp_path):
    out = tmp_path / "quiet"
    snarpy("brain", "Avoid", "--duration", "2", "--no-replay", "--out", str(out))
    assert (out / "summary.json").is_file()
    assert not (out / "replay.html").exists()
