"""``snarpy run --brain BRAIN --reasoner FILE``: the paper's second architecture.

A Python brain is in charge: process B runs it in the simulator (``python -m snarpy.sim
BRAIN``), and it asks a reasoner when it needs to (``snarpy.pml.reasoner_protocol.Client``).
The reasoner, FILE's KL with FILE's PMLa module, is this run's higher side: a
``ReasonerBrain``, served in this process as agent 0 of the bridge
(``snarpy.reasoner.Reasoner``). The launcher runs it as it runs any higher brain
(``snarpy.launcher``: the same ``Run``, its checks and its rules), so both processes, both
helpers and both queues are gone afterwards however the run ends.

Time: the brain's ``step()`` waits for each answer, and the simulator steps only between
brain steps, so in lockstep (the default) the world waits while the reasoner thinks and a
seeded run repeats exactly. The brain ends the run at ``--duration`` by itself and says
BYE; the summary then also counts the reasoner's requests and its thinking time:
``reasoner_file``, ``reasoner_ended`` (``bye``; ``peer gone``, ``stopped``),
``requests`` (by kind), ``asks``, ``reasoner_seconds`` and ``reasoner_ms_per_request``.
"""

from __future__ import annotations

import signal
from argparse import Namespace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from snarpy import robotipc
from snarpy.errors import SnarpyError
from snarpy.launcher import END_TIMEOUT_S, HigherBrain, LowerBrain, run_agent
from snarpy.reasoner import Reasoner
from snarpy.resources import resolve_brain

if TYPE_CHECKING:
    from snarpy.kl import KL
    from snarpy.launcher import Progress, Run
    from snarpy.launcher.higher import Check


class ReasonerBrain(HigherBrain):
    """The reasoner serving ``kl_file`` to ``brain`` (a bundled brain's name or a ``.py``
    path), the lower brain in charge that asks it."""

    unseen = ("the brain in charge asks a reasoner: no KL acts here (summary.json counts "
              "its asks)")

    def __init__(self, brain: str | Path, kl_file: str | Path) -> None:
        brain_file = resolve_brain(brain)  # a bad name costs no process
        self.lower_brain, self.name = str(brain_file), brain_file.stem
        self.kl_file = kl_file
        self.kl: KL | None = None
        self.bridge: robotipc.Bridge | None = None
        self.reasoner: Reasoner | None = None

    def prepare(self, run: Run) -> None:
        from snarpy.kl import KL
        from snarpy.pml.pmla import load_agent

        self.kl = KL()
        load_agent(self.kl, self.kl_file, seed=run.seed)  # a bad file costs no process

    def start(self, run: Run, lower: LowerBrain, check: Check) -> None:
        self.bridge = robotipc.open_bridge(0, run.q1, run.q2, backend=run.backend,
                                           prefix=run.prefix)
        self.reasoner = Reasoner(self.kl, self.bridge)

    def perform(self, run: Run, lower: LowerBrain, check: Check,
                progress: Progress | None) -> str | None:
        """Answer the brain until it says BYE (or dies, or the run is stopped)."""
        try:
            self.reasoner.serve(idle=lambda: check() or not lower.alive())
        except KeyboardInterrupt as stop:  # the launcher's Interrupted, or a plain one
            # The brain stops too and writes its outputs. The bridge may have been cut short
            # mid-request: closing it tells the brain (PeerGone) not to wait for a reply.
            lower.proc.send_signal(signal.SIGINT)
            self.bridge.shutdown()
            self.reasoner.ended = getattr(stop, "ended", "interrupted")
            return self.reasoner.ended
        if lower.ended_by_itself(END_TIMEOUT_S):
            return None  # as its summary says: at --duration, after its BYE
        if lower.alive():
            raise SnarpyError(f"the brain {self.name} did not end within {END_TIMEOUT_S:.0f} s "
                              f"of the reasoner's end ({self.reasoner.ended}); stopped it")
        raise SnarpyError(f"the lower brain died: {lower.complaint()}")

    def report(self) -> dict[str, Any]:
        # (a Ctrl-C as the brains meet can stop the run before the reasoner serves)
        report: dict[str, Any] = {"reasoner_file": str(self.kl_file),
                                  "reasoner_ended": "not started"}
        if self.reasoner is not None:
            served, seconds = self.reasoner.served, self.reasoner.seconds
            report.update(
                reasoner_ended=self.reasoner.ended, requests=dict(served),
                asks=served.get("ASK", 0), reasoner_seconds=round(seconds, 3),
                reasoner_ms_per_request=round(1000 * seconds / max(1, sum(served.values())), 3),
            )
        return report

    def close(self) -> None:
        if self.bridge is not None:
            self.bridge.shutdown()


def run_asking(brain: str | Path, kl_file: str | Path, **options: Any) -> dict[str, Any]:
    """Run ``brain`` (a bundled name or a path) in a world, answered by a reasoner serving
    ``kl_file``; return the summary (also in the out dir). ``options`` are those of
    ``snarpy.launcher.run_agent`` (``world``, ``robot``, ``duration`` in robot seconds,
    ``seed``, ``realtime``, ``gui``, ``out_dir``, ``backend``, ``queues``, ``prefix``)."""
    reasoner = ReasonerBrain(brain, kl_file)
    return run_agent(reasoner.name, higher=reasoner, **options)


def reasoner_brain(args: Namespace) -> ReasonerBrain:
    """The higher brain of ``snarpy run --brain B --reasoner FILE``; one clear line for an
    option that belongs to the other architecture (the KL in charge)."""
    if args.agent is not None:
        raise SnarpyError("give either an AGENT (the KL in charge) or --brain with --reasoner"
                          f" (a brain in charge that asks), not both: {args.agent!r}")
    if not args.brain:
        raise SnarpyError("--reasoner FILE needs --brain BRAIN, the brain that asks it")
    if not args.reasoner:
        raise SnarpyError(f"--brain {args.brain} needs --reasoner FILE, the KL it asks")
    for option, given in (("--higher", args.higher), ("--act", args.act),
                          ("--remember", args.remember), ("--summarise", args.summarise)):
        if given:
            raise SnarpyError(f"{option} is for an AGENT in charge; with --brain, "
                              f"{args.brain} is in charge and --reasoner only answers")
    return ReasonerBrain(args.brain, args.reasoner)
