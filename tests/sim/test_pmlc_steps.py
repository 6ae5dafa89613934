"""PMLc's step answers every directive already waiting (the paper's "if query()" taken as
"while"), up to a SLEEP; in realtime the runner steps it between ticks too, so a higher
brain's questions never wait for the next tick. (In lockstep a step answers one and the
runner steps again at once while the world is frozen; the seeded reference trajectories
in tests/run/test_reference.py hold that to what it was.)"""

from __future__ import annotations

import io
import sys
import time
from collections import deque

import pytest

from snarpy import robotipc
from snarpy.pml import directives
from snarpy.sim import Brain, load_brain, run_brain
from snarpy.sim.clock import Clock


class Pipelining(robotipc.Bridge):
    """A higher brain that has sent everything at once (it never waits for a reply)."""

    def __init__(self, messages: list[str]) -> None:
        self.waiting, self.replies = deque(messages), []

    def query(self, timeout: float | None = None) -> bool:
        return bool(self.waiting)

    def receive(self, timeout: float | None = None) -> str:
        if not self.waiting:
            raise robotipc.ReceiveTimeout("nothing more was sent")
        return self.waiting.popleft()

    def send(self, message: str) -> None:
        self.replies.append(message)

    def shutdown(self) -> None:
        pass


def test_one_step_answers_all_that_waits_up_to_a_sleep(sim):
    s = sim("walls")
    clock = Clock(s.world.time_step, "realtime", gated=True)
    higher = Pipelining(["DISTANCEQ", "front", "DISTANCEQ", "left-front",
                         "DISTANCEQ", "right-front", "MOVE", "0.5", "0", "SLEEP", "0.25",
                         "POSEQ"])
    pmlc = load_brain("PMLc")(s.robot, clock, s.world, {"bridge": higher})
    pmlc.setup()
    pmlc.step()
    # the three questions answered with this tick's readings, the move made, asleep ...
    expected = [min(sensor.distance() for sensor in s.robot.range[group])
                for group in ("front", "left-front", "right-front")]
    assert [float(r) for r in higher.replies] == expected
    assert s.robot.translate == 0.5 and clock.sleeping
    # ... and what came after the SLEEP (it may be taken off the bridge already) waits
    # for the world to move: not answered, not counted
    assert len(higher.replies) == 3
    assert pmlc.report()["directives"] == {"DISTANCEQ": 3, "MOVE": 1, "SLEEP": 1}


class Counting(Brain):
    """Gates time as PMLc does; counts its steps."""

    gates_time = True

    def setup(self) -> None:
        self.steps: list[int] = []

    def step(self) -> None:
        self.steps.append(self.clock.steps)

    def wait(self, timeout: float) -> None:
        time.sleep(timeout)  # nobody to hear from: wait as long as allowed

    def report(self) -> dict:
        return {"steps": self.steps}


def test_in_realtime_a_time_gating_brain_is_stepped_between_ticks_too():
    summary = run_brain(Counting, world="empty", duration=0.5, realtime=True)
    steps = summary["steps"]  # the physics step count at each call (2 a tick here)
    assert [s for s in steps if s % 2 == 0][:1] == [0] and len(set(steps)) >= 5
    # stepped while the world waited for the wall clock, not only as each tick began
    assert [s for s in steps if s % 2]


def test_in_lockstep_a_brain_that_does_not_gate_time_is_stepped_once_a_tick():
    class Plain(Counting):
        gates_time = False

    summary = run_brain(Plain, world="empty", duration=0.5)
    assert summary["steps"] == [0, 2, 4, 6, 8]


