"""``snarpy sweep`` as the issue's user types it: sixteen runs on two workers, from a
directory with nothing in it, then the same command again; and a seeded run's outcome is
the same alone, in a sweep of one worker and in a sweep of two."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import pytest
from sweep.places import make_place

WALL_CLOCK = {"wall_seconds", "x_real_time"}  # the only figures that differ run to run
# and how its lower brain waited: a run alone is placed on CPUs of its own (and polls its
# bridge), a sweep's are not
WALL_CLOCK |= {"polled_waits_s"}


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    place = make_place(tmp_path_factory.mktemp("fresh"))
    result = place.snarpy("sweep", "avoid", "--worlds", "walls,corridor", "--seeds", "0:8",
                          "--duration", "60", "--workers", "2")
    yield place, result, place.path / "sweeps" / "avoid"
    assert place.left_behind() == ([], [])


def test_a_sweep_of_sixteen_runs_writes_the_table_the_summary_and_the_plot(swept):
    place, result, out = swept
    assert result.returncode == 0, result.stderr
    assert "16 runs of 60 robot s, on 2 local workers" in result.stdout
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [(r["world"], r["seed"]) for r in rows] == (
        [("walls", str(s)) for s in range(8)] + [("corridor", str(s)) for s in range(8)])
    for r in rows:
        assert (r["agent"], r["robot"], r["ended"]) == ("avoid", "pioneer", "duration")
        assert float(r["sim_seconds"]) == 60.0 and r["clock"] == "lockstep"
        assert float(r["distance_m"]) > 5 and r["collisions"] == "0"
        summary = json.loads((out / "runs" / f"{r['world']}-pioneer-s{r['seed']}" /
                              "summary.json").read_text())
        assert float(r["distance_m"]) == summary["distance_m"]
        assert int(r["acts.decidedirection"]) == summary["acts"]["decidedirection"] == 240
    text = (out / "summary.md").read_text()
    assert "| walls | pioneer | 8 |" in text and "| corridor | pioneer | 8 |" in text
    assert (out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert all((out / "runs" / f"walls-pioneer-s{s}" / "trajectory.png").is_file()
               for s in range(8))


def test_the_same_sweep_again_runs_nothing_and_rewrites_nothing(swept):
    place, _, out = swept
    files = sorted(p for p in out.rglob("*") if p.is_file())
    before = {p: p.stat().st_mtime_ns for p in files}
    again = place.snarpy("sweep", "avoid", "--worlds", "walls,corridor", "--seeds", "0:8",
                         "--duration", "60", "--workers", "2")
    assert again.returncode == 0, again.stderr
    assert "all 16 runs done already: nothing to run" in again.stdout
    assert {p: p.stat().st_mtime_ns for p in files} == before
    assert sorted(p for p in out.rglob("*") if p.is_file()) == files


def _outcome(run_dir):
    summary = json.loads((run_dir / "summary.json").read_text())
    return ({k: v for k, v in summary.items() if k not in WALL_CLOCK},
            (run_dir / "trajectory.csv").read_bytes())


def test_a_seeded_run_is_the_same_alone_on_one_worker_and_on_two(swept):
    place, _, out = swept
    alone = place.snarpy("run", "avoid", "--world", "walls", "--seed", "3", "--duration", "60",
                         "--out", "alone")
    assert alone.returncode == 0, alone.stderr
    one = place.snarpy("sweep", "avoid", "--seeds", "3", "--duration", "60", "--workers", "1",
                       "--out", "one")
    assert one.returncode == 0, one.stderr
    on_two = _outcome(out / "runs" / "walls-pioneer-s3")
    assert _outcome(place.path / "alone") == on_two
    assert _outcome(place.path / "one" / "runs" / "walls-pioneer-s3") == on_two
    # and a different seed is a different run: the check can fail
    assert _outcome(out / "runs" / "walls-pioneer-s4")[1] != on_two[1]


def test_the_json_gives_each_world_and_robot_its_interval(swept):
    place, _, out = swept
    result = place.snarpy("sweep", "avoid", "--worlds", "walls,corridor", "--seeds", "0:8",
                          "--duration", "60", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert (report["runs"], report["ran"], report["failed"]) == (16, 0, 0)
    walls = report["groups"][0]
    assert (walls["world"], walls["robot"], walls["runs"]) == ("walls", "pioneer", 8)
    assert walls["ended_other_than_duration"] == 0
    distance = walls["distance_m"]
    assert distance["n"] == 8 and distance["low"] < distance["mean"] < distance["high"]
    rows = [r for r in csv.DictReader((out / "results.csv").open()) if r["world"] == "walls"]
    assert distance["mean"] == pytest.approx(
        sum(float(r["distance_m"]) for r in rows) / 8, abs=1e-4)


def test_without_dask_the_sweep_says_in_one_line_how_to_install_it(tmp_path):
    blocker = tmp_path / "blocker"
    blocker.mkdir()
    (blocker / "distributed.py").write_text("raise ImportError('no distributed here')\n")
    result = subprocess.run([sys.executable, "-m", "snarpy", "sweep", "avoid"],
                            capture_output=True, text=True, cwd=tmp_path,
                            env={"PYTHONPATH": str(blocker), "PATH": "/usr/bin:/bin"})
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "snarpy: error: sweeps run on Dask distributed, which is not installed: "
        "pip install 'snarpy[sweep]'"]
    assert not (tmp_path / "sweeps").exists()


def test_a_sweep_of_a_one_process_brain_runs_snarpy_brain(place):
    result = place.snarpy("sweep", "--brain", "Avoid", "--worlds", "corridor", "--seeds", "0:2",
                          "--duration", "5", "--workers", "1")
    assert result.returncode == 0, result.stderr
    out = place.path / "sweeps" / "Avoid"
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [(r["agent"], r["world"], r["seed"], r["ended"], r["brain"]) for r in rows] == [
        ("Avoid", "corridor", "0", "duration", "Avoid"),
        ("Avoid", "corridor", "1", "duration", "Avoid")]
    assert all("acts.avoid" not in r for r in rows)  # no KL: no acts
    again = place.snarpy("sweep", "--brain", "Avoid", "--worlds", "corridor", "--seeds", "0:2",
                         "--duration", "5", "--workers", "1")
    assert "all 2 runs done already" in again.stdout
