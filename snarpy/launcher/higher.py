"""The higher brain of a run: one small interface, two kinds.

``HigherBrain`` is what the launcher needs of a higher brain: ``prepare`` (everything that
can be checked before a process starts), ``start`` (once the lower brain is starting),
``perform`` (its work, until it ends or the run must), ``report`` (its keys for
summary.json) and ``close`` (nothing of it left, however the run ended); its
``lower_brain`` is the brain process B runs (PMLc, which takes the directives).

- ``KLBrain``: a ``.snepslog`` agent, performed by the KL in this process with its PMLa
  acts and PMLb, over this process's own bridge (agent 0). It ends the run: when its act
  is done (``ended: done``) or at ``--duration`` (``ended: duration``) it tells the lower
  brain ``END``. Its summary keys: ``act``, ``acts`` (acts performed by name),
  ``primitive_acts``, ``acts_performed`` (all acts), also when the run fails or is stopped.
  With ``remember`` (``--remember N``) its PMLb keeps an episodic memory
  (``snarpy.pml.memory``) and the run writes ``beliefs.snepslog``; ``memory`` in the
  summary gives its figures.
- ``ChildBrain``: any program (``snarpy run --higher 'CMD ARGS...'``), in any language,
  run as a child process. It reaches its side of the bridge (agent 0) by starting the mqI
  helper itself, as the paper's Lisp brain does, and speaks the directive protocol
  (``snarpy/pml/directives.py``). Its environment says where that side is:

  ================  ==========================================================
  SNARPY_MQI        the mqI helper's path (start it as ``$SNARPY_MQI -p PREFIX
                    AGENT Q1 Q2``; ``mqi/PROTOCOL.md``)
  SNARPY_AGENT      ``0``: the higher brain's agent number
  SNARPY_Q1         the queue number agent 0 sends on
  SNARPY_Q2         the queue number agent 0 receives on
  SNARPY_PREFIX     the queue-name prefix (``/PREFIX.N``)
  SNARPY_SEED       the run's ``--seed``, for the brain's own random choices
  SNARPY_CLIENTS    the ``clients/`` folder (``lisp/robotipc.lisp``,
                    ``prolog/robotipc.pl``)
  SNARPY_TRANSPORT  with ``--connect`` only: ``zmq``; then SNARPY_ENDPOINT is
                    where the lower brain listens and SNARPY_KEY its key file
                    (if any): start ``$SNARPY_MQI -t zmq -c ENDPOINT [-k KEY] 0``
  ================  ==========================================================

  The lower brain ends the run at ``--duration`` robot seconds by itself, so the program
  needs no knowledge of the run's length: it then sees its peer gone and must exit
  (``ended: duration``). When the program exits first, the run ends ``ended: done``; when
  it fails (a non-zero exit before the run's end) the run fails with its last stderr line.
  Its standard output and error go to the launcher's standard error. The launcher cannot
  count a foreign brain's acts, so its summary has no ``acts``: it has ``directives`` (the
  lower brain's count of what the brain asked of the robot), ``higher`` (the command) and
  ``higher_exit_status``.
"""

from __future__ import annotations

import os
import shlex
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from snarpy import robotipc
from snarpy.children import child_preexec
from snarpy.errors import SnarpyError
from snarpy.foreign import bridge_environment
from snarpy.launcher.lower import END_TIMEOUT_S, LowerBrain, RemoteLower
from snarpy.pml import pmlb
from snarpy.resources import mqi_path
from snarpy.signals import held

if TYPE_CHECKING:
    from snarpy.agents import Agent
    from snarpy.kl import KL
    from snarpy.launcher.runs import Run
    from snarpy.pml.memory import Memory

Check = Callable[[], None]  # raises to stop (the launcher's signals)
Progress = Callable[[float, float, int], None]  # (robot seconds, duration, acts)

# Why a run ended, from why its performance ended: the agent's act came to an end
# ("done"), or the run reached --duration (the performance's stop condition).
_ENDED = {"done": "done", "stop": "duration"}


