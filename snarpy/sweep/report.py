"""What a sweep tells: ``results.csv`` (one row per run), the per world x robot figures
(``summary.md``, ``--json``) and ``sweep.png``.

Each figure is given as its mean and a 95 % interval for that mean (Student's t over the
runs that have the figure: a failed run has none), so two agents or two worlds can be
told apart by more than luck of the seeds.
"""

from __future__ import annotations

import csv
import io
import math
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

# The figures a sweep compares, as summary.json names them, and how a reader reads them.
METRICS = (("distance_m", "distance (m)"), ("collisions", "collisions"),
           ("min_range_m", "nearest obstacle (m)"))

# Student's t at 97.5 % for 1..30 degrees of freedom; past 30 a Cornish-Fisher expansion
# around the normal quantile is good to three decimals.
_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201,
         2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069,
         2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)
_Z975 = 1.959964


def t975(df: int) -> float:
    """The two-sided 95 % quantile of Student's t with ``df`` (>= 1) degrees of freedom."""
    if df <= len(_T975):
        return _T975[df - 1]
    z = _Z975
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


def interval(values: Sequence[float]) -> dict[str, Any]:
    """Mean and 95 % interval of the mean of ``values``; one value has no width, none no
    mean (``None``)."""
    n = len(values)
    if n == 0:
        return {"n": 0, "mean": None, "low": None, "high": None}
    mean = statistics.fmean(values)
    half = t975(n - 1) * statistics.stdev(values) / math.sqrt(n) if n > 1 else 0.0
    return {"n": n, "mean": round(mean, 4), "low": round(mean - half, 4),
            "high": round(mean + half, 4)}


def groups(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per world x robot (in the order they first appear): runs, how many failed, how many
    ended other than by duration, and each metric's interval."""
    keyed: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        keyed.setdefault((r["world"], r["robot"]), []).append(r)
    out = []
    for (world, robot), members in keyed.items():
        group: dict[str, Any] = {
            "world": world, "robot": robot, "runs": len(members),
            "failed": sum(str(r["ended"]).startswith("failed") for r in members),
            "ended_other_than_duration": sum(r["ended"] != "duration" for r in members),
        }
        for key, _ in METRICS:
            group[key] = interval([float(r[key]) for r in members
                                   if isinstance(r.get(key), int | float)])
        out.append(group)
    return out


def table_text(rows: Sequence[dict[str, Any]]) -> str:
    """``results.csv``'s text: every column any row has, in the order they first appear."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(dict.fromkeys(k for r in rows for k in r)),
                            restval="", lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def write_table(rows: Sequence[dict[str, Any]], path: Path) -> None:
    """Write ``results.csv`` whole: a reader (or a Ctrl-C) never sees half a table."""
    tmp = path.with_suffix(".csv.tmp")
    tmp.write_text(table_text(rows), encoding="utf-8")
    tmp.replace(path)


def _cell(figure: dict[str, Any], digits: int) -> str:
    if figure["mean"] is None:
        return "-"
    return f"{figure['mean']:.{digits}f} [{figure['low']:.{digits}f}, {figure['high']:.{digits}f}]"


def markdown(title: str, found: Sequence[dict[str, Any]]) -> str:
    """``summary.md``: one line of what ran, then a table per world x robot."""
    runs = sum(g["runs"] for g in found)
    failed = sum(g["failed"] for g in found)
    lines = [f"# {title}", "",
             f"{runs} runs, {failed} failed. Each figure: mean [95 % interval of the mean, "
             "Student's t] over the runs that have it.", "",
             "| world | robot | runs | " + " | ".join(label for _, label in METRICS)
             + " | ended other than by duration |",
             "|---|---|---:|" + "---:|" * len(METRICS) + "---:|"]
    for g in found:
        cells = [_cell(g["distance_m"], 2), _cell(g["collisions"], 2),
                 _cell(g["min_range_m"], 3)]
        lines.append(f"| {g['world']} | {g['robot']} | {g['runs']} | " + " | ".join(cells)
                     + f" | {g['ended_other_than_duration']} |")
    return "\n".join(lines) + "\n"


def plot(title: str, rows: Sequence[dict[str, Any]], found: Sequence[dict[str, Any]],
         path: Path) -> None:
    """``sweep.png``: for each metric, every run as a dot and each world x robot's mean
    with its 95 % interval (``snarpy.sweep.picture``)."""
    from snarpy.sweep import picture

    picture.draw(title, METRICS, rows, found, path)
