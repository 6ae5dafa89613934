"""How fast the lower brain simulates, against aitk.robots (Pyro's successor) as the peer.

usage: python benchmarks/sim.py [--json] [--seconds S]

Measures, in one run on this machine:
  avoid_x_real_time    simulated seconds per wall second: the Avoid brain on the Pioneer
                       in `walls` (lockstep, brain + the 6 sonars it reads at 10 Hz +
                       physics), the median of three runs of S simulated seconds
  physics_x_real_time  physics alone along each Avoid run's own path: the same world and
                       robot given the run's wheel commands tick by tick, physics steps
                       only, no sensing and no brain (it ends where the run ended:
                       `replayed_same_path`)
  physics_circles_x_real_time  the same world and robot driving in circles, physics steps
                       only (the baseline before: its physics is cheaper, the robot is far
                       from the boxes, so even free sensing scored 0.8 against it)
  avoid_x_cpu_time     the Avoid runs per second of this process's CPU time (less
                       sensitive to other work on the machine)
  avoid_to_physics     each Avoid run's speed over that of its own path's physics alone,
                       run just after it (the median): the share of a tick's time that is
                       physics (1.0: sensing and the brain would cost nothing)
  avoid_to_circles     the same over physics in circles (the figure before)
  sensing_tick_us      one sensing tick as Avoid reads it: its three groups, 6 of the 16
                       sonars, cast on first read, in one rayTestBatch as they were read
                       the tick before (median, in µs)
  sensing_ring_us      one sensing tick that reads all 16 sonars, one rayTestBatch (median)
  camera_frame_ms      one camera frame: the Pioneer's 64 x 48 TinyRenderer image in
                       `colours`, segmented and classified (median, in ms)
  shade_ms             robot.camera.shade() on a new tick: a frame and the answer (median)
  seek_x_real_time     the seek agent (two processes; it asks SHADEQ and BLOBQ every step)
                       finding the red box in `colours`, simulated seconds per wall second,
                       median of seeds 0-2, beside avoid_agent_x_real_time: the range-only
                       avoid agent, two processes, in the same room for 60 s
  aitk_x_real_time     the same avoid logic on aitk.robots' Scribbler with 16 range
                       sensors in an 8 x 6 m room with the same boxes (its own 2D
                       simulator, 10 Hz); null when aitk.robots is not installed
                       (`pip install 'snarpy[bench]'`)
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import platform
import statistics
import time
from collections.abc import Iterator
from typing import Any


def avoid_runs(seconds: float) -> list[dict]:
    """Three Avoid runs, each followed by physics alone along its path (``physics_x``)
    and in circles (``circles_x``): the machine's load changes less within a run and its
    baselines than over the whole benchmark."""
    from snarpy.sim import run_brain
    from snarpy.sim.outputs import pose_dict

    runs = []
    for seed in (0, 1, 2):
        moves: list[tuple[float, float]] = []
        cpu = time.process_time()
        summary = run_brain(recording_avoid(moves), world="walls", duration=seconds, seed=seed)
        summary["x_cpu_time"] = seconds / (time.process_time() - cpu)
        summary["physics_x"], end = physics_along(moves)
        summary["same_path"] = pose_dict(end) == summary["final_pose"]
        summary["circles_x"] = physics_alone(min(seconds, 120.0))
        runs.append(summary)
    return runs


def recording_avoid(moves: list[tuple[float, float]]) -> type:
    """The bundled Avoid brain, noting the wheel command it leaves at each tick."""
    from snarpy.sim.loader import load_brain

    avoid = load_brain("Avoid")

    class Avoid(avoid):
        def step(self) -> None:
            super().step()
            moves.append((self.robot.translate, self.robot.rotate))

    return Avoid


def physics_along(moves: list[tuple[float, float]]) -> tuple[float, object]:
    """Physics alone along an Avoid run's path: its wheel commands, one a tick, and the
    tick's physics steps, nothing else; the speed, and where the robot ended."""
    from snarpy.sim.clock import TICK

    with pioneer_in("walls") as (world, robot):
        per_tick = max(1, round(TICK / world.time_step))
        start = time.perf_counter()
        for translate, rotate in moves:
            robot.move(translate, rotate)
            for _ in range(per_tick):
                world.step()
        wall = time.perf_counter() - start
        return len(moves) * per_tick * world.time_step / wall, robot.pose


