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

from snarpy.pml.pmla import load_agent, primaction
from snarpy.pml.pmlb import ask_distance, basic_move_step, tell_move

__all__ = ["ask_distance", "basic_move_step", "load_agent", "primaction", "tell_move"]
