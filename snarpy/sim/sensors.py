"""The range-sensor core shared by every robot: beams cast as rays, read Pyro's way.

A ``Beam`` is one sonar or IR sensor: a position and heading on the robot, a cone width
and a maximum range. ``RangeArray`` samples each cone with a few rays and casts them
lazily: a sensing tick only notes where the robot is, and a beam is cast the first time
it is read in that tick, a group's unread beams together in one ``rayTestBatch``, and
the first cast of a tick takes along the beams asked for in the tick before (a brain reads
the same groups every tick: one batch a tick, not one a group); a brain that reads 6 of 16
sonars pays for 6 (Pyro's semantics hold: every reading is of the current tick). A beam
reads the nearest hit of its rays, clipped to its maximum range, with optional seeded
Gaussian noise. Rays are cast with the world's collision mask, so a robot never sees its
own wheels or legs.

``RangeDevice`` is what a brain sees as ``robot.range``: indexable by sensor number or by
Pyro group name (``robot.range["front"]``), each sensor with ``.distance(unit=None)``, in
the device's ``units`` (Pyro's default "ROBOTS": one unit is the robot's diameter).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from snarpy.errors import SnarpyError

UNITS = ("ROBOTS", "METERS", "CM", "MM", "SCALED", "RAW")
NOISE_TICKS = 256  # ticks of range noise drawn at once (RangeArray._draw)


class UnknownGroup(SnarpyError, KeyError):
    """``robot.range[name]`` with a name that is no sensor group of this robot."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else "unknown sensor group"


@dataclass(frozen=True)
class Beam:
    """One range sensor, in the frame of the body it is mounted on.

    ``x``, ``y``, ``z`` in metres from that body's origin; ``heading`` in degrees,
    counter-clockwise from the body's +x (forward); ``cone`` the full cone width in
    degrees; ``max_range`` in metres.
    """

    x: float
    y: float
    z: float
    heading: float
    cone: float
    max_range: float