class HigherBrain:
    """What the launcher needs of a higher brain (see the module's docstring)."""

    name: str
    lower_brain = "PMLc"  # the lower brain's brain (``snarpy.sim BRAIN``): directives' end
    unseen: str | None = None  # why its acts cannot be seen on the run's pages (None: the
    # watch's own words, if ``observe`` gives no clock)

    def prepare(self, run: Run) -> None:
        """Check and load what needs no process: a bad brain costs nothing."""

    def lower_duration(self, run: Run) -> float:
        """The robot seconds after which the lower brain ends the run by itself."""
        return run.duration

    def start(self, run: Run, lower: LowerBrain, check: Check) -> None:
        """Start, once the lower brain has been started; return when both can talk."""
        raise NotImplementedError

    def perform(self, run: Run, lower: LowerBrain, check: Check,
                progress: Progress | None) -> str | None:
        """Do the work; return how the run ended (None: as the lower brain says).
        ``check()`` raises when the run must stop; raise ``SnarpyError`` on failure."""
        raise NotImplementedError

    def report(self) -> dict[str, Any]:
        """This brain's keys for summary.json (what it did, however the run ended)."""
        return {}

    def observe(self, observer: Callable[[Any], None]) -> Callable[[], float] | None:
        """Show ``observer`` each act and belief change of this brain, for the run's pages
        (the KL's ``ActEvent``s); return the clock that gives their robot time in seconds,
        or None: this brain's acts cannot be seen (a program in another process)."""
        return None

    def close(self) -> None:
        """Leave nothing behind. Safe to call more than once, and before ``start``."""


def _handshake(link: pmlb.PMLb, lower: LowerBrain | RemoteLower,
               check: Check = lambda: None) -> None:
    """Wait until the lower brain answers (PMLb asks its pose), or report why it never
    will; ``check()`` runs while waiting (the launcher's signals)."""
    deadline = time.monotonic() + lower.patience

    def still_starting() -> None:
        check()
        if not lower.alive():
            raise SnarpyError(f"the lower brain did not start: {lower.complaint()}")
        if time.monotonic() > deadline:
            raise SnarpyError(lower.silent())

    try:
        link.pose(while_waiting=still_starting)
    except robotipc.PeerGone as error:
        if not isinstance(lower, RemoteLower):
            raise
        raise SnarpyError(f"cannot drive the lower brain at {lower.endpoint}: {error}") from None


