"""Lisp and Prolog higher brains drive the real lower brain (PMLc, pybullet) through
both real mqI helpers: the paper's heterogeneity, tested."""

from __future__ import annotations

import signal
import time

import pytest
from hetero.foreign import EXAMPLES, HERE, helpers_of
from support import wait_until

from snarpy import foreign

AVOID_LISP = str(EXAMPLES / "avoid-lisp" / "avoid.lisp")
AVOID_PROLOG = str(EXAMPLES / "avoid-prolog" / "avoid.pl")
CHACHA_LISP = str(EXAMPLES / "chacha-lisp" / "chacha.lisp")


def test_the_lisp_avoid_agent_drives_exactly_as_the_python_agent(
        sbcl, two_process, python_agent):
    run = two_process(foreign.higher_command(AVOID_LISP), seed=3, duration=20)
    assert run.wait() == (0, 0), run.higher_said()
    summary = run.summary()
    assert summary["ended"] == "duration" and summary["collisions"] == 0
    # same readings, same decisions, same directives: the same path, byte for byte
    assert (run.out / "trajectory.csv").read_text() == python_agent("avoid")


def test_the_prolog_avoid_agent_decides_by_rules_as_the_python_agent_does(
        swipl, two_process, python_agent):
    run = two_process(foreign.higher_command(AVOID_PROLOG), seed=3, duration=20)
    assert run.wait() == (0, 0), run.higher_said()
    assert run.summary()["collisions"] == 0
    assert (run.out / "trajectory.csv").read_text() == python_agent("avoid")


@pytest.mark.parametrize("robot", ["pioneer", "aibo"])
def test_the_lisp_cha_cha_moves_both_robots_as_the_python_one(
        robot, sbcl, two_process, python_agent):
    run = two_process(foreign.higher_command(CHACHA_LISP), seed=1, duration=70, robot=robot)
    assert run.wait() == (0, 0), run.higher_said()
    assert run.summary()["ended"] == "END"  # the brain ended the run when it was done
    trajectory = (run.out / "trajectory.csv").read_text()
    assert trajectory == python_agent("chacha", robot=robot, seed=1, duration=70)


def driving(prefix: str) -> None:
    """Return once both helpers are up (the two brains have met), and a little after: a
    blind sleep is not enough on a loaded machine, where SBCL may still be compiling the
    client as it loads it."""
    assert wait_until(lambda: len(helpers_of(prefix)) == 2, 60), helpers_of(prefix)
    time.sleep(1.0)  # let it drive a little; the checks below do not depend on how far


def test_a_lisp_brain_killed_mid_run_leaves_nothing_behind(sbcl, two_process, prefix):
    run = two_process(foreign.higher_command(AVOID_LISP), duration=600)
    driving(prefix)
    run.higher.send_signal(signal.SIGKILL)
    run.higher.wait()
    assert run.lower.wait(timeout=30) == 0
    assert run.summary()["ended"] == "peer gone"
    assert helpers_of(prefix) == []  # and the prefix fixture checks the queues


def test_a_lisp_brain_sees_its_lower_brain_killed_and_exits_cleanly(
        sbcl, two_process, prefix):
    run = two_process(foreign.higher_command(AVOID_LISP), duration=600)
    driving(prefix)
    run.lower.send_signal(signal.SIGKILL)
    run.lower.wait()
    assert run.higher.wait(timeout=30) == 0, run.higher_said()
    assert helpers_of(prefix) == []


def test_a_lisp_brain_that_never_calls_shutdown_leaves_nothing_behind(
        sbcl, two_process, prefix):
    run = two_process(foreign.higher_command(HERE / "no_shutdown.lisp"), duration=600)
    assert run.wait(timeout=60) == (0, 0), run.higher_said()
    summary = run.summary()
    assert summary["ended"] == "peer gone" and summary["sim_seconds"] == 2.0
    assert helpers_of(prefix) == []
