"""The ``mqi`` back end: the paper's robotipc, speaking to the mqI C helper over a pipe.

Requests go to the helper's stdin and replies come from its stdout, in the framing of
``mqi/PROTOCOL.md``; the helper owns the queues.
"""

from __future__ import annotations

import os
import select
import subprocess
import time
import weakref
from collections import deque
from collections.abc import Sequence

from snarpy.resources import mqi_path
from snarpy.robotipc.bridge import (
    DEFAULT_PREFIX,
    ENCODING,
    MAX_MESSAGE,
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
from snarpy.robotipc.queues import claim, release, unlink_queues

_USE_DIRECT = "use the direct back end (backend='direct'; --backend direct)"
MAX_WAIT_MS = 10**15  # the longest wait mqI takes (mqi/helper.h): for ever, in practice
_OK = ("OK", "")
_read = os.read
MAX_OWED = 64  # posted SENDs whose replies may wait unread (a few bytes each)


def _ms(seconds: float | None) -> int:
    """A wait for mqI, in whole milliseconds; None (for ever) is its longest wait."""
    return MAX_WAIT_MS if seconds is None else min(round(seconds * 1000), MAX_WAIT_MS)


_RECEIVE = b"RECEIVE\n"


def _receive_request(wait: float | None) -> bytes:
    return _RECEIVE if wait is None else b"RECEIVE %d\n" % _ms(wait)


def _stop_helper(proc: subprocess.Popen, names: tuple[str, ...]) -> None:
    """Make sure the helper is gone and its queues with it (also at interpreter exit)."""
    if proc.poll() is None:
        try:
            proc.stdin.close()  # end of input: the helper unlinks and exits
        except OSError:
            pass
        try:
            proc.wait(timeout=2)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    for stream in (proc.stdout, proc.stderr):
        if stream:
            stream.close()
    unlink_queues(*names)


def _helper_args(agent: int, q1: int, q2: int, prefix: str, link: Link) -> list[str]:
    if link.transport == "zmq":  # agent 1, the lower brain, listens; agent 0 connects
        key = ["-k", link.key] if link.key else []
        return ["-t", "zmq", "-l" if agent == 1 else "-c", link.endpoint, *key, str(agent)]
    return ["-p", prefix, str(agent), str(q1), str(q2)]


def _start_helper(args: list[str]) -> subprocess.Popen:
    helper = mqi_path()
    if helper is None:
        raise BackendUnavailable(
            "the mqi back end is unavailable: this snarpy install has no compiled mqI helper "
            "(snarpy/bin/mqi; it is built by `pip install` with a C compiler); " + _USE_DIRECT
        )
    try:
        return subprocess.Popen(
            [str(helper), *args],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            bufsize=0,
            process_group=0,  # Ctrl-C reaches the brain, which shuts its helper down
        )
    except OSError as error:
        raise BackendUnavailable(
            f"the mqi back end is unavailable: cannot run {helper}: {error}; {_USE_DIRECT}"
        ) from error


class MqiBridge(Bridge):
    """The paper's robotipc: requests to the mqI helper on its stdin, replies on its stdout."""

    _poll_s = 0.0  # how long to look for a reply before blocking (poll)
    _poller: select.poll | None = None

    def __init__(
        self, agent: int, q1: int | None, q2: int | None, prefix: str = DEFAULT_PREFIX,
        link: Link | None = None,
    ) -> None:
        link = link or Link()
        if link.transport == "zmq":
            check_args(agent, 1, 2)
            self.send_name = self.receive_name = link.endpoint
            queues: tuple[str, ...] = ()
        else:
            send_id, receive_id = check_args(agent, q1, q2)
            self.send_name = queue_name(send_id, prefix)
            self.receive_name = queue_name(receive_id, prefix)
            queues = (self.send_name, self.receive_name)
        self.agent = agent
        # (one connection carries both ways; the two agents may share a process)
        place = f"{self.send_name} as agent {agent}" if link.transport == "zmq" else None
        claim(self, place or self.send_name, place or self.receive_name)
        try:
            self._proc = _start_helper(_helper_args(agent, q1, q2, prefix, link))
        except BaseException:
            release(self)
            raise
        self._out = self._proc.stdin.fileno()
        self._in = self._proc.stdout.fileno()
        self._buffer = bytearray()
        self._held: deque[str] = deque()  # messages received ahead of receive()
        self._owed = 0  # replies to posted SENDs, not read yet
        self._fetching = 0  # replies to a prefetch's RECEIVE 0s, not read yet
        self._fetch_after = 0  # posted SENDs asked before the prefetch: their replies first
        self._broken = False
        self._closed = False
        self._finalizer = weakref.finalize(self, _stop_helper, self._proc, queues)
        try:
            ready = self._line()
        except BaseException:  # Ctrl-C / SIGTERM while it starts: stop it, leave no queue
            self._broken = True
            self.shutdown()
            raise
        if not ready.startswith("READY "):
            self.shutdown()
            raise RobotIPCError(f"the mqI helper did not start: {ready}")

    # The protocol is one reply per request, in order. Anything that interrupts an
    # exchange (Ctrl-C, a dead helper) leaves a reply unread, so the bridge is then
    # marked broken and only shutdown() is allowed.

    def _fail(self, what: str) -> RobotIPCError:
        self._broken = True
        status = self._proc.poll()
        if status is None:
            return PeerGone(f"{what}: the mqI helper stopped answering")
        err = self._proc.stderr.read().decode(errors="replace").strip() if status else ""
        detail = f": {err}" if err else ""
        return PeerGone(f"{what}: the mqI helper exited with status {status}{detail}")

    def _fill(self) -> None:
        chunk = os.read(self._in, 65536)
        if not chunk:
            try:
                self._proc.wait(timeout=1)  # its output closed: let its exit status come in
            except subprocess.TimeoutExpired:
                pass
            raise self._fail("robotipc")
        self._buffer += chunk

    def _line(self) -> str:
        while (end := self._buffer.find(b"\n")) < 0:
            self._fill()
        line = self._buffer[:end].decode()
        del self._buffer[: end + 1]
        return line

    def _exact(self, n: int) -> bytes:
        while len(self._buffer) < n:
            self._fill()
        data = bytes(self._buffer[:n])
        del self._buffer[:n]
        return data

    def _reply(self) -> tuple[str, str]:
        """One reply as (word, rest); for ``MSG n`` the rest is the message itself."""
        buffer = self._buffer
        if not buffer:
            if self._poll_s:
                self._polled()
            chunk = _read(self._in, 65536)
            if chunk == b"OK\n":  # the commonest reply, the whole of what came in
                return _OK
            if not chunk:
                self._fill()  # it says why
            buffer += chunk
        # the replies to a request come in one read or several: take the common ones
        # (OK, a whole MSG) straight off the front, half the cost of going by lines
        if buffer.startswith(b"OK\n"):
            del buffer[:3]
            return _OK
        if (buffer.startswith(b"MSG ") and (end := buffer.find(b"\n", 4)) > 0
                and buffer[4:end].isdigit()):
            stop = end + 1 + int(buffer[4:end])
            if len(buffer) >= stop:
                message = buffer[end + 1 : stop].decode("utf-8", "surrogatepass")
                del buffer[:stop]
                return "MSG", message
        word, _, rest = self._line().partition(" ")
        if word == "MSG":
            rest = self._exact(int(rest)).decode(*ENCODING)
        return word, rest

    def _polled(self) -> None:
        """Look for the helper's output for up to ``poll``'s seconds (busy)."""
        ready, clock = self._poller.poll, time.perf_counter
        until = clock() + self._poll_s
        while not ready(0) and clock() < until:
            pass

    def _collect(self) -> None:
        """Read a prefetch's replies, if they are owed: what it found is then held."""
        if self._fetching:
            self._requests(b"", 0)

    def _requests(self, data: bytes, count: int) -> list[tuple[str, str]]:
        """Write ``count`` requests in one go, then read their ``count`` replies.

        The helper takes requests in order and answers each, so a directive's messages and
        the wait for its answer cost one wake-up of the helper and of this process, where
        one request at a time costs a round trip each (the paper's protocol, one message
        per item, is unchanged: each is still its own SEND and its own queue message).
        The replies to what ``post`` sent come first; if one says the peer has gone, that
        is raised here, and the messages this request took are kept for ``receive``."""
        self._write(data)
        self._broken = True  # until every reply has been read
        owed, self._owed = self._owed, 0
        fetching, self._fetching = self._fetching, 0
        first = self._fetch_after if fetching else owed  # replies come in request order
        posted = [self._reply() for _ in range(first)]
        fetched = [self._reply() for _ in range(fetching)]
        posted += [self._reply() for _ in range(owed - first)]
        replies = [self._reply() for _ in range(count)]
        self._broken = False
        for word, rest in fetched:  # what had come: before anything received after it
            if word == "MSG":
                self._held.append(rest)
            elif word not in ("TIMEOUT", "GONE"):  # a peer gone: the next receive says so
                self._received(word, rest, 0)
        for reply in posted:
            if reply[0] != "OK":
                self._held.extend(rest for word, rest in replies if word == "MSG")
                self._sent(*reply)
        return replies

    def _write(self, data: bytes) -> None:
        if self._closed:
            raise RobotIPCError("robotipc: this bridge has been shut down")
        if self._broken:
            raise RobotIPCError("robotipc: this bridge broke earlier; shut it down")
        if not data:  # only replies owed to read (a prefetch's, posted SENDs')
            return
        self._broken = True  # a write cut short leaves the helper inside a request
        try:
            written = os.write(self._out, data)  # all of it, as a rule
            if written < len(data):
                view = memoryview(data)[written:]
                while view:
                    view = view[os.write(self._out, view) :]
        except BrokenPipeError:
            raise self._fail("robotipc") from None
        self._broken = False

    def post(self, messages: Sequence[str]) -> None:
        self._write(self._sends(messages))
        self._owed += len(messages)
        if self._owed > MAX_OWED:  # their replies must not fill the helper's output pipe
            self._requests(b"", 0)

    @staticmethod
    def _check(word: str, rest: str) -> None:
        if word == "GONE":
            raise PeerGone(f"robotipc: the other brain is gone ({rest or 'unknown'})")
        if word == "ERR":
            raise RobotIPCError(f"robotipc: mqI refused the request: {rest}")

    @classmethod
    def _sent(cls, word: str, rest: str) -> None:
        cls._check(word, rest)
        if word != "OK":
            raise RobotIPCError(f"robotipc: unexpected reply to SEND: {word!r}")

    @classmethod
    def _received(cls, word: str, rest: str, timeout: float | None) -> str:
        cls._check(word, rest)
        if word == "TIMEOUT":
            raise ReceiveTimeout(f"robotipc: no message within {timeout} s")
        if word != "MSG":
            raise RobotIPCError(f"robotipc: unexpected reply to RECEIVE: {word!r}")
        return rest

    @staticmethod
    def _sends(messages: Sequence[str]) -> bytes:
        """The SEND requests of ``messages``; every one is checked before any is sent."""
        return b"".join(b"SEND %d\n" % len(data) + data
                        for data in [encode_message(m) for m in messages])

    def _one(self, request: bytes) -> tuple[str, str]:
        """``_requests(request, 1)``'s reply, the short way when no posted reply is owed."""
        if self._owed or self._fetching:
            return self._requests(request, 1)[0]
        self._write(request)
        self._broken = True  # until the reply has been read
        reply = self._reply()
        self._broken = False
        return reply

    def send(self, message: str) -> None:
        if type(message) is not str:
            encode_message(message)  # it says what is wrong
        data = message.encode("utf-8", "surrogatepass")
        if len(data) > MAX_MESSAGE:
            encode_message(message)
        word, rest = self._one(b"SEND %d\n%b" % (len(data), data))
        if word != "OK":
            self._sent(word, rest)

    def send_all(self, messages: Sequence[str]) -> None:
        for word, rest in self._requests(self._sends(messages), len(messages)):
            self._sent(word, rest)

    def receive(self, timeout: float | None = None) -> str:
        request = _RECEIVE if timeout is None else _receive_request(check_timeout(timeout))
        self._collect()  # what a prefetch found comes first
        if self._held:
            return self._held.popleft()
        word, rest = self._one(request)
        return rest if word == "MSG" else self._received(word, rest, timeout)

    def exchange(self, messages: Sequence[str], timeout: float | None = None) -> str:
        return self.receive_waiting(timeout, 1, messages)[0]

    def receive_all(self, count: int, sending: Sequence[str] = ()) -> list[str]:
        self._collect()
        if self._held:  # what is held comes first: keep the order
            return super().receive_all(count, sending)
        replies = self._requests(self._sends(sending) + b"RECEIVE\n" * count,
                                 len(sending) + count)
        sent, received = replies[: len(sending)], replies[len(sending) :]
        taken = []
        for word, rest in received:
            if word != "MSG":
                break
            taken.append(rest)
        try:
            for reply in sent:
                self._sent(*reply)
            if len(taken) < count:
                self._received(*received[len(taken)], None)  # it raises why: GONE, ERR
        except RobotIPCError:
            self._held.extend(taken)  # what came before the peer went stays for receive
            raise
        return taken

    def receive_waiting(self, timeout: float | None = None, most: int = 1,
                        sending: Sequence[str] = ()) -> list[str]:
        wait = check_timeout(timeout)
        self._collect()
        if self._held:  # what is to come is not the next message: keep the order
            self.send_all(sending)
            return [self._held.popleft() for _ in range(min(most, len(self._held)))]
        replies = self._requests(
            self._sends(sending) + _receive_request(wait) + b"RECEIVE 0\n" * (most - 1),
            len(sending) + most)
        sent, received = replies[: len(sending)], replies[len(sending) :]
        taken = [rest for word, rest in received if word == "MSG"]  # in order, gaps or not
        try:
            for reply in sent:
                self._sent(*reply)
        except PeerGone:
            self._held.extend(taken)  # it had sent these before it went: deliver them still
            raise
        if not taken:
            self._received(*received[0], timeout)  # it raises why: TIMEOUT, GONE, ERR
        return taken

    def query(self, timeout: float | None = None) -> bool:
        wait = 0.0 if timeout is None else check_timeout(timeout)
        self._collect()
        if self._held:
            return True
        [(word, rest)] = self._requests(b"QUERY\n" if wait == 0 else b"QUERY %d\n" % _ms(wait), 1)
        self._check(word, rest)
        if word not in ("YES", "NO"):
            raise RobotIPCError(f"robotipc: unexpected reply to QUERY: {word!r}")
        return word == "YES"

    def poll(self, seconds: float) -> bool:
        if self._poller is None:
            self._poller = select.poll()
            self._poller.register(self._in, select.POLLIN)
        self._poll_s = max(0.0, float(seconds))
        return self._poll_s > 0

    def prefetch(self, most: int) -> bool:
        if self._fetching or self._held or self._closed or self._broken:
            return False
        self._write(b"RECEIVE 0\n" * most)
        self._fetch_after, self._fetching = self._owed, most
        return True

    def prefetched(self) -> list[str]:
        self._collect()
        taken = list(self._held)
        self._held.clear()
        return taken

    def shutdown(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._held.clear()
        if not self._broken and self._proc.poll() is None:
            try:
                os.write(self._out, b"SHUTDOWN\n")
                # wait for BYE, but never for long: a helper mid-trouble is stopped below
                if select.select([self._in], [], [], 2.0)[0]:
                    self._line()
            except (OSError, RobotIPCError):
                pass
        self._finalizer()
        release(self)


def make_key(path: str | os.PathLike) -> None:
    """Write a new CURVE key file for a ZeroMQ bridge (mode 0600; an existing file stays).

    Both sides give the same file as ``key``: it is the run's shared secret, so copy it
    to the other machine as you would a password.
    """
    helper = mqi_path()
    if helper is None:
        raise BackendUnavailable("making keys needs the compiled mqI helper; " + _USE_DIRECT)
    done = subprocess.run([str(helper), "-K", str(path)], capture_output=True, text=True)
    if done.returncode != 0:
        raise RobotIPCError(f"robotipc: {done.stderr.strip().removeprefix('mqi: ')}")


def zmq_available() -> bool:
    """Whether this install's mqI helper has its ZeroMQ transport (it was built with libzmq)."""
    helper = mqi_path()
    if helper is None:
        return False
    probe = subprocess.run([str(helper), "-t", "zmq", "0"], capture_output=True, text=True,
                           check=False)
    return "built without ZeroMQ" not in probe.stderr
