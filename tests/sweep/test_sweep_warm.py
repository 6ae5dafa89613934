"""A sweep's warm process (``snarpy.sweep.warm``): the runs it forks are ordinary runs,
named in ps as the commands they stand for, with a process B forked warm too; and when
it goes, its runs end cleanly, leaving nothing."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap

import pytest
from support import processes, wait_until

from snarpy.sweep.warm import Warm


@pytest.fixture
def warm(place, monkeypatch):
    """A warm process with the place's queue prefix; closed at the end."""
    monkeypatch.setenv("SNARPY_PREFIX", place.prefix)
    monkeypatch.chdir(place.path)
    here = Warm()
    yield here
    here.close()


def _ended(pid: int) -> bool:
    """Gone, or a zombie its new parent has yet to collect."""
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0] in "ZX"
    except OSError:
        return True


def _status(pid: int) -> dict[str, str]:
    lines = open(f"/proc/{pid}/status").read().splitlines()
    return dict(line.split(":\t", 1) for line in lines if ":\t" in line)


def _long_run(place, warm, name: str):
    out = place.path / name
    run = warm.start(["run", "avoid", "--duration", "100000", "--out", str(out)],
                     str(place.path / f"{name}.stderr"))
    return out, run


def _b_of(run_pid: int, out) -> list[int]:
    return [pid for pid, (parent, cmd) in processes().items()
            if parent == run_pid and " -m snarpy.sim --args-on-stdin " in cmd
            and str(out) in cmd]


def _going(run_pid: int, out) -> bool:
    """Whether the run is on: its B, released, has started its mqI helper."""
    bs = _b_of(run_pid, out)
    return bool(bs) and any(parent == bs[0] and "/bin/mqi " in cmd
                            for parent, cmd in processes().values())


def test_a_warm_run_is_named_as_its_command_and_its_b_is_forked_from_it(place, warm):
    out, run = _long_run(place, warm, "named")
    try:
        assert wait_until(lambda: _going(run.pid, out), timeout=60)  # B: the run's own child
        parent, cmd = processes()[run.pid]
        assert parent == warm.proc.pid
        assert cmd.startswith(f"{sys.executable} -m snarpy run avoid --duration 100000 ")
        # B was forked, not started afresh: its command line is a title (one string),
        # not the NUL-separated words a program started with them has
        b = _b_of(run.pid, out)[0]
        raw = open(f"/proc/{b}/cmdline", "rb").read().rstrip(b"\0")
        assert b" -m snarpy.sim --args-on-stdin snarpy run " in raw and b"\0" not in raw
        for pid in (run.pid, b):  # as a fresh Python has it: SIGPIPE ignored, an EPIPE
            ignored = int(_status(pid)["SigIgn"], 16)  # raised where it is written
            assert ignored & (1 << (signal.SIGPIPE - 1)), pid
    finally:
        run.send_signal(signal.SIGINT)  # as stop_runs does on Ctrl-C
    assert run.wait(timeout=60) == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "interrupted" and summary["agent_file"].endswith("avoid.snepslog")


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two CPUs or more")
def test_a_warm_run_leaves_its_cpus_to_the_scheduler(place, warm):
    # runs side by side would pile their halves onto the same CPUs (snarpy.placement)
    out, run = _long_run(place, warm, "unplaced")
    try:
        assert wait_until(lambda: _going(run.pid, out), timeout=60)
        [b] = _b_of(run.pid, out)
        helpers = [pid for pid, (parent, cmd) in processes().items()
                   if parent in (run.pid, b) and "/bin/mqi " in cmd]
        assert len(helpers) == 2
        for pid in (run.pid, b, *helpers):
            assert os.sched_getaffinity(pid) == os.sched_getaffinity(0), pid
    finally:
        run.send_signal(signal.SIGINT)
    assert run.wait(timeout=60) == 130


def test_a_short_warm_run_writes_what_a_cold_one_does(place, warm):
    out = place.path / "short"
    run = warm.start(["run", "avoid", "--duration", "3", "--seed", "5", "--out", str(out)],
                     str(place.path / "short.stderr"))
    assert run.wait(timeout=120) == 0, (place.path / "short.stderr").read_text()
    cold = place.snarpy("run", "avoid", "--duration", "3", "--seed", "5", "--out", "cold")
    assert cold.returncode == 0, cold.stderr
    for name in ("trajectory.csv",):
        assert (out / name).read_bytes() == (place.path / "cold" / name).read_bytes()
    ours, theirs = (json.loads((d / "summary.json").read_text())
                    for d in (out, place.path / "cold"))
    for key in ("distance_m", "collisions", "min_range_m", "primitive_acts", "ended"):
        assert ours[key] == theirs[key], key


