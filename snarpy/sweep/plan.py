"""What a sweep runs: every combination of world, robot and seed, each an ordinary run.

A ``Run`` is one ``snarpy run AGENT`` (or ``snarpy brain BRAIN``) with its own out dir
under the sweep's. Whether a run still has to be done is read from that out dir alone:
a ``summary.json`` that ended other than by interruption, for the same seed, robot and
duration, is a run done. That is all a sweep needs to resume.
"""

from __future__ import annotations

import itertools
import json
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from snarpy.errors import SnarpyError

# A lockstep run ends at its duration to the tick (0.1 s); realtime ones are not swept.
_DURATION_SLACK_S = 0.5


@dataclass(frozen=True)
class Run:
    """One run of a sweep. ``agent`` is what ``snarpy run`` accepts, or a brain for
    ``snarpy brain`` when ``brain`` is set; ``duration`` in robot seconds (> 0)."""

    agent: str
    world: str
    robot: str
    seed: int
    duration: float
    out: str
    brain: bool = False

    @property
    def name(self) -> str:
        return Path(self.out).name

    def args(self) -> list[str]:
        """The run's ``snarpy`` command line, after ``snarpy``."""
        return ["brain" if self.brain else "run", self.agent, "--world", self.world,
                "--robot", self.robot, "--seed", str(self.seed),
                "--duration", f"{self.duration:g}", "--out", self.out]

    def command(self) -> list[str]:
        """The command line of this run, with the Python that runs it."""
        return [sys.executable, "-m", "snarpy", *self.args()]

    def finished(self) -> dict[str, Any] | None:
        """The run's summary if its out dir holds a complete run of this one, else None."""
        try:
            summary = json.loads((Path(self.out) / "summary.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(summary, dict):
            return None
        ended, sim = summary.get("ended"), summary.get("sim_seconds")
        if ended in (None, "interrupted") or not isinstance(sim, int | float):
            return None
        if summary.get("seed") != self.seed or summary.get("robot") != self.robot:
            return None
        if not self.brain and "agent_file" not in summary:  # the launcher never finished it
            return None
        if ended == "duration":
            return summary if abs(sim - self.duration) <= _DURATION_SLACK_S else None
        return summary if sim <= self.duration + _DURATION_SLACK_S else None


def parse_seeds(text: str) -> list[int]:
    """Seeds from ``A:B`` (A up to B-1, as Python's range), ``A,B,C`` or one number."""
    try:
        if ":" in text:
            start, _, stop = text.partition(":")
            seeds = list(range(int(start), int(stop)))
        else:
            seeds = [int(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise SnarpyError(f"--seeds {text!r}: expected A:B (as range(A, B)) or "
                          "comma-separated whole numbers") from None
    if not seeds:
        raise SnarpyError(f"--seeds {text!r} names no seed")
    return seeds


def parse_names(text: str, option: str) -> list[str]:
    """A comma-separated list of names, without blanks or repeats."""
    names = list(dict.fromkeys(part.strip() for part in text.split(",") if part.strip()))
    if not names:
        raise SnarpyError(f"{option} {text!r} names nothing")
    return names


def _portable(spec: str) -> str:
    """A bundled name as it is; a user's file as an absolute path, so that a worker in
    another directory (or on another machine sharing the file system) finds it."""
    if Path(spec).name == spec and not Path(spec).suffix:
        return spec
    return str(Path(spec).expanduser().resolve())


def _check(agent: str, brain: bool, worlds: Sequence[str], robots: Sequence[str]) -> None:
    """Fail before anything starts on a name no run could use."""
    from snarpy.sim.robots import robot_class
    from snarpy.sim.world import load_world

    if brain:
        from snarpy.resources import resolve_brain

        resolve_brain(agent)
    else:
        from snarpy.agents import agent_path

        agent_path(agent)
    for world in worlds:
        load_world(world)
    for robot in robots:
        robot_class(robot)


def plan(agent: str, worlds: Iterable[str], robots: Iterable[str], seeds: Iterable[int],
         duration: float, out: str | Path, brain: bool = False) -> list[Run]:
    """Every world x robot x seed combination as runs under ``out``, checked first."""
    worlds, robots, seeds = list(worlds), list(robots), list(seeds)
    if not duration > 0:
        raise SnarpyError(f"--duration must be a positive number of seconds, not {duration}")
    for what, values in (("worlds", worlds), ("robots", robots), ("seeds", seeds)):
        if not values:
            raise SnarpyError(f"a sweep needs at least one of its {what}")
    _check(agent, brain, worlds, robots)
    agent, root = _portable(agent), Path(out).resolve()
    return [Run(agent, _portable(world), robot, int(seed), float(duration),
                str(root / "runs" / f"{Path(world).stem}-{robot}-s{seed}"), brain)
            for world, robot, seed in itertools.product(worlds, robots, seeds)]
