"""``snarpy run``: the two-process agent, as in the paper's Figure 2.

The launcher starts process B, the lower brain (``python -m snarpy.sim PMLc``: PMLb's
Python side, PMLc and the SAL, with its own mqI helper), then the higher brain, which is
one of two kinds behind one small interface (``HigherBrain``):

- ``KLBrain``: the KL, the agent's PMLa acts and PMLb, in this process, with their own
  mqI helper (a ``.snepslog`` agent);
- ``ChildBrain``: any program, in any language, as a child process that finds its side of
  the bridge in its environment (``SNARPY_MQI``, ``SNARPY_AGENT``, ``SNARPY_Q1``,
  ``SNARPY_Q2``, ``SNARPY_PREFIX``, ``SNARPY_SEED``: see ``snarpy.launcher.higher``).

The paper's second architecture is one more kind: ``snarpy.asking.ReasonerBrain``, a KL
served to a lower brain in charge that asks it (``snarpy run --brain B --reasoner FILE``;
the lower brain's brain is then B, not PMLc: ``HigherBrain.lower_brain``).

A run is three steps: ``start`` (everything checked first, then the lower brain, then the
higher brain; the lower brain loads, gated, while the higher brain loads), ``perform``
(the higher brain does its work until it is done, the lower brain reaches
``--duration``, Ctrl-C or SIGTERM, or something fails) and ``finish`` (the
lower brain writes its outputs; the summary gets the higher brain's part). However a run
ends, both processes, both helpers and both queues are gone afterwards, the out dir holds
the outputs of this run only (the previous run's are removed when this one starts), and
summary.json says how it ended and what was done until then.

Simulated time (lockstep, the default) advances only while the higher brain sleeps in
PMLb (``basic_move_step``'s 0.25 s), so ``--duration`` counts PMLb's sleeps and a seeded
run repeats exactly. With ``--realtime`` it counts wall-clock seconds.

The package: ``runs`` (``Run``: a run's arguments, checked), ``lower`` (process B),
``higher`` (``HigherBrain``, ``KLBrain``, ``ChildBrain``), and here the three steps
(``start``, ``perform``, ``finish``), ``launch`` and ``run_agent``. Ctrl-C and SIGTERM
are ``snarpy.signals``'s; what each child does first, ``snarpy.children``'s.
"""

from __future__ import annotations

import json
import shlex
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from snarpy import placement, robotipc
from snarpy.children import EarlyLower
from snarpy.errors import SnarpyError
from snarpy.launcher import warm
from snarpy.launcher.higher import ChildBrain, HigherBrain, KLBrain, Progress
from snarpy.launcher.lower import END_TIMEOUT_S, START_TIMEOUT_S, LowerBrain, RemoteLower
from snarpy.launcher.runs import OUTPUTS, Remote, Run
from snarpy.signals import Interrupted, Signals, held

if TYPE_CHECKING:
    from snarpy.agents import Agent

__all__ = [
    "END_TIMEOUT_S", "KLS", "OUTPUTS", "START_TIMEOUT_S", "STOPPED", "ChildBrain",
    "HigherBrain", "Interrupted", "KLBrain", "LowerBrain", "Progress", "Remote",
    "RemoteLower", "Run", "Signals",
    "finish", "higher_brain", "launch", "perform", "run_agent", "start", "unbegun",
]

# How a run a user stopped ends (Ctrl-C, SIGTERM), and the words for it.
STOPPED = {"interrupted": "interrupted", "terminated": "stopped by SIGTERM"}


@dataclass
class Outcome:
    """How a run's performance ended: ``ended`` (None: as the lower brain's summary
    says) and, for a failed run, the one line that says why."""

    ended: str | None
    error: str | None = None


