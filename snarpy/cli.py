"""The ``snarpy`` command: one subcommand per thing a user does.

Errors are one clear line on stderr and exit status 2 (``SnarpyError``); ``--debug``
shows the traceback instead. Each subcommand is an ``add_*`` function that adds its
parser and sets ``func``; the work itself lives in the module the command is about.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from snarpy.errors import SnarpyError
from snarpy.options import add_run_options

if TYPE_CHECKING:
    from snarpy.children import EarlyLower
    from snarpy.launcher import Remote

Adder = Callable[[argparse._SubParsersAction], None]


def add_clean(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("clean", help="remove POSIX queues left behind by crashed runs")
    p.add_argument("--prefix", default=None,
                   help="queue name prefix (default $SNARPY_PREFIX, else snarpy)")
    p.add_argument("--force", action="store_true", help="also remove queues a process holds open")

    def run(args: argparse.Namespace) -> int:
        from snarpy import robotipc

        args.prefix = args.prefix or robotipc.DEFAULT_PREFIX
        removed = robotipc.clean(args.prefix, force=args.force)
        if removed:
            for name in removed:
                print(f"removed {name}")
        else:
            print(f"no /{args.prefix}.* queues to remove")
        return 0

    p.set_defaults(func=run)


def add_run(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run an agent: the KL here, the robot in a second process")
    p.add_argument("agent", nargs="?",
                   help="a bundled agent (avoid, chacha), a .snepslog file, or a higher brain "
                        "in another language: FILE.lisp (SBCL) or FILE.pl (SWI-Prolog)")
    p.add_argument("--act", default=None,
                   help="the act to perform (default: the one named like the file)")
    p.add_argument("--higher", default=None, metavar="'CMD ARGS...'",
                   help="run this program as the higher brain, in any language (its "
                        "environment says where its side of the bridge is: SNARPY_MQI, "
                        "SNARPY_AGENT, SNARPY_Q1, SNARPY_Q2, SNARPY_PREFIX, SNARPY_SEED)")
    p.add_argument("--kl", default="snarpy", choices=["snarpy", "sneps"],
                   help="who performs a .snepslog agent: snarpy's KL (default), or real "
                        "SNePS 2.8 under SBCL (sneps: needs SNEPS_HOME; README, "
                        "'Heterogeneous brains')")
    add_run_options(p, "runs/AGENT-WORLD", "every random choice")
    p.add_argument("--backend", default="mqi", choices=["mqi", "direct", "auto"],
                   help="how robotipc reaches the queues (mqi: the C helper)")
    p.add_argument("--remember", type=_moments, nargs="?", const=1000, default=None,
                   metavar="N", help="episodic memory: keep the last N moments (1000) of "
                                     "what the agent saw and did; writes beliefs.snepslog")
    p.add_argument("--summarise", action="store_true",
                   help="with --remember: fold what leaves the window into times(ACT, N) and "
                        "nearest(GROUP, D, T)")
    p.add_argument("--brain", default=None,
                   help="the paper's second architecture: this brain is in charge and "
                        "asks --reasoner (e.g. AskingAvoid)")
    p.add_argument("--reasoner", default=None, metavar="FILE",
                   help="a .snepslog file the --brain asks (served as agent 0)")
    p.add_argument("--connect", default=None, metavar="ENDPOINT",
                   help="drive the lower brain that `snarpy lower --listen ENDPOINT` runs "
                        "(tcp://HOST:PORT or ipc://PATH) instead of starting one here")
    p.add_argument("--key", default=None, metavar="FILE",
                   help="with --connect: the CURVE key file the lower brain listens with")
    p.add_argument("--wait", type=float, default=60.0, metavar="SECONDS",
                   help="with --connect: wall seconds to wait for the lower brain (60)")
    p.set_defaults(func=_run)


def _moments(text: str) -> int:
    """``--remember N``: a positive whole number of moments."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a positive number of moments, not {text!r}")
    return n


# Exit statuses of runs stopped by a signal, as a shell reports them (128 + signal).
_STOPPED = {"interrupted": 130, "terminated": 143}


