"""`snarpy run`: the paper's two-process agents, each brain with its own real mqI helper.

These start the launcher as a real process (process A: KL, PMLa, PMLb), which starts the
lower brain (process B: PMLc, the simulated Pioneer); both run real helpers and queues.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest
from run.conftest import ROOT_ENV, processes, snarpy
from support import wait_until


def test_the_avoid_agent_drives_the_pioneer_round_the_walls_without_touching_them(clean_after):
    out = clean_after / "avoid"
    result = snarpy("run", "avoid", "--world", "walls", "--duration", "120", "--out", str(out),
                    "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary == json.loads((out / "summary.json").read_text())
    assert summary["agent"] == "avoid" and summary["robot"] == "pioneer"
    assert summary["ended"] == "duration"
    assert summary["sim_seconds"] == pytest.approx(120, abs=0.3)
    assert summary["collisions"] == 0
    assert summary["distance_m"] > 15
    # the paper's cycle: decide, move one way, forget, 4 steps a robot second
    assert summary["primitive_acts"]["decidedirection"] == 480
    moves = sum(summary["primitive_acts"].get(a, 0)
                for a in ("hardturn", "right", "left", "straight"))
    assert moves == 480
    assert summary["acts"]["forgetdirection"] >= 479
    assert summary["directives"]["DISTANCEQ"] == 3 * 480
    assert (out / "trajectory.csv").read_text().count("\n") > 1000
    assert (out / "trajectory.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_cha_cha_agent_goes_forward_and_back_five_times_and_stops(clean_after):
    result = snarpy("run", "chacha", "--out", str(clean_after), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["ended"] == "done"
    assert summary["primitive_acts"] == {"cha1": 5, "cha2": 5}
    start, end = summary["start_pose"], summary["final_pose"]
    assert abs(end["x"] - start["x"]) + abs(end["y"] - start["y"]) < 0.1
    assert summary["distance_m"] > 1.0  # it did move: five times there and back


def test_a_seeded_lockstep_run_repeats_bit_for_bit(tmp_path):
    runs = []
    for name in ("one", "two"):
        result = snarpy("run", "avoid", "--duration", "30", "--seed", "7",
                        "--out", str(tmp_path / name))
        assert result.returncode == 0, result.stderr
        runs.append((tmp_path / name / "trajectory.csv").read_text())
    assert runs[0] == runs[1]


def test_the_direct_back_end_runs_the_same_agent(clean_after):
    result = snarpy("run", "chacha", "--backend", "direct", "--out", str(clean_after),
                    "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["primitive_acts"] == {"cha1": 5, "cha2": 5}


def test_a_bad_world_file_is_one_clear_line_and_leaves_nothing(clean_after):
    world = clean_after / "broken.toml"
    world.write_text("[robot]\nstart = [0, 0]\n[[box]]\nsize = 'big'\n")
    result = snarpy("run", "avoid", "--world", str(world), "--out", str(clean_after / "o"))
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert "broken.toml" in result.stderr and "lower brain did not start" in result.stderr


def test_a_bad_kl_file_names_file_line_and_column_and_starts_nothing(clean_after):
    agent = clean_after / "typo.snepslog"
    agent.write_text("possibledirection(left).\nActPlan(avoid, snsequence(a, b).\n")
    result = snarpy("run", str(agent), "--out", str(clean_after / "o"))
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert "typo.snepslog:2:" in result.stderr


def test_an_unknown_agent_lists_the_bundled_ones():
    result = snarpy("run", "dance")
    assert result.returncode == 2
    assert "avoid" in result.stderr and "chacha" in result.stderr


def test_ctrl_c_ends_both_brains_cleanly_and_keeps_the_outputs(clean_after, start_run):
    out = clean_after / "interrupted"
    proc = start_run(out)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ended"] == "interrupted"
    assert summary["sim_seconds"] > 0


def test_the_lower_brain_dying_is_a_clear_error_and_leaves_nothing(clean_after, start_run):
    out = clean_after / "killed"
    proc = start_run(out)
    # processes() skips those that end while it looks (a busy machine has many)
    lower = [pid for pid, cmd in processes().items() if "snarpy.sim" in cmd and str(out) in cmd]
    assert len(lower) == 1
    os.kill(lower[0], signal.SIGKILL)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert "lower brain died" in stderr and len(stderr.strip().splitlines()) == 1
    assert "the lower brain died: killed by SIGKILL" in stderr  # not "exit status -9"


def test_the_launcher_dying_at_start_up_takes_the_lower_brain_with_it(clean_after):
    out = clean_after / "early"
    proc = subprocess.Popen([sys.executable, "-m", "snarpy", "run", "avoid", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=ROOT_ENV)
    # kill the launcher as soon as process B exists, before the two bridges can have met
    assert wait_until(lambda: any(" -m snarpy.sim " in c and str(out) in c
                                  for c in processes().values()), timeout=60)
    proc.kill()
    proc.wait()
    # clean_after then checks that B, its helper and the queues are all gone


def test_the_higher_brain_dying_ends_the_lower_brain_too(clean_after, start_run):
    out = clean_after / "orphan"
    proc = start_run(out)
    proc.kill()  # SIGKILL: the launcher cannot clean up; the bridge must tell the robot
    proc.wait()
    assert wait_until(lambda: (out / "summary.json").is_file(), timeout=30)
    summary = json.loads((out / "summary.json").read_text())
    # the bridge tells it ("peer gone"), or the kernel's parent-death signal does first
    assert summary["ended"] in ("peer gone", "interrupted")


def test_realtime_runs_on_the_wall_clock(clean_after):
    result = snarpy("run", "avoid", "--realtime", "--duration", "3", "--out", str(clean_after),
                    "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["clock"] == "realtime" and summary["ended"] == "duration"
    # in realtime the robot's three seconds take (at least) three seconds of the wall clock
    assert summary["wall_seconds"] >= 3.0
    assert summary["sim_seconds"] >= 2.5


def test_a_users_own_agent_file_runs_with_its_pmla_module_beside_it(clean_after):
    agent = clean_after / "spinner.snepslog"
    agent.write_text(
        "; Turns on the spot, then looks ahead.\n"
        "ActPlan(spin, snsequence(turn, turn, turn, turn, look)).\n"
    )
    (clean_after / "spinner.py").write_text(
        "from snarpy.pml import primaction\n"
        "from snarpy.pml.pmlb import ask_distance, basic_move_step\n\n"
        "@primaction\n"
        "def turn(kl):\n"
        "    basic_move_step(0.0, 0.5)\n\n"
        "@primaction\n"
        "def look(kl):\n"
        "    kl.add(f\"ahead({round(ask_distance('front'), 1)})\")\n"
    )
    result = snarpy("run", str(agent), "--act", "spin", "--world", "empty",
                    "--out", str(clean_after / "out"), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["agent"] == "spinner" and summary["ended"] == "done"
    assert summary["primitive_acts"] == {"turn": 4, "look": 1}
    assert summary["sim_seconds"] == pytest.approx(1.0, abs=0.06)
    start, end = summary["start_pose"]["heading_deg"], summary["final_pose"]["heading_deg"]
    assert (end - start) % 360 > 10  # it turned counter-clockwise, on the spot
    assert abs(summary["final_pose"]["x"] - summary["start_pose"]["x"]) < 0.05


def test_on_a_terminal_a_long_run_shows_its_progress(clean_after):
    import pty

    leader, follower = pty.openpty()
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "snarpy", "run", "avoid", "--duration", "300",
             "--out", str(clean_after)],
            stdout=subprocess.PIPE, stderr=follower, text=True, timeout=300, env=ROOT_ENV,
        )
        os.close(follower)
        follower = -1
        shown = b""
        while True:
            try:
                chunk = os.read(leader, 65536)
            except OSError:  # the terminal's other end is closed: all read
                break
            if not chunk:
                break
            shown += chunk
    finally:
        if follower >= 0:
            os.close(follower)
        os.close(leader)
    assert proc.returncode == 0
    assert b"robot s" in shown and b"acts" in shown  # "avoid:   123.0 / 300 robot s, N acts"
    assert "drove the pioneer" in proc.stdout