def launch(brain: HigherBrain, run: Run, progress: Progress | None = None,
           say: Callable[[str], None] | None = None,
           early: EarlyLower | None = None) -> dict[str, Any]:
    """Run ``brain`` with a lower brain as ``run`` says; return the summary (also in the
    out dir). A failed run still writes its summary, then raises ``SnarpyError``.
    ``say(line)`` is told the live page's address (``run.view``); ``early``: the lower
    brain's process, started already (``LowerBrain``), else one is started here."""
    from snarpy.view.watch import AgentWatch

    with Signals() as signals:
        lower = watch = None
        give_back = None
        try:
            watch = AgentWatch(run.replay, run.view, run.view_port, {"agent": run.name}, say,
                               **({"unseen": brain.unseen} if brain.unseen else {}))
            # the lower brain loads while the higher brain does; it waits, gated, until
            # released, so a bad agent costs nothing (it is called off, having done nothing).
            # Only PMLc waits at a gate: another lower brain starts once this brain loaded.
            gated = brain.lower_brain == "PMLc"
            if not gated:
                brain.prepare(run)
            with held():  # a Ctrl-C while B forks comes once `lower` is known, to stop it
                lower = _lower_brain(brain, run, gated, watch.feed_fd, early)
            if run.remote is None:  # each side on CPUs of its own (snarpy.placement)
                give_back = placement.place_sides(lower.proc.pid)
            if gated:
                brain.prepare(run)
            watch.observe(brain.observe)
            watch.started()  # the live page's address is said once nothing failed to load
            wall_start = time.monotonic()
            placed = give_back not in (None, placement.unplaced)
            outcome = (start(brain, run, signals, lower, placed)
                       or perform(brain, run, lower, signals, progress))
            signals.quiet = True  # a second Ctrl-C must not cut the outputs short
            summary = finish(brain, run, lower, outcome, wall_start)
            watch.write(run.out, summary)
        finally:
            signals.quiet = True
            brain.close()
            if give_back is not None:
                give_back()
            if lower is not None:
                lower.stop(timeout=5)
                lower.close()
            if watch is not None:
                watch.close()
            robotipc.unlink_queues(robotipc.queue_name(run.q1, run.prefix),
                                   robotipc.queue_name(run.q2, run.prefix))
    if outcome.error is not None:
        raise SnarpyError(outcome.error)
    return summary


def _lower_brain(brain: HigherBrain, run: Run, gated: bool, feed_fd: int | None,
                 early: EarlyLower | None) -> LowerBrain | RemoteLower:
    """The run's lower brain: reached where it listens (``--connect``), or process B:
    ``early`` if given (``snarpy run``'s), else one forked by this process's warm process
    (``snarpy.launcher.warm``) where it can be, else spawned."""
    if run.remote is not None:
        return RemoteLower(run.remote.endpoint, run.remote.wait)
    forked = None
    if early is None and feed_fd is None and not run.gui:
        early = forked = warm.early_lower(run.label())
    try:
        return LowerBrain(run.lower_args(brain.lower_duration(run)), gated=gated,
                          brain=brain.lower_brain, feed_fd=feed_fd, early=early)
    except BaseException:
        if forked is not None:
            forked.close()  # called off: it has opened and written nothing
        raise


def start(brain: HigherBrain, run: Run, signals: Signals,
          lower: LowerBrain | RemoteLower, placed: bool = False) -> Outcome | None:
    """Release the (gated) lower brain, told whether it is ``placed`` on CPUs of its own,
    then start the higher brain: None once both run, or how the run ended if a Ctrl-C or
    SIGTERM came first (the lower brain is stopped, and the run is finished like any
    other, so its summary says so)."""
    run.clear_outputs()
    try:
        signals.check()
        lower.release(placed)
        brain.start(run, lower, signals.check)
        signals.check()
    except KeyboardInterrupt as stop:
        return _stopped(stop, lower)
    return None


