"""The README's pictures of a run's pages, taken with a headless Chromium (not drawn).

usage: python docs/screenshots.py [--out DIR]

- ``replay-avoid.png``: the replay.html of ``snarpy run avoid --seed 1 --duration 120``,
  scrubbed to 70 robot seconds;
- ``live-avoid.png``: the live page of ``snarpy run avoid --seed 1 --view --realtime
  --duration 60``, 40 robot seconds in.

It needs what the browser tests need: ``apt-get install chromium chromium-driver`` and
Selenium (``pip install 'snarpy[test]'``). Each run goes in a temporary folder.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from snarpy.view.browser import chromium

DOCS = Path(__file__).resolve().parent


def snarpy(*args: str) -> list[str]:
    return [sys.executable, "-m", "snarpy", *args]


def wait_for(driver, script: str, timeout: float = 120.0) -> None:
    """Wait until ``script`` (JavaScript that returns a truth value) is true in the page."""
    deadline = time.monotonic() + timeout
    while not driver.execute_script(script):
        if time.monotonic() > deadline:
            raise SystemExit(f"the page never got there: {script}")
        time.sleep(0.2)


def replay_picture(driver, work: Path, png: Path, at_s: float = 70.0) -> None:
    out = work / "replay"
    subprocess.run(snarpy("run", "avoid", "--seed", "1", "--duration", "120", "--out",
                          str(out)), check=True, capture_output=True)
    driver.get((out / "replay.html").as_uri())
    # what dragging the scrub bar to the frame at at_s does
    driver.execute_script("""
        const t = JSON.parse(document.getElementById("run-data").textContent).frames.t;
        const scrub = document.getElementById("scrub");
        scrub.value = String(t.findIndex((ms) => ms >= arguments[0]));
        scrub.dispatchEvent(new Event("input"));""", at_s * 1000)
    driver.save_screenshot(str(png))


def live_picture(driver, work: Path, png: Path, at_s: float = 40.0) -> None:
    run = subprocess.Popen(
        snarpy("run", "avoid", "--seed", "1", "--view", "--realtime", "--duration", "60",
               "--out", str(work / "live")),
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        for line in run.stderr:
            if line.startswith("live view: "):
                driver.get(line.split()[2])
                break
        else:
            raise SystemExit(f"no live view: the run ended with status {run.wait()}")
        wait_for(driver, f"return window.snarpyPlayer.t >= {at_s * 1000}")
        driver.save_screenshot(str(png))
        run.stderr.read()
        run.wait(timeout=120)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DOCS, help="where the PNGs go (docs/)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)  # (Selenium writes nothing into a missing one)
    with tempfile.TemporaryDirectory() as work, chromium(1060, 900) as driver:
        replay_picture(driver, Path(work), args.out / "replay-avoid.png")
        live_picture(driver, Path(work), args.out / "live-avoid.png")
    print(f"wrote {args.out / 'replay-avoid.png'} and {args.out / 'live-avoid.png'}")


if __name__ == "__main__":
    main()
