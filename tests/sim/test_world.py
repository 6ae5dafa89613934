"""World files: the bundled worlds load, and every kind of bad file is named precisely."""

from __future__ import annotations

import subprocess
import sys

import pytest

from snarpy.sim import colours
from snarpy.sim.bullet import connect, disconnect, p
from snarpy.sim.outputs import Trajectory, plot_trajectory
from snarpy.sim.world import World, WorldError, list_worlds, load_world

GOOD = """
description = "test room"
[robot]
x = 0.0
y = 0.0
[room]
size = [4.0, 3.0]
[[walls]]
from = [1.0, -1.0]
to = [1.0, 1.0]
[[boxes]]
name = "crate"
center = [-1.0, 0.8]
size = [0.4, 0.4, 0.3]
heading = 45
"""


def test_bundled_worlds_are_listed_with_descriptions():
    worlds = dict(list_worlds())
    assert {"walls", "empty", "corridor", "cluttered", "colours"} <= set(worlds)
    assert all(description and "broken" not in description for description in worlds.values())


@pytest.mark.parametrize("name", ["walls", "empty", "corridor", "cluttered", "colours"])
def test_each_bundled_world_loads(name):
    spec = load_world(name)
    assert spec.name == name and spec.description


def test_walls_is_a_closed_room_with_obstacles():
    spec = load_world("walls")
    kinds = [o.kind for o in spec.obstacles]
    assert kinds.count("wall") >= 4 and kinds.count("box") >= 3


