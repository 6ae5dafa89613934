"""The command line of a brain run: ``snarpy brain BRAIN ...`` and ``python -m snarpy.sim
BRAIN ...`` (how a launcher starts the lower-brain process); the same options for both.

The options every run of a robot shares come from the CLI's side (``snarpy.options``);
``--set KEY=VALUE`` (repeatable) reaches the brain as ``self.options``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

from snarpy.children import ARGS_ON_STDIN, read_args
from snarpy.errors import SnarpyError
from snarpy.options import (
    MAX_DURATION_S,
    add_run_options,
    check_duration,
    check_endpoint,
    check_key,
    check_wait,
    local_only,
)
from snarpy.sim.runner import run_brain, stop_on_signals
from snarpy.view.watch import watching


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The positional BRAIN, the shared run options and ``--set``."""
    parser.add_argument("brain", help="a bundled brain (Avoid, PMLc) or the path of a .py file")
    add_run_options(parser, "runs/BRAIN-WORLD", "sensor noise")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="an option for the brain (PMLc: q1, q2, backend, prefix)")
    # a launcher's own: the pipe its live view reads this run's frames from
    parser.add_argument("--feed-fd", type=int, default=None, help=argparse.SUPPRESS)


def run_from_args(args: argparse.Namespace) -> int:
    """Run the parsed command line's brain, say what it did; the exit status (130:
    interrupted)."""
    options = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SnarpyError(f"--set {item!r}: expected KEY=VALUE")
        options[key] = value
    out = args.out or str(Path("runs") / f"{Path(args.brain).stem}-{Path(args.world).stem}")
    summary = _run(args, args.brain, args.duration, options, out)
    return 130 if summary["ended"] == "interrupted" else 0


def _run(args: argparse.Namespace, brain: str, duration: float, options: dict[str, str],
         out: str) -> dict:
    """Run ``brain`` as the command line says, print what it did; its summary."""
    progress = _progress_printer() if sys.stderr.isatty() and not args.json else None
    with watching(not args.no_replay, args.view, args.view_port, getattr(args, "feed_fd", None),
                  {"brain": Path(brain).stem}, say=_say) as watch:
        summary = run_brain(
            brain, world=args.world, robot=args.robot, duration=duration,
            seed=args.seed, realtime=args.realtime, out_dir=out, gui=args.gui,
            options=options, progress=progress, watchers=watch.watchers,
        )
        replay = watch.write(out, summary)
    if progress is not None:
        print(file=sys.stderr)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        # a run stopped before its first tick has sensed nothing
        nearest = summary["min_range_m"]
        nearest = "nothing sensed" if nearest is None else f"nearest obstacle {nearest:.2f} m"
        print(
            f"{summary['brain']} drove the {summary['robot']} {summary['distance_m']:.1f} m "
            f"in '{summary['world']}' over {summary['sim_seconds']:.0f} simulated s "
            f"({summary['wall_seconds']:.1f} s wall, {summary['x_real_time']}x real time), "
            f"{summary['collisions']} collisions, {nearest}; "
            f"ended: {summary['ended']}"
        )
        page = ", replay.html" if replay else ""
        print(f"wrote {out}/summary.json, trajectory.csv, trajectory.png{page}")
    return summary


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def add_lower_arguments(parser: argparse.ArgumentParser) -> None:
    """``snarpy lower``: the lower brain alone, listening for a higher brain over ZeroMQ."""
    parser.add_argument("--listen", default=LISTEN, metavar="ENDPOINT",
                        help=f"where to wait for the higher brain: tcp://HOST:PORT or "
                             f"ipc://PATH (default {LISTEN}: loopback only; another machine "
                             "reaches tcp://0.0.0.0:PORT, and then give --key)")
    parser.add_argument("--key", default=None, metavar="FILE",
                        help="a CURVE key file (snarpy key FILE) the higher brain has too")
    parser.add_argument("--wait", type=float, default=600.0, metavar="SECONDS",
                        help="wall seconds to wait for the higher brain (600)")
    add_run_options(parser, "runs/lower-WORLD", "sensor noise")
    parser.set_defaults(duration=None)  # the higher brain ends the run (END)
    parser._option_string_actions["--duration"].help = (
        "robot seconds at most (default: until the higher brain ends the run)")


