"""Whose queues: another user on the machine cannot make a run's queues first and listen
in or drive the robot; one process never opens two bridges on the same queues; a limit
that is hit is named; `snarpy clean` on someone else's queues is one line.
"""

from __future__ import annotations

import os
import pwd
import resource
import secrets
import subprocess
import sys

import posix_ipc
import pytest
from support import queue_exists

from snarpy import robotipc
from snarpy.errors import SnarpyError

BACKENDS = ["mqi", "direct"]
needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="dropping to another user needs root")


def nobody() -> pwd.struct_passwd:
    return pwd.getpwnam("nobody")


def drop_to_nobody() -> None:
    """In a child: become the unprivileged user nobody (its group too)."""
    user = nobody()
    os.setgid(user.pw_gid)
    os.setuid(user.pw_uid)


def make_as_nobody(*names: str, mode: int = 0o666) -> None:
    """Create queues as another user, in a forked child that has dropped privileges."""
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        status = 1
        try:
            drop_to_nobody()
            os.umask(0)
            for name in names:
                posix_ipc.MessageQueue(name, posix_ipc.O_CREX, mode=mode, max_messages=10,
                                       max_message_size=256).close()
            status = 0
        finally:
            os._exit(status)
    assert os.waitpid(pid, 0)[1] == 0, "the child could not make the queues as nobody"


def untouched(name: str) -> bool:
    """The queue is still there, still nobody's, and nothing was put on it."""
    queue = posix_ipc.MessageQueue(name, 0, read=True, write=False)
    try:
        return os.fstat(queue.mqd).st_uid == nobody().pw_uid and queue.current_messages == 0
    finally:
        queue.close()


@pytest.fixture
def planted(prefix):
    """Names another user made first; removed at the end (as root) for the leak check."""
    names: list[str] = []
    yield names
    for name in names:
        try:
            posix_ipc.unlink_message_queue(name)
        except posix_ipc.ExistentialError:
            pass


@needs_root
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("agent", [0, 1])
def test_queues_another_user_made_first_are_refused_untouched(prefix, planted, backend, agent):
    planted += [f"/{prefix}.1", f"/{prefix}.2"]
    make_as_nobody(*planted)
    with pytest.raises(robotipc.RobotIPCError, match=r"not this run's: it belongs to uid 65534"):
        robotipc.open_bridge(agent, 1, 2, backend, prefix)
    assert all(untouched(name) for name in planted)


@needs_root
@pytest.mark.parametrize("backend", BACKENDS)
def test_one_planted_queue_is_enough_to_refuse_and_ours_goes(prefix, planted, backend):
    planted.append(f"/{prefix}.1")  # agent 0's sending queue; it makes its receiving one first
    make_as_nobody(*planted)
    with pytest.raises(robotipc.RobotIPCError, match="not this run's"):
        robotipc.open_bridge(0, 1, 2, backend, prefix)
    assert untouched(planted[0])
    assert not queue_exists(f"/{prefix}.2")  # the one it made is gone again


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_queue_of_ours_that_others_may_open_is_refused_too(prefix, backend):
    old = os.umask(0)
    try:
        posix_ipc.MessageQueue(f"/{prefix}.1", posix_ipc.O_CREX, mode=0o666).close()
    finally:
        os.umask(old)
    with pytest.raises(robotipc.RobotIPCError, match="its mode is 0666, not 0600"):
        robotipc.open_bridge(0, 1, 2, backend, prefix)
    assert queue_exists(f"/{prefix}.1")
    posix_ipc.unlink_message_queue(f"/{prefix}.1")


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_leftover_queue_of_our_own_is_taken_over(prefix, backend):
    posix_ipc.MessageQueue(f"/{prefix}.2", posix_ipc.O_CREX, mode=0o600).close()
    with robotipc.open_bridge(0, 1, 2, backend, prefix) as bridge:
        assert bridge.query() is False


@needs_root
def test_fresh_queue_ids_move_away_from_queues_someone_made(prefix, planted, monkeypatch):
    planted.append(f"/{prefix}.{1000 + 2 * 7 + 1}")
    make_as_nobody(*planted)
    draws = iter([7, 9])
    monkeypatch.setattr(secrets, "randbelow", lambda n: next(draws))  # what queues draws with
    assert robotipc.fresh_queue_ids(prefix) == (1018, 1019)
    assert untouched(planted[0])


