"""What a run's replay needs, recorded from the robot interface while the run goes.

A ``Recorder`` is a watcher of the brain runner: it is handed the world and the robot at
the start (``start``), once per brain tick after sensing (``tick``) and once at the end
(``end``). It reads the robot's public state (``pose``, ``range``, ``stall``,
``collisions``, ``contact_points``, and its ``footprint`` and beams once) and the world's
obstacles, and changes nothing.

What is kept, and how small (a 10-robot-minute Pioneer run is about 6000 ticks):
positions in millimetres, headings in tenths of a degree, the range readings the brain
made in centimetres (``Frames``), written as integers in columns (about 84 bytes a tick
in JSON, 0.50 MB for ten minutes).
Past ``MAX_FRAMES`` ticks (20 robot minutes at 10 Hz) every k-th tick is kept, the
smallest k that fits, and always the last one: a long run's page stays under about 1.1 MB
of frames, and its replay steps k ticks at a time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

MAX_FRAMES = 12_000
#: Obstacle colours by kind, when the world gives none (those of trajectory.png).
KIND_COLOURS = {"wall": "#8c8c99", "box": "#d98033"}

COLUMNS = ("t", "x", "y", "h", "stall", "collisions")


def scene(world: Any, robot: Any) -> dict[str, Any]:
    """The still part of a run's picture: the world's obstacles and the robot's shape.

    ``world`` is the runner's world (``world.spec``: name, obstacles, bounds); ``robot``
    a robot (its ``name``, ``footprint`` in its own frame and its range beams). Lengths
    in metres, angles in degrees.
    """
    spec = world.spec
    obstacles = [
        {
            "kind": o.kind,
            "name": o.name,
            "colour": getattr(o, "colour", None) or KIND_COLOURS.get(o.kind, "#999999"),
            "points": [[round(x, 4), round(y, 4)] for x, y in o.corners()],
        }
        for o in spec.obstacles
    ]
    beams = [
        [round(b.x, 4), round(b.y, 4), round(b.heading, 2), round(b.cone, 2), round(b.max_range, 3)]
        for b in (robot.range[i].geometry for i in range(len(robot.range)))
    ]
    return {
        "world": {"name": spec.name, "bounds": [round(v, 3) for v in spec.bounds()],
                  "obstacles": obstacles},
        "robot": {"name": robot.name, "footprint": [round(v, 4) for v in robot.footprint],
                  "beams": beams},
    }


class Frames:
    """The ticks of a run. Kept as they come (a tick costs a few appends) and written as
    integer columns: ``t`` (ms), ``x``, ``y`` (mm), ``h`` (0.1 deg), ``stall`` (0/1),
    ``collisions`` (count so far) and ``r`` (cm, one per beam, row after row; -1 for a
    beam the brain did not read in that tick).

    The readings are what the brain read, not the whole ring: recording all would make
    every tick cast every beam. A tick's are known only once the next tick starts (a
    higher brain's questions come during the tick), so ``since`` leaves the last row out
    until ``end``."""

    def __init__(self) -> None:
        self.rows: list[tuple[float, float, float, float, int, int]] = []
        self.readings: list[Sequence[float]] = []
        self.ended = False

    def __len__(self) -> int:
        return len(self.rows)

    def add(self, t: float, robot: Any) -> None:
        """Keep the robot's state at robot time ``t`` (seconds)."""
        pose = robot.pose
        self.rows.append((t, pose.x, pose.y, pose.heading, robot.stall, robot.collisions))
        self.readings.append(robot.range.sensed)  # filled in as the tick's reads come

    def last_time(self) -> float | None:
        return self.rows[-1][0] if self.rows else None

    def since(self, start: int) -> dict[str, list[int]]:
        """The columns from row ``start`` on (what a live page has not seen yet), but
        for the tick still going on, until ``ended``."""
        return self._columns(range(start, len(self.rows) - (not self.ended)))

    def decimated(self, limit: int = MAX_FRAMES) -> dict[str, Any]:
        """The columns with at most ``limit`` rows: every k-th, and the last (see module)."""
        n = len(self.rows)
        stride = max(1, math.ceil(n / limit)) if n else 1
        rows = list(range(0, n, stride))
        if n and rows[-1] != n - 1:
            rows[-1] = n - 1  # the final pose is what a replay must end on
        return {**self._columns(rows), "stride": stride}

    def _columns(self, rows: Sequence[int]) -> dict[str, list[int]]:
        if not rows:
            return {name: [] for name in (*COLUMNS, "r")}
        table = np.array([self.rows[i] for i in rows], dtype=float)
        scaled = np.rint(table * _SCALES).astype(np.int64)
        out = {name: scaled[:, k].tolist() for k, name in enumerate(COLUMNS)}
        readings = np.array([self.readings[i] for i in rows], dtype=float)
        centimetres = np.where(np.isnan(readings), -1.0, np.rint(readings * 100))
        out["r"] = centimetres.astype(np.int64).ravel().tolist()
        return out


# ms, mm, mm, tenths of a degree, and the two counts as they are
_SCALES = np.array([1000.0, 1000.0, 1000.0, 10.0, 1.0, 1.0])


class Recorder:
    """A runner watcher that keeps everything a replay page draws (see module)."""

    def __init__(self) -> None:
        self.scene: dict[str, Any] | None = None
        self.frames = Frames()
        self.contacts: list[list[float]] = []

    def start(self, world: Any, robot: Any) -> None:
        self.scene = scene(world, robot)

    def tick(self, t: float, robot: Any) -> None:
        self.frames.add(t, robot)
        self._contacts(t, robot)

    def end(self, t: float, robot: Any) -> None:
        """The final state: kept as the last frame unless a tick at ``t`` already is."""
        if self.frames.last_time() != t:
            self.tick(t, robot)
        else:
            self._contacts(t, robot)
        self.frames.ended = True  # every row's readings are in

    def _contacts(self, t: float, robot: Any) -> None:
        # robot.contact_points grows by one at each new collision; note when we saw it
        for x, y in robot.contact_points[len(self.contacts):]:
            self.contacts.append([round(t, 3), round(x, 3), round(y, 3)])

    def data(self) -> dict[str, Any]:
        """The page's run data (without the higher brain's timeline)."""
        if self.scene is None:
            raise RuntimeError("Recorder.data() before start(): the runner never began")
        return {**self.scene, "frames": self.frames.decimated(), "contacts": self.contacts}
