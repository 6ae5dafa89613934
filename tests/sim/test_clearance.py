"""The robot's clearance, trajectory.csv's ``min_range_m``: how close its footprint came
to a wall or a box, from the geometry alone."""

from __future__ import annotations

import csv
import math

import pytest

from snarpy.sim import Brain, run_brain
from snarpy.sim.clearance import clearances
from snarpy.sim.robots.pioneer import OUTLINE
from snarpy.sim.world import load_world

# a wall whose near face is at x = 1.95, and a square box standing on its corner
WORLD = """
description = "a wall and a diamond"
[robot]
x = 0.0
y = 0.0
[[walls]]
from = [2.0, -3.0]
to = [2.0, 3.0]
[[boxes]]
center = [0.0, -3.0]
size = [1.0, 1.0]
heading = 45.0
"""


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "world.toml"
    path.write_text(WORLD)
    return load_world(str(path))


def test_the_clearance_is_the_footprint_s_distance_to_the_nearest_obstacle(spec):
    xmin, xmax, ymin, ymax = OUTLINE
    ahead, sideways, touching = clearances(spec, OUTLINE, [(0, 0, 0), (1.0, 0, 90), (1.74, 0, 0)])
    assert ahead == pytest.approx(1.95 - xmax)  # the front edge, facing the wall
    assert sideways == pytest.approx(1.95 - 1.0 - ymax)  # turned: its right side faces it
    assert touching == pytest.approx(0.0, abs=1e-9)
    # the diamond's top corner (0, -3 + 0.707) against the robot's bottom edge
    below = clearances(spec, OUTLINE, [(0.0, -1.5, 0)])[0]
    assert below == pytest.approx(-1.5 + ymin + 3 - math.sqrt(0.5))
    # turned 45 degrees to the wall, its front right corner is nearest to the wall's face
    corner = clearances(spec, OUTLINE, [(1.0, 0.0, 45)])[0]
    assert corner == pytest.approx(1.95 - 1.0 - (xmax - ymin) * math.sqrt(0.5))


def test_a_world_with_nothing_in_it_has_no_clearance():
    assert math.isnan(clearances(load_world("empty"), OUTLINE, [(0, 0, 0)])[0])
    assert len(clearances(load_world("walls"), OUTLINE, [])) == 0


class Ram(Brain):
    """Straight at the wall ahead, until it stalls."""

    def step(self):
        self.robot.move(0.5, 0)
        if self.robot.stall:
            self.finish("stalled")


def test_a_run_reports_its_clearance_each_tick_and_the_nearest_in_its_summary(spec, tmp_path):
    summary = run_brain(Ram, world=spec.path, duration=20, out_dir=tmp_path)
    assert summary["ended"] == "stalled"
    with open(tmp_path / "trajectory.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    column = [float(r["min_range_m"]) for r in rows]
    assert column[0] == pytest.approx(1.95 - OUTLINE[1], abs=1e-3)  # at the start
    assert column == sorted(column, reverse=True)  # nearer and nearer
    assert column[-1] < 0.01 and rows[-1]["stall"] == "1"  # touching the wall
    assert summary["min_range_m"] == pytest.approx(min(column), abs=1e-4)


def test_in_an_empty_world_the_column_is_empty_and_the_summary_says_none(tmp_path):
    summary = run_brain(Ram, world="empty", duration=1, out_dir=tmp_path)
    with open(tmp_path / "trajectory.csv", newline="") as f:
        assert {r["min_range_m"] for r in csv.DictReader(f)} == {""}
    assert summary["min_range_m"] is None