def test_fresh_queue_ids_are_drawn_at_random(prefix):
    drawn = {robotipc.fresh_queue_ids(prefix) for _ in range(20)}
    assert len(drawn) == 20
    assert all(q2 == q1 + 1 and q1 >= 1000 for q1, q2 in drawn)


@needs_root
def test_a_run_whose_queues_someone_else_made_refuses_and_leaves_them(prefix, planted, tmp_path):
    from snarpy import launcher

    planted += [f"/{prefix}.1", f"/{prefix}.2"]
    make_as_nobody(*planted)
    with pytest.raises(SnarpyError, match="not this run's"):
        launcher.run_agent("avoid", duration=1, queues=(1, 2), prefix=prefix,
                           out_dir=tmp_path / "out")
    assert all(untouched(name) for name in planted)


@pytest.mark.parametrize(("first", "second"), [(a, b) for a in BACKENDS for b in BACKENDS])
def test_a_second_bridge_on_the_same_queues_in_one_process_is_refused(prefix, first, second):
    with robotipc.open_bridge(0, 1, 2, first, prefix):
        with pytest.raises(robotipc.RobotIPCError,
                           match=f"already has a bridge sending on /{prefix}.1"):
            robotipc.open_bridge(0, 1, 2, second, prefix)
        assert queue_exists(f"/{prefix}.1")  # the refusal removed nothing of the first's
    with robotipc.open_bridge(0, 1, 2, second, prefix):  # once it is shut down, fine
        pass


def test_both_ends_of_one_bridge_may_live_in_one_process(prefix):
    with robotipc.open_bridge(1, 1, 2, "direct", prefix) as lower:
        with robotipc.open_bridge(0, 1, 2, "mqi", prefix) as higher:
            higher.send("DISTANCEQ")
            assert lower.receive(timeout=10) == "DISTANCEQ"


def limited(code: str) -> subprocess.CompletedProcess:
    """Run Python code in a child whose RLIMIT_MSGQUEUE allows no queue at all."""
    def lower() -> None:
        resource.setrlimit(resource.RLIMIT_MSGQUEUE,
                           (1, resource.getrlimit(resource.RLIMIT_MSGQUEUE)[1]))

    return subprocess.run([sys.executable, "-c", code], preexec_fn=lower, capture_output=True,
                          text=True, timeout=60)


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_queue_memory_limit_is_named_with_what_to_do(prefix, backend):
    result = limited(
        "from snarpy import robotipc\n"
        "try:\n"
        f"    robotipc.open_bridge(0, 1, 2, {backend!r}, {prefix!r})\n"
        "except robotipc.RobotIPCError as error:\n"
        "    print(error)\n"
    )
    out = result.stdout.strip()
    assert result.returncode == 0 and "\n" not in out, result.stderr
    assert f"cannot create queue /{prefix}.2: the per-user limit on queue memory " \
           "RLIMIT_MSGQUEUE (1 bytes) is used up: this user holds " in out
    assert "`ulimit -q BYTES` raises the limit" in out and "`snarpy clean`" in out


def cli_as_nobody(*args: str) -> tuple[int, str]:
    """Run the snarpy command line as nobody in a forked child: (status, stderr).

    A fork, not a new interpreter: nobody may not reach this venv's Python under /root.
    """
    from snarpy import cli

    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        status = 1
        try:
            sys.stderr = open(write, "w")  # noqa: SIM115 - the child's own, flushed below
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115
            drop_to_nobody()
            status = cli.main(list(args))
        finally:
            sys.stderr.flush()
            os._exit(status)
    os.close(write)
    with os.fdopen(read) as err:
        text = err.read()
    return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]), text


@needs_root
def test_clean_of_another_users_queues_is_one_line_and_leaves_them(prefix):
    posix_ipc.MessageQueue(f"/{prefix}.3", posix_ipc.O_CREX, mode=0o600).close()
    try:
        status, err = cli_as_nobody("clean", "--prefix", prefix)
        assert status == 2
        assert err.splitlines() == [
            f"snarpy: error: cannot remove /{prefix}.3: it belongs to uid 0, not to you "
            "(uid 65534); only its owner or root can remove it"
        ]
        assert queue_exists(f"/{prefix}.3")
    finally:
        posix_ipc.unlink_message_queue(f"/{prefix}.3")