LISTEN = "tcp://127.0.0.1:5555"


def lower_from_args(args: argparse.Namespace) -> int:
    """``snarpy lower``: PMLc and the robot here, the higher brain wherever it connects
    from. The exit status: 0, 130 (interrupted), 2 (the higher brain went mid-run)."""
    stop_on_signals()  # SIGTERM ends the run as Ctrl-C does: the outputs are written
    endpoint = check_endpoint(args.listen, "--listen")
    options = {"endpoint": endpoint, "wait": str(check_wait(args.wait))}
    if args.key is not None:
        options["key"] = check_key(args.key)
    elif not local_only(endpoint):
        print(f"snarpy lower: listening on {endpoint} without --key: anyone who can reach it "
              "can drive the robot", file=sys.stderr)
    duration = MAX_DURATION_S if args.duration is None else check_duration(args.duration)
    out = args.out or str(Path("runs") / f"lower-{Path(args.world).stem}")
    summary = _run(args, "PMLc", duration, options, out)
    if summary["ended"] == "peer gone":
        print(f"snarpy: error: the higher brain went away mid-run "
              f"({summary.get('peer_gone', 'gone')}); the outputs are written",
              file=sys.stderr)
        return 2
    return 130 if summary["ended"] == "interrupted" else 0


def preload() -> None:
    """What any lower brain's run will import, whatever its arguments: loaded before they
    come, while the launcher loads its own part (and, in a sweep, once for all its runs:
    ``snarpy.sweep.warm``). (What only the outputs need loads when
    they are written: loading Pillow here, inline or in a thread, measured no faster.)"""
    import numpy  # noqa: F401

    import snarpy.sim.bullet  # noqa: F401 - pybullet, without its banner
    import snarpy.sim.clock  # noqa: F401
    import snarpy.sim.outputs  # noqa: F401
    import snarpy.sim.robots  # noqa: F401
    import snarpy.sim.world  # noqa: F401
    import snarpy.view.record  # noqa: F401
    from snarpy.sim.loader import load_brain

    load_brain("PMLc")  # and what the brains' brain imports (the directives, robotipc)


def _progress_printer() -> Callable[[float, float], None]:
    def show(sim: float, total: float) -> None:
        print(f"\r  simulated {sim:7.1f} / {total:.0f} s", end="", file=sys.stderr, flush=True)

    return show



def main(argv: list[str] | None = None) -> int:
    """``python -m snarpy.sim BRAIN [options]``: the same as ``snarpy brain``.

    ``python -m snarpy.sim --args-on-stdin`` (``snarpy.children.EarlyLower``) loads what
    every lower brain needs first, then reads its arguments from its stdin as one JSON
    line; at the end of its stdin instead, it exits having done nothing. (Words after the
    flag only label the process, for ps.)"""
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == [ARGS_ON_STDIN]:
        from snarpy.sim.bullet import open_ahead

        preload()
        open_ahead()  # a physics client, while the arguments are still to come
        try:
            argv = read_args(sys.stdin)
        except ValueError as error:
            print(f"snarpy: error: {error}", file=sys.stderr)
            return 2
        if argv is None:
            return 0  # called off: the run never got this far
    parser = argparse.ArgumentParser(prog="python -m snarpy.sim",
                                     description="run a brain alone (the lower brain)")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    add_arguments(parser)
    args = parser.parse_args(argv)
    # a launcher stops this process with SIGTERM: end the run as cleanly as on Ctrl-C
    stop_on_signals()
    try:
        return run_from_args(args)
    except SnarpyError as error:
        if args.debug:
            raise
        print(f"snarpy: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # a stop before the run began (once it has, the run ends it)
        print("snarpy: interrupted", file=sys.stderr)
        return 130
