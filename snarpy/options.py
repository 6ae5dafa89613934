"""The command-line options every run of a robot shares: ``snarpy run`` (the launcher),
``snarpy brain`` and the lower-brain process (``python -m snarpy.sim``), and the checks
their values pass before any process starts.

The CLI's side of the house, kept a leaf (argparse and the errors only) so that both the
launcher and the simulation's entry can use it without importing each other.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from snarpy.errors import SnarpyError

MAX_DURATION_S = 1e9  # robot seconds: about 32 years, far past any run; inf is refused


def check_duration(value: object) -> float:
    """A run's length in robot seconds: a number > 0 and at most ``MAX_DURATION_S``."""
    try:
        seconds = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        seconds = math.nan
    if not 0 < seconds <= MAX_DURATION_S:
        raise SnarpyError(f"--duration must be a number of robot seconds above 0 and at most "
                          f"{MAX_DURATION_S:g}, not {value!r}")
    return seconds


def check_seed(value: object) -> int:
    """A seed: a whole number >= 0."""
    try:
        seed = int(str(value), 10)
    except ValueError:
        seed = -1
    if seed < 0:
        raise SnarpyError(f"--seed must be a whole number >= 0, not {value!r}")
    return seed


def check_port(value: object, option: str) -> int:
    """A TCP port on this machine: a whole number from 0 (any free one) to 65535."""
    try:
        port = int(str(value), 10)
    except ValueError:
        port = -1
    if not 0 <= port <= 65535:
        raise SnarpyError(f"{option} must be a port number from 0 (any free one) to 65535, "
                          f"not {value!r}")
    return port


def check_out_dir(out: str | Path) -> Path:
    """Make ``out`` (and its parents) if needed and make sure files can be written in it;
    one clear error if it is a file, lies under a file, or cannot be written."""
    path = Path(out)
    for place in (path, *path.parents):
        if place.exists() and not place.is_dir():
            what = "is a file" if place == path else f"lies under {place}, which is a file"
            raise SnarpyError(f"--out {out} {what}, not a directory")
    import tempfile  # here, not at the top: the lower brain loads this module too

    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".snarpy-check-"):
            pass
    except OSError as error:
        raise SnarpyError(f"--out {out}: cannot write there ({error.strerror})") from None
    return path


def check_wait(value: object) -> float:
    """A ``--wait`` for the other brain, in wall seconds: a number above 0 (not inf)."""
    try:
        seconds = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        seconds = math.nan
    if not 0 < seconds < math.inf:
        raise SnarpyError(f"--wait must be a number of seconds above 0, not {value!r}")
    return seconds


def check_endpoint(endpoint: str, option: str) -> str:
    """A ZeroMQ endpoint a user gave with ``option``: ``tcp://HOST:PORT`` or ``ipc://PATH``."""
    if not endpoint.startswith(("tcp://", "ipc://")) or len(endpoint) <= len("ipc://"):
        raise SnarpyError(f"{option} {endpoint!r}: expected tcp://HOST:PORT or ipc://PATH")
    return endpoint


def local_only(endpoint: str) -> bool:
    """Whether only this machine can reach ``endpoint`` (loopback TCP, a Unix socket)."""
    return endpoint.startswith(("ipc://", "tcp://127.", "tcp://localhost:", "tcp://[::1]:"))


def check_key(key: str | Path | None) -> str | None:
    """A ``--key`` file's path, if it is a readable file (None: no key)."""
    if key is None:
        return None
    if not Path(key).is_file():
        raise SnarpyError(f"--key {key}: no such file (make one with `snarpy key {key}` and "
                          "give both sides the same file)")
    return str(key)


def add_run_options(parser: argparse.ArgumentParser, default_out: str, seeds: str) -> None:
    """Add ``--world --robot --duration --seed --realtime --gui --out --json`` to ``parser``.

    ``default_out`` is the out dir named in the help; ``seeds`` says what ``--seed`` seeds.
    """
    parser.add_argument("--world", default="walls", help="a bundled world or a path (walls)")
    parser.add_argument("--robot", default="pioneer", help="the robot: pioneer or aibo (pioneer)")
    # the values are checked where the run is set up (check_duration, check_seed), so a
    # bad one is the usual one-line error, from the CLI and from Python alike
    parser.add_argument("--duration", type=float, default=60.0,
                        help="robot seconds to run, simulated unless --realtime (60)")
    parser.add_argument("--seed", type=int, default=0,
                        help=f"seed for {seeds}, a whole number >= 0 (0)")
    parser.add_argument("--realtime", action="store_true",
                        help="robot time follows the wall clock (default: lockstep)")
    parser.add_argument("--gui", action="store_true",
                        help="show the pybullet window (implies --realtime)")
    parser.add_argument("--out", default=None,
                        help="directory for summary.json, trajectory.csv, trajectory.png "
                             f"(default {default_out})")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--no-replay", action="store_true",
                        help="do not write replay.html (the page that replays the run)")
    parser.add_argument("--view", action="store_true",
                        help="show the run live in a browser: prints the page's address")
    parser.add_argument("--view-port", type=int, default=0, metavar="PORT",
                        help="the live page's port on 127.0.0.1 (default: a free one)")
