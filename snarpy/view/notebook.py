"""``snarpy.view.show(out_dir)``: a run's replay, inline in a Jupyter notebook.

``show`` returns a ``Replay`` that Jupyter displays as a cell's value through the
notebook display protocol (``_repr_html_``): the run's ``replay.html`` inside an iframe
(``srcdoc``, scripts allowed, nothing fetched). Nothing here imports Jupyter or IPython,
so snarpy needs neither; a notebook is the only thing that calls it.
"""

from __future__ import annotations

import html
from pathlib import Path

from snarpy.errors import SnarpyError
from snarpy.view.replay import NAME


class Replay:
    """A run's replay page, for a notebook to display (``height`` in CSS pixels)."""

    def __init__(self, page: str, height: int = 900) -> None:
        self.page, self.height = page, height

    def _repr_html_(self) -> str:
        return (f'<iframe srcdoc="{html.escape(self.page, quote=True)}" '
                f'sandbox="allow-scripts" style="width: 100%; height: {self.height}px; '
                'border: 0"></iframe>')


def show(out_dir: str | Path, height: int = 900) -> Replay:
    """The replay of the run whose outputs are in ``out_dir`` (the folder ``snarpy run``
    or ``snarpy brain`` wrote), to display inline: put it last in a notebook cell."""
    page = Path(out_dir) / NAME
    if not page.is_file():
        raise SnarpyError(f"{page}: no replay page (was the run made with --no-replay?)")
    return Replay(page.read_text(encoding="utf-8"), height)
