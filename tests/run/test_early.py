"""Process B started before its run is known (``snarpy.children.EarlyLower``): it loads,
takes its command line from its stdin, and is called off cleanly when none comes; what it
does ahead (a physics client); and how snarpy's processes end (``exit_now``)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest
from run.conftest import processes
from support import wait_until

from snarpy.children import ARGS_ON_STDIN, EarlyLower, ended_how
from snarpy.errors import SnarpyError
from snarpy.launcher import LowerBrain

EARLY = [sys.executable, "-m", "snarpy.sim", ARGS_ON_STDIN]


def early_b(tmp_path, line: bytes | None) -> subprocess.CompletedProcess:
    """B started early in ``tmp_path``, sent ``line`` (None: its stdin just ends)."""
    return subprocess.run(EARLY, input=line or b"", capture_output=True, cwd=tmp_path,
                          timeout=120)


def test_b_runs_the_command_line_it_is_sent(tmp_path):
    out = tmp_path / "out"
    line = json.dumps(["Avoid", "--duration", "2", "--seed", "4", "--out", str(out)])
    done = early_b(tmp_path, line.encode() + b"\n")
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["brain"], summary["seed"], summary["sim_seconds"]) == ("Avoid", 4, 2.0)


def test_b_whose_stdin_ends_first_exits_having_done_nothing(tmp_path):
    done = early_b(tmp_path, None)
    assert (done.returncode, done.stdout, done.stderr) == (0, b"", b"")
    assert list(tmp_path.iterdir()) == []  # no runs/ dir, no outputs


def test_a_garbled_command_line_is_one_clear_line(tmp_path):
    done = early_b(tmp_path, b'{"brain": "Avoid"}\n')
    assert done.returncode == 2
    assert done.stderr.decode().splitlines() == [
        "snarpy: error: --args-on-stdin: expected a JSON list of strings on stdin, got "
        "'{\"brain\": \"Avoid\"}'"]
    assert list(tmp_path.iterdir()) == []


def test_called_off_it_is_gone_at_once(tmp_path):
    early = EarlyLower(["test-early", str(tmp_path)])
    # labelled for ps (once its exec has set its arguments: Popen returns a moment before)
    assert wait_until(lambda: any(str(tmp_path) in cmd for cmd in processes().values()))
    early.close()
    assert early.proc.returncode is not None
    assert not any(str(tmp_path) in cmd for cmd in processes().values())


def test_a_live_view_run_starts_b_anew_with_the_pipe(tmp_path):
    """B must inherit the live view's pipe, which the early process was not given: it is
    called off and B started with it."""
    early = EarlyLower(["test-early", str(tmp_path)])
    read, write = os.pipe()
    lower = None
    try:
        lower = LowerBrain(["--out", str(tmp_path / "out")], gated=True, feed_fd=write,
                           early=early)
        assert early.proc.returncode is not None  # called off ...
        assert lower.proc is not early.proc and lower.alive()  # ... and B started anew
        assert f"--feed-fd {write}" in " ".join(lower.proc.args)
    finally:
        if lower is not None:
            lower.close()
        os.close(read)
        os.close(write)


def test_a_run_takes_over_the_early_process_and_closes_nothing_of_it(tmp_path):
    early = EarlyLower(["test-early", str(tmp_path)])
    lower = LowerBrain(["--out", str(tmp_path / "out")], gated=True, early=early)
    try:
        assert lower.proc is early.proc and lower.alive()
        early.close()  # it is the run's now: closing the early handle leaves it alone
        assert lower.alive()
    finally:
        lower.close()
    assert lower.proc.returncode is not None


def test_a_b_dead_before_its_command_line_came_is_stopped_without_an_error(tmp_path):
    # (a Ctrl-C at a run's start can kill B first: its command line is then left unsent,
    # in the pipe's buffer, and stopping the run must not fail on it with a broken pipe)
    early = EarlyLower(["test-early", str(tmp_path)])
    early.proc.kill()
    early.proc.wait()
    lower = LowerBrain(["--out", str(tmp_path / "out")], gated=True, early=early)
    lower.stop()
    assert not lower.alive() and lower.proc.stdin.closed
    assert not (tmp_path / "out").exists()


def test_how_a_process_ended_is_worded_the_same_for_a_run_and_a_sweep_row():
    assert [ended_how(s) for s in (0, 2, -9, -15, -40)] == [
        "exit status 0", "exit status 2", "killed by SIGKILL", "killed by SIGTERM",
        "killed by signal 40"]  # (a real-time signal has no name)


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)


def test_exit_now_flushes_runs_atexit_and_keeps_the_status():
    done = _python("import atexit, sys\n"
                   "from snarpy.children import exit_now\n"
                   "atexit.register(lambda: print('atexit ran'))\n"
                   "sys.stdout.write('buffered, no newline')\n"
                   "exit_now(3)\n")
    assert done.returncode == 3
    assert done.stdout == "buffered, no newlineatexit ran\n"


def test_exit_now_waits_for_a_thread_still_going():
    done = _python("import threading, time\n"
                   "from snarpy.children import exit_now\n"
                   "def late():\n"
                   "    time.sleep(0.3)\n"
                   "    print('the thread finished', flush=True)\n"
                   "threading.Thread(target=late).start()\n"
                   "exit_now(4)\n")
    assert (done.returncode, done.stdout) == (4, "the thread finished\n")


def test_a_client_opened_ahead_is_the_next_direct_one_and_never_a_window(monkeypatch):
    from snarpy.sim import bullet

    bullet.open_ahead()
    ahead = bullet._ready[0]
    client = bullet.connect()
    try:
        assert client == ahead and bullet._ready == []
        assert bullet.p.isConnected(physicsClientId=client)
    finally:
        bullet.disconnect(client)
    bullet.open_ahead()
    ahead = bullet._ready[0]
    monkeypatch.delenv("DISPLAY", raising=False)  # so the window it asks for is refused
    with pytest.raises(SnarpyError, match="--gui needs a display"):
        bullet.connect(gui=True)
    assert bullet._ready == [] and not bullet.p.isConnected(physicsClientId=ahead)


@pytest.mark.parametrize("bad", [["--duration", "inf"], ["--seed", "-1"],
                                 ["--out", "/proc/no/such/place"]])
def test_what_needs_nothing_loaded_is_refused_before_b_starts(tmp_path, monkeypatch, capsys,
                                                              bad):
    from snarpy import children, cli

    started = []
    monkeypatch.setattr(children, "EarlyLower", lambda *a, **k: started.append(a))
    assert cli.main(["run", "chacha", "--out", str(tmp_path / "o"), *bad]) == 2
    assert capsys.readouterr().err.startswith(f"snarpy: error: {bad[0]}")
    assert started == []


# -- B spawned in the launcher's first milliseconds (snarpy.early) ---------------------------


def test_only_a_run_that_starts_its_lower_brain_here_spawns_one_ahead():
    from snarpy import early

    assert early.wanted(["run", "avoid", "--out", "x"])
    assert not any(early.wanted(argv) for argv in (
        ["run"], ["brain", "Avoid"], ["sweep", "plan.toml"], ["run", "avoid", "--help"],
        ["run", "avoid", "--view"], ["run", "avoid", "--connect=tcp://127.0.0.1:5555"]))


def test_the_early_lower_brain_takes_the_one_spawned_ahead_and_runs_it(tmp_path):
    from snarpy import early

    out = tmp_path / "out"
    argv = ["run", "avoid", "--out", str(out)]
    early.start(argv)
    ahead = [pid for pid, cmd in processes().items() if f"--out {out}" in cmd]
    assert len(ahead) == 1
    lower = EarlyLower(["snarpy", *argv])
    assert lower.proc.pid == ahead[0]  # taken, not started anew
    lower.send(["Avoid", "--duration", "1", "--out", str(out)])
    assert lower.proc.wait(timeout=120) == 0, lower.stderr.seek(0) or lower.stderr.read()
    assert json.loads((out / "summary.json").read_text())["sim_seconds"] == 1.0
    lower.stderr.close()


def test_one_spawned_ahead_for_another_command_line_or_for_nobody_is_called_off(tmp_path):
    from snarpy import early

    def running(marker: str) -> list[int]:
        return [pid for pid, cmd in processes().items() if marker in cmd]

    early.start(["run", "avoid", "--out", str(tmp_path / "a")])
    # (in ps once its exec has set its arguments, a moment after the spawn returned)
    assert wait_until(lambda: running(str(tmp_path / "a")))
    lower = EarlyLower(["snarpy", "run", "avoid", "--out", str(tmp_path / "b")])
    try:
        assert not running(str(tmp_path / "a"))  # called off: the one asked for is started
        assert wait_until(lambda: running(str(tmp_path / "b")))
    finally:
        lower.close()
    early.start(["run", "avoid", "--out", str(tmp_path / "c")])
    early.call_off()
    assert not running(str(tmp_path / "c"))
    assert list(tmp_path.iterdir()) == []  # none of them wrote anything


def test_one_spawned_ahead_ends_when_its_launcher_dies_before_sending_anything(tmp_path):
    out = tmp_path / "out"
    code = ("import os, time\n"
            "from snarpy import early\n"
            f"early.start(['run', 'avoid', '--out', {str(out)!r}])\n"
            "time.sleep(0.3)\n"
            "os._exit(0)  # dead: no call-off, no end of its pipe but the kernel's\n")
    subprocess.run([sys.executable, "-c", code], timeout=60, check=True)
    assert wait_until(lambda: not any(str(out) in c for c in processes().values()), 60)
    assert not out.exists()


def test_a_run_that_fails_its_checks_leaves_no_lower_brain_behind(tmp_path):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "snarpy", "run", "avoid", "--duration", "-1",
                           "--out", str(out)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "--duration" in done.stderr
    assert not any(str(out) in c for c in processes().values())
    assert not out.exists()


def test_one_spawned_ahead_inherits_none_of_its_launchers_own_descriptors(tmp_path):
    """As a child started by Popen (close_fds): a descriptor the launcher was handed by its
    own parent does not reach B."""
    out = tmp_path / "out"
    read, write = os.pipe()
    code = ("import json, os\n"
            "from snarpy import early\n"
            f"early.start(['run', 'avoid', '--out', {str(out)!r}])\n"
            "pid, links = early._ahead[0], []\n"
            "for fd in os.listdir(f'/proc/{pid}/fd'):\n"
            "    try:\n"
            "        links.append(os.readlink(f'/proc/{pid}/fd/{fd}'))\n"
            "    except OSError:\n"
            "        pass\n"
            "print(json.dumps(links), flush=True)\n"
            "early.call_off()\n")
    ours = f"pipe:[{os.fstat(write).st_ino}]"
    try:
        done = subprocess.run([sys.executable, "-c", code], pass_fds=(write,),
                              capture_output=True, text=True, timeout=60)
    finally:
        os.close(read)
        os.close(write)
    assert done.returncode == 0, done.stderr
    links = json.loads(done.stdout)
    assert links and ours not in links


class _WrappedStop(type(sys)):
    """A snarpy.cli whose loading is cut by SIGTERM the way Python 3.11 wraps it when it
    comes inside a class body's ``__set_name__``: a RuntimeError caused by the stop."""

    def __getattr__(self, name):
        from snarpy.signals import Interrupted

        try:
            raise Interrupted(signal.SIGTERM)
        except Interrupted as stop:
            raise RuntimeError("Error calling __set_name__ on 'cached_property'") from stop


def test_a_stop_that_comes_out_of_an_import_wrapped_is_still_one_line(monkeypatch, capsys):
    from snarpy import __main__ as entry_point
    from snarpy import early

    called_off = []
    monkeypatch.setattr(sys, "argv", ["snarpy", "run", "avoid"])
    monkeypatch.setattr(early, "wanted", lambda argv: True)
    monkeypatch.setattr(early, "start", lambda argv: None)
    monkeypatch.setattr(early, "call_off", lambda: called_off.append(True))
    monkeypatch.setitem(sys.modules, "snarpy.cli", _WrappedStop("snarpy.cli"))
    with pytest.raises(SystemExit) as ended:
        entry_point.main()
    assert ended.value.code == 143 and called_off == [True]
    assert capsys.readouterr().err == "snarpy: stopped by SIGTERM\n"


def test_an_error_with_no_stop_in_it_is_not_taken_for_one():
    from snarpy.signals import Interrupted, stop_within

    try:
        try:
            raise Interrupted(signal.SIGINT)
        except Interrupted as stop:
            raise RuntimeError("wrapped") from stop
    except RuntimeError as error:
        assert stop_within(error).ended == "interrupted"
    assert stop_within(ValueError("a bug")) is None
