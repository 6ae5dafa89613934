"""The directive protocol: what PMLb (the higher brain) says to PMLc (the lower brain).

This page is the whole protocol. With the bridge protocol (``mqi/PROTOCOL.md``: how a
brain talks to its mqI helper) it is all a higher brain in another language needs.

Each item below is **one robotipc message** (a string), as in the paper: ``MOVE`` is one
message, the translate speed the next, the rotate speed the one after. The higher brain is
agent 0 and the lower brain (``brains/PMLc.py``) agent 1 of the same bridge. Numbers are
written as decimal text that a ``strtod`` reads (``0.5``, ``-0.3``, ``1e-3``); the lower
brain writes them as Python's ``repr`` of a float (the shortest text that reads back as the
same double), so a client that parses them with ``strtod`` or ``read-from-string`` gets the
exact value.

Directives (higher to lower), and their replies (lower to higher)::

    DISTANCEQ, <group>        reply: <distance>, the smallest reading over the sensors of
                              robot.range[<group>] ("front", "left-front", "right-front",
                              "left", "right", "back", "all", ...), in the robot's units
                              (ROBOTS: one unit is the robot's diameter).
    MOVE, <translate>, <rot>  robot.move(translate, rotate): fractions of full speed,
                              1 = full forward / fastest counter-clockwise turn, -1 the
                              reverse; values outside [-1, 1] are clipped by the robot.
                              No reply (as in the paper). The motion holds until the next.
    STOP                      robot.move(0, 0). No reply.
    SLEEP, <seconds>          let <seconds> (>= 0) of robot time pass, then reply OK.
                              In lockstep (the default) this is the only way simulated
                              time passes, so a seeded run repeats exactly; in realtime it
                              is wall-clock time. One sleep at a time. In lockstep what
                              comes during a sleep is carried out after it, in order, so
                              a higher brain may say what it does next (its next
                              question) without waiting for the OK, and think while the
                              world moves; in realtime it is answered at once.
    POSEQ                     reply: "<x> <y> <heading>", metres and degrees
                              (counter-clockwise from +x).
    SHADEQ                    reply: the name of the dominant colour in the centre of the
                              camera's view (red, orange, yellow, green, blue, purple,
                              white, grey, black), or none when no object fills enough
                              of it. The paper's "closest shade of the object the robot
                              is looking at".
    BLOBQ, <colour>           reply: "<bearing> <area>" of the largest object of that
                              colour in view (bearing in degrees from straight ahead,
                              positive to the left; area the fraction of the frame it
                              covers, 0..1), or none when nothing of that colour is seen.
    END                       reply BYE; the lower brain ends the run and writes its
                              outputs (``"ended": "END"`` in its summary).

A directive the lower brain cannot carry out (an unknown word, sensor group or colour, a
speed that is not a finite number, a negative sleep) is answered with one message
``ERROR <what>`` instead of its reply, and the lower brain goes on. A MOVE or STOP has no
reply, so their ``ERROR`` reaches the higher brain at its next receive.

How a run ends: the higher brain sends END (and waits for BYE); or the lower brain reaches
the run's ``--duration`` and ends by itself, shutting its side of the bridge, so the higher
brain's next receive reports that its peer is gone (then it must exit); or either side
dies, and the other sees its peer gone. A lower brain waiting for directives while its
world is frozen may also give up after ``idle_timeout`` wall seconds without one.

Example (``>`` higher to lower, ``<`` lower to higher; each line one message)::

    > DISTANCEQ
    > front
    < 2.3140625
    > MOVE
    > 0.5
    > 0.0
    > SLEEP
    > 0.25
    < OK
    > DISTANCEQ
    > sideways
    < ERROR unknown sensor group 'sideways' (known: all, back, ...)
    > SHADEQ
    < red
    > BLOBQ
    > green
    < 21.5 0.0302734375
    > END
    < BYE

This module names every word once and encodes and decodes each directive once: PMLb
(``snarpy.pml.pmlb``) speaks through ``move``, ``sleep``, ... and the reply readers;
PMLc reads through ``Endpoint``, the lower brain's side of the bridge.
"""

from __future__ import annotations

import contextlib
import math
import sys
import time
from collections import Counter, deque
from collections.abc import Callable, Mapping
from typing import Any

