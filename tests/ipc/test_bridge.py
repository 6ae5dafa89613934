"""The bridge between two real brain processes, each with its own real robotipc side.

Every test starts a second OS process (tests/ipc/peer.py) as the other brain; with the
``mqi`` back end each side runs its own mqI helper, as the paper's architecture does.
"""

from __future__ import annotations

import math
import os
import signal
import threading
import time

import posix_ipc
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from support import TESTS, queue_exists, wait_until

from snarpy import robotipc

BACKENDS = ["mqi", "direct"]
PAIRS = [(a, b) for a in BACKENDS for b in BACKENDS]

SPECIAL = [
    "",
    "\n",
    "two\nlines\n",
    "nul\x00inside\x00",
    "\x00",
    "ünïcødé → 机器人 🤖",
    "x" * 8183,  # exactly one queue chunk
    "y" * 8184,  # one byte more than a chunk
    "z" * 100_000,
    "é" * 50_000,  # 100 KB of two-byte characters
]


def echo_all(bridge, messages) -> None:
    """Bounce each message off an echo peer, check it came back whole, then end the peer."""
    for message in messages:
        bridge.send(message)
        assert bridge.receive(timeout=10) == message
    bridge.send("END")
    assert bridge.receive(timeout=10) == "BYE"


@pytest.mark.parametrize("backend", BACKENDS)
def test_ten_thousand_round_trips_arrive_intact_and_in_order(prefix, peers, backend):
    peer = peers("echo", 1, 1, 2, prefix, backend)
    with robotipc.initialize(0, 1, 2, backend=backend, prefix=prefix) as bridge:
        echo_all(bridge, (f"MOVE {i} {i * 0.001:.3f}" for i in range(10_000)))
    assert peer.finish() == 0