def test_a_world_file_by_path(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(GOOD)
    spec = load_world(str(path))
    assert spec.name == "mine"
    assert spec.start.x == 0.0 and spec.start.heading == 0.0
    assert len(spec.obstacles) == 4 + 1 + 1
    crate = spec.obstacles[-1]
    assert (crate.name, crate.height, crate.heading) == ("crate", 0.3, 45.0)


def _with(old: str, new: str) -> str:
    assert old in GOOD
    return GOOD.replace(old, new)


BAD = [
    ("not toml", "description = \n", "not valid TOML"),
    ("no description", _with('description = "test room"', ""), "description: missing"),
    ("description not text", _with('"test room"', "3"), "description: expected a string"),
    ("no robot", _with("[robot]\nx = 0.0\ny = 0.0", ""), "robot: missing"),
    ("robot x missing", _with("x = 0.0\n", ""), "robot.x: missing"),
    ("robot y not a number", _with("y = 0.0", 'y = "north"'), "robot.y: expected a number"),
    ("heading is a bool", _with("y = 0.0", "y = 0.0\nheading = true"),
     "robot.heading: expected a number"),
    ("unknown top-level field", _with("[room]", "colour = 1\n[room]"), "colour: unknown field"),
    ("typo in a box", _with('name = "crate"', 'nmae = "crate"'), "boxes[0].nmae: unknown field"),
    ("box size count", _with("size = [0.4, 0.4, 0.3]", "size = [0.4]"),
     "boxes[0].size: expected 2 or 3 positive numbers"),
    ("negative box size", _with("size = [0.4, 0.4, 0.3]", "size = [0.4, -0.4]"),
     "boxes[0].size: expected 2 or 3 positive numbers"),
    ("box without center", _with("center = [-1.0, 0.8]\n", ""), "boxes[0].center: missing"),
    ("wall end not a pair", _with("to = [1.0, 1.0]", "to = 1.0"),
     "walls[0].to: expected 2 numbers"),
    ("zero-length wall", _with("to = [1.0, 1.0]", "to = [1.0, -1.0]"),
     "walls[0].to: a wall's ends must differ"),
    ("negative thickness", _with("to = [1.0, 1.0]", "to = [1.0, 1.0]\nthickness = -1"),
     "walls[0].thickness: expected a positive number"),
    ("room size", _with("size = [4.0, 3.0]", "size = [4.0, 0]"),
     "room.size: expected 2 positive numbers"),
    ("walls not an array of tables",
     "walls = 3\n" + _with("[[walls]]\nfrom = [1.0, -1.0]\nto = [1.0, 1.0]", ""),
     ": walls: expected an array of tables"),
    ("robot inside a box", _with("x = 0.0\ny = 0.0", "x = -1.0\ny = 0.8"),
     "robot: the start (-1, 0.8) is within"),
    ("negative floor friction", GOOD + "[floor]\nfriction = -0.5\n",
     "floor.friction: expected a number >= 0"),
    ("unknown colour", _with("heading = 45", 'heading = 45\ncolour = "teal"'),
     "boxes[0].colour: expected a colour (red, orange, yellow, green, blue, purple, white, "
     "grey, black) or three numbers 0..1 (RGB), got 'teal'"),
    ("rgb out of range", _with("to = [1.0, 1.0]", "to = [1.0, 1.0]\ncolour = [0, 128, 255]"),
     "walls[0].colour: expected a colour"),
    ("room colour not a colour", _with("size = [4.0, 3.0]", "size = [4.0, 3.0]\ncolour = 2"),
     "room.colour: expected a colour"),
]


@pytest.mark.parametrize(("case", "text", "message"), BAD, ids=[b[0] for b in BAD])
def test_a_bad_world_file_names_the_file_and_the_field(tmp_path, case, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(WorldError) as caught:
        load_world(str(path))
    assert str(path) in str(caught.value)
    assert message in str(caught.value)


def test_a_missing_world_file(tmp_path):
    with pytest.raises(WorldError, match="no such world file"):
        load_world(str(tmp_path / "nowhere.toml"))


def test_an_unknown_bundled_name_lists_the_bundled_ones():
    with pytest.raises(WorldError, match="no bundled world 'atlantis'.*walls"):
        load_world("atlantis")


def test_the_cli_reports_a_bad_world_in_one_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(_with("size = [4.0, 3.0]", "size = [4.0]"))
    done = subprocess.run(
        [sys.executable, "-m", "snarpy", "brain", "Avoid", "--world", str(path),
         "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"snarpy: error: {path}: room.size: expected 2 positive numbers, got [4.0]"
    ]
    assert "pybullet" not in done.stdout + done.stderr


def test_obstacles_take_a_palette_colour_or_rgb_and_default_to_grey_walls_and_orange_boxes(
        tmp_path):
    path = tmp_path / "painted.toml"
    path.write_text(_with("size = [4.0, 3.0]", 'size = [4.0, 3.0]\ncolour = "white"')
                    .replace("heading = 45", 'heading = 45\ncolour = "red"')
                    .replace("to = [1.0, 1.0]", "to = [1.0, 1.0]\ncolour = [0.2, 0.4, 1]"))
    spec = load_world(str(path))
    assert [o.rgb for o in spec.obstacles] == [colours.PALETTE["white"]] * 4 + [
        (0.2, 0.4, 1.0), colours.PALETTE["red"]]
    plain = load_world("walls")
    assert {o.colour for o in plain.obstacles} == {None}
    assert {(o.kind, o.rgb) for o in plain.obstacles} == {
        ("wall", (0.55, 0.55, 0.6)), ("box", (0.8, 0.5, 0.2))}


def test_the_scene_shows_each_obstacle_in_its_colour_and_old_worlds_as_before():
    client = connect()
    try:
        for name in ("walls", "colours"):
            world = World(load_world(name), client)
            shown = {}
            for body, obstacle in world.obstacle_names.items():
                rgba = p.getVisualShapeData(body, physicsClientId=client)[0][7]
                shown[obstacle] = tuple(round(c, 3) for c in rgba[:3])
            expected = {o.name: tuple(round(c, 3) for c in o.rgb) for o in world.spec.obstacles}
            assert shown == expected
        assert shown["red box"] == colours.PALETTE["red"]
    finally:
        disconnect(client)


def test_the_trajectory_picture_paints_obstacles_in_their_colours(tmp_path):
    import numpy as np
    from PIL import Image

    spec = load_world("colours")
    path = Trajectory()
    path.record(0.0, spec.start, 0.0, 0.0, False, 0)
    plot_trajectory(tmp_path / "t.png", spec, path, "colours")
    pixels = np.asarray(Image.open(tmp_path / "t.png").convert("RGB"), dtype=int).reshape(-1, 3)
    for name in ("red", "green", "blue", "yellow", "purple"):
        rgb = [round(255 * c) for c in colours.PALETTE[name]]
        assert (abs(pixels - rgb).max(axis=1) <= 2).sum() > 50, name


def test_a_world_built_in_a_used_client_starts_from_an_empty_one():
    """A new client is not reset (it is empty: a run's start saves the reset), a used one
    is: the second world holds its own floor and obstacles only, with its own settings."""
    client = connect()
    try:
        first = World(load_world("walls"), client)
        p.setGravity(0, 0, 5.0, physicsClientId=client)
        second = World(load_world("empty"), client, time_step=0.01)
        assert p.getNumBodies(physicsClientId=client) == 1 + len(second.spec.obstacles)
        assert p.getBodyUniqueId(0, physicsClientId=client) == second.floor_id
        engine = p.getPhysicsEngineParameters(physicsClientId=client)
        assert engine["gravityAccelerationZ"] == -9.81 and engine["fixedTimeStep"] == 0.01
        assert len(first.spec.obstacles) > 0
    finally:
        disconnect(client)