from snarpy import robotipc
from snarpy.errors import SnarpyError
from snarpy.options import local_only

DISTANCEQ, MOVE, STOP, SLEEP, POSEQ, END = "DISTANCEQ", "MOVE", "STOP", "SLEEP", "POSEQ", "END"
SHADEQ, BLOBQ = "SHADEQ", "BLOBQ"
OK, BYE, ERROR, NONE = "OK", "BYE", "ERROR", "none"
#: How many argument messages follow each directive word.
ARGUMENTS = {DISTANCEQ: 1, MOVE: 2, STOP: 0, SLEEP: 1, POSEQ: 0, END: 0, SHADEQ: 0, BLOBQ: 1}
#: How many messages PMLc takes off the bridge at once, at most: a directive and what came
#: with it, up to the most PMLb sends together (three DISTANCEQs of two messages each:
#: six; basic-move-step's MOVE and SLEEP are five). More would rarely find anything, and
#: each one that finds nothing is one more reply line to read.
READ_AHEAD = 6
#: Prefetches in a row that find nothing before PMLc stops asking: its peer waits for each
#: sleep's OK before it says what comes next (``Endpoint.prefetch``).
PREFETCH_MISSES = 3
#: How long a lockstep PMLc on CPUs of its own (``snarpy.placement``) polls its bridge
#: before it blocks, waiting for the higher brain (``Bridge.poll``): longer than an avoid
#: step's wait for the KL's next move (0.2-0.5 ms), short enough that a slow peer costs
#: little CPU for nothing.
POLL_S = 0.001


class DirectiveError(SnarpyError):
    """A directive or a reply that does not follow this protocol."""


# -- values: checked here and only here, on both sides of the bridge ----------------------


def speeds(translate: object, rotate: object) -> tuple[float, float]:
    """MOVE's two speeds as floats: any finite numbers (or their text); the robot clips
    them to [-1, 1]."""
    try:
        both = float(translate), float(rotate)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        both = math.nan, math.nan
    if isinstance(translate, bool) or isinstance(rotate, bool) or not all(
            math.isfinite(v) for v in both):
        raise DirectiveError(f"MOVE needs two finite numbers, got {translate!r} {rotate!r}")
    return both


def seconds(value: object) -> float:
    """A SLEEP length in seconds: a finite number >= 0 (or its text)."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        number = math.nan
    if isinstance(value, bool) or not 0 <= number < math.inf:
        raise DirectiveError(f"SLEEP needs a number of seconds >= 0, got {value!r}")
    return number


# -- the higher brain's side: each directive as its messages -----------------------------


def move(translate: float, rotate: float) -> list[str]:
    """``MOVE``: both speeds in [-1, 1] (clipped by the robot), finite."""
    return [MOVE, *(str(v) for v in speeds(translate, rotate))]


def distanceq(group: str) -> list[str]:
    """``DISTANCEQ``: the nearest reading in sensor group ``group``."""
    if not isinstance(group, str) or not group:
        raise DirectiveError(f"DISTANCEQ needs a sensor group's name, got {group!r}")
    return [DISTANCEQ, group]


def sleep(length: float) -> list[str]:
    """``SLEEP``: let ``length`` seconds (>= 0) of robot time pass."""
    return [SLEEP, repr(seconds(length))]


def blobq(colour: str) -> list[str]:
    """``BLOBQ``: where the largest object of ``colour`` (a palette name) is in view."""
    if not isinstance(colour, str) or not colour or " " in colour:
        raise DirectiveError(f"BLOBQ needs a colour's name, got {colour!r}")
    return [BLOBQ, colour]


def refusal(reply: str) -> str | None:
    """What the lower brain refused, if ``reply`` is an ``ERROR`` reply; else None."""
    if reply == ERROR or reply.startswith(ERROR + " "):
        return reply[len(ERROR) + 1:]
    return None


def read_distance(reply: str) -> float:
    """The number in a DISTANCEQ reply."""
    try:
        return float(reply)
    except ValueError:
        raise DirectiveError(f"DISTANCEQ: not a number: {reply!r}") from None


def read_pose(reply: str) -> tuple[float, float, float]:
    """The x (m), y (m) and heading (degrees) of a POSEQ reply."""
    try:
        x, y, heading = (float(v) for v in reply.split())
    except ValueError:
        raise DirectiveError(f"POSEQ: not three numbers: {reply!r}") from None
    return x, y, heading


def read_shade(reply: str) -> str:
    """The colour's name in a SHADEQ reply (``none``: no shade in the centre of view)."""
    if not reply or " " in reply:
        raise DirectiveError(f"SHADEQ: not a colour's name: {reply!r}")
    return reply


