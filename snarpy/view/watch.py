"""What a run is watched by: its replay recorder and, with ``--view``, its live feed."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from snarpy.view import replay
from snarpy.view.feed import Send, pipe_sender, read_pipe


class RunWatch:
    """The runner watchers a run needs: none, a ``Recorder`` for its replay page, or a
    ``Feed`` (a recorder that also sends) when ``send`` is given for a live view."""

    def __init__(self, replay: bool = True, send: Send | None = None) -> None:
        # numpy's, and only the lower brain's: the launcher's side (AgentWatch) needs neither
        from snarpy.view.feed import Feed
        from snarpy.view.record import Recorder

        self.replay = replay
        self.recorder = Recorder()
        self.watchers: list[Any] = []
        if send is not None:
            self.watchers.append(Feed(self.recorder, send))
        elif replay:
            self.watchers.append(self.recorder)

    def write(self, out_dir: str | Path, summary: dict[str, Any]) -> Path | None:
        """Write ``replay.html`` into ``out_dir`` (if this run makes one and it began);
        without one, an earlier run's page there is removed (it would not be this run's)."""
        page = Path(out_dir) / replay.NAME
        if not self.replay or self.recorder.scene is None:
            page.unlink(missing_ok=True)
            return None
        data = {**self.recorder.data(), "summary": summary}
        return replay.write_page(page, data)


@contextmanager
def watching(replay: bool = True, view: bool = False, port: int = 0,
             feed_fd: int | None = None, title: dict[str, Any] | None = None,
             say: Callable[[str], None] | None = None) -> Iterator[RunWatch]:
    """A ``RunWatch`` for one run of the brain runner, with its live view if asked.

    ``view``: serve the live page on loopback ``port`` (0: a free one) while the run goes,
    telling ``say`` its address; ``feed_fd``: instead send the frames down that pipe to the
    launcher's view (the lower brain of ``snarpy run --view``). ``title`` names the run on
    the live page (``{"brain": "Avoid"}``). The view is closed when the block ends.
    """
    live = None
    if view:
        from snarpy.view.live import LiveView

        live = LiveView(port=port, summary=title)
        address = live.start()
        if say is not None:
            say(f"live view: {address} (open it in a browser; it ends with the run)")
    try:
        if live is not None:
            yield RunWatch(replay, live.receive)
        elif feed_fd is not None:
            yield RunWatch(replay, pipe_sender(feed_fd))
        else:
            yield RunWatch(replay)
    finally:
        if live is not None:
            live.close()


# what a two-process run's page says when its higher brain cannot be watched
UNSEEN = ("the higher brain is a program of its own: its acts are not seen here "
          "(summary.json counts the directives it sent)")


class AgentWatch:
    """The launcher's side of a two-process run's pages (``snarpy run``).

    The lower brain records the frames and writes ``replay.html``; this keeps the higher
    brain's ``timeline`` once ``observe`` has made it an observer of the higher brain's
    acts, and puts it in the page at the end, with the final summary. With ``view`` it
    serves the live page, fed from a pipe (``feed_fd``, the end the lower brain inherits)
    and from the timeline.
    """

    def __init__(self, replay: bool = True, view: bool = False, port: int = 0,
                 title: dict[str, Any] | None = None,
                 say: Callable[[str], None] | None = None, unseen: str = UNSEEN) -> None:
        from snarpy.view.timeline import Timeline

        self.replay, self.unseen = replay, unseen
        self.timeline = Timeline(lambda: 0.0)
        self.observed = False
        self.live = None
        self.say = say
        self.feed_fd: int | None = None
        self._read_fd: int | None = None
        self._reader = None
        if view:  # aiohttp and the port are checked now; the server starts in started()
            from snarpy.view.live import LiveView

            self.live = LiveView(port=port, summary=title, unseen=unseen)
            self._read_fd, self.feed_fd = os.pipe()

    def observe(self, add_observer: Callable[[Callable[[Any], None]], Any]) -> None:
        """Keep the timeline of a higher brain's acts and beliefs, if it can be seen:
        ``add_observer(observer)`` makes ``observer`` see each of the KL's ``ActEvent``s
        and returns the clock of their robot time (seconds), or None if it cannot."""
        if not (self.replay or self.live is not None):
            return
        clock = add_observer(self.timeline.observe)
        if clock is not None:
            self.timeline.now = clock
            self.observed = True
            if self.live is not None:
                self.live.timeline, self.live.unseen = self.timeline, None

    def lower_args(self) -> list[str]:
        """What the lower brain's command line needs for this."""
        return [] if self.replay else ["--no-replay"]

    def started(self) -> None:
        """The lower brain has its end of the feed, and the run will go: serve the live
        page, say its address, and read our end of the feed into it."""
        if self.feed_fd is None:
            return
        os.close(self.feed_fd)
        self.feed_fd = None
        address = self.live.start()  # a taken port fails here, before the run begins
        if self.say is not None:
            self.say(f"live view: {address} (open it in a browser; it ends with the run)")
        self._reader = read_pipe(self._read_fd, self.live.receive)
        self._read_fd = None

    def write(self, out_dir: str | Path, summary: dict[str, Any]) -> Path | None:
        """Put the timeline and the final ``summary`` into the lower brain's page."""
        page = Path(out_dir) / replay.NAME
        if not self.replay or not page.is_file():
            return None
        if self.observed:
            return replay.add_timeline(page, self.timeline.data(), summary)
        return replay.add_timeline(page, None, summary, unseen=self.unseen)

    def close(self) -> None:
        """Stop the live view and its reader; close what is left of the pipe."""
        for fd in (self.feed_fd, self._read_fd):
            if fd is not None:
                os.close(fd)
        self.feed_fd = self._read_fd = None
        if self._reader is not None:
            self._reader.join(timeout=5)  # the writer has exited: its end is closed
        if self.live is not None:
            self.live.close()
