"""``--view``: a run's page, live, served on loopback while the run goes.

A ``LiveView`` runs an aiohttp server on its own thread and event loop. ``/`` is the
replay page in live mode; ``/events`` a server-sent event stream that sends each page,
at most ``rate`` times a wall-clock second, what is new since it last sent: frames,
collisions, the higher brain's timeline events and its current beliefs and act. A page
that connects late gets everything so far in its first message.

The run only hands the view data (``receive``, and a ``Timeline`` it keeps filling): the
view never waits for a page, so a page that is slow, closed or never opened does not
slow the run. ``close`` ends every stream, stops the server and joins its thread: no
port and no thread outlive the run.
"""

from __future__ import annotations

import asyncio
import json
import threading
import time
from typing import TYPE_CHECKING, Any

from snarpy.errors import SnarpyError
from snarpy.options import check_port
from snarpy.view import replay
from snarpy.view.record import COLUMNS

if TYPE_CHECKING:
    from snarpy.view.timeline import Timeline

INSTALL = "pip install 'snarpy[view]'"
RATE = 10.0  # updates a wall-clock second, at most
SCENE_WAIT_S = 30.0  # a page asked for before the lower brain said what it draws
FAREWELL_S = 1.0  # how long a closing view waits for its pages to get the end


def _require_aiohttp():
    try:
        from aiohttp import web
    except ImportError:
        raise SnarpyError(f"--view needs aiohttp: {INSTALL}") from None
    return web


class _Store:
    """What the run has sent so far, appended by the run's threads, read by the pages'."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.scene: dict[str, Any] | None = None
        self.columns: dict[str, list[int]] = {name: [] for name in (*COLUMNS, "r")}
        self.contacts: list[list[float]] = []
        self.ended = False

    def add(self, message: dict[str, Any]) -> None:
        with self.lock:
            if "scene" in message:
                self.scene = message["scene"]
            for name, values in message.get("frames", {}).items():
                self.columns[name].extend(values)
            self.contacts.extend(message.get("contacts", ()))
            if message.get("ended"):
                self.ended = True

    def since(self, rows: int, contacts: int) -> tuple[dict[str, list[int]], list, bool]:
        with self.lock:
            beams = len(self.scene["robot"]["beams"]) if self.scene else 0
            frames = {name: self.columns[name][rows:] for name in COLUMNS}
            frames["r"] = self.columns["r"][rows * beams:]
            return frames, self.contacts[contacts:], self.ended


class LiveView:
    """The live page's server on ``host`` (loopback) and ``port`` (0: any free one)."""

    def __init__(self, host: str = "127.0.0.1", port: int = 0, rate: float = RATE,
                 summary: dict[str, Any] | None = None, unseen: str | None = None) -> None:
        self.web = _require_aiohttp()
        port = check_port(port, "--view-port")
        self.host, self.port, self.period = host, port, 1.0 / rate
        self.summary = dict(summary or {})
        self.unseen = unseen  # why the page has no timeline (None: it has one, or no brain)
        self.store = _Store()
        self.timeline: Timeline | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._runner = None
        self._closing: asyncio.Event | None = None
        self._streams = 0  # pages connected now

    # -- what the run calls -----------------------------------------------------------
    def receive(self, message: dict[str, Any]) -> None:
        """Take a message of the run's feed (``feed.Feed``): scene, frames, ended."""
        self.store.add(message)

    def start(self) -> str:
        """Start serving; return the page's address (``http://127.0.0.1:PORT/``)."""
        started = threading.Event()
        failure: list[BaseException] = []

        def serve() -> None:
            loop = self._loop = asyncio.new_event_loop()
            try:
                loop.run_until_complete(self._open())
            except BaseException as error:  # e.g. the port is taken: say so to start()
                failure.append(error)
                started.set()
                loop.close()
                return
            started.set()
            loop.run_forever()
            loop.run_until_complete(self._shut())
            loop.close()

        self._thread = threading.Thread(target=serve, name="snarpy-view", daemon=True)
        self._thread.start()
        started.wait()
        if failure:
            self._thread.join()
            raise SnarpyError(f"--view: cannot serve on {self.host}:{self.port}: {failure[0]}")
        return self.url

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}/"

    def close(self) -> None:
        """End the pages' streams, stop the server and its thread (idempotent)."""
        self.store.add({"ended": True})
        if self._thread is None:
            return
        deadline = time.monotonic() + FAREWELL_S
        while self._streams and time.monotonic() < deadline:
            time.sleep(0.02)  # let each page get the final state and the end of its stream
        if self._loop is not None and self._thread.is_alive():
            self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join()
        self._thread = None

    # -- the server, on its own loop --------------------------------------------------
    async def _open(self) -> None:
        web = self.web
        app = web.Application()
        app.router.add_get("/", self._page)
        app.router.add_get("/events", self._events)
        self._closing = asyncio.Event()
        # handlers still running at cleanup are cancelled after a second, not sixty
        self._runner = web.AppRunner(app, shutdown_timeout=1.0, handle_signals=False)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.host, self.port)
        await site.start()
        self.port = self._runner.addresses[0][1]

    async def _shut(self) -> None:
        self._closing.set()
        await self._runner.cleanup()

    async def _page(self, request):
        waited = 0.0
        while self.store.scene is None and waited < SCENE_WAIT_S:
            await asyncio.sleep(0.05)
            waited += 0.05
        if self.store.scene is None:
            raise self.web.HTTPServiceUnavailable(text="the run has not started drawing yet")
        data = {**self.store.scene, "summary": self.summary}
        if self.unseen is not None:
            data["unseen"] = self.unseen
        return self.web.Response(text=replay.render(data, mode="live"), content_type="text/html")

    async def _events(self, request):
        response = self.web.StreamResponse(headers={
            "Content-Type": "text/event-stream", "Cache-Control": "no-cache"})
        await response.prepare(request)
        self._streams += 1
        try:
            await self._stream(response)
        except ConnectionError:
            pass  # the page went away: the run goes on
        finally:
            self._streams -= 1
        return response

    async def _stream(self, response) -> None:
        rows = contacts = events = 0
        while not self._closing.is_set():
            frames, new_contacts, ended = self.store.since(rows, contacts)
            message: dict[str, Any] = {"frames": frames, "contacts": new_contacts,
                                       "ended": ended}
            rows += len(frames["t"])
            contacts += len(new_contacts)
            new_events: list = []
            if self.timeline is not None:
                new_events, labels = self.timeline.since(events)
                events += len(new_events)
                message.update(events=new_events, labels=labels, acts=self.timeline.acts,
                               mind=self.timeline.mind())
            if frames["t"] or new_contacts or new_events or ended:
                await response.write(f"data: {json.dumps(message)}\n\n".encode())
            if ended:
                await response.write(b"event: end\ndata: {}\n\n")
                return
            await asyncio.sleep(self.period)
