"""A sweep's parts without a cluster: its plan, when a run counts as done, the statistics
and the progress line."""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

import pytest

from snarpy import SnarpyError
from snarpy.sweep import Progress, parse_names, parse_seeds, plan, report, task


def test_seeds_are_written_as_python_ranges_or_lists():
    assert parse_seeds("0:8") == list(range(8))
    assert parse_seeds("3") == [3]
    assert parse_seeds("1,5, 9") == [1, 5, 9]
    for bad in ("a:b", "5:5", "", "1.5"):
        with pytest.raises(SnarpyError, match="--seeds"):
            parse_seeds(bad)
    assert parse_names("walls, corridor,walls", "--worlds") == ["walls", "corridor"]
    with pytest.raises(SnarpyError, match="--robots"):
        parse_names(" , ", "--robots")


def test_a_plan_is_every_world_robot_and_seed_each_in_its_own_out_dir(tmp_path):
    runs = plan("avoid", ["walls", "corridor"], ["pioneer", "aibo"], range(3), 60, tmp_path)
    assert len(runs) == 12
    assert len({r.out for r in runs}) == 12
    assert all(r.out.startswith(str(tmp_path / "runs")) for r in runs)
    first = runs[0]
    assert first.command()[2:] == ["snarpy", "run", "avoid", "--world", "walls", "--robot",
                                   "pioneer", "--seed", "0", "--duration", "60", "--out",
                                   first.out]


@pytest.mark.parametrize("args, says", [
    (("nosuchagent", ["walls"], ["pioneer"]), "no bundled agent"),
    (("avoid", ["nosuchworld"], ["pioneer"]), "nosuchworld"),
    (("avoid", ["walls"], ["tank"]), "unknown robot 'tank'"),
])
def test_a_plan_with_a_name_no_run_could_use_fails_before_anything_runs(tmp_path, args, says):
    with pytest.raises(SnarpyError, match=says):
        plan(*args, seeds=[0], duration=60, out=tmp_path)
    assert not (tmp_path / "runs").exists()


def _write(run, **summary):
    base = {"ended": "duration", "sim_seconds": run.duration, "seed": run.seed,
            "robot": run.robot, "agent_file": "x.snepslog"}
    Path(run.out).mkdir(parents=True, exist_ok=True)
    (Path(run.out) / "summary.json").write_text(json.dumps({**base, **summary}))


def test_a_run_is_done_only_when_its_summary_is_that_of_this_run_ended_well(tmp_path):
    (run,) = plan("avoid", ["walls"], ["pioneer"], [4], 60, tmp_path)
    assert run.finished() is None
    _write(run)
    assert run.finished()["ended"] == "duration"
    _write(run, ended="interrupted")
    assert run.finished() is None
    _write(run, sim_seconds=30.0)  # of a shorter sweep
    assert run.finished() is None
    _write(run, ended="done", sim_seconds=12.0)  # the act ended by itself
    assert run.finished() is not None
    _write(run, seed=5)
    assert run.finished() is None
    (Path(run.out) / "summary.json").write_text(
        json.dumps({"ended": "END", "sim_seconds": 60.0, "seed": 4, "robot": "pioneer"}))
    assert run.finished() is None  # the lower brain's part only: the launcher was cut short


def test_a_row_holds_every_figure_that_is_a_number_or_a_word(tmp_path):
    (run,) = plan("avoid", ["walls"], ["pioneer"], [2], 60, tmp_path)
    summary = {"ended": "duration", "distance_m": 3.5, "collisions": 0, "clock": "lockstep",
               "final_pose": {"x": 1.0, "y": -2.0}, "acts": {"left": 3}, "path": [1, 2]}
    r = task.row(run, summary)
    assert list(r)[:5] == ["agent", "world", "robot", "seed", "ended"]
    assert r["final_pose.x"] == 1.0 and r["acts.left"] == 3 and r["clock"] == "lockstep"
    assert "path" not in r
    failed = task.row(run, None, "failed: no summary")
    assert failed["ended"] == "failed: no summary" and "distance_m" not in failed