def test_in_lockstep_what_comes_during_a_sleep_is_done_after_it(sim):
    # a higher brain may say its next question without waiting for the OK (a lockstep
    # PMLb does): PMLc answers it once the world has moved, with readings from then
    s = sim("walls")
    clock = Clock(s.world.time_step, "lockstep", gated=True)
    higher = Pipelining(["MOVE", "0.5", "0", "SLEEP", "0.25", "DISTANCEQ", "front"])
    pmlc = load_brain("PMLc")(s.robot, clock, s.world, {"bridge": higher})
    pmlc.setup()
    s.robot.sense()
    before = min(sensor.distance() for sensor in s.robot.range["front"])
    for _ in range(3):  # the MOVE, the SLEEP, and a step while asleep
        pmlc.wait(0.5)
        pmlc.step()
    assert clock.sleeping and higher.replies == []
    assert pmlc.report()["directives"] == {"MOVE": 1, "SLEEP": 1}
    while clock.sleeping:
        s.robot.control()
        s.world.step()
        clock.advanced()
    s.robot.sense()
    pmlc.wait(0.5)
    pmlc.step()
    pmlc.teardown()
    after = min(sensor.distance() for sensor in s.robot.range["front"])
    assert higher.replies == ["OK", repr(after)] and after != before



class Recording(Pipelining):
    """A higher brain that says each step (MOVE, SLEEP, a question) once the sleep before
    has been answered, as a PMLb waiting for each OK does, noting each hand-over of
    replies: ``("post", [...])`` (sent at once) or ``("request", [...])`` (sent with the
    wait for what comes next)."""

    STEP = ["MOVE", "0.5", "0", "SLEEP", "0.25", "DISTANCEQ", "front"]

    def __init__(self, steps: int) -> None:
        super().__init__(self.STEP)
        self.left = steps - 1
        self.handovers: list[tuple[str, list[str]]] = []

    def send(self, message: str) -> None:
        super().send(message)
        if message == "OK":
            self.waiting.extend(self.STEP if self.left else ["END"])
            self.left = max(0, self.left - 1)

    def post(self, messages) -> None:
        self.handovers.append(("post", list(messages)))
        super().post(messages)

    def receive_waiting(self, timeout=None, most=1, sending=()):
        if sending:
            self.handovers.append(("request", list(sending)))
        return super().receive_waiting(timeout, most, sending)


def test_in_lockstep_a_sleeps_ok_goes_with_the_request_for_what_comes_next():
    # the runner asks at once, the world frozen: one hand-over to the helper for both
    higher = Recording(steps=3)
    summary = run_brain("PMLc", world="walls", duration=60, options={"bridge": higher})
    assert summary["ended"] == "END" and summary["directives"]["SLEEP"] == 3
    assert higher.replies[::2] == ["OK", "OK", "OK", "BYE"]  # each with its reading
    oks = [(how, sent) for how, sent in higher.handovers if "OK" in sent]
    assert len(oks) == 3 and all(how == "request" for how, _ in oks)


def test_in_realtime_a_sleeps_ok_goes_at_once():
    # the world moves on meanwhile, and the higher brain may be waiting for the OK
    higher = Recording(steps=3)
    summary = run_brain("PMLc", world="walls", duration=60, realtime=True,
                        options={"bridge": higher})
    assert summary["ended"] == "END" and summary["directives"]["SLEEP"] == 3
    assert [h for h in higher.handovers if "OK" in h[1]] == [("post", ["OK"])] * 3


def test_in_lockstep_a_step_answers_all_the_runner_has_taken(sim):
    # the world is frozen: what has come off the bridge is done in one step, and the
    # step asks the bridge for nothing itself (the runner's wait takes the rest)
    s = sim("walls")
    clock = Clock(s.world.time_step, "lockstep", gated=True)
    higher = Pipelining(["DISTANCEQ", "front", "DISTANCEQ", "left-front", "MOVE", "0.5",
                         "0", "SLEEP", "0.25", "POSEQ"])
    pmlc = load_brain("PMLc")(s.robot, clock, s.world, {"bridge": higher})
    pmlc.setup()
    pmlc.wait(0.5)  # takes what has come, up to the endpoint's read-ahead
    taken = len(pmlc.robotipc.ahead)
    pmlc.step()
    assert taken == 6 and not pmlc.robotipc.ahead
    assert pmlc.report()["directives"] == {"DISTANCEQ": 2, "MOVE": 1}
    pmlc.wait(0.5)
    pmlc.step()  # the SLEEP: time passes before the POSEQ is answered
    assert clock.sleeping and pmlc.report()["directives"]["SLEEP"] == 1
    assert list(pmlc.robotipc.ahead) == ["POSEQ"] and "POSEQ" not in pmlc.report()["directives"]
    pmlc.teardown()


