"""The ``direct`` back end: this process does what mqI would, with posix_ipc.

It writes and reads exactly the helper's bytes on the same queues (``mqi/PROTOCOL.md``,
"On the queue"), so one side may use the helper and the other not.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from snarpy.robotipc.bridge import (
    DEFAULT_PREFIX,
    ENCODING,
    HEADER,
    MAX_MESSAGE,
    TICK_S,
    BackendUnavailable,
    Bridge,
    Link,
    PeerGone,
    ReceiveTimeout,
    RobotIPCError,
    check_args,
    check_timeout,
    encode_message,
    queue_name,
)
from snarpy.robotipc.queues import claim, open_queue, release, unlink_queues

_monotonic = time.monotonic
assert ENCODING == ("utf-8", "surrogatepass")  # written out in the two fast paths


def _process_start(pid: int) -> int:
    """A process's start time in clock ticks since boot; 0 if it is gone or a zombie."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_bytes()
    except OSError:
        return 0
    fields = stat[stat.rindex(b")") + 2 :].split()
    if fields[0] in (b"Z", b"X"):
        return 0
    return int(fields[19])


class DirectBridge(Bridge):
    """robotipc without the helper: this process does what mqI would, with posix_ipc."""

    def __init__(
        self, agent: int, q1: int | None, q2: int | None, prefix: str = DEFAULT_PREFIX,
        link: Link | None = None,
    ) -> None:
        link = link or Link()
        if link.transport != "queue":
            raise BackendUnavailable(
                f"the direct back end carries POSIX queues only: transport '{link.transport}' "
                "needs the mqi back end (backend='mqi')"
            )
        try:
            import posix_ipc
        except ImportError as error:  # pragma: no cover - a dependency of the package
            raise BackendUnavailable(f"the direct back end needs posix_ipc: {error}") from error
        self._ipc = posix_ipc
        send_id, receive_id = check_args(agent, q1, q2)
        self.agent = agent
        self.send_name = queue_name(send_id, prefix)
        self.receive_name = queue_name(receive_id, prefix)
        self._nonce = os.urandom(8)
        self._have_proc = os.path.exists("/proc/self/stat")
        self._closed = False
        self._rx = self._tx = None
        claim(self, self.send_name, self.receive_name)
        try:
            old_umask = os.umask(0o077)
            try:
                self._rx = open_queue(self.receive_name, read=True, write=False)
                self._tx = open_queue(self.send_name, read=False, write=True)
            finally:
                os.umask(old_umask)
            self._room = self._tx.max_message_size - HEADER
            self._tx_send, self._rx_receive = self._tx.send, self._rx.receive
            self._peer_nonce: bytes | None = None
            self._peer_last = b"-"  # how the peer's last (or only) chunk begins, once known
            self._last_frame = b"D" + self._nonce  # how ours begins
            self._peer: tuple[int, int] | None = None
            self._peer_gone: str | None = None
            self._last_check = 0.0
            self._fast_until = 0.0  # till when send may go the short way (_check_peer)
            self._partial = bytearray()
            self._dropping = False  # inside a message too long to keep, until its end
            self._hand: bytes | None = None
            pid = os.getpid()
            start = _process_start(pid) if self._have_proc else 0
            self._hello: bytes | None = b"H" + self._nonce + b"%d %d" % (pid, start)
            self._push_hello()
        except BaseException:  # a failed open, or Ctrl-C / SIGTERM mid-way: leave no queue
            for queue in (self._rx, self._tx):
                if queue is not None:
                    queue.close()
            unlink_queues(self.send_name, self.receive_name)
            release(self)
            raise

    # -- incoming: take queue messages until one whole data message is in hand ------------

    def _alive(self) -> bool:
        pid, start = self._peer
        if self._have_proc:
            return _process_start(pid) == start
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            pass
        return True

    def _check_peer(self, now: float) -> None:
        if now - self._last_check < TICK_S:
            return
        self._last_check = now
        if self._peer and not self._peer_gone and not self._alive():
            self._gone("peer died")
        # till the next check, send may go the short way if nothing stands in its way
        ready = self._hello is None and self._peer_gone is None and not self._closed
        self._fast_until = now + TICK_S if ready else 0.0

    def _gone(self, why: str) -> None:
        self._peer_gone = why
        self._fast_until = 0.0

    def _take(self, message: bytes) -> None:
        if len(message) < HEADER:
            return
        kind, nonce = message[:1], message[1:HEADER]
        from_peer = nonce == self._peer_nonce
        if kind == b"H":
            try:
                pid, start = (int(v) for v in message[HEADER:].split())
            except ValueError:
                return
            previous, self._peer = self._peer, (pid, start)
            if pid <= 0 or not self._alive():  # a hello left over from an earlier run
                self._peer = previous
                return
            self._peer_nonce, self._peer_gone = nonce, None
            self._peer_last = b"D" + nonce
            self._partial.clear()
            self._dropping = False
        elif kind == b"B":
            if from_peer:
                self._gone("peer shut down")
        elif kind in (b"C", b"D") and from_peer:
            self._take_chunk(message[HEADER:], last=kind == b"D")

    def _take_chunk(self, chunk: bytes, last: bool) -> None:
        """Join a chunk; a message over MAX_MESSAGE is dropped whole, up to its last chunk."""
        if not self._dropping:
            self._partial += chunk
            if len(self._partial) > MAX_MESSAGE:
                self._partial.clear()
                self._dropping = True
        if last:
            if not self._dropping:
                self._hand = bytes(self._partial)
            self._partial.clear()
            self._dropping = False

    def _drain(self, timeout: float | None = 0) -> None:
        """Take messages until one is in hand; wait up to ``timeout`` for the first."""
        ipc, rx = self._ipc, self._rx
        while self._hand is None:
            # not waiting: ask the queue first, for posix_ipc's BusyError costs about 10 µs
            # (twice the round trip of a message), an mq_getattr a twentieth of that
            if timeout == 0 and rx.current_messages == 0:
                return
            try:
                message, _ = rx.receive(timeout)
            except ipc.BusyError:
                return
            self._take(message)
            timeout = 0

    # -- outgoing --------------------------------------------------------------------------

    def _put(self, frame: bytes) -> None:
        """Send one frame, waiting while the queue is full and the peer still lives."""
        ipc = self._ipc
        while True:
            try:
                self._tx.send(frame, timeout=TICK_S)
                return
            except ipc.BusyError:
                self._drain()
                self._check_peer(time.monotonic())
                if self._peer_gone:
                    raise PeerGone(
                        f"robotipc: the other brain is gone ({self._peer_gone})"
                    ) from None

    def _push_hello(self) -> None:
        if self._hello is None:
            return
        try:
            self._tx.send(self._hello, timeout=0)
            self._hello = None
        except self._ipc.BusyError:
            pass  # queue full of an earlier run's leftovers: sent before our first data

    def _live(self) -> None:
        if self._closed:
            raise RobotIPCError("robotipc: this bridge has been shut down")

    def send(self, message: str) -> None:
        # the common case in one go: the hello sent and the peer not gone at a check within
        # the tick, a text that fits one queue message and room for it; anything else (not
        # a text, too long for one message, the queue full) goes the general way below,
        # which sends it or says what is wrong
        if _monotonic() < self._fast_until:
            try:
                self._tx_send(self._last_frame + message.encode("utf-8", "surrogatepass"),
                              TICK_S)
                return
            except (AttributeError, ValueError, self._ipc.BusyError):
                pass  # (nothing was sent)
        self._send(message)

    def _send(self, message: str) -> None:
        self._live()
        data = encode_message(message)
        if self._hello is not None:
            self._put(self._hello)
            self._hello = None
        self._check_peer(time.monotonic())
        if self._peer_gone:
            raise PeerGone(f"robotipc: the other brain is gone ({self._peer_gone})")
        room, nonce = self._room, self._nonce
        for start in range(0, max(len(data), 1), room):
            end = start + room
            kind = b"D" if end >= len(data) else b"C"
            self._put(kind + nonce + data[start:end])

    def _wait(self, timeout: float | None, whole: bool) -> bool:
        """Wait until a message is in hand (``whole``) or has begun to arrive.

        ``timeout`` in seconds, None for ever; False when it passes first.
        """
        self._live()
        self._push_hello()
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            self._drain()
            if self._hand is not None or (self._partial and not whole):
                return True
            now = time.monotonic()
            self._check_peer(now)
            if self._peer_gone and not self._partial:
                raise PeerGone(f"robotipc: the other brain is gone ({self._peer_gone})")
            if deadline is not None and now >= deadline:
                return False
            self._drain(TICK_S if deadline is None else min(TICK_S, deadline - now))

    def receive(self, timeout: float | None = None) -> str:
        # the common case: a wait for ever with nothing in hand, the hello sent and the peer
        # not gone (``_fast_until`` is set then, and only then); one blocking receive, and
        # if a tick passes first (or it was not a whole message), the general way below
        if (timeout is None and self._fast_until and self._hand is None and not self._partial
                and not self._dropping):
            try:
                message = self._rx_receive(TICK_S)[0]
            except self._ipc.BusyError:
                pass
            else:
                if message.startswith(self._peer_last):  # a whole message from the peer
                    return message[HEADER:].decode("utf-8", "surrogatepass")
                self._take(message)
                if self._hand is not None:
                    data, self._hand = self._hand, None
                    return data.decode(*ENCODING)
        if not self._wait(check_timeout(timeout), whole=True):
            raise ReceiveTimeout(f"robotipc: no message within {timeout} s")
        data, self._hand = self._hand, None
        return data.decode(*ENCODING)

    def query(self, timeout: float | None = None) -> bool:
        return self._wait(0.0 if timeout is None else check_timeout(timeout), whole=False)

    def shutdown(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._fast_until = 0.0
        try:
            self._tx.send(b"B" + self._nonce, timeout=0)
        except self._ipc.BusyError:
            pass  # the peer will see our pid go instead
        self._rx.close()
        self._tx.close()
        unlink_queues(self.send_name, self.receive_name)
        release(self)
