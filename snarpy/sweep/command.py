"""``snarpy sweep AGENT --worlds ... --robots ... --seeds A:B``: the command line of a sweep."""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
from pathlib import Path

from snarpy.errors import SnarpyError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("agent", nargs="?", default=None,
                        help="what `snarpy run` accepts: a bundled agent or a .snepslog file")
    parser.add_argument("--brain", default=None, metavar="BRAIN",
                        help="sweep a one-process brain (`snarpy brain BRAIN`) instead")
    parser.add_argument("--worlds", default="walls", help="comma-separated worlds (walls)")
    parser.add_argument("--robots", default="pioneer",
                        help="comma-separated robots: pioneer, aibo (pioneer)")
    parser.add_argument("--seeds", default="0:8",
                        help="A:B for seeds A to B-1, or a comma-separated list (0:8)")
    parser.add_argument("--duration", type=float, default=60.0,
                        help="robot seconds each run lasts, lockstep (60)")
    parser.add_argument("--workers", type=int, default=None,
                        help="local Dask workers (default: one per core)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on the Dask cluster there (tcp://host:8786) instead")
    parser.add_argument("--out", default=None, help="the sweep's directory (sweeps/AGENT)")
    parser.add_argument("--json", action="store_true",
                        help="print the per world x robot figures as JSON")


def run_from_args(args: argparse.Namespace) -> int:
    """Run the sweep the arguments describe; 0 when every run ended well, 1 when some
    failed (their rows say why)."""
    from snarpy import sweep
    from snarpy.sweep import warm

    if (args.agent is None) == (args.brain is None):
        raise SnarpyError("snarpy sweep needs an AGENT or --brain BRAIN (one of the two)")
    if args.workers is not None and args.workers < 1:
        raise SnarpyError(f"--workers must be at least 1, not {args.workers}")
    agent = args.brain or args.agent
    out = Path(args.out or Path("sweeps") / Path(agent).stem)
    runs = sweep.plan(agent, sweep.parse_names(args.worlds, "--worlds"),
                      sweep.parse_names(args.robots, "--robots"), sweep.parse_seeds(args.seeds),
                      args.duration, out, brain=args.brain is not None)  # every name checked
    local = args.scheduler is None
    if local and any(r.finished() is None for r in runs):
        warm.warm()  # the runs' warm process loads (on another core) while this loads Dask
    try:
        return _sweep(args, runs, out)
    finally:
        if local:
            warm.close()


def _sweep(args: argparse.Namespace, runs: list, out: Path) -> int:
    from snarpy import sweep
    from snarpy.sweep import cluster

    cluster.distributed()  # fail now, in one line, if Dask is missing
    name = Path(args.brain or args.agent).stem
    title = sweep.describe(name, len(runs), args.duration)
    count = args.workers or os.cpu_count() or 1
    where = (f"the cluster at {args.scheduler}" if args.scheduler
             else f"{count} local worker{'s' if count > 1 else ''}")
    talk = sys.stderr if args.json else sys.stdout
    print(f"{title}, on {where}", file=talk)
    # Ctrl-C stops the sweep (see snarpy.sweep.cluster.execute) even when it was started
    # with SIGINT ignored, as background jobs are: as `snarpy run` takes it too.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    show = None
    if sys.stderr.isatty():
        def show(progress: sweep.Progress) -> None:
            print(f"\r  {progress.bar()}", end="", file=sys.stderr, flush=True)
    try:
        outcome = sweep.execute(runs, out, title, workers=args.workers,
                                scheduler=args.scheduler, progress=show)
    finally:
        if show is not None:
            print(file=sys.stderr)
    failed = sum(g["failed"] for g in outcome.groups)
    if args.json:
        print(json.dumps({"title": title, "out": str(out), "runs": len(outcome.rows),
                          "ran": outcome.ran, "failed": failed, "groups": outcome.groups},
                         indent=2))
    else:
        before = len(outcome.rows) - outcome.ran
        print(f"ran {outcome.ran}, {before} done already, {failed} failed" if outcome.ran
              else f"all {sweep.runs_of(len(runs))} done already: nothing to run")
        print((out / "summary.md").read_text(encoding="utf-8").split("\n\n", 2)[2], end="")
        print(f"wrote {out}/results.csv, summary.md, sweep.png" if outcome.ran
              else f"{out}/results.csv, summary.md, sweep.png are up to date")
    return 1 if failed else 0
