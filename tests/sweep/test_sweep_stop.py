"""A sweep that goes wrong: runs that fail are rows saying why, a Ctrl-C stops everything
and leaves nothing running and no queue, and the same command then finishes the job."""

from __future__ import annotations

import csv
import os
import pty
import signal
import subprocess
import sys

from support import wait_until
from sweep.places import with_prefix

from snarpy import cli


def rows(path):
    return list(csv.DictReader(path.open()))


def test_runs_that_fail_are_rows_saying_why_and_run_again_next_time(place):
    bad = place.path / "stumble.snepslog"
    bad.write_text("ActPlan(stumble, snsequence(x\n")
    args = ("sweep", str(bad), "--seeds", "0:2", "--duration", "5", "--workers", "2")
    first = place.snarpy(*args)
    assert first.returncode == 1, first.stderr
    assert "ran 2, 0 done already, 2 failed" in first.stdout
    table = rows(place.path / "sweeps" / "stumble" / "results.csv")
    assert [r["seed"] for r in table] == ["0", "1"]
    for r in table:
        assert r["ended"].startswith(f"failed: {bad}:1:") and "(exit status 2)" in r["ended"]
        assert "distance_m" not in r  # a run that never ran has no figures
    assert "| walls | pioneer | 2 | - | - | - | 2 |" in (
        place.path / "sweeps" / "stumble" / "summary.md").read_text()
    again = place.snarpy(*args)
    assert "ran 2, 0 done already, 2 failed" in again.stdout  # failed runs are not done


def test_bad_input_is_one_line_naming_it(tmp_path, monkeypatch, capsys):
    cases = [
        (("sweep", "nosuchagent"), "no bundled agent named 'nosuchagent'"),
        (("sweep", "avoid", "--seeds", "9:3"), "--seeds '9:3' names no seed"),
        (("sweep", "avoid", "--worlds", "walls,moon"), "moon"),
        (("sweep", "avoid", "--robots", "tank"), "unknown robot 'tank'"),
        (("sweep", "avoid", "--brain", "Avoid"), "an AGENT or --brain BRAIN"),
        (("sweep", "avoid", "--workers", "0"), "--workers must be at least 1"),
        (("sweep", "avoid", "--duration", "-1"), "--duration must be a positive"),
        (("sweep", "avoid", "--scheduler", "tcp://127.0.0.1:9"),
         "--scheduler tcp://127.0.0.1:9: no Dask scheduler answered"),
    ]
    monkeypatch.chdir(tmp_path)
    for args, says in cases:
        assert cli.main([*args, "--out", "out"]) == 2, args
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("snarpy: error: ") and says in lines[0], \
            (args, lines)
        assert not (tmp_path / "out" / "runs").exists()


def test_ctrl_c_stops_the_workers_and_their_runs_and_the_same_command_finishes(place):
    args = ["sweep", "avoid", "--seeds", "0:2", "--duration", "200", "--workers", "2"]
    terminal, tty = pty.openpty()  # the progress bar is for terminals
    sweep = subprocess.Popen([sys.executable, "-m", "snarpy", *args], cwd=place.path,
                             env=place.env, stdout=subprocess.DEVNULL, stderr=tty,
                             start_new_session=True,
                             # as at a terminal, even if this test runs with SIGINT ignored
                             # (a background job): else the sweep ignores the Ctrl-C too
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    os.close(tty)
    out = place.path / "sweeps" / "avoid"
    try:
        assert wait_until(lambda: len(_lower_brains(place)) == 2, timeout=120), \
            "two runs never got going"  # at whatever stage they are, a Ctrl-C stops them
        os.killpg(sweep.pid, signal.SIGINT)  # what Ctrl-C at a terminal does
        assert sweep.wait(timeout=120) == 130
    finally:
        if sweep.poll() is None:
            os.killpg(sweep.pid, signal.SIGKILL)
            sweep.wait()
    shown = os.read(terminal, 65536).decode(errors="replace")
    os.close(terminal)
    assert "0/2 runs, 0 failed, time left unknown yet" in shown
    assert place.left_behind() == ([], [])
    interrupted = rows(out / "results.csv")
    assert [r["ended"] for r in interrupted] == ["interrupted", "interrupted"]
    done = place.snarpy(*args)
    assert done.returncode == 0, done.stderr
    assert "ran 2, 0 done already, 0 failed" in done.stdout
    assert [r["ended"] for r in rows(out / "results.csv")] == ["duration"] * 2


def _lower_brains(place):
    """The lower brains of this place's runs now going."""
    return [cmd for cmd in with_prefix(place.prefix, place.path) if " -m snarpy.sim " in cmd]



def test_a_sweep_started_with_ctrl_c_ignored_still_stops_on_it(place):
    """As `snarpy run` does: a background job (`snarpy sweep ... &` in a script) starts
    with SIGINT ignored, and a Ctrl-C sent to it must still stop the sweep."""
    args = ["sweep", "avoid", "--seeds", "0:1", "--duration", "200", "--workers", "1"]
    sweep = subprocess.Popen([sys.executable, "-m", "snarpy", *args], cwd=place.path,
                             env=place.env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True, start_new_session=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    try:
        assert wait_until(lambda: len(_lower_brains(place)) == 1, timeout=120)
        os.killpg(sweep.pid, signal.SIGINT)
        _, err = sweep.communicate(timeout=120)
    finally:
        if sweep.poll() is None:
            os.killpg(sweep.pid, signal.SIGKILL)
            sweep.wait()
    assert sweep.returncode == 130, err
    assert place.left_behind() == ([], [])
    out = place.path / "sweeps" / "avoid"
    assert [r["ended"] for r in rows(out / "results.csv")] == ["interrupted"]