class KLBrain(HigherBrain):
    """A ``.snepslog`` agent performed by the KL in this process (PMLa, PMLb: agent 0)."""

    def __init__(self, agent: Agent, remember: int | None = None,
                 summarise: bool = False) -> None:
        """``remember``: keep the last that many moments (>= 1) in episodic memory;
        ``summarise``: fold what leaves it into a summary (``snarpy.pml.memory``)."""
        if remember is not None and remember < 1:
            raise SnarpyError(f"--remember keeps at least 1 moment, not {remember}")
        self.agent, self.name = agent, agent.name
        self.remember, self.summarise = remember, summarise
        self.kl: KL | None = None
        self.memory: Memory | None = None
        self.out: Path | None = None  # where beliefs.snepslog goes
        self.bridge: robotipc.Bridge | None = None
        self.link: pmlb.PMLb | None = None
        self.realtime = False
        self.met = 0.0  # time.monotonic() when the lower brain first answered

    def prepare(self, run: Run) -> None:
        from snarpy.kl import KL
        from snarpy.pml.memory import Memory
        from snarpy.pml.pmla import load_agent

        self.kl = KL()
        load_agent(self.kl, self.agent.kl_file, seed=run.seed)
        _check_act(self.kl, self.agent)
        if self.remember is not None:
            self.memory = Memory.watching(self.kl, self.remember, self.summarise)
            self.out = run.out

    def lower_duration(self, run: Run) -> float:
        return run.duration + 10.0  # this brain ends the run; the lower brain's is a backstop

    def start(self, run: Run, lower: LowerBrain, check: Check) -> None:
        self.bridge = robotipc.open_bridge(0, run.q1, run.q2, backend=run.backend,
                                           prefix=run.prefix, **run.link())
        # in lockstep, sleeps are said without waiting for the OK; a lower brain elsewhere
        # (--connect) keeps a clock of its own, which may be realtime: wait for each
        lockstep = not run.realtime and run.remote is None
        self.link = (pmlb.PMLb(self.bridge, lockstep=lockstep) if self.memory is None
                     else self.memory.pmlb(self.bridge, lockstep=lockstep))
        _handshake(self.link, lower, check)
        pmlb.connect(self.link)
        # the lower brain's clock starts about when it first answers: in realtime the
        # run's robot time counts from here, not from the launcher's start (seconds earlier)
        self.realtime, self.met = run.realtime, time.monotonic()

    def robot_time(self) -> float:
        """The run's robot seconds so far: PMLb's sleeps in lockstep, else the wall clock."""
        if self.realtime:
            return time.monotonic() - self.met
        return self.link.slept if self.link is not None else 0.0

    def observe(self, observer: Callable[[Any], None]) -> Callable[[], float] | None:
        self.kl.acting.add_observer(observer)
        return self.robot_time

    def perform(self, run: Run, lower: LowerBrain, check: Check,
                progress: Progress | None) -> str | None:
        link, acting, elapsed = self.link, self.kl.acting, self.robot_time
        shown_at = 0.0

        def stop() -> bool:
            nonlocal shown_at
            check()
            if progress is not None and time.monotonic() - shown_at > 0.5:
                shown_at = time.monotonic()
                progress(elapsed(), run.duration, acting.last.acts)
            return elapsed() >= run.duration

        try:
            record = self.kl.perform(self.agent.act, stop=stop)
        except Exception:
            link.settle()  # the robot's time is the time the KL slept, even so
            raise
        except SystemExit as exit_:
            link.settle()
            raise SnarpyError(f"an act of {self.name} called sys.exit({exit_.code}): a "
                              "primitive act ends by returning; the run was stopped") from None
        link.end()
        return _ENDED.get(record.stopped, record.stopped)

    def report(self) -> dict[str, Any]:
        report: dict[str, Any] = {"agent_file": str(self.agent.kl_file), "act": self.agent.act}
        record = self.kl.acting.last if self.kl is not None else None
        if record is not None:
            report.update(acts_performed=record.acts, acts=dict(record.counts),
                          primitive_acts=dict(record.primitives))
        if self.memory is not None:  # what it remembers, however the run ended
            report["memory"] = self.memory.write(self.out / "beliefs.snepslog")
        return report

    def close(self) -> None:
        pmlb.disconnect()
        if self.bridge is not None:
            self.bridge.shutdown()


def _check_act(kl: KL, agent: Agent) -> None:
    """The agent's act must be performable: a primitive act, a built-in one, or planned."""
    acting = kl.acting
    name = agent.act.split("(")[0].strip()
    if name in acting.primitives or name in acting.builtins:
        return
    if not acting.index.seconds("ActPlan", kl.parse(agent.act)):
        raise SnarpyError(f"{agent.kl_file}: nothing to perform for {agent.act!r}: no "
                          f"ActPlan({agent.act}, ...) and no primitive act {name!r} "
                          "(--act names another act)")


