"""Worlds: a TOML data file describing a flat floor, walls, boxes and the robot's start.

The format (every length in metres, every angle in degrees, counter-clockwise from +x)::

    description = "one line shown by `snarpy worlds`"     # required

    [robot]                     # required: where the robot starts
    x = -3.0
    y = -2.0
    heading = 45.0              # optional, default 0

    [room]                      # optional: a closed rectangle of walls centred on (0, 0)
    size = [8.0, 6.0]           # inside width (x) and depth (y)
    thickness = 0.1             # optional, default 0.1
    height = 0.5                # optional, default 0.5
    colour = "white"            # optional, default "grey"

    [[walls]]                   # optional, any number: a straight wall segment
    from = [-1.0, 0.0]
    to = [1.0, 0.0]
    thickness = 0.1             # optional, default 0.1
    height = 0.5                # optional, default 0.5
    colour = [0.2, 0.4, 0.9]    # optional: a palette name or RGB, each 0..1; default "grey"

    [[boxes]]                   # optional, any number: a box standing on the floor
    name = "crate"              # optional; named obstacles show in summaries and pictures
    center = [1.5, 1.0]
    size = [0.6, 0.6]           # footprint along its own x and y; a third number is height
    heading = 30.0              # optional, default 0
    colour = "red"              # optional, default "orange"

    [floor]                     # optional
    friction = 0.8              # optional, default 0.8

Colours are the palette's names (``snarpy.sim.colours``: red, orange, yellow, green,
blue, purple, white, grey, black) or three numbers, RGB each 0..1; the camera sees them
and trajectory.png draws them. Unknown keys are errors (a typo never silently drops a
wall). Any mistake raises ``WorldError`` naming the file and the field, e.g.
``walls.toml: boxes[2].size: expected 2 or 3 positive numbers``. Bundled worlds live in
``worlds/NAME.toml``; ``--world`` takes a bundled name or a path.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snarpy.errors import SnarpyError
from snarpy.resources import data_dir
from snarpy.sim.colours import DEFAULTS, NAMES, PALETTE, parse

DEFAULT_THICKNESS = 0.1
DEFAULT_HEIGHT = 0.5
DEFAULT_BOX_HEIGHT = 0.5
DEFAULT_FRICTION = 0.8
START_CLEARANCE = 0.3  # m between the start point and any obstacle (the Pioneer's half length)
# Physics: 20 steps per simulated second (two per 10 Hz brain tick; PMLb's 0.25 s sleep is
# five) and 40 solver iterations. Measured here: at full speed a step is under 4 cm against
# 10 cm walls and nothing passes through. The iterations keep a straight drive straight:
# the solver favours one wheel's motor when it has not converged, and over 20 s at half
# speed the Pioneer yawed 6.4 degrees with 20 iterations, 2 with 30, under 1 with 40. A
# step costs about 30-40 us; a sensing tick as Avoid reads it (6 sonars, 18 rays) about
# 40-55 us, all 16 sonars (48 rays) 70-100 us.
TIME_STEP = 1 / 20
SOLVER_ITERATIONS = 40


class WorldError(SnarpyError):
    """A world file is missing, is not TOML, or has a bad field (the message names both)."""


@dataclass(frozen=True)
class Obstacle:
    """A box standing on the floor: centre, footprint (length along its heading, width), height."""

    kind: str  # "wall" or "box"
    name: str
    x: float
    y: float
    length: float
    width: float
    height: float
    heading: float  # degrees
    colour: tuple[float, float, float] | None = None  # RGB 0..1; None: the kind's default

    @property
    def rgb(self) -> tuple[float, float, float]:
        """Its colour, RGB each 0..1 (a wall's default is grey, a box's orange)."""
        return self.colour or PALETTE[DEFAULTS[self.kind]]

    def corners(self) -> list[tuple[float, float]]:
        """The footprint's four corners, counter-clockwise, in world metres."""
        c, s = math.cos(math.radians(self.heading)), math.sin(math.radians(self.heading))
        hl, hw = self.length / 2, self.width / 2
        return [
            (self.x + c * dx - s * dy, self.y + s * dx + c * dy)
            for dx, dy in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))
        ]

    def clearance(self, x: float, y: float) -> float:
        """Distance in metres from the point (x, y) to the footprint (0 inside it)."""
        c, s = math.cos(math.radians(self.heading)), math.sin(math.radians(self.heading))
        dx, dy = x - self.x, y - self.y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ox = max(abs(lx) - self.length / 2, 0.0)
        oy = max(abs(ly) - self.width / 2, 0.0)
        return math.hypot(ox, oy)