class CutMidRequest(Pipelining):
    """A higher brain whose bridge a Ctrl-C cuts off in the middle of a request, the way
    the mqi back end is then broken: it takes nothing more."""

    def __init__(self, messages: list[str]) -> None:
        super().__init__(messages)
        self.broken = False

    def receive_all(self, count, sending=()):
        self.broken = True
        raise KeyboardInterrupt  # the stop comes while the helper is being asked

    def post(self, messages) -> None:
        if self.broken:
            raise robotipc.RobotIPCError("robotipc: this bridge broke earlier; shut it down")
        super().post(messages)


def test_a_stop_in_the_middle_of_a_request_still_ends_the_run_with_its_outputs(tmp_path):
    # the sleep's OK waits to go with the next request; a directive's argument is still to
    # come when the stop cuts the bridge: the OK is let go, the outputs are written
    higher = CutMidRequest(["MOVE", "0.5", "0", "SLEEP", "0.25", "DISTANCEQ"])
    summary = run_brain("PMLc", world="walls", duration=60, options={"bridge": higher},
                        out_dir=tmp_path / "out")
    assert summary["ended"] == "interrupted" and summary["sim_seconds"] == 0.25
    assert (tmp_path / "out" / "summary.json").is_file()
    assert higher.broken and higher.replies == []



class Thinking(Pipelining):
    """A higher brain that says its next question while the world moves, as a lockstep
    PMLb does (it does not wait for the sleep's OK: here, its first word to the bridge
    after the SLEEP was taken), and its next move once that question is answered. Its
    bridge can prefetch (``fetches`` False declines, as the direct back end does).
    ``handovers`` notes ``("prefetch", found)`` and ``("request", replies sent with the
    wait for what comes next)``."""

    STEP = ["MOVE", "0.5", "0", "SLEEP", "0.25"]

    def __init__(self, steps: int, fetches: bool = True, speaks: bool = True) -> None:
        super().__init__(list(self.STEP))
        self.left, self.fetches, self.speaks = steps - 1, fetches, speaks
        self.asleep = False  # its SLEEP was taken: it says its question next
        self.found: list[str] = []
        self.handovers: list[tuple[str, list[str]]] = []

    def _speak(self) -> None:
        if self.asleep and self.speaks:
            self.waiting.extend(["DISTANCEQ", "front"])
            self.asleep = False

    def receive(self, timeout=None):
        message = super().receive(timeout)
        self.asleep = self.asleep or message == "SLEEP"
        return message

    def send(self, message: str) -> None:
        super().send(message)
        if message == "OK" and not self.speaks:  # it waited for the OK to ask
            self.waiting.extend(["DISTANCEQ", "front"])
            self.asleep = False
        elif message not in ("OK", "BYE"):  # the answer: decide, move, sleep
            self.waiting.extend(self.STEP if self.left else ["END"])
            self.left -= 1

    def prefetch(self, most: int) -> bool:
        self._speak()
        if self.fetches:
            self.found = [self.waiting.popleft() for _ in range(min(most, len(self.waiting)))]
            self.handovers.append(("prefetch", list(self.found)))
        return self.fetches

    def prefetched(self) -> list[str]:
        found, self.found = self.found, []
        return found

    def receive_waiting(self, timeout=None, most=1, sending=()):
        self._speak()
        if sending:
            self.handovers.append(("request", list(sending)))
        return super().receive_waiting(timeout, most, sending)