class RangeArray:
    """All beams of one robot, cast lazily: each tick, on first read, only the beams read.

    ``aim`` starts a tick: it keeps the sensor frame (where the body was at the tick) and
    draws the tick's noise for every beam, read or not, so that the random stream, and so
    every reading, is the same whichever beams a brain reads. ``read(beams)`` casts those
    of ``beams`` not yet cast this tick in one ``rayTestBatch`` (a group read twice costs
    once) from the kept frame: a reading asked for after the world has moved on (a
    higher brain's question between ticks) is still of the tick, as Pyro's are. The
    tick's first cast also casts the beams asked for last tick, in the same batch: a ray
    reads the same whatever it is batched with, so this changes no reading, only how
    many batches a tick costs.

    ``rays_per_beam`` rays sample each cone, one through the middle of each of that many
    equal slices (one ray: along the axis);
    ``outline`` is the body's footprint (xmin, xmax, ymin, ymax in its frame): each ray
    starts where it leaves it, because a ray that starts inside a convex shape costs
    Bullet a long iteration even when the collision mask then discards the hit (the mask
    is only applied to results); distances are still measured from the sensor.
    ``noise`` is the standard deviation of multiplicative Gaussian noise (0.01 = 1 %),
    drawn from a generator seeded with ``seed``, so a seeded run repeats exactly.
    ``batches`` and ``rays_cast`` count what was cast (for tests and benchmarks).
    """

    def __init__(
        self,
        client: int,
        beams: Sequence[Beam],
        rays_per_beam: int = 3,
        noise: float = 0.0,
        seed: int | None = 0,
        mask: int = 1,
        outline: tuple[float, float, float, float] | None = None,
    ) -> None:
        from snarpy.sim.bullet import p

        self.client, self.beams, self.noise, self.mask = client, tuple(beams), noise, mask
        self.rays_per_beam = max(1, int(rays_per_beam))
        self.max_range = np.array([b.max_range for b in self.beams])
        # one ray through the middle of each of n equal slices of the cone
        offsets = (np.arange(self.rays_per_beam) + 0.5) / self.rays_per_beam - 0.5
        origins, ends, skins, spans = [], [], [], []
        for b in self.beams:
            for f in offsets:
                a = math.radians(b.heading + f * b.cone)
                dx, dy = math.cos(a), math.sin(a)
                skin = _exit_distance(b.x, b.y, dx, dy, outline) if outline else 0.0
                origins.append((b.x + skin * dx, b.y + skin * dy, b.z))
                ends.append((b.x + b.max_range * dx, b.y + b.max_range * dy, b.z))
                skins.append(skin)
                spans.append(b.max_range - skin)
        self._both = np.array(origins + ends, dtype=float)  # body frame: (2 x rays, 3)
        self._skins, self._spans = skins, spans  # per ray: where it starts, how far it runs
        self._rng = np.random.default_rng(seed)
        self._values = [math.nan] * len(self.beams)  # metres, per beam, this tick; NaN: unread
        self._cast = [False] * len(self.beams)  # cast this tick?
        self._normals: list[float] | None = None  # this tick's noise: one draw a beam
        self._drawn: list[float] = []  # noise drawn ahead, NOISE_TICKS ticks' worth at once
        self._drawn_at = 0
        self._limits = self.max_range.tolist()
        self._frame: tuple[Sequence[float], Sequence[float]] | None = None
        self._rotation: np.ndarray | None = None  # this tick's, transposed, once it is needed
        self._position = np.zeros(3)
        self._rows: dict[tuple[int, ...], tuple[list[int], np.ndarray]] = {}
        # what was asked for this tick (groups, ranges, single beams), and the beams asked
        # for last tick: the first cast of a tick casts those too, in the same batch
        self._asked: dict[object, None] = {}
        self._expected: tuple[int, ...] = ()
        self._expected_set: frozenset[int] = frozenset()
        self._expectations: dict[tuple[object, ...], tuple[int, ...]] = {}
        self._fresh = True  # nothing cast yet this tick
        self.batches = self.rays_cast = 0
        self._ray_test, self._matrix = p.rayTestBatch, p.getMatrixFromQuaternion  # hot: bound once

    def aim(self, position: Sequence[float], orientation: Sequence[float]) -> None:
        """Start a tick with the body at ``position`` (x, y, z in m) and quaternion
        ``orientation`` (x, y, z, w): every reading from now on is of this frame."""
        self._frame = (position, orientation)
        self._rotation = None
        if self._asked:
            self._expect(tuple(self._asked))
            self._asked = {}
        self._fresh = True
        self._cast = [False] * len(self.beams)
        self._values = [math.nan] * len(self.beams)  # a new list: a recorder keeps the old one
        if self.noise > 0:  # drawn whether read or not: the same stream every run
            self._normals = self._draw()

    def _draw(self) -> list[float]:
        """This tick's noise, one standard normal a beam: the numbers that drawing them
        tick by tick gives (the generator's stream is the same drawn in blocks), drawn
        ``NOISE_TICKS`` ticks at a time, a twentieth of the cost."""
        n, at = len(self.beams), self._drawn_at
        if at + n > len(self._drawn):
            self._drawn, at = self._rng.standard_normal(n * NOISE_TICKS).tolist(), 0
        self._drawn_at = at + n
        return self._drawn[at:at + n]

    def read(self, beams: Sequence[int]) -> None:
        """Make sure ``beams`` (indices) hold this tick's readings: those not yet cast
        this tick are cast, together."""
        if not isinstance(beams, (tuple, range)):
            beams = tuple(beams)  # a list, say: kept as what was asked for, so hashable
        if beams not in self._asked:
            self._asked[beams] = None
        cast = self._cast
        for i in beams:
            if not cast[i]:  # the first unread one: cast what is still unread
                self._cast_beams(self._with_expected(tuple(i for i in beams if not cast[i])))
                return

    def reading(self, beam: int) -> float:
        """Beam ``beam``'s reading this tick, in metres (cast now if not yet)."""
        if beam not in self._asked:
            self._asked[beam] = None
        if self._cast[beam]:
            return self._values[beam]
        self._cast_beams(self._with_expected((beam,)))
        return self._values[beam]

    def _with_expected(self, wanted: tuple[int, ...]) -> tuple[int, ...]:
        """What the first cast of a tick casts: ``wanted`` and the beams asked for last
        tick (a brain reads the same ones tick after tick: one batch, not one a group);
        later casts in the tick cast only what is wanted and still unread."""
        if not self._fresh:
            return wanted
        self._fresh = False
        expected = self._expected
        if self._expected_set.issuperset(wanted):
            return expected or wanted
        return expected + tuple(i for i in wanted if i not in self._expected_set)

    def _expect(self, asked: tuple[object, ...]) -> None:
        """Keep the beams of this tick's ``asked`` (in the order first asked) for the next."""
        expected = self._expectations.get(asked)
        if expected is None:
            beams: dict[int, None] = {}
            for key in asked:
                for beam in (key,) if isinstance(key, int) else key:
                    beams[beam] = None
            expected = tuple(beams)
            if len(self._expectations) < 256:
                self._expectations[asked] = expected
        if expected != self._expected:
            self._expected, self._expected_set = expected, frozenset(expected)

    def readings(self) -> np.ndarray:
        """Every beam's reading this tick, in metres (the unread ones cast now)."""
        self.read(range(len(self.beams)))
        return np.array(self._values)

    def read_so_far(self) -> list[float]:
        """This tick's readings in metres as they are cast, NaN for a beam not read (yet):
        the list itself, which fills in as the tick's reads come and is left as it was
        when the next tick starts (what a recorder of what was sensed keeps)."""
        return self._values

    def _cast_beams(self, beams: tuple[int, ...]) -> None:
        """One ``rayTestBatch`` for the rays of ``beams``, from this tick's frame; each
        beam reads its nearest ray, noisy and clipped to its range if noise is on."""
        if self._rotation is None:
            if self._frame is None:
                raise SnarpyError("range sensors read before the robot sensed a tick")
            position, orientation = self._frame
            self._rotation = np.array(self._matrix(orientation)).reshape(3, 3).T
            self._position = np.asarray(position, dtype=float)
        starts, body = self._rows.get(beams) or self._plan(beams)
        # only these rays into the world frame (row for row the same numbers as all of
        # them at once), as plain lists: pybullet reads those faster than numpy rows
        points = (body @ self._rotation + self._position).tolist()
        m = len(starts)
        # one thread: for a few dozen rays Bullet's thread pool costs more than it saves
        hits = self._ray_test(points[:m], points[m:], numThreads=1,
                              collisionFilterMask=self.mask, physicsClientId=self.client)
        self.batches += 1
        self.rays_cast += m
        # a miss reports object -1 with hit fraction 1.0, so the fractions are all we need
        skins, spans = self._skins, self._spans
        far = [skins[r] + h[2] * spans[r] for r, h in zip(starts, hits, strict=True)]
        k, normals, values, cast = self.rays_per_beam, self._normals, self._values, self._cast
        for j, beam in enumerate(beams):
            distance = min(far[j * k:j * k + k])
            if normals is not None:
                distance *= 1.0 + self.noise * normals[beam]
                distance = min(max(distance, 0.0), self._limits[beam])
            values[beam] = distance
            cast[beam] = True

    def _plan(self, beams: tuple[int, ...]) -> tuple[list[int], np.ndarray]:
        """The rays of ``beams``: their numbers, and their starts then their ends in the
        body frame, kept for the next tick (a brain reads the same groups again and again)."""
        k, n = self.rays_per_beam, len(self._skins)
        starts = [beam * k + r for beam in beams for r in range(k)]
        plan = (starts, self._both[starts + [i + n for i in starts]])
        if len(self._rows) < 256:  # groups, and what is left of one partly read
            self._rows[beams] = plan
        return plan


