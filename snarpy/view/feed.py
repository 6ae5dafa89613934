"""The live view's feed: a run's frames, sent as the run goes, at a bounded rate.

A ``Feed`` is a runner watcher wrapped round the run's ``Recorder``: it records as the
recorder does and, at most ``rate`` times a wall-clock second, sends what was recorded
since it last sent (``{"scene": ...}`` first, then ``{"frames": ..., "contacts": ...}``,
then ``{"ended": true}``). It costs the run one slice of the recorder's lists per send,
and nothing at the ticks in between.

Where the view is in the same process (``snarpy brain --view``) ``send`` is the view's
``receive``. A two-process run's lower brain writes the messages as JSON lines to a pipe
(``pipe_sender``) that the launcher reads on a thread (``read_pipe``) into its view.
"""

from __future__ import annotations

import json
import os
import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from snarpy.view.record import Recorder

Send = Callable[[dict[str, Any]], None]


class Feed:
    """Records with ``recorder`` and sends the news through ``send`` (see module)."""

    def __init__(self, recorder: Recorder, send: Send, rate: float = 10.0) -> None:
        self.recorder, self.send, self.period = recorder, send, 1.0 / rate
        self._rows = self._contacts = 0
        self._sent_at = 0.0

    def start(self, world: Any, robot: Any) -> None:
        self.recorder.start(world, robot)
        self.send({"scene": self.recorder.scene})

    def tick(self, t: float, robot: Any) -> None:
        self.recorder.tick(t, robot)
        if time.monotonic() - self._sent_at >= self.period:
            self._flush()

    def end(self, t: float, robot: Any) -> None:
        self.recorder.end(t, robot)
        self._flush()
        self.send({"ended": True})

    def _flush(self) -> None:
        frames = self.recorder.frames.since(self._rows)
        contacts = self.recorder.contacts[self._contacts:]
        self._rows += len(frames["t"])
        self._contacts += len(contacts)
        self._sent_at = time.monotonic()
        self.send({"frames": frames, "contacts": contacts})


def pipe_sender(fd: int) -> Send:
    """A ``send`` that writes JSON lines to the pipe ``fd``; if the reader has gone, the
    feed falls silent and the run goes on."""
    out = os.fdopen(fd, "w", encoding="utf-8")
    gone = False

    def send(message: dict[str, Any]) -> None:
        nonlocal gone
        if gone:
            return
        try:
            out.write(json.dumps(message, separators=(",", ":")) + "\n")
            out.flush()
        except (BrokenPipeError, OSError):
            gone = True

    return send


def read_pipe(fd: int, receive: Send) -> threading.Thread:
    """Read a feed's JSON lines from pipe ``fd`` into ``receive`` on a thread (returned,
    started) until the writer closes it."""

    def read() -> None:
        with os.fdopen(fd, "r", encoding="utf-8") as pipe:
            for line in pipe:
                try:
                    receive(json.loads(line))
                except ValueError:
                    continue  # a line cut short by a dying writer: the view can do without

    thread = threading.Thread(target=read, name="snarpy-view-feed", daemon=True)
    thread.start()
    return thread
