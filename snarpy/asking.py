"""``snarpy run --brain BRAIN --reasoner FILE``: the paper's second architecture.

A Python brain is in charge: process B runs it in the simulator (``python -m snarpy.sim
BRAIN``), and it asks a reasoner when it needs to (``snarpy.reasoner.Client``). The
reasoner, FILE's KL with FILE's PMLa module, is served in this process as agent 0 of the
bridge (``snarpy.reasoner.Reasoner``). The launcher's rules hold (``snarpy.launcher``):
both processes, both helpers and both queues are gone afterwards however the run ends.

Time: the brain's ``step()`` waits for each answer, and the simulator steps only between
brain steps, so in lockstep (the default) the world waits while the reasoner thinks and a
seeded run repeats exactly. The brain ends the run at ``--duration`` by itself and says
BYE; the summary then also counts the reasoner's requests and its thinking time.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from snarpy import robotipc
from snarpy.errors import SnarpyError
from snarpy.launcher import END_TIMEOUT_S, LowerBrain, _queue_ids, unbegun
from snarpy.reasoner import Reasoner
from snarpy.view.watch import AgentWatch


def run_asking(
    brain: str,
    kl_file: str | Path,
    world: str = "walls",
    robot: str = "pioneer",
    duration: float = 60.0,
    seed: int = 0,
    realtime: bool = False,
    gui: bool = False,
    out_dir: str | Path | None = None,
    backend: str = "mqi",
    queues: tuple[int, int] | None = None,
    prefix: str = robotipc.DEFAULT_PREFIX,
    replay: bool = True, view: bool = False, view_port: int = 0,
    say: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run ``brain`` (a bundled name or a path) in a world, answered by a reasoner serving
    ``kl_file``; return the summary (also in ``out_dir``). ``duration``: robot seconds
    (simulated, unless ``realtime``); the rest as for ``launcher.run_agent`` (no timeline)."""
    from snarpy.kl import KL
    from snarpy.pml.pmla import load_agent
    from snarpy.sim.loader import resolve_brain

    if not duration > 0:
        raise SnarpyError(f"--duration must be a positive number of seconds, not {duration}")
    brain_file = resolve_brain(brain)
    q1, q2 = queues or _queue_ids()
    out = Path(out_dir or Path("runs") / f"{brain_file.stem}-{Path(world).stem}")
    summary_file = out / "summary.json"
    for name in ("summary.json", "replay.html"):  # what must be this run's, or not be
        (out / name).unlink(missing_ok=True)
    out.mkdir(parents=True, exist_ok=True)  # a run stopped before the brain began has a summary
    args = _lower_args(world, robot, seed, out, duration, q1, q2, backend, prefix, realtime,
                       gui, replay)
    kl = KL()
    load_agent(kl, kl_file, seed=seed)  # a bad file costs no process
    watch = AgentWatch(replay, view, view_port, {"brain": brain_file.stem}, say, _UNSEEN)
    wall_start = time.monotonic()
    lower = bridge = None
    try:
        lower = LowerBrain(args, brain=str(brain_file), feed_fd=watch.feed_fd)
        watch.started()
        bridge = robotipc.open_bridge(0, q1, q2, backend=backend, prefix=prefix)
        reasoner = _serve(Reasoner(kl, bridge), lower)
        summary = _lower_summary(summary_file, lower, reasoner, [robot, world, seed])
        summary.update(_reasoner_report(reasoner, kl_file, time.monotonic() - wall_start))
        summary_file.write_text(json.dumps(summary, indent=2) + "\n")
        watch.write(out, summary)
        return summary
    except robotipc.RobotIPCError as error:
        raise SnarpyError(f"the bridge to the lower brain failed: {error}") from None
    finally:
        if bridge is not None:
            bridge.shutdown()
        if lower is not None:
            lower.stop(timeout=5)
            lower.close()
        watch.close()
        robotipc.unlink_queues(robotipc.queue_name(q1, prefix), robotipc.queue_name(q2, prefix))


_UNSEEN = ("the brain in charge asks a reasoner: no KL acts here (summary.json counts "
           "its asks)")