def read_blob(reply: str) -> tuple[float, float] | None:
    """A BLOBQ reply's bearing (degrees, positive left) and area (0..1), or None."""
    if reply == NONE:
        return None
    try:
        bearing, area = (float(v) for v in reply.split())
    except ValueError:
        raise DirectiveError(f"BLOBQ: not a bearing and an area, nor none: {reply!r}") from None
    return bearing, area


def write_blob(blobs: list) -> str:
    """A BLOBQ reply from blobs with ``bearing`` and ``area``, largest first (or none)."""
    return NONE if not blobs else f"{blobs[0].bearing!r} {blobs[0].area!r}"


def write_pose(pose: Any) -> str:
    """A POSEQ reply, from anything with ``x``, ``y`` (m) and ``heading`` (degrees)."""
    return f"{pose.x} {pose.y} {pose.heading}"


# -- the lower brain's side ----------------------------------------------------------------


def _decode(word: str, args: list[str]) -> tuple:
    """A directive's word and its arguments as values; ``DirectiveError`` if it has none."""
    if word == MOVE:
        return (MOVE, *speeds(*args))
    if word == SLEEP:
        return SLEEP, seconds(args[0])
    if word in ARGUMENTS:
        return (word, *args)
    raise DirectiveError(f"unknown directive {word!r}")


