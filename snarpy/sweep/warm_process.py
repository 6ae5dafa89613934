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

from snarpy.children import live_out, settle

# What a run imports, whatever it runs: the launcher's side, then process B's.
PRELOAD = ("snarpy.cli", "snarpy.launcher", "snarpy.agents", "snarpy.kl", "snarpy.pml.pmla",
           "snarpy.pml.pmlb", "snarpy.view.watch", "snarpy.sim.command")


def _become_run(request: dict[str, Any], zygote: int) -> int:
    """In a forked child: become the run ``request`` asks for; its exit status. SIGINT,
    held back since before the fork (``serve``), comes once the child is settled."""
    err = os.open(request["stderr"], os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
    settle(None, err, zygote, on_parent_death=signal.SIGINT)
    os.chdir(request["cwd"])
    from snarpy import children, cli

    children.warm_lower = _lower_here
    children.name_process([sys.executable, "-m", "snarpy", *request["argv"]])
    return cli.main(request["argv"])


def _lower_here() -> int:
    """Process B, forked from a warm run: ``python -m snarpy.sim --args-on-stdin``."""
    from snarpy.children import ARGS_ON_STDIN
    from snarpy.sim.command import main

    return main([ARGS_ON_STDIN])


def serve() -> None:
    """Load, then fork a run for each request on stdin until stdin ends."""
    import importlib

    # A Ctrl-C is the sweep's to pass on: SIGINT is held back here, for good. Not ignored:
    # each run inherits the hold and Python's handler, and one sent to a run before it is
    # ready (before its fork returns, even) is then not lost but comes once it is.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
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
        # a run with no pidfd to wake us (an old kernel) is looked for every 50 ms
        polling = any(key < 0 for key in children)
        for key, _ in selector.select(0.05 if polling else None):
            if key.fd == 0:
                chunk = os.read(0, 65536)
                if not chunk:
                    return  # the worker is done, or gone: the runs get SIGINT
                pending += chunk
                while b"\n" in pending:
                    line, pending = pending.split(b"\n", 1)
                    _start(json.loads(line), selector, children)
            else:
                _reap(children.pop(key.fd), key.fd, selector)
        if polling:
            _reap_without_pidfds(children)


_PIDFDS = hasattr(os, "pidfd_open")


def _start(request: dict[str, Any], selector: selectors.BaseSelector,
           children: dict[int, int]) -> None:
    """Fork the run ``request`` asks for; tell the worker its pid."""
    zygote = os.getpid()
    pid = os.fork()
    if pid == 0:
        live_out(lambda: _become_run(request, zygote))
    key = -pid  # no pidfd: polled
    if _PIDFDS:
        with contextlib.suppress(OSError):
            key = os.pidfd_open(pid)
            selector.register(key, selectors.EVENT_READ)
    children[key] = pid
    os.write(1, f"started {pid}\n".encode())


def _reap(pid: int, key: int, selector: selectors.BaseSelector) -> None:
    """A run has ended (its pidfd ``key`` says so): collect it, tell the worker how."""
    selector.unregister(key)
    os.close(key)
    _, status = os.waitpid(pid, 0)
    os.write(1, f"exit {pid} {os.waitstatus_to_exitcode(status)}\n".encode())


def _reap_without_pidfds(children: dict[int, int]) -> None:
    """Runs with no pidfd to wake us (keys below 0): collect those that have ended."""
    for key, pid in list(children.items()):
        if key < 0:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                del children[key]
                os.write(1, f"exit {pid} {os.waitstatus_to_exitcode(status)}\n".encode())


if __name__ == "__main__":
    serve()