def perform(brain: HigherBrain, run: Run, lower: LowerBrain | RemoteLower, signals: Signals,
            progress: Progress | None) -> Outcome:
    """Let the higher brain do its work; how it ended, and why if it failed."""
    try:
        return Outcome(brain.perform(run, lower, signals.check, progress))
    except KeyboardInterrupt as stop:
        return _stopped(stop, lower)
    except robotipc.PeerGone as error:
        if run.remote is not None:  # it ended or died there: all we can know is the why
            return Outcome("failed", f"the lower brain at {run.remote.endpoint} went away "
                                     f"mid-run: {error}")
        # The lower brain ends cleanly (status 0) when it sees our side go: then it was
        # this side of the bridge (the launcher's own helper) that failed, not B.
        if lower.ended_by_itself(timeout=END_TIMEOUT_S):  # it writes its outputs first
            if run.lower_ended() != "peer gone":  # it ended the run itself (its backstop)
                return Outcome(None)
            return Outcome("failed", f"the higher brain's side of the bridge failed: {error}")
        lower.stop(timeout=5)
        return Outcome("failed", f"the lower brain died: {lower.complaint()}")
    except robotipc.RobotIPCError as error:
        lower.stop(signal.SIGINT)
        return Outcome("failed", f"the bridge to the lower brain failed: {error}")
    except SnarpyError as error:
        lower.stop(signal.SIGINT)
        return Outcome("failed", str(error))


def _stopped(stop: KeyboardInterrupt, lower: LowerBrain | RemoteLower) -> Outcome:
    """A Ctrl-C or SIGTERM (``Interrupted``, or a plain KeyboardInterrupt from somewhere
    else) ended the run: the lower brain is asked to stop and write its outputs."""
    lower.stop(signal.SIGINT)
    return Outcome(stop.ended if isinstance(stop, Interrupted) else "interrupted")


def finish(brain: HigherBrain, run: Run, lower: LowerBrain | RemoteLower, outcome: Outcome,
           wall_start: float) -> dict[str, Any]:
    """Let the lower brain write its outputs; add the higher brain's part to the summary."""
    if not lower.ended_by_itself(END_TIMEOUT_S):
        lower.stop()
    summary_file = run.out / "summary.json"
    if run.remote is not None:  # its figures are in its own outputs, where it runs
        summary = {"lower": run.remote.endpoint, "seed": run.seed}
    elif summary_file.is_file():
        summary = json.loads(summary_file.read_text(encoding="utf-8"))
    elif outcome.error is None and outcome.ended not in STOPPED:
        raise SnarpyError(f"the lower brain wrote no summary: {lower.complaint()}")
    else:  # it failed, or a Ctrl-C or SIGTERM came before the lower brain began the run
        summary = {"robot": run.robot, "world": run.world, "seed": run.seed}
    summary.update({
        "agent": run.name,
        "ended": outcome.ended or summary.get("ended"),
        "wall_seconds": round(time.monotonic() - wall_start, 3),
        "backend": run.backend,
        **brain.report(),
    })
    if outcome.error is not None:
        summary["error"] = outcome.error
    summary_file.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return summary


def unbegun(summary: dict[str, Any], out: str | Path) -> str | None:
    """The one line for a run stopped before its lower brain began it (its summary has no
    robot seconds, and there is no trajectory); None for a run that began."""
    if "sim_seconds" in summary:
        return None
    how = STOPPED.get(summary["ended"], summary["ended"])
    return f"snarpy: {how} before the run began; wrote {out}/summary.json"


KLS = ("snarpy", "sneps")  # who performs a .snepslog agent: snarpy's KL, or SNePS 2.8


