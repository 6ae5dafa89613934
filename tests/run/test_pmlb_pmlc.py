"""PMLb in this process against the real PMLc brain in a real lower-brain process.

Each side runs its own mqI helper, so this is the paper's Figure 2 minus the KL: the
higher brain's PMLb asks distances and moves the Pioneer, the lower brain answers.
"""

from __future__ import annotations

import json
import math
import signal

import pytest
from support import queue_exists

from snarpy import robotipc
from snarpy.launcher import LowerBrain
from snarpy.launcher.higher import _handshake
from snarpy.pml import directives, pmlb


@pytest.fixture
def lower(prefix, tmp_path):
    """A lower brain (PMLc in `walls`) on queues 1 and 2, and a PMLb talking to it."""
    brain = LowerBrain(["--world", "walls", "--duration", "600", "--out", str(tmp_path),
                        "--set", "q1=1", "--set", "q2=2", "--set", f"prefix={prefix}"])
    bridge = robotipc.open_bridge(0, 1, 2, backend="mqi", prefix=prefix)
    link = pmlb.PMLb(bridge)
    try:
        _handshake(link, brain)
        yield link, brain, tmp_path
    finally:
        bridge.shutdown()
        brain.stop(timeout=10)
        brain.close()


def test_pmlb_moves_the_pioneer_and_reads_its_sonars(lower):
    link, brain, out = lower
    x0, y0, _ = link.pose()
    front = link.ask_distance("front")
    assert 0 < front < 10  # robot units: the room is a few metres across
    for _ in range(8):  # two seconds of the paper's straight: basic-move-step 0.5 0.0
        link.basic_move_step(0.5, 0.0)
    assert link.slept == pytest.approx(2.0)
    x1, y1, _ = link.pose()
    assert math.hypot(x1 - x0, y1 - y0) > 0.3  # half speed is about 0.37 m/s
    link.stop()
    link.end()
    assert brain.proc.wait(timeout=30) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sim_seconds"] == pytest.approx(2.0, abs=0.11)
    assert summary["directives"]["SLEEP"] == 8


def test_a_refused_directive_is_a_clear_error_and_the_brain_carries_on(lower):
    link, _, _ = lower
    with pytest.raises(pmlb.PMLcError, match="unknown sensor group 'sideways'"):
        link.ask_distance("sideways")
    assert link.ask_distance("left-front") > 0
    with pytest.raises(directives.DirectiveError, match="finite number"):
        link.tell_move(float("nan"), 0.0)  # refused before it reaches the robot
    assert len(link.pose()) == 3


def test_distances_asked_together_are_the_ones_asked_one_by_one(lower):
    # while PMLb does not sleep the world is frozen: the same readings either way
    link, brain, out = lower
    groups = ("front", "left-front", "right-front")
    one_by_one = [link.ask_distance(group) for group in groups]
    assert link.ask_distances(*groups) == one_by_one
    with pytest.raises(pmlb.PMLcError, match="unknown sensor group 'sideways'"):
        link.ask_distances("front", "sideways", "back")
    assert link.ask_distances("front") == one_by_one[:1]  # every answer was read
    link.end()
    assert brain.proc.wait(timeout=30) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["directives"]["DISTANCEQ"] == 3 + 3 + 3 + 1  # each its own directive


def test_pmlb_asks_the_camera_for_shades_and_blobs(lower):
    link, _, _ = lower
    palette = {"red", "orange", "yellow", "green", "blue", "purple", "white", "grey", "black"}
    assert link.ask_shade() in palette | {"none"}
    blob = link.ask_blob("orange")  # the walls world's boxes are orange
    assert blob is None or (-30 < blob[0] < 30 and 0 < blob[1] <= 1)
    assert link.ask_blob("purple") is None  # nothing purple in `walls`
    with pytest.raises(pmlb.PMLcError, match="unknown colour 'teal'"):
        link.ask_blob("teal")
    with pytest.raises(directives.DirectiveError, match="BLOBQ needs a colour"):
        link.ask_blob("light red")  # refused before it is sent
    assert len(link.pose()) == 3


def test_the_lower_brain_dying_is_a_clear_error_and_leaves_no_queue(lower, prefix):
    link, brain, _ = lower
    brain.proc.send_signal(signal.SIGKILL)
    with pytest.raises(robotipc.PeerGone):
        link.ask_distance("front")
    brain.proc.wait(timeout=10)
    link.bridge.shutdown()
    assert not queue_exists(f"/{prefix}.1") and not queue_exists(f"/{prefix}.2")


def test_pmlb_acts_without_a_robot_say_so():
    pmlb.disconnect()
    with pytest.raises(Exception, match="no robot is connected"):
        pmlb.basic_move_step(0.5, 0.0)


class ScriptedBridge(robotipc.Bridge):
    """A bridge whose replies are given in advance (what a garbled lower brain says)."""

    def __init__(self, *replies: str) -> None:
        self.replies, self.sent = list(replies), []

    def send(self, message: str) -> None:
        self.sent.append(message)

    def receive(self, timeout=None) -> str:
        return self.replies.pop(0)


