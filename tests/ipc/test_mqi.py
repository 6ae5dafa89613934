"""The mqI helper on its own: its protocol, its exits, and garbage on its stdin."""

from __future__ import annotations

import os
import re
import signal
import subprocess

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import queue_exists

from snarpy import robotipc
from snarpy.resources import mqi_path

MQI = mqi_path()
FRAME = re.compile(rb"(READY [^\n]*|OK|NO|YES|BYE|TIMEOUT|GONE [^\n]*|ERR [^\n]*)\n|MSG (\d+)\n")


def start(prefix: str, *args: str) -> subprocess.Popen:
    return subprocess.Popen([str(MQI), "-p", prefix, *args], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def frames(out: bytes) -> list[bytes]:
    """Split helper output into whole frames; fail on anything else (a partial frame)."""
    result, pos = [], 0
    while pos < len(out):
        m = FRAME.match(out, pos)
        assert m, f"not a whole frame at byte {pos}: {out[pos:pos + 60]!r}"
        if m.group(2) is not None:
            end = m.end() + int(m.group(2))
            assert end <= len(out), "a MSG frame was cut short"
            result.append(out[pos:end])
            pos = end
        else:
            result.append(m.group(0))
            pos = m.end()
    return result


def test_a_typed_session_gets_a_reply_per_request(prefix):
    helper = start(prefix, "0", "5", "6")
    # stdin stays open: end of input means the parent has gone, and the helper quits
    helper.stdin.write(b"QUERY\nSEND 5\nhelloBOGUS\n\nRECEIVE 50\nSEND 3\na\nbSHUTDOWN\n")
    helper.stdin.flush()
    out = helper.stdout.read()
    assert helper.wait(timeout=10) == 0
    assert frames(out) == [
        b"READY 0 /%s.5 /%s.6 256\n" % (prefix.encode(), prefix.encode()),
        b"NO\n",
        b"OK\n",
        b"ERR unknown request 'BOGUS' (SEND n, RECEIVE [ms], QUERY [ms], SHUTDOWN)\n",
        b"TIMEOUT\n",
        b"OK\n",
        b"BYE\n",
    ]
    assert not queue_exists(f"/{prefix}.5") and not queue_exists(f"/{prefix}.6")


@pytest.mark.parametrize(
    ("request_line", "complaint"),
    [
        (b"SEND\n", b"ERR unknown request 'SEND'"),
        (b"SEND -4\n", b"ERR SEND wants a byte count"),
        (b"SEND 4x\n", b"ERR SEND wants a byte count"),
        (b"SEND 9" + b"9" * 30 + b"\n", b"ERR SEND wants a byte count"),
        (b"QUERY\x00\n", b"ERR a request line holds a NUL byte"),
        (b"SHUTDOWN\x00\n", b"ERR a request line holds a NUL byte"),
        (b"SEND 1\x00\n", b"ERR a request line holds a NUL byte"),
        (b"RECEIVE soon\n", b"ERR RECEIVE wants a wait in milliseconds"),
        (b"X" * 300 + b"\n", b"ERR request line longer than 256 bytes"),
        (b"query\n", b"ERR unknown request 'query'"),
        (b"QUERY soon\n", b"ERR QUERY wants a wait in milliseconds"),
        (b"QUERY -1\n", b"ERR QUERY wants a wait in milliseconds"),
    ],
)
def test_a_malformed_request_gets_an_error_and_the_helper_carries_on(
    prefix, request_line, complaint
):
    helper = start(prefix, "1", "5", "6")
    out, _ = helper.communicate(request_line + b"QUERY\n", timeout=10)
    replies = frames(out)
    assert replies[1].startswith(complaint)
    assert replies[-1] == b"NO\n"
    assert helper.returncode == 0


def test_a_send_cut_short_by_end_of_input_is_refused_whole(prefix):
    helper = start(prefix, "0", "5", "6")
    out, _ = helper.communicate(b"SEND 10\nabc", timeout=10)
    assert frames(out)[1:] == [b"ERR end of input inside a 10-byte SEND\n"]
    assert not queue_exists(f"/{prefix}.5")


@pytest.mark.parametrize(
    ("args", "complaint"),
    [
        ([], "usage: mqi"),
        (["2", "5", "6"], "AGENT must be 0 (higher brain) or 1 (lower brain)"),
        (["0", "5", "x"], "Q2 must be a positive integer"),
        (["0", "0", "6"], "Q1 must be a positive integer"),
        (["0", "5", "5"], "Q1 and Q2 must differ"),
    ],
)
def test_bad_startup_arguments_exit_2_with_a_reason(prefix, args, complaint):
    helper = start(prefix, *args)
    _, err = helper.communicate(timeout=10)
    assert helper.returncode == 2
    assert complaint in err.decode()


@pytest.mark.parametrize("how", ["SHUTDOWN", "eof", "SIGTERM", "SIGINT"])
def test_every_way_of_ending_unlinks_the_queues(prefix, how):
    helper = start(prefix, "0", "5", "6")
    assert helper.stdout.readline().startswith(b"READY")
    assert queue_exists(f"/{prefix}.5") and queue_exists(f"/{prefix}.6")
    if how == "SHUTDOWN":
        helper.stdin.write(b"SHUTDOWN\n")
        helper.stdin.flush()
        assert helper.stdout.readline() == b"BYE\n"
    elif how == "eof":
        helper.stdin.close()
    else:
        helper.send_signal(getattr(signal, how))
    status = helper.wait(timeout=5)
    assert status == {"SIGTERM": 128 + 15, "SIGINT": 128 + 2}.get(how, 0)
    assert not queue_exists(f"/{prefix}.5") and not queue_exists(f"/{prefix}.6")


def test_a_signal_while_blocked_in_a_full_send_still_unlinks(prefix):
    helper = start(prefix, "0", "5", "6")
    helper.stdout.readline()
    for _ in range(12):  # ten fit (one is the hello), then SEND blocks: nobody receives
        helper.stdin.write(b"SEND 1\nx")
    helper.stdin.flush()
    helper.send_signal(signal.SIGTERM)
    assert helper.wait(timeout=5) == 143
    assert not queue_exists(f"/{prefix}.5")


@pytest.mark.parametrize("length", [257, 65_535, 65_536, 65_537, 1_000_000])
def test_an_over_long_line_gets_one_error_and_none_of_it_runs(prefix, length):
    # what follows a 64 KiB read boundary used to run as a request of its own
    helper = start(prefix, "1", "5", "6")
    line = b"A" * (length - len(b"SHUTDOWN")) + b"SHUTDOWN"
    out, _ = helper.communicate(line + b"\nQUERY\n", timeout=10)
    assert frames(out)[1:] == [b"ERR request line longer than 256 bytes\n", b"NO\n"]
    assert helper.returncode == 0


def test_a_send_over_the_limit_is_refused_and_its_bytes_never_run_as_requests(prefix):
    limit = robotipc.bridge.MAX_MESSAGE
    body = b"SHUTDOWN\nSEND 1\nx" * (limit // 17 + 1)  # requests, if anyone ran them
    helper = start(prefix, "1", "5", "6")
    out, _ = helper.communicate(b"SEND %d\n" % len(body) + body + b"QUERY\n", timeout=30)
    assert frames(out)[1:] == [
        b"ERR SEND of %d bytes refused: a message is at most %d bytes\n" % (len(body), limit),
        b"NO\n",
    ]
    assert helper.returncode == 0


@settings(max_examples=80, deadline=None)
@given(garbage=st.binary(max_size=2000) | st.lists(
    st.sampled_from([b"SEND ", b"RECEIVE", b"QUERY", b"SHUTDOWN", b"\n", b"3", b"\x00",
                     b"99999", b" ", b"\r\n", b"RECEIVE 1", b"QUERY 1", b"\xff",
                     b"A" * 70_000, b"SEND 67108865\n", b"SEND 99999999999999999999\n",
                     b"RECEIVE 1000000000000001\n"]), max_size=40
).map(b"".join))
def test_garbage_on_stdin_never_crashes_hangs_or_cuts_a_frame(garbage):
    prefix = f"snarpyfuzz{os.getpid()}"
    helper = start(prefix, "0", "5", "6")
    try:
        out, _ = helper.communicate(garbage, timeout=10)
    finally:
        if helper.poll() is None:
            helper.kill()
            helper.wait()
            pytest.fail(f"mqi hung on {garbage!r}")
        robotipc.unlink_queues(f"/{prefix}.5", f"/{prefix}.6")
    assert helper.returncode == 0, f"status {helper.returncode} on {garbage!r}"
    frames(out)
    assert not queue_exists(f"/{prefix}.5")


def test_query_with_a_wait_answers_yes_when_a_message_arrives_and_leaves_it(prefix):
    lower = start(prefix, "1", "5", "6")
    higher = start(prefix, "0", "5", "6")
    try:
        assert lower.stdout.readline().startswith(b"READY")
        assert higher.stdout.readline().startswith(b"READY")
        lower.stdin.write(b"QUERY 100\n")  # nothing comes: NO once the wait is over
        lower.stdin.flush()
        assert lower.stdout.readline() == b"NO\n"
        lower.stdin.write(b"QUERY 60000\n")
        lower.stdin.flush()
        higher.stdin.write(b"SEND 4\nping")
        higher.stdin.flush()
        assert higher.stdout.readline() == b"OK\n"
        assert lower.stdout.readline() == b"YES\n"
        lower.stdin.write(b"QUERY\nRECEIVE 0\nSHUTDOWN\n")
        lower.stdin.flush()
        assert lower.stdout.read() == b"YES\nMSG 4\npingBYE\n"
    finally:
        for helper in (lower, higher):
            helper.stdin.close()
            helper.wait(timeout=10)
            helper.stdout.close()
            helper.stderr.close()


_REPLIES = st.lists(st.one_of(
    st.just(("OK", "")), st.just(("TIMEOUT", "")),
    st.tuples(st.just("GONE"), st.text("abcxyz", min_size=1, max_size=12)),
    st.tuples(st.just("MSG"), st.text(max_size=40)),
), min_size=1, max_size=12)


@settings(max_examples=200, deadline=None)
@given(replies=_REPLIES, cuts=st.lists(st.integers(min_value=1, max_value=400), max_size=8))
def test_the_client_reads_the_helpers_replies_however_they_are_cut(replies, cuts):
    # a request's replies come in one read or several, a frame cut anywhere: the client
    # takes each whole, the common ones (OK, MSG) straight off the front of what came
    from snarpy.robotipc import mqi

    def frame(word: str, rest: str) -> bytes:
        if word == "MSG":
            data = rest.encode("utf-8", "surrogatepass")
            return b"MSG %d\n%b" % (len(data), data)
        return f"{word} {rest}".strip().encode() + b"\n"

    out = b"".join(frame(*r) for r in replies)
    chunks, at = [], 0
    for cut in sorted(cuts):
        if at < cut < len(out):
            chunks.append(out[at:cut])
            at = cut
    chunks.append(out[at:])

    reader = object.__new__(mqi.MqiBridge)
    reader._buffer, reader._in = bytearray(), -1
    fed = iter(chunks)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(mqi, "_read", lambda fd, n: next(fed))
        mp.setattr(mqi.os, "read", lambda fd, n: next(fed))
        assert [reader._reply() for _ in replies] == [tuple(r) for r in replies]
    assert not reader._buffer and next(fed, None) is None
