"""What one run is: its arguments, checked before any process starts, and where it goes."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from snarpy import early, robotipc
from snarpy.errors import SnarpyError
from snarpy.options import (
    check_duration,
    check_endpoint,
    check_key,
    check_out_dir,
    check_port,
    check_seed,
    check_wait,
)

# What a run leaves in --out (beliefs.snepslog: a run that remembers, --remember;
# replay.html unless --no-replay)
OUTPUTS = ("summary.json", "trajectory.csv", "trajectory.png", "beliefs.snepslog",
           "replay.html")


@dataclass(frozen=True)
class Run:
    """What one run is: checked before anything starts (``Run.checked``)."""

    name: str  # the higher brain's name, for the summary and the out dir
    world: str
    robot: str
    duration: float  # robot seconds
    seed: int
    realtime: bool
    gui: bool
    out: Path
    backend: str
    prefix: str
    q1: int
    q2: int
    replay: bool = True  # write replay.html (the lower brain; the launcher adds the timeline)
    view: bool = False  # serve the live page on loopback while the run goes
    view_port: int = 0  # its port on 127.0.0.1 (0: a free one)
    remote: Remote | None = None  # --connect: the lower brain runs elsewhere

    @classmethod
    def checked(cls, name: str, world: str | Path = "walls", robot: str = "pioneer",
                duration: float = 60.0, seed: int = 0, realtime: bool = False,
                gui: bool = False, out_dir: str | Path | None = None, backend: str = "mqi",
                queues: tuple[int, int] | None = None,
                prefix: str = robotipc.DEFAULT_PREFIX, replay: bool = True,
                view: bool = False, view_port: int = 0,
                remote: Remote | None = None) -> Run:
        """A run whose arguments passed every check that needs no process."""
        duration, seed = check_duration(duration), check_seed(seed)
        view_port = check_port(view_port, "--view-port")
        out = check_out_dir(out_dir or Path("runs") / f"{name}-{Path(world).stem}")
        if remote is not None and backend == "direct":
            raise SnarpyError("--connect needs the mqi back end (the direct one carries POSIX "
                              "queues only)")
        q1, q2 = queues or _queue_ids()
        return cls(name, str(world), robot, duration, seed, realtime or gui, gui, out,
                   backend, prefix, q1, q2, replay, view, view_port,
                   remote)

    def link(self) -> dict[str, str | None]:
        """How the higher brain's side reaches the lower brain (``robotipc.open_bridge``'s
        keyword arguments): the queues, or the remote lower brain's endpoint."""
        if self.remote is None:
            return {}
        return {"transport": "zmq", "endpoint": self.remote.endpoint, "key": self.remote.key}

    def lower_args(self, duration: float) -> list[str]:
        """The lower brain's command line, for a run it ends at ``duration`` by itself."""
        args = ["--world", self.world, "--robot", self.robot, "--seed", str(self.seed),
                "--out", str(self.out), "--duration", str(duration),
                "--set", f"q1={self.q1}", "--set", f"q2={self.q2}",
                "--set", f"backend={self.backend}", "--set", f"prefix={self.prefix}",
                "--set", f"agent={self.name}"]
        return (args + ["--realtime"] * self.realtime + ["--gui"] * self.gui
                + ["--no-replay"] * (not self.replay))

    def label(self) -> list[str]:
        """What process B shows in ps when it is not started with its own command line
        (forked warm: ``snarpy.launcher.warm``): whose it is, by the run's out dir."""
        return early.command(["run_agent", self.name, "--out", str(self.out)])

    def lower_ended(self) -> str | None:
        """How the lower brain's summary says the run ended (None: it wrote none)."""
        try:
            summary = json.loads((self.out / "summary.json").read_text(encoding="utf-8"))
            return summary["ended"]
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def clear_outputs(self) -> None:
        """Remove a previous run's outputs, so what is left in the out dir is this run's."""
        for name in OUTPUTS:
            (self.out / name).unlink(missing_ok=True)


@dataclass(frozen=True)
class Remote:
    """A lower brain on another machine (``snarpy lower --listen``), as ``snarpy run
    --connect ENDPOINT`` reaches it: ``endpoint`` ``tcp://HOST:PORT`` or ``ipc://PATH``;
    ``key`` the CURVE key file both sides share (None: no key); ``wait`` the wall seconds
    to wait for its first answer (> 0)."""

    endpoint: str
    key: str | None = None
    wait: float = 60.0

    @classmethod
    def checked(cls, endpoint: str, key: str | Path | None = None,
                wait: float = 60.0) -> Remote:
        """A remote lower brain whose endpoint, key file and wait passed their checks."""
        check_endpoint(endpoint, "--connect")
        return cls(endpoint, check_key(key), check_wait(wait))


def _queue_ids() -> tuple[int, int]:
    """Queue identifiers of this run's own: random and unused, so nobody can make them first."""
    return robotipc.fresh_queue_ids()