def _run(args: argparse.Namespace) -> int:
    """``snarpy run``: the launcher does the run; this shows its progress and its end.

    The lower brain's process starts first, before the launcher and the agent load: its
    own loading (pybullet, numpy, the SAL) is the longer, and runs meanwhile on the other
    core. ``python -m snarpy`` and the ``snarpy`` command spawn it in their first
    milliseconds (``snarpy.early``), and ``EarlyLower`` here takes that one. It is called
    off if the run never gets that far (a bad option, agent or world); a Ctrl-C or SIGTERM
    from its start on ends the run as one once the run is on does (``main``: one line,
    130 or 143).
    """
    from snarpy.children import EarlyLower
    from snarpy.options import check_duration, check_out_dir, check_port, check_seed
    from snarpy.signals import Signals

    # what needs nothing loaded is checked first (Run.checked checks it again, with the
    # rest); what needs the agent or the world loaded is checked while B loads; a run that
    # fails either calls B off, which has then opened and written nothing
    check_duration(args.duration)
    check_seed(args.seed)
    check_port(args.view_port, "--view-port")
    if args.out is not None:
        check_out_dir(args.out)
    with Signals():
        early = (EarlyLower(["snarpy", *args.command_line]) if args.connect is None
                 and not args.view else None)
        try:
            return _run_with(args, early)
        finally:
            if early is not None:
                early.close()


def _run_with(args: argparse.Namespace, early: EarlyLower | None) -> int:
    from snarpy import launcher

    remote = _remote(args)
    if args.reasoner or args.brain:  # the second architecture: a brain in charge asks
        from snarpy.asking import reasoner_brain

        if args.kl != "snarpy":
            raise SnarpyError("--kl sneps runs an agent in SNePS 2.8; --brain and --reasoner "
                              "ask snarpy's own KL")
        brain = reasoner_brain(args)
    elif args.agent is None and args.higher is None:
        raise SnarpyError("snarpy run needs an AGENT (avoid, chacha, a .snepslog, .lisp or "
                          ".pl file), --higher 'CMD ARGS...', or --brain BRAIN --reasoner FILE")
    else:
        remember = args.remember or (1000 if args.summarise else None)
        brain = launcher.higher_brain(args.agent, act=args.act, higher=args.higher,
                                      remember=remember, summarise=args.summarise, kl=args.kl)
    out = args.out or str(Path("runs") / f"{brain.name}-{Path(args.world).stem}")
    show = None
    if sys.stderr.isatty() and not args.json:
        def show(now: float, total: float, acts: int) -> None:
            print(f"\r  {brain.name}: {now:7.1f} / {total:.0f} robot s, {acts} acts",
                  end="", file=sys.stderr, flush=True)
    summary = launcher.run_agent(
        brain.name, world=args.world, robot=args.robot, duration=args.duration,
        seed=args.seed, realtime=args.realtime or args.gui, gui=args.gui, out_dir=out,
        backend=args.backend, progress=show, higher=brain, remote=remote, replay=not args.no_replay,
        view=args.view, view_port=args.view_port,
        say=lambda line: print(line, file=sys.stderr, flush=True), early=early,
    )
    if show is not None:
        print(file=sys.stderr)
    unbegun = None if remote is not None else launcher.unbegun(summary, out)
    if args.json:
        print(json.dumps(summary, indent=2))
    elif remote is not None:
        _print_remote_run(summary, out)
    elif unbegun is None:
        _print_run(summary, out)
    if unbegun is not None:
        print(unbegun, file=sys.stderr)
    elif summary["ended"] == "terminated":
        print("snarpy: stopped by SIGTERM; the run's outputs are written", file=sys.stderr)
    return _STOPPED.get(summary["ended"], 0)


def _remote(args: argparse.Namespace) -> Remote | None:
    """``--connect``'s lower brain elsewhere, checked; the robot and world are its own."""
    from snarpy import launcher

    if args.connect is None:
        if args.key is not None:
            raise SnarpyError("--key goes with --connect (and with snarpy lower)")
        return None
    if args.brain or args.reasoner:
        raise SnarpyError("--connect drives a lower brain from the KL or a --higher program; "
                          "--brain and --reasoner run their brain here")
    mine = [f"--{name}" for name, given in (("world", args.world != "walls"),
            ("robot", args.robot != "pioneer"), ("realtime", args.realtime),
            ("gui", args.gui)) if given]
    if mine:
        raise SnarpyError(f"{' and '.join(mine)}: with --connect the world, the robot and "
                          "the clock are the lower brain's: give them to snarpy lower")
    return launcher.Remote.checked(args.connect, args.key, args.wait)