@pytest.mark.parametrize(("ours", "theirs"), PAIRS)
def test_awkward_messages_round_trip_exactly_across_back_ends(prefix, peers, ours, theirs):
    peer = peers("echo", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        echo_all(bridge, SPECIAL)
    assert peer.finish() == 0


@pytest.mark.parametrize(("ours", "theirs"), PAIRS)
def test_a_directive_and_its_answer_go_at_once_as_the_same_messages(prefix, peers, ours, theirs):
    # send_all, exchange and receive_all are send and receive, several at a time: the
    # other side sees (and answers) each message as its own, in order
    peer = peers("echo", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        bridge.send_all(["MOVE", "0.5", "two\nlines", ""])
        assert bridge.receive_all(3) == ["MOVE", "0.5", "two\nlines"]
        assert bridge.exchange(["DISTANCEQ", "front"], timeout=10) == ""  # the last echo
        assert bridge.receive_all(1) == ["DISTANCEQ"] and bridge.query(timeout=10)
        assert bridge.exchange([], timeout=10) == "front"
        assert bridge.receive_all(0) == [] and bridge.query() is False
        with pytest.raises(robotipc.RobotIPCError, match="send wants a str"):
            bridge.send_all(["MOVE", 0.5])  # checked before anything is sent
        assert bridge.exchange(["SLEEP"], timeout=10) == "SLEEP"
        bridge.send("END")
        assert bridge.receive(timeout=10) == "BYE"
    assert peer.finish() == 0


@pytest.mark.parametrize(("ours", "theirs"), PAIRS)
def test_receive_waiting_takes_what_has_come_in_order_and_waits_only_for_the_first(
    prefix, peers, ours, theirs
):
    peer = peers("echo", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        with pytest.raises(robotipc.ReceiveTimeout):
            bridge.receive_waiting(0.1, most=3)
        sent = ["MOVE", "0.5", "0.0", "SLEEP", "0.25"]
        taken = bridge.receive_waiting(10, most=2, sending=sent)
        assert 1 <= len(taken) <= 2  # the first, and what had come after it
        while len(taken) < len(sent):
            taken += bridge.receive_waiting(10, most=8)
        assert taken == sent
        bridge.send("END")
        assert bridge.receive_waiting(10, most=8) == ["BYE"]
    assert peer.finish() == 0


@pytest.mark.parametrize(("ours", "theirs"), PAIRS)
def test_posted_messages_arrive_in_order_and_a_peer_gone_is_heard_of_next(
    prefix, peers, ours, theirs
):
    peer = peers("echo", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        bridge.post(["one", "two"])
        bridge.post(["three"])
        assert bridge.receive_all(3) == ["one", "two", "three"]
        bridge.post(["END"])
        assert bridge.receive(timeout=10) == "BYE"
        assert peer.finish() == 0  # it has gone
        with pytest.raises(robotipc.PeerGone):
            bridge.post(["anyone there?"])  # mqi: it is not known yet ...
            bridge.receive(timeout=5)  # ... until the next request


@pytest.mark.parametrize(("ours", "theirs"), PAIRS)
def test_a_prefetch_takes_what_has_come_and_gives_it_first_in_order(prefix, peers, ours,
                                                                   theirs):
    # mqi asks its helper and reads the answer later; direct declines (it is a hint)
    peer = peers("echo", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        bridge.post(["one", "two", "three"])
        taken = []
        while len(taken) < 3:  # each prefetch finds what had come back by then
            asked = bridge.prefetch(8)
            assert asked == (ours == "mqi")
            taken += bridge.prefetched() if asked else [bridge.receive(timeout=10)]
        assert taken == ["one", "two", "three"]
        bridge.post(["four", "five"])
        assert bridge.query(timeout=10)  # "four" is back
        bridge.prefetch(1)
        bridge.post(["six"])  # its SEND's reply comes after the prefetch's
        assert bridge.receive_all(3) == ["four", "five", "six"]  # what it took, first
        bridge.post(["END"])
        assert bridge.receive(timeout=10) == "BYE"
        assert peer.finish() == 0
        if bridge.prefetch(8):
            assert bridge.prefetched() == []  # the peer's going is the next receive's
        with pytest.raises(robotipc.PeerGone):
            bridge.receive(timeout=5)


@pytest.mark.parametrize(("ours", "theirs"), PAIRS)
def test_a_bridge_that_polls_before_it_blocks_still_waits_times_out_and_keeps_order(
    prefix, peers, ours, theirs
):
    peer = peers("echo", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        assert bridge.poll(0.01) == (ours == "mqi")  # direct declines the hint
        with pytest.raises(robotipc.ReceiveTimeout):
            bridge.receive(timeout=0.05)  # nothing comes: polled, then waited, in time
        echo_all(bridge, (f"DISTANCEQ {i}" for i in range(200)))
        assert peer.finish() == 0
        with pytest.raises(robotipc.PeerGone):
            bridge.receive(timeout=5)


@pytest.mark.parametrize(("ours", "theirs"), PAIRS)
def test_query_is_false_until_the_other_side_sends(prefix, peers, ours, theirs):
    peers("ask", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        assert bridge.query() is False
        bridge.send("send hello")
        assert wait_until(bridge.query), "query() never saw the answer"
        assert bridge.query() is True  # asking again does not consume it
        assert bridge.receive(timeout=5) == "hello"
        assert bridge.query() is False
        bridge.send("END")


@pytest.mark.parametrize(("ours", "theirs"), [("mqi", "mqi"), ("direct", "direct")])
def test_send_blocks_while_the_queue_is_full_until_the_other_side_receives(
    prefix, peers, ours, theirs
):
    peer = peers("wait", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        assert bridge.receive(timeout=10) == "up"
        total = 14
        sent: list[int] = []

        def sender() -> None:
            bridge.send(f"expect {total - 1}")
            for i in range(1, total):
                bridge.send(str(i))
                sent.append(i)

        thread = threading.Thread(target=sender, daemon=True)
        thread.start()
        # The queue holds 10 (our hello may still take one until the peer first reads);
        # the receiving helper may hold one more ahead of receive().
        assert wait_until(lambda: len(sent) >= 8)
        time.sleep(0.5)
        assert thread.is_alive(), "every send returned although nobody received"
        assert 8 <= len(sent) <= 10
        peer.go()
        thread.join(timeout=10)
        assert not thread.is_alive()
        answer = bridge.receive(timeout=10)
        assert answer == f"got {total - 1} " + ",".join(str(i) for i in range(1, total))
        bridge.send("done")
    assert peer.finish() == 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_shutdown_removes_both_queues(prefix, backend):
    bridge = robotipc.initialize(0, 7, 8, backend=backend, prefix=prefix)
    assert queue_exists(f"/{prefix}.7") and queue_exists(f"/{prefix}.8")
    bridge.shutdown()
    assert not queue_exists(f"/{prefix}.7")
    assert not queue_exists(f"/{prefix}.8")
    bridge.shutdown()  # twice is harmless


@pytest.mark.skipif(not os.path.ismount("/dev/mqueue"), reason="needs /dev/mqueue to read modes")
@pytest.mark.parametrize("backend", BACKENDS)
def test_queues_are_private_to_their_user(prefix, backend):
    with robotipc.initialize(0, 7, 8, backend=backend, prefix=prefix):
        for ident in (7, 8):
            assert os.stat(f"/dev/mqueue/{prefix}.{ident}").st_mode & 0o777 == 0o600


KILLS = [(ours, theirs, "process") for ours, theirs in PAIRS] + [
    (ours, "mqi", "helper") for ours in BACKENDS  # only mqi has a helper to kill
]


@pytest.mark.parametrize(("ours", "theirs", "victim"), KILLS)
def test_killing_the_other_side_is_a_clear_error_within_a_second(
    prefix, peers, ours, theirs, victim
):
    peer = peers("hold", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        assert bridge.receive(timeout=10) == "up"
        if victim == "process":
            os.kill(peer.proc.pid, signal.SIGKILL)
        else:
            helper = _child_pids(peer.proc.pid)
            assert len(helper) == 1
            os.kill(helper[0], signal.SIGKILL)
        with pytest.raises(robotipc.PeerGone, match="gone"):
            bridge.receive(timeout=1.0)  # a ReceiveTimeout here would mean it went unnoticed
        with pytest.raises(robotipc.PeerGone):
            bridge.query()
        with pytest.raises(robotipc.PeerGone):
            bridge.send("anyone there?")
    peer.finish()
    # a peer whose helper was SIGKILLed cannot unlink; the survivor's shutdown did


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_send_blocked_on_a_full_queue_ends_when_the_receiver_dies(prefix, peers, backend):
    peer = peers("wait", 1, 1, 2, prefix, backend)  # never released to receive
    with robotipc.initialize(0, 1, 2, backend=backend, prefix=prefix) as bridge:
        assert bridge.receive(timeout=10) == "up"
        outcome: list[BaseException] = []

        def flood() -> None:
            try:
                for i in range(100):  # far more than the queue holds
                    bridge.send(f"{i}")
            except robotipc.RobotIPCError as error:
                outcome.append(error)

        thread = threading.Thread(target=flood, daemon=True)
        thread.start()
        time.sleep(0.3)
        assert thread.is_alive() and not outcome  # blocked: the peer is not receiving
        os.kill(peer.proc.pid, signal.SIGKILL)
        thread.join(timeout=30)  # a busy machine may be slow to run it, not wrong
        assert not thread.is_alive(), "the blocked send never noticed the peer's death"
        assert isinstance(outcome[0], robotipc.PeerGone)
    peer.finish()


def _child_pids(pid: int) -> list[int]:
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        children = []
        for stat in os.listdir("/proc"):
            if stat.isdigit():
                try:
                    fields = open(f"/proc/{stat}/stat").read().rsplit(")", 1)[1].split()
                except OSError:
                    continue
                if int(fields[1]) == pid:
                    children.append(int(stat))
        if children:
            return children
        time.sleep(0.05)
    return []


def test_our_own_helper_dying_is_a_clear_error(prefix):
    with robotipc.initialize(0, 1, 2, backend="mqi", prefix=prefix) as bridge:
        bridge._proc.kill()
        with pytest.raises(robotipc.PeerGone, match="mqI helper exited"):
            bridge.receive(timeout=5)
        with pytest.raises(robotipc.RobotIPCError):
            bridge.send("x")


def test_our_own_helper_gone_before_a_prefetch_is_a_clear_error_and_leaves_no_queue(prefix):
    with robotipc.initialize(0, 1, 2, backend="mqi", prefix=prefix) as bridge:
        bridge._proc.kill()
        bridge._proc.wait()
        with pytest.raises(robotipc.PeerGone, match="mqI helper exited"):
            bridge.prefetch(6)  # nothing reads the requests
        assert bridge.prefetched() == []  # it asked for nothing: nothing is owed or lost
        with pytest.raises(robotipc.RobotIPCError, match="broke earlier"):
            bridge.receive(timeout=1)
    assert not queue_exists(robotipc.queue_name(1, prefix))
    assert not queue_exists(robotipc.queue_name(2, prefix))


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_message_left_by_an_earlier_run_is_never_delivered(prefix, peers, backend):
    # An earlier run crashed: its helper (long dead) said hello and sent data that was
    # never read, and something else left raw bytes on the queue.
    stale = posix_ipc.MessageQueue(f"/{prefix}.2", posix_ipc.O_CREAT, mode=0o600,
                                   max_messages=10, max_message_size=8192)
    old_nonce = b"OLDRUN!!"
    stale.send(b"H" + old_nonce + b"999999 12345")
    stale.send(b"D" + old_nonce + b"STALE from the earlier run")
    stale.send(b"D" + b"\x00" * 8 + b"no hello ever came for this")
    stale.send(b"garbage")
    stale.close()
    peer = peers("echo", 1, 1, 2, prefix, backend)
    with robotipc.initialize(0, 1, 2, backend=backend, prefix=prefix) as bridge:
        echo_all(bridge, ["fresh"])
    peer.finish()


def test_two_bridges_on_different_identifiers_do_not_cross_talk(prefix, peers):
    peers("tagged", 1, 11, 12, prefix, "mqi")
    peers("tagged", 1, 21, 22, prefix, "direct")
    one = robotipc.open_bridge(0, 11, 12, "mqi", prefix)
    two = robotipc.open_bridge(0, 21, 22, "direct", prefix)
    try:
        for i in range(200):
            one.send(f"a{i}")
            two.send(f"b{i}")
            assert two.receive(timeout=10) == f"21:b{i}"
            assert one.receive(timeout=10) == f"11:a{i}"
        for bridge in (one, two):
            bridge.send("END")
            assert bridge.receive(timeout=10) == "BYE"
    finally:
        one.shutdown()
        two.shutdown()


@pytest.fixture(scope="module")
def echo_bridge(tmp_path_factory):
    """One echo peer for many hypothesis examples (starting a process per example is slow)."""
    import subprocess
    import sys

    prefix = f"snarpyhyp{os.getpid()}"
    proc = subprocess.Popen([sys.executable, str(TESTS / "ipc" / "peer.py"), "echo", "1", "1",
                             "2", prefix, "direct"])
    bridge = robotipc.open_bridge(0, 1, 2, "mqi", prefix)
    yield bridge
    bridge.send("END")
    bridge.receive(timeout=10)
    bridge.shutdown()
    proc.wait(timeout=10)


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(alphabet=st.characters(), max_size=3000).filter(lambda t: t != "END"))
def test_any_unicode_text_round_trips_exactly(echo_bridge, text):
    # (END would end the echo peer: it is the one word the peer reads as an order)
    echo_bridge.send(text)
    assert echo_bridge.receive(timeout=10) == text


def test_receive_timeout_is_its_own_error(prefix):
    with robotipc.initialize(0, 1, 2, backend="mqi", prefix=prefix) as bridge:
        with pytest.raises(robotipc.ReceiveTimeout):
            bridge.receive(timeout=0.05)
        bridge.send("still usable after a timeout")  # nobody reads it; it is unlinked


@pytest.mark.parametrize("backend", BACKENDS)
def test_bad_arguments_say_what_is_wrong(prefix, backend):
    with pytest.raises(robotipc.RobotIPCError, match="agent must be 0"):
        robotipc.initialize(2, 1, 2, backend=backend, prefix=prefix)
    with pytest.raises(robotipc.RobotIPCError, match="must differ"):
        robotipc.initialize(0, 3, 3, backend=backend, prefix=prefix)
    with pytest.raises(robotipc.RobotIPCError, match="positive integer"):
        robotipc.initialize(0, 0, 3, backend=backend, prefix=prefix)


def test_an_unknown_back_end_is_named(prefix):
    with pytest.raises(robotipc.RobotIPCError, match="unknown robotipc back end 'carrier'"):
        robotipc.initialize(0, 1, 2, backend="carrier", prefix=prefix)


def test_without_a_helper_mqi_says_why_and_direct_still_works(prefix, monkeypatch):
    monkeypatch.setattr(robotipc.mqi, "mqi_path", lambda: None)
    with pytest.raises(robotipc.BackendUnavailable, match="no compiled mqI helper"):
        robotipc.initialize(0, 1, 2, backend="mqi", prefix=prefix)
    with robotipc.initialize(0, 1, 2, backend="auto", prefix=prefix) as bridge:
        assert isinstance(bridge, robotipc.DirectBridge)


def test_module_level_calls_use_the_initialized_bridge(prefix, peers):
    peers("echo", 1, 1, 2, prefix, "mqi")
    robotipc.initialize(0, 1, 2, prefix=prefix)
    robotipc.send("DISTANCEQ")
    assert robotipc.receive(timeout=10) == "DISTANCEQ"
    assert robotipc.query() is False
    robotipc.send("END")
    assert robotipc.receive(timeout=10) == "BYE"
    robotipc.shutdown()
    with pytest.raises(robotipc.RobotIPCError, match="initialize"):
        robotipc.send("x")


@pytest.mark.parametrize(("backend", "step"), [("direct", "_push_hello"), ("mqi", "_line")])
def test_an_interrupt_while_a_bridge_opens_leaves_no_queue_and_no_helper(
    prefix, monkeypatch, backend, step
):
    cls = robotipc.DirectBridge if backend == "direct" else robotipc.MqiBridge

    def interrupted(self, *args):
        raise KeyboardInterrupt  # Ctrl-C, or a launcher's SIGTERM, at the worst moment

    monkeypatch.setattr(cls, step, interrupted)
    with pytest.raises(KeyboardInterrupt):
        robotipc.open_bridge(1, 7, 8, backend, prefix)
    monkeypatch.undo()
    assert wait_until(lambda: not queue_exists(f"/{prefix}.7") and not queue_exists(f"/{prefix}.8"))


@pytest.mark.parametrize(("ours", "theirs"), PAIRS)
def test_query_with_a_timeout_waits_for_a_message_without_taking_it(prefix, peers, ours, theirs):
    peers("ask", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        assert bridge.query(timeout=0.1) is False
        bridge.send("send later")
        assert bridge.query(timeout=30) is True
        assert bridge.query() is True  # still there: the wait took nothing
        assert bridge.receive(timeout=5) == "later"
        bridge.send("send forever")
        assert robotipc.query(math.inf) is True  # the module-level call, waiting for ever
        assert bridge.receive(timeout=math.inf) == "forever"
        bridge.send("END")


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_waiting_query_sees_the_other_side_die(prefix, peers, backend):
    peer = peers("hold", 1, 1, 2, prefix, backend)
    with robotipc.initialize(0, 1, 2, backend=backend, prefix=prefix) as bridge:
        assert bridge.receive(timeout=10) == "up"
        os.kill(peer.proc.pid, signal.SIGKILL)
        with pytest.raises(robotipc.PeerGone):
            bridge.query(timeout=30)
    peer.finish()


@pytest.mark.parametrize(("ours", "theirs"), PAIRS)
def test_a_message_over_the_limit_is_refused_before_anything_is_sent(prefix, peers, ours, theirs):
    peer = peers("echo", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend=ours, prefix=prefix) as bridge:
        too_long = "x" * (robotipc.bridge.MAX_MESSAGE + 1)
        with pytest.raises(robotipc.RobotIPCError, match="at most 67108864 bytes.*nothing"):
            bridge.send(too_long)
        echo_all(bridge, ["after", "x" * 1000])  # still usable; nothing stray arrived
    assert peer.finish() == 0


@pytest.mark.parametrize("theirs", BACKENDS)
def test_a_receiver_drops_an_over_long_message_whole_never_its_tail(prefix, peers, theirs):
    # A sender that skips the check (an old or hostile client) streams too many chunks.
    peer = peers("echo", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend="direct", prefix=prefix) as bridge:
        room = bridge._room
        chunk = b"C" + bridge._nonce + b"t" * room
        bridge.send("hello")
        assert bridge.receive(timeout=10) == "hello"
        for _ in range(robotipc.bridge.MAX_MESSAGE // room + 1):
            bridge._put(chunk)
        bridge._put(b"D" + bridge._nonce + b"tail")
        echo_all(bridge, ["after"])  # the echo of a tail would come first
    assert peer.finish() == 0


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("bad", [math.nan, -1, -0.001, "soon", True, [1]])
def test_a_bad_timeout_is_the_same_clear_error_on_both_back_ends(prefix, backend, bad):
    with robotipc.initialize(0, 1, 2, backend=backend, prefix=prefix) as bridge:
        for call in (bridge.receive, bridge.query):
            with pytest.raises(robotipc.RobotIPCError, match="timeout") as caught:
                call(bad)
            assert type(caught.value) is robotipc.RobotIPCError  # not a ReceiveTimeout
        assert bridge.query() is False  # still usable


@pytest.mark.parametrize("backend", BACKENDS)
def test_infinite_and_very_long_timeouts_wait_on_both_back_ends(prefix, peers, backend):
    peers("ask", 1, 1, 2, prefix, backend)
    with robotipc.initialize(0, 1, 2, backend=backend, prefix=prefix) as bridge:
        for timeout in (math.inf, 2 * 86400.0, 1e300):
            bridge.send(f"send {timeout}")
            assert bridge.receive(timeout=timeout) == str(timeout)
        bridge.send("END")


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("bad", [b"bytes", 5, None, ["MOVE"]])
def test_sending_something_that_is_not_text_is_a_clear_error(prefix, peers, backend, bad):
    peer = peers("echo", 1, 1, 2, prefix, backend)
    with robotipc.initialize(0, 1, 2, backend=backend, prefix=prefix) as bridge:
        with pytest.raises(robotipc.RobotIPCError, match="send wants a str, got"):
            bridge.send(bad)
        echo_all(bridge, ["still fine"])
    assert peer.finish() == 0


@pytest.mark.parametrize("theirs", BACKENDS)
def test_direct_s_short_way_sends_only_what_fits_and_leaves_the_rest_to_the_long_way(
    prefix, peers, theirs
):
    # direct sends a text that fits one queue message to a live peer in one call; one
    # that is too long (by a byte, or in two-byte characters), or no text at all, goes
    # the general way, as if the short one were not there
    peer = peers("echo", 1, 1, 2, prefix, theirs)
    with robotipc.initialize(0, 1, 2, backend="direct", prefix=prefix) as bridge:
        messages = ["hello", "a" * bridge._room, "b" * (bridge._room + 1),
                    "é" * (bridge._room // 2 + 1)]
        for message in messages:
            bridge._last_check = 0.0  # a liveness check now: the short way is open
            bridge._check_peer(time.monotonic())
            assert bridge._fast_until > time.monotonic()
            with pytest.raises(robotipc.RobotIPCError, match="send wants a str, got bytes"):
                bridge.send(message.encode())
            bridge.send(message)
            assert bridge.receive(timeout=10) == message
        echo_all(bridge, [])
    assert peer.finish() == 0
