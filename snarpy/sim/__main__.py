"""``python -m snarpy.sim BRAIN [--world W] ...``: run one brain (how a launcher starts
the lower-brain process); the options are those of ``snarpy brain``."""

from snarpy.children import exit_now, watch_launcher

watch_launcher()  # spawned ahead by a launcher (snarpy.early): end should it die

from snarpy.sim.command import main  # noqa: E402 - after that, the long part

exit_now(main())
