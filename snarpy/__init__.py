"""snarpy: a layered heterogeneous cognitive robotics architecture.

A SNePS-style knowledge layer reasons and acts in one process (the higher brain), a robot
brain drives a simulated robot in pybullet in another (the lower brain), and the two talk
through POSIX message queues by way of the mqI helper. By the paper's layers:

- ``kl/``: the KL (SNePSLOG, inference, and SNeRE acting in ``kl/acting/``).
- ``pml/``: PMLa (primitive acts, episodic memory in ``pml/memory.py``), PMLb
  (``basic_move_step``...), the directive protocol between PMLb and PMLc
  (``pml/directives.py``) and the reasoner protocol with its ``Client``, for a lower brain
  that asks a KL (``pml/reasoner_protocol.py``).
- ``robotipc/``: the bridge, the paper's five operations over mqI or posix_ipc (PMLb).
- ``sim/``: the SAL (worlds, robots in ``sim/robots/``, range sensors, the clock) and the
  brain runner; the PMLc brain itself is ``brains/PMLc.py``, beside Pyro's ``Avoid.py``.
- ``launcher/``: ``snarpy run``, which starts both brains and owns their lifetime; the
  higher brain is the KL here or a program in any language (``launcher/higher.py``).
- ``reasoner.py``, ``asking.py``: the KL served to a lower brain that asks it, and
  ``snarpy run --brain B --reasoner FILE`` (the reasoner as one more higher brain).
- ``cli.py`` (the ``snarpy`` command), ``options.py`` (options every run shares),
  ``agents.py`` (finding agents), ``resources.py`` (bundled data, brain files, the mqI helper),
  ``errors.py`` (``SnarpyError``).

See the README for the quick start.
"""

from snarpy.errors import SnarpyError

__version__ = "0.1.0"
__all__ = ["SnarpyError", "__version__"]
