"""robotipc: the paper's bridge between the higher and the lower brain (a PMLb construct).

Five operations, as in the paper: ``initialize(agent, q1, q2)``, ``send(message)``,
``receive(timeout=None)``, ``query(timeout=None)`` and ``shutdown()``. Agent 0 is the higher
brain, agent 1 the lower; agent 0 sends on queue ``q1`` and receives on ``q2``, agent 1 the
reverse. Queue identifier N is the POSIX queue ``/snarpy.N`` (another prefix may be given,
e.g. for tests). A few more do several of those at once: ``Bridge.send_all``,
``exchange`` (send, then receive the answer), ``receive_all`` (send, then receive that
many), ``receive_waiting`` (send, then receive one and what else has come already) and
``post`` (send without waiting to hear the messages are on the queue). The messages are
the same, each its own, but the ``mqi`` back end hands them to its helper in one write, so
a directive and its answer cost one round trip to the helper instead of one per message.

Two back ends carry the same bytes over the same queues, so either side may use either:

- ``mqi`` (default, ``robotipc/mqi.py``): starts the mqI C helper as a subprocess and
  speaks its stdin/stdout protocol (``mqi/PROTOCOL.md``), as the paper does.
- ``direct`` (``robotipc/direct.py``): posix_ipc in this process, for speed or where no C
  compiler was available.

The package holds: ``bridge`` (the ``Bridge`` contract, the errors, the constants),
``mqi`` and ``direct`` (the back ends), ``queues`` (whose queues: exclusive creation,
ownership checks, removal, ``fresh_queue_ids``) and ``cleanup`` (``clean``, behind
``snarpy clean``).

Semantics worth knowing:

- ``send`` returns once the message is on the queue; it blocks while the queue is full.
  The receiving side holds at most one message taken off the queue ahead of its
  ``receive`` (that is how ``query`` can answer), so a sender sees room for the queue's
  10 messages plus that one before it blocks.
- Waits are in seconds: ``receive`` waits for ever unless given a ``timeout``;
  ``query`` answers at once unless given one, and then waits up to that long for a
  message to arrive without taking it. ``math.inf`` means for ever; NaN, a negative
  number or a non-number is a ``RobotIPCError`` on both back ends alike.
- A message of any length is split into queue-sized chunks and re-joined; text
  round-trips exactly (UTF-8, lone surrogates included).
- The death or shutdown of the other side raises ``PeerGone`` from a blocked ``receive``
  (within about 0.2 s), from ``query`` and from ``send``, once every message it sent has
  been delivered. Before the peer has started, ``receive`` simply waits for it.
- A bridge's queues are its user's own: created exclusively, mode 0600; an existing one
  is used only if it is this user's and private, else refused untouched (``queues``).
  One process may not open two bridges on the same queues in the same direction.
- A message left on a queue by an earlier run is never delivered: each side introduces
  itself with a hello carrying a nonce, and only data bearing the live peer's nonce is
  accepted.
"""

from __future__ import annotations

from snarpy.robotipc import mqi
from snarpy.robotipc.bridge import (
    DEFAULT_PREFIX,
    BackendUnavailable,
    Bridge,
    Link,
    PeerGone,
    ReceiveTimeout,
    RobotIPCError,
    queue_name,
)
from snarpy.robotipc.cleanup import clean
from snarpy.robotipc.direct import DirectBridge
from snarpy.robotipc.mqi import MqiBridge, make_key, zmq_available
from snarpy.robotipc.queues import fresh_queue_ids, unlink_queues

__all__ = [
    "DEFAULT_PREFIX",
    "Bridge",
    "BackendUnavailable",
    "DirectBridge",
    "Link",
    "MqiBridge",
    "PeerGone",
    "ReceiveTimeout",
    "RobotIPCError",
    "clean",
    "fresh_queue_ids",
    "initialize",
    "make_key",
    "open_bridge",
    "query",
    "queue_name",
    "receive",
    "send",
    "shutdown",
    "unlink_queues",
    "zmq_available",
]

_BACKENDS: dict[str, type[Bridge]] = {"mqi": MqiBridge, "direct": DirectBridge}
_default: Bridge | None = None


def open_bridge(
    agent: int,
    q1: int | None = None,
    q2: int | None = None,
    backend: str = "mqi",
    prefix: str = DEFAULT_PREFIX,
    *,
    transport: str = "queue",
    endpoint: str | None = None,
    key: str | None = None,
) -> Bridge:
    """Open one side of a bridge without touching the module's default.

    ``backend`` is ``"mqi"`` (the C helper), ``"direct"`` (posix_ipc) or ``"auto"``
    (mqi where the helper is installed, else direct). ``transport`` is ``"queue"``
    (POSIX queues ``q1``, ``q2`` under ``prefix``) or ``"zmq"`` (ZeroMQ at ``endpoint``,
    e.g. ``tcp://127.0.0.1:5555`` or ``ipc:///tmp/run.sock``; agent 1 listens there and
    agent 0 connects; ``key`` a CURVE key file both sides share, made by ``make_key``).
    """
    if backend == "auto":
        backend = "mqi" if mqi.mqi_path() is not None else "direct"
    try:
        cls = _BACKENDS[backend]
    except KeyError:
        raise RobotIPCError(
            f"unknown robotipc back end {backend!r} (choose mqi, direct or auto)"
        ) from None
    link = Link(transport, endpoint, key)
    return cls(agent, q1, q2, prefix, link=link)


def initialize(
    agent: int,
    q1: int | None = None,
    q2: int | None = None,
    backend: str = "mqi",
    prefix: str = DEFAULT_PREFIX,
    **link: str | None,
) -> Bridge:
    """Open this brain's side of the bridge and make it the module's default.

    The module-level ``send``/``receive``/``query``/``shutdown`` then use it, as the
    paper's brains do. A process has one default bridge: initializing again shuts the
    previous one down. The arguments are as for ``open_bridge``.
    """
    global _default
    shutdown()  # first: the new bridge may use the same queues
    _default = open_bridge(agent, q1, q2, backend, prefix, **link)
    return _default


def _bridge() -> Bridge:
    if _default is None:
        raise RobotIPCError("robotipc.initialize() has not been called")
    return _default


def send(message: str) -> None:
    """Send on the default bridge (see ``Bridge.send``)."""
    _bridge().send(message)


def receive(timeout: float | None = None) -> str:
    """Receive on the default bridge (see ``Bridge.receive``)."""
    return _bridge().receive(timeout)


def query(timeout: float | None = None) -> bool:
    """Query the default bridge (see ``Bridge.query``)."""
    return _bridge().query(timeout)


def shutdown() -> None:
    """Shut the default bridge down; nothing happens if there is none."""
    global _default
    if _default is not None:
        _default.shutdown()
        _default = None
