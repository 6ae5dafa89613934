"""The Bridge contract every robotipc back end fulfils, its errors and its constants."""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Sequence
from dataclasses import dataclass

from snarpy.errors import SnarpyError

# SNARPY_PREFIX keeps whole sets of runs apart (two users' habits, two test suites).
DEFAULT_PREFIX = os.environ.get("SNARPY_PREFIX") or "snarpy"
MAX_MESSAGES = 10  # the most an unprivileged user may ask for (fs.mqueue.msg_max)
MESSAGE_SIZE = 256  # small enough that 100+ runs fit under RLIMIT_MSGQUEUE (PROTOCOL.md)
MAX_MESSAGE = 64 * 1024 * 1024  # longest message in bytes (UTF-8), as mqI's MAX_MESSAGE
TICK_S = 0.2  # how often a waiting side checks that its peer is alive
HEADER = 9  # one type byte (H hello, C chunk, D last chunk, B bye) + the sender's nonce
ENCODING = ("utf-8", "surrogatepass")
FOREVER_S = 1e12  # a wait this long (31,700 years) or longer is a wait for ever


class RobotIPCError(SnarpyError):
    """The bridge failed: a queue could not be opened, the helper broke, a bad reply."""


class PeerGone(RobotIPCError):
    """The other brain (its process or its helper) has died or shut down."""


class ReceiveTimeout(RobotIPCError, TimeoutError):
    """``receive(timeout=...)`` saw no message in time."""


class BackendUnavailable(RobotIPCError):
    """The requested back end cannot run on this install; the message says why."""


def queue_name(identifier: int, prefix: str = DEFAULT_PREFIX) -> str:
    """The POSIX queue name of a queue identifier: ``/snarpy.500`` for 500."""
    return f"/{prefix}.{identifier}"


def check_args(agent: int, q1: int, q2: int) -> tuple[int, int]:
    """The (send, receive) queue identifiers of ``agent``; a clear error for bad ones."""
    if agent not in (0, 1):
        raise RobotIPCError(f"agent must be 0 (higher brain) or 1 (lower brain), got {agent!r}")
    for name, q in (("q1", q1), ("q2", q2)):
        if not isinstance(q, int) or q <= 0:
            raise RobotIPCError(f"{name} must be a positive integer, got {q!r}")
    if q1 == q2:
        raise RobotIPCError(f"q1 and q2 must differ, both are {q1}")
    return (q1, q2) if agent == 0 else (q2, q1)


@dataclass(frozen=True)
class Link:
    """What carries a bridge: POSIX queues (the default) or ZeroMQ at an endpoint.

    ``transport`` ``"queue"`` or ``"zmq"``; ``endpoint`` (zmq) e.g.
    ``tcp://127.0.0.1:5555``, ``tcp://*:5555`` (every interface: say ``key`` too) or
    ``ipc:///tmp/run.sock``; ``key`` (zmq) a CURVE key file both sides share.
    """

    transport: str = "queue"
    endpoint: str | None = None
    key: str | None = None

    def __post_init__(self) -> None:
        if self.transport not in ("queue", "zmq"):
            raise RobotIPCError(f"unknown robotipc transport {self.transport!r} (queue or zmq)")
        if self.transport == "zmq" and not self.endpoint:
            raise RobotIPCError("robotipc: transport 'zmq' needs an endpoint, "
                                "e.g. tcp://127.0.0.1:5555")
        if self.transport == "queue" and (self.endpoint or self.key):
            raise RobotIPCError("robotipc: an endpoint and a key go with transport 'zmq'")


def check_timeout(timeout: float | None) -> float | None:
    """A wait in seconds, or None for ever (``None``, ``math.inf`` or over ``FOREVER_S``).

    Both back ends take waits through here, so they agree: NaN, a negative number or
    anything that is not a real number is a ``RobotIPCError`` naming it.
    """
    if timeout is None:
        return None
    if isinstance(timeout, bool) or not isinstance(timeout, numbers.Real):
        raise RobotIPCError(f"robotipc: a timeout is a number of seconds or None, got {timeout!r}")
    seconds = float(timeout)
    if math.isnan(seconds) or seconds < 0:
        raise RobotIPCError(f"robotipc: a timeout must be 0 seconds or more, got {timeout!r}")
    return None if seconds >= FOREVER_S else seconds


