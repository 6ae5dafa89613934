"""mqI's ZeroMQ transport: the same requests and replies over tcp:// and ipc://, between
two real brain processes with their own real helpers, and what happens when one dies.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest
from support import require, wait_until

from snarpy import robotipc
from snarpy.resources import mqi_path

MQI_SOURCES = Path(__file__).resolve().parents[2] / "mqi"
SPECIAL = ["", "two\nlines\n", "nul\x00inside", "ünïcødé → 🤖", "y" * 8184, "z" * 100_000]


@pytest.fixture(autouse=True)
def _needs_zmq():
    require(robotipc.zmq_available(), "mqI built with ZeroMQ",
            "apt-get install libzmq3-dev, then reinstall snarpy")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(params=["tcp", "ipc"])
def endpoint(request, tmp_path) -> str:
    if request.param == "tcp":
        return f"tcp://127.0.0.1:{free_port()}"
    return f"ipc://{tmp_path}/run.sock"


def zmq_bridge(agent: int, endpoint: str) -> robotipc.Bridge:
    return robotipc.open_bridge(agent, transport="zmq", endpoint=endpoint)


def echo_all(bridge, messages) -> None:
    for message in messages:
        bridge.send(message)
        assert bridge.receive(timeout=10) == message
    bridge.send("END")
    assert bridge.receive(timeout=10) == "BYE"


@pytest.mark.parametrize("we", [0, 1])
def test_messages_round_trip_whole_and_in_order(peers, endpoint, we):
    peer = peers("echo", 1 - we, 1, 2, "unused", f"mqi@{endpoint}")
    with zmq_bridge(we, endpoint) as bridge:
        echo_all(bridge, [*SPECIAL, *(f"MOVE {i}" for i in range(2000))])
    assert peer.finish() == 0
    if endpoint.startswith("ipc://"):
        assert wait_until(lambda: not Path(endpoint[6:]).exists())  # the socket file went


def test_query_waits_for_a_message_without_taking_it(peers, endpoint):
    peers("ask", 1, 1, 2, "unused", f"mqi@{endpoint}")
    with zmq_bridge(0, endpoint) as bridge:
        assert bridge.query(timeout=0.2) is False
        bridge.send("send later")
        assert bridge.query(timeout=30) is True
        assert bridge.receive(timeout=1) == "later"
        bridge.send("END")


def children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (a brain's mqI helper)."""
    found = []
    for entry in os.listdir("/proc"):
        try:
            fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if entry.isdigit() and int(fields[1]) == pid:
            found.append(int(entry))
    return found


@pytest.mark.parametrize("victim", [0, 1])
@pytest.mark.parametrize(("part", "why"), [("brain", "shut down"), ("helper", "silent")])
def test_killing_either_side_is_peer_gone_within_seconds(peers, endpoint, victim, part, why):
    # A killed brain's helper sees its stdin end and says bye; a killed helper says
    # nothing, and falls silent: its heartbeats stop.
    peer = peers("hold", victim, 1, 2, "unused", f"mqi@{endpoint}")
    with zmq_bridge(1 - victim, endpoint) as bridge:
        assert bridge.receive(timeout=30) == "up"
        (helper,) = children(peer.proc.pid)
        os.kill(peer.proc.pid if part == "brain" else helper, signal.SIGKILL)
        start = time.monotonic()
        with pytest.raises(robotipc.PeerGone, match=why):
            bridge.receive(timeout=10)  # a ReceiveTimeout would mean it went unnoticed
        assert time.monotonic() - start < 10
    peer.finish()


