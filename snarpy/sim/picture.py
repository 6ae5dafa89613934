"""trajectory.png drawn with Pillow: the world from above and the robot's path on it.

The picture matplotlib drew before (the obstacles in their colours, the path, its start,
its end, each collision, metre axes, a title and a legend), drawn with Pillow instead:
importing matplotlib cost about a second of every run's start-up, Pillow a tenth of that.
Shapes are drawn at ``SS`` times the size and scaled down, which smooths their edges.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

DPI = 100  # pixels per inch of the picture's size
SS = 3  # supersampling: shapes drawn at 3x, then averaged down 3 x 3
_MARGIN = (64, 28, 92, 50)  # left, top, right (the legend), bottom (pixels at 1x)
PATH, START, END, COLLISION = "#1f5fbf", "#2a9d3a", "#c0392b", "#ff0000"
EDGE, AXES = "#333333", "#000000"

Point = tuple[float, float]


@functools.cache
def font(points: float) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """Pillow's own font at ``points`` (1/72 inch) on this picture, supersampled."""
    return ImageFont.load_default(size=points * DPI / 72 * SS)


def nice_ticks(low: float, high: float, most: int = 9) -> list[float]:
    """Round tick values (1, 2 or 5 times a power of ten apart) between low and high."""
    span = max(high - low, 1e-9)
    raw = span / most
    power = 10 ** math.floor(math.log10(raw))
    step = next(m * power for m in (1, 2, 2.5, 5, 10) if m * power >= raw)
    first = math.ceil(low / step - 1e-9)
    return [round(k * step, 10) for k in range(first, math.floor(high / step + 1e-9) + 1)]


def tick_label(value: float) -> str:
    text = f"{value:g}"
    return "0" if text == "-0" else text


class Canvas:
    """A picture of ``size`` pixels whose plot area shows [xmin, xmax] x [ymin, ymax] metres
    at one scale on both axes (equal aspect), centred in the area."""

    def __init__(self, size: tuple[int, int], bounds: tuple[float, float, float, float]) -> None:
        self.size = size
        self.image = Image.new("RGB", (size[0] * SS, size[1] * SS), "white")
        self.draw = ImageDraw.Draw(self.image)
        left, top, right, bottom = _MARGIN
        area_w, area_h = size[0] - left - right, size[1] - top - bottom
        xmin, xmax, ymin, ymax = bounds
        self.scale = min(area_w / max(xmax - xmin, 1e-6), area_h / max(ymax - ymin, 1e-6))
        w, h = (xmax - xmin) * self.scale, (ymax - ymin) * self.scale
        self.box = (left + (area_w - w) / 2, top + (area_h - h) / 2,
                    left + (area_w + w) / 2, top + (area_h + h) / 2)  # 1x pixels
        self.bounds = bounds

    def px(self, x: float, y: float) -> Point:
        """Metres to supersampled pixels (y up in the world, down in the image)."""
        xmin, _, _, ymax = self.bounds
        return ((self.box[0] + (x - xmin) * self.scale) * SS,
                (self.box[1] + (ymax - y) * self.scale) * SS)

    def polygon(self, corners: Sequence[Point], fill: str, width: float = 0.5) -> None:
        self.draw.polygon([self.px(x, y) for x, y in corners], fill=fill, outline=EDGE,
                          width=max(1, round(width * SS)))

    def line(self, points: Sequence[Point], colour: str, width: float) -> None:
        if len(points) > 1:
            self.draw.line([self.px(x, y) for x, y in points], fill=colour,
                           width=max(1, round(width * SS)), joint="curve")

    def marker(self, kind: str, at: Point, colour: str, size: float,
               heading: float = 0.0, raw: bool = False) -> None:
        """A dot, a triangle pointing along ``heading`` (degrees) or a cross, ``size``
        pixels across, at metres ``at`` (or at 1x pixels when ``raw``)."""
        cx, cy = (at[0] * SS, at[1] * SS) if raw else self.px(*at)
        r = size * SS / 2
        if kind == "dot":
            self.draw.ellipse((cx - r, cy - r, cx + r, cy + r), fill=colour)
        elif kind == "triangle":
            a = math.radians(heading)
            tips = [(cx + r * math.cos(a + k * 2 * math.pi / 3),
                     cy - r * math.sin(a + k * 2 * math.pi / 3)) for k in range(3)]
            self.draw.polygon(tips, fill=colour)
        else:  # a cross
            w = round(2 * SS)
            self.draw.line((cx - r, cy - r, cx + r, cy + r), fill=colour, width=w)
            self.draw.line((cx - r, cy + r, cx + r, cy - r), fill=colour, width=w)

    def text(self, at: Point, text: str, size: float, anchor: str = "mm",
             raw: bool = True) -> None:
        """``text`` at 1x pixels ``at`` (or at metres, unless ``raw``)."""
        xy = (at[0] * SS, at[1] * SS) if raw else self.px(*at)
        self.draw.text(xy, text, fill=AXES, font=font(size), anchor=anchor)

    def axes(self, xlabel: str, ylabel: str) -> None:
        """The frame, ticks and tick labels on both axes, and the axis labels."""
        x0, y0, x1, y1 = self.box
        self.draw.rectangle((x0 * SS, y0 * SS, x1 * SS, y1 * SS), outline=AXES,
                            width=SS)
        xmin, xmax, ymin, ymax = self.bounds
        for value in nice_ticks(xmin, xmax):
            px = self.px(value, ymin)[0] / SS
            self.draw.line((px * SS, y1 * SS, px * SS, (y1 + 4) * SS), fill=AXES, width=SS)
            self.text((px, y1 + 6), tick_label(value), 10, "mt")
        for value in nice_ticks(ymin, ymax):
            py = self.px(xmin, value)[1] / SS
            self.draw.line(((x0 - 4) * SS, py * SS, x0 * SS, py * SS), fill=AXES, width=SS)
            self.text((x0 - 6, py), tick_label(value), 10, "rm")
        self.text(((x0 + x1) / 2, y1 + 22), xlabel, 9, "mt")
        turned = Image.new("L", (160 * SS, 20 * SS), 0)
        ImageDraw.Draw(turned).text((80 * SS, 10 * SS), ylabel, fill=255, font=font(10),
                                    anchor="mm")
        turned = turned.rotate(90, expand=True)
        self.image.paste(AXES, (round((x0 - 46) * SS) - turned.width // 2,
                                round((y0 + y1) / 2 * SS) - turned.height // 2), turned)

    def legend(self, entries: Sequence[tuple[str, str, str]]) -> None:
        """(kind, colour, label) rows beside the plot's top right corner; kind "line" or
        a marker's."""
        x, y = self.box[2] + 10, self.box[1] + 8
        for kind, colour, label in entries:
            if kind == "line":
                self.draw.line((x * SS, y * SS, (x + 18) * SS, y * SS), fill=colour,
                               width=round(1.2 * SS))
            else:
                self.marker(kind, (x + 9, y), colour, 7, heading=90, raw=True)
            self.text((x + 24, y), label, 7, "lm")
            y += 14

    def save(self, path: str | Path) -> None:
        self.image.reduce(SS).save(path)  # reduce: a box filter, 20x cheaper than Lanczos
