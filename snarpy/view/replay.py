"""``replay.html``: one self-contained page that animates a run (and the live page's body).

The page is ``page/player.html`` with its style and script written in, and the run's data
as one JSON block (``<script type="application/json" id="run-data">``): no network, no
server; it opens from the file system. The data (all lengths in metres unless a field
says mm or cm, times in ms):

- ``world``: ``name``, ``bounds`` (xmin, xmax, ymin, ymax) and ``obstacles`` (``kind``,
  ``name``, ``colour``, ``points``: the footprint's corners); ``robot``: ``name``,
  ``footprint`` (xmin, xmax, ymin, ymax in its own frame) and ``beams`` (x, y, heading
  in degrees, cone width in degrees, maximum range), from ``record.scene``;
- ``frames``: the ticks, as ``record.Frames`` columns; ``contacts``: ``[t_s, x, y]`` where
  each collision began;
- ``timeline`` (two-process runs): ``labels``, ``events`` and ``acts``, from
  ``timeline.Timeline``; ``summary``: summary.json as it was when the page was written.

The lower brain writes the page when its run ends (``write_page``); the launcher then adds
the higher brain's timeline and the final summary (``add_timeline``), reading the data
block back: the page itself is the one record of the replay.
"""

from __future__ import annotations

import json
import re
from importlib.resources import files
from pathlib import Path
from typing import Any

NAME = "replay.html"
_DATA = re.compile(
    r'(<script type="application/json" id="run-data">)(.*?)(</script>)', re.DOTALL
)


def _asset(name: str) -> str:
    return (files("snarpy.view") / "page" / name).read_text(encoding="utf-8")


def _json_for_script(data: Any) -> str:
    # "</" would end the script element early; "<\/" is the same JSON string
    return json.dumps(data, separators=(",", ":")).replace("</", "<\\/")


def render(data: dict[str, Any], mode: str = "replay") -> str:
    """The page's HTML for ``data`` (see module); ``mode`` "live" follows ``events``."""
    page = _asset("player.html")
    title = _title(data)
    return (
        page.replace("{{title}}", _escape(title))
        .replace("{{mode}}", mode)
        .replace("/*{{style}}*/", _asset("player.css"))
        .replace("/*{{script}}*/", _asset("player.js"))
        .replace("{{data}}", _json_for_script(data))
    )


def _title(data: dict[str, Any]) -> str:
    summary = data.get("summary", {})
    who = summary.get("agent") or summary.get("brain") or "a run"
    robot = data.get("robot", {}).get("name", "?")
    world = data.get("world", {}).get("name", "?")
    return f"snarpy: {who} on the {robot} in '{world}'"


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_page(path: str | Path, data: dict[str, Any]) -> Path:
    """Write ``data`` as a replay page at ``path``; return the path."""
    out = Path(path)
    out.write_text(render(data), encoding="utf-8")
    return out


def read_data(path: str | Path) -> dict[str, Any]:
    """The run data of a replay page written by ``write_page``."""
    text = Path(path).read_text(encoding="utf-8")
    match = _DATA.search(text)
    if match is None:
        raise ValueError(f"{path}: not a snarpy replay page (no run-data block)")
    return json.loads(match.group(2))


def add_timeline(path: str | Path, timeline: dict[str, Any] | None,
                 summary: dict[str, Any]) -> Path:
    """Put the higher brain's ``timeline`` (``Timeline.data()``) and the final ``summary``
    into the replay page at ``path``."""
    data = read_data(path)
    if timeline is not None:
        data["timeline"] = timeline
    data["summary"] = summary
    return write_page(path, data)
