"""The robot contract: the interface every brain sees (Pyro's), and what a robot must supply.

A brain uses only this:

- ``robot.move(translate, rotate)``: both in [-1, 1]; translate 1 is full speed forward,
  -1 full speed backward; rotate 1 is the fastest counter-clockwise (left) turn, -1
  clockwise. Values outside the range are clipped. The motion holds until the next move.
- ``robot.stop()``: ``move(0, 0)``.
- ``robot.range``: the range sensors (``snarpy.sim.sensors.RangeDevice``):
  ``robot.range["front"]`` is a list of sensors with ``.distance(unit=None)``;
  ``robot.range.units`` is "ROBOTS" by default (one unit = the robot's diameter).
- ``robot.pose``: ``Pose(x, y, heading)`` in metres and degrees (counter-clockwise from +x).
- ``robot.stall``: True while the robot touches an obstacle; ``robot.collisions``: how many
  times it has started touching one.
- ``robot.camera``: its camera (``snarpy.sim.camera.Camera``): ``image()``, ``shade()``,
  ``blobs(colour)``; it renders only when read, at most once per brain tick.

Every robot is built with the same keyword arguments (``start``, ``seed``, ``noise``,
``rays_per_beam``, see ``Robot``), plus any of its own. A robot never changes the world's
physics step: it states the longest it is stable at (``physics_step``), the brain runner
builds the world with it, and a world built by hand with a longer step is refused.

A new robot is one new file in this package plus its line in the registry
(``snarpy/sim/robots/__init__.py``): subclass ``Robot``, set the class attributes below,
and implement ``_build`` (the pybullet body, its links in ``World.ROBOT_GROUP``), ``_beams``
(its range sensors) and ``_drive`` (a move become actuator commands); a robot that must
act every physics step (a gait) also overrides ``control``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from snarpy.errors import SnarpyError
from snarpy.sim.bullet import p
from snarpy.sim.camera import Camera, CameraMount
from snarpy.sim.sensors import Beam, RangeArray, RangeDevice
from snarpy.sim.world import Pose, World


class Robot:
    """Base class: the Pyro-style interface on top of a pybullet body.

    Built in ``world`` at ``start`` (default: the world's start pose); ``seed`` seeds the
    range sensors' noise generator, ``noise`` is their relative Gaussian noise (0.01 =
    1 %), and ``rays_per_beam`` how many rays sample each beam's cone (at least 1).

    Subclasses set ``name``, ``radius`` (Pyro's radius in metres: one ROBOT unit is twice
    it), ``sensor_groups`` (Pyro group name -> beam numbers), ``sensor_link`` (the link
    the sensors are on: -1 for the base), ``outline`` (the base's footprint, where rays
    start, or None), ``camera_mount`` (where its camera sits), and ``physics_step`` and
    ``contact_exempt_links`` if they need them.
    """

    name = "robot"
    radius = 0.25  # metres; one ROBOT unit is 2 * radius
    sensor_groups: dict[str, Sequence[int]] = {}
    sensor_link = -1
    outline: tuple[float, float, float, float] | None = None  # xmin, xmax, ymin, ymax (m)
    # the body seen from above, for pictures: xmin, xmax, ymin, ymax (m) in its own frame
    footprint: tuple[float, float, float, float] = (-0.25, 0.25, -0.25, 0.25)
    physics_step: float | None = None  # s: the longest step it is stable at (None: any)
    contact_exempt_links: frozenset[int] = frozenset()  # links that may touch (a dog's feet)
    camera_mount: CameraMount | None = None
    body: int
    range: RangeDevice
    camera: Camera | None

    def __init__(self, world: World, *, start: Pose | None = None, seed: int | None = 0,
                 noise: float = 0.01, rays_per_beam: int = 3) -> None:
        if self.physics_step is not None and world.time_step > self.physics_step * (1 + 1e-9):
            raise SnarpyError(
                f"the {self.name} needs a physics step of at most {self.physics_step:g} s, and "
                f"this world steps {world.time_step:g} s (build it with World(..., "
                f"time_step={type(self).__name__}.physics_step))"
            )
        self.world, self.client = world, world.client
        self.start = start or world.spec.start
        self.translate = 0.0
        self.rotate = 0.0
        self.stall = False
        self.collisions = 0
        self.contact_points: list[tuple[float, float]] = []  # where each collision began
        self._pose: tuple[int, Pose] | None = None  # (the world's step count, the pose then)
        self.body = self._build(self.start)
        array = RangeArray(self.client, self._beams(), rays_per_beam=rays_per_beam, noise=noise,
                           seed=seed, mask=World.WORLD_GROUP, outline=self.outline)
        self.range = RangeDevice(array, self.sensor_groups, robot_diameter=2 * self.radius)
        self.camera = Camera(self, self.camera_mount) if self.camera_mount else None
        self._drive(0.0, 0.0)
        self.control()
        self.sense()

    # -- what brains call -------------------------------------------------------------
    def move(self, translate: float, rotate: float) -> None:
        """Set forward speed and turn rate, each a fraction of full in [-1, 1]."""
        t, r = float(translate), float(rotate)
        if not (math.isfinite(t) and math.isfinite(r)):
            raise SnarpyError(f"move({translate!r}, {rotate!r}): speeds must be finite numbers")
        self.translate = max(-1.0, min(1.0, t))
        self.rotate = max(-1.0, min(1.0, r))
        self._drive(self.translate, self.rotate)

    def stop(self) -> None:
        """Stop moving (``move(0, 0)``)."""
        self.move(0.0, 0.0)

    @property
    def pose(self) -> Pose:
        """Where the robot is: metres and degrees, heading counter-clockwise from +x.
        (Asked of pybullet once a physics step: a tick's trajectory row, its replay frame
        and the brain's own question share one answer.)"""
        known = self._pose
        if known is not None and known[0] == self.world.steps:
            return known[1]
        return self._posed(*p.getBasePositionAndOrientation(self.body,
                                                            physicsClientId=self.client))

    def _posed(self, position: Sequence[float], orientation: Sequence[float]) -> Pose:
        """The pose of the base at ``position`` and ``orientation`` (as pybullet gives
        them, read now), kept until the next physics step."""
        pose = Pose(position[0], position[1],
                    math.degrees(p.getEulerFromQuaternion(orientation)[2]))
        self._pose = (self.world.steps, pose)
        return pose

    # -- what the runner calls --------------------------------------------------------
    def control(self) -> None:
        """Called before every physics step (a walking robot runs its gait here)."""

    def sense(self) -> None:
        """Start a sensing tick (once per brain tick): the range sensors note where the
        robot is and cast a beam only when a brain first reads it (``RangeArray``); the
        camera's frame is out of date, rendered again only if a brain reads it."""
        self.range.update(*self.sensor_frame())
        if self.camera is not None:
            self.camera.stale()

    def sensor_frame(self) -> tuple[Sequence[float], Sequence[float]]:
        """Position (m) and orientation (quaternion x, y, z, w) of ``sensor_link``."""
        if self.sensor_link < 0:  # the base's: its pose too, in the same call
            frame = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
            self._posed(*frame)
            return frame
        state = p.getLinkState(self.body, self.sensor_link, physicsClientId=self.client)
        return state[4], state[5]

    def check_contact(self) -> None:
        """Update ``stall`` and ``collisions`` from this step's contacts (after a step).

        Only real contacts count (``contactDistance <= 0``): pybullet also reports points
        still within the collision margin. The floor is not an obstacle, and links in
        ``contact_exempt_links`` touch what they like.
        """
        touching = None
        for point in p.getContactPoints(bodyA=self.body, physicsClientId=self.client):
            if (point[2] != self.world.floor_id and point[8] <= 0.0
                    and point[3] not in self.contact_exempt_links):
                touching = point[5]
                break
        if touching is not None and not self.stall:
            self.collisions += 1
            self.contact_points.append((touching[0], touching[1]))
        self.stall = touching is not None

    # -- what each robot supplies -----------------------------------------------------
    def _build(self, start: Pose) -> int:
        """Create the body at ``start`` in ``self.client``; return its pybullet id."""
        raise NotImplementedError

    def _beams(self) -> list[Beam]:
        """The range sensors, in the frame of ``sensor_link``, numbered as in the groups."""
        raise NotImplementedError

    def _drive(self, translate: float, rotate: float) -> None:
        """Turn a clipped move (both in [-1, 1]) into actuator commands."""
        raise NotImplementedError
