"""The brain runner: one loop that steps a brain over a robot in a world, and its outputs.

``run_brain`` is the one runner: ``snarpy brain``, ``python -m snarpy.sim`` (what a
launcher starts as the lower-brain process) and the tests all use it. Each tick (0.1 s of
simulated time) it reads the robot's range sensors, records a trajectory row and calls
the brain's ``step()``; between ticks it runs the physics (two steps of 1/20 s, twenty of
1/200 s for the dog), as fast as it can in lockstep or on the wall clock in realtime. It
returns the summary dict and, given ``out_dir``, writes summary.json, trajectory.csv and
trajectory.png there (``snarpy.sim.outputs``).

Signals: ``stop_on_signals()`` makes SIGTERM (and SIGINT, unless someone handles it) end
a run the way Ctrl-C does, cleanly and with its outputs, but never once the tick loop is
over: a launcher's stop then must not cut the teardown and outputs short.
"""

from __future__ import annotations

import inspect
import signal
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from snarpy.errors import SnarpyError
from snarpy.sim.brain import Brain
from snarpy.sim.loader import load_brain

if TYPE_CHECKING:
    from snarpy.sim.clock import Clock
    from snarpy.sim.outputs import Trajectory
    from snarpy.sim.robots import Robot
    from snarpy.sim.world import World, WorldSpec

Progress = Callable[[float, float], None]  # (simulated seconds so far, of the whole run)


class Watcher(Protocol):
    """Something shown a run as it goes (a replay recorder, a live view): it may read the
    world and the robot (as a brain does), and must change neither."""

    def start(self, world: World, robot: Robot) -> None: ...

    def tick(self, t: float, robot: Robot) -> None:
        """Robot time ``t`` (s), after the tick's sensing."""

    def end(self, t: float, robot: Robot) -> None: ...


def run_brain(
    brain: str | Path | type[Brain],
    world: str | Path = "walls",
    robot: str = "pioneer",
    duration: float = 60.0,
    seed: int = 0,
    realtime: bool = False,
    out_dir: str | Path | None = None,
    gui: bool = False,
    options: dict[str, Any] | None = None,
    robot_options: dict[str, Any] | None = None,
    progress: Progress | None = None,
    watchers: Sequence[Watcher] = (),
) -> dict[str, Any]:
    """Run a brain on a robot in a world for ``duration`` simulated seconds (> 0).

    ``brain``: a bundled name, a path, or a ``Brain`` subclass. ``world``: a bundled name
    or a path. ``robot``: a registered robot's name. ``seed`` seeds the sensor noise and
    ``brain.random``. ``realtime`` makes simulated time follow the wall clock (default
    lockstep); ``gui`` opens pybullet's window and implies ``realtime``. ``options`` reach
    the brain as ``self.options``; ``robot_options`` the robot's constructor.
    ``progress(sim, total)`` is called every 10 simulated seconds. The run ends at
    ``duration``, when the brain calls ``finish()``, or on Ctrl-C; the summary's
    ``ended`` says which. Each of ``watchers`` is shown the world and robot at the start,
    the robot at every tick (after sensing) and at the end (``Watcher``).
    """
    from snarpy.sim.bullet import connect, disconnect
    from snarpy.sim.outputs import Trajectory, write_outputs
    from snarpy.sim.world import load_world

    if not duration > 0:
        raise SnarpyError(f"--duration must be a positive number of seconds, not {duration}")
    spec = load_world(world)
    cls = brain if inspect.isclass(brain) else load_brain(brain)
    realtime = realtime or gui  # a window is for watching: lockstep would be a blur
    client = connect(gui)
    trajectory = Trajectory()
    try:
        sim, bot, clock, mind = _build(spec, cls, client, robot, seed, realtime, gui, options,
                                       robot_options)
        start = bot.pose
        for watcher in watchers:
            watcher.start(sim, bot)
        ended = _loop(mind, bot, sim, clock, trajectory, duration, progress, watchers)
        for watcher in watchers:
            watcher.end(clock.time, bot)
        trajectory.contact_points = list(bot.contact_points)
        trajectory.measure(spec, bot.footprint)
        summary = _summary(mind, bot, spec, clock, trajectory, ended, seed, start)
    finally:
        disconnect(client)
    if out_dir is not None:
        write_outputs(out_dir, summary, trajectory, spec)
    return summary


def _build(spec: WorldSpec, cls: type[Brain], client: int, robot: str, seed: int,
           realtime: bool, gui: bool, options: dict[str, Any] | None,
           robot_options: dict[str, Any] | None) -> tuple[World, Robot, Clock, Brain]:
    """The world (at the robot's physics step), the robot, the clock and the brain."""
    from snarpy.sim.clock import Clock
    from snarpy.sim.robots import make_robot, robot_class
    from snarpy.sim.world import TIME_STEP, World

    step = robot_class(robot).physics_step  # the dog walks only at short steps
    sim = World(spec, client, time_step=min(TIME_STEP, step or TIME_STEP))
    if gui:
        sim.look_from_above()
    bot = make_robot(robot, sim, seed=seed, **(robot_options or {}))
    clock = Clock(sim.time_step, "realtime" if realtime else "lockstep", gated=cls.gates_time)
    return sim, bot, clock, cls(bot, clock, sim, options, seed=seed)


