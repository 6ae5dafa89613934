"""The AIBO-like dog: a small quadruped that walks by a trot, moved only through its legs.

Scale is the Sony AIBO ERS-7's, as its figures are commonly quoted (about 1.65 kg, a body
about 0.28 m long and 0.15 m wide; not checked against Sony's manual here): a box body, a
head on the front, and four legs ending in a small round foot, each with the ERS-7's
three joints (Tekkotsu's "elevate, rotate, knee"): hip roll, hip pitch and knee, thigh
and shin 0.07 m each. Metres, robot frame: +x forward, +y left, origin at the body's
centre; the hips are centred under the centre of mass (the head's weight puts it ahead
of the body's centre), so the dog does not tip over on the diagonal pair it stands on.

Walking: ``control`` runs a trot before every physics step. Diagonal pairs (front-left
with hind-right, front-right with hind-left) swing alternately in a 0.4 s cycle, each
foot 55 % of it on the ground pushing back and the rest in the air carrying it forward
again. Foot positions become joint angles by inverse kinematics and are reached by
velocity motors (``setJointMotorControlArray``) of limited torque. The body moves only
because the feet push on the floor: nothing here writes the base's pose or velocity
(with frictionless feet the dog treads on the spot). ``move(translate, rotate)`` sets
how the stance feet move under the body: against its forward speed and, for a turn,
round its centre (so the feet step sideways too, as a turning dog's do). Speeds follow a
move at a limited acceleration (a trotting dog reversing at once falls over), and a
heading hold, the dog's gyro, corrects the drift a trot's rocking gives.
``move(0, 0)`` slows down, steps one more cycle to bring every foot under its hip and
then stands on all four.

Full speed is 1.5 body lengths a second (0.42 m/s), the Pioneer's figure (0.75 m/s over
its 0.51 m), so one agent's open-loop "a quarter robot length" is about that on either
robot. Full rotate is 1.5 rad/s (86 deg/s). Measured at a steady trot on the worlds'
0.8-friction floor: 0.21 m/s at move(0.5, 0), 0.39 m/s at move(1, 0), 0.20 and 0.36 m/s
backward, 43 deg/s turning in place at move(0, 0.5) and 86 at move(0, 1).

Physics: a legged body needs finer steps than the world's 1/20 s. The dog's
``physics_step`` (1/200 s) tells the brain runner to build the world with that step; a
world built by hand must be built with it too (the dog refuses a longer one). A brain
still steps at 10 Hz.

Sensor: the ERS-7's head-mounted IR range finder (the "far" one: 1.5 m), one narrow beam
from the nose, straight ahead of the head. Groups ``front`` and ``all``. One ROBOT unit
is the body length, 0.28 m; RAW is millimetres. Camera: in the nose, as the ERS-7's,
looking where the head looks (``snarpy.sim.camera``).

Collisions count contacts of the body, head and legs with obstacles, not the feet's:
feet touch the floor (and may scuff a wall's foot) by design.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from snarpy.sim.bullet import p
from snarpy.sim.camera import CameraMount
from snarpy.sim.robots.contract import Robot
from snarpy.sim.sensors import Beam
from snarpy.sim.world import Pose, World

BODY = (0.28, 0.15, 0.09)  # length, width, height (m)
HEAD = (0.10, 0.08, 0.08)
THIGH, SHIN = 0.07, 0.07  # m, hip to knee, knee to the foot's centre
FOOT_RADIUS = 0.012
HIP_X, HIP_Y, HIP_Z = 0.10, 0.065, -0.03  # the hip joints round their centre (m)
STAND_HEIGHT = 0.11  # m from hip to the foot's centre when standing
MASSES = {"body": 1.0, "head": 0.15, "hip": 0.01, "thigh": 0.07, "shin": 0.04, "foot": 0.005}
HEAD_AT = (BODY[0] / 2, 0.0, BODY[2] / 2 + 0.01)  # the head's centre on the body
LEG_PARTS = ("hip", "thigh", "shin", "foot")
TOTAL_MASS = sum(m * (4 if part in LEG_PARTS else 1) for part, m in MASSES.items())
HIPS_X = MASSES["head"] * HEAD_AT[0] / TOTAL_MASS  # the hips' centre: under the mass's
LENGTH = BODY[0]
MAX_SPEED = 1.5 * LENGTH  # m/s asked of the feet at translate 1
TURN_RATE = 1.5  # rad/s asked at rotate 1
YAW_GAIN = 3.0  # rad/s of turn asked per radian the heading is off the one wanted
MAX_HEADING_ERROR = 0.3  # rad
PERIOD = 0.4  # s per trot cycle
DUTY = 0.55  # fraction of the cycle a foot is on the ground
LIFT = 0.02  # m a swinging foot rises
SPLAY = 0.02  # m each foot stands out sideways from its hip: a wider base to trot on
TORQUE = 2.0  # N m per joint
ACCELERATION = 1.0  # m/s^2: how fast the speed asked of the feet follows a move
ANGULAR_ACCELERATION = 6.0  # rad/s^2
# feet slip more walking backward (measured: 10 % less ground covered at move(-0.5, 0)
# than at move(0.5, 0)): backward, the feet are asked for that much more
BACKWARD_GAIN = 1.1
TIME_STEP = 1 / 200  # s: the physics step a walking dog needs (the world's is 1/20)
IR_RANGE = 1.5  # m: the ERS-7's far IR sensor
IR_CONE = 4.0  # degrees

# legs: name, hip x, hip y, knee direction (-1: knee behind the hip-foot line, as a
# dog's elbow; +1: in front of it, as a dog's stifle); diagonal pairs differ by half a cycle
LEGS = (("front-left", HIP_X, HIP_Y, -1, 0.0), ("front-right", HIP_X, -HIP_Y, -1, 0.5),
        ("hind-left", -HIP_X, HIP_Y, +1, 0.5), ("hind-right", -HIP_X, -HIP_Y, +1, 0.0))
IR_GROUPS = {"all": (0,), "front": (0,)}


def leg_angles(x: float, y: float, z: float, knee: int) -> tuple[float, float, float]:
    """Hip roll (about the body's +x), hip pitch and knee (about the rolled +y) angles in
    radians that put the foot at (x, y, z) metres from the hip. All zero is the leg
    straight down; a positive pitch swings the foot back, a positive roll to the left.
    Targets out of reach are pulled in to the leg's reach."""
    roll = math.atan2(y, -z)
    down = math.hypot(y, z)  # the hip-to-foot height in the rolled leg's plane
    reach = math.hypot(x, down)
    longest = 0.995 * (THIGH + SHIN)
    if reach > longest:
        x, down, reach = x * longest / reach, down * longest / reach, longest
    cos_knee = (reach**2 - THIGH**2 - SHIN**2) / (2 * THIGH * SHIN)
    knee_angle = knee * math.acos(max(-1.0, min(1.0, cos_knee)))
    toward_foot = math.atan2(-x, down)
    hip = toward_foot - math.atan2(SHIN * math.sin(knee_angle), THIGH + SHIN * math.cos(knee_angle))
    return roll, hip, knee_angle


class Aibo(Robot):
    """An AIBO-like dog in ``world``; ``foot_friction`` is the feet's lateral friction (0:
    the dog treads on the spot). The shared arguments (``start``, ``seed``, ``noise``,
    ``rays_per_beam``) are ``Robot``'s; the world must step at most ``physics_step``."""

    name = "aibo"
    radius = LENGTH / 2  # one ROBOT unit is the body length
    sensor_groups = IR_GROUPS
    footprint = (-BODY[0] / 2, BODY[0] / 2 + HEAD[0], -BODY[1] / 2, BODY[1] / 2)
    sensor_link = 0  # the head
    physics_step = TIME_STEP
    camera_mount = CameraMount(HEAD[0] / 2 + 0.002, 0.0, 0.0, link=0)  # in the nose, as the ERS-7's

    def __init__(self, world: World, *, foot_friction: float = 1.0, **shared: Any) -> None:
        self.foot_friction = foot_friction
        super().__init__(world, **shared)

    def _build(self, start: Pose) -> int:
        shapes = _shapes(self.client)
        links, self.joints, self.feet = _links(shapes)
        self.contact_exempt_links = frozenset(self.feet)
        upright = [0, 0, 0, 1]
        robot = p.createMultiBody(
            baseMass=MASSES["body"],
            baseCollisionShapeIndex=shapes["body"][0],
            baseVisualShapeIndex=shapes["body"][1],
            basePosition=[start.x, start.y, FOOT_RADIUS + STAND_HEIGHT - HIP_Z + 0.003],
            baseOrientation=p.getQuaternionFromEuler([0, 0, math.radians(start.heading)]),
            linkMasses=[link.mass for link in links],
            linkCollisionShapeIndices=[link.shapes[0] for link in links],
            linkVisualShapeIndices=[link.shapes[1] for link in links],
            linkPositions=[link.at for link in links],
            linkOrientations=[upright] * len(links),
            linkInertialFramePositions=[[0, 0, link.mass_below] for link in links],
            linkInertialFrameOrientations=[upright] * len(links),
            linkParentIndices=[link.parent for link in links],
            linkJointTypes=[link.joint for link in links],
            linkJointAxis=[link.axis for link in links],
            physicsClientId=self.client,
        )
        self._set_dynamics(robot, len(links))
        self._stand(robot, start)
        return robot

    def _set_dynamics(self, robot: int, links: int) -> None:
        """Collision groups and no damping for every link; the feet's grip."""
        cid = {"physicsClientId": self.client}
        for link in range(-1, links):
            p.setCollisionFilterGroupMask(robot, link, World.ROBOT_GROUP, World.WORLD_GROUP, **cid)
            p.changeDynamics(robot, link, linearDamping=0.0, angularDamping=0.0, **cid)
        for link in self.feet:
            p.changeDynamics(robot, link, lateralFriction=self.foot_friction,
                             rollingFriction=0.0, spinningFriction=0.0, **cid)

    def _stand(self, robot: int, start: Pose) -> None:
        """Start the gait at rest, every foot under its hip, and put the legs there."""
        self.phase = 0.0  # where the trot cycle is, 0..1
        self.feet_at = [(0.0, 0.0)] * len(LEGS)  # x, y of each foot from under its hip (m)
        self.swing_from = [(0.0, 0.0)] * len(LEGS)
        self.feet_speed = [(0.0, 0.0)] * len(LEGS)  # m/s the stance feet push back
        self.steps_left = 0.0  # cycles still to walk: inf while moving, 1 after a stop
        self.heading_goal = math.radians(start.heading)
        self.speed = 0.0  # m/s forward asked of the feet now
        self.turn = 0.0  # rad/s counter-clockwise asked now
        for joint, angle in zip(self.joints, self._angles(), strict=True):
            p.resetJointState(robot, joint, angle, physicsClientId=self.client)

    def _beams(self) -> list[Beam]:
        # the nose: the beam starts just in front of the head, so it leaves no shape
        return [Beam(HEAD[0] / 2 + 0.005, 0.0, 0.0, 0.0, IR_CONE, IR_RANGE)]

    # -- the gait -----------------------------------------------------------------------
    def _drive(self, translate: float, rotate: float) -> None:
        if translate or rotate:
            self.steps_left = math.inf
        elif self.steps_left == math.inf:
            self.steps_left = 1.0  # a cycle more (after slowing) puts the feet under the hips

    def control(self) -> None:
        """Advance the trot by one physics step and set the joint motors for it."""
        dt = self.world.time_step
        cid = {"physicsClientId": self.client}
        if self.steps_left > 0:
            # the body cannot change speed at once: the feet's speed follows the move at
            # a limited acceleration (a trotting dog reversing at once falls over)
            step = ACCELERATION * dt
            asked = self.translate * MAX_SPEED * (BACKWARD_GAIN if self.translate < 0 else 1.0)
            self.speed += max(-step, min(step, asked - self.speed))
            turn, v = self._turn_rate(dt), self.speed
            if self.steps_left != math.inf and (self.speed or self.turn):
                self.steps_left = 1.0  # stopping: a whole cycle more once it has slowed
            # a stance foot moves against the body's motion at its hip: -(v - w y, w x)
            speeds = [(v - turn * y, turn * x) for _, x, y, _, _ in LEGS]
            scale = max(1.0, *(math.hypot(*s) / MAX_SPEED for s in speeds))
            self.feet_speed = [(sx / scale, sy / scale) for sx, sy in speeds]
            advance = dt / PERIOD
            self.steps_left = max(0.0, self.steps_left - advance)
            before, self.phase = self.phase, (self.phase + advance) % 1.0
            for i, (*_, offset) in enumerate(LEGS):
                self._step_leg(i, (before + offset) % 1.0, (self.phase + offset) % 1.0, dt)
            if not self.steps_left and any(self._up(leg) for leg in LEGS):
                self.steps_left = advance  # stand only once every foot is down
        now = [s[0] for s in p.getJointStates(self.body, self.joints, **cid)]
        p.setJointMotorControlArray(
            self.body, self.joints, p.VELOCITY_CONTROL,
            targetVelocities=[(g - q) / dt for g, q in zip(self._angles(), now, strict=True)],
            forces=[TORQUE] * len(self.joints), **cid,
        )

    def _turn_rate(self, dt: float) -> float:
        """The turn (rad/s) to ask of the feet: the one wanted, plus a correction that
        holds the heading the dog should have by now (its gyro: walking disturbs it)."""
        _, orientation = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        yaw = p.getEulerFromQuaternion(orientation)[2]
        step = ANGULAR_ACCELERATION * dt
        self.turn += max(-step, min(step, self.rotate * TURN_RATE - self.turn))
        wanted = self.turn
        self.heading_goal += wanted * dt
        error = (self.heading_goal - yaw + math.pi) % (2 * math.pi) - math.pi
        if abs(error) > MAX_HEADING_ERROR:  # the feet cannot keep up: do not wind up
            error = math.copysign(MAX_HEADING_ERROR, error)
            self.heading_goal = yaw + error
        if self.steps_left != math.inf:  # stopping: the next move corrects the heading
            return wanted
        return wanted + YAW_GAIN * error

    def _step_leg(self, i: int, before: float, after: float, dt: float) -> None:
        """Move leg ``i``'s foot from cycle phase ``before`` to ``after`` (0..1; on the
        ground below DUTY, in the air above)."""
        sx, sy = self.feet_speed[i]
        landing = (sx * DUTY * PERIOD / 2, sy * DUTY * PERIOD / 2)
        if after < DUTY:
            x, y = landing if before >= DUTY else self.feet_at[i]  # just down: a wrap
            self.feet_at[i] = (x - sx * dt, y - sy * dt)
        else:
            if before < DUTY:  # just lifted off
                self.swing_from[i] = self.feet_at[i]
            # a cubic from lift-off to landing that leaves and meets the ground at the
            # stance feet's speed, so a landing foot does not stop dead on the floor
            w = (after - DUTY) / (1 - DUTY)
            air = (1 - DUTY) * PERIOD
            a, b, c = 2 * w**3 - 3 * w**2 + 1, w**3 - 2 * w**2 + w, w**3 - w**2
            (x0, y0), (x1, y1) = self.swing_from[i], landing
            self.feet_at[i] = (a * x0 + (1 - a) * x1 - (b + c) * air * sx,
                               a * y0 + (1 - a) * y1 - (b + c) * air * sy)

    def _up(self, leg: tuple) -> bool:
        """Whether ``leg`` is in the air at this point of the cycle."""
        return (self.phase + leg[4]) % 1.0 >= DUTY

    def _angles(self) -> list[float]:
        """Hip roll, hip pitch and knee angles of every leg, in ``joints`` order."""
        angles = []
        for i, leg in enumerate(LEGS):
            _, _, _, knee, offset = leg
            lift = 0.0
            if self.steps_left > 0 and self._up(leg):
                u = (self.phase + offset) % 1.0
                lift = LIFT * math.sin(math.pi * (u - DUTY) / (1 - DUTY))
            x, y = self.feet_at[i]
            outward = math.copysign(SPLAY, LEGS[i][2])
            angles += leg_angles(x, y + outward, -STAND_HEIGHT + lift, knee)
        return angles


class _Link(NamedTuple):
    """One link of the dog as ``createMultiBody`` takes it."""

    shapes: tuple[int, int]  # collision, visual (-1: none)
    mass: float  # kg
    parent: int  # 1-based link index; 0 is the body
    at: list[float]  # the joint's position on the parent (m)
    joint: int  # pybullet joint type
    axis: list[float]
    mass_below: float  # m: the centre of mass along the link's z from its joint


def _shapes(client: int) -> dict[str, tuple[int, int]]:
    """(collision, visual) shape ids of the body, head, thigh, shin and foot."""
    cid = {"physicsClientId": client}

    def box(size: tuple[float, ...], colour: list[float]) -> tuple[int, int]:
        half = [h / 2 for h in size]
        return (p.createCollisionShape(p.GEOM_BOX, halfExtents=half, **cid),
                p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=colour, **cid))

    def limb(length: float, radius: float, colour: list[float]) -> tuple[int, int]:
        at = [0, 0, -length / 2]  # hanging down from its joint
        return (p.createCollisionShape(p.GEOM_CAPSULE, radius=radius, height=length,
                                       collisionFramePosition=at, **cid),
                p.createVisualShape(p.GEOM_CAPSULE, radius=radius, length=length,
                                    visualFramePosition=at, rgbaColor=colour, **cid))

    white, grey, dark = [0.92, 0.92, 0.9, 1], [0.6, 0.6, 0.62, 1], [0.15, 0.15, 0.15, 1]
    return {
        "body": box(BODY, white),
        "head": box(HEAD, white),
        "thigh": limb(THIGH, 0.014, grey),
        "shin": limb(SHIN - FOOT_RADIUS, 0.01, grey),
        "foot": (p.createCollisionShape(p.GEOM_SPHERE, radius=FOOT_RADIUS, **cid),
                 p.createVisualShape(p.GEOM_SPHERE, radius=FOOT_RADIUS, rgbaColor=dark, **cid)),
    }


