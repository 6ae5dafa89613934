"""Process B forked warm (``snarpy.launcher.warm``): a process that calls ``run_agent``
again and again takes each run's B from its warm process, which repeats what a B spawned
afresh does, in the caller's directory and environment of the moment, and ends with the
caller; a warm process that dies is replaced, and a run it takes down with it says so."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import textwrap

import pytest
from support import processes, wait_until

from snarpy.errors import SnarpyError
from snarpy.launcher import run_agent, warm
from snarpy.resources import data_dir, mqi_path

AVOID = data_dir("examples") / "avoid" / "avoid.snepslog"


def _warm_pid() -> int:
    assert warm._warm is not None, "no warm process: the run spawned its B"
    return warm._warm.proc.pid


def _parent_of_b(seen: list[int]):
    """A progress callback that notes the parent of the run's process B (B is the one
    whose mqI helper is not this process's own)."""
    def look(*_):
        if seen:
            return
        table = processes()
        for parent, cmd in table.values():
            if "/bin/mqi " in cmd and parent != os.getpid() and parent in table \
                    and table[parent][0] in (os.getpid(), *_warm_children(table)):
                seen.append(table[parent][0])
    return look


def _warm_children(table) -> list[int]:
    return [pid for pid, (parent, cmd) in table.items()
            if parent == os.getpid() and "snarpy.sim.warm" in cmd]


def test_later_runs_fork_b_warm_and_repeat_a_spawned_bs_run_exactly(prefix, clean_after,
                                                                    monkeypatch):
    out = clean_after
    monkeypatch.setenv(warm.OFF, "0")
    parents: list[int] = []
    run_agent("avoid", duration=20, seed=3, prefix=prefix, out_dir=out / "spawned",
              progress=_parent_of_b(parents))
    assert parents == [os.getpid()]  # SNARPY_WARM=0: spawned, this process's child
    monkeypatch.delenv(warm.OFF)
    for name in ("warm1", "warm2"):
        parents.clear()
        summary = run_agent("avoid", duration=20, seed=3, prefix=prefix, out_dir=out / name,
                            progress=_parent_of_b(parents))
        assert parents == [_warm_pid()], name  # forked by the warm process
        assert summary["ended"] == "duration"
        for output in ("trajectory.csv", "trajectory.png"):
            assert (out / name / output).read_bytes() == (out / "spawned" / output).read_bytes()


def test_each_b_has_the_directory_and_environment_of_its_run(prefix, tmp_path, monkeypatch):
    run_agent("avoid", duration=1, prefix=prefix, out_dir=tmp_path / "first")
    started = _warm_pid()
    # after the warm process started: a new directory and a helper of the environment's
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    log = tmp_path / "helpers.log"
    wrapper = tmp_path / "mqi"
    wrapper.write_text(f"#!/bin/sh\necho \"$PPID $(pwd)\" >> {log}\nexec {mqi_path()} \"$@\"\n")
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("SNARPY_MQI", str(wrapper))
    summary = run_agent("avoid", duration=1, prefix=prefix, out_dir="relative")
    assert _warm_pid() == started and summary["ended"] == "duration"
    assert (here / "relative" / "trajectory.csv").is_file()  # B wrote where it was told
    lines = sorted(log.read_text().split("\n")[:-1])
    launcher = f"{os.getpid()} {here}"
    assert launcher in lines and len(lines) == 2, lines  # the launcher's helper, and B's
    [b_line] = [line for line in lines if line != launcher]
    assert b_line.endswith(f" {here}")


def test_a_warm_process_killed_between_runs_is_replaced(prefix, tmp_path):
    run_agent("avoid", duration=1, prefix=prefix, out_dir=tmp_path / "a")
    dead = _warm_pid()
    os.kill(dead, signal.SIGKILL)
    assert wait_until(lambda: dead not in processes() or "snarpy.sim.warm" not in
                      processes().get(dead, (0, ""))[1], timeout=10)
    summary = run_agent("avoid", duration=1, prefix=prefix, out_dir=tmp_path / "b")
    assert summary["ended"] == "duration" and _warm_pid() != dead


def test_a_run_whose_warm_process_is_killed_fails_clearly_with_its_outputs(prefix,
                                                                           clean_after):
    out = clean_after
    run_agent("avoid", duration=1, prefix=prefix, out_dir=out / "first")
    victim = _warm_pid()
    killed = []

    def kill_it(*_):
        if not killed:
            killed.append(os.kill(victim, signal.SIGKILL))

    with pytest.raises(SnarpyError, match="^the lower brain died: its warm process died "
                                          "first, and it was stopped with it$"):
        run_agent("avoid", duration=600, prefix=prefix, out_dir=out / "run", progress=kill_it)
    summary = (out / "run" / "summary.json").read_text()
    assert '"ended": "failed"' in summary and "warm process died" in summary
    assert (out / "run" / "trajectory.csv").is_file()  # B stopped cleanly, and wrote it