def _exit_distance(
    x: float, y: float, dx: float, dy: float, box: tuple[float, float, float, float]
) -> float:
    """How far the ray from (x, y) along unit (dx, dy) runs before it leaves ``box``
    (0 if it starts outside), plus 5 mm so that it starts clear of the surface."""
    xmin, xmax, ymin, ymax = box
    if not (xmin <= x <= xmax and ymin <= y <= ymax):
        return 0.0
    out = math.inf
    if dx > 1e-12:
        out = min(out, (xmax - x) / dx)
    elif dx < -1e-12:
        out = min(out, (xmin - x) / dx)
    if dy > 1e-12:
        out = min(out, (ymax - y) / dy)
    elif dy < -1e-12:
        out = min(out, (ymin - y) / dy)
    return out + 0.005


class Sensor:
    """One range sensor as a brain sees it (Pyro's ``SensorValue``)."""

    __slots__ = ("device", "index")

    def __init__(self, device: RangeDevice, index: int) -> None:
        self.device, self.index = device, index

    def distance(self, unit: str | None = None) -> float:
        """This tick's reading in ``unit`` (default: the device's ``units``); the first
        read of a beam in a tick casts it."""
        device = self.device
        meters = device.array.reading(self.index)
        if unit is None and device.units == "ROBOTS":  # what a Pyro brain asks, every tick
            return meters / device.robot_diameter
        return device.convert(meters, unit, self.index)

    @property
    def value(self) -> float:
        """The latest reading in the device's current units (Pyro's ``.value``)."""
        return self.distance()

    @property
    def geometry(self) -> Beam:
        return self.device.array.beams[self.index]

    def __repr__(self) -> str:
        return f"<Sensor {self.index}: {self.distance():.3f} {self.device.units}>"