def test_a_warm_process_killed_ends_its_runs_cleanly_and_leaves_nothing(place, warm):
    out, run = _long_run(place, warm, "orphaned")
    assert wait_until(lambda: _going(run.pid, out), timeout=60)
    os.kill(warm.proc.pid, signal.SIGKILL)
    assert run.wait(timeout=60) is not None  # told it is gone, not left waiting ...
    assert _ended(run.pid)  # ... once it is
    # the kernel sent the run SIGINT (its parent died): it ended as on a Ctrl-C
    assert wait_until(lambda: (out / "summary.json").exists(), timeout=60)
    assert wait_until(lambda: json.loads((out / "summary.json").read_text()).get("ended")
                      == "interrupted", timeout=60)
    # place's own check then finds no process and no queue left


def test_a_process_forked_warm_has_popens_manners(tmp_path):
    """``EarlyLower`` in a warm process forks B: its stdin is ours to write, its stderr
    goes where B's would, and it has Popen's poll, wait and returncode."""
    said = tmp_path / "said"
    code = textwrap.dedent(f"""
        import subprocess, sys
        from snarpy import children
        def body():
            line = sys.stdin.readline()
            open({str(said)!r}, "w").write(line)
            print("to stderr", file=sys.stderr)
            return 7
        children.warm_lower = body
        early = children.EarlyLower(["label"])
        assert isinstance(early.proc, children.Forked), type(early.proc)
        try:
            early.proc.wait(timeout=0.2)
            raise SystemExit("it did not wait for its line")
        except subprocess.TimeoutExpired:
            pass
        early.send(["a", "b"])
        early.proc.stdin.close()
        assert early.proc.wait(timeout=30) == 7 and early.proc.poll() == 7
        early.stderr.seek(0)
        print(early.stderr.read().decode(), end="")
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "to stderr\n"
    assert json.loads(said.read_text()) == ["a", "b"]


def test_a_warm_run_killed_is_a_failed_row_saying_so(place, warm, monkeypatch):
    import threading

    from snarpy.sweep import task
    from snarpy.sweep import warm as warm_module
    from snarpy.sweep.plan import Run

    monkeypatch.setattr(warm_module, "_warm", warm)  # the run_one of this worker uses it
    run = Run("avoid", "walls", "pioneer", 0, 100000.0, str(place.path / "killed"))
    rows = []
    worker = threading.Thread(target=lambda: rows.append(task.run_one(run, "killing")))
    worker.start()
    assert wait_until(lambda: [pid for pid, (parent, _) in processes().items()
                               if parent == warm.proc.pid], timeout=60)
    launcher = next(pid for pid, (parent, _) in processes().items()
                    if parent == warm.proc.pid)
    assert wait_until(lambda: _going(launcher, place.path / "killed"), timeout=60)
    os.kill(launcher, signal.SIGKILL)
    worker.join(timeout=60)
    assert rows and rows[0]["ended"].endswith("(killed by SIGKILL)"), rows
    assert rows[0]["seed"] == 0 and "distance_m" not in rows[0]


def test_a_ctrl_c_sent_as_a_run_starts_is_not_lost(place, warm):
    """stop_runs may send SIGINT the moment a run is forked, before it has set itself
    up: it comes once the run is ready, and the run ends, interrupted."""
    out = place.path / "at-once"
    stderr = place.path / "at-once.stderr"
    run = warm.start(["run", "avoid", "--duration", "100000", "--out", str(out)], str(stderr))
    run.send_signal(signal.SIGINT)
    assert run.wait(timeout=60) == 130, stderr.read_text()
    assert "Traceback" not in stderr.read_text()


def test_exit_status_is_that_of_sys_exit(capsys):
    from snarpy.children import exit_status

    assert [exit_status(SystemExit(c)) for c in (None, 0, 3)] == [0, 0, 3]
    assert exit_status(SystemExit("no such world")) == 1
    assert capsys.readouterr().err == "no such world\n"


def test_a_warm_process_gone_before_a_run_is_a_failed_row_saying_so(place, warm, monkeypatch):
    from snarpy.sweep import task
    from snarpy.sweep import warm as warm_module
    from snarpy.sweep.plan import Run

    warm.proc.kill()
    warm.proc.wait()
    with pytest.raises(OSError, match="^the sweep's warm process is gone"):
        warm.start(["run", "avoid", "--out", str(place.path / "never")], os.devnull)
    monkeypatch.setattr(warm_module, "warm", lambda: warm)  # what run_one would use
    row = task.run_one(Run("avoid", "walls", "pioneer", 0, 5.0, str(place.path / "never")))
    assert row["ended"].startswith("failed: the sweep's warm process is gone")
    assert not (place.path / "never" / "summary.json").exists()
