"""The Pioneer's sonars read the geometry: a wall at a known distance, in every unit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from snarpy.errors import SnarpyError
from snarpy.sim.robots.pioneer import ARIA_SONARS
from snarpy.sim.sensors import UnknownGroup

# one wall 2 m ahead (its near face at x = 1.95) and one 1 m to the left (near face y = 0.95)
WALLS = """
description = "two walls"
[robot]
x = 0.0
y = 0.0
[[walls]]
from = [2.0, -3.0]
to = [2.0, 3.0]
[[walls]]
from = [-3.0, 1.0]
to = [1.5, 1.0]
"""


def front_expected() -> float:
    # sonar 3 sits at x = 0.166 pointing 10 deg left; of its three rays (5, 10, 15 deg)
    # the one at 5 deg is the shortest way to the wall; sonar 4 mirrors it
    return (1.95 - ARIA_SONARS[3][0] / 1000) / math.cos(math.radians(5))


def left_expected() -> float:
    # sonars 0 and 15 sit at y = 0.136 pointing straight left; the middle ray is shortest
    return 0.95 - ARIA_SONARS[0][1] / 1000


def test_the_front_group_reads_the_wall_ahead_in_every_unit(sim):
    s = sim(WALLS, noise=0.0)
    front = s.robot.range["front"]
    m = front_expected()
    assert [sensor.index for sensor in front] == [3, 4]
    for sensor in front:
        assert sensor.distance("METERS") == pytest.approx(m, abs=2e-3)
        assert sensor.distance() == pytest.approx(m / 0.80, abs=3e-3)  # ROBOTS by default
        assert sensor.distance("ROBOTS") == pytest.approx(m / 0.80, abs=3e-3)
        assert sensor.distance("CM") == pytest.approx(m * 100, abs=0.2)
        assert sensor.distance("MM") == pytest.approx(m * 1000, abs=2)
        assert sensor.distance("RAW") == pytest.approx(m * 1000, abs=2)
        assert sensor.distance("SCALED") == pytest.approx(m / 5.0, abs=1e-3)


def test_changing_units_changes_what_distance_returns(sim):
    s = sim(WALLS, noise=0.0)
    s.robot.range.units = "cm"
    assert s.robot.range.units == "CM"
    assert s.robot.range["front"][0].distance() == pytest.approx(front_expected() * 100, abs=0.2)
    assert s.robot.range.maxvalue == pytest.approx(500.0)
    with pytest.raises(SnarpyError, match="unknown range units 'furlongs'"):
        s.robot.range.units = "furlongs"


def test_the_side_groups_read_as_the_geometry_says(sim):
    s = sim(WALLS, noise=0.0)
    rng = s.robot.range
    for sensor in rng["left"]:
        assert sensor.distance("METERS") == pytest.approx(left_expected(), abs=2e-3)
    # nothing to the right or behind: those beams read their maximum range
    for group in ("right", "right-back", "back"):
        assert all(sensor.distance("METERS") == 5.0 for sensor in rng[group]), group
    # the front corners see the near walls, closer than the max range
    assert min(x.distance("METERS") for x in rng["left-front"]) < 2.0
    assert min(x.distance("METERS") for x in rng["right-front"]) > 1.95


def test_a_beam_that_hits_nothing_reads_max_range_and_never_sees_the_robot(sim):
    s = sim("empty", noise=0.0)
    assert [x.distance("METERS") for x in s.robot.range] == [5.0] * 16
    assert [x.distance("SCALED") for x in s.robot.range] == [1.0] * 16


def test_pyro_sensor_groups_and_indexing(sim):
    rng = sim("empty").robot.range
    assert len(rng) == 16 and rng.count == 16
    assert [x.index for x in rng["all"]] == list(range(16))
    assert [x.index for x in rng["left-front"]] == [1, 2]  # Pyro's simulator's binding
    assert [x.index for x in rng["right-front"]] == [5, 6]
    assert [x.index for x in rng["front-all"]] == [1, 2, 3, 4, 5, 6]
    assert [x.index for x in rng["back-all"]] == list(range(9, 15))
    assert rng[3].geometry.heading == 10 and rng[12].geometry.heading == 170
    with pytest.raises(UnknownGroup, match="unknown sensor group 'upstairs'"):
        rng["upstairs"]


def test_noise_is_seeded(sim):
    a = sim(WALLS, noise=0.05, seed=7).robot.range["front"][0].distance()
    b = sim(WALLS, noise=0.05, seed=7).robot.range["front"][0].distance()
    c = sim(WALLS, noise=0.05, seed=8).robot.range["front"][0].distance()
    assert a == b != c


# -- lazy sensing: what is read is cast, once a tick, and is of that tick -------------------

def drive(s, steps: int) -> None:
    """Physics steps with no sensing tick among them (the world moves on)."""
    for _ in range(steps):
        s.world.step()


def test_a_reading_is_of_the_current_tick(sim):
    s = sim(WALLS, noise=0.0)
    before = s.robot.range["front"][0].distance("METERS")
    s.robot.move(0.5, 0)
    drive(s, 10)  # half a second towards the wall ahead
    assert s.robot.range["front"][0].distance("METERS") == before  # still the old tick's
    s.robot.sense()  # a new tick
    after = s.robot.range["front"][0].distance("METERS")
    assert after < before - 0.1
    # the wall, seen from where the robot is now (it drifts a little off the axis)
    assert after == pytest.approx(front_expected() - s.robot.pose.x, abs=0.015)


def test_a_beam_first_read_after_the_world_moved_on_reads_as_at_its_tick(sim):
    """A higher brain's question may come between ticks: the answer is the tick's, as if
    it had been cast at the tick (noise and all)."""
    now, later = sim(WALLS, seed=3), sim(WALLS, seed=3)
    for s in (now, later):
        s.robot.move(0.5, 0.2)
        drive(s, 6)
        s.robot.sense()
    at_tick = [x.distance() for x in now.robot.range["front-all"]]
    drive(later, 3)
    assert [x.distance() for x in later.robot.range["front-all"]] == at_tick


def test_a_group_read_twice_in_a_tick_casts_once(sim):
    s = sim(WALLS)
    array = s.robot.range.array
    first = [x.distance() for x in s.robot.range["front"]]
    assert (array.batches, array.rays_cast) == (1, 2 * array.rays_per_beam)
    again = [x.distance() for x in s.robot.range["front"]]
    assert s.robot.range[3].distance() == first[0]  # one of them, by number
    assert again == first and array.batches == 1
    s.robot.sense()
    s.robot.range["front"]
    assert array.batches == 2  # a new tick reads anew


def test_unread_beams_are_not_cast_and_a_group_is_one_batch(sim):
    s = sim(WALLS)
    array = s.robot.range.array
    s.robot.range["front-left"]  # 1, 2, 3
    s.robot.range["front-all"]  # 1..6: only 4, 5, 6 are left to cast
    assert array.batches == 2 and array.rays_cast == 6 * array.rays_per_beam
    assert array._cast == [i in range(1, 7) for i in range(16)]
    assert len(s.robot.range.readings) == 16  # the whole ring: the other ten, together
    assert array.batches == 3 and array.rays_cast == 16 * array.rays_per_beam


def test_what_a_brain_reads_never_changes_a_reading(sim):
    """The noise of every beam is drawn every tick, read or not: a beam reads the same
    whichever others were read before it, so lazy sensing keeps a seeded run's path."""
    every, some = sim(WALLS, noise=0.05, seed=5), sim(WALLS, noise=0.05, seed=5)
    for tick in range(4):
        ring = every.robot.range.readings
        if tick % 2:
            assert some.robot.range[4].distance("METERS") == ring[4]
        for s in (every, some):
            s.robot.move(0.3, 0.3)
            drive(s, 2)
            s.robot.sense()
    assert [x.distance() for x in some.robot.range] == [x.distance() for x in every.robot.range]