def physics_alone(seconds: float) -> float:
    with pioneer_in("walls") as (world, robot):
        robot.move(0.3, 0.3)
        steps = round(seconds / world.time_step)
        start = time.perf_counter()
        for _ in range(steps):
            world.step()
        return steps * world.time_step / (time.perf_counter() - start)


@contextlib.contextmanager
def pioneer_in(world_name: str) -> Iterator[tuple[Any, Any]]:
    """A new physics client with the bundled world ``world_name`` and a Pioneer in it,
    disconnected afterwards."""
    from snarpy.sim.bullet import connect, disconnect
    from snarpy.sim.robots.pioneer import Pioneer
    from snarpy.sim.world import World, load_world

    client = connect()
    try:
        world = World(load_world(world_name), client)
        yield world, Pioneer(world)
    finally:
        disconnect(client)


def sensing_tick_us(ticks: int = 2000) -> dict[str, float]:
    """Median µs of one sensing tick as Avoid reads it (``sensing_tick_us``: the tick's
    start and its three groups, 6 of the 16 sonars) and of the whole ring
    (``sensing_ring_us``: all 16, what a recorder of every reading pays), from a few poses."""
    with pioneer_in("walls") as (world, robot):
        robot.move(0.3, 0.3)
        avoid, ring = [], []
        for i in range(ticks):  # Avoid's ticks first, then the ring's: each tick reads as
            if i % 10 == 0:  # the one before (what the array casts ahead, RangeArray)
                world.step()  # look from a few different poses
            start = time.perf_counter()
            robot.sense()
            if i < ticks // 2:
                for group in ("front", "left-front", "right-front"):
                    min(s.distance() for s in robot.range[group])
                avoid.append(time.perf_counter() - start)
            else:
                robot.range.readings.min()
                ring.append(time.perf_counter() - start)
        return {"sensing_tick_us": round(statistics.median(avoid) * 1e6, 1),
                "sensing_ring_us": round(statistics.median(ring) * 1e6, 1)}


def camera_costs(ticks: int = 200) -> dict[str, float]:
    """Median ms of one camera frame and of shade() on a new tick, from a few poses."""
    with pioneer_in("colours") as (world, robot):
        robot.move(0.0, 0.5)  # turning: each tick looks somewhere else
        frames, shades = [], []
        for i in range(ticks):
            world.step()
            robot.sense()  # the frame is stale: the next question renders one
            start = time.perf_counter()
            if i % 2:
                robot.camera.image()
                frames.append(time.perf_counter() - start)
            else:
                robot.camera.shade()
                shades.append(time.perf_counter() - start)
        return {"camera_frame_ms": round(statistics.median(frames) * 1e3, 2),
                "shade_ms": round(statistics.median(shades) * 1e3, 2)}


def agent_speeds() -> dict:
    """The seek agent (camera) and the avoid agent (range only), two processes each."""
    from snarpy.launcher import run_agent

    seek = [run_agent("seek", world="colours", duration=180.0, seed=seed) for seed in (0, 1, 2)]
    avoid = [run_agent("avoid", world="colours", duration=60.0, seed=seed) for seed in (0, 1, 2)]

    def speed(summary: dict) -> float:
        return summary["sim_seconds"] / summary["wall_seconds"]

    return {
        "seek_x_real_time": round(statistics.median(speed(s) for s in seek), 1),
        "seek_found_s": [s["sim_seconds"] for s in seek if s["ended"] == "done"],
        "avoid_agent_x_real_time": round(statistics.median(speed(s) for s in avoid), 1),
    }


