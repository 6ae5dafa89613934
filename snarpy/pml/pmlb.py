"""PMLb, the higher brain's side: the paper's ``basic-move-step``, ``ask-distance`` and
``tell-move``, spoken to the lower brain's PMLc over robotipc.

Each directive is a few robotipc messages, as in the paper (``MOVE``, translate, rotate;
``DISTANCEQ``, direction); the whole protocol is in ``snarpy/pml/directives.py``.
Sleeping is a directive too (``SLEEP``, seconds, answered ``OK``): in lockstep the lower brain
advances simulated time only then, so the higher brain's thinking costs no simulated
time; in realtime mode it answers after that much wall-clock time. A lockstep PMLb
(``lockstep=True``, as the launcher makes it for a lockstep run) does not wait for the OK:
it goes on thinking while the world moves and reads the OK with its next question, which
the lower brain answers only after the sleep (directives are carried out in order), so
every reading and the whole run are the same, and the two processes work at once.

The camera's questions are the paper's example of PMLc work: ``ask_shade`` (``SHADEQ``:
the closest shade of what the robot looks at) and ``ask_blob`` (``BLOBQ``, colour: where
that colour is in view), so a PMLa act can assert what the robot sees at the KL.

PMLa primitive acts call the module-level functions, which use the PMLb that the
launcher connected with ``connect``; a PMLb object can also be used directly.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable

from snarpy import robotipc
from snarpy.errors import SnarpyError
from snarpy.pml import directives

__all__ = [
    "PMLb",
    "PMLcError",
    "ask_blob",
    "ask_distance",
    "ask_distances",
    "ask_shade",
    "basic_move_step",
    "connect",
    "current",
    "disconnect",
    "tell_move",
]

STEP_SECONDS = 0.25  # the paper's basic-move-step: move, wait 0.25 s, (move again or stop)


class PMLcError(directives.DirectiveError):
    """The lower brain refused a directive (it answered ``ERROR ...``)."""


class PMLb:
    """The higher brain's link to the robot, over one robotipc bridge (agent 0)."""

    def __init__(self, bridge: robotipc.Bridge, step_seconds: float = STEP_SECONDS,
                 lockstep: bool = False) -> None:
        self.bridge = bridge
        self.step_seconds = step_seconds
        self.lockstep = lockstep  # sleeps are said, their OK read with what comes next
        self.slept = 0.0  # robot seconds this PMLb has slept: simulated time, in lockstep
        self._owed = 0  # SLEEPs said whose OK is still to be read (0 or 1)

    def _say(self, messages: list[str]) -> None:
        self.bridge.send_all(messages)

    def _ask(self, messages: list[str],
             while_waiting: Callable[[], None] | None = None) -> str:
        """Say ``messages`` and return the lower brain's reply; ``while_waiting()`` is
        called about five times a second until it comes (it may raise, to give up). The
        messages and the wait go to the bridge together (``Bridge.exchange``): with mqI,
        one hand-over to the helper instead of one round trip per message."""
        if self._owed:
            return self._replies(messages, 1)[0]  # the lower brain answers the sleep first
        wait = None if while_waiting is None else 0.2
        try:
            reply = self.bridge.exchange(messages, timeout=wait)
        except robotipc.ReceiveTimeout:
            reply = self._keep_waiting(while_waiting)
        return self._checked(reply)

    @staticmethod
    def _checked(reply: str) -> str:
        """``reply``, unless the lower brain refused the directive (``PMLcError``)."""
        refused = directives.refusal(reply)
        if refused is not None:
            raise PMLcError(f"the lower brain (PMLc) refused a directive: {refused}")
        return reply

    def _replies(self, messages: list[str], count: int) -> list[str]:
        """Say ``messages`` and return the ``count`` replies to them, after reading the OK
        of each sleep still owed: one hand-over to the bridge for them all."""
        owed, self._owed = self._owed, 0
        replies = [self._checked(reply) for reply in
                   self.bridge.receive_all(owed + count, sending=messages)]
        for reply in replies[:owed]:
            self._expect(directives.SLEEP, directives.OK, reply)
        return replies[owed:]

    def _keep_waiting(self, while_waiting: Callable[[], None]) -> str:
        while True:
            while_waiting()
            try:
                return self.bridge.receive(timeout=0.2)
            except robotipc.ReceiveTimeout:
                pass

    def _expect(self, directive: str, word: str, reply: str) -> None:
        if reply != word:
            raise directives.DirectiveError(f"{directive}: unexpected answer {reply!r}")

    def tell_move(self, translate: float, rotate: float) -> None:
        """Set the robot moving: both in [-1, 1], 1 = full speed forward / counter-clockwise."""
        self._say(directives.move(translate, rotate))

    def ask_distance(self, direction: str) -> float:
        """The smallest range reading in a sensor group ("front", "left-front", ...),
        in the robot's units (ROBOTS by default: one unit is the robot's diameter)."""
        return directives.read_distance(self._ask(directives.distanceq(direction)))

    def ask_distances(self, *directions: str) -> list[float]:
        """``ask_distance`` of each of ``directions``, asked together: the same DISTANCEQs
        and answers, in order, but one hand-over to the bridge for them all (so in
        lockstep the same readings; in realtime, readings of one tick)."""
        questions = [m for direction in directions for m in directives.distanceq(direction)]
        return [directives.read_distance(reply)
                for reply in self._replies(questions, len(directions))]

    def ask_shade(self) -> str:
        """The name of the dominant colour in the centre of the camera's view (red,
        orange, yellow, green, blue, purple, white, grey, black), or "none"."""
        return directives.read_shade(self._ask([directives.SHADEQ]))

    def ask_blob(self, colour: str) -> tuple[float, float] | None:
        """Where the largest object of ``colour`` is in view: (bearing in degrees from
        straight ahead, positive left; area, the fraction of the frame, 0..1), or None."""
        return directives.read_blob(self._ask(directives.blobq(colour)))

    def sleep(self, seconds: float, after: list[str] | None = None) -> None:
        """Let ``seconds`` of robot time pass (simulated in lockstep, wall clock in realtime);
        ``after``: the messages of a directive to say just before the SLEEP. In lockstep
        this returns at once, the OK owed (a sleep owed before is read first: one at a
        time); a refused sleep is raised by the next question or sleep."""
        messages = directives.sleep(seconds)
        said = [*(after or ()), *messages]
        if self.lockstep:
            if self._owed:
                self._replies(said, 0)
            else:
                self.bridge.post(said)  # a peer gone meanwhile is heard of next time
            self._owed = 1
        else:
            self._expect(directives.SLEEP, directives.OK, self._ask(said))
        self.slept += float(messages[1])

    def settle(self, timeout: float = 5.0) -> None:
        """Read the OK of a sleep still owed, so that the lower brain has slept it: when an
        act has failed and the run ends, the robot's time is then the time the KL slept.
        A lower brain that has gone, or does not answer within ``timeout`` wall seconds,
        is left to the launcher."""
        if self._owed:
            self._owed = 0
            with contextlib.suppress(robotipc.RobotIPCError):
                self.bridge.receive(timeout=timeout)

    def basic_move_step(self, translate: float, rotate: float) -> None:
        """The paper's basic-move-step: start moving, wait ``step_seconds`` (0.25 s): the
        same MOVE and SLEEP as ``tell_move`` then ``sleep``, handed to the bridge at once."""
        self.sleep(self.step_seconds, after=directives.move(translate, rotate))

    def stop(self) -> None:
        """Stop the robot's wheels."""
        self._say([directives.STOP])

    def pose(self, while_waiting: Callable[[], None] | None = None) -> tuple[float, float, float]:
        """The robot's pose: x and y in metres, heading in degrees (counter-clockwise).

        ``while_waiting`` as for a reply: the launcher's start-up handshake gives up
        through it when the lower brain dies or takes too long."""
        return directives.read_pose(self._ask([directives.POSEQ], while_waiting))

    def end(self) -> None:
        """Tell the lower brain to finish its run (it writes its outputs and answers BYE)."""
        self._expect(directives.END, directives.BYE, self._ask([directives.END]))


