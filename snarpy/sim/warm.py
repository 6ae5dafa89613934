"""``python -m snarpy.sim.warm FD``: a warm process that forks lower brains.

A Python process that runs one run after another (``snarpy.launcher.run_agent`` in a
script of experiments, a notebook, the benchmarks, the tests) would start each run's
process B afresh: Python, numpy, pybullet and the SAL, 0.12-0.25 s a run here, while the
higher brain, loaded long since, waits. Its first such run starts this process instead
(``snarpy.launcher.warm``, the launcher's side), which loads all that once, opens a
physics client, and forks a process B for each run from itself. Each B is then what
``python -m snarpy.sim --args-on-stdin`` is (``snarpy.children.EarlyLower``'s): it reads
its command line from its stdin, which stays its gate, and runs. Its physics client is
its own copy of the one opened here (a DIRECT client lives in the process's memory;
this process never uses it), so it starts with an empty world as a fresh one would.

The launcher and this process talk over a Unix seqpacket socket (``FD``). A request is
one packet, ``{"cwd": DIR, "env": {...}, "label": [...]}`` (JSON; ``label``: the command
line B shows in ps, where setproctitle is installed) with two descriptors attached, B's
stdin (a pipe's read end) and its stderr; the reply is ``started PID``, and ``exit PID
STATUS`` follows when that B ends (STATUS as ``Popen``'s ``returncode``: negative for a
signal). Each B runs in the directory and with the environment of its request, in a
process group of its own, with nothing else of this process's open, and is sent SIGTERM
by the kernel should this process end first (it then ends its run cleanly, with its
outputs). This process ends when the socket does: its launcher closed it, or died.
"""

from __future__ import annotations

import contextlib
import json
import os
import selectors
import signal
import socket
import sys
from typing import Any

from snarpy.children import ARGS_ON_STDIN, live_out, name_process, settle
from snarpy.early import LAUNCHER_ENV

MAX_REQUEST = 1 << 20  # bytes: a request is mostly its environment


def serve(fd: int) -> None:
    """Load, then fork a lower brain for each request on the socket ``fd`` until it ends."""
    # A Ctrl-C is the launcher's to pass on, to each B: held back here for good. Each B
    # inherits the hold and unblocks it once settled, so one sent to it early comes then.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    from snarpy.sim.bullet import open_ahead
    from snarpy.sim.command import preload
    from snarpy.sim.picture import font

    preload()
    open_ahead()  # each B's physics client: its copy of this one
    for points in (7, 9, 10):  # and what every run's end needs, Pillow and its fonts
        font(points)
    with contextlib.suppress(ImportError):
        import setproctitle  # noqa: F401 - each B is named with it
    link = socket.socket(fileno=fd)
    selector = selectors.DefaultSelector()
    selector.register(link, selectors.EVENT_READ)
    running: dict[int, int] = {}  # pidfd -> pid
    while True:
        for key, _ in selector.select():
            if key.fileobj is link:
                if not _answer(link, selector, running):
                    return  # the launcher is done, or gone: each B gets its SIGTERM
            else:
                pid = running.pop(key.fd)
                selector.unregister(key.fd)
                os.close(key.fd)
                _, status = os.waitpid(pid, 0)
                _say(link, f"exit {pid} {os.waitstatus_to_exitcode(status)}")


def _answer(link: socket.socket, selector: selectors.BaseSelector,
            running: dict[int, int]) -> bool:
    """Fork the B the next request asks for and say its pid; False at the socket's end."""
    try:
        message, fds, _, _ = socket.recv_fds(link, MAX_REQUEST, 2)
    except ConnectionResetError:
        message, fds = b"", []
    if not message:
        for fd in fds:
            os.close(fd)
        return False
    try:
        request = json.loads(message)
        if len(fds) != 2:
            raise ValueError(f"expected stdin and stderr, got {len(fds)} descriptors")
        zygote = os.getpid()
        pid = os.fork()
        if pid == 0:
            live_out(lambda: _become_b(request, fds[0], fds[1], zygote))
    except (ValueError, OSError) as error:
        _say(link, f"failed {error}")
        return True
    finally:
        for fd in fds:
            os.close(fd)
    pidfd = os.pidfd_open(pid)
    selector.register(pidfd, selectors.EVENT_READ)
    running[pidfd] = pid
    _say(link, f"started {pid}")
    return True


def _become_b(request: dict[str, Any], stdin: int, stderr: int, zygote: int) -> int:
    """In a forked child: B, as its request says, reading its command line from stdin."""
    settle(stdin, stderr, zygote)
    os.chdir(request["cwd"])
    env = {k: v for k, v in request["env"].items() if k != LAUNCHER_ENV}
    os.environ.clear()
    os.environ.update(env)
    name_process(request["label"])
    from snarpy.sim.command import main

    return main([ARGS_ON_STDIN])


def _say(link: socket.socket, line: str) -> None:
    with contextlib.suppress(OSError):  # the launcher is gone: the next read says so
        link.send(line.encode())


if __name__ == "__main__":
    serve(int(sys.argv[1]))