def _print_remote_run(summary: dict, out: str) -> None:
    acts = f" for {summary['acts_performed']} acts" if "acts_performed" in summary else ""
    print(f"{summary['agent']} drove the lower brain at {summary['lower']}{acts} "
          f"({summary['wall_seconds']:.1f} s wall); ended: {summary['ended']}")
    if "primitive_acts" in summary:  # the KL's; a foreign brain's are its own business
        done = ", ".join(f"{n} {name}" for name, n in summary["primitive_acts"].items())
        print(f"  primitive acts: {done or 'none'}")
    print(f"wrote {out}/summary.json; the lower brain writes its summary.json, "
          "trajectory.csv and trajectory.png where it runs (snarpy lower's --out)")


def _print_run(summary: dict, out: str) -> None:
    print(f"{summary['agent']} drove the {summary['robot']} {summary['distance_m']:.1f} m in "
          f"'{summary['world']}' over {summary['sim_seconds']:.0f} robot s "
          f"({summary['wall_seconds']:.1f} s wall), {summary['collisions']} collisions; "
          f"ended: {summary['ended']}")
    if "primitive_acts" in summary:
        acts = ", ".join(f"{n} {name}" for name, n in summary["primitive_acts"].items())
        print(f"  primitive acts: {acts or 'none'}")
    elif "reasoner_file" in summary:  # the brain in charge asked a reasoner
        print(f"  reasoner {summary['reasoner_file']}: {summary.get('asks', 0)} asks, "
              f"{summary.get('reasoner_ms_per_request', 0)} ms a request")
    else:  # a higher brain in another process: what it asked of the robot
        asked = ", ".join(f"{n} {word}" for word, n in summary.get("directives", {}).items())
        print(f"  directives: {asked or 'none'}")
    wrote = ", beliefs.snepslog" if "memory" in summary else ""
    wrote += ", replay.html" if (Path(out) / "replay.html").is_file() else ""  # not --no-replay
    print(f"wrote {out}/summary.json, trajectory.csv, trajectory.png{wrote}")


