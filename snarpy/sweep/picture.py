"""sweep.png drawn with Pillow: for each figure a panel with every run as a grey dot and
each world x robot's mean with its 95 % interval in blue.

The picture matplotlib drew before, drawn with the tools of ``snarpy.sim.picture``
instead: loading matplotlib took 0.7 s here (and a core from the last runs), more than a
short sweep's whole overhead; Pillow is loaded already and draws this in 30 ms.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from PIL import Image, ImageDraw

from snarpy.sim.picture import SS, font, nice_ticks, tick_label  # font(): sized for SS

PANEL = (462, 390)  # one figure's panel, in pixels at 1x
TOP = 28  # the picture's title above the panels
BOX = (58, 30, 12, 50)  # the plot box's margins in its panel: left, top, right, bottom
RUN, MEAN, GRID, INK = "#999999", "#1f77b4", "#e6e6e6", "#000000"


def _extent(key: str, rows: Sequence[dict[str, Any]], found: Sequence[dict[str, Any]]
            ) -> tuple[float, float]:
    """The values' range on the y axis, with a margin (collisions: whole numbers, and
    none at all sits low, not mid-plot)."""
    values = [float(r[key]) for r in rows if isinstance(r.get(key), int | float)]
    values += [g[key][end] for g in found for end in ("low", "high")
               if g[key][end] is not None]
    low, high = (min(values), max(values)) if values else (0.0, 1.0)
    if key == "collisions":
        return -0.5, max(high + 0.5, 2.5)
    pad = (high - low) * 0.06 or max(abs(high) * 0.1, 0.1)
    return low - pad, high + pad


class _Panel:
    """One figure's plot box on the picture: slots 0..n-1 across, values up."""

    def __init__(self, draw: ImageDraw.ImageDraw, left: float, slots: int,
                 extent: tuple[float, float]) -> None:
        self.draw, self.slots, (self.low, self.high) = draw, slots, extent
        self.x0, self.y0 = left + BOX[0], TOP + BOX[1]
        self.x1, self.y1 = left + PANEL[0] - BOX[2], TOP + PANEL[1] - BOX[3]

    def at(self, slot: float, value: float) -> tuple[float, float]:
        """Supersampled pixels of (slot, value)."""
        # slots -0.6 .. n - 0.4 across the box, as the matplotlib picture had them
        x = self.x0 + (slot + 0.6) / (self.slots + 0.2) * (self.x1 - self.x0)
        y = self.y1 - (value - self.low) / (self.high - self.low) * (self.y1 - self.y0)
        return x * SS, y * SS

    def frame(self, title: str, names: Sequence[str], whole: bool) -> None:
        d = self.draw
        for value in nice_ticks(self.low, self.high, most=7):
            if whole and value != int(value):
                continue
            _, y = self.at(0, value)
            d.line((self.x0 * SS, y, self.x1 * SS, y), fill=GRID, width=SS)
            d.text(((self.x0 - 6) * SS, y), tick_label(value), fill=INK, font=font(9),
                   anchor="rm")
        d.rectangle((self.x0 * SS, self.y0 * SS, self.x1 * SS, self.y1 * SS), outline=INK,
                    width=SS)
        d.text(((self.x0 + self.x1) / 2 * SS, (self.y0 - 8) * SS), title, fill=INK,
               font=font(10), anchor="md")
        for slot, name in enumerate(names):
            x, _ = self.at(slot, self.low)
            d.multiline_text((x, (self.y1 + 8) * SS), name, fill=INK, font=font(9),
                             anchor="ma", align="center")

    def dot(self, slot: float, value: float, colour: str, radius: float) -> None:
        x, y = self.at(slot, value)
        r = radius * SS
        self.draw.ellipse((x - r, y - r, x + r, y + r), fill=colour)

    def interval(self, slot: int, figure: dict[str, Any]) -> None:
        (x, low), (_, high) = self.at(slot, figure["low"]), self.at(slot, figure["high"])
        cap = 6 * SS
        for y in (low, high):
            self.draw.line((x - cap, y, x + cap, y), fill=MEAN, width=round(1.5 * SS))
        self.draw.line((x, low, x, high), fill=MEAN, width=round(1.5 * SS))
        self.dot(slot, figure["mean"], MEAN, 4)


def draw(title: str, metrics: Sequence[tuple[str, str]], rows: Sequence[dict[str, Any]],
         found: Sequence[dict[str, Any]], path: Path) -> None:
    """Write the picture of ``found`` (the groups) and their ``rows`` to ``path``."""
    size = (PANEL[0] * len(metrics), TOP + PANEL[1])
    image = Image.new("RGB", (size[0] * SS, size[1] * SS), "white")
    draw_ = ImageDraw.Draw(image)
    draw_.text((size[0] / 2 * SS, 14 * SS), f"{title}: each run (grey) and the mean with "
               "its 95 % interval (blue)", fill=INK, font=font(11), anchor="mm")
    names = [f"{g['world']}\n{g['robot']}" for g in found]
    for n, (key, label) in enumerate(metrics):
        panel = _Panel(draw_, n * PANEL[0], max(len(found), 1), _extent(key, rows, found))
        panel.frame(label, names, whole=key == "collisions")
        for slot, g in enumerate(found):
            values = [float(r[key]) for r in rows if (r["world"], r["robot"]) ==
                      (g["world"], g["robot"]) and isinstance(r.get(key), int | float)]
            # spread the dots evenly across the group's slot so equal values stay visible
            for k, value in enumerate(values):
                panel.dot(slot - 0.2 + 0.4 * k / max(len(values) - 1, 1), value, RUN, 2.5)
            if g[key]["mean"] is not None:
                panel.interval(slot, g[key])
    image.reduce(SS).save(path)
