"""What a run leaves behind in its out dir: ``summary.json``, ``trajectory.csv`` and
``trajectory.png`` (the world's walls and boxes with the robot's path on top).

Written by ``snarpy brain`` (one process) and meant for ``snarpy run`` (two processes) too:
the lower brain records a ``Trajectory`` and writes all three; a launcher that knows more
(acts performed by the higher brain) can ``read_summary``, add its keys, ``write_summary``.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snarpy.sim.colours import hex_colour
from snarpy.sim.world import Pose, WorldSpec

PLOT_DEFAULTS = {"wall": "#8c8c99", "box": "#d98033"}  # an obstacle with no colour of its own
CSV_COLUMNS = (
    "t", "x", "y", "heading_deg", "translate", "rotate", "min_range_m", "stall", "collisions",
)


@dataclass
class Trajectory:
    """The robot's state once per brain tick, the distance it has travelled and, once
    ``measure`` has run after the last tick, its clearance at each tick
    (``snarpy.sim.clearance``)."""

    rows: list[tuple] = field(default_factory=list)
    distance_m: float = 0.0
    clearance: list[float] = field(default_factory=list)  # m, one per row; NaN: no obstacle
    contact_points: list[tuple[float, float]] = field(default_factory=list)

    def record(
        self, t: float, pose: Pose, translate: float, rotate: float, stall: bool,
        collisions: int,
    ) -> None:
        if self.rows:
            _, x0, y0, *_ = self.rows[-1]
            self.distance_m += math.hypot(pose.x - x0, pose.y - y0)
        self.rows.append((t, pose.x, pose.y, pose.heading, translate, rotate, int(stall),
                          collisions))

    def measure(self, spec: WorldSpec, footprint: tuple[float, float, float, float]) -> None:
        """Every row's clearance, all at once: the robot's footprint against ``spec``'s
        obstacles at the row's pose."""
        from snarpy.sim.clearance import clearances

        self.clearance = clearances(spec, footprint, [r[1:4] for r in self.rows]).tolist()

    @property
    def min_clearance(self) -> float | None:
        """The nearest the robot came to an obstacle (m), None if no row has one."""
        known = [c for c in self.clearance if not math.isnan(c)]
        return min(known) if known else None


def pose_dict(pose: Pose) -> dict[str, float]:
    return {"x": round(pose.x, 4), "y": round(pose.y, 4), "heading_deg": round(pose.heading, 2)}


def write_summary(out_dir: str | Path, summary: dict[str, Any]) -> Path:
    path = Path(out_dir) / "summary.json"
    path.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return path


def read_summary(out_dir: str | Path) -> dict[str, Any]:
    return json.loads((Path(out_dir) / "summary.json").read_text(encoding="utf-8"))


def write_trajectory_csv(path: str | Path, trajectory: Trajectory) -> None:
    """One line per row; ``min_range_m`` is the row's clearance (empty if the world has
    no obstacle, or before ``Trajectory.measure``)."""
    clearance = trajectory.clearance or [math.nan] * len(trajectory.rows)
    with open(path, "w", newline="", encoding="utf-8") as f:
        out = csv.writer(f)
        out.writerow(CSV_COLUMNS)
        for (t, x, y, h, tr, ro, st, co), mr in zip(trajectory.rows, clearance, strict=True):
            out.writerow([f"{t:.3f}", f"{x:.4f}", f"{y:.4f}", f"{h:.2f}", f"{tr:.3f}",
                          f"{ro:.3f}", "" if math.isnan(mr) else f"{mr:.4f}", st, co])


def plot_trajectory(path: str | Path, spec: WorldSpec, trajectory: Trajectory, title: str) -> None:
    """Draw the world from above (each obstacle in its colour; walls grey and boxes orange
    by default) and the path (start green, end red triangle, each collision a red cross),
    with Pillow (``snarpy.sim.picture``): matplotlib's import would cost every run a second."""
    from snarpy.sim.picture import COLLISION, DPI, END, PATH, START, Canvas

    xmin, xmax, ymin, ymax = spec.bounds()
    xs = [r[1] for r in trajectory.rows]
    ys = [r[2] for r in trajectory.rows]
    if xs:  # an open world: frame the path too
        xmin, xmax = min(xmin, min(xs) - 0.5), max(xmax, max(xs) + 0.5)
        ymin, ymax = min(ymin, min(ys) - 0.5), max(ymax, max(ys) + 0.5)
    width = 6.0
    height = max(2.5, min(9.0, width * (ymax - ymin) / max(xmax - xmin, 1e-6))) + 0.6
    canvas = Canvas((round(width * DPI), round(height * DPI)), (xmin, xmax, ymin, ymax))
    for o in spec.obstacles:
        # uncoloured walls and boxes keep the picture's own grey and orange
        canvas.polygon(o.corners(), hex_colour(o.colour) if o.colour else PLOT_DEFAULTS[o.kind])
        if o.kind == "box" and not o.name.startswith("box "):
            canvas.text((o.x, o.y), o.name, 7, raw=False)
    legend = []
    if xs:
        canvas.line(list(zip(xs, ys, strict=True)), PATH, 0.8 * 1.4)
        canvas.marker("dot", (xs[0], ys[0]), START, 9)
        canvas.marker("triangle", (xs[-1], ys[-1]), END, 11, heading=trajectory.rows[-1][3])
        legend += [("line", PATH, "path"), ("dot", START, "start"), ("triangle", END, "end")]
    for point in trajectory.contact_points:
        canvas.marker("cross", point, COLLISION, 10)
    if trajectory.contact_points:
        legend.append(("cross", COLLISION, "collision"))
    canvas.axes("x (m)", "y (m)")
    canvas.legend(legend)
    canvas.text((canvas.size[0] / 2, 14), title, 9)
    canvas.save(path)


def write_outputs(
    out_dir: str | Path, summary: dict[str, Any], trajectory: Trajectory, spec: WorldSpec
) -> dict[str, Path]:
    """Write summary.json, trajectory.csv and trajectory.png into ``out_dir`` (created)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "summary": write_summary(out, summary),
        "trajectory_csv": out / "trajectory.csv",
        "trajectory_png": out / "trajectory.png",
    }
    write_trajectory_csv(paths["trajectory_csv"], trajectory)
    who = summary.get("agent") or summary.get("brain", "?")
    title = (
        f"{who} on the {summary.get('robot', '?')} in "
        f"'{spec.name}': {summary.get('sim_seconds', 0):.0f} s, "
        f"{summary.get('distance_m', 0):.1f} m, {summary.get('collisions', 0)} collisions"
    )
    plot_trajectory(paths["trajectory_png"], spec, trajectory, title)
    return paths
