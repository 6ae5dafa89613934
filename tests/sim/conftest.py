"""Fixtures for the lower brain: a fresh pybullet world with a Pioneer in it, and a
scripted higher brain on an in-memory bridge for testing PMLc without queues."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import pytest

from snarpy import robotipc
from snarpy.sim.bullet import connect, disconnect
from snarpy.sim.robots.pioneer import Pioneer
from snarpy.sim.world import World, load_world


class Sim:
    """A world and a Pioneer, stepped by hand."""

    def __init__(self, world: World, robot: Pioneer) -> None:
        self.world, self.robot = world, robot

    def run(self, seconds: float) -> None:
        for _ in range(round(seconds / self.world.time_step)):
            self.world.step()
            self.robot.check_contact()
        self.robot.sense()


@pytest.fixture
def sim(tmp_path: Path):
    """``sim(world_text_or_name, **pioneer_options)`` builds a Sim; all are torn down."""
    clients = []

    def make(world: str, **options) -> Sim:
        if "\n" in world:
            path = tmp_path / "world.toml"
            path.write_text(world)
            world = str(path)
        client = connect()
        clients.append(client)
        w = World(load_world(world), client)
        return Sim(w, Pioneer(w, **options))

    yield make
    for client in clients:
        disconnect(client)


class ScriptedHigherBrain(robotipc.Bridge):
    """Plays a list of messages to PMLc the way PMLb does: after a SLEEP it sends nothing
    more until the OK (or an ERROR) has come back. Replies collect in ``replies``. When
    the script is done, the higher brain is gone (``PeerGone``)."""

    def __init__(self, script: list[str]) -> None:
        self.script = deque(script)
        self.released: deque[str] = deque()
        self.replies: list[str] = []
        self.awaiting_ok = False
        self._release()

    def _release(self) -> None:
        while self.script and not self.awaiting_ok:
            message = self.script.popleft()
            self.released.append(message)
            if message == "SLEEP" and self.script:
                self.released.append(self.script.popleft())
                self.awaiting_ok = True

    # the Bridge operations PMLc uses (the others are the Bridge's own, over these)
    def send(self, message: str) -> None:
        self.replies.append(message)
        if self.awaiting_ok and (message == "OK" or message.startswith("ERROR")):
            self.awaiting_ok = False
            self._release()

    def receive(self, timeout: float | None = None) -> str:
        if self.released:
            return self.released.popleft()
        if not self.script and not self.awaiting_ok:
            raise robotipc.PeerGone("the scripted higher brain is done")
        if timeout is None:
            raise AssertionError("PMLc would block forever waiting for a message")
        raise robotipc.ReceiveTimeout("nothing yet")

    def query(self, timeout: float | None = None) -> bool:
        if not self.released and not self.script and not self.awaiting_ok:
            raise robotipc.PeerGone("the scripted higher brain is done")
        return bool(self.released)

    def shutdown(self) -> None:
        pass


@pytest.fixture
def scripted_higher_brain():
    return ScriptedHigherBrain
