"""What watching a run costs it: the replay recorder and the live view (--view).

usage: python benchmarks/view.py [--json] [--seconds S] [--repeats N]

Each variant is a real command, lockstep, seed 0, the Pioneer in `walls`, the variants
taken in turn so that load from elsewhere on the machine hits them alike; each figure is
the median of N repeats. CPU seconds (of the command and its children: both brains, both
helpers; not the browser) are what a busy machine disturbs least. Variants:
  brain_*   `snarpy brain Avoid`: --no-replay (bare), the default (replay), --view with
            no page open (view), --view with a headless Chromium showing it (page)
  run_*     `snarpy run avoid` (two processes): the same four
Figures, for each:
  *_cpu_s        CPU seconds of a run of S robot seconds, start-up included
  *_pct          how much the run slows: the extra CPU per robot second over bare, in
                 per cent, from runs of S and of S/4 (cpu(S) - cpu(S/4) over 3S/4), so
                 a fixed start-up cost (importing aiohttp) does not count
  *_start_s      that fixed extra: cpu(S) less S times the per-second cost, over bare's
The page variants are null without chromium, chromedriver and selenium.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

from snarpy.view import browser

VARIANTS = {"bare": ["--no-replay"], "replay": [], "view": ["--view"], "page": ["--view"]}


@contextlib.contextmanager
def chromium():
    """A headless Chromium (Selenium), or None where one is missing."""
    if browser.missing() is not None:
        yield None
        return
    with browser.chromium() as driver:
        yield driver


def once(command: list[str], seconds: float, variant: str, driver) -> tuple[float, float]:
    """One run's CPU and wall seconds; with ``driver`` the page is opened once it exists."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as out:
        proc = subprocess.Popen(
            [sys.executable, "-m", "snarpy", *command, "--duration", str(seconds),
             "--seed", "0", "--out", out, *VARIANTS[variant]],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        opener = None
        for line in proc.stderr:
            if line.startswith("live view: ") and variant == "page":
                opener = threading.Thread(target=driver.get, args=(line.split()[2],))
                opener.start()
        if proc.wait() != 0:
            raise SystemExit(f"{' '.join(command)} {variant} failed")
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if opener is not None:
            opener.join()
            driver.get("about:blank")
        cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
        return cpu, json.loads((Path(out) / "summary.json").read_text())["wall_seconds"]


def measure(seconds: float, repeats: int) -> dict:
    results: dict = {}
    lengths = (seconds, seconds / 4)
    with chromium() as driver:
        for name, command in (("brain", ["brain", "Avoid"]), ("run", ["run", "avoid"])):
            cpu: dict[tuple[str, float], list[float]] = {}
            for _ in range(repeats):
                for variant in VARIANTS:
                    if variant == "page" and driver is None:
                        continue
                    for length in lengths:
                        used, _ = once(command, length, variant, driver)
                        cpu.setdefault((variant, length), []).append(used)
            results.update(_figures(name, cpu, lengths))
    return results


def _figures(name: str, cpu: dict, lengths: tuple[float, float]) -> dict:
    long, short = lengths
    median = {key: statistics.median(values) for key, values in cpu.items()}

    def per_second(variant: str) -> float:
        return (median[variant, long] - median[variant, short]) / (long - short)

    def fixed(variant: str) -> float:
        return median[variant, long] - long * per_second(variant)

    out = {}
    for variant in VARIANTS:
        if (variant, long) not in median:
            out.update({f"{name}_{variant}_{k}": None for k in ("cpu_s", "pct", "start_s")})
            continue
        out[f"{name}_{variant}_cpu_s"] = round(median[variant, long], 3)
        out[f"{name}_{variant}_pct"] = round(
            100 * (per_second(variant) / per_second("bare") - 1), 1)
        out[f"{name}_{variant}_start_s"] = round(fixed(variant) - fixed("bare"), 3)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON only")
    parser.add_argument("--seconds", type=float, default=300.0, help="robot seconds a run")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each variant")
    args = parser.parse_args()
    results = {"robot_seconds": args.seconds, "repeats": args.repeats,
               **measure(args.seconds, args.repeats)}
    if args.json:
        print(json.dumps(results))
    else:
        for key, value in results.items():
            print(f"{key:18} {value}")


if __name__ == "__main__":
    main()
