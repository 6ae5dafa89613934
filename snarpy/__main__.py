"""``python -m snarpy`` and the ``snarpy`` command: a run's lower brain is spawned first
(``snarpy.early``), before the rest of the command line loads; then ``snarpy.cli``."""

import sys

from snarpy import early
from snarpy.signals import Signals, stop_within, stopped


def main() -> None:
    argv = sys.argv[1:]
    if not early.wanted(argv):
        from snarpy.cli import entry

        entry()
        return
    # From B's spawn on, a Ctrl-C or SIGTERM ends the run as one once the run is on does:
    # one line, 130 or 143, and B called off (``snarpy.cli`` takes over as it loads).
    with Signals():
        try:
            early.start(argv)
            from snarpy.cli import entry

            entry()
        except Exception as error:  # a stop that came out of an import wrapped
            stop = stop_within(error)
            if stop is None:
                raise
            _stop(stop)
        except KeyboardInterrupt as stop:  # before snarpy.cli's main took it
            _stop(stop)


def _stop(stop: KeyboardInterrupt) -> None:
    early.call_off()
    line, status = stopped(stop)
    print(line, file=sys.stderr)
    sys.exit(status)


if __name__ == "__main__":
    main()