def aitk_avoid(seconds: float) -> dict | None:
    try:
        from aitk.robots import RangeSensor, Scribbler, World
    except ImportError:
        return None
    from snarpy.sim.robots.pioneer import ARIA_SONARS
    from snarpy.sim.world import load_world

    spec = load_world("walls")
    with contextlib.redirect_stdout(io.StringIO()):
        world = World(800, 600, seed=0, quiet=True)  # centimetres, with a boundary wall
        for o in spec.obstacles:
            if o.kind != "box":
                continue
            xs = [x for x, _ in o.corners()]
            ys = [y for _, y in o.corners()]  # aitk's boxes are axis-aligned: use the hull
            world.add_wall("gray", 100 * min(xs) + 400, 300 - 100 * max(ys),
                           100 * max(xs) + 400, 300 - 100 * min(ys))
        robot = Scribbler(x=100 * spec.start.x + 400, y=300 - 100 * spec.start.y,
                          a=spec.start.heading)
        scale = 2 * robot.radius / 510  # the Pioneer's ring, shrunk to the Scribbler
        for i, (x, y, heading) in enumerate(ARIA_SONARS):
            robot.add_device(RangeSensor(position=(x * scale, y * scale), a=heading,
                                         max=500, width=15, name=f"sonar{i}"))
        world.add_robot(robot)
    unit = 2 * robot.radius  # one ROBOT unit, in cm

    def avoid(_world):
        def near(*ix: int) -> float:
            return min(robot[f"sonar{i}"].get_distance() for i in ix) / unit

        if near(3, 4) < 0.5:
            robot.move(0, 0.3)
        elif near(1, 2) < 0.8:
            robot.move(0.1, -0.3)
        elif near(5, 6) < 0.8:
            robot.move(0.1, 0.3)
        else:
            robot.move(0.5, 0)

    path = []

    def avoid_and_track(_world):
        path.append((robot.x, robot.y))
        avoid(_world)

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        start = time.perf_counter()
        world.seconds(seconds, avoid_and_track, real_time=False, show=False,
                      show_progress=False, quiet=True)
        wall = time.perf_counter() - start
    travelled = sum(math.dist(a, b) for a, b in zip(path, path[1:], strict=False)) / 100
    return {"x_real_time": seconds / wall, "distance_m": travelled}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--seconds", type=float, default=300.0,
                        help="simulated seconds per Avoid run (300)")
    parser.add_argument("--avoid-only", action="store_true",
                        help="only the Avoid brain against physics alone (avoid_to_physics)")
    args = parser.parse_args()
    result = measure(args.seconds, args.avoid_only)
    result["load_average_1m"] = os.getloadavg()[0]  # other work on the machine slows all this
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key:22} {value}")


def measure(seconds: float, avoid_only: bool) -> dict:
    runs = avoid_runs(seconds)
    result = {
        "avoid_x_real_time": round(statistics.median(r["x_real_time"] for r in runs), 1),
        # per second of this process's CPU: what the wall figure is on an idle machine
        "avoid_x_cpu_time": round(statistics.median(r["x_cpu_time"] for r in runs), 1),
        "physics_x_real_time": round(statistics.median(r["physics_x"] for r in runs), 1),
        "physics_circles_x_real_time": round(statistics.median(r["circles_x"] for r in runs), 1),
        "avoid_to_physics": round(statistics.median(r["x_real_time"] / r["physics_x"]
                                                    for r in runs), 3),
        "avoid_to_circles": round(statistics.median(r["x_real_time"] / r["circles_x"]
                                                    for r in runs), 3),
        "replayed_same_path": all(r["same_path"] for r in runs),
        **sensing_tick_us(),
        "avoid_collisions": sum(r["collisions"] for r in runs),
        "avoid_distance_m": [r["distance_m"] for r in runs],
        "sim_seconds_per_run": seconds,
        "python": platform.python_version(),
    }
    if avoid_only:
        return result
    result.update(**camera_costs(), **agent_speeds(), aitk_x_real_time=None)
    aitk = aitk_avoid(min(seconds, 120.0))
    if aitk is not None:
        result["aitk_x_real_time"] = round(aitk["x_real_time"], 1)
        result["aitk_distance_m"] = round(aitk["distance_m"], 1)
        result["aitk_sim_seconds"] = min(seconds, 120.0)
    return result


if __name__ == "__main__":
    main()
