"""The two halves of a run in two shells: ``snarpy lower --listen`` (PMLc and the robot)
and ``snarpy run AGENT --connect`` (the KL), each a real process with its own real mqI
helper, over ZeroMQ on loopback TCP and on a Unix socket; and every way such a run can
fail to begin or end early, each one line on the side that sees it, with nothing left.
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from ipc.test_zmq import free_port
from run.conftest import ROOT_ENV, processes, snarpy
from support import LOWER_IP, ip, require, wait_until

from snarpy import robotipc


@pytest.fixture(autouse=True)
def _needs_zmq():
    require(robotipc.zmq_available(), "mqI built with ZeroMQ",
            "apt-get install libzmq3-dev, then reinstall snarpy")


ROOT = Path(__file__).resolve().parents[2]


def tcp() -> str:
    return f"tcp://127.0.0.1:{free_port()}"


class Halves:
    """Start either half as the user would, in its own process; nothing outlives a test."""

    def __init__(self) -> None:
        self.started: list[subprocess.Popen] = []
        self.endpoints: set[str] = set()

    def start(self, *args: str, netns: str | None = None) -> subprocess.Popen:
        self.endpoints |= {args[i + 1] for i, arg in enumerate(args[:-1])
                           if arg in ("--listen", "--connect")}
        command = [sys.executable, "-m", "snarpy", *args]
        if netns is not None:
            command = ["ip", "netns", "exec", netns, *command]
        proc = subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ROOT_ENV,
            # as at a terminal, even if this test runs with SIGINT ignored (a background job)
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        self.started.append(proc)
        return proc

    def stop_all(self) -> None:
        for proc in self.started:
            if proc.poll() is None:
                proc.kill()
            proc.communicate()


@pytest.fixture
def halves(tmp_path):
    started = Halves()
    yield started
    started.stop_all()
    markers = {str(tmp_path), *started.endpoints}
    assert wait_until(lambda: not left_behind(markers), timeout=10), left_behind(markers)


def left_behind(markers: set[str]) -> list[str]:
    """The processes of a test's runs still there: brains naming its tmp dir, helpers
    naming one of its endpoints."""
    return [cmd for cmd in processes().values() if any(m in cmd for m in markers)]


def ends(proc: subprocess.Popen, timeout: float = 120) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


def error_line(err: str) -> str:
    """The one ``snarpy: error:`` line a failed half printed (its only error)."""
    lines = [line for line in err.splitlines() if line.startswith("snarpy: error:")]
    assert len(lines) == 1, err
    return lines[0]


def test_the_halves_over_tcp_drive_the_very_run_one_launcher_drives(halves, tmp_path):
    endpoint = tcp()
    lower = halves.start("lower", "--listen", endpoint, "--seed", "3",
                         "--out", str(tmp_path / "lower"), "--json")
    higher = halves.start("run", "avoid", "--connect", endpoint, "--seed", "3",
                          "--duration", "120", "--out", str(tmp_path / "higher"), "--json")
    status, out, err = ends(higher)
    assert status == 0, err
    mine = json.loads(out)
    assert mine == json.loads((tmp_path / "higher" / "summary.json").read_text())
    assert mine["ended"] == "duration" and mine["lower"] == endpoint
    assert mine["primitive_acts"]["decidedirection"] == 480  # 4 steps a robot second
    status, out, err = ends(lower)
    assert status == 0, err
    theirs = json.loads(out)
    assert theirs["ended"] == "END" and theirs["collisions"] == 0
    assert theirs["sim_seconds"] == pytest.approx(120, abs=0.3)
    assert theirs["directives"]["DISTANCEQ"] == 3 * 480
    assert (tmp_path / "lower" / "trajectory.png").is_file()
    assert not (tmp_path / "higher" / "trajectory.csv").exists()  # it is the lower's
    # the same seeded run with both brains started by one launcher, queues between them
    local = snarpy("run", "avoid", "--seed", "3", "--duration", "120",
                   "--out", str(tmp_path / "local"))
    assert local.returncode == 0, local.stderr
    assert ((tmp_path / "lower" / "trajectory.csv").read_text()
            == (tmp_path / "local" / "trajectory.csv").read_text())


def test_a_realtime_lower_brain_over_tcp_is_driven_one_sleep_at_a_time(halves, tmp_path):
    # the higher brain cannot see the far clock, so it waits for each sleep's OK (a
    # lockstep PMLb would go on and ask mid-sleep, which a realtime lower brain answers)
    endpoint = tcp()
    lower = halves.start("lower", "--listen", endpoint, "--realtime",
                         "--out", str(tmp_path / "lower"), "--json")
    higher = halves.start("run", "avoid", "--connect", endpoint, "--duration", "2",
                          "--out", str(tmp_path / "higher"), "--json")
    status, out, err = ends(higher)
    assert status == 0, err
    assert json.loads(out)["primitive_acts"]["decidedirection"] == 8
    status, out, err = ends(lower)
    assert status == 0, err
    theirs = json.loads(out)
    assert theirs["ended"] == "END" and theirs["clock"] == "realtime"


def test_the_halves_over_a_unix_socket_with_a_key(halves, tmp_path):
    key = tmp_path / "run.key"
    made = snarpy("key", str(key))
    assert made.returncode == 0 and key.stat().st_mode & 0o777 == 0o600, made.stderr
    endpoint = f"ipc://{tmp_path}/run.sock"
    lower = halves.start("lower", "--listen", endpoint, "--key", str(key),
                         "--out", str(tmp_path / "lower"), "--json")
    higher = halves.start("run", "chacha", "--connect", endpoint, "--key", str(key),
                          "--out", str(tmp_path / "higher"), "--json")
    status, out, err = ends(higher)
    assert status == 0, err
    assert json.loads(out)["primitive_acts"] == {"cha1": 5, "cha2": 5}
    status, out, err = ends(lower)
    assert status == 0, err
    assert json.loads(out)["ended"] == "END"
    assert not (tmp_path / "run.sock").exists()  # the listener's socket file went with it


@pytest.mark.parametrize("theirs", ["another", "none"])
def test_keys_that_do_not_match_are_one_line_on_each_side(halves, tmp_path, theirs):
    assert snarpy("key", str(tmp_path / "ours")).returncode == 0
    assert snarpy("key", str(tmp_path / "another")).returncode == 0
    endpoint = tcp()
    lower = halves.start("lower", "--listen", endpoint, "--key", str(tmp_path / "ours"),
                         "--out", str(tmp_path / "lower"))
    key = [] if theirs == "none" else ["--key", str(tmp_path / theirs)]
    higher = halves.start("run", "avoid", "--connect", endpoint, *key,
                          "--out", str(tmp_path / "higher"))
    status, _, err = ends(higher, timeout=60)
    assert status == 2 and "different keys" in error_line(err), err
    status, _, err = ends(lower, timeout=60)
    assert status == 2 and "no higher brain could start" in error_line(err), err
    assert "different keys" in err
    assert not (tmp_path / "lower" / "summary.json").exists()  # no run began


def test_a_lower_brain_that_never_comes_is_one_line(halves, tmp_path):
    started = time.monotonic()
    higher = halves.start("run", "avoid", "--connect", tcp(), "--wait", "2",
                          "--out", str(tmp_path / "higher"))
    status, _, err = ends(higher, timeout=60)
    assert status == 2 and "no lower brain answered at tcp://127.0.0.1:" in error_line(err)
    assert "within 2 s" in err and time.monotonic() - started < 30


def test_a_higher_brain_that_never_comes_is_one_line(halves, tmp_path):
    lower = halves.start("lower", "--listen", tcp(), "--wait", "2",
                         "--out", str(tmp_path / "lower"))
    status, _, err = ends(lower, timeout=60)
    assert status == 2 and "no higher brain came to tcp://127.0.0.1:" in error_line(err), err
    assert "within 2 s (--wait)" in err
    assert not (tmp_path / "lower" / "summary.json").exists()


def start_both(halves: Halves, tmp_path, endpoint: str, netns: tuple[str, str] = (None, None)):
    """An endless run of the avoid agent, once it is going (the lower brain has moved)."""
    lower = halves.start("lower", "--listen", endpoint, "--out", str(tmp_path / "lower"),
                         netns=netns[0])
    higher = halves.start("run", "avoid", "--connect", endpoint, "--duration", "100000",
                          "--out", str(tmp_path / "higher"), netns=netns[1])
    # the lower brain's helper has said hello, and the agent is acting by now
    assert wait_until(lambda: sum(endpoint in cmd and "/bin/mqi " in cmd
                                  for cmd in processes().values()) == 2, timeout=60)
    time.sleep(3.0)
    return lower, higher


def test_the_lower_brain_killed_mid_run_is_one_line_there(halves, tmp_path):
    lower, higher = start_both(halves, tmp_path, tcp())
    lower.kill()
    killed = time.monotonic()
    status, _, err = ends(higher, timeout=30)
    assert status == 2 and "went away mid-run" in error_line(err), err
    assert time.monotonic() - killed < 5
    summary = json.loads((tmp_path / "higher" / "summary.json").read_text())
    assert summary["ended"] == "failed" and summary["acts_performed"] > 0


def test_the_higher_brain_killed_mid_run_leaves_the_lower_brains_outputs(halves, tmp_path):
    lower, higher = start_both(halves, tmp_path, tcp())
    higher.kill()
    killed = time.monotonic()
    status, _, err = ends(lower, timeout=30)
    assert status == 2 and "the higher brain went away mid-run" in error_line(err), err
    assert time.monotonic() - killed < 10  # it writes its outputs first
    summary = json.loads((tmp_path / "lower" / "summary.json").read_text())
    assert summary["ended"] == "peer gone" and summary["directives"]["SLEEP"] > 0
    assert (tmp_path / "lower" / "trajectory.csv").is_file()


def test_ctrl_c_on_the_higher_side_ends_both_halves(halves, tmp_path):
    lower, higher = start_both(halves, tmp_path, tcp())
    higher.send_signal(signal.SIGINT)
    status, _, err = ends(higher, timeout=30)
    assert status == 130, err
    assert json.loads((tmp_path / "higher" / "summary.json").read_text())["ended"] == "interrupted"
    status, _, err = ends(lower, timeout=30)
    assert status == 2 and "went away mid-run" in error_line(err)


@pytest.mark.parametrize("args, said", [
    (["run", "avoid", "--connect", "localhost:5555"], "expected tcp://HOST:PORT or ipc://PATH"),
    (["run", "avoid", "--connect", "tcp://127.0.0.1:9", "--key", "/nonexistent/k"],
     "--key /nonexistent/k: no such file"),
    (["run", "avoid", "--key", "k"], "--key goes with --connect"),
    (["run", "avoid", "--connect", "tcp://127.0.0.1:9", "--world", "boxes"],
     "--world: with --connect the world"),
    (["run", "avoid", "--connect", "tcp://127.0.0.1:9", "--backend", "direct"],
     "--connect needs the mqi back end"),
    (["run", "avoid", "--connect", "tcp://127.0.0.1:9", "--wait", "0"], "--wait must be"),
    (["lower", "--listen", "udp://x"], "--listen 'udp://x': expected tcp://"),
    (["lower", "--wait", "-1"], "--wait must be"),
])
def test_bad_remote_arguments_are_one_line_before_anything_starts(halves, args, said):
    result = snarpy(*args)
    assert result.returncode == 2 and said in error_line(result.stderr), result.stderr


def test_the_halves_in_two_network_namespaces_and_the_link_cut(halves, tmp_path, namespaces):
    lower_ns, higher_ns, lower_link = namespaces
    endpoint = f"tcp://{LOWER_IP}:5555"  # the lower brain's "machine", as the other sees it
    lower = halves.start("lower", "--listen", endpoint, "--out", str(tmp_path / "whole"),
                         netns=lower_ns)
    higher = halves.start("run", "avoid", "--connect", endpoint, "--duration", "30",
                          "--out", str(tmp_path / "whole-higher"), netns=higher_ns)
    assert ends(higher)[0] == 0 and ends(lower)[0] == 0
    summary = json.loads((tmp_path / "whole" / "summary.json").read_text())
    assert summary["ended"] == "END" and summary["collisions"] == 0
    lower, higher = start_both(halves, tmp_path, endpoint, (lower_ns, higher_ns))
    assert ip("-n", lower_ns, "link", "set", lower_link, "down").returncode == 0
    cut = time.monotonic()
    status, _, err = ends(higher, timeout=30)
    assert status == 2 and "peer silent" in error_line(err), err
    status, _, err = ends(lower, timeout=30)
    assert status == 2 and "the higher brain went away mid-run" in error_line(err), err
    assert "peer silent" in err and time.monotonic() - cut < 15
    assert json.loads((tmp_path / "lower" / "summary.json").read_text())["ended"] == "peer gone"


def test_a_lisp_higher_brain_drives_a_listening_lower_brain(halves, tmp_path):
    sbcl = shutil.which("sbcl")
    require(sbcl is not None, "SBCL (Common Lisp)", "apt-get install sbcl")
    endpoint = tcp()
    # a foreign brain knows no run length: the lower brain's --duration ends the run
    lower = halves.start("lower", "--listen", endpoint, "--duration", "20",
                         "--out", str(tmp_path / "lower"), "--json")
    brain = ROOT / "examples" / "avoid-lisp" / "avoid.lisp"
    higher = halves.start("run", "--higher", f"{sbcl} --script {brain}", "--connect",
                          endpoint, "--out", str(tmp_path / "higher"), "--json")
    status, out, err = ends(higher)
    assert status == 0, err
    assert json.loads(out)["higher_exit_status"] == 0
    status, out, err = ends(lower)
    assert status == 0, err
    summary = json.loads(out)
    assert summary["ended"] == "duration" and summary["collisions"] == 0
    assert summary["directives"]["DISTANCEQ"] > 100  # the Lisp brain was deciding


def test_a_key_file_is_never_overwritten(tmp_path):
    key = tmp_path / "run.key"
    key.write_text("mine\n")
    result = snarpy("key", str(key))
    assert result.returncode == 2 and "exists already" in error_line(result.stderr)
    assert key.read_text() == "mine\n"
    not_a_key = snarpy("lower", "--key", str(key), "--wait", "1")
    assert not_a_key.returncode == 2, not_a_key.stderr
    assert f"{key} is not a key file" in error_line(not_a_key.stderr)