def _links(shapes: dict[str, tuple[int, int]]) -> tuple[list[_Link], list[int], list[int]]:
    """The head and each leg's hip, thigh, shin and foot; the revolute joints' link
    indices (hip roll, hip pitch, knee per leg, in ``LEGS`` order) and the feet's."""
    pitch, roll, nothing = [0, 1, 0], [1, 0, 0], (-1, -1)
    links = [_Link(shapes["head"], MASSES["head"], 0, list(HEAD_AT), p.JOINT_FIXED, pitch, 0.0)]
    joints, feet = [], []
    for _, x, y, _, _ in LEGS:
        n = len(links)  # the hip's link index; n + 1 as a parent index
        links += [
            _Link(nothing, MASSES["hip"], 0, [HIPS_X + x, y, HIP_Z], p.JOINT_REVOLUTE, roll, 0.0),
            _Link(shapes["thigh"], MASSES["thigh"], n + 1, [0, 0, 0], p.JOINT_REVOLUTE, pitch,
                  -THIGH / 2),
            _Link(shapes["shin"], MASSES["shin"], n + 2, [0, 0, -THIGH], p.JOINT_REVOLUTE, pitch,
                  -(SHIN - FOOT_RADIUS) / 2),
            _Link(shapes["foot"], MASSES["foot"], n + 3, [0, 0, -SHIN], p.JOINT_FIXED, pitch, 0.0),
        ]
        joints += [n, n + 1, n + 2]
        feet.append(n + 3)
    return links, joints, feet