def _summary(mind: Brain, bot: Robot, spec: WorldSpec, clock: Clock, trajectory: Trajectory,
             ended: str, seed: int, start: Any) -> dict[str, Any]:
    """summary.json's keys: what ran where, how long, how far, what it touched."""
    from snarpy.sim.outputs import pose_dict

    final, nearest = bot.pose, trajectory.min_clearance
    summary: dict[str, Any] = {
        "brain": type(mind).__name__,
        "robot": bot.name,
        "world": spec.name,
        "world_file": str(spec.path),
        "seed": seed,
        "clock": clock.mode,
        "ended": ended,
        "sim_seconds": round(clock.time, 3),
        "wall_seconds": round(clock.wall, 3),
        "x_real_time": round(clock.time / clock.wall, 1) if clock.wall > 0 else None,
        "distance_m": round(trajectory.distance_m, 3),
        "collisions": bot.collisions,
        # how close it came to anything: its footprint's clearance (snarpy.sim.clearance)
        "min_range_m": None if nearest is None else round(nearest, 4),
        "start_pose": pose_dict(start),
        "final_pose": pose_dict(final),
        **mind.report(),
    }
    if bot.camera is not None and bot.camera.frames:  # only a brain that looked
        summary["camera_frames"] = bot.camera.frames
    return summary




def _loop(mind: Brain, bot: Robot, sim: World, clock: Clock, trajectory: Trajectory,
          duration: float, progress: Callable[[float, float], None] | None,
          watchers: Sequence[Watcher]) -> str:
    """The tick loop: sense and step at each tick, physics in between; returns why it ended."""
    global _ending
    _ending = False
    limit = round(duration / clock.time_step)
    stepped_at = -1
    try:
        mind.setup()
        while mind.finished is None and clock.steps < limit:
            if clock.at_tick() and stepped_at != clock.steps:
                stepped_at = clock.steps
                bot.sense()
                # The row is the tick as sensed, before the brain acts on it: a PMLc brain
                # may or may not have a directive waiting at this instant (the higher brain
                # runs on its own), and that must not show in a repeatable trajectory.
                _record(trajectory, clock, bot, watchers)
                mind.step()
                if progress is not None and stepped_at % (clock.steps_per_tick * 100) == 0:
                    progress(clock.time, duration)
            elif clock.may_advance():
                bot.control()
                sim.step()
                bot.check_contact()
                clock.advanced()
            elif clock.gated:
                mind.wait(0.5)  # time is frozen until the brain sleeps: let it think
                mind.step()
            elif mind.gates_time:  # realtime: answer its peer while the world waits
                mind.wait(clock.ahead())
                mind.step()
            else:
                clock.pace()
        if mind.finished is None:
            bot.sense()
            _record(trajectory, clock, bot, watchers)
        return mind.finished or "duration"
    except KeyboardInterrupt:
        return "interrupted"
    except SnarpyError:
        raise
    except Exception as error:
        raise _brain_failed(mind, error) from error
    finally:
        _ending = True  # from here on a stop signal must not cut the outputs short
        mind.teardown()


def _record(trajectory: Trajectory, clock: Clock, bot: Robot,
            watchers: Sequence[Watcher]) -> None:
    # no range reading here: the row would make every tick cast every beam
    trajectory.record(clock.time, bot.pose, bot.translate, bot.rotate, bot.stall,
                      bot.collisions)
    for watcher in watchers:
        watcher.tick(clock.time, bot)


def _brain_failed(mind: Brain, error: Exception) -> SnarpyError:
    """A bug in a brain, told in one line: what it raised and where in the brain's file."""
    where = ""
    brain_file = type(mind).step.__code__.co_filename
    for frame in reversed(traceback.extract_tb(error.__traceback__)):
        if frame.filename == brain_file:
            where = f" at {frame.filename}:{frame.lineno}"
            break
    return SnarpyError(f"brain {type(mind).__name__} failed{where}: {error!r} (--debug for "
                       "the traceback)")




_ending = False  # set once the tick loop is over: the run is shutting down anyway


def _interrupt(signum: int, frame: object) -> None:
    # A launcher stops this process with SIGINT or SIGTERM, and the kernel sends SIGTERM
    # when the launcher dies; both may come while the run is already ending (the bridge
    # told it first), and must then not cut its teardown and outputs short.
    if not _ending:
        raise KeyboardInterrupt


def stop_on_signals() -> None:
    """End a run on SIGTERM as cleanly as on Ctrl-C (the bridge shut down, its queues
    removed, the outputs written), and on SIGINT too unless it already has a handler."""
    signal.signal(signal.SIGTERM, _interrupt)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _interrupt)
