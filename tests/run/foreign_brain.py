"""A higher brain that is not snarpy: it speaks mqI itself, finding its side of the bridge
only in its environment (SNARPY_MQI, SNARPY_AGENT, SNARPY_Q1, SNARPY_Q2, SNARPY_PREFIX),
and the directive protocol as snarpy/pml/directives.py writes it down.

    foreign_brain.py STEPS   STEPS rounds of DISTANCEQ front / MOVE / SLEEP 0.25, then exit 0
    foreign_brain.py ever [MARK]   the same until the lower brain ends the run (GONE), then
                             exit 0; given MARK, it creates that file after its first round
                             (the evidence a test waits for that both brains are driving)
    foreign_brain.py fail    one round, then a complaint on stderr and exit 3
"""

import os
import subprocess
import sys


class Helper:
    def __init__(self) -> None:
        env = os.environ
        self.proc = subprocess.Popen(
            [env["SNARPY_MQI"], "-p", env["SNARPY_PREFIX"], env["SNARPY_AGENT"],
             env["SNARPY_Q1"], env["SNARPY_Q2"]],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        assert self.line().startswith("READY ")

    def line(self) -> str:
        return self.proc.stdout.readline().decode().rstrip("\n")

    def send(self, text: str) -> None:
        data = text.encode()
        self.proc.stdin.write(b"SEND %d\n" % len(data) + data)
        self.proc.stdin.flush()
        self.expect("OK")

    def receive(self) -> str:
        self.proc.stdin.write(b"RECEIVE\n")
        self.proc.stdin.flush()
        reply = self.line()
        if reply.startswith("GONE"):
            raise EOFError(reply)
        assert reply.startswith("MSG "), reply
        return self.proc.stdout.read(int(reply[4:])).decode()

    def expect(self, word: str) -> None:
        reply = self.line()
        if reply.startswith("GONE"):
            raise EOFError(reply)
        assert reply == word, reply


def main(mode: str, mark: str | None = None) -> int:
    helper = Helper()
    rounds = 0
    try:
        while mode == "ever" or rounds < (1 if mode == "fail" else int(mode)):
            helper.send("DISTANCEQ")
            helper.send("front")
            front = float(helper.receive())
            for message in ("MOVE", "0.4" if front > 1.0 else "0.0", "0.0" if front > 1.0
                            else "0.5", "SLEEP", "0.25"):
                helper.send(message)
            if helper.receive() != "OK":
                return 4
            rounds += 1
            if mark is not None and rounds == 1:
                open(mark, "x").close()
    except EOFError:  # the lower brain ended the run: our peer is gone
        return 0
    if mode == "fail":
        print(f"foreign brain: giving up after {rounds} round", file=sys.stderr)
        return 3
    helper.proc.stdin.write(b"SHUTDOWN\n")
    helper.proc.stdin.flush()
    helper.expect("BYE")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
