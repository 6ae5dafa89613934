"""Process B forked warm (``snarpy.launcher.warm``): a process that calls ``run_agent``
again and again takes each run's B from its warm process (started by its first run,
which spawns its own B), and that B repeats what a B spawned afresh does, in the
caller's directory, environment, umask and limits of the moment; the warm process ends
with the caller; one that dies is replaced, and a run it takes down with it says so; a
run that cannot have a warm B (a huge environment, no current directory, a stop in the
middle of the request) spawns one and leaves the warm process as good as it was."""

from __future__ import annotations

import gc
import os
import signal
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from support import processes, wait_until

from snarpy.errors import SnarpyError
from snarpy.launcher import run_agent, warm
from snarpy.resources import mqi_path


def _ready(prefix: str, out) -> int:
    """Make sure this process has a warm process, loaded; its pid."""
    if warm._warm is None or not warm._warm.is_ready():
        run_agent("avoid", duration=1, prefix=prefix, out_dir=out)  # starts one if need be
    assert warm._warm is not None and warm._warm.is_ready(timeout=60), "no warm process"
    return warm._warm.proc.pid


def _parent_of_b(seen: list[int]):
    """A progress callback that notes the parent of the run's process B (B is the one
    whose mqI helper is not this process's own)."""
    def look(*_):
        if seen:
            return
        table = processes()
        warm_ones = [pid for pid, (parent, cmd) in table.items()
                     if parent == os.getpid() and "snarpy.sim.warm" in cmd]
        for parent, cmd in table.values():
            if "/bin/mqi " in cmd and parent != os.getpid() and parent in table \
                    and table[parent][0] in (os.getpid(), *warm_ones):
                seen.append(table[parent][0])
    return look


def _run(prefix, out, **options) -> tuple[dict, int]:
    """A run; its summary and the parent of its process B."""
    parents: list[int] = []
    summary = run_agent("avoid", prefix=prefix, out_dir=out, progress=_parent_of_b(parents),
                        **{"duration": 1, **options})
    assert len(parents) == 1, parents
    return summary, parents[0]


def test_later_runs_fork_b_warm_and_repeat_a_spawned_bs_run_exactly(prefix, clean_after,
                                                                    monkeypatch):
    out = clean_after
    monkeypatch.setenv(warm.OFF, "0")
    _, parent = _run(prefix, out / "spawned", duration=20, seed=3)
    assert parent == os.getpid()  # SNARPY_WARM=0: spawned, this process's child
    monkeypatch.delenv(warm.OFF)
    zygote = _ready(prefix, out / "first")
    for name in ("warm1", "warm2"):
        summary, parent = _run(prefix, out / name, duration=20, seed=3)
        assert parent == zygote, name  # forked by the warm process
        assert summary["ended"] == "duration"
        for output in ("trajectory.csv", "trajectory.png"):
            assert (out / name / output).read_bytes() == (out / "spawned" / output).read_bytes()


def test_the_first_run_spawns_its_b_and_starts_the_warm_process(prefix, tmp_path):
    warm.close()
    summary, parent = _run(prefix, tmp_path / "a")
    assert summary["ended"] == "duration" and parent == os.getpid()
    assert warm._warm is not None and warm._warm.is_ready(timeout=60)
    _, parent = _run(prefix, tmp_path / "b")
    assert parent == warm._warm.proc.pid


def test_a_warm_b_is_named_for_its_run_in_ps(prefix, tmp_path):
    pytest.importorskip("setproctitle")
    _ready(prefix, tmp_path / "first")
    seen: list[str] = []

    def look(*_):
        seen.extend(cmd for pid, (parent, cmd) in processes().items()
                    if parent == warm._warm.proc.pid)

    run_agent("avoid", duration=1, prefix=prefix, out_dir=tmp_path / "named", progress=look)
    assert any(f"--out {tmp_path / 'named'}" in cmd for cmd in seen), seen