@dataclass(frozen=True)
class Pose:
    """A planar pose: metres and degrees (heading counter-clockwise from +x)."""

    x: float
    y: float
    heading: float


@dataclass(frozen=True)
class WorldSpec:
    """A parsed world file."""

    name: str
    path: Path
    description: str
    start: Pose
    obstacles: tuple[Obstacle, ...]
    friction: float = DEFAULT_FRICTION
    extra: dict[str, Any] = field(default_factory=dict)

    def bounds(self, margin: float = 0.3) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) around every obstacle and the start point."""
        xs = [self.start.x] + [x for o in self.obstacles for x, _ in o.corners()]
        ys = [self.start.y] + [y for o in self.obstacles for _, y in o.corners()]
        return min(xs) - margin, max(xs) + margin, min(ys) - margin, max(ys) + margin


class _Fields:
    """Reads one table of a world file, naming the file and field in every error."""

    def __init__(self, path: Path, where: str, table: Any, allowed: set[str]) -> None:
        self.path, self.where = path, where
        if not isinstance(table, dict):
            self.fail("", f"expected a table, got {_show(table)}")
        unknown = sorted(set(table) - allowed)
        if unknown:
            self.fail(unknown[0], f"unknown field (allowed: {', '.join(sorted(allowed))})")
        self.table = table

    def fail(self, key: str, message: str) -> None:
        name = f"{self.where}.{key}" if self.where and key else (self.where or key)
        raise WorldError(f"{self.path}: {name}: {message}")

    def number(self, key: str, default: float | None = None, positive: bool = False) -> float:
        if key not in self.table:
            if default is None:
                self.fail(key, "missing (a number is required)")
            return float(default)
        value = self.table[key]
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not number or not math.isfinite(value):
            self.fail(key, f"expected a number, got {_show(value)}")
        if positive and value <= 0:
            self.fail(key, f"expected a positive number, got {value}")
        return float(value)

    def numbers(self, key: str, counts: tuple[int, ...], positive: bool = False) -> list[float]:
        wanted = " or ".join(str(n) for n in counts)
        kind = "positive numbers" if positive else "numbers"
        if key not in self.table:
            self.fail(key, f"missing ({wanted} {kind} are required)")
        value = self.table[key]
        ok = (
            isinstance(value, list)
            and len(value) in counts
            and all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                for v in value
            )
        )
        if not ok or (positive and any(v <= 0 for v in value)):
            self.fail(key, f"expected {wanted} {kind}, got {_show(value)}")
        return [float(v) for v in value]

    def colour(self, key: str = "colour") -> tuple[float, float, float] | None:
        if key not in self.table:
            return None
        rgb = parse(self.table[key])
        if rgb is None:
            self.fail(key, f"expected a colour ({', '.join(NAMES)}) or three numbers "
                           f"0..1 (RGB), got {_show(self.table[key])}")
        return rgb

    def text(self, key: str, default: str | None = None) -> str:
        if key not in self.table:
            if default is None:
                self.fail(key, "missing (a string is required)")
            return default
        value = self.table[key]
        if not isinstance(value, str):
            self.fail(key, f"expected a string, got {_show(value)}")
        return value


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _table_list(path: Path, data: dict, key: str) -> list:
    value = data.get(key, [])
    if not isinstance(value, list):
        raise WorldError(
            f"{path}: {key}: expected an array of tables ([[{key}]]), got {_show(value)}"
        )
    return value


def _wall(name: str, x0: float, y0: float, x1: float, y1: float, thick: float, height: float,
          colour: tuple[float, float, float] | None) -> Obstacle:
    length = math.hypot(x1 - x0, y1 - y0)
    heading = math.degrees(math.atan2(y1 - y0, x1 - x0))
    # extend each end by half the thickness so that walls meeting at a corner close it
    return Obstacle(
        "wall", name, (x0 + x1) / 2, (y0 + y1) / 2, length + thick, thick, height, heading, colour
    )


def parse_world(path: Path, text: str) -> WorldSpec:
    """Parse world-file text (``path`` is only used in messages and for the name)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise WorldError(f"{path}: not valid TOML: {error}") from None
    top = _Fields(path, "", data, {"description", "robot", "room", "walls", "boxes", "floor"})
    description = top.text("description")
    if "robot" not in data:
        top.fail("robot", "missing (a [robot] table with x and y is required)")
    robot = _Fields(path, "robot", data["robot"], {"x", "y", "heading"})
    start = Pose(robot.number("x"), robot.number("y"), robot.number("heading", 0.0))
    obstacles = _room(path, data) + _walls(path, data) + _boxes(path, data)
    friction = DEFAULT_FRICTION
    if "floor" in data:
        friction = _Fields(path, "floor", data["floor"], {"friction"}).number(
            "friction", DEFAULT_FRICTION
        )
        if friction < 0:
            raise WorldError(f"{path}: floor.friction: expected a number >= 0, got {friction}")
    for o in obstacles:
        if o.clearance(start.x, start.y) < START_CLEARANCE:
            raise WorldError(
                f"{path}: robot: the start ({start.x:g}, {start.y:g}) is within "
                f"{START_CLEARANCE} m of {o.kind} '{o.name}'"
            )
    return WorldSpec(path.stem, path, description, start, tuple(obstacles), friction)