def encode_message(message: str) -> bytes:
    """The bytes ``send`` puts on the wire; a ``RobotIPCError`` before anything is sent
    if ``message`` is not a str or is longer than ``MAX_MESSAGE`` bytes as UTF-8."""
    if not isinstance(message, str):
        raise RobotIPCError(f"robotipc: send wants a str, got {type(message).__name__}")
    data = message.encode(*ENCODING)
    if len(data) > MAX_MESSAGE:
        raise RobotIPCError(f"robotipc: a message is at most {MAX_MESSAGE} bytes as UTF-8 "
                            f"(64 MiB), this one is {len(data)}; nothing was sent")
    return data


class Bridge:
    """One side of a bridge: ``send``, ``receive``, ``query``, ``shutdown``.

    Made by ``initialize`` or ``open_bridge``; a context manager that shuts down on exit.
    """

    agent: int
    send_name: str
    receive_name: str

    def send(self, message: str) -> None:
        """Put ``message`` on the outgoing queue; blocks while the queue is full."""
        raise NotImplementedError

    def receive(self, timeout: float | None = None) -> str:
        """The next message from the other side; waits at most ``timeout`` seconds.

        ``timeout`` None (or ``math.inf``) waits for ever. Raises ``ReceiveTimeout`` when
        the time runs out and ``PeerGone`` when the other side has ended and nothing it
        sent is left.
        """
        raise NotImplementedError

    def query(self, timeout: float | None = None) -> bool:
        """True if a message from the other side is waiting to be received.

        With ``timeout`` (seconds; ``math.inf`` for ever), wait up to that long for one
        to arrive, without taking it: a brain can block while nothing happens, and the
        message stays for ``receive``. Raises ``PeerGone`` as ``receive`` does.
        """
        raise NotImplementedError

    def send_all(self, messages: Sequence[str]) -> None:
        """``send`` each of ``messages``, in order; none is sent if one is not text or is
        too long. (The mqi back end hands its helper them all at once.)"""
        for message in messages:
            encode_message(message)
        for message in messages:
            self.send(message)

    def post(self, messages: Sequence[str]) -> None:
        """``send_all(messages)`` without waiting to hear that they are on the queue: a
        failure to send them (the peer has gone) is raised by the next operation. (The
        mqi back end reads its helper's replies to them then, with the next replies.)"""
        self.send_all(messages)

    def exchange(self, messages: Sequence[str], timeout: float | None = None) -> str:
        """``send_all(messages)``, then ``receive(timeout)``: a question and its answer.
        (The mqi back end hands its helper the question and the wait in one go.)"""
        self.send_all(messages)
        return self.receive(timeout)

    def receive_all(self, count: int, sending: Sequence[str] = ()) -> list[str]:
        """``send_all(sending)``, then the next ``count`` messages, each as ``receive()``
        (waiting for ever) gives it: several questions and their answers."""
        self.send_all(sending)
        return [self.receive() for _ in range(count)]

    def receive_waiting(self, timeout: float | None = None, most: int = 1,
                        sending: Sequence[str] = ()) -> list[str]:
        """``send_all(sending)``; then the next message, waiting up to ``timeout`` as
        ``receive`` does (and raising as it does), and after it up to ``most - 1`` more
        that are already waiting: none of those is waited for. How a lower brain sends
        its answer and takes the next directive's word and the arguments that came with
        it, in one hand-over to the mqI helper."""
        self.send_all(sending)
        taken = [self.receive(timeout)]
        for _ in range(most - 1):
            try:
                taken.append(self.receive(0))
            except (ReceiveTimeout, PeerGone):  # the next receive says so, if it still holds
                break
        return taken

    def poll(self, seconds: float) -> bool:
        """From now on, before blocking for the other side, look for it for up to
        ``seconds`` (a busy wait); whether it will. For a process on CPUs of its own
        whose waits are short and many (a lockstep lower brain): its CPU never goes to
        sleep between them, and it sees the answer as soon as it comes. A hint a back
        end may decline (False): the mqi back end polls its helper's output."""
        return False

    def prefetch(self, most: int) -> bool:
        """Ask, without waiting for the answer, for up to ``most`` messages that have come
        by now; whether it was asked. What it finds is ``prefetched()``'s, and comes
        before anything a later receive takes. A hint a back end may decline (False):
        the mqi back end hands its helper the requests and reads the replies later, so
        a lower brain can ask while its world still moves and find the next directive
        in hand when it stops."""
        return False

    def prefetched(self) -> list[str]:
        """What the last ``prefetch`` found, in order (its replies, which need no wait
        for any message, are read now), and anything else received ahead; [] for none."""
        return []

    def shutdown(self) -> None:
        """Sever the bridge and remove both queues. Safe to call more than once."""
        raise NotImplementedError

    def __enter__(self) -> Bridge:
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()
