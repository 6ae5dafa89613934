"""Sweeps: one agent over many worlds, robots and seeds, each combination an ordinary run,
scheduled on Dask distributed; ``snarpy sweep`` and, for notebooks, ``run``.

A sweep's out dir holds ``runs/WORLD-ROBOT-sSEED/`` (each run's usual summary.json,
trajectory.csv and trajectory.png), ``results.csv``, ``summary.md`` and ``sweep.png``.
Running the same sweep again does only the runs that are missing or did not finish
(failed or interrupted): the run dirs are the sweep's memory.

>>> from snarpy import sweep
>>> table = sweep.run("avoid", worlds=["walls", "corridor"], seeds=range(8), duration=60)
>>> table.groupby("world").distance_m.mean()

``run`` returns a pandas DataFrame, one row per run (the columns of results.csv); where
pandas is not installed it returns the same rows as a list of dicts.
"""

from __future__ import annotations

import contextlib
import io
import uuid
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from snarpy.sweep import report, task
from snarpy.sweep.plan import Run, parse_names, parse_seeds, plan
from snarpy.sweep.progress import Progress, runs_of

__all__ = ["Outcome", "Progress", "Run", "describe", "execute", "parse_names", "parse_seeds",
           "plan", "run", "runs_of"]


@dataclass
class Outcome:
    """What a sweep did: every run's row (in plan order), the per world x robot figures,
    how many runs ran this time, and where it all is."""

    rows: list[dict[str, Any]]
    groups: list[dict[str, Any]]
    ran: int
    out: Path


def execute(runs: Sequence[Run], out: str | Path, title: str, *, client: Any = None,
            workers: int | None = None, scheduler: str | None = None,
            progress: Callable[[Progress], None] | None = None) -> Outcome:
    """Do those of ``runs`` not done already on ``client`` (else a cluster of its own, see
    ``snarpy.sweep.cluster.connect``) and write the reports under ``out``.

    ``progress`` is called as the runs start and after each one ends. The table is
    rewritten as runs end, so a Ctrl-C (KeyboardInterrupt, raised on after the runs have
    stopped) keeps what was done. On a cluster of its own, the runs start from a warm
    process (``snarpy.sweep.warm``) that is gone when this returns; on another's, each
    worker process keeps one for its runs, as long as it lives.
    """
    from snarpy.sweep import cluster, warm

    local = client is None and scheduler is None
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    rows: dict[str, dict[str, Any]] = {}
    todo = []
    for r in runs:
        summary = r.finished()
        if summary is None:
            todo.append(r)
        else:
            rows[r.out] = task.row(r, summary)
    tracker = Progress(len(todo))

    def ordered() -> list[dict[str, Any]]:
        return [rows[r.out] for r in runs if r.out in rows]

    def on_row(row: dict[str, Any]) -> None:
        rows[row["out"]] = row
        tracker.add(row)
        report.write_table(ordered(), root / "results.csv")
        if progress is not None:
            progress(tracker)

    try:
        if todo:
            if local:
                warm.warm()  # the runs' warm process loads while Dask starts
            if progress is not None:
                progress(tracker)
            connected = (contextlib.nullcontext(client) if client is not None
                         else cluster.connect(workers, scheduler))
            with connected as c:
                cluster.execute(c, todo, uuid.uuid4().hex[:12], on_row)
    finally:
        if local:
            warm.close()
        found = report.groups(ordered())
        _write_reports(root, title, ordered(), found)
    return Outcome(ordered(), found, tracker.done, root)


def describe(name: str, count: int, duration: float) -> str:
    """The sweep's title: ``avoid sweep: 16 runs of 60 robot s``."""
    return f"{name} sweep: {runs_of(count)} of {duration:g} robot s"


def _write_reports(root: Path, title: str, rows: list[dict[str, Any]],
                   found: list[dict[str, Any]]) -> None:
    """The table, the summary and the plot, unless they already say exactly this."""
    if not rows:
        return
    text = report.markdown(title, found)
    summary, table, picture = root / "summary.md", root / "results.csv", root / "sweep.png"
    unchanged = [(table, report.table_text(rows)), (summary, text)]
    if picture.is_file() and all(p.is_file() and p.read_bytes() == t.encode()
                                 for p, t in unchanged):
        return
    report.write_table(rows, table)
    summary.write_text(text, encoding="utf-8")
    report.plot(title, rows, found, picture)


def _frame(rows: list[dict[str, Any]]) -> Any:
    try:
        import pandas
    except ImportError:
        return rows
    # through CSV, so the frame's columns and types are those of results.csv
    return pandas.read_csv(io.StringIO(report.table_text(rows))) if rows else pandas.DataFrame()


def run(agent: str, worlds: Iterable[str] = ("walls",), seeds: Iterable[int] = range(8),
        robots: Iterable[str] = ("pioneer",), duration: float = 60.0, *,
        brain: bool = False, out: str | Path | None = None, client: Any = None,
        workers: int | None = None, scheduler: str | None = None) -> Any:
    """Sweep ``agent`` (what ``snarpy run`` accepts; a brain for ``snarpy brain`` when
    ``brain``) over every world x robot x seed for ``duration`` robot seconds (> 0).

    ``client``: a ``distributed.Client`` to run on; without one, a local cluster of
    ``workers`` processes (default one per core), or the cluster at ``scheduler``.
    ``out`` defaults to ``sweeps/AGENT``. Returns a pandas DataFrame with one row per run
    (a list of dicts where pandas is absent); the reports are in ``out``.
    """
    name = Path(agent).stem
    root = Path(out) if out is not None else Path("sweeps") / name
    runs = plan(agent, worlds, robots, seeds, duration, root, brain=brain)
    title = describe(name, len(runs), duration)
    outcome = execute(runs, root, title, client=client, workers=workers, scheduler=scheduler)
    return _frame(outcome.rows)
