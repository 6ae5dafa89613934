"""The perceptual-motor layers: PMLa and PMLb, and the protocols spoken between brains.

- ``pmla``: PMLa, primitive acts written in Python (``@primaction``), with direct access to
  the KL, and the loader of an agent's PMLa module (``load_agent``).
- ``numbers``: what PMLa knows of numbers (``less``/``greater`` of readings), for rules.
- ``pmlb``: PMLb's higher side, what PMLa acts need that does not touch the KL: the robot
  over robotipc (``basic_move_step``, ``ask_distance``, ``tell_move``).
- ``directives``: the directive protocol between PMLb and PMLc (``DISTANCEQ``, ``MOVE``,
  ``SLEEP``, ...), written down once, with the lower brain's ``Endpoint``.
- ``reasoner_protocol``: the reasoner protocol, for a lower brain that asks a KL.
"""


import importlib
from typing import Any

# Each name loads its module when first used: the lower brain needs only ``directives``,
# and importing PMLa (and with it the KL) cost its start-up a tenth of a second.
_HOMES = {"load_agent": "pmla", "primaction": "pmla", "ask_distance": "pmlb",
          "basic_move_step": "pmlb", "tell_move": "pmlb"}
__all__ = sorted(_HOMES)


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module 'snarpy.pml' has no attribute {name!r}")
    return getattr(importlib.import_module(f"snarpy.pml.{_HOMES[name]}"), name)
