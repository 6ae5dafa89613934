"""The higher brain's timeline: each primitive act and each belief change, at robot time.

The launcher makes ``Timeline.observe`` an observer of the KL's acting system
(``kl.acting.add_observer``) and tells the timeline the robot time (robot seconds:
PMLb's sleeps in lockstep, the wall clock in realtime). An event is ``[t_ms, kind,
label]``: ``kind`` 0 a primitive act performed, 1 a belief asserted, 2 a belief
withdrawn; ``label`` indexes ``labels`` (``"straight"``, ``"shouldgo(straight)"``), so a
10-robot-minute avoid run (about 4800 acts and 4800 belief changes) is about 0.12 MB.

Past ``MAX_EVENTS`` events the timeline keeps counting (``acts``) but stops storing:
the page says how many it shows.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

MAX_EVENTS = 200_000
ACT, BELIEVED, DISBELIEVED = 0, 1, 2


class Timeline:
    """Events of the higher brain at robot time ``now()`` (seconds); thread-safe to read.

    ``beliefs`` are the beliefs asserted while acting and not withdrawn since, in the
    order first asserted; ``doing`` the primitive act being performed (or last done).
    """

    def __init__(self, now: Callable[[], float]) -> None:
        self.now = now
        self.labels: list[str] = []
        self._index: dict[str, int] = {}
        self.events: list[list[int]] = []
        self.acts = 0
        self.beliefs: dict[str, None] = {}
        self.doing: str | None = None
        self.lock = threading.Lock()

    def _add(self, kind: int, label: str) -> None:
        i = self._index.get(label)
        with self.lock:
            if i is None:
                i = self._index[label] = len(self.labels)
                self.labels.append(label)
            if len(self.events) < MAX_EVENTS:
                self.events.append([round(self.now() * 1000), kind, i])

    def act(self, label: str) -> None:
        """A primitive act began (``label``: its SNePSLOG text, e.g. ``straight``)."""
        self.acts += 1
        self.doing = label
        self._add(ACT, label)

    def believed(self, label: str) -> None:
        """A belief was asserted while acting (``label``: the proposition's text)."""
        self.beliefs[label] = None
        self._add(BELIEVED, label)

    def disbelieved(self, label: str) -> None:
        """A belief was withdrawn while acting."""
        if self.beliefs.pop(label, 1) is None:  # only what was believed changes anything
            self._add(DISBELIEVED, label)

    def observe(self, event: Any) -> None:
        """An acting observer: ``event`` is the KL's ``ActEvent`` (``what``: act, believe
        or disbelieve; ``term``, whose text is its ``str``). Only primitive acts count."""
        if event.what == "act":
            if event.primitive:
                self.act(str(event.term))
        elif event.what == "believe":
            self.believed(str(event.term))
        elif event.what == "disbelieve":
            self.disbelieved(str(event.term))

    def since(self, start: int) -> tuple[list[list[int]], list[str]]:
        """Events from number ``start`` on, and every label so far (for a live page)."""
        with self.lock:
            return self.events[start:], list(self.labels)

    def mind(self) -> dict[str, Any]:
        """What the KL believes about the robot now, and the act being performed."""
        return {"beliefs": list(self.beliefs), "doing": self.doing}

    def data(self) -> dict[str, Any]:
        """The page's timeline: labels, events and the count of primitive acts."""
        with self.lock:
            return {"labels": list(self.labels), "events": [list(e) for e in self.events],
                    "acts": self.acts}
