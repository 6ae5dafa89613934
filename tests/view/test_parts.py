"""The view's parts without a browser: the data a page carries, its size, the live server."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import threading
import urllib.request
from types import SimpleNamespace

import pytest

from snarpy.errors import SnarpyError
from snarpy.view import replay
from snarpy.view.live import LiveView
from snarpy.view.record import MAX_FRAMES, Frames
from snarpy.view.timeline import Timeline


def robot_at(x: float, readings=(1.0, 2.5)) -> SimpleNamespace:
    return SimpleNamespace(pose=SimpleNamespace(x=x, y=-x, heading=10.0), stall=False,
                           collisions=0, range=SimpleNamespace(sensed=list(readings)))


def test_frames_keep_millimetres_tenths_of_degrees_and_centimetres():
    frames = Frames()
    frames.add(0.1, robot_at(1.23456))
    c = frames.decimated()
    assert (c["t"], c["x"], c["y"], c["h"], c["r"], c["stride"]) == (
        [100], [1235], [-1235], [100], [100, 250], 1)


def test_a_long_run_is_decimated_to_the_limit_and_keeps_its_last_tick():
    frames = Frames()
    n = 2 * MAX_FRAMES + 7
    for i in range(n):
        frames.add(i / 10, robot_at(i / 1000, readings=(i / 100,)))
    c = frames.decimated()
    assert len(c["t"]) <= MAX_FRAMES and c["stride"] == 3
    assert c["t"][-1] == round((n - 1) * 100) and c["r"][-1] == n - 1
    assert len(c["r"]) == len(c["t"])


def test_the_timeline_counts_acts_and_keeps_only_belief_changes():
    now = [0.0]
    tl = Timeline(lambda: now[0])
    tl.act("decidedirection")
    tl.believed("shouldgo(left)")
    now[0] = 0.25
    tl.act("left")
    tl.disbelieved("shouldgo(right)")  # never believed: no change
    tl.disbelieved("shouldgo(left)")
    data = tl.data()
    assert data["acts"] == 2
    assert data["labels"] == ["decidedirection", "shouldgo(left)", "left"]
    assert data["events"] == [[0, 0, 0], [0, 1, 1], [250, 0, 2], [250, 2, 1]]
    assert tl.mind() == {"beliefs": [], "doing": "left"}


def test_a_page_carries_its_data_even_through_a_closing_script_tag(tmp_path):
    data = {"world": {"name": "w", "bounds": [0, 1, 0, 1], "obstacles": []},
            "robot": {"name": "r", "footprint": [0, 1, 0, 1], "beams": []},
            "frames": {"t": []}, "summary": {"agent": "</script><b>x"}}
    page = replay.write_page(tmp_path / "replay.html", data)
    assert page.read_text().count("</script>") == 3  # the page's own three scripts
    assert replay.read_data(page) == data
    replay.add_timeline(page, {"labels": ["a</script>"], "events": [[0, 0, 0]], "acts": 1},
                        {"agent": "avoid"})
    again = replay.read_data(page)
    assert again["timeline"]["labels"] == ["a</script>"] and again["summary"] == {
        "agent": "avoid"}
    assert page.read_text().count("</script>") == 3


def test_the_higher_brains_part_goes_in_without_rewriting_the_frames(tmp_path):
    data = {"world": {"name": "w", "bounds": [0, 1, 0, 1], "obstacles": []},
            "robot": {"name": "r", "footprint": [0, 1, 0, 1], "beams": []},
            "frames": {"t": list(range(0, 5000, 100))}, "summary": {"brain": "PMLc"}}
    page = replay.write_page(tmp_path / "replay.html", data)
    head = page.read_text().split('id="run-extra"')[0]
    replay.add_timeline(page, None, {"agent": "x"}, unseen="not seen")
    assert page.read_text().split('id="run-extra"')[0] == head  # the run's part as it was
    again = replay.read_data(page)
    assert again["unseen"] == "not seen" and "timeline" not in again
    assert again["frames"] == data["frames"] and again["summary"] == {"agent": "x"}


def test_reading_a_page_that_is_not_a_replay_says_so(tmp_path):
    other = tmp_path / "other.html"
    other.write_text("<html></html>")
    with pytest.raises(ValueError, match="not a snarpy replay page"):
        replay.read_data(other)


SCENE = {"world": {"name": "w", "bounds": [0, 1, 0, 1], "obstacles": []},
         "robot": {"name": "r", "footprint": [0, 1, 0, 1], "beams": [[0, 0, 0, 15, 5]]}}


def test_the_live_server_streams_what_the_run_sends_and_leaves_no_port():
    view = LiveView()
    url = view.start()
    port = view.port
    try:
        view.receive({"scene": SCENE})
        view.receive({"frames": {"t": [0, 100], "x": [0, 1], "y": [0, 1], "h": [0, 0],
                                 "stall": [0, 0], "collisions": [0, 0], "r": [500, 499]}})
        page = urllib.request.urlopen(url, timeout=10).read().decode()
        assert replay.data_of(page) == {**SCENE, "summary": {}}
        with urllib.request.urlopen(url + "events", timeout=10) as stream:
            first = json.loads(stream.readline().decode().removeprefix("data: "))
            assert first["frames"]["t"] == [0, 100] and first["frames"]["r"] == [500, 499]
            view.receive({"frames": {"t": [200], "x": [2], "y": [2], "h": [0], "stall": [0],
                                     "collisions": [0], "r": [498]}, "contacts": [[0.2, 1, 1]]})
            stream.readline()
            second = json.loads(stream.readline().decode().removeprefix("data: "))
            assert second["frames"]["t"] == [200] and second["contacts"] == [[0.2, 1, 1]]
    finally:
        view.close()
    assert not [t for t in threading.enumerate() if t.name == "snarpy-view"]
    with socket.socket() as s:
        assert s.connect_ex(("127.0.0.1", port)) != 0


def test_a_taken_port_is_one_clear_line():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(SnarpyError, match=f"--view: cannot serve on 127.0.0.1:{port}"):
            LiveView(port=port).start()
    assert not [t for t in threading.enumerate() if t.name == "snarpy-view"]


def test_view_without_aiohttp_says_how_to_install_it(tmp_path):
    code = ("import sys; sys.modules['aiohttp'] = None; from snarpy.cli import main; "
            f"sys.exit(main(['brain', 'Avoid', '--view', '--out', {str(tmp_path)!r}]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "snarpy: error: --view needs aiohttp: pip install 'snarpy[view]'"]
    assert not (tmp_path / "summary.json").exists()


def test_a_beam_the_brain_did_not_read_is_minus_one_and_a_tick_is_sent_once_complete():
    frames = Frames()
    frames.add(0.0, robot_at(0.0, readings=(1.0, float("nan"))))
    frames.add(0.1, robot_at(0.1, readings=(float("nan"), 2.5)))
    assert frames.since(0)["r"] == [100, -1]  # the tick going on is not sent yet
    frames.ended = True
    assert frames.since(1)["r"] == [-1, 250]


def test_a_replay_records_what_the_brain_read_and_casts_nothing_more():
    from snarpy.sim import run_brain
    from snarpy.view.record import Recorder

    class Counting(Recorder):
        def end(self, t, robot):
            super().end(t, robot)
            self.rays = robot.range.array.rays_cast

    recorder = Counting()
    summary = run_brain("Avoid", world="walls", duration=5, seed=1, watchers=[recorder])
    columns = recorder.frames.decimated()
    ticks, n = len(columns["t"]), 16
    read = {k for i in range(ticks) for k in range(n) if columns["r"][i * n + k] >= 0}
    assert read == set(range(1, 7))  # front, left-front and right-front: 6 sonars
    assert all(columns["r"][i * n + k] >= 0 for i in range(ticks - 1) for k in range(1, 7))
    assert recorder.rays == (ticks - 1) * 6 * 3  # the last tick's row: sensed, never read
    assert summary["ended"] == "duration"
