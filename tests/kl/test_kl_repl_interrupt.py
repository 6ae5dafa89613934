"""At `snarpy kl`'s prompt on a terminal, Ctrl-C stops an endless perform and the session
goes on, as in Python's own REPL."""

import os
import pty
import select
import signal
import sys
import time


def read_until(fd: int, marker: bytes, timeout: float = 30) -> bytes:
    seen = b""
    deadline = time.monotonic() + timeout
    while marker not in seen:
        left = deadline - time.monotonic()
        assert left > 0, f"never saw {marker!r}; saw {seen[-300:]!r}"
        if select.select([fd], [], [], left)[0]:
            try:
                seen += os.read(fd, 4096)
            except OSError:
                break
    return seen


def test_ctrl_c_stops_an_endless_perform_and_the_prompt_comes_back(tmp_path):
    agent = tmp_path / "loop.snepslog"
    agent.write_text("ActPlan(spin, snsequence(believe(turned(yes)), snsequence(started, "
                     "spin))).\n")
    # its PMLa (loaded beside it) says once that the endless act is going, having believed
    (tmp_path / "loop.py").write_text(
        "from snarpy.pml import primaction\n\n\n@primaction\ndef started(kl):\n"
        "    if not hasattr(started, 'said'):\n        started.said = True\n"
        "        print('spinning', flush=True)\n")
    pid, fd = pty.fork()
    if pid == 0:  # the child: snarpy kl on this terminal, as a person starts it
        signal.signal(signal.SIGINT, signal.SIG_DFL)  # even if this suite runs in background
        os.execv(sys.executable, [sys.executable, "-m", "snarpy", "kl", str(agent)])
    try:
        read_until(fd, b": ")
        os.write(fd, b"perform spin\n")
        read_until(fd, b"spinning")  # well into the endless act
        os.write(fd, b"\x03")  # Ctrl-C
        read_until(fd, b"interrupted\r\n: ")  # and the prompt is back
        os.write(fd, b"turned(?w)?\n")
        read_until(fd, b"turned(yes)")  # the session answers (the echo says "?w")
        os.write(fd, b"exit\n")
        _, status = os.waitpid(pid, 0)
        assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0
    finally:
        try:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        except (ProcessLookupError, ChildProcessError):
            pass
        os.close(fd)