def test_a_bad_agent_calls_its_warm_b_off_and_leaves_nothing(prefix, clean_after):
    out = clean_after
    run_agent("avoid", duration=1, prefix=prefix, out_dir=out / "first")
    bad = out / "bad.snepslog"
    bad.write_text("this is not ( snepslog\n")
    with pytest.raises(SnarpyError, match="bad.snepslog"):
        run_agent(bad, duration=5, prefix=prefix, out_dir=out / "bad")
    table = processes()
    assert [pid for pid, (parent, _) in table.items() if parent == _warm_pid()] == []
    assert not (out / "bad" / "trajectory.csv").exists()


@pytest.mark.parametrize("how", ["exits", "is killed"])
def test_the_warm_process_ends_with_its_caller(tmp_path, prefix, how):
    script = textwrap.dedent(f"""
        import sys
        from snarpy.launcher import run_agent, warm
        run_agent("avoid", duration=1, prefix={prefix!r}, out_dir={str(tmp_path / "o")!r})
        print(warm._warm.proc.pid, flush=True)
        if {how == "is killed"}:
            sys.stdin.read()
    """)
    caller = subprocess.Popen([sys.executable, "-c", script], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    pid = int(caller.stdout.readline())
    if how == "is killed":
        assert "snarpy.sim.warm" in processes()[pid][1]
        caller.kill()
    caller.wait(timeout=60)
    assert wait_until(lambda: pid not in processes(), timeout=10)


def _run_in_forked_child(out: str, prefix: str, answer) -> None:
    try:
        summary = run_agent("avoid", duration=1, prefix=prefix, out_dir=out)
        answer.send((summary["ended"], _warm_pid()))
    except BaseException as error:  # noqa: BLE001 - the parent is told what went wrong
        answer.send((repr(error), 0))


def test_a_child_forked_after_a_run_has_a_warm_process_of_its_own(prefix, tmp_path):
    import multiprocessing

    run_agent("avoid", duration=1, prefix=prefix, out_dir=tmp_path / "parent")
    ours = _warm_pid()
    fork = multiprocessing.get_context("fork")
    here, there = fork.Pipe()
    child = fork.Process(target=_run_in_forked_child,
                         args=(str(tmp_path / "child"), prefix, there))
    child.start()
    assert here.poll(120), "the forked child's run never ended"
    ended, theirs = here.recv()
    child.join(timeout=30)
    assert ended == "duration" and theirs not in (0, ours)
    assert wait_until(lambda: theirs not in processes(), timeout=10)  # gone with the child
    summary = run_agent("avoid", duration=1, prefix=prefix, out_dir=tmp_path / "again")
    assert summary["ended"] == "duration" and _warm_pid() == ours  # ours still serves us


def test_where_no_warm_process_can_start_runs_spawn_their_b(prefix, tmp_path, monkeypatch):
    warm.close()
    monkeypatch.setattr(warm, "COMMAND", ["-c", "import sys; sys.exit(3)"])  # a broken one
    monkeypatch.setattr(warm, "_unavailable", False)
    for name in ("a", "b"):
        parents: list[int] = []
        summary = run_agent("avoid", duration=1, prefix=prefix, out_dir=tmp_path / name,
                            progress=_parent_of_b(parents))
        assert summary["ended"] == "duration"
        assert parents == [os.getpid()]  # spawned, as without a warm process
        assert warm._unavailable and warm._warm is None  # tried once, then not again


def test_a_b_that_outlives_its_warm_process_under_a_subreaper_is_collected(tmp_path, prefix):
    # (in a container whose first process is a subreaper, or here: the orphaned B becomes
    # the caller's child, and must be collected rather than waited for forever)
    script = textwrap.dedent(f"""
        import ctypes, os, signal
        ctypes.CDLL(None).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
        from snarpy.errors import SnarpyError
        from snarpy.launcher import run_agent, warm
        out = {str(tmp_path)!r}
        run_agent("avoid", duration=1, prefix={prefix!r}, out_dir=out + "/first")
        victim, killed = warm._warm.proc.pid, []
        def kill_it(*_):
            if not killed:
                killed.append(os.kill(victim, signal.SIGKILL))
        try:
            run_agent("avoid", duration=600, prefix={prefix!r}, out_dir=out + "/run",
                      progress=kill_it)
        except SnarpyError as error:
            print(error)
        print(run_agent("avoid", duration=1, prefix={prefix!r}, out_dir=out + "/next")["ended"])
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        "the lower brain died: its warm process died first, and it was stopped with it",
        "duration"]
    assert (tmp_path / "run" / "trajectory.csv").is_file()
