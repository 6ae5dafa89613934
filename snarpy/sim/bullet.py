"""pybullet, imported and connected without its banner or warnings reaching the user.

pybullet prints "pybullet build time ..." and some warnings from C straight to file
descriptors 1 and 2, so Python's ``sys.stdout`` redirection cannot catch them; the file
descriptors themselves are pointed at /dev/null around the calls that print.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def quiet_fds() -> Iterator[None]:
    """Send whatever C code writes to fd 1 and 2 to /dev/null for the duration."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    saved = []
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
    except OSError:
        yield
        return
    try:
        for fd in (1, 2):
            try:
                saved.append((fd, os.dup(fd)))
                os.dup2(devnull, fd)
            except OSError:
                pass
        yield
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


with quiet_fds():
    import pybullet  # noqa: E402  (the import itself prints the banner)

p = pybullet


_ready: list[int] = []  # a DIRECT client opened ahead (``open_ahead``), not yet used


def open_ahead() -> None:
    """Open a DIRECT client now, for the next ``connect()`` to take: a lower brain does
    it while it waits for its command line (opening one takes 15-30 ms)."""
    if not _ready:
        with quiet_fds():
            client = p.connect(p.DIRECT)
        if client >= 0:
            _ready.append(client)


def connect(gui: bool = False) -> int:
    """A new physics client (DIRECT, or GUI when asked); returns its client id."""
    from snarpy.errors import SnarpyError

    if _ready:
        ahead = _ready.pop()
        if not gui:
            return ahead
        disconnect(ahead)  # a window was asked for: the one opened ahead has none
    if gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
        raise SnarpyError("--gui needs a display, and DISPLAY is not set")
    with quiet_fds():
        client = p.connect(p.GUI if gui else p.DIRECT)
    if client < 0:
        raise SnarpyError("pybullet could not open a physics client")
    return client


def disconnect(client: int) -> None:
    with quiet_fds(), contextlib.suppress(Exception):
        p.disconnect(physicsClientId=client)