def test_in_lockstep_a_sleeps_last_tick_fetches_the_next_question_and_changes_nothing():
    # the question said during the sleep is taken while the world still moves, so its
    # answer goes out with the sleep's OK in one request; every reading and the path
    # are those of the same run on a bridge that declines to prefetch
    fetched, plain = Thinking(steps=20), Thinking(steps=20, fetches=False)
    summaries = [run_brain("PMLc", world="walls", duration=60, options={"bridge": higher})
                 for higher in (fetched, plain)]
    assert [s["ended"] for s in summaries] == ["END", "END"]
    assert fetched.replies == plain.replies and len(fetched.replies) == 2 * 20 + 1  # BYE
    assert summaries[0]["final_pose"] == summaries[1]["final_pose"]
    assert summaries[0]["directives"] == summaries[1]["directives"]
    prefetches = [found for how, found in fetched.handovers if how == "prefetch"]
    assert prefetches == [["DISTANCEQ", "front"]] * 20
    requests = [sent for how, sent in fetched.handovers if how == "request"]
    assert all(len(sent) == 2 and sent[0] == "OK" for sent in requests)  # OK, reading
    assert [h for h in plain.handovers if h[0] == "prefetch"] == []


def test_a_peer_that_waits_for_each_ok_is_not_prefetched_for_after_three_misses():
    higher = Thinking(steps=10, speaks=False)
    summary = run_brain("PMLc", world="walls", duration=60, options={"bridge": higher})
    assert summary["ended"] == "END" and summary["directives"]["SLEEP"] == 10
    prefetches = [found for how, found in higher.handovers if how == "prefetch"]
    assert prefetches == [[]] * directives.PREFETCH_MISSES
    assert higher.replies[::2] == ["OK"] * 10 + ["BYE"]  # each with its reading


def test_a_peer_gone_when_a_sleep_prefetches_ends_the_run_with_its_outputs(tmp_path):
    class Gone(Thinking):
        def prefetch(self, most: int) -> bool:
            raise robotipc.PeerGone("robotipc: the other brain is gone (peer shut down)")

    summary = run_brain("PMLc", world="walls", duration=60, options={"bridge": Gone(5)},
                        out_dir=tmp_path / "out")
    assert summary["ended"] == "peer gone" and summary["directives"]["SLEEP"] == 1
    assert summary["sim_seconds"] == 0.2  # it ends at the tick it heard so: the sleep's last
    assert (tmp_path / "out" / "summary.json").is_file()


def test_a_clock_says_whether_a_sleep_ends_within_some_steps():
    clock = Clock(0.05, "lockstep", gated=True)
    assert not clock.wakes_within(100)  # nobody sleeps
    clock.sleep(0.25, then=lambda: None)  # 5 steps
    assert not clock.wakes_within(4) and clock.wakes_within(5)
    for _ in range(3):
        clock.advanced()
    assert clock.wakes_within(2) and not clock.wakes_within(1)


class Polled(Pipelining):
    """A bridge that notes what ``poll`` it was asked for."""

    def __init__(self) -> None:
        super().__init__([])
        self.polled: list[float] = []

    def poll(self, seconds: float) -> bool:
        self.polled.append(seconds)
        return True


@pytest.mark.parametrize(("said", "lockstep", "polls"), [
    ("go placed\n", True, True),  # a placed lower brain in lockstep: it polls
    ("go\n", True, False),  # unplaced: its CPUs are shared (a sweep, SNARPY_PIN=0)
    ("go placed\n", False, False),  # realtime: it waits for the wall clock anyway
])
def test_a_lower_brain_polls_its_bridge_only_placed_and_in_lockstep(monkeypatch, said,
                                                                   lockstep, polls):
    monkeypatch.setattr(sys, "stdin", io.StringIO(said))
    bridge = Polled()
    endpoint = directives.Endpoint({"bridge": bridge, "gate": "stdin"}, finish=print,
                                   lockstep=lockstep)
    assert bridge.polled == ([directives.POLL_S] if polls else [])
    assert ("polled_waits_s" in endpoint.report()) == polls


def test_a_gate_that_is_not_go_ends_the_lower_brain_having_done_nothing(monkeypatch):
    for said in ("", "stop\n", "gone placed\n"):
        monkeypatch.setattr(sys, "stdin", io.StringIO(said))
        bridge = Polled()
        with pytest.raises(SystemExit):
            directives.Endpoint({"bridge": bridge, "gate": "stdin"}, finish=print)
        assert bridge.polled == []