def test_each_b_has_the_directory_environment_umask_and_limits_of_its_run(
        prefix, tmp_path, monkeypatch):
    import resource

    zygote = _ready(prefix, tmp_path / "first")
    # after the warm process started: a new directory, umask, file limit, and a helper
    # of the environment's that says where it was started and with what limit
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    log = tmp_path / "helpers.log"
    wrapper = tmp_path / "mqi"
    wrapper.write_text(f"#!/bin/sh\necho \"$PPID $(pwd) $(ulimit -n)\" >> {log}\n"
                       f"exec {mqi_path()} \"$@\"\n")
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("SNARPY_MQI", str(wrapper))
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (soft - 7, hard))
    mask = os.umask(0o077)
    try:
        summary, parent = _run(prefix, "relative")
    finally:
        os.umask(mask)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
    assert parent == zygote and summary["ended"] == "duration"
    for output in ("summary.json", "trajectory.csv", "trajectory.png", "replay.html"):
        assert stat.S_IMODE((here / "relative" / output).stat().st_mode) == 0o600, output
    lines = sorted(log.read_text().split("\n")[:-1])
    launcher = f"{os.getpid()} {here} {soft - 7}"
    assert launcher in lines and len(lines) == 2, lines  # the launcher's helper, and B's
    [b_line] = [line for line in lines if line != launcher]
    assert b_line.endswith(f" {here} {soft - 7}")


def test_a_change_to_what_a_process_takes_in_as_it_starts_starts_it_anew(prefix, tmp_path,
                                                                        monkeypatch):
    before = _ready(prefix, tmp_path / "first")
    monkeypatch.setenv("PYTHONHASHSEED", "123")
    summary, parent = _run(prefix, tmp_path / "changed")
    assert summary["ended"] == "duration" and parent == os.getpid()  # spawned, meanwhile
    assert before not in processes() or "snarpy.sim.warm" not in processes()[before][1]
    assert _ready(prefix, tmp_path / "again") != before


def test_a_warm_process_killed_between_runs_is_replaced(prefix, tmp_path):
    dead = _ready(prefix, tmp_path / "a")
    os.kill(dead, signal.SIGKILL)
    assert wait_until(lambda: processes().get(dead, (0, ""))[0] != os.getpid()
                      or "snarpy.sim.warm" not in processes()[dead][1], timeout=10)
    summary, parent = _run(prefix, tmp_path / "b")
    assert summary["ended"] == "duration" and parent == os.getpid()
    assert not warm._unavailable and _ready(prefix, tmp_path / "c") != dead


def test_a_run_whose_warm_process_is_killed_fails_clearly_with_its_outputs(prefix,
                                                                           clean_after):
    out = clean_after
    victim = _ready(prefix, out / "first")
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


