"""POSIX message queues as robotipc uses them: created exclusively, checked, removed.

The security model: a bridge's queues belong to the user running it and to nobody
else. Each side creates its two queues exclusively (``O_EXCL``), mode 0600. Whichever
side comes second finds them there and opens them only after checking, with ``fstat`` on
the open descriptor, that they are this user's and that no one else may open them; a
queue made by anyone else is refused, unread, unwritten and left where it is, and so is
removing one: robotipc only ever unlinks queues of its own user (``unlink_queues``).
Queue numbers for a run come from ``fresh_queue_ids``: random, so no one can make the
queues before the run does, and checked to be unused.
"""

from __future__ import annotations

import os
import resource
import weakref
from pathlib import Path

from snarpy.robotipc.bridge import (
    DEFAULT_PREFIX,
    MAX_MESSAGES,
    MESSAGE_SIZE,
    RobotIPCError,
    queue_name,
)

MQUEUE_FS = Path("/dev/mqueue")
_LOWEST_ID = 1000  # queue numbers below this are the paper's and tests' fixed ones
_ID_PAIRS = 500_000_000  # fresh ids are drawn from 1000 .. 1,000,001,000

# The bridges of this process, by (queue name, "sending"/"receiving"): two bridges on the
# same queues in one process would steal each other's messages and unlink each other's names.
_claims: weakref.WeakValueDictionary[tuple[str, str], object] = weakref.WeakValueDictionary()


def claim(bridge: object, send_name: str, receive_name: str) -> None:
    """Record that ``bridge`` uses these queues; refuse if another live bridge here does."""
    keys = ((send_name, "sending"), (receive_name, "receiving"))
    for key in keys:
        other = _claims.get(key)
        if other is not None and other is not bridge:
            raise RobotIPCError(
                f"robotipc: this process already has a bridge {key[1]} on {key[0]}; shut it "
                "down before opening another on the same queues"
            )
    for key in keys:
        _claims[key] = bridge


def release(bridge: object) -> None:
    """Forget the queues ``bridge`` claimed."""
    for key, other in list(_claims.items()):
        if other is bridge:
            del _claims[key]


def _not_ours(st: os.stat_result) -> str | None:
    """Why a queue with this status is not this user's private queue, or None if it is."""
    if st.st_uid != os.geteuid():
        return f"it belongs to uid {st.st_uid}, not to this user (uid {os.geteuid()})"
    if st.st_mode & 0o077:
        return f"its mode is {st.st_mode & 0o777:04o}, not 0600"
    return None


def _refuse(name: str, why: str) -> RobotIPCError:
    return RobotIPCError(
        f"robotipc: queue {name} already exists and is not this run's: {why}; refused "
        "without reading, writing or removing it (someone may be trying to listen in or "
        "to drive the robot): use other queue numbers"
    )


def user_queue_count() -> int | None:
    """How many queues in /dev/mqueue this user owns; None where it is not mounted."""
    if not os.path.ismount(MQUEUE_FS):
        return None
    uid = os.geteuid()
    count = 0
    for entry in MQUEUE_FS.iterdir():
        try:
            count += entry.stat().st_uid == uid
        except OSError:
            pass
    return count


def limit_hint() -> str:
    """What to tell a user whose queue could not be made for the per-user memory limit."""
    soft = resource.getrlimit(resource.RLIMIT_MSGQUEUE)[0]
    held = user_queue_count()
    holds = (f"this user holds {held} queues in /dev/mqueue" if held is not None
             else "mount /dev/mqueue to count this user's queues")
    return (f"the per-user limit on queue memory RLIMIT_MSGQUEUE ({soft} bytes) is used up: "
            f"{holds}; `snarpy clean` removes those crashed runs left, and `ulimit -q BYTES` "
            "raises the limit (up to its hard limit)")


def _cannot_open(name: str, error: BaseException) -> RobotIPCError:
    text = str(error)
    if getattr(error, "errno", None) == 24 or "maximum number of files" in text:  # EMFILE
        # posix_ipc reports EMFILE without its errno; an mq_open EMFILE is the queue
        # memory limit unless this process has used up its file descriptors.
        nofile = resource.getrlimit(resource.RLIMIT_NOFILE)[0]
        if len(os.listdir("/proc/self/fd")) < nofile - 1:
            text = limit_hint()
    elif getattr(error, "errno", None) == 28 or "No space" in text:  # ENOSPC
        text += " (the system-wide queue count fs.mqueue.queues_max is reached)"
    return RobotIPCError(f"robotipc: cannot create queue {name}: {text}")


def open_queue(name: str, read: bool, write: bool):
    """Create the queue ``name`` exclusively, or open it if it exists and is ours.

    Returns a ``posix_ipc.MessageQueue``; a clear ``RobotIPCError`` otherwise.
    """
    import posix_ipc as ipc

    for _ in range(5):  # the peer may remove a queue between our two attempts
        try:
            return ipc.MessageQueue(name, ipc.O_CREX, mode=0o600, max_messages=MAX_MESSAGES,
                                    max_message_size=MESSAGE_SIZE, read=read, write=write)
        except ipc.ExistentialError:
            pass  # there already: our peer's, a crashed run's, or someone else's
        except (ipc.Error, OSError, ValueError) as error:
            raise _cannot_open(name, error) from error
        try:
            queue = ipc.MessageQueue(name, 0, read=read, write=write)
        except ipc.ExistentialError:
            continue
        except ipc.PermissionsError:
            raise _refuse(name, "this user may not even open it") from None
        why = _not_ours(os.fstat(queue.mqd))
        if why is None:
            return queue
        queue.close()
        raise _refuse(name, why)
    raise RobotIPCError(f"robotipc: cannot open queue {name}: it keeps appearing and vanishing")


def _is_ours(name: str) -> bool | None:
    """Whether queue ``name`` is this user's private queue; None if there is none.

    Opening it (read-only, without taking anything) is the only way to reach its
    descriptor where /dev/mqueue is not mounted.
    """
    import posix_ipc as ipc

    try:
        queue = ipc.MessageQueue(name, 0, read=True, write=False)
    except ipc.ExistentialError:
        return None
    except ipc.PermissionsError:
        return False
    try:
        return _not_ours(os.fstat(queue.mqd)) is None
    finally:
        queue.close()


def unlink_queues(*names: str) -> None:
    """Remove the named queues that are this user's own; others' and missing ones stay."""
    import posix_ipc

    for name in names:
        if _is_ours(name):
            try:
                posix_ipc.unlink_message_queue(name)
            except posix_ipc.ExistentialError:
                pass


def fresh_queue_ids(prefix: str = DEFAULT_PREFIX) -> tuple[int, int]:
    """Two queue identifiers (q, q + 1) for a new run: random, so nobody can guess them
    and make the queues first, and unused now (drawn again on a clash)."""
    import secrets  # here: its hmac loads OpenSSL, 10 ms of a lower brain's start otherwise

    for _ in range(100):
        q1 = _LOWEST_ID + 2 * secrets.randbelow(_ID_PAIRS)
        if all(_is_ours(queue_name(q, prefix)) is None for q in (q1, q1 + 1)):
            return q1, q1 + 1
    raise RobotIPCError(f"robotipc: no free pair of /{prefix}.N queue numbers found")