def higher_brain(agent: str | Path | None, act: str | None = None,
                 higher: str | None = None, remember: int | None = None,
                 summarise: bool = False, kl: str = "snarpy") -> HigherBrain:
    """The higher brain a user named, checked (one ``SnarpyError`` line if it cannot run).

    ``higher``, a command line (``'sbcl --script brain.lisp'``): a ``ChildBrain``.
    ``agent`` a ``.lisp`` or ``.pl`` file: a ``ChildBrain`` running it with SBCL or
    SWI-Prolog (``snarpy.foreign``). Else ``agent`` is a bundled agent or a ``.snepslog``
    file performing ``act``: with ``kl="snarpy"`` a ``KLBrain`` that keeps the last
    ``remember`` moments in episodic memory (None: none), ``summarise`` folding what it
    forgets into a summary; with ``kl="sneps"`` a ``ChildBrain`` running it in real SNePS
    2.8 (``snarpy.sneps``; builds SNePS's core the first time)."""
    from snarpy import foreign, sneps
    from snarpy.agents import find_agent

    if kl not in KLS:
        raise SnarpyError(f"--kl must be one of {', '.join(KLS)}, not {kl!r}")
    foreign_file = agent is not None and foreign.is_foreign(agent)
    _only_for_the_kl(act, remember, kl, "--higher" if higher is not None
                     else str(agent) if foreign_file else None)
    if higher is not None:
        command = shlex.split(higher)
        return ChildBrain(command, name=Path(str(agent)).stem if agent else None)
    if foreign_file:
        return ChildBrain(foreign.higher_command(agent), name=Path(agent).stem)
    found = find_agent(agent, act)
    if kl == "sneps":
        return ChildBrain(sneps.higher_command(found.kl_file, found.act), name=found.name)
    return KLBrain(found, remember, summarise)


def _only_for_the_kl(act: str | None, remember: int | None, kl: str,
                     own: str | None) -> None:
    """Refuse, in one line, what only a ``.snepslog`` agent has (``--act``, ``--kl
    sneps``, snarpy's episodic memory) for a brain of its own (``own``: how it was named)."""
    if own is not None and act is not None:
        raise SnarpyError(f"--act names the act of a .snepslog agent; {own} decides for itself")
    if own is not None and kl == "sneps":
        raise SnarpyError(f"--kl sneps runs a .snepslog agent in SNePS 2.8; {own} has a "
                          "brain of its own")
    if remember is not None and (own is not None or kl == "sneps"):
        keeper = "a --higher program" if own == "--higher" else own or "SNePS 2.8 (--kl sneps)"
        raise SnarpyError(f"--remember is the KL's episodic memory; {keeper} keeps its own")


def run_agent(
    agent: str | Agent,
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
    progress: Progress | None = None,
    higher: HigherBrain | None = None,
    remember: int | None = None,
    summarise: bool = False,
    replay: bool = True,
    view: bool = False,
    view_port: int = 0,
    say: Callable[[str], None] | None = None,
    remote: Remote | None = None,
    early: EarlyLower | None = None,
) -> dict[str, Any]:
    """Run an agent on a robot in a world; return the summary (also in ``out_dir``).

    ``agent``: a bundled agent's name, a ``.snepslog`` file or an ``Agent``, performed by
    the KL in this process; or, given ``higher`` (a ``HigherBrain``, e.g. a
    ``ChildBrain`` for a program in another language), that higher brain, and ``agent``
    only names the run. ``duration`` is in robot seconds (simulated, unless
    ``realtime``). ``progress(time, duration, acts)`` is called about twice a wall-clock
    second. ``remember``: the KL keeps the last that many moments of what it saw and did
    (``snarpy.pml.memory``) and the run writes ``beliefs.snepslog``; ``summarise``: it
    folds what it forgets into a summary. ``replay``: write ``replay.html`` (with the
    higher brain's timeline, when it is the KL); ``view``: serve the live page on
    127.0.0.1:``view_port`` (0: a free port) during the run, its address told to ``say``.
    ``remote`` (a ``Remote``): the lower brain is not started here but reached where it
    listens (``snarpy lower --listen``); ``world``, ``robot`` and ``realtime`` are then its
    own, and this side's summary holds the higher brain's part only. ``early``: the lower
    brain's process, started before this was called (``snarpy.children.EarlyLower``: its
    loading then overlaps this process's), which the run takes over.
    """
    from snarpy.agents import find_agent

    if higher is None:
        higher = KLBrain(agent if not isinstance(agent, str | Path) else find_agent(agent),
                         remember, summarise)
    checked = Run.checked(higher.name, world, robot, duration, seed, realtime, gui, out_dir,
                          backend, queues, prefix, replay, view, view_port,
                          remote)
    return launch(higher, checked, progress, say, early)
