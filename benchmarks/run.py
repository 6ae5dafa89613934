"""The two-process agent against its single-process baseline, measured in one run.

    python benchmarks/run.py [--json] [--duration 300] [--repeats 3]

The paper maps Pyro's Avoid brain onto the architecture: the KL decides, PMLa/PMLb
translate, robotipc carries, PMLc acts. This runs both in the same world for the same
simulated time, alternately: ``snarpy run avoid`` (two processes, two mqI helpers, the
bridge in lockstep) and ``snarpy brain Avoid`` (one process, the Pyro-style baseline),
and reports simulated seconds per wall second for each, the ratio, and what each robot
did (distance, collisions). Each writes its summary, trajectory and picture, as the two
commands do (the agent its replay page too, as ``run_agent`` does unless told not to;
``snarpy brain`` writes one as well, ``run_brain`` does not). Start-up (pybullet, the KL
file) is included in both, but not alike: the brain runs in this process, with numpy and
pybullet loaded already, where the agent starts a process B, which loads them (0.3-0.4 s
of a 3-second run here). So ``agent_to_brain_loop_ratio`` compares the two tick loops
alone, each timed by the same runner (``x_real_time`` in each summary: B's loop for the
agent), the steady speed an avoid step's cost sets; ``agent_to_brain_speed_ratio`` the
whole calls. Like any process that runs one run after another, this one forks each run's
process B from its warm process (``snarpy.launcher.warm``; the first run here starts it),
with Python, numpy, pybullet and Pillow loaded, as the brain has them loaded in this
process. The same agent with its B spawned afresh each time (``SNARPY_WARM=0``: what a
single ``run_agent`` call in a new process pays; ``snarpy run`` starts its B in its first
milliseconds instead) runs in the same loop: ``spawned_b_agent`` and
``spawned_b_agent_to_brain_speed_ratio``.

In the same run, with the same world, seeds and simulated time, the foreign higher
brains drive the same PMLc: the Lisp avoid agent (SBCL), the Prolog one (SWI-Prolog) and
real SNePS 2.8 (when ``SNEPS_HOME`` is set; its core is built before timing starts):
``lisp_x_real_time``, ``prolog_x_real_time``, ``sneps_x_real_time``. A brain whose
interpreter is missing is left out of the figures.

The paper's second architecture runs in the same loop: ``snarpy run --brain AskingAvoid
--reasoner examples/asking/rules.snepslog`` (Avoid in charge, asking the KL each step),
with the reasoner's round trip per ASK as the brain sees it (``ask_round_trip``: a
``Client`` asking a ``snarpy reasoner`` process, both with their mqI helpers).

Start-up, in the same run: ``startup_s`` is the wall time of the whole command
``snarpy run avoid --duration 1`` (one robot second: both processes, both helpers, the
outputs), ``import_floor_s`` that of ``python -c "import pybullet, numpy"`` (what any
simulation in Python pays), each the median of five; ``startup_ratio`` is the first over
the second.

``--realtime`` measures instead the avoid agent on the wall clock for ``--duration``
seconds (300: five minutes), as ``--gui`` runs it: ``realtime_decision_ratio`` is its
decisions per robot second over the 4 its 0.25 s steps allow (1.0: it never waits for the
lower brain), and ``realtime_collisions`` what it hit meanwhile.

Also in the same run, the same agent with its two halves over ZeroMQ on loopback TCP
(``snarpy lower --listen`` in a process of its own, ``run_agent(..., remote=...)`` here, as
``snarpy run avoid --connect`` does): ``zmq_tcp_agent`` and its ratio to the queue
transport's run of the same seed, ``zmq_to_queue_speed_ratio`` (left out where mqI was
built without ZeroMQ).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from snarpy import robotipc
from snarpy.asking import run_asking
from snarpy.foreign import higher_command
from snarpy.launcher import ChildBrain, Remote, run_agent, warm
from snarpy.reasoner import Client
from snarpy.resources import data_dir
from snarpy.sim import run_brain

RULES = data_dir("examples") / "asking" / "rules.snepslog"


def timed(fn, **kwargs) -> tuple[float, dict]:
    start = time.perf_counter()
    summary = fn(**kwargs)
    return time.perf_counter() - start, summary


def foreign_brains() -> dict[str, list[str]]:
    """The foreign higher brains this machine can run, by figure name."""
    examples = data_dir("examples")
    brains = {}
    if shutil.which("sbcl"):
        brains["lisp"] = higher_command(examples / "avoid-lisp" / "avoid.lisp")
        if os.environ.get("SNEPS_HOME"):
            from snarpy import sneps

            brains["sneps"] = sneps.higher_command(examples / "avoid" / "avoid.snepslog",
                                                   "avoid")
    if shutil.which("swipl"):
        brains["prolog"] = higher_command(examples / "avoid-prolog" / "avoid.pl")
    return brains


def startup(tmp: Path, times: int = 5) -> dict[str, float]:
    """The 1-robot-second run's wall time against the import floor (medians, seconds).
    snarpy's bytecode is written first, as ``make`` does (``make compiled``): where
    PYTHONDONTWRITEBYTECODE is set, a run would otherwise compile its modules every time."""
    root = Path(__file__).resolve().parent.parent
    subprocess.run([sys.executable, "-m", "compileall", "-q",
                    *(str(root / d) for d in ("snarpy", "brains", "examples"))], check=True)
    snarpy = [sys.executable, "-m", "snarpy", "run", "avoid", "--duration", "1"]
    floor = [sys.executable, "-c", "import pybullet, numpy"]
    runs, floors = [], []
    for i in range(times):  # alternately, so a change in the machine's load hits both
        for command, walls in ((snarpy + ["--out", str(tmp / f"startup{i}")], runs),
                               (floor, floors)):
            began = time.perf_counter()
            subprocess.run(command, check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
            walls.append(time.perf_counter() - began)
    run_s, floor_s = statistics.median(runs), statistics.median(floors)
    return {"startup_s": round(run_s, 3), "import_floor_s": round(floor_s, 3),
            "startup_ratio": round(run_s / floor_s, 2)}


def realtime(duration: float, world: str, tmp: Path) -> dict:
    """The avoid agent on the wall clock: decisions per robot second over 4, collisions."""
    summary = run_agent("avoid", world=world, duration=duration, seed=0, realtime=True,
                        out_dir=tmp / "realtime")
    decisions = summary["primitive_acts"]["decidedirection"]
    return {"realtime_seconds": summary["sim_seconds"], "realtime_decisions": decisions,
            "realtime_decision_ratio": round(decisions / summary["sim_seconds"] / 4, 3),
            "realtime_collisions": summary["collisions"],
            "load_average_1m": os.getloadavg()[0]}


def run_foreign(command: list[str], world: str, duration: float, seed: int, out: Path) -> dict:
    """One run with a foreign higher brain, as ``snarpy run FILE.lisp`` (or ``.pl``, or
    ``--kl sneps``) does it: the launcher, the lower brain, the brain as a child; the
    summary."""
    return run_agent("avoid", world=world, duration=duration, seed=seed, out_dir=out,
                     higher=ChildBrain(command, name="avoid"))


def spawned(**kwargs) -> dict:
    """The avoid agent with its process B spawned afresh (``SNARPY_WARM=0``)."""
    before = os.environ.get(warm.OFF)
    os.environ[warm.OFF] = "0"
    try:
        return run_agent("avoid", **kwargs)
    finally:
        if before is None:
            del os.environ[warm.OFF]
        else:
            os.environ[warm.OFF] = before


def ask_round_trip(asks: int = 2000) -> dict:
    """Microseconds per ASK (median of five batches), the brain's wait for an answer."""
    prefix = f"snarpybench{os.getpid()}"
    server = subprocess.Popen([sys.executable, "-m", "snarpy", "reasoner", str(RULES),
                               "--prefix", prefix], stderr=subprocess.DEVNULL)
    try:
        with Client(prefix=prefix) as kl:
            kl.tell("reading(front, 0.42). reading(left, 0.9). reading(right, 1.3).")
            batches = []
            for _ in range(5):
                start = time.perf_counter()
                for _ in range(asks // 5):
                    kl.ask("shouldgo(?d)?")
                batches.append((time.perf_counter() - start) / (asks // 5))
        server.wait(timeout=30)
    finally:
        if server.poll() is None:
            server.kill()
            server.wait()
    return {"asks": asks, "us_per_ask": round(1e6 * statistics.median(batches), 1)}


def run_over_tcp(world: str, duration: float, seed: int, out: Path) -> dict:
    """One run of the avoid agent with its lower brain listening on a loopback TCP port
    in a process of its own; the lower brain's summary with the higher brain's acts."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        endpoint = f"tcp://127.0.0.1:{probe.getsockname()[1]}"
    lower = subprocess.Popen(
        [sys.executable, "-m", "snarpy", "lower", "--listen", endpoint, "--world", world,
         "--seed", str(seed), "--out", str(out / "lower")], stdout=subprocess.DEVNULL)
    higher = run_agent("avoid", duration=duration, seed=seed, out_dir=out / "higher",
                       remote=Remote.checked(endpoint))
    if lower.wait() != 0:
        raise SystemExit(f"the lower brain over TCP failed (exit {lower.returncode})")
    summary = json.loads((out / "lower" / "summary.json").read_text())
    return {**summary, "acts_performed": higher["acts_performed"]}


def zmq_figures(xs: list[float], ratios: list[float], last: dict | None) -> dict:
    """The ZeroMQ rows (none where mqI has no ZeroMQ)."""
    if last is None:
        return {}
    return {"zmq_tcp_agent": {"x_real_time": round(statistics.median(xs), 1),
                              "distance_m": last["distance_m"],
                              "collisions": last["collisions"],
                              "acts_performed": last["acts_performed"]},
            "zmq_to_queue_speed_ratio": round(statistics.median(ratios), 3)}


def arguments() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print only the JSON figures")
    parser.add_argument("--duration", type=float, default=300.0, help="simulated seconds")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each, alternating")
    parser.add_argument("--world", default="walls")
    parser.add_argument("--realtime", action="store_true",
                        help="measure only the realtime agent (realtime_decision_ratio)")
    parser.add_argument("--startup-only", action="store_true",
                        help="measure only start-up (startup_ratio)")
    return parser.parse_args()


def main() -> None:
    args = arguments()
    with tempfile.TemporaryDirectory() as tmp:
        if args.realtime:
            print(json.dumps(realtime(args.duration, args.world, Path(tmp))))
            return
        starting = startup(Path(tmp))
        if args.startup_only:
            print(json.dumps(starting))
            return
        result = {**speeds(args, Path(tmp)), **starting, "repeats": args.repeats,
                  "load_average_1m": os.getloadavg()[0]}  # other work slows all this
    print(json.dumps(result) if args.json else json.dumps(result, indent=2))


def _speed(xs: list[float], loops: list[float], last: dict, *more: str) -> dict:
    """A brain's figures: robot seconds a wall second, the whole call's and its tick
    loop's (medians), and what its last run did."""
    return {"x_real_time": round(statistics.median(xs), 1),
            "loop_x_real_time": round(statistics.median(loops), 1),
            **{key: last[key] for key in ("distance_m", "collisions", *more)}}


def speeds(args: argparse.Namespace, tmp: Path) -> dict:
    """The agent, the brain, the asking brain and the foreign brains, alternately."""
    agent_x, brain_x, asking_x, ratios = [], [], [], []
    agent_loop, brain_loop = [], []
    spawned_x, spawned_ratios, spawned_loop = [], [], []
    agent_last = brain_last = asking_last = None
    brains = foreign_brains()
    foreign_x: dict[str, list[float]] = {name: [] for name in brains}
    foreign_last: dict[str, dict] = {}
    zmq_x, zmq_ratios, zmq_last = [], [], None
    over_tcp = robotipc.zmq_available()
    for i in range(args.repeats):
        for name, command in brains.items():
            wall, foreign_last[name] = timed(run_foreign, command=command,
                                             world=args.world, duration=args.duration,
                                             seed=i, out=tmp / f"{name}{i}")
            foreign_x[name].append(foreign_last[name]["sim_seconds"] / wall)
        wall_a, agent_last = timed(run_agent, agent="avoid", world=args.world,
                                   duration=args.duration, seed=i, out_dir=tmp / f"agent{i}")
        wall_b, brain_last = timed(run_brain, brain="Avoid", world=args.world,
                                   duration=args.duration, seed=i, out_dir=tmp / f"brain{i}")
        # (after the brain: each ratio's two runs side by side, as the machine's speed drifts)
        wall_s, spawned_last = timed(spawned, world=args.world, duration=args.duration,
                                     seed=i, out_dir=tmp / f"spawned{i}")
        wall_c, asking_last = timed(run_asking, brain="AskingAvoid", kl_file=RULES,
                                    world=args.world, duration=args.duration, seed=i,
                                    out_dir=tmp / f"asking{i}")
        asking_x.append(asking_last["sim_seconds"] / wall_c)
        agent_x.append(agent_last["sim_seconds"] / wall_a)
        brain_x.append(brain_last["sim_seconds"] / wall_b)
        ratios.append(agent_x[-1] / brain_x[-1])
        spawned_x.append(spawned_last["sim_seconds"] / wall_s)
        spawned_ratios.append(spawned_x[-1] / brain_x[-1])
        spawned_loop.append(spawned_last["x_real_time"])
        agent_loop.append(agent_last["x_real_time"])
        brain_loop.append(brain_last["x_real_time"])
        if over_tcp:
            wall_z, zmq_last = timed(run_over_tcp, world=args.world, duration=args.duration,
                                     seed=i, out=tmp / f"z{i}")
            zmq_x.append(zmq_last["sim_seconds"] / wall_z)
            zmq_ratios.append(zmq_x[-1] / agent_x[-1])
    return {
        "world": args.world,
        "sim_seconds": args.duration,
        "two_process_agent": _speed(agent_x, agent_loop, agent_last, "acts_performed"),
        "single_process_avoid_brain": _speed(brain_x, brain_loop, brain_last),
        "asking_avoid_brain": {
            "x_real_time": round(statistics.median(asking_x), 1),
            "distance_m": asking_last["distance_m"],
            "collisions": asking_last["collisions"],
            "asks": asking_last["asks"],
            "reasoner_ms_per_request": asking_last["reasoner_ms_per_request"],
        },
        "reasoner_round_trip": ask_round_trip(),
        "agent_to_brain_speed_ratio": round(statistics.median(ratios), 3),
        "agent_to_brain_loop_ratio": round(statistics.median(
            [a / b for a, b in zip(agent_loop, brain_loop, strict=True)]), 3),
        "spawned_b_agent": _speed(spawned_x, spawned_loop, spawned_last, "acts_performed"),
        "spawned_b_agent_to_brain_speed_ratio": round(statistics.median(spawned_ratios), 3),
        **zmq_figures(zmq_x, zmq_ratios, zmq_last),
        **{f"{name}_x_real_time": round(statistics.median(xs), 1)
           for name, xs in foreign_x.items()},
        "foreign_collisions": {name: s["collisions"] for name, s in foreign_last.items()},
    }


if __name__ == "__main__":
    main()