def _room(path: Path, data: dict) -> list[Obstacle]:
    """The four walls of the ``[room]`` table, if there is one."""
    if "room" not in data:
        return []
    room = _Fields(path, "room", data["room"], {"size", "thickness", "height", "colour"})
    w, d = room.numbers("size", (2,), positive=True)
    thick = room.number("thickness", DEFAULT_THICKNESS, positive=True)
    height = room.number("height", DEFAULT_HEIGHT, positive=True)
    colour = room.colour()
    hx, hy = w / 2 + thick / 2, d / 2 + thick / 2
    return [
        _wall(name, *a, *b, thick, height, colour)
        for name, a, b in (
            ("south wall", (-hx, -hy), (hx, -hy)),
            ("east wall", (hx, -hy), (hx, hy)),
            ("north wall", (hx, hy), (-hx, hy)),
            ("west wall", (-hx, hy), (-hx, -hy)),
        )
    ]


def _walls(path: Path, data: dict) -> list[Obstacle]:
    """The ``[[walls]]`` segments."""
    walls = []
    allowed = {"name", "from", "to", "thickness", "height", "colour"}
    for i, item in enumerate(_table_list(path, data, "walls")):
        wall = _Fields(path, f"walls[{i}]", item, allowed)
        x0, y0 = wall.numbers("from", (2,))
        x1, y1 = wall.numbers("to", (2,))
        if (x0, y0) == (x1, y1):
            wall.fail("to", "a wall's ends must differ")
        walls.append(
            _wall(
                wall.text("name", f"wall {i}"), x0, y0, x1, y1,
                wall.number("thickness", DEFAULT_THICKNESS, positive=True),
                wall.number("height", DEFAULT_HEIGHT, positive=True), wall.colour(),
            )
        )
    return walls


def _boxes(path: Path, data: dict) -> list[Obstacle]:
    """The ``[[boxes]]``."""
    boxes = []
    for i, item in enumerate(_table_list(path, data, "boxes")):
        box = _Fields(path, f"boxes[{i}]", item, {"name", "center", "size", "heading", "colour"})
        cx, cy = box.numbers("center", (2,))
        size = box.numbers("size", (2, 3), positive=True)
        height = size[2] if len(size) == 3 else DEFAULT_BOX_HEIGHT
        boxes.append(
            Obstacle(
                "box", box.text("name", f"box {i}"), cx, cy, size[0], size[1], height,
                box.number("heading", 0.0), box.colour(),
            )
        )
    return boxes


