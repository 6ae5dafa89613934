"""`snarpy run` under bad input and hard ends (issue 9 items 5 to 7): every mistake is one
line found before any process starts, every ended run's summary says what was done until
then, and the out dir only ever holds one run's outputs."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import pytest
from run.conftest import ROOT_ENV, parent_of, processes, snarpy
from support import wait_until


def one_line(result: subprocess.CompletedProcess) -> str:
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2 and len(lines) == 1, result.stderr
    return lines[0]


# -- item 5: the out dir, checked before anything starts -----------------------------------


def test_an_out_dir_that_is_a_file_is_one_line(clean_after):
    taken = clean_after / "taken"
    taken.write_text("mine\n")
    assert "is a file, not a directory" in one_line(snarpy("run", "chacha", "--out", str(taken)))
    under = one_line(snarpy("run", "chacha", "--out", str(taken / "runs")))
    assert f"lies under {taken}, which is a file" in under
    assert taken.read_text() == "mine\n"


@pytest.fixture
def read_only_dir():
    """A directory this user cannot write in: mode 0555, or for root (who writes anywhere)
    a read-only tmpfs mounted there."""
    place = tempfile.mkdtemp(prefix="snarpy-ro-", dir="/tmp")
    mounted = False
    if os.geteuid() == 0:
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "none", place],
                                 capture_output=True).returncode == 0
        if not mounted:
            os.rmdir(place)
            pytest.skip("root without the right to mount: cannot make a read-only directory")
    else:
        os.chmod(place, 0o555)
    yield place
    if mounted:
        subprocess.run(["umount", place], check=True)
    os.chmod(place, 0o755)
    shutil.rmtree(place)


def test_a_read_only_out_dir_is_one_line_before_anything_starts(clean_after, read_only_dir):
    line = one_line(snarpy("run", "chacha", "--out", read_only_dir))
    assert line.startswith(f"snarpy: error: --out {read_only_dir}: cannot write there (")
    assert os.listdir(read_only_dir) == []
    assert one_line(snarpy("run", "chacha", "--out", f"{read_only_dir}/a/b")).startswith(
        f"snarpy: error: --out {read_only_dir}/a/b: cannot write there (")


# -- item 6: every argument checked before any process starts ------------------------------


@pytest.mark.parametrize(("option", "value"), [
    ("--duration", "inf"), ("--duration", "1e308"), ("--duration", "nan"), ("--seed", "-1"),
])
def test_a_bad_number_is_refused_before_any_process_starts(clean_after, option, value):
    result = snarpy("run", "chacha", option, value, "--out", str(clean_after / "o"))
    assert one_line(result).startswith(f"snarpy: error: {option} must be")
    assert not (clean_after / "o").exists()


def test_a_kl_file_without_the_act_starts_nothing_and_keeps_the_last_run(clean_after):
    out = clean_after / "out"
    out.mkdir()
    (out / "summary.json").write_text('{"from": "the last run"}\n')
    agent = clean_after / "idle.snepslog"
    agent.write_text("possibledirection(left).\n")
    line = one_line(snarpy("run", str(agent), "--out", str(out)))
    assert "nothing to perform for 'idle'" in line and "idle.snepslog" in line
    assert json.loads((out / "summary.json").read_text()) == {"from": "the last run"}
    assert "--act" in one_line(snarpy("run", "chacha", "--act", "tango", "--out", str(out)))


# -- item 7: the right blame, and nothing lost -----------------------------------------------


def test_a_failed_run_leaves_no_stale_trajectory_beside_its_summary(clean_after):
    out = clean_after / "out"
    assert snarpy("run", "chacha", "--out", str(out)).returncode == 0
    assert (out / "trajectory.csv").is_file() and (out / "replay.html").is_file()
    world = clean_after / "broken.toml"
    world.write_text("[robot]\nstart = [0, 0]\n")
    assert "lower brain did not start" in one_line(
        snarpy("run", "chacha", "--world", str(world), "--out", str(out)))
    assert not any((out / name).exists() for name in
                   ("summary.json", "trajectory.csv", "trajectory.png", "replay.html"))


def test_the_launchers_own_helper_dying_is_blamed_on_it_not_on_the_lower_brain(
        clean_after, start_run):
    out = clean_after / "helper"
    proc = start_run(out)
    ours = [pid for pid, cmd in processes().items()
            if "/bin/mqi " in cmd and parent_of(pid) == proc.pid]
    assert len(ours) == 1
    os.kill(ours[0], signal.SIGKILL)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 2, stderr
    assert len(stderr.strip().splitlines()) == 1, stderr
    assert "the higher brain's side of the bridge failed" in stderr, stderr
    assert "lower brain died" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "failed" and summary["primitive_acts"]["decidedirection"] > 0


def test_the_lower_brain_dying_keeps_the_acts_done_until_then(clean_after, start_run):
    out = clean_after / "killed"
    proc = start_run(out)
    lower = [pid for pid, cmd in processes().items()
             if " -m snarpy.sim " in cmd and str(out) in cmd]
    os.kill(lower[0], signal.SIGKILL)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 2 and "the lower brain died" in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "failed" and "lower brain died" in summary["error"]
    assert summary["primitive_acts"]["decidedirection"] > 0


@pytest.mark.parametrize(("sig", "status", "ended"), [
    (signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated"),
])
def test_a_stopped_run_says_so_and_keeps_its_acts(clean_after, start_run, sig, status, ended):
    out = clean_after / ended
    proc = start_run(out)
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == status, stderr
    if sig == signal.SIGTERM:
        assert stderr.strip().splitlines() == [
            "snarpy: stopped by SIGTERM; the run's outputs are written"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == ended and summary["sim_seconds"] > 0
    assert summary["primitive_acts"]["decidedirection"] > 0
    assert (out / "trajectory.csv").is_file()


@pytest.mark.parametrize(("leaving", "said"), [
    ("sys.exit(3)", "called sys.exit(3)"), ("raise RuntimeError('no way on')", "no way on"),
])
def test_an_act_that_calls_sys_exit_is_a_message_and_a_summary(clean_after, leaving, said):
    # the robot's time in the summary is the time the KL slept: PMLb's last sleep (not
    # waited for, in lockstep) is over before the run ends
    agent = clean_after / "quitter.snepslog"
    agent.write_text("ActPlan(quitter, snsequence(step, snsequence(step, leave))).\n")
    (clean_after / "quitter.py").write_text(
        "import sys\nfrom snarpy.pml import primaction\nfrom snarpy.pml.pmlb import "
        "basic_move_step\n\n@primaction\ndef step(kl):\n    basic_move_step(0.2, 0.0)\n\n"
        f"@primaction\ndef leave(kl):\n    {leaving}\n")
    out = clean_after / "out"
    line = one_line(snarpy("run", str(agent), "--out", str(out)))
    assert said in line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "failed" and summary["primitive_acts"] == {"step": 2, "leave": 1}
    assert summary["sim_seconds"] == pytest.approx(0.5, abs=0.06)


@pytest.mark.parametrize(("sig", "delay"), [
    (signal.SIGINT, 0.0), (signal.SIGINT, 0.1), (signal.SIGINT, 0.3), (signal.SIGTERM, 0.0),
])
def test_a_stop_during_start_up_is_one_line_and_leaves_nothing(clean_after, sig, delay):
    out = clean_after / f"early{delay}"
    proc = subprocess.Popen(
        [sys.executable, "-m", "snarpy", "run", "avoid", "--duration", "100000",
         "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=ROOT_ENV, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert wait_until(lambda: any(" -m snarpy.sim " in c and str(out) in c
                                      for c in processes().values()), timeout=60)
        time.sleep(delay)
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    terminated = sig == signal.SIGTERM
    assert proc.returncode == (143 if terminated else 130), stderr  # never lost
    assert "Traceback" not in stderr
    if terminated:
        assert len(stderr.strip().splitlines()) == 1, stderr
        assert stderr.startswith("snarpy: stopped by SIGTERM")
    elif stderr.strip():  # stopped while starting: the one line says so
        began = f"snarpy: interrupted before the run began; wrote {out}/summary.json"
        # before the brains met, or as they met (a summary then says it was interrupted)
        assert stderr.strip().splitlines() in (["snarpy: interrupted"], [began])
        if (out / "summary.json").exists():
            assert json.loads((out / "summary.json").read_text())["ended"] == "interrupted"
    else:  # it had just started performing: an ordinary interrupted run
        assert "ended: interrupted" in stdout


def test_the_lower_brain_loads_while_the_agent_does_and_waits_unconnected(clean_after):
    """Start-up overlaps: process B is started first (before the launcher loads, so before
    the agent's PMLa module is read), and until the agent has loaded it has started no
    helper (so it made no queue)."""
    out = clean_after / "out"
    agent = clean_after / "watcher.snepslog"
    agent.write_text("ActPlan(look, snsequence(glance, glance)).\n")
    seen = clean_after / "seen.json"
    (clean_after / "watcher.py").write_text(
        "import json, os, time\n"
        "from snarpy.pml import primaction\n"
        "from snarpy.pml.pmlb import ask_distance\n\n"
        "def _lower():\n"
        "    for pid in filter(str.isdigit, os.listdir('/proc')):\n"
        "        try:\n"
        "            cmd = open(f'/proc/{pid}/cmdline', 'rb').read().replace(b'\\0', b' ')\n"
        "        except OSError:\n"
        "            continue\n"
        f"        if b' -m snarpy.sim ' in cmd and {str(out)!r}.encode() in cmd:\n"
        "            return int(pid)\n\n"
        "def _children(pid):\n"
        "    found = []\n"
        "    for child in filter(str.isdigit, os.listdir('/proc')):\n"
        "        try:\n"
        "            stat = open(f'/proc/{child}/stat').read().rsplit(')', 1)[1].split()\n"
        "        except OSError:\n"
        "            continue\n"
        "        if int(stat[1]) == pid:\n"
        "            found.append(child)\n"
        "    return found\n\n"
        "lower = None\n"
        "for _ in range(300):\n"
        "    lower = _lower()\n"
        "    if lower:\n"
        "        break\n"
        "    time.sleep(0.05)\n"
        "time.sleep(1.0)  # long enough for B to load and, were it not gated, start its helper\n"
        f"open({str(seen)!r}, 'w').write(json.dumps(\n"
        "    {'lower': lower, 'helpers': len(_children(lower)) if lower else None,\n"
        "     'early': lower and b'--args-on-stdin'\n"
        "              in open(f'/proc/{lower}/cmdline', 'rb').read()}))\n\n"
        "@primaction\n"
        "def glance(kl):\n"
        "    ask_distance('front')\n"
    )
    result = snarpy("run", str(agent), "--act", "look", "--world", "empty", "--out", str(out),
                    "--json")
    assert result.returncode == 0, result.stderr
    while_loading = json.loads(seen.read_text())
    assert while_loading["lower"] is not None  # B was there while the agent loaded ...
    assert while_loading["helpers"] == 0  # ... and had started nothing ...
    assert while_loading["early"]  # ... started before the launcher knew the run
    assert json.loads(result.stdout)["primitive_acts"] == {"glance": 2}
