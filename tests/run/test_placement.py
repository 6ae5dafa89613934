"""``snarpy run`` keeps each side of a run on CPUs of its own (``snarpy.placement``): the
lower brain and its mqI helper on one half of what the launcher may use, the higher brain
and its helper on the other, for the run's length; ``SNARPY_PIN=0`` and a sweep's runs
leave the scheduler all of them."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile

import pytest
from support import processes, wait_until

from snarpy import placement
from snarpy.launcher import run_agent
from snarpy.pml import directives

CPUS = os.sched_getaffinity(0)
two_or_more = pytest.mark.skipif(len(CPUS) < 2, reason="needs two CPUs or more to split")


@pytest.fixture(autouse=True)
def own_lock(tmp_path, monkeypatch):
    """A placement lock of this test's own (another suite's runs may hold the user's)."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setenv("TMPDIR", str(tmp_path))


def _sides() -> dict[str, set[int]]:
    """The CPUs of this process, its helper, its process B and B's helper, as now."""
    table = processes()
    kids = [(pid, cmd) for pid, (parent, cmd) in table.items() if parent == os.getpid()]
    # B is this process's child, or its warm process's (snarpy.launcher.warm)
    warm = {pid for pid, cmd in kids if "snarpy.sim.warm" in cmd}
    [b] = [pid for pid, (parent, cmd) in table.items() if parent in warm
           or (parent == os.getpid() and (" snarpy.sim " in cmd or "-m snarpy.sim " in cmd))]
    [ours] = [pid for pid, cmd in kids if "/bin/mqi " in cmd]
    [theirs] = [pid for pid, (parent, cmd) in table.items()
                if parent == b and "/bin/mqi " in cmd]
    return {"higher": os.sched_getaffinity(0), "higher's helper": os.sched_getaffinity(ours),
            "lower": os.sched_getaffinity(b), "lower's helper": os.sched_getaffinity(theirs)}


def _run(prefix, tmp_path) -> list[dict[str, set[int]]]:
    seen = []
    summary = run_agent("avoid", duration=5, prefix=prefix, out_dir=tmp_path / "run",
                        progress=lambda *_: seen.append(_sides()))
    assert seen, "the run never said how it was going"
    # the lower brain polls its bridge before it blocks only on CPUs of its own
    placed = seen[0]["lower"] != CPUS
    assert summary.get("polled_waits_s") == (directives.POLL_S if placed else None)
    return seen


@two_or_more
def test_each_side_of_a_run_has_its_own_half_of_the_cpus_and_they_are_given_back(
    prefix, tmp_path
):
    higher, lower = placement.halves()
    assert higher and lower and not higher & lower and higher | lower == CPUS
    for sides in _run(prefix, tmp_path):
        assert sides == {"higher": higher, "higher's helper": higher,
                         "lower": lower, "lower's helper": lower}
    assert os.sched_getaffinity(0) == CPUS  # the launcher's thread has its own back


def test_with_snarpy_pin_0_a_run_leaves_the_cpus_to_the_scheduler(prefix, tmp_path,
                                                                  monkeypatch):
    monkeypatch.setenv("SNARPY_PIN", "0")
    assert placement.halves() is None
    for sides in _run(prefix, tmp_path):
        assert all(cpus == CPUS for cpus in sides.values()), sides


def test_one_cpu_is_not_split():
    os.sched_setaffinity(0, {min(CPUS)})
    try:
        assert placement.halves() is None
        assert placement.place_sides(os.getpid())() is None  # nothing done, nothing to undo
        assert os.sched_getaffinity(0) == {min(CPUS)}
    finally:
        os.sched_setaffinity(0, CPUS)


@two_or_more
def test_a_lower_brain_gone_or_a_system_that_refuses_leaves_the_run_as_it_was(monkeypatch):
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    placement.place_sides(gone.pid)()  # no process to place: nothing raised, all given back
    assert os.sched_getaffinity(0) == CPUS

    def refuse(pid, cpus):
        raise PermissionError("not here")

    monkeypatch.setattr(os, "sched_setaffinity", refuse)
    give_back = placement.place_sides(os.getpid())  # a container that forbids it
    assert os.sched_getaffinity(0) == CPUS
    give_back()


@two_or_more
def test_a_run_beside_a_placed_one_leaves_its_cpus_to_the_scheduler(prefix, tmp_path):
    # two runs started by hand would put both their lower brains on the same half
    first = subprocess.Popen([sys.executable, "-m", "snarpy", "run", "avoid", "--duration",
                              "100000", "--out", str(tmp_path / "first")],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        higher, lower = placement.halves()
        assert wait_until(lambda: _placed_b(first.pid) == lower, timeout=60)
        for sides in _run(prefix, tmp_path):
            assert all(cpus == CPUS for cpus in sides.values()), sides
    finally:
        first.send_signal(signal.SIGINT)
        _, err = first.communicate(timeout=60)
    assert first.returncode == 130, err
    for sides in _run(prefix, tmp_path):  # the first has ended: its lock is free again
        assert sides["lower"] == lower and sides["higher"] == higher


def _placed_b(launcher: int) -> set[int] | None:
    """The CPUs of ``launcher``'s process B, once it has one."""
    for pid, (parent, cmd) in processes().items():
        if parent == launcher and "snarpy.sim" in cmd:
            try:
                return os.sched_getaffinity(pid)
            except OSError:
                return None
    return None


def test_the_lock_goes_with_the_launcher_however_it_ends():
    holder = subprocess.Popen([sys.executable, "-c", "from snarpy import placement; import "
                               "sys; placement._claim(); print('held', flush=True); "
                               "sys.stdin.read()"],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline() == "held\n"
    assert placement._claim() is None  # taken
    holder.kill()
    holder.wait(timeout=10)
    fd = placement._claim()
    assert fd is not None and fd >= 0  # killed: the kernel let go of it
    os.close(fd)


@two_or_more
def test_with_no_lock_to_take_a_run_is_still_placed(tmp_path, monkeypatch):
    # a temporary directory this user cannot write: nothing to coordinate with
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "not-there"))
    assert placement._claim() == -1
    higher, lower = placement.halves()
    child = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"],
                             stdin=subprocess.PIPE)
    try:
        give_back = placement.place_sides(child.pid)
        assert os.sched_getaffinity(child.pid) == lower
        assert os.sched_getaffinity(0) == higher
        give_back()
        give_back()  # twice: nothing more to let go
        assert os.sched_getaffinity(0) == CPUS
    finally:
        child.kill()
        child.wait()
