"""--view: the live page in a real browser while a run goes, and nothing left after it."""

from __future__ import annotations

import json
import time

import pytest


def test_a_brain_run_shows_live_and_leaves_no_port(tmp_path, page, live):
    out = tmp_path / "live"
    run = live("brain", "Avoid", "--seed", "1", "--duration", "8", "--realtime",
                  "--out", str(out))
    assert run.url.startswith("http://127.0.0.1:")
    page.open(run.url)
    assert page.wait_for(lambda: page.frame_index() > 5)
    first = page.canvas()
    assert page.wait_for(lambda: page.canvas() != first)  # it moves as the run goes
    assert page.wait_for(lambda: page.driver.execute_script(
        "return window.snarpyPlayer.ended"), timeout=60)
    page.scrub_to_end()
    assert run.finish() == 0
    summary = json.loads((out / "summary.json").read_text())
    page.assert_pose_is(summary["final_pose"])
    assert page.errors() == []
    assert run.port_closed()
    assert (out / "replay.html").is_file()


def test_closing_the_page_does_not_stop_the_run(tmp_path, page, live):
    out = tmp_path / "closed"
    run = live("brain", "Avoid", "--duration", "6", "--realtime", "--out", str(out))
    page.open(run.url)
    assert page.wait_for(lambda: page.frame_index() > 3)
    started = time.monotonic()
    page.open("about:blank")  # the page goes away mid-run
    assert run.finish() == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "duration" and summary["sim_seconds"] == pytest.approx(6, abs=0.1)
    assert time.monotonic() - started < 30
    assert run.port_closed()
