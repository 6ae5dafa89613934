"""The Pioneer P3-DX: a differential-drive robot with two driven wheels, a caster and
the 16-sonar ring, moved only through its wheel motors.

Geometry (metres, robot frame: origin on the wheel axle, +x forward, +y left): body 0.51
long (x from -0.30 to +0.21) and 0.38 wide, wheels of radius 0.0975 at y = +-0.19 (0.43 m
over the wheels), a frictionless caster at the rear. The centre of mass sits behind the
axle (a ballast link) so the robot rests on its caster and does not pitch forward on a
hard stop; the wheel torque is limited for the same reason. Full speed is 0.75 m/s; full
rotate spins the wheels at full speed in opposite directions (about 226 deg/s); a move
that asks both wheels for more than full speed is scaled down keeping its curvature.

Sonars: the P3-DX ring at the ARIA positions and headings (front 90, 50, 30, 10, -10, -30,
-50, -90; rear -90, -130, -150, -170, 170, 150, 130, 90 degrees), 15 degree cones, 5 m
range, 0.22 m above the floor (rays start at the body's outline; distances are
still measured from the sonar). Pyro's radius for the Pioneer is 0.40 m, so one ROBOT unit
is 0.80 m. Sensor groups are Pyro's 16-sonar groups, except that ``left-front`` and
``right-front`` are (1, 2) and (5, 6), as in Pyro's simulator's front-sonar device:
with the ring's own binding (0 and 7, pointing straight sideways) the paper's Avoid brain
turns away from a wall it sees only sideways and swings its tail into it.

Camera: on the top plate near its front edge, 0.29 m above the floor, looking straight
ahead (``snarpy.sim.camera``: 64 x 48 pixels, 57.9 degrees across).
"""

from __future__ import annotations

import math
from typing import Any

from snarpy.sim.bullet import p
from snarpy.sim.camera import CameraMount
from snarpy.sim.robots.contract import Robot
from snarpy.sim.sensors import Beam
from snarpy.sim.world import Pose, World

WHEEL_RADIUS = 0.0975
HALF_TRACK = 0.19
WHEEL_WIDTH = 0.05
MAX_SPEED = 0.75  # m/s
MAX_TURN = MAX_SPEED / HALF_TRACK  # rad/s: both wheels at full speed, opposite ways
WHEEL_TORQUE = 2.5  # N m per wheel
SONAR_HEIGHT = 0.22  # m above the floor: inside the body's height, above the wheels
OUTLINE = (-0.30, 0.21, -0.215, 0.215)  # footprint incl. wheels: where sonar rays start
CASTER_RADIUS = 0.04
CAMERA_HEIGHT = 0.29  # m above the floor: on the top plate (0.24 m)

# ARIA's p3dx sonar table: x, y in millimetres from the axle centre, heading in degrees
ARIA_SONARS = (
    (69, 136, 90), (114, 119, 50), (148, 78, 30), (166, 27, 10),
    (166, -27, -10), (148, -78, -30), (114, -119, -50), (69, -136, -90),
    (-157, -136, -90), (-203, -119, -130), (-237, -78, -150), (-255, -27, -170),
    (-255, 27, 170), (-237, 78, 150), (-203, 119, 130), (-157, 136, 90),
)

SONAR_GROUPS = {
    "all": range(16),
    "front": (3, 4),
    "front-left": (1, 2, 3),
    "front-right": (4, 5, 6),
    "front-all": range(1, 7),
    "left": (0, 15),
    "right": (7, 8),
    "left-front": (1, 2),  # Pyro's simulator's binding (the ring's own is (0,))
    "right-front": (5, 6),  # Pyro's simulator's binding (the ring's own is (7,))
    "left-back": (15,),
    "right-back": (8,),
    "back-left": (12, 13, 14),
    "back-right": (9, 10, 11),
    "back": (11, 12),
    "back-all": range(9, 15),
}


