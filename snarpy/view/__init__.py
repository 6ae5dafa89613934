"""Watching a run: its replay page, its live page, and a notebook's view of it.

- ``record``: ``Recorder``, a brain-runner watcher that keeps each tick (pose, range
  readings, collisions) as the page draws it, decimated past 20 robot minutes;
- ``timeline``: ``Timeline``, the higher brain's primitive acts and belief changes at
  robot time;
- ``replay``: the self-contained ``replay.html`` (``page/``: its HTML, script and style)
  and its data format;
- ``feed``, ``live``: ``--view``, the same page live on loopback (aiohttp, an optional
  extra), fed as the run goes at a bounded rate;
- ``watch``: what a run is watched by (``watching``), for the commands that run robots;
- ``notebook``: ``show(out_dir)``, a run's replay inline in Jupyter.

Nothing here imports the KL, the simulator or robotipc: the runner and the launcher hand
it their data, and it only reads what a brain may read.
"""

from typing import Any

__all__ = ["show"]


def __getattr__(name: str) -> Any:
    # ``snarpy.view.show`` without importing the notebook part into every run
    if name == "show":
        from snarpy.view.notebook import show

        return show
    raise AttributeError(f"module 'snarpy.view' has no attribute {name!r}")
