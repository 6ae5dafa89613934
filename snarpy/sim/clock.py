"""Simulated time: who decides when the world moves.

The world advances in physics steps of ``time_step`` seconds; a brain ``step()`` runs
every ``tick`` seconds of simulated time (0.1 s: Pyro's 10 Hz).

- ``lockstep`` (default): time advances as fast as the computer allows, but a brain that
  *gates* time (PMLc, driven by a higher brain) lets it advance only through
  ``clock.sleep(seconds, then)``: the world runs exactly that long, then ``then()`` is
  called (PMLc answers ``OK``). While nobody sleeps the world is frozen, so thinking in the
  higher brain costs no simulated time and a seeded run repeats bit for bit.
- ``realtime``: simulated time follows the wall clock, as on a real robot; ``sleep`` is a
  timer on simulated time.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from snarpy.errors import SnarpyError

TICK = 0.1  # seconds of simulated time between brain steps (10 Hz)


class Clock:
    """Counts physics steps and says whether the world may take the next one."""

    def __init__(self, time_step: float, mode: str = "lockstep", gated: bool = False) -> None:
        if mode not in ("lockstep", "realtime"):
            raise SnarpyError(f"unknown clock mode '{mode}' (lockstep or realtime)")
        self.time_step, self.mode = time_step, mode
        # a gated lockstep clock moves only while someone sleeps
        self.gated = gated and mode == "lockstep"
        self.steps = 0
        self.steps_per_tick = max(1, round(TICK / time_step))
        self._wake_step: int | None = None
        self._on_wake: Callable[[], None] | None = None
        self._wall_start = time.perf_counter()

    @property
    def time(self) -> float:
        """Simulated seconds since the start."""
        return self.steps * self.time_step

    @property
    def wall(self) -> float:
        """Wall-clock seconds since the start."""
        return time.perf_counter() - self._wall_start

    def at_tick(self) -> bool:
        """True when the current step starts a brain tick."""
        return self.steps % self.steps_per_tick == 0

    def sleep(self, seconds: float, then: Callable[[], None]) -> None:
        """Let ``seconds`` of simulated time pass (rounded to whole physics steps), then
        call ``then``. One sleep at a time."""
        if self._wake_step is not None:
            raise SnarpyError("clock.sleep while already sleeping")
        self._wake_step = self.steps + max(0, round(seconds / self.time_step))
        self._on_wake = then
        self._check_wake()

    @property
    def sleeping(self) -> bool:
        return self._wake_step is not None

    def wakes_within(self, steps: int) -> bool:
        """Whether a sleep ends within the next ``steps`` physics steps."""
        return self._wake_step is not None and self._wake_step - self.steps <= steps

    def may_advance(self) -> bool:
        """Whether the world may take its next physics step now."""
        if self.gated and self._wake_step is None:
            return False
        if self.mode == "realtime":
            return self.time < self.wall
        return True

    def advanced(self) -> None:
        """Record one physics step taken; wakes a sleeper whose time has come."""
        self.steps += 1
        self._check_wake()

    def ahead(self) -> float:
        """Wall seconds (0 to 0.05) until the next physics step is due in realtime mode
        (0 in lockstep): how long the runner may wait for something else meanwhile."""
        if self.mode != "realtime":
            return 0.0
        return max(0.0, min(self.time - self.wall, 0.05))

    def pace(self) -> None:
        """In realtime mode, wait until the wall clock reaches the next step."""
        ahead = self.ahead()
        if ahead > 0:
            time.sleep(ahead)

    def _check_wake(self) -> None:
        if self._wake_step is not None and self.steps >= self._wake_step:
            then, self._wake_step, self._on_wake = self._on_wake, None, None
            if then is not None:
                then()
