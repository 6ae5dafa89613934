"""The paper's AIBO-cha-cha: the same two-process cha-cha agent that moves the Pioneer
moves the AIBO-like dog forward and back five times (real launcher, brains, mqI helpers
and queues, as in test_run.py)."""

from __future__ import annotations

import csv
import json
import math

import pytest
from run.conftest import snarpy

from snarpy.sim.robots.aibo import LENGTH


@pytest.mark.usefixtures("clean_after")
def test_the_same_cha_cha_agent_moves_the_dog_forward_and_back_five_times(tmp_path):
    result = snarpy("run", "chacha", "--robot", "aibo", "--out", str(tmp_path), "--json")
    assert result.returncode == 0, result.stderr
    assert "pybullet build time" not in result.stdout + result.stderr
    summary = json.loads(result.stdout)
    assert summary["robot"] == "aibo" and summary["ended"] == "done"
    assert summary["primitive_acts"] == {"cha1": 5, "cha2": 5}
    start, end = summary["start_pose"], summary["final_pose"]
    # back near the start (within half a body length) after walking there and back
    assert math.hypot(end["x"] - start["x"], end["y"] - start["y"]) < LENGTH / 2
    assert summary["distance_m"] > 0.5  # ten quarter-lengths of 7 cm, and the trot's sway
    assert summary["collisions"] == 0
    # each cha1 and cha2 goes about a quarter of the body's length (0.07 m) its own way
    rows = list(csv.DictReader(open(tmp_path / "trajectory.csv", encoding="utf-8")))
    heading = math.radians(start["heading_deg"])
    moves, begun = [], None
    for row in rows + [{"translate": "0", "x": rows[-1]["x"], "y": rows[-1]["y"]}]:
        x, y, t = float(row["x"]), float(row["y"]), float(row["translate"])
        if t and begun is None:
            begun = (x, y, t)
        elif not t and begun is not None:
            ahead = (x - begun[0]) * math.cos(heading) + (y - begun[1]) * math.sin(heading)
            moves.append(math.copysign(1, begun[2]) * ahead)
            begun = None
    assert len(moves) == 10
    assert all(0.5 * LENGTH / 4 < m < 1.5 * LENGTH / 4 for m in moves), moves


def test_a_seeded_lockstep_run_of_the_dog_repeats_exactly(tmp_path):
    runs = []
    for name in ("one", "two"):
        result = snarpy("run", "chacha", "--robot", "aibo", "--seed", "7",
                        "--out", str(tmp_path / name))
        assert result.returncode == 0, result.stderr
        runs.append((tmp_path / name / "trajectory.csv").read_text())
    assert runs[0] == runs[1]