def test_the_interval_is_students_t_for_the_mean():
    assert report.t975(1) == 12.706 and report.t975(30) == 2.042
    assert report.t975(60) == pytest.approx(2.000, abs=0.001)
    assert report.t975(120) == pytest.approx(1.980, abs=0.001)
    values = [1.0, 2.0, 4.0, 5.0]
    figure = report.interval(values)
    half = 3.182 * statistics.stdev(values) / 2
    assert figure["mean"] == 3.0
    assert figure["low"] == pytest.approx(3 - half, abs=1e-4)
    assert figure["high"] == pytest.approx(3 + half, abs=1e-4)
    assert report.interval([2.5]) == {"n": 1, "mean": 2.5, "low": 2.5, "high": 2.5}
    assert report.interval([])["mean"] is None


def test_groups_count_runs_that_ended_other_than_by_duration():
    rows = [
        {"world": "walls", "robot": "pioneer", "ended": "duration", "distance_m": 10.0,
         "collisions": 0, "min_range_m": 0.3},
        {"world": "walls", "robot": "pioneer", "ended": "failed: it died"},
        {"world": "corridor", "robot": "pioneer", "ended": "done", "distance_m": 4.0,
         "collisions": 1, "min_range_m": 0.2},
    ]
    walls, corridor = report.groups(rows)
    assert (walls["world"], walls["runs"], walls["failed"]) == ("walls", 2, 1)
    assert walls["ended_other_than_duration"] == 1
    assert walls["distance_m"]["n"] == 1 and walls["distance_m"]["mean"] == 10.0
    assert corridor["ended_other_than_duration"] == 1 and corridor["failed"] == 0
    text = report.markdown("t", [walls, corridor])
    assert "| walls | pioneer | 2 | 10.00 [10.00, 10.00] |" in text


def test_the_progress_line_says_done_failed_and_time_left():
    progress = Progress(4, started=time.monotonic() - 10)
    assert progress.bar(8) == "[........] 0/4 runs, 0 failed, time left unknown yet"
    progress.add({"ended": "duration"})
    progress.add({"ended": "failed: it died"})
    line = progress.bar(8)
    assert line.startswith("[####....] 2/4 runs, 1 failed, 0:1")
    assert progress.left_s() == pytest.approx(10, abs=1)


def test_the_plot_shows_each_run_and_each_groups_mean_and_interval(tmp_path):
    from PIL import Image

    from snarpy.sweep import picture, report

    rows = [{"world": w, "robot": "pioneer", "seed": s, "ended": "duration",
             "distance_m": base + s, "collisions": 0, "min_range_m": 0.2 + s / 100}
            for w, base in (("walls", 70.0), ("corridor", 90.0)) for s in range(4)]
    found = report.groups(rows)
    report.plot("avoid sweep: 8 runs", rows, found, tmp_path / "sweep.png")
    image = Image.open(tmp_path / "sweep.png").convert("RGB")
    assert image.size == (3 * picture.PANEL[0], picture.TOP + picture.PANEL[1])
    # in each panel, blue (means and intervals) in the left and right slots and grey dots
    for n in range(3):
        for slot in (0, 1):
            left = n * picture.PANEL[0] + picture.BOX[0]
            width = picture.PANEL[0] - picture.BOX[0] - picture.BOX[2]
            x0, x1 = left + width * (slot + 0.1) / 2, left + width * (slot + 0.9) / 2
            part = image.crop((int(x0), picture.TOP, int(x1), image.height - 50))
            colours = {c for _, c in part.getcolors(1 << 16)}
            assert any(_near(c, picture.MEAN) for c in colours), (n, slot)
            assert any(_near(c, picture.RUN) for c in colours), (n, slot)
    # the walls group's mean distance (71.5) sits lower than the corridor's (91.5)
    panel = image.crop((picture.BOX[0], 0, picture.PANEL[0] - picture.BOX[2], image.height))
    rows_blue = [[y for y in range(panel.height) if _near(panel.getpixel((x, y)),
                                                          picture.MEAN)]
                 for x in range(panel.width)]
    walls = [y for ys in rows_blue[: panel.width // 2] for y in ys]
    corridor = [y for ys in rows_blue[panel.width // 2:] for y in ys]
    assert min(walls) > max(corridor)


def _near(colour: tuple[int, int, int], hex_colour: str) -> bool:
    want = tuple(int(hex_colour[i:i + 2], 16) for i in (1, 3, 5))
    return sum(abs(a - b) for a, b in zip(colour, want, strict=True)) < 30