class Endpoint:
    """The lower brain's side of the bridge (agent 1), as PMLc uses it.

    ``options`` are the brain's ``--set`` options: q1 and q2, the queue numbers (500, 501,
    as in the paper); backend (mqi or direct; mqi); prefix (the queue-name prefix;
    $SNARPY_PREFIX, else snarpy); idle_timeout (wall seconds without a directive, while
    the world is frozen, before ending the run; default: wait as long as the peer lives);
    agent (the higher brain's name, for the summary); bridge (an open bridge to use
    instead, for tests); gate (``stdin``: before opening the bridge, wait for the line
    ``go`` on standard input, and end the process quietly, with no outputs, on anything
    else: how a launcher lets the lower brain load while the higher brain loads; ``go
    placed`` says this process has CPUs of its own, and with ``lockstep`` it then polls
    its bridge for up to ``POLL_S`` before it blocks). ``finish(reason)`` ends the run:
    "peer gone", "idle timeout".

    Over ZeroMQ (``snarpy lower --listen``): endpoint (where to listen, e.g.
    ``tcp://127.0.0.1:5555``; then q1, q2 and prefix are unused), key (a CURVE key file),
    wait (wall seconds for the higher brain's first directive; default for ever). A higher
    brain that never comes within ``wait``, or fails the handshake (another key), is a
    ``SnarpyError`` (the run never began); one that goes later ends the run "peer gone",
    and ``gone_why`` says how it went.
    """

    def __init__(self, options: Mapping[str, Any], finish: Callable[[str], None],
                 lockstep: bool = False) -> None:
        self.finish = finish
        self.agent = options.get("agent")
        self.directives: Counter[str] = Counter()
        self.ahead: deque[str] = deque()  # messages taken off the bridge ahead of receive
        self.unsent: list[str] = []  # answers to go with the next request to the bridge
        self.prefetching = False  # the bridge was asked for what has come (prefetch)
        self.misses = 0  # prefetches in a row that found nothing
        self.idle_timeout = _option(options, "idle_timeout", float, None, "seconds")
        self.last_heard = time.monotonic()
        self.bridge = options.get("bridge")
        self.owns_bridge = self.bridge is None
        self.polls = False  # it polls the bridge before it blocks (POLL_S)
        placed = options.get("gate") == "stdin" and _wait_for_go()
        self.endpoint = options.get("endpoint")
        self.opened = time.monotonic()
        self.first_by = self.opened + _option(options, "wait", float, math.inf, "seconds")
        self.gone_why: str | None = None
        self.gone = False  # the peer has gone: the run ends
        if self.owns_bridge and self.endpoint is not None:
            self._listen(options)
        elif self.owns_bridge:
            q1 = _option(options, "q1", int, 500, "a queue number")
            q2 = _option(options, "q2", int, 501, "a queue number")
            prefix = options.get("prefix", robotipc.DEFAULT_PREFIX)
            self.bridge = robotipc.initialize(
                1, q1, q2, backend=options.get("backend", "mqi"), prefix=prefix)
            if sys.stderr.isatty():
                print(f"PMLc: waiting for the higher brain (agent 0) on /{prefix}.{q1} "
                      f"and /{prefix}.{q2}", file=sys.stderr)
        if lockstep and placed:
            self.polls = self.bridge.poll(POLL_S)

    def _listen(self, options: Mapping[str, Any]) -> None:
        """Open the bridge over ZeroMQ, listening; say where, and how to come."""
        key = options.get("key")
        self.bridge = robotipc.initialize(1, backend=options.get("backend", "mqi"),
                                          transport="zmq", endpoint=self.endpoint, key=key)
        wait = self.first_by - self.opened
        up_to = f" up to {wait:g} s" if wait < math.inf else ""
        where = " (this machine only)" if local_only(self.endpoint) else ""
        come = f"snarpy run AGENT --connect {self.endpoint.replace('0.0.0.0', 'HOST')}"
        print(f"PMLc: waiting{up_to} for a higher brain on {self.endpoint}{where}: {come}"
              f"{' --key FILE' if key else ''}", file=sys.stderr, flush=True)

    def query(self) -> bool:
        """Whether a directive is waiting (False once the peer has gone: the run ends)."""
        return self._take(0)

    def _take(self, timeout: float) -> bool:
        """Take what has come, waiting up to ``timeout`` s for a first message; whether
        a directive is in hand. A directive's messages come together, so its word and
        what came with it are taken in one request to the bridge (``receive_waiting``)
        and kept for ``receive``, where asking, then taking each one, costs a round trip
        to the mqI helper each."""
        if self.ahead:  # answers wait for the next request: several go at once
            return True
        if self.prefetching and self._prefetched():
            return True
        sending, self.unsent = self.unsent, []
        try:
            self.ahead.extend(self.bridge.receive_waiting(timeout, READ_AHEAD, sending))
        except robotipc.ReceiveTimeout:
            self._check_first()
            return False
        except robotipc.PeerGone as error:
            self._gone(error)
            return False
        return True

    def prefetch(self) -> None:
        """Ask the bridge, without waiting, for what the higher brain has said meanwhile:
        in lockstep, at a sleep's last tick, while the world still moves, so that the
        next directive is in hand when the sleep ends (and its answer goes out with the
        sleep's OK). A peer that waits for the OK before it says anything more finds
        this asking for nothing ``PREFETCH_MISSES`` times in a row, and is then left
        alone."""
        if self.ahead or self.prefetching or self.gone or self.misses >= PREFETCH_MISSES:
            return
        try:
            self.prefetching = self.bridge.prefetch(READ_AHEAD)
        except robotipc.PeerGone as error:
            self._gone(error)

    def _prefetched(self) -> bool:
        """Take what the prefetch found; whether a directive is in hand now."""
        self.prefetching = False
        try:
            self.ahead.extend(self.bridge.prefetched())
        except robotipc.PeerGone as error:
            self._gone(error)
            return False
        self.misses = 0 if self.ahead else self.misses + 1
        return bool(self.ahead)

    def _gone(self, error: robotipc.PeerGone) -> None:
        """The peer has gone: the run ends; a listener's peer that never came is an error."""
        if self.endpoint is not None and not self.directives:
            raise SnarpyError(f"no higher brain could start at {self.endpoint}: {error}")
        if self.endpoint is not None:  # a remote peer's end is all its side can tell
            self.gone_why = str(error)
        self.gone = True
        self.finish("peer gone")

    def _check_first(self) -> None:
        """A listener gives up on a higher brain that has not come within ``wait``."""
        if not self.directives and time.monotonic() > self.first_by:
            raise SnarpyError(f"no higher brain came to {self.endpoint} within "
                              f"{self.first_by - self.opened:g} s (--wait)")

    def receive(self) -> tuple:
        """The next directive, whole, its values decoded: ``(MOVE, 0.5, 0.0)``. A bad one
        is answered ERROR here and gives ``()``, and so does the peer's going."""
        self.last_heard = time.monotonic()
        ahead = self.ahead
        if not ahead and not self._take(None):
            return ()  # the peer has gone
        try:
            word = ahead.popleft()
            count = ARGUMENTS.get(word, 0)
            args = [ahead.popleft() for _ in range(min(count, len(ahead)))]
            if len(args) < count:  # the rest had not come yet when the word was taken
                args += self.bridge.receive_all(count - len(args))
        except robotipc.PeerGone as error:
            self._gone(error)
            return ()
        self.directives[word] += 1
        if word == SLEEP:
            self._flush()  # what was answered goes before time passes
        try:
            return _decode(word, args)
        except DirectiveError as error:
            self.error(str(error))
            return ()

    def send(self, reply: object, at_once: bool = True) -> None:
        """Send one reply message: ``OK``, ``BYE``, a number, a pose. A peer that has gone
        meanwhile ends the run ("peer gone"), as everywhere else. With ``at_once`` False
        the reply goes with the next request to the bridge instead, as ``answer``'s do:
        for a caller whose next step is that request."""
        self.unsent.append(str(reply))
        if at_once:
            self._flush()

    def _flush(self) -> None:
        """Send the answers still unsent, without waiting on the bridge (``post``): a
        peer gone meanwhile is heard of at the next request."""
        if self.unsent:
            sending, self.unsent = self.unsent, []
            try:
                self.bridge.post(sending)
            except robotipc.PeerGone as error:
                self._gone(error)

    def answer(self, question: Callable[[], object]) -> None:
        """Answer a question: ``question()``'s answer, or ``ERROR <why>`` when the robot
        cannot answer it (a ``SnarpyError``: an unknown sensor group or colour). The
        answer goes to the bridge with the next request, the wait for the next directive
        that PMLc makes at once (or any other): one hand-over to the mqI helper for both."""
        try:
            reply = question()
        except SnarpyError as error:
            return self.error(str(error))
        self.unsent.append(str(reply))

    def error(self, what: str) -> None:
        """Refuse the directive just received: ``ERROR <what>``."""
        self.send(f"{ERROR} {what}")

    def wait(self, timeout: float, frozen: bool = True) -> None:
        """Block up to ``timeout`` seconds until a directive is waiting (taken and kept
        for ``receive``); end the run if the peer has gone or, while the world
        is ``frozen``, has been silent longer than ``idle_timeout``."""
        if self._take(timeout) or self.gone:
            return
        silent = time.monotonic() - self.last_heard
        if frozen and self.idle_timeout is not None and silent > self.idle_timeout:
            self.finish("idle timeout")

    def close(self) -> None:
        """Send any answer still unsent, and shut the bridge down (one this endpoint
        opened). A bridge that a stop cut off mid-request takes nothing more: what was
        unsent is let go, and the run still ends and writes its outputs."""
        if self.bridge is not None and not self.gone:
            with contextlib.suppress(robotipc.RobotIPCError):
                self._flush()
        if self.owns_bridge and self.bridge is not None:
            self.bridge.shutdown()

    def report(self) -> dict[str, Any]:
        """Keys for summary.json: the directives received by word, and the agent's name."""
        report: dict[str, Any] = {"directives": dict(self.directives)}
        if self.polls:
            report["polled_waits_s"] = POLL_S
        if self.gone_why is not None:
            report["peer_gone"] = self.gone_why
        if self.agent is not None:
            report["agent"] = self.agent
        return report


def _wait_for_go() -> bool:
    """Block until the launcher says ``go`` (``go placed``: this process has CPUs of its
    own); whether placed. A run it calls off (end of input, a stop signal) ends this
    process here, having opened nothing and written nothing."""
    try:
        said = sys.stdin.readline().split()
    except KeyboardInterrupt:
        said = []
    if said[:1] != ["go"]:
        raise SystemExit(0)
    return said[1:] == ["placed"]


def _option(options: Mapping[str, Any], key: str, kind: type, default: Any, what: str) -> Any:
    text = options.get(key)
    if text is None:
        return default
    try:
        return kind(text)
    except ValueError:
        raise SnarpyError(f"PMLc option {key}: expected {what}, got '{text}'") from None
