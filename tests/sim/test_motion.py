"""The Pioneer moves through its wheel motors: straight, turning in place, not at all on ice."""

from __future__ import annotations

import math

import pytest

from snarpy.errors import SnarpyError
from snarpy.sim.robots.pioneer import MAX_SPEED, MAX_TURN


def turned(a: float, b: float) -> float:
    return (b - a + 180) % 360 - 180


def test_full_speed_forward_for_two_seconds_goes_straight(sim):
    s = sim("empty")
    s.run(0.5)  # settle on the floor
    start = s.robot.pose
    s.robot.move(1, 0)
    s.run(2.0)
    end = s.robot.pose
    travelled = math.hypot(end.x - start.x, end.y - start.y)
    # 1.5 m at full speed, less a little while the limited torque accelerates it
    assert 0.9 * 2 * MAX_SPEED < travelled <= 2 * MAX_SPEED
    assert abs(turned(start.heading, end.heading)) < 2.0
    assert abs(end.y - start.y) < 0.05


def test_backward_goes_backward(sim):
    s = sim("empty")
    s.run(0.5)
    start = s.robot.pose
    s.robot.move(-0.5, 0)
    s.run(1.0)
    assert s.robot.pose.x < start.x - 0.3


def test_positive_rotate_turns_left_in_place(sim):
    s = sim("empty")
    s.run(0.5)
    start = s.robot.pose
    s.robot.move(0, 0.5)
    s.run(1.0)
    end = s.robot.pose
    assert math.hypot(end.x - start.x, end.y - start.y) < 0.05
    expected = math.degrees(0.5 * MAX_TURN)
    assert 0.8 * expected < turned(start.heading, end.heading) <= 1.02 * expected


def test_negative_rotate_turns_right(sim):
    s = sim("empty")
    s.run(0.5)
    start = s.robot.pose
    s.robot.move(0, -0.3)
    s.run(1.0)
    assert turned(start.heading, s.robot.pose.heading) < -20


def test_with_zero_wheel_friction_the_robot_does_not_move(sim):
    s = sim("empty", wheel_friction=0.0)
    s.run(0.5)
    start = s.robot.pose
    s.robot.move(1, 0)
    s.run(2.0)
    end = s.robot.pose
    assert math.hypot(end.x - start.x, end.y - start.y) < 0.02


def test_move_clips_to_the_unit_range_and_refuses_nan(sim):
    robot = sim("empty").robot
    robot.move(5, -7)
    assert (robot.translate, robot.rotate) == (1.0, -1.0)
    robot.stop()
    assert (robot.translate, robot.rotate) == (0.0, 0.0)
    with pytest.raises(SnarpyError):
        robot.move(float("nan"), 0)


def test_driving_into_a_wall_counts_one_collision(sim):
    s = sim("""
description = "a wall ahead"
[robot]
x = 0.0
y = 0.0
[[walls]]
from = [1.0, -2.0]
to = [1.0, 2.0]
""")
    s.robot.move(0.5, 0)
    s.run(4.0)
    assert s.robot.stall
    assert s.robot.collisions == 1
    assert s.robot.pose.x < 1.0 - 0.21  # the body's front stops at the wall
    s.robot.move(-0.5, 0)
    s.run(1.0)
    assert not s.robot.stall


@pytest.mark.parametrize("heading", [0, 30, 60])
@pytest.mark.parametrize("rotate", [0.0, 0.3])
def test_the_pioneer_never_passes_through_a_wall_at_full_speed(sim, heading, rotate):
    s = sim(f"""
description = "a thin wall ahead"
[robot]
x = 0.0
y = 0.0
heading = {heading}
[[walls]]
from = [1.0, -5.0]
to = [1.0, 5.0]
""")
    s.robot.move(1, rotate)
    deepest = -math.inf
    for _ in range(round(6 / s.world.time_step)):
        s.world.step()
        s.robot.check_contact()
        deepest = max(deepest, s.robot.pose.x)
    assert s.robot.collisions >= 1 or rotate  # a turning robot may glance off
    assert deepest < 0.95 - 0.10  # the axle stays well short of the wall's near face


def test_the_pose_is_asked_of_pybullet_once_a_physics_step_and_is_never_stale(sim,
                                                                              monkeypatch):
    from snarpy.sim.robots import contract

    s = sim("empty")
    asked = []
    real = contract.p.getBasePositionAndOrientation
    monkeypatch.setattr(contract.p, "getBasePositionAndOrientation",
                        lambda *a, **k: asked.append(1) or real(*a, **k))
    s.robot.move(1.0, 0.0)
    seen = []
    for _ in range(20):
        s.world.step()
        first = s.robot.pose
        assert s.robot.pose == first  # a second question: the same answer, no call
        s.robot.sense()  # the sensors' frame: one call, and the pose from it
        assert s.robot.pose == first
        (x, y, _), _ = real(s.robot.body, physicsClientId=s.robot.client)
        assert (first.x, first.y) == (x, y)  # what pybullet says now
        seen.append(first.x)
    assert len(asked) == 2 * 20  # pose, then sense: each step's one of each
    assert seen == sorted(seen) and seen[-1] > seen[0]  # it moved, and each pose said so