class RangeDevice:
    """``robot.range``: sensors by number or Pyro group name, readings in chosen units.

    Units: "ROBOTS" (default; metres divided by the robot's diameter, 2 x its Pyro
    radius), "METERS", "CM", "MM", "SCALED" (a fraction of the sensor's maximum range,
    0..1) and "RAW" (the device's native reading: ``raw_per_meter`` times metres; the
    Pioneer's sonars report millimetres, as ARIA does).
    """

    def __init__(
        self,
        array: RangeArray,
        groups: dict[str, Sequence[int]],
        robot_diameter: float,
        raw_per_meter: float = 1000.0,
        units: str = "ROBOTS",
    ) -> None:
        self.array, self.robot_diameter, self.raw_per_meter = array, robot_diameter, raw_per_meter
        self.groups = {name: tuple(ix) for name, ix in groups.items()}
        self._sensors = [Sensor(self, i) for i in range(len(array.beams))]
        self._all = tuple(range(len(array.beams)))
        self._units = "ROBOTS"
        self.units = units

    @property
    def units(self) -> str:
        return self._units

    @units.setter
    def units(self, value: str) -> None:
        name = str(value).upper()
        if name not in UNITS:
            raise SnarpyError(f"unknown range units '{value}' (known: {', '.join(UNITS)})")
        self._units = name

    def convert(self, meters: float, unit: str | None = None, index: int = 0) -> float:
        """``meters`` expressed in ``unit`` (default: ``units``)."""
        name = self._units if unit is None else str(unit).upper()
        if name == "ROBOTS":
            return meters / self.robot_diameter
        if name == "METERS":
            return meters
        if name == "CM":
            return meters * 100.0
        if name == "MM":
            return meters * 1000.0
        if name == "SCALED":
            return meters / float(self.array.max_range[index])
        if name == "RAW":
            return meters * self.raw_per_meter
        raise SnarpyError(f"unknown range units '{unit}' (known: {', '.join(UNITS)})")

    @property
    def maxvalue(self) -> float:
        """The largest reading, in the current units."""
        return self.convert(float(self.array.max_range.max()))

    def update(self, position: Sequence[float], orientation: Sequence[float]) -> None:
        """Start a sensing tick with the sensors' body at this frame; nothing is cast
        until a reading is asked for (``RangeArray``)."""
        self.array.aim(position, orientation)

    @property
    def readings(self) -> np.ndarray:
        """Every sensor's reading this tick, in metres: casts the ones not read yet (a
        recorder of the whole ring pays for it; a brain reading three groups does not)."""
        return self.array.readings()

    @property
    def sensed(self) -> list[float]:
        """What has been read this tick, in metres, NaN for each sensor not read: casts
        nothing (``RangeArray.read_so_far``)."""
        return self.array.read_so_far()

    def __getitem__(self, key: int | str | slice) -> Sensor | list[Sensor]:
        """A sensor by number (cast when its distance is read), or a group by name or a
        slice, whose unread sensors are cast together now: one ray batch per group."""
        if isinstance(key, str):
            try:
                beams = self.groups[key]
            except KeyError:
                known = ", ".join(sorted(self.groups))
                raise UnknownGroup(f"unknown sensor group '{key}' (known: {known})") from None
            self.array.read(beams)
            return [self._sensors[i] for i in beams]
        if isinstance(key, slice):
            beams = self._all[key]
            self.array.read(beams)
            return [self._sensors[i] for i in beams]
        return self._sensors[key]

    def __len__(self) -> int:
        return len(self._sensors)

    def __iter__(self) -> Iterator[Sensor]:
        self.array.read(self._all)  # a loop over the device reads the whole ring: one batch
        return iter(self._sensors)

    @property
    def count(self) -> int:
        return len(self._sensors)
