"""``python -m snarpy.sim BRAIN [--world W] ...``: run one brain (how a launcher starts
the lower-brain process); the options are those of ``snarpy brain``."""

from snarpy.children import exit_now
from snarpy.sim.command import main

exit_now(main())