def _lower_args(world: str | Path, robot: str, seed: int, out: Path, duration: float,
                q1: int, q2: int, backend: str, prefix: str, realtime: bool, gui: bool,
                replay: bool) -> list[str]:
    """The lower brain's command line (process B's options)."""
    args = ["--world", str(world), "--robot", robot, "--seed", str(seed), "--out", str(out),
            "--duration", str(duration), "--set", f"q1={q1}", "--set", f"q2={q2}",
            "--set", f"backend={backend}", "--set", f"prefix={prefix}"]
    return (args + ["--realtime"] * realtime + ["--gui"] * gui
            + ["--no-replay"] * (not replay))


def _serve(reasoner: Reasoner, lower: LowerBrain) -> Reasoner:
    """Answer the brain until it says BYE (or dies, or Ctrl-C), then let it end."""
    # Ctrl-C is a KeyboardInterrupt here even when this process was started with SIGINT
    # ignored, as a shell starts background jobs (and land.sh its suite): as `snarpy run`.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        reasoner.serve(idle=lambda: not lower.alive())
    except KeyboardInterrupt:
        # The brain stops too and writes its outputs. The bridge may have been cut short
        # mid-request: closing it tells the brain (PeerGone) not to wait for a reply.
        lower.proc.send_signal(signal.SIGINT)
        reasoner.bridge.shutdown()
        reasoner.ended = "interrupted"
    finally:
        signal.signal(signal.SIGINT, previous)
    try:
        lower.proc.wait(timeout=END_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        lower.stop()
    return reasoner


def _lower_summary(summary_file: Path, lower: LowerBrain, reasoner: Reasoner,
                   asked: list[Any]) -> dict[str, Any]:
    """The lower brain's summary. A Ctrl-C here decides how the run ended (the brain may
    have seen its peer go first); if it came before the brain began the run, there is no
    summary yet, and ``asked`` (robot, world, seed) is what is known."""
    stopped = reasoner.ended == "interrupted"
    if summary_file.is_file():
        summary = json.loads(summary_file.read_text())
    elif stopped:
        summary = dict(zip(("robot", "world", "seed"), asked, strict=True))
    else:
        raise SnarpyError(f"the lower brain wrote no summary: {lower.complaint()}")
    if stopped:
        summary["ended"] = "interrupted"
    return summary


def _reasoner_report(reasoner: Reasoner, kl_file: str | Path, wall: float) -> dict[str, Any]:
    asks = reasoner.served.get("ASK", 0)
    return {
        "reasoner_file": str(kl_file),
        "reasoner_ended": reasoner.ended,
        "requests": dict(reasoner.served),
        "reasoner_seconds": round(reasoner.seconds, 3),
        "reasoner_ms_per_request":
            round(1000 * reasoner.seconds / max(1, sum(reasoner.served.values())), 3),
        "asks": asks,
        "wall_seconds": round(wall, 3),
    }


def run_from_args(args) -> int:
    """``snarpy run --brain B --reasoner FILE`` (the options of ``snarpy run``)."""
    if args.agent is not None:
        raise SnarpyError("give either an AGENT (the KL in charge) or --brain with --reasoner"
                          f" (a brain in charge that asks), not both: {args.agent!r}")
    if not args.brain:
        raise SnarpyError("--reasoner FILE needs --brain BRAIN, the brain that asks it")
    out = args.out or str(Path("runs") / f"{Path(args.brain).stem}-{Path(args.world).stem}")
    summary = run_asking(args.brain, args.reasoner, world=args.world, robot=args.robot,
                         duration=args.duration, seed=args.seed,
                         realtime=args.realtime or args.gui, gui=args.gui,
                         out_dir=out, backend=args.backend, replay=not args.no_replay,
                         view=args.view, view_port=args.view_port,
                         say=lambda line: print(line, file=sys.stderr, flush=True))
    early = unbegun(summary, out)
    if args.json:
        print(json.dumps(summary, indent=2))
    elif early is not None:
        print(early, file=sys.stderr)
    else:
        print(f"{summary['brain']} drove the {summary['robot']} {summary['distance_m']:.1f} m "
              f"in '{summary['world']}' over {summary['sim_seconds']:.0f} robot s "
              f"({summary['wall_seconds']:.1f} s wall), {summary['collisions']} collisions; "
              f"ended: {summary['ended']}")
        print(f"  reasoner {summary['reasoner_file']}: {summary['asks']} asks, "
              f"{summary['reasoner_ms_per_request']} ms a request")
        page = "" if args.no_replay else ", replay.html"
        print(f"wrote {out}/summary.json, trajectory.csv, trajectory.png{page}")
    return 130 if summary.get("ended") == "interrupted" else 0
