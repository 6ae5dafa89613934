"""The lower brain on "another machine": two network namespaces joined by a veth pair,
made by the test, with the lower brain's side listening in one and the higher brain's
connecting from the other over ZeroMQ; then the link is cut mid-run.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from support import LOWER_IP, ip, require

from snarpy import robotipc

PEER = Path(__file__).resolve().parent / "peer.py"
DRIVER = """
import sys, time
from snarpy import robotipc
bridge = robotipc.initialize(0, transport="zmq", endpoint=sys.argv[1])
for i in range(200):
    bridge.send(f"MOVE {i}")
    assert bridge.receive(timeout=10) == f"MOVE {i}"
print("ready", flush=True)
start = time.monotonic()
try:
    bridge.receive(timeout=30)
    print("no error")
except robotipc.PeerGone as error:
    print(f"gone after {time.monotonic() - start:.1f} s: {error}")
bridge.shutdown()
"""


def helpers_on(endpoint: str) -> list[int]:
    """The mqI helpers still serving ``endpoint``."""
    found = []
    for entry in os.listdir("/proc"):
        try:
            cmd = Path(f"/proc/{entry}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if endpoint.encode() in cmd and any(part.endswith(b"/mqi") for part in cmd):
            found.append(int(entry))
    return found


def in_netns(name: str, *command: str, **popen) -> subprocess.Popen:
    return subprocess.Popen(["ip", "netns", "exec", name, *command], text=True, **popen)


def test_a_run_across_two_namespaces_and_a_cut_link(namespaces):
    require(robotipc.zmq_available(), "mqI built with ZeroMQ",
            "apt-get install libzmq3-dev, then reinstall snarpy")
    lower_ns, higher_ns, lower_link = namespaces
    endpoint = f"tcp://{LOWER_IP}:5555"
    lower = in_netns(lower_ns, sys.executable, str(PEER), "echo", "1", "1", "2", "unused",
                     f"mqi@tcp://{LOWER_IP}:5555", stdin=subprocess.PIPE)
    higher = in_netns(higher_ns, sys.executable, "-c", DRIVER, endpoint,
                      stdout=subprocess.PIPE)
    try:
        assert higher.stdout.readline().strip() == "ready"  # 200 round trips went across
        assert ip("-n", lower_ns, "link", "set", lower_link, "down").returncode == 0
        cut = time.monotonic()
        report = higher.stdout.readline().strip()
        assert report.startswith("gone after") and "peer silent" in report, report
        assert higher.wait(timeout=10) == 0
        assert lower.wait(timeout=10) == 0  # the lower brain saw the higher one fall silent
        assert time.monotonic() - cut < 10
        assert not helpers_on(endpoint), "a helper outlived its brain"
    finally:
        for proc in (lower, higher):
            if proc.poll() is None:
                proc.kill()
                proc.wait()