_current: PMLb | None = None


def connect(pmlb: PMLb) -> None:
    """Make ``pmlb`` the one the module-level functions (and so PMLa acts) use."""
    global _current
    _current = pmlb


def disconnect() -> None:
    """Forget the connected PMLb."""
    global _current
    _current = None


def current() -> PMLb:
    """The connected PMLb; a clear error when no robot is connected."""
    if _current is None:
        raise SnarpyError(
            "no robot is connected: PMLb acts (basic_move_step, ask_distance, tell_move) "
            "need the lower brain; run the agent with `snarpy run`"
        )
    return _current


def tell_move(translate: float, rotate: float) -> None:
    """``PMLb.tell_move`` on the connected robot."""
    current().tell_move(translate, rotate)


def ask_distance(direction: str) -> float:
    """``PMLb.ask_distance`` on the connected robot."""
    return current().ask_distance(direction)


def ask_distances(*directions: str) -> list[float]:
    """``PMLb.ask_distances`` on the connected robot (a stand-in PMLb with only
    ``ask_distance`` is asked one direction at a time)."""
    link = current()
    if not hasattr(link, "ask_distances"):
        return [link.ask_distance(direction) for direction in directions]
    return link.ask_distances(*directions)


def basic_move_step(translate: float, rotate: float) -> None:
    """``PMLb.basic_move_step`` on the connected robot."""
    current().basic_move_step(translate, rotate)


def ask_shade() -> str:
    """``PMLb.ask_shade`` on the connected robot."""
    return current().ask_shade()


def ask_blob(colour: str) -> tuple[float, float] | None:
    """``PMLb.ask_blob`` on the connected robot."""
    return current().ask_blob(colour)
