"""Where a sweep's runs run: Dask distributed workers, local or on other machines.

By default a ``LocalCluster`` of N workers, threads in the sweep's own process: a run is a
process of its own (``snarpy run``), so a worker only starts it and waits, and worker
processes would add nothing but their start-up (about 1.5 s of Dask importing itself in
each, and half a second to close, against 0.05 s for threads: most of a local sweep's
fixed cost). Given ``--scheduler tcp://host:8786`` the sweep is a client of a cluster
started with Dask's own ``dask scheduler`` and ``dask worker`` commands (worker processes,
on any machine), and leaves it running.
Either way the runs are the same: ``snarpy.sweep.task.run_one`` on some worker.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from snarpy.errors import SnarpyError
from snarpy.sweep import task
from snarpy.sweep.plan import Run

INSTALL = "pip install 'snarpy[sweep]'"
CONNECT_TIMEOUT_S = 10  # Dask retries a refused connection until then


def distributed() -> Any:
    """The ``distributed`` module, or a one-line error saying how to install it."""
    try:
        import distributed
    except ImportError:
        raise SnarpyError(f"sweeps run on Dask distributed, which is not installed: {INSTALL}"
                          ) from None
    return distributed


@contextlib.contextmanager
def connect(workers: int | None = None, scheduler: str | None = None) -> Iterator[Any]:
    """A Dask ``Client``: of the cluster at ``scheduler``, or of a new local cluster of
    ``workers`` (default: one per core) that is gone when the block ends."""
    dd = distributed()
    if scheduler:
        try:
            client = dd.Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as error:
            raise SnarpyError(f"--scheduler {scheduler}: no Dask scheduler answered: {error}"
                              ) from None
        with client:
            yield client
        return
    count = workers or os.cpu_count() or 1
    if count < 1:
        raise SnarpyError(f"--workers must be at least 1, not {count}")
    # Threads get no signal (Python gives them all to the main thread): a Ctrl-C is the
    # sweep's, which then stops the runs (``execute``).
    cluster = dd.LocalCluster(n_workers=count, threads_per_worker=1, processes=False,
                              dashboard_address=None, memory_limit=0,
                              silence_logs=logging.ERROR)
    try:
        with dd.Client(cluster) as client:
            yield client
    finally:
        cluster.close()


def execute(client: Any, runs: Sequence[Run], sweep: str,
            on_row: Callable[[dict[str, Any]], None]) -> None:
    """Do ``runs`` on the client's workers, calling ``on_row`` as each one ends.

    On Ctrl-C every worker interrupts its runs of this sweep and starts no more; the
    interrupted runs' rows still arrive, then KeyboardInterrupt goes on up.
    """
    dd = distributed()
    futures = {client.submit(task.run_one, run, sweep, key=f"snarpy-{sweep}-{n}", pure=False):
               run for n, run in enumerate(runs)}
    try:
        for future in dd.as_completed(list(futures)):
            _deliver(future, futures.pop(future), on_row)
    except KeyboardInterrupt:
        client.run(task.stop_runs, sweep)
        # each interrupted run ends both its brains (the launcher bounds that itself)
        with contextlib.suppress(TimeoutError):
            dd.wait(list(futures), timeout=task.END_TIMEOUT_S)
        for future in [f for f in futures if f.done()]:
            _deliver(future, futures.pop(future), on_row)
        raise


def _deliver(future: Any, run: Run, on_row: Callable[[dict[str, Any]], None]) -> None:
    """Hand on a run's row; a task Dask itself lost (its worker died) is a failed row."""
    try:
        result = future.result()
    except BaseException as error:  # KilledWorker, CancelledError: Dask's, not the run's
        if isinstance(error, KeyboardInterrupt):
            raise
        result = task.row(run, None, f"failed: {type(error).__name__}: {error}")
    if result is not None:
        on_row(result)
