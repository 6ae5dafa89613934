"""How close the robot came to anything: its clearance, once per trajectory row.

The clearance of a row is the distance in metres, seen from above, from the robot's
footprint (``Robot.footprint``: the rectangle round its body, wheels included, that the
picture draws) to the nearest wall or box, 0 when they touch. It is what
``trajectory.csv``'s ``min_range_m`` column and summary.json's ``min_range_m`` report.

It is a function of the pose alone (the obstacles never move), so it is computed once
after the run, for all rows together in numpy, instead of at every tick: the nearest of
the sixteen sonars, as the column was, made every tick cast all 48 rays although a brain
like Avoid reads 6 sonars, and was noisy and blind between the beams besides. Two convex
polygons that do not overlap are nearest at a corner of one of them, so the clearance is
the least distance from a corner of either rectangle to the other one.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from snarpy.sim.world import WorldSpec

CHUNK = 4096  # rows at a time: an hour's run (36 000 rows) in a few megabytes at a time


def clearances(spec: WorldSpec, footprint: tuple[float, float, float, float],
               poses: Sequence[tuple[float, float, float]]) -> np.ndarray:
    """The clearance (m) of the body with ``footprint`` (xmin, xmax, ymin, ymax in its own
    frame, m) at each of ``poses`` (x, y in m, heading in degrees) in ``spec``'s world;
    NaN for every pose when the world has no obstacle."""
    at = np.asarray(poses, dtype=float).reshape(-1, 3)
    if not spec.obstacles:
        return np.full(len(at), np.nan)
    parts = [_chunk(spec, footprint, at[i:i + CHUNK]) for i in range(0, len(at), CHUNK)]
    return np.concatenate(parts) if parts else np.zeros(0)


def _chunk(spec: WorldSpec, footprint: tuple[float, float, float, float],
           at: np.ndarray) -> np.ndarray:
    xmin, xmax, ymin, ymax = footprint
    heading = np.radians(at[:, 2])[:, None]
    cos, sin = np.cos(heading), np.sin(heading)  # (rows, 1)
    # the obstacles' corners in the robot's frame, against its rectangle
    corners = np.array([c for o in spec.obstacles for c in o.corners()])  # (4 K, 2)
    dx, dy = corners[None, :, 0] - at[:, :1], corners[None, :, 1] - at[:, 1:2]
    u, v = dx * cos + dy * sin, -dx * sin + dy * cos
    gap_u = np.maximum(np.maximum(xmin - u, u - xmax), 0.0)
    gap_v = np.maximum(np.maximum(ymin - v, v - ymax), 0.0)
    theirs = np.hypot(gap_u, gap_v).min(axis=1)
    # the robot's corners in each obstacle's frame, against its rectangle
    own = np.array([(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)])
    wx = at[:, :1] + own[None, :, 0] * cos - own[None, :, 1] * sin  # (rows, 4)
    wy = at[:, 1:2] + own[None, :, 0] * sin + own[None, :, 1] * cos
    centre = np.array([(o.x, o.y) for o in spec.obstacles])  # (K, 2)
    angle = np.radians([o.heading for o in spec.obstacles])
    half = np.array([(o.length / 2, o.width / 2) for o in spec.obstacles])
    ex = wx[:, None, :] - centre[None, :, 0, None]  # (rows, K, 4)
    ey = wy[:, None, :] - centre[None, :, 1, None]
    oc, os_ = np.cos(angle)[None, :, None], np.sin(angle)[None, :, None]
    gap_x = np.maximum(np.abs(ex * oc + ey * os_) - half[None, :, 0, None], 0.0)
    gap_y = np.maximum(np.abs(-ex * os_ + ey * oc) - half[None, :, 1, None], 0.0)
    mine = np.hypot(gap_x, gap_y).min(axis=(1, 2))
    return np.minimum(theirs, mine)
