"""The pages of a two-process run (``snarpy run``): the replay with the higher brain's
timeline, and the live page with the KL's beliefs and act, in a real browser."""

from __future__ import annotations

import json
import subprocess
import sys

from snarpy.view import replay


def primitive_acts(summary: dict) -> int:
    return sum(summary["primitive_acts"].values())


def test_a_run_replays_with_the_higher_brains_timeline(tmp_path, page):
    out = tmp_path / "avoid"
    subprocess.run([sys.executable, "-m", "snarpy", "run", "avoid", "--seed", "2",
                    "--duration", "30", "--out", str(out)], check=True, capture_output=True,
                   timeout=300)
    summary = json.loads((out / "summary.json").read_text())
    page.open((out / "replay.html").as_uri())
    assert page.shown_acts() == primitive_acts(summary) > 0
    first = page.canvas()
    page.find("play").click()
    assert page.wait_for(lambda: page.canvas() != first)
    page.find("play").click()  # pause: a click on the timeline jumps, and playing goes on
    page.click_timeline(0.5)  # the middle of the timeline is the middle of the run
    t = page.driver.execute_script("return window.snarpyPlayer.t") / 1000
    assert abs(t - summary["sim_seconds"] / 2) < 0.5
    assert page.find("act").text != "-"
    page.scrub_to_end()
    page.assert_pose_is(summary["final_pose"])
    assert page.errors() == []


def test_a_run_without_replay_writes_none(tmp_path):
    out = tmp_path / "quiet"
    subprocess.run([sys.executable, "-m", "snarpy", "run", "avoid", "--duration", "2",
                    "--no-replay", "--out", str(out)], check=True, capture_output=True,
                   timeout=300)
    assert (out / "summary.json").is_file() and not (out / replay.NAME).exists()


def test_a_run_shows_live_with_the_kls_beliefs_and_act(tmp_path, page, live):
    out = tmp_path / "live"
    run = live("run", "avoid", "--seed", "1", "--duration", "8", "--realtime",
                  "--out", str(out))
    page.open(run.url)
    assert page.wait_for(lambda: page.frame_index() > 5)
    first = page.canvas()
    assert page.wait_for(lambda: page.canvas() != first)
    assert page.wait_for(lambda: "shouldgo(" in page.find("beliefs").text)
    assert page.find("act").text in {"decidedirection", "straight", "left", "right",
                                     "hardturn"}
    assert page.wait_for(lambda: page.driver.execute_script(
        "return window.snarpyPlayer.ended"), timeout=60)
    assert run.finish() == 0
    summary = json.loads((out / "summary.json").read_text())
    assert page.shown_acts() == primitive_acts(summary)
    page.scrub_to_end()
    page.assert_pose_is(summary["final_pose"])
    assert page.errors() == []
    assert run.port_closed()
    left = subprocess.run(["pgrep", "-f", str(out)], capture_output=True, text=True).stdout
    assert left == ""  # neither brain nor helper outlives the run
