"""The brain contract (Pyro's): a class with ``setup()`` and ``step()`` over one robot.

A brain file (``brains/NAME.py`` or any path) defines one subclass of ``Brain``::

    from snarpy.sim import Brain

    class Forward(Brain):
        def step(self):
            self.robot.move(0.5, 0)

The runner (``snarpy.sim.runner.run_brain``) builds the world and the robot, makes the
brain, calls ``setup()`` once, ``step()`` every tick (0.1 s of simulated time, 10 Hz)
with fresh range readings, and ``teardown()`` once at the end, however the run ends.
Finding and importing brain files is ``snarpy.sim.loader``'s.
"""

from __future__ import annotations

import random
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from snarpy.sim.clock import Clock
    from snarpy.sim.robots import Robot
    from snarpy.sim.world import World


class Brain:
    """Base class of every brain. Override ``setup`` and ``step``; the rest is optional.

    What a brain sees, all set before ``setup``:

    - ``self.robot``: the robot (``snarpy.sim.robots.Robot``): ``move(translate, rotate)``
      in [-1, 1], ``range[group]`` in ROBOT units, ``camera``, ``pose`` (m, degrees).
    - ``self.clock``: simulated time (``snarpy.sim.clock.Clock``): ``time`` in seconds.
    - ``self.world``: the pybullet world (``snarpy.sim.world.World``).
    - ``self.options``: the ``--set KEY=VALUE`` options, as strings.
    - ``self.random``: a ``random.Random`` seeded with the run's ``--seed``.

    ``gates_time``: a brain that sets it (PMLc) owns simulated time in lockstep mode: the
    world moves only while it sleeps through ``self.clock.sleep``; between sleeps the
    runner calls ``step()`` as fast as it returns, and ``wait()`` when there is nothing to do.
    In realtime mode such a brain is also stepped between ticks, whenever the world waits
    for the wall clock (after ``wait()`` up to the time of the next physics step), so it
    answers its peer at once; what it reads then are the current tick's readings.
    """

    gates_time = False

    def __init__(self, robot: Robot, clock: Clock, world: World,
                 options: dict[str, Any] | None = None, seed: int | None = 0) -> None:
        self.robot, self.clock, self.world = robot, clock, world
        self.options = dict(options or {})
        self.random = random.Random(seed)
        self.finished: str | None = None

    def setup(self) -> None:
        """Called once, before the first step, with the robot at its start."""

    def step(self) -> None:
        """Called every 0.1 s of simulated time (10 Hz), just after the range sensors
        were read; a move set here holds until the next one."""
        raise NotImplementedError

    def wait(self, timeout: float) -> None:
        """Block up to ``timeout`` wall seconds until ``step()`` may have work
        (time-gating brains only; called while simulated time is frozen, or in realtime
        until the next physics step is due)."""

    def finish(self, reason: str = "brain") -> None:
        """Ask the runner to end the run after this step; ``reason`` is the summary's
        ``ended``."""
        self.finished = reason

    def teardown(self) -> None:
        """Called once at the end of a run, however it ends (duration, finish, Ctrl-C,
        an exception)."""

    def report(self) -> dict[str, Any]:
        """Extra keys for summary.json (JSON values), asked once after teardown."""
        return {}