@pytest.mark.parametrize(
    ("call", "reply", "complaint"),
    [
        (lambda link: link.ask_distance("front"), "near", "DISTANCEQ: not a number: 'near'"),
        (lambda link: link.sleep(0.25), "SURE", "SLEEP: unexpected answer 'SURE'"),
        (lambda link: link.end(), "OK", "END: unexpected answer 'OK'"),
        (lambda link: link.pose(), "1 2", "POSEQ: not three numbers: '1 2'"),
        (lambda link: link.pose(), "ERROR no pose today", "refused a directive: no pose today"),
    ],
)
def test_a_garbled_answer_from_the_lower_brain_is_a_clear_error(call, reply, complaint):
    link = pmlb.PMLb(ScriptedBridge(reply))
    with pytest.raises(directives.DirectiveError, match=complaint):
        call(link)


def test_pmlb_speaks_the_papers_messages():
    bridge = ScriptedBridge("1.5", "OK")
    link = pmlb.PMLb(bridge)
    assert link.ask_distance("left-front") == 1.5
    link.basic_move_step(0.1, -0.3)
    assert bridge.sent == ["DISTANCEQ", "left-front", "MOVE", "0.1", "-0.3", "SLEEP", "0.25"]


def test_a_lockstep_pmlb_reads_a_sleeps_ok_with_what_it_asks_next():
    bridge = ScriptedBridge("OK", "1.5", "OK", "OK", "BYE")
    link = pmlb.PMLb(bridge, lockstep=True)
    link.basic_move_step(0.5, 0.0)
    assert bridge.replies == ["OK", "1.5", "OK", "OK", "BYE"]  # it went on at once
    assert link.slept == 0.25
    assert link.ask_distance("front") == 1.5  # the OK first, then the answer
    link.sleep(0.5)
    link.sleep(0.25)  # one sleep owed at a time: this one reads the one before's OK
    assert bridge.replies == ["OK", "BYE"]
    link.end()
    assert bridge.replies == [] and link.slept == 1.0
    assert bridge.sent == ["MOVE", "0.5", "0.0", "SLEEP", "0.25", "DISTANCEQ", "front",
                           "SLEEP", "0.5", "SLEEP", "0.25", "END"]


@pytest.mark.parametrize(("reply", "complaint"), [
    ("ERROR no sleep today", "refused a directive: no sleep today"),
    ("SURE", "SLEEP: unexpected answer 'SURE'"),
])
def test_a_lockstep_pmlb_raises_a_refused_sleep_with_its_next_question(reply, complaint):
    link = pmlb.PMLb(ScriptedBridge(reply, "1.5"), lockstep=True)
    link.sleep(0.25)
    with pytest.raises(directives.DirectiveError, match=complaint):
        link.ask_distance("front")
    assert link.bridge.replies == []  # the answer that came after it was read too


def _walk(prefix, out, lockstep):
    """Poses and front readings of eight basic-move-steps, against a real lower brain."""
    brain = LowerBrain(["--world", "walls", "--duration", "600", "--out", str(out),
                        "--set", "q1=1", "--set", "q2=2", "--set", f"prefix={prefix}"])
    bridge = robotipc.open_bridge(0, 1, 2, backend="mqi", prefix=prefix)
    link = pmlb.PMLb(bridge, lockstep=lockstep)
    try:
        _handshake(link, brain)
        seen = []
        for rotate in (0.0, 0.3, 0.3, -0.3, 0.0, 0.0, 0.3, 0.0):
            link.basic_move_step(0.5, rotate)
            seen.append((link.ask_distance("front"), link.pose()))
        link.end()
        assert brain.proc.wait(timeout=30) == 0
        return seen
    finally:
        bridge.shutdown()
        brain.stop(timeout=10)
        brain.close()


def test_a_lockstep_pmlb_that_does_not_wait_for_the_ok_sees_what_a_waiting_one_sees(
        prefix, tmp_path):
    waiting = _walk(prefix, tmp_path / "waiting", lockstep=False)
    going_on = _walk(prefix, tmp_path / "going-on", lockstep=True)
    assert going_on == waiting
    assert len({pose for _, pose in waiting}) == 8  # it moved at each step


def test_settling_reads_the_sleep_owed_and_a_gone_peer_is_no_error():
    bridge = ScriptedBridge("OK", "1.5")
    link = pmlb.PMLb(bridge, lockstep=True)
    link.settle()  # nothing owed: nothing read
    assert bridge.replies == ["OK", "1.5"]
    link.sleep(0.25)
    link.settle()
    assert bridge.replies == ["1.5"]
    assert link.ask_distance("front") == 1.5  # no OK owed any more

    class Gone(ScriptedBridge):
        def receive(self, timeout=None) -> str:
            raise robotipc.PeerGone("robotipc: the other brain is gone (exited)")

    link = pmlb.PMLb(Gone(), lockstep=True)
    link.sleep(0.25)
    link.settle()  # the launcher tells why the run ended; settling only tried
    with pytest.raises(robotipc.PeerGone):
        link.ask_distance("front")
