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
- ``timeline`` (two-process runs whose higher brain can be seen): ``labels``, ``events``
  and ``acts``, from ``timeline.Timeline``; ``unseen`` (other two-process runs): why the
  page has no timeline; ``summary``: summary.json as it was when the page was written.

The run's part (world, robot, frames, contacts) is the ``run-data`` block, the rest (the
higher brain's part: ``timeline``, ``unseen``, ``summary``) a small ``run-extra`` block
after it. The lower brain writes the page when its run ends (``write_page``); the
launcher then puts the higher brain's part in (``add_timeline``) by replacing the small
block alone, so the frames are neither parsed nor written again: the page itself is the
one record of the replay.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

NAME = "replay.html"
EXTRA = ("timeline", "unseen", "summary")  # the higher brain's part: the run-extra block
_BLOCK = '<script type="application/json" id="{}">'
_DATA = re.compile(re.escape(_BLOCK.format("run-data")) + "(.*?)</script>", re.DOTALL)
_EXTRA = re.compile(re.escape(_BLOCK.format("run-extra")) + "(.*?)</script>", re.DOTALL)


def _asset(name: str) -> str:
    from importlib.resources import files  # when a page is written: not at every start

    return (files("snarpy.view") / "page" / name).read_text(encoding="utf-8")


def _json_for_script(data: Any) -> str:
    # no "<" at all: "</script>" cannot end the element early, and no block's opening tag
    # can appear inside another's data ("\u003c" is the same JSON string)
    return json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")


def render(data: dict[str, Any], mode: str = "replay") -> str:
    """The page's HTML for ``data`` (see module); ``mode`` "live" follows ``events``."""
    page = _asset("player.html")
    title = _title(data)
    run = {key: value for key, value in data.items() if key not in EXTRA}
    extra = {key: data[key] for key in EXTRA if key in data}
    page = (page.replace("{{title}}", _escape(title)).replace("{{mode}}", mode)
            .replace("/*{{style}}*/", _asset("player.css"))
            .replace("/*{{script}}*/", _asset("player.js")))
    # the data go in last, by position: nothing in them is taken for a placeholder
    head, _, rest = page.partition("{{data}}")
    middle, _, tail = rest.partition("{{extra}}")
    return head + _json_for_script(run) + middle + _json_for_script(extra) + tail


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
    """The data of a replay page written by ``write_page`` (both of its blocks)."""
    return data_of(Path(path).read_text(encoding="utf-8"), str(path))


def data_of(page: str, where: str = "the page") -> dict[str, Any]:
    """The data of a page's text (``render``'s), both blocks in one; ``where`` names it."""
    run, extra = _DATA.search(page), _EXTRA.search(page)
    if run is None or extra is None:
        raise ValueError(f"{where}: not a snarpy replay page (no run-data block)")
    return {**json.loads(run.group(1)), **json.loads(extra.group(1))}


def add_timeline(path: str | Path, timeline: dict[str, Any] | None,
                 summary: dict[str, Any], unseen: str | None = None) -> Path:
    """Put the higher brain's part into the replay page at ``path``: its ``timeline``
    (``Timeline.data()``), or why there is none (``unseen``), and the final ``summary``."""
    page = Path(path)
    text = page.read_text(encoding="utf-8")
    extra = {"timeline": timeline, "unseen": unseen, "summary": summary}
    block = _json_for_script({key: value for key, value in extra.items() if value is not None})
    found = _EXTRA.search(text)
    if found is None:
        raise ValueError(f"{path}: not a snarpy replay page (no run-extra block)")
    page.write_text(text[:found.start(1)] + block + text[found.end(1):], encoding="utf-8")
    return page
