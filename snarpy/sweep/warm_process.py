"""The warm process of a sweep's worker (``python -m snarpy.sweep.warm_process``): it
loads what every run imports, then forks a run for each request on its stdin, as
``snarpy.sweep.warm`` (the worker's side) describes."""

from __future__ import annotations

import contextlib
import json
import os
import selectors
import signal
import sys
from typing import Any

from snarpy.children import child_preexec

# What a run imports, whatever it runs: the launcher's side, then process B's.
PRELOAD = ("snarpy.cli", "snarpy.launcher", "snarpy.agents", "snarpy.kl", "snarpy.pml.pmla",
           "snarpy.pml.pmlb", "snarpy.view.watch", "snarpy.sim.command")


def _child(request: dict[str, Any], zygote: int) -> None:
    """In a forked child: become the run ``request`` asks for, then exit."""
    status = 1
    try:
        os.setpgid(0, 0)  # Ctrl-C at a terminal is the sweep's, which passes it on
        err = os.open(request["stderr"], os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
        null = os.open(os.devnull, os.O_RDWR)
        os.dup2(null, 0)
        os.dup2(null, 1)
        os.dup2(err, 2)
        os.closerange(3, os.sysconf("SC_OPEN_MAX"))
        for sig in (signal.SIGTERM, signal.SIGCHLD, signal.SIGPIPE):
            signal.signal(sig, signal.SIG_DFL)
        child_preexec(zygote, on_parent_death=signal.SIGINT)()
        signal.signal(signal.SIGINT, signal.default_int_handler)
        os.chdir(request["cwd"])
        from snarpy import children, cli

        children.warm_lower = _lower_here
        children.name_process([sys.executable, "-m", "snarpy", *request["argv"]])
        status = cli.main(request["argv"])
    except SystemExit as stop:
        status = stop.code if isinstance(stop.code, int) else 1
    except BaseException:  # noqa: BLE001 - whatever it was, it is this run's, told
        import traceback

        traceback.print_exc()
    finally:
        from snarpy.children import exit_now

        exit_now(status)


def _lower_here() -> int:
    """Process B, forked from a warm run: ``python -m snarpy.sim --args-on-stdin``."""
    from snarpy.children import ARGS_ON_STDIN
    from snarpy.sim.command import main

    return main([ARGS_ON_STDIN])


def serve() -> None:
    """Load, then fork a run for each request on stdin until stdin ends."""
    import importlib

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a Ctrl-C is the sweep's to pass on
    for name in PRELOAD:
        importlib.import_module(name)
    with contextlib.suppress(ImportError):
        import setproctitle  # noqa: F401 - each run's processes are named with it
    from snarpy.sim.command import preload

    preload()
    selector = selectors.DefaultSelector()
    selector.register(0, selectors.EVENT_READ)
    pending, children = b"", {}
    while True:
        for key, _ in selector.select():
            if key.fd == 0:
                chunk = os.read(0, 65536)
                if not chunk:
                    return  # the worker is done, or gone: the runs get SIGINT
                pending += chunk
                while b"\n" in pending:
                    line, pending = pending.split(b"\n", 1)
                    zygote = os.getpid()
                    pid = os.fork()
                    if pid == 0:
                        _child(json.loads(line), zygote)
                    fd = os.pidfd_open(pid)
                    children[fd] = pid
                    selector.register(fd, selectors.EVENT_READ)
                    os.write(1, f"started {pid}\n".encode())
            else:
                pid = children.pop(key.fd)
                selector.unregister(key.fd)
                os.close(key.fd)
                _, status = os.waitpid(pid, 0)
                os.write(1, f"exit {pid} {os.waitstatus_to_exitcode(status)}\n".encode())


if __name__ == "__main__":
    serve()