class Pioneer(Robot):
    """A simulated P3-DX in ``world``; ``wheel_friction`` is the drive wheels' lateral
    friction (0 makes them spin in place). The shared arguments (``start``, ``seed``,
    ``noise``, ``rays_per_beam``) are ``Robot``'s."""

    name = "pioneer"
    radius = 0.40
    sensor_groups = SONAR_GROUPS
    outline = OUTLINE
    # on the top plate, near its front edge, so the body stays out of the frame
    camera_mount = CameraMount(0.18, 0.0, CAMERA_HEIGHT - WHEEL_RADIUS)
    footprint = OUTLINE
    wheels = (0, 1)  # the driven wheels' joints

    def __init__(self, world: World, *, wheel_friction: float = 1.0, **shared: Any) -> None:
        self.wheel_friction = wheel_friction
        super().__init__(world, **shared)

    def _build(self, start: Pose) -> int:
        cid = {"physicsClientId": self.client}
        body, wheel, caster = _shapes(self.client)
        # the wheel cylinders' axis (link z) points along the robot's +y
        sideways = p.getQuaternionFromEuler([-math.pi / 2, 0, 0])
        upright = [0, 0, 0, 1]
        robot = p.createMultiBody(
            baseMass=4.0,
            baseCollisionShapeIndex=body[0],
            baseVisualShapeIndex=body[1],
            basePosition=[start.x, start.y, WHEEL_RADIUS + 0.002],
            baseOrientation=p.getQuaternionFromEuler([0, 0, math.radians(start.heading)]),
            linkMasses=[0.5, 0.5, 0.1, 4.0],
            linkCollisionShapeIndices=[wheel[0], wheel[0], caster, -1],
            linkVisualShapeIndices=[wheel[1], wheel[1], -1, -1],
            linkPositions=[
                [0, HALF_TRACK, 0],
                [0, -HALF_TRACK, 0],
                [-0.22, 0, CASTER_RADIUS - WHEEL_RADIUS],
                [-0.12, 0, 0.05],  # ballast: puts the centre of mass behind the axle
            ],
            linkOrientations=[sideways, sideways, upright, upright],
            linkInertialFramePositions=[[0, 0, 0]] * 4,
            linkInertialFrameOrientations=[upright] * 4,
            linkParentIndices=[0, 0, 0, 0],
            linkJointTypes=[p.JOINT_REVOLUTE, p.JOINT_REVOLUTE, p.JOINT_FIXED, p.JOINT_FIXED],
            linkJointAxis=[[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1]],
            **cid,
        )
        self._set_dynamics(robot)
        return robot

    def _set_dynamics(self, robot: int) -> None:
        """Collision groups, the wheels' grip, a frictionless caster, no damping."""
        cid = {"physicsClientId": self.client}
        for link in (-1, 0, 1, 2, 3):
            p.setCollisionFilterGroupMask(robot, link, World.ROBOT_GROUP, World.WORLD_GROUP, **cid)
        for link in self.wheels:
            p.changeDynamics(robot, link, lateralFriction=self.wheel_friction,
                             rollingFriction=0.0, spinningFriction=0.0, **cid)
        p.changeDynamics(robot, 2, lateralFriction=0.0, rollingFriction=0.0,
                         spinningFriction=0.0, **cid)
        p.changeDynamics(robot, -1, linearDamping=0.0, angularDamping=0.0, **cid)

    def _beams(self) -> list[Beam]:
        return [Beam(x / 1000, y / 1000, SONAR_HEIGHT - WHEEL_RADIUS, heading, 15.0, 5.0)
                for x, y, heading in ARIA_SONARS]

    def _drive(self, translate: float, rotate: float) -> None:
        v, w = translate * MAX_SPEED, rotate * MAX_TURN
        left, right = v - w * HALF_TRACK, v + w * HALF_TRACK
        scale = max(1.0, abs(left) / MAX_SPEED, abs(right) / MAX_SPEED)
        p.setJointMotorControlArray(
            self.body, self.wheels, p.VELOCITY_CONTROL,
            targetVelocities=[left / scale / WHEEL_RADIUS, right / scale / WHEEL_RADIUS],
            forces=[WHEEL_TORQUE, WHEEL_TORQUE], physicsClientId=self.client,
        )


def _shapes(client: int) -> tuple[tuple[int, int], tuple[int, int], int]:
    """(collision, visual) of the body and of a wheel, and the caster's collision shape."""
    cid = {"physicsClientId": client}
    z_body = (0.05 + 0.24) / 2 - WHEEL_RADIUS  # body from 5 cm to 24 cm above the floor
    half = [0.255, 0.19, 0.095]
    body = (
        p.createCollisionShape(p.GEOM_BOX, halfExtents=half,
                               collisionFramePosition=[-0.045, 0, z_body], **cid),
        p.createVisualShape(p.GEOM_BOX, halfExtents=half, visualFramePosition=[-0.045, 0, z_body],
                            rgbaColor=[0.8, 0.1, 0.1, 1], **cid),
    )
    wheel = (
        p.createCollisionShape(p.GEOM_CYLINDER, radius=WHEEL_RADIUS, height=WHEEL_WIDTH, **cid),
        p.createVisualShape(p.GEOM_CYLINDER, radius=WHEEL_RADIUS, length=WHEEL_WIDTH,
                            rgbaColor=[0.1, 0.1, 0.1, 1], **cid),
    )
    caster = p.createCollisionShape(p.GEOM_SPHERE, radius=CASTER_RADIUS, **cid)
    return body, wheel, caster
