"""One run of a sweep, as a Dask worker does it: an ordinary ``snarpy run`` in a process
of its own, whose summary becomes a row of the sweep's table.

The run cannot tell it is in a sweep: it gets the same command line a user would type,
done by the same code, in a process forked from the worker's warm process
(``snarpy.sweep.warm``: Python and snarpy loaded once, not for every run). It is in a
process group of its own, so a Ctrl-C at the terminal reaches the sweep (not the run),
which then stops every run through ``stop_runs`` (SIGINT: a run interrupted that way
ends both its brains and removes its queues, as on a Ctrl-C of its own). Should the
worker itself die, its warm process is sent SIGTERM and ends, and the kernel sends each
run SIGINT (``PR_SET_PDEATHSIG``).
"""

from __future__ import annotations

import signal
import tempfile
import threading
from pathlib import Path
from typing import Any

from snarpy.children import ended_how
from snarpy.sweep import warm
from snarpy.sweep.plan import Run

END_TIMEOUT_S = 60.0  # an interrupted run writes its outputs, then exits

# The runs this process's workers have going, by sweep; sweeps told to stop start none.
_lock = threading.Lock()
_running: dict[str, set[warm.WarmRun]] = {}
_stopped: set[str] = set()


def flatten(summary: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Every figure of a summary that is a number or a word, nested ones as ``a.b``."""
    flat: dict[str, Any] = {}
    for key, value in summary.items():
        if isinstance(value, dict):
            flat.update(flatten(value, f"{prefix}{key}."))
        elif isinstance(value, bool | int | float | str) or value is None:
            flat[f"{prefix}{key}"] = value
    return flat


def row(run: Run, summary: dict[str, Any] | None, ended: str | None = None) -> dict[str, Any]:
    """A table row: what was asked (agent, world, robot, seed), how it ended, its figures."""
    first = {"agent": Path(run.agent).stem, "world": Path(run.world).stem, "robot": run.robot,
             "seed": run.seed, "ended": ended or (summary or {}).get("ended", "failed")}
    figures = {k: v for k, v in flatten(summary or {}).items() if k not in first}
    return {**first, "duration": run.duration, **figures, "out": run.out}


def _why(proc: warm.WarmRun, stderr: Any) -> str:
    """A failed run's reason, in its own last words."""
    stderr.seek(0)
    lines = stderr.read().decode(errors="replace").strip().splitlines()
    said = lines[-1].removeprefix("snarpy: error: ") if lines else "no message"
    return f"failed: {said} ({ended_how(proc.returncode)})"


def run_one(run: Run, sweep: str = "") -> dict[str, Any] | None:
    """Do ``run`` (unless its out dir holds it done already) and return its row.

    ``sweep`` names the sweep, for ``stop_runs``; a run of a stopped sweep does not start
    (None). Never raises for a run that fails: the row's ``ended`` says why
    (``failed: ...``, or ``interrupted``).
    """
    done = run.finished()
    if done is not None:
        return row(run, done)
    with tempfile.NamedTemporaryFile(prefix="snarpy-run-", suffix=".stderr") as stderr:
        with _lock:
            if sweep in _stopped:
                return None
            Path(run.out).mkdir(parents=True, exist_ok=True)
            try:
                proc = warm.warm().start(run.args(), stderr.name)
            except OSError as error:
                return row(run, None, f"failed: {error}")
            _running.setdefault(sweep, set()).add(proc)
        try:
            proc.wait()
        finally:
            with _lock:
                _running[sweep].discard(proc)
        summary = run.finished()
        if proc.returncode == 0 and summary is not None:
            return row(run, summary)
        if proc.returncode == 130:  # Ctrl-C: whatever it wrote is of a run cut short
            return row(run, None, "interrupted")
        return row(run, None, _why(proc, stderr))  # its figures, if any, are stale


def stop_runs(sweep: str) -> int:
    """Interrupt this worker's runs of ``sweep`` and start no more; how many it stopped.

    Runs in every worker (in its event loop: it must not block) through ``Client.run``
    when the sweep is interrupted; each run then ends as on a Ctrl-C of its own.
    """
    with _lock:
        _stopped.add(sweep)
        procs = list(_running.get(sweep, ()))
    for proc in procs:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    return len(procs)