def resolve_world(name_or_path: str | Path) -> Path:
    """A bundled world's file by name (``walls``), or the given path to a world file."""
    text = str(name_or_path)
    candidate = Path(text).expanduser()
    if candidate.suffix or "/" in text or candidate.exists():
        if not candidate.is_file():
            raise WorldError(f"{candidate}: no such world file")
        return candidate
    bundled = data_dir("worlds") / f"{text}.toml"
    if not bundled.is_file():
        names = ", ".join(name for name, _ in list_worlds())
        raise WorldError(f"no bundled world '{text}' (bundled: {names}; or give a path)")
    return bundled


def load_world(name_or_path: str | Path) -> WorldSpec:
    """Read and check a world file; raises ``WorldError`` naming the file and field."""
    path = resolve_world(name_or_path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise WorldError(f"{path}: cannot read: {error}") from None
    return parse_world(path, text)


def list_worlds() -> list[tuple[str, str]]:
    """(name, description) of every bundled world, sorted by name."""
    found = []
    for path in sorted(data_dir("worlds").glob("*.toml")):
        try:
            found.append((path.stem, load_world(path).description))
        except WorldError as error:
            found.append((path.stem, f"(broken: {error})"))
    return found


class World:
    """A WorldSpec built in a pybullet client: floor, static obstacles and physics settings.

    Collision groups: the floor and obstacles are in group 1 (``WORLD_GROUP``); a robot puts
    its own links in group 2 so that range-sensor rays cast with mask 1 never see the robot.
    """

    WORLD_GROUP = 1
    ROBOT_GROUP = 2

    def __init__(
        self,
        spec: WorldSpec,
        client: int,
        time_step: float = TIME_STEP,
        solver_iterations: int = SOLVER_ITERATIONS,
    ) -> None:
        from snarpy.sim.bullet import p

        self.spec, self.client, self.time_step = spec, client, time_step
        self._step_simulation = p.stepSimulation  # bound once: step() is the hottest call
        self.steps = 0  # physics steps taken: what was read of the world is good until the next
        cid = {"physicsClientId": client}
        if p.getNumBodies(**cid):  # a new client is empty already: 6 ms of a run's start
            p.resetSimulation(**cid)
        p.setGravity(0, 0, -9.81, **cid)
        p.setPhysicsEngineParameter(
            fixedTimeStep=time_step, numSolverIterations=solver_iterations, numSubSteps=0, **cid
        )
        p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, **cid)
        plane = p.createCollisionShape(p.GEOM_PLANE, **cid)
        self.floor_id = p.createMultiBody(0, plane, **cid)
        p.changeDynamics(self.floor_id, -1, lateralFriction=spec.friction, **cid)
        self.obstacle_names: dict[int, str] = {}
        for o in spec.obstacles:
            half = [o.length / 2, o.width / 2, o.height / 2]
            shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, **cid)
            visual = p.createVisualShape(
                p.GEOM_BOX, halfExtents=half, rgbaColor=[*o.rgb, 1], **cid
            )
            body = p.createMultiBody(
                0, shape, visual, [o.x, o.y, o.height / 2],
                p.getQuaternionFromEuler([0, 0, math.radians(o.heading)]), **cid,
            )
            self.obstacle_names[body] = o.name
        for body in [self.floor_id, *self.obstacle_names]:
            p.setCollisionFilterGroupMask(body, -1, self.WORLD_GROUP, -1, **cid)

    def look_from_above(self) -> None:
        """Point the GUI camera down at the middle of the world."""
        from snarpy.sim.bullet import p

        xmin, xmax, ymin, ymax = self.spec.bounds()
        p.resetDebugVisualizerCamera(
            cameraDistance=max(xmax - xmin, ymax - ymin) * 0.9, cameraYaw=0, cameraPitch=-75,
            cameraTargetPosition=[(xmin + xmax) / 2, (ymin + ymax) / 2, 0],
            physicsClientId=self.client,
        )

    def step(self) -> None:
        """Advance the physics by one time step."""
        self._step_simulation(physicsClientId=self.client)
        self.steps += 1
