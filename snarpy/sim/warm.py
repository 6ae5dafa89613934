"""``python -m snarpy.sim.warm FD``: a warm process that forks lower brains.

A Python process that runs one run after another (``snarpy.launcher.run_agent`` in a
script of experiments, a notebook, the benchmarks, the tests) would start each run's
process B afresh: Python, numpy, pybullet and the SAL, 0.12-0.25 s a run here, while the
higher brain, loaded long since, waits. Its first such run starts this process too
(``snarpy.launcher.warm``, the launcher's side), which loads all that once, with Pillow
and the picture's fonts, opens a physics client, and then forks a process B for each
later run. Each B is what ``python -m snarpy.sim --args-on-stdin`` is
(``snarpy.children.EarlyLower``'s): it reads its command line from its stdin, which
stays its gate, and runs. Its physics client is its own copy of the one opened here (a
DIRECT client lives in the process's memory; this process never uses it), so it starts
with an empty world as a fresh one would.

The launcher and this process talk over a Unix seqpacket socket (``FD``), a packet a
message. This process says ``ready`` once it has loaded. A request is ``{"cwd": DIR,
"env": {...}, "label": [...], "umask": N, "cpus": [...], "nice": N, "rlimits": {NAME:
[SOFT, HARD]}}``
(JSON; ``label``: the command line B shows in ps, where setproctitle is installed) with
two descriptors attached, B's stdin (a pipe's read end) and its stderr; the reply is
``started PID`` with a pidfd for B attached (none on kernels without pidfds), or
``failed WHY``; ``exit PID STATUS`` follows when that B ends (STATUS as ``Popen``'s
``returncode``: negative for a signal). Each B runs with the directory, environment,
umask, CPUs, niceness and resource limits of its request, in a process group of its own,
with nothing else of this process's open, and is sent SIGTERM by the kernel should this
process end first (it then ends its run cleanly, with its outputs). This process ends
when the socket does: its launcher closed it, or died.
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
    """Load, say ``ready``, then fork a lower brain for each request on the socket ``fd``
    until it ends."""
    # A Ctrl-C is the launcher's to pass on, to each B: held back here for good. Each B
    # inherits the hold and unblocks it once settled, so one sent to it early comes then.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    # SIGTERM ends it, at once (the launcher may have started it with stops held)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGTERM})
    from snarpy.sim.bullet import open_ahead
    from snarpy.sim.command import preload
    from snarpy.sim.picture import font

    preload()
    open_ahead()  # each B's physics client: its copy of this one
    for points in (7, 9, 10):  # and what every run's end needs, Pillow and its fonts
        font(points)
    with contextlib.suppress(ImportError):
        import setproctitle

        setproctitle.getproctitle()  # it must see the environment as it was at the start
    os.chdir("/")  # (each B goes where its run is: this one holds no directory busy)
    link = socket.socket(fileno=fd)
    selector = selectors.DefaultSelector()
    selector.register(link, selectors.EVENT_READ)
    running: dict[int, int] = {}  # pidfd (or minus the pid, where there is none) -> pid
    _say(link, "ready")
    while True:
        polling = any(key < 0 for key in running)  # no pidfd to wake us: look every 50 ms
        for key, _ in selector.select(0.05 if polling else None):
            if key.fileobj is link:
                if not _answer(link, selector, running):
                    return  # the launcher is done, or gone: each B gets its SIGTERM
            else:
                selector.unregister(key.fd)
                os.close(key.fd)
                _collect(link, running.pop(key.fd), 0)
        for key in [key for key in running if key < 0]:
            if _collect(link, running[key], os.WNOHANG):
                del running[key]


def _collect(link: socket.socket, pid: int, flags: int) -> bool:
    """Collect B ``pid`` if it has ended and tell the launcher how; whether it had."""
    done, status = os.waitpid(pid, flags)
    if done != pid:
        return False
    _say(link, f"exit {pid} {os.waitstatus_to_exitcode(status)}")
    return True


def _answer(link: socket.socket, selector: selectors.BaseSelector,
            running: dict[int, int]) -> bool:
    """Fork the B the next request asks for; say its pid, with a pidfd for it where
    there are pidfds. False at the socket's end."""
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
    # its caller's CPUs, set here before the launcher hears of it (and may place it)
    with contextlib.suppress(OSError, AttributeError, KeyError):
        os.sched_setaffinity(pid, request["cpus"])
    try:
        pidfd = os.pidfd_open(pid)
    except (OSError, AttributeError):  # an old kernel: looked for (``serve``)
        running[-pid] = pid
        _say(link, f"started {pid}")
        return True
    selector.register(pidfd, selectors.EVENT_READ)
    running[pidfd] = pid
    _say(link, f"started {pid}", pidfd)  # the launcher's own, to signal and watch B by
    return True


_START_PATH = sys.path[0] if sys.path else None  # python -m puts the start directory first


def _become_b(request: dict[str, Any], stdin: int, stderr: int, zygote: int) -> int:
    """In a forked child: B, as its request says (its directory and environment, and
    the launcher's umask, niceness and resource limits), reading its command line from
    stdin."""
    settle(stdin, stderr, zygote)
    name_process(request["label"])  # (setproctitle needs the environment as it started)
    os.chdir(request["cwd"])
    if sys.path and sys.path[0] == _START_PATH:
        sys.path[0] = request["cwd"]  # as `python -m` started there would have it
    env = {k: v for k, v in request["env"].items() if k != LAUNCHER_ENV}
    os.environ.clear()
    os.environ.update(env)
    _limits(request)
    from snarpy.sim.command import main

    return main([ARGS_ON_STDIN])


def _limits(request: dict[str, Any]) -> None:
    """The launcher's umask, niceness and resource limits, where they can be had (a
    limit raised above this process's hard limit cannot: it stays as it is; its CPUs
    are set by ``_answer``)."""
    import resource

    os.umask(request["umask"])
    with contextlib.suppress(OSError):
        os.nice(request["nice"] - os.nice(0))
    for name, (soft, hard) in request["rlimits"].items():
        with contextlib.suppress(ValueError, OSError, AttributeError):
            resource.setrlimit(getattr(resource, name), (soft, hard))


def _say(link: socket.socket, line: str, fd: int | None = None) -> None:
    with contextlib.suppress(OSError):  # the launcher is gone: the next read says so
        socket.send_fds(link, [line.encode()], [] if fd is None else [fd])


if __name__ == "__main__":
    serve(int(sys.argv[1]))
    os._exit(0)  # its work is done: no teardown to wait for