def test_what_was_read_last_tick_is_cast_in_one_batch_with_the_first_read(sim):
    """A brain reads the same groups tick after tick: from its second tick on, its first
    read casts them all in one batch (Avoid's three groups: one batch, not three), and
    what it reads is what one group at a time reads; a beam nobody read stays uncast."""
    batched, single = sim(WALLS, noise=0.05, seed=7), sim(WALLS, noise=0.05, seed=7)
    groups = ("front", "left-front", "right-front")
    array = batched.robot.range.array
    for tick in range(4):
        batches = array.batches
        seen = [[x.distance() for x in batched.robot.range[g]] for g in groups]
        assert array.batches - batches == (3 if tick == 0 else 1)
        assert array._cast == [i in (1, 2, 3, 4, 5, 6) for i in range(16)]
        alone = single.robot.range.array
        alone._expected, alone._expected_set = (), frozenset()  # one group a batch
        batches = alone.batches
        for g, readings in zip(groups, seen, strict=True):
            assert [x.distance() for x in single.robot.range[g]] == readings
        assert alone.batches - batches == 3
        for s in (batched, single):
            s.robot.move(0.4, 0.2)
            drive(s, 2)
            s.robot.sense()


def test_a_beam_read_last_tick_only_is_cast_once_more_and_then_forgotten(sim):
    s = sim(WALLS)
    array = s.robot.range.array
    s.robot.range["front"]
    s.robot.range[0].distance()
    s.robot.sense()
    assert array.batches == 2
    s.robot.range["front"]  # also casts 0, read last tick, in the same batch
    assert (array.batches, array._cast[0]) == (3, True)
    s.robot.sense()
    s.robot.range["front"]  # 0 was not asked for last tick: not cast now
    assert (array.batches, array._cast[0]) == (4, False)
    array.read([0, 15])  # any sequence of beams will do
    s.robot.sense()
    s.robot.range["front"]
    assert array._cast == [i in (0, 3, 4, 15) for i in range(16)]


def test_the_noise_is_the_seeds_stream_drawn_tick_by_tick(sim):
    """Noise is drawn ahead in blocks (cheaper), but each tick's is what one draw a tick
    from the seed gives, across a block's end too."""
    from snarpy.sim.sensors import NOISE_TICKS

    s = sim(WALLS, noise=0.05, seed=11)
    array = s.robot.range.array
    stream = np.random.default_rng(11)
    n = len(array.beams)
    for tick in range(NOISE_TICKS + 3):
        if tick:
            array.aim(*s.robot.sensor_frame())
        assert array._normals == stream.standard_normal(n).tolist(), tick
