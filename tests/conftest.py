"""Shared fixtures: unique queue prefixes, real peer processes, and a leak check."""

from __future__ import annotations

import itertools
import os
import shutil

import posix_ipc
import pytest
from support import HIGHER_IP, LOWER_IP, Peer, ip, require

from snarpy import robotipc

_counter = itertools.count(1)


@pytest.fixture
def prefix() -> str:
    """A queue-name prefix no other test (or run) uses; queues left under it fail the test."""
    p = f"snarpytest{os.getpid()}x{next(_counter)}"
    yield p
    leftovers = []
    for ident in range(1, 1000):
        name = f"/{p}.{ident}"
        try:
            posix_ipc.unlink_message_queue(name)
            leftovers.append(name)
        except posix_ipc.ExistentialError:
            pass
    assert not leftovers, f"queues left behind: {leftovers}"


@pytest.fixture
def peers():
    """Start peer processes; every one is stopped when the test ends, pass or fail."""
    started: list[Peer] = []

    def start(*args, **kwargs) -> Peer:
        peer = Peer(*args, **kwargs)
        started.append(peer)
        return peer

    yield start
    for peer in started:
        if peer.proc.poll() is None:
            peer.proc.kill()
        peer.proc.wait()


@pytest.fixture(autouse=True)
def _no_default_bridge():
    yield
    robotipc.shutdown()


@pytest.fixture
def namespaces():
    """Two namespaces (the lower brain's, the higher brain's) and a veth pair between."""
    require(shutil.which("ip") is not None, "the ip command", "apt-get install iproute2")
    tag = f"sn{os.getpid() % 100000}"
    lower, higher = f"{tag}lo", f"{tag}hi"
    made = ip("netns", "add", lower).returncode == 0
    made = made and ip("netns", "add", higher).returncode == 0
    if not made:
        ip("netns", "del", lower)
        pytest.skip("cannot make network namespaces here (needs root or CAP_SYS_ADMIN)")
    try:
        steps = [
            ("link", "add", f"{tag}a", "type", "veth", "peer", "name", f"{tag}b"),
            ("link", "set", f"{tag}a", "netns", lower),
            ("link", "set", f"{tag}b", "netns", higher),
            ("-n", lower, "addr", "add", f"{LOWER_IP}/24", "dev", f"{tag}a"),
            ("-n", higher, "addr", "add", f"{HIGHER_IP}/24", "dev", f"{tag}b"),
            ("-n", lower, "link", "set", f"{tag}a", "up"),
            ("-n", higher, "link", "set", f"{tag}b", "up"),
        ]
        for step in steps:
            done = ip(*step)
            assert done.returncode == 0, f"ip {' '.join(step)}: {done.stderr}"
        yield lower, higher, f"{tag}a"
    finally:
        ip("netns", "del", lower)
        ip("netns", "del", higher)