def test_a_second_client_can_neither_listen_in_nor_inject(peers):
    endpoint = f"tcp://127.0.0.1:{free_port()}"
    with zmq_bridge(1, endpoint) as lower:
        real = zmq_bridge(0, endpoint)
        real.send("hello")
        assert lower.receive(timeout=10) == "hello"
        intruder = subprocess.Popen([str(mqi_path()), "-t", "zmq", "-c", endpoint, "0"],
                                    stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        try:
            intruder.stdin.write(b"SEND 3\nEND\nRECEIVE 1500\nSHUTDOWN\n")
            intruder.stdin.flush()
            lower.send("for the real peer only")
            replies = [intruder.stdout.readline() for _ in range(4)]
        finally:
            intruder.kill()
            intruder.wait()
        assert replies[1:] == [b"OK\n", b"TIMEOUT\n", b"BYE\n"]
        assert real.receive(timeout=10) == "for the real peer only"
        assert lower.query(timeout=0.5) is False  # the intruder's END never arrived
        real.shutdown()


def test_the_direct_back_end_says_it_does_not_speak_zmq():
    with pytest.raises(robotipc.BackendUnavailable, match="direct back end carries POSIX"):
        robotipc.open_bridge(0, backend="direct", transport="zmq", endpoint="tcp://127.0.0.1:1")


def test_a_zmq_bridge_needs_an_endpoint_and_a_known_transport():
    with pytest.raises(robotipc.RobotIPCError, match="needs an endpoint"):
        robotipc.open_bridge(0, transport="zmq")
    with pytest.raises(robotipc.RobotIPCError, match="unknown robotipc transport 'carrier'"):
        robotipc.open_bridge(0, 1, 2, transport="carrier")


def test_a_bad_endpoint_is_one_clear_error():
    with pytest.raises(robotipc.RobotIPCError, match="cannot listen on nowhere:5"):
        zmq_bridge(1, "nowhere:5")


def test_curve_keys_let_only_key_holders_talk(peers, tmp_path):
    key = tmp_path / "run.key"
    robotipc.make_key(key)
    assert key.stat().st_mode & 0o777 == 0o600
    endpoint = f"tcp://127.0.0.1:{free_port()}"
    with robotipc.open_bridge(1, transport="zmq", endpoint=endpoint, key=str(key)) as lower:
        keyless = zmq_bridge(0, endpoint)
        # both sides are told at once that the keys differ, and nothing got through
        with pytest.raises(robotipc.PeerGone, match="different keys"):
            keyless.receive(timeout=10)
        with pytest.raises(robotipc.PeerGone, match="different keys"):
            lower.receive(timeout=10)
        keyless.shutdown()
    endpoint = f"tcp://127.0.0.1:{free_port()}"
    with robotipc.open_bridge(1, transport="zmq", endpoint=endpoint, key=str(key)) as lower:
        with robotipc.open_bridge(0, transport="zmq", endpoint=endpoint, key=str(key)) as higher:
            higher.send("DISTANCEQ")
            assert lower.receive(timeout=10) == "DISTANCEQ"


def test_another_key_is_told_on_both_sides_and_ignored_once_a_run_is_on(tmp_path):
    ours, theirs = tmp_path / "ours", tmp_path / "theirs"
    robotipc.make_key(ours)
    robotipc.make_key(theirs)
    endpoint = f"tcp://127.0.0.1:{free_port()}"
    with robotipc.open_bridge(1, transport="zmq", endpoint=endpoint, key=str(ours)) as lower:
        with robotipc.open_bridge(0, transport="zmq", endpoint=endpoint, key=str(ours)) as real:
            real.send("up")
            assert lower.receive(timeout=10) == "up"
            stranger = subprocess.Popen(
                [str(mqi_path()), "-t", "zmq", "-c", endpoint, "-k", str(theirs), "0"],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE)
            try:
                stranger.stdin.write(b"RECEIVE 10000\nSHUTDOWN\n")
                stranger.stdin.flush()
                replies = [stranger.stdout.readline().strip() for _ in range(3)]
            finally:
                stranger.kill()
                stranger.wait()
            assert replies[1:] == [
                b"GONE the handshake with the other side failed: the two sides have "
                b"different keys (-k), or only one of them has a key", b"BYE"]
            assert lower.query(timeout=1.5) is False  # still with its peer, nothing came
            lower.send("still here")
            assert real.receive(timeout=10) == "still here"


def test_without_libzmq_mqi_says_what_to_install(tmp_path):
    cc = subprocess.run(["sh", "-c", "command -v cc || command -v gcc"], capture_output=True,
                        text=True).stdout.strip()
    require(bool(cc), "a C compiler", "apt-get install gcc")
    exe = tmp_path / "mqi"
    sources = [str(p) for p in sorted(MQI_SOURCES.glob("*.c"))]
    subprocess.run([cc, "-std=c11", "-D_POSIX_C_SOURCE=200809L", "-D_DEFAULT_SOURCE", "-o",
                    str(exe), *sources, "-lrt"], check=True)
    done = subprocess.run([str(exe), "-t", "zmq", "-l", "tcp://127.0.0.1:5555", "1"],
                          capture_output=True, text=True, timeout=10)
    assert done.returncode == 2
    assert done.stderr.splitlines() == [
        "mqi: -t zmq: this mqI was built without ZeroMQ (install libzmq3-dev, then "
        "reinstall snarpy)"
    ]