class ChildBrain(HigherBrain):
    """A program as the higher brain, in a child process (see the module's docstring).

    ``command``: the program and its arguments; ``name``: the run's name (default: the
    stem of the first argument that is a file, else the program's); ``install``: what to
    tell a user whose machine lacks the program (``apt-get install sbcl``)."""

    def __init__(self, command: Sequence[str], name: str | None = None,
                 install: str | None = None) -> None:
        self.command = list(command)
        self.name = name or _name_of(self.command)
        self.install = install
        self.proc: subprocess.Popen | None = None
        self.last_words = ""  # its last line on stderr, to say why it failed
        self._relay: threading.Thread | None = None

    def prepare(self, run: Run) -> None:
        if not self.command:
            raise SnarpyError("--higher needs a command to run as the higher brain")
        if shutil.which(self.command[0]) is None:
            hint = f"; {self.install}" if self.install else ""
            raise SnarpyError(f"cannot run the higher brain: {self.command[0]!r} is not an "
                              f"executable program here{hint}")
        if mqi_path() is None:
            raise SnarpyError("a higher brain in another process needs the mqI helper, and "
                              "this snarpy install has none (it is built by `pip install` "
                              "with a C compiler)")

    def environment(self, run: Run) -> dict[str, str]:
        """Where the brain's side of the bridge is (the table in the module's docstring)."""
        env = bridge_environment(run.q1, run.q2, run.prefix, run.seed)
        if run.remote is not None:  # the client libraries start mqI on ZeroMQ for these
            env.update(SNARPY_TRANSPORT="zmq", SNARPY_ENDPOINT=run.remote.endpoint)
            env.update({"SNARPY_KEY": run.remote.key} if run.remote.key else {})
        return env

    def start(self, run: Run, lower: LowerBrain, check: Check) -> None:
        try:
            with held():  # a Ctrl-C now comes once self.proc is there, for close() to stop
                self.proc = subprocess.Popen(
                    self.command, env={**os.environ, **self.environment(run)},
                    stdin=subprocess.DEVNULL, stdout=sys.stderr.fileno(),
                    stderr=subprocess.PIPE,
                    process_group=0,  # the launcher passes Ctrl-C on, through the lower brain
                    preexec_fn=child_preexec(os.getpid()),
                )
        except OSError as error:
            raise SnarpyError(f"cannot run the higher brain {self.command[0]!r}: "
                              f"{error.strerror}") from None
        self._relay = threading.Thread(target=self._pass_on_stderr, daemon=True)
        self._relay.start()

    def _pass_on_stderr(self) -> None:
        for line in self.proc.stderr:
            sys.stderr.buffer.write(line)
            sys.stderr.flush()
            if line.strip():
                self.last_words = line.decode(errors="replace").strip()

    def perform(self, run: Run, lower: LowerBrain, check: Check,
                progress: Progress | None) -> str | None:
        while True:
            check()
            try:
                status = self.proc.wait(timeout=0.1)
                break
            except subprocess.TimeoutExpired:
                pass
            if not lower.alive():
                return self._after_the_lower_brain(lower)
        if status != 0:
            raise SnarpyError(f"the higher brain ({self.name}) failed: {self._said()} "
                              f"(exit status {status})")
        if run.remote is not None:  # the lower brain, elsewhere, sees its peer go
            return "done"
        # The lower brain sees its peer go and ends ("peer gone"); if the two never met it
        # would wait, so it is asked to stop. It may also have ended the run just before.
        if not lower.ended_by_itself(timeout=5):
            if not lower.alive():  # it died, and that is why the program exited
                raise SnarpyError(f"the lower brain died: {lower.complaint()}")
            lower.stop(signal.SIGINT)
        # ("END": the program ended the run with the END directive before it exited)
        return "done" if run.lower_ended() in ("peer gone", "interrupted", "END") else None

    def _after_the_lower_brain(self, lower: LowerBrain) -> str | None:
        """The lower brain ended first: at --duration (status 0), or it died."""
        if lower.proc.returncode != 0:
            raise SnarpyError(f"the lower brain died: {lower.complaint()}")
        try:
            self.proc.wait(timeout=END_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            raise SnarpyError(f"the higher brain ({self.name}) did not exit within "
                              f"{END_TIMEOUT_S:.0f} s of the run's end (its peer gone); "
                              "stopped it") from None
        return None

    def _said(self) -> str:
        if self._relay is not None:
            self._relay.join(timeout=1)  # its last words may still be on their way
        return self.last_words or "no message"

    def report(self) -> dict[str, Any]:
        status = self.proc.returncode if self.proc is not None else None
        return {"higher": shlex.join(self.command), "higher_exit_status": status}

    def close(self) -> None:
        if self.proc is None:
            return
        try:
            self.proc.wait(timeout=2)  # with its peer gone, it should be exiting by itself
        except subprocess.TimeoutExpired:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self._relay is not None:
            self._relay.join(timeout=1)


def _name_of(command: list[str]) -> str:
    for arg in command[1:]:
        if Path(arg).is_file():
            return Path(arg).stem
    return Path(command[0]).name if command else "higher"