def test_a_stop_in_the_middle_of_a_fork_request_leaves_later_runs_right(
        prefix, tmp_path, monkeypatch):
    # (the reply to a request cut short must not be taken for the next request's)
    _ready(prefix, tmp_path / "first")
    real = warm.Warm._started

    def interrupted(self, deadline):
        monkeypatch.setattr(warm.Warm, "_started", real)
        raise KeyboardInterrupt

    monkeypatch.setattr(warm.Warm, "_started", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_agent("avoid", duration=1, prefix=prefix, out_dir=tmp_path / "stopped")
    for name in ("next", "after"):
        summary, _ = _run(prefix, tmp_path / name, duration=5)
        assert summary["ended"] == "duration" and summary["sim_seconds"] == 5.0
    _, parent = _run(prefix, tmp_path / "warm again")
    assert parent == warm._warm.proc.pid


def test_runs_that_cannot_have_a_warm_b_spawn_one_and_leave_it_be(prefix, tmp_path,
                                                                  monkeypatch):
    zygote = _ready(prefix, tmp_path / "first")
    gc.collect()  # (a run's pipes may wait for the collector, warm or not)
    fds = len(os.listdir("/proc/self/fd"))
    for i in range(3):  # more than a request can carry (each less than exec's limit)
        monkeypatch.setenv(f"SNARPY_BIG{i}", "x" * 90_000)
    summary, parent = _run(prefix, tmp_path / "big")
    assert summary["ended"] == "duration" and parent == os.getpid()
    for i in range(3):
        monkeypatch.delenv(f"SNARPY_BIG{i}")
    gone = tmp_path / "gone"
    gone.mkdir()
    monkeypatch.chdir(gone)
    gone.rmdir()  # no current directory to give B
    summary, parent = _run(prefix, tmp_path / "nowhere")
    assert summary["ended"] == "duration" and parent == os.getpid()
    monkeypatch.chdir(tmp_path)
    gc.collect()
    assert len(os.listdir("/proc/self/fd")) == fds  # nothing of the requests left open
    _, parent = _run(prefix, tmp_path / "warm again")
    assert parent == zygote and not warm._unavailable


def test_a_bad_agent_calls_its_warm_b_off_and_leaves_nothing(prefix, clean_after):
    out = clean_after
    zygote = _ready(prefix, out / "first")
    bad = out / "bad.snepslog"
    bad.write_text("this is not ( snepslog\n")
    with pytest.raises(SnarpyError, match="bad.snepslog"):
        run_agent(bad, duration=5, prefix=prefix, out_dir=out / "bad")
    assert wait_until(lambda: not [pid for pid, (parent, _) in processes().items()
                                   if parent == zygote], timeout=10)
    assert not (out / "bad" / "trajectory.csv").exists()


@pytest.mark.parametrize("how", ["exits", "is killed"])
def test_the_warm_process_ends_with_its_caller(tmp_path, prefix, how):
    script = textwrap.dedent(f"""
        import sys
        from snarpy.launcher import run_agent, warm
        run_agent("avoid", duration=1, prefix={prefix!r}, out_dir={str(tmp_path / "o")!r})
        assert warm._warm.is_ready(timeout=60)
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
        answer.send((summary["ended"], warm._warm.proc.pid if warm._warm else 0))
    except BaseException as error:  # noqa: BLE001 - the parent is told what went wrong
        answer.send((repr(error), 0))


def test_a_child_forked_after_a_run_has_a_warm_process_of_its_own(prefix, tmp_path):
    import multiprocessing

    ours = _ready(prefix, tmp_path / "parent")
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
    _, parent = _run(prefix, tmp_path / "again")
    assert parent == ours  # ours still serves us


def test_where_no_warm_process_can_start_runs_spawn_their_b(prefix, tmp_path, monkeypatch):
    warm.close()
    monkeypatch.setattr(warm, "COMMAND", ["-c", "import sys; sys.exit(3)"])  # a broken one
    monkeypatch.setattr(warm, "_unavailable", False)
    monkeypatch.setattr(warm, "_failed_starts", 0)
    for name in ("a", "b", "c", "d"):
        summary, parent = _run(prefix, tmp_path / name)
        assert summary["ended"] == "duration" and parent == os.getpid()
    assert warm._unavailable and warm._warm is None  # tried twice, then not again


def test_one_warm_process_killed_as_it_loads_does_not_turn_them_off(prefix, tmp_path,
                                                                   monkeypatch):
    warm.close()
    monkeypatch.setattr(warm, "_failed_starts", 0)
    assert warm.early_lower(["test"]) is None  # none yet: it starts one
    warm._warm.proc.kill()  # (the OOM killer, say)
    warm._warm.proc.wait()
    _run(prefix, tmp_path / "a")  # sees it gone, starts another
    zygote = _ready(prefix, tmp_path / "b")
    _, parent = _run(prefix, tmp_path / "c")
    assert parent == zygote and not warm._unavailable


def test_sigterm_ends_the_warm_process_and_the_next_run_replaces_it(prefix, tmp_path):
    zygote = _ready(prefix, tmp_path / "a")
    old = warm._warm.proc
    old.send_signal(signal.SIGTERM)  # (held back in the launcher as it started it)
    assert old.wait(timeout=10) == -signal.SIGTERM
    _run(prefix, tmp_path / "b")
    assert _ready(prefix, tmp_path / "c") != zygote


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two CPUs or more")
def test_an_unplaced_warm_b_has_the_cpus_of_its_run(prefix, tmp_path, monkeypatch):
    zygote = _ready(prefix, tmp_path / "first")
    cpus = os.sched_getaffinity(0)
    monkeypatch.setenv("SNARPY_PIN", "0")  # not placed: B keeps the CPUs it starts with
    seen: list[set[int]] = []

    def look(*_):
        for pid, (parent, _) in processes().items():
            if parent == zygote and not seen:
                seen.append(os.sched_getaffinity(pid))

    os.sched_setaffinity(0, {min(cpus)})
    try:
        run_agent("avoid", duration=1, prefix=prefix, out_dir=tmp_path / "one", progress=look)
    finally:
        os.sched_setaffinity(0, cpus)
    assert seen == [{min(cpus)}]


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
        assert warm._warm.is_ready(timeout=60)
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


def test_a_warm_b_repeats_the_reference_trajectory(prefix, tmp_path):
    # the seeded run tests/run/test_reference.py makes with `snarpy run`, made warm
    reference = Path(__file__).resolve().parent.parent / "reference" / "avoid-s3.csv"
    zygote = _ready(prefix, tmp_path / "first")
    _, parent = _run(prefix, tmp_path / "s3", world="walls", seed=3, duration=60)
    assert parent == zygote
    assert (tmp_path / "s3" / "trajectory.csv").read_bytes() == reference.read_bytes()
