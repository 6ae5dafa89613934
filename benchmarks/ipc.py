"""Round-trip cost of the bridge, against raw C POSIX queues measured in the same run.

    python benchmarks/ipc.py [--json] [--rounds 24000] [--block 2000]

Ping-pongs of a small message between two processes: a C program with nothing between
its two queues (the baseline, built here from raw_pingpong.c), robotipc's ``direct`` back
end on both sides, its ``mqi`` back end on both sides (each side with its own mqI
helper), and mqi over its ZeroMQ transport on loopback TCP (``zmq_tcp``) and on a Unix
socket (``zmq_ipc``), where mqI was built with libzmq; and, as the floor for any Python
back end, ``python_floor``: the same bytes on the same kind of queues, written and read
with posix_ipc and nothing else (the 9-byte header, UTF-8 text; no hello, no check that
the peer lives, no long messages), behind the same two methods. The machine is shared
and noisy, so the methods run in short alternating blocks and each block's p50 is
divided by the raw C p50 of the same cycle; the reported ratio is the median of those. Each side is
pinned to a CPU of its own (``--no-pin`` to leave placement to the scheduler). Targets
(issue 16): mqi p50 <= 3.5x raw C (a helper's round trip needs six process wake-ups where
raw C needs two, so about 3x is this design's floor; issue 2 had asked 2.0x), direct p50
<= 1.3x raw C.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MESSAGE = "move 42 0.5"
# Each side runs on a CPU of its own, its mqI helper beside it, as the raw C pair does:
# the comparison is then one cross-CPU hop each way for all three, and the scheduler's
# habit of sometimes putting both raw C processes on one CPU (2 us instead of 50 us a
# round trip here) no longer decides the ratio.
CPUS: tuple[int, int] | None = None


def build_raw(workdir: Path) -> Path:
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        sys.exit("benchmarks/ipc.py needs a C compiler for the raw C baseline")
    exe = workdir / "raw_pingpong"
    subprocess.run([compiler, "-O2", "-o", str(exe), str(HERE / "raw_pingpong.c"), "-lrt"],
                   check=True)
    return exe


def raw_block(exe: Path, rounds: int) -> list[float]:
    tag = f"snarpybench{os.getpid()}"
    cpus = [str(c) for c in CPUS] if CPUS else []
    out = subprocess.run([str(exe), f"/{tag}.1", f"/{tag}.2", str(rounds), *cpus], check=True,
                         capture_output=True, text=True).stdout
    return [int(line) / 1000 for line in out.split()]


def pin(cpu: int | None) -> None:
    """Keep this process (and the helper it starts) on one CPU."""
    if cpu is not None:
        os.sched_setaffinity(0, {cpu})


class Floor:
    """``python_floor``: a send and a receive that put robotipc's bytes on the queue and take
    them off, with posix_ipc and nothing more: what any Python back end must pay."""

    HEADER = b"D" + b"\0" * 8  # a last (here: only) chunk, and a nonce

    def __init__(self, agent: int, prefix: str) -> None:
        import posix_ipc

        self._ipc = posix_ipc
        names = [f"/{prefix}.1", f"/{prefix}.2"]
        self.names = names if agent == 0 else names[::-1]  # (send, receive)
        self._tx, self._rx = (posix_ipc.MessageQueue(name, posix_ipc.O_CREAT, mode=0o600,
                                                     max_messages=10, max_message_size=256)
                              for name in self.names)

    def send(self, message: str) -> None:
        self._tx.send(self.HEADER + message.encode("utf-8", "surrogatepass"), 0.2)

    def receive(self) -> str:
        while True:  # a tick at a time, as the back ends wait
            try:
                return self._rx.receive(0.2)[0][9:].decode("utf-8", "surrogatepass")
            except self._ipc.BusyError:
                pass

    def shutdown(self) -> None:
        for queue, name in ((self._tx, self.names[0]), (self._rx, self.names[1])):
            queue.close()
            try:
                self._ipc.unlink_message_queue(name)
            except self._ipc.ExistentialError:
                pass  # the other side's shutdown came first


# How each Python method is carried: (back end, transport).
METHODS = {"python_floor": ("floor", "queue"), "direct": ("direct", "queue"),
           "mqi": ("mqi", "queue"), "zmq_tcp": ("mqi", "zmq"), "zmq_ipc": ("mqi", "zmq")}


def endpoint_for(method: str, workdir: Path) -> str | None:
    if method == "zmq_tcp":
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            return f"tcp://127.0.0.1:{s.getsockname()[1]}"
    return f"ipc://{workdir}/bench.sock" if method == "zmq_ipc" else None


def link(endpoint: str) -> dict:
    return {"transport": "zmq", "endpoint": endpoint} if endpoint != "-" else {}


def echo(backend: str, prefix: str, cpu: str, endpoint: str) -> None:
    """The far side of a Python ping-pong: echo until END."""
    pin(None if cpu == "-" else int(cpu))
    from snarpy import robotipc

    if backend == "floor":
        bridge = Floor(1, prefix)
        while (message := bridge.receive()) != "END":
            bridge.send(message)
        bridge.shutdown()
        return
    with robotipc.initialize(1, 1, 2, backend=backend, prefix=prefix,
                             **link(endpoint)) as bridge:
        while (message := bridge.receive()) != "END":
            bridge.send(message)


class PythonPingPong:
    def __init__(self, method: str, workdir: Path) -> None:
        from snarpy import robotipc

        backend = METHODS[method][0]
        self.prefix = f"snarpybench{os.getpid()}{method.replace('_', '')}"
        far = str(CPUS[1]) if CPUS else "-"
        endpoint = endpoint_for(method, workdir) or "-"
        self.child = subprocess.Popen([sys.executable, __file__, "--echo", backend, self.prefix,
                                       far, endpoint])
        self.bridge = (Floor(0, self.prefix) if backend == "floor" else
                       robotipc.open_bridge(0, 1, 2, backend=backend, prefix=self.prefix,
                                            **link(endpoint)))
        self.block(200)  # warm up: both sides running and introduced

    def block(self, rounds: int) -> list[float]:
        send, receive, clock = self.bridge.send, self.bridge.receive, time.perf_counter
        times = []
        for _ in range(rounds):
            start = clock()
            send(MESSAGE)
            receive()
            times.append((clock() - start) * 1e6)
        return times

    def close(self) -> None:
        try:
            self.bridge.send("END")
            self.child.wait(timeout=10)
        finally:
            self.bridge.shutdown()
            if self.child.poll() is None:
                self.child.kill()
                self.child.wait()


def methods() -> list[str]:
    """The Python methods this install can run: the zmq ones need mqI built with libzmq."""
    from snarpy import robotipc

    zmq = robotipc.zmq_available()
    if not zmq:
        print("benchmarks/ipc.py: mqI has no ZeroMQ (apt-get install libzmq3-dev, reinstall): "
              "no zmq rows", file=sys.stderr)
    return [m for m in METHODS if zmq or METHODS[m][1] == "queue"]


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print only the JSON figures")
    parser.add_argument("--rounds", type=int, default=24000, help="round trips per method")
    parser.add_argument("--block", type=int, default=2000, help="round trips per block")
    parser.add_argument("--no-pin", action="store_true",
                        help="let the scheduler place the processes (noisier)")
    parser.add_argument("--echo", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.echo:
        echo(*args.echo)
        return
    global CPUS
    available = sorted(os.sched_getaffinity(0))
    CPUS = None if args.no_pin or len(available) < 2 else (available[0], available[1])
    pin(CPUS[0] if CPUS else None)

    with tempfile.TemporaryDirectory() as tmp:
        exe = build_raw(Path(tmp))
        sides = {}
        try:
            for name in methods():
                sides[name] = PythonPingPong(name, Path(tmp))
        except BaseException:
            for side in sides.values():
                side.close()
            raise
        samples: dict[str, list[float]] = {"raw_c": [], **{name: [] for name in sides}}
        ratios: dict[str, list[float]] = {name: [] for name in sides}
        try:
            for _ in range(max(1, args.rounds // args.block)):
                raw = raw_block(exe, args.block)
                samples["raw_c"] += raw
                raw_p50 = statistics.median(raw)
                for name, side in sides.items():
                    times = side.block(args.block)
                    samples[name] += times
                    ratios[name].append(statistics.median(times) / raw_p50)
        finally:
            for side in sides.values():
                side.close()

    result: dict = {}
    for name, times in samples.items():
        result[name] = {"p50_us": round(statistics.median(times), 2),
                        "p99_us": round(percentile(times, 0.99), 2)}
        if name in ratios:
            result[name]["ratio_p50"] = round(statistics.median(ratios[name]), 2)
    result["round_trips_each"] = len(samples["raw_c"])
    result["blocks"] = len(ratios["mqi"])
    result["pinned_cpus"] = list(CPUS) if CPUS else None
    result["targets"] = {"mqi_ratio_p50": 3.5, "direct_ratio_p50": 1.3}
    if args.json:
        print(json.dumps(result))
    else:
        print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