def add_agents(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("agents", help="list the bundled agents")

    def run(args: argparse.Namespace) -> int:
        from snarpy.agents import bundled_agents

        for agent in bundled_agents():
            print(f"{agent.name:10} {agent.description}")
        return 0

    p.set_defaults(func=run)


def add_brain(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("brain", help="run a lower-brain brain alone (Avoid, PMLc, or a file)")

    def run(args: argparse.Namespace) -> int:
        from snarpy.sim import command

        return command.run_from_args(args)

    if _builds(sub, "brain"):
        from snarpy.sim.command import add_arguments

        add_arguments(p)
    p.set_defaults(func=run)


def add_lower(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("lower", help="run the lower brain alone, waiting for a higher brain "
                                     "(snarpy run AGENT --connect) over ZeroMQ")

    def run(args: argparse.Namespace) -> int:
        from snarpy.sim import command

        return command.lower_from_args(args)

    if _builds(sub, "lower"):
        from snarpy.sim.command import add_lower_arguments

        add_lower_arguments(p)
    p.set_defaults(func=run)


def add_key(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("key", help="make a CURVE key file for snarpy lower / run --key")
    p.add_argument("file", help="the key file to make (mode 0600; an existing file stays)")

    def run(args: argparse.Namespace) -> int:
        from snarpy import robotipc

        if Path(args.file).exists():
            raise SnarpyError(f"{args.file} exists already: keys are never overwritten")
        robotipc.make_key(args.file)
        print(f"wrote {args.file}: copy it to the other machine as you would a password, "
              "and give both sides --key")
        return 0

    p.set_defaults(func=run)


def add_worlds(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("worlds", help="list the bundled worlds")

    def run(args: argparse.Namespace) -> int:
        from snarpy.sim.world import list_worlds

        worlds = list_worlds()
        width = max(len(name) for name, _ in worlds)
        for name, description in worlds:
            print(f"{name:<{width}}  {description}")
        return 0

    p.set_defaults(func=run)


def add_ask(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ask", help="load a SNePSLOG file and answer one query")
    p.add_argument("file", help="a SNePSLOG (.snepslog) file")
    p.add_argument("query", help='a wff ending in ? (infer) or ?? (look up only)')
    p.add_argument("--json", action="store_true", help="print a JSON array of answers")

    def run(args: argparse.Namespace) -> int:
        from snarpy.kl import repl
        from snarpy.pml import pmla  # acting, and the file's PMLa module

        return repl.ask(args.file, args.query, args.json, kl=pmla.agent_kl())

    p.set_defaults(func=run)


def add_kl(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("kl", help="the knowledge layer alone: a SNePSLOG REPL")
    p.add_argument("file", nargs="?", help="a SNePSLOG file to load first")
    p.add_argument("--batch", action="store_true",
                   help="run FILE, print its answers and exit")
    p.add_argument("--strict", action="store_true",
                   help="refuse what SNePS 2.8 refuses (to check a file runs there too)")

    def run(args: argparse.Namespace) -> int:
        from snarpy.kl import repl
        from snarpy.pml import pmla  # the KL with acting, and FILE's PMLa module

        return repl.main_kl(args.file, args.batch, kl=pmla.agent_kl(), strict=args.strict)

    p.set_defaults(func=run)


def add_reasoner(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reasoner", help="serve a KL file to a lower brain that asks (agent 0)")

    def run(args: argparse.Namespace) -> int:
        from snarpy import reasoner

        return reasoner.serve_from_args(args)

    if _builds(sub, "reasoner"):
        from snarpy.reasoner import add_arguments

        add_arguments(p)
    p.set_defaults(func=run)


def add_sneps_build(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sneps-build",
                       help="load SNePS 2.8 ($SNEPS_HOME) under SBCL once and cache the core")
    p.add_argument("--force", action="store_true", help="rebuild even if the core is cached")

    def run(args: argparse.Namespace) -> int:
        from snarpy import sneps

        core = sneps.build(force=args.force)
        print(f"SNePS 2.8 core: {core}")
        return 0

    p.set_defaults(func=run)


def add_sweep(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run an agent over many worlds, robots and seeds on Dask")

    def run(args: argparse.Namespace) -> int:
        from snarpy.sweep import command

        return command.run_from_args(args)

    if _builds(sub, "sweep"):
        from snarpy.sweep.command import add_arguments

        add_arguments(p)
    p.set_defaults(func=run)


ADDERS: list[Adder] = [
    add_run, add_agents, add_brain, add_lower, add_key, add_worlds, add_ask, add_kl,
    add_reasoner, add_clean, add_sneps_build, add_sweep,
]


def _builds(sub: argparse._SubParsersAction, command: str) -> bool:
    """Whether to give ``command``'s subparser its options: only the command being run
    needs them, and some cost imports (the simulator, the KL) that would delay a run's
    start (the lower brain is started once the command line is parsed)."""
    return getattr(sub, "chosen", None) in (None, command)


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The whole command line; given ``argv``, only its command's options are built."""
    parser = argparse.ArgumentParser(
        prog="snarpy",
        description="snarpy: a SNePS-style knowledge layer driving a simulated robot",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    if argv is not None:
        sub.chosen = next((a for a in argv if not a.startswith("-")), None)
    for add in ADDERS:
        add(sub)
    return parser


def entry() -> None:
    """The ``snarpy`` command: ``main``, then out without the interpreter's teardown; a
    lower brain spawned ahead that no run took is called off (``snarpy.early``)."""
    from snarpy import early
    from snarpy.children import exit_now

    try:
        status = main()
    finally:
        early.call_off()
    exit_now(status)


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    args.command_line = argv
    try:
        return int(args.func(args) or 0)
    except SnarpyError as error:
        if args.debug:
            raise
        print(f"snarpy: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as stop:  # Ctrl-C, or the launcher's SIGTERM, before a run began
        from snarpy.signals import stopped

        line, status = stopped(stop)
        print(line, file=sys.stderr)
        return status


if __name__ == "__main__":
    sys.exit(main())
