"""A headless Chromium driven by Selenium (``snarpy.view.browser``), for the replay and
live pages' tests: Debian's ``chromium`` and ``chromium-driver`` as installed, nothing
downloaded at test time, a fresh profile for each test."""

from __future__ import annotations

import re
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest
from support import require

from snarpy.view import browser


class Page:
    """A page in the browser, and what the tests look at: the canvas's pixels, the panel,
    the timeline's count, the console."""

    def __init__(self, driver) -> None:
        self.driver = driver

    def open(self, url: str) -> None:
        self.driver.get(url)

    def find(self, element_id: str):
        from selenium.webdriver.common.by import By

        return self.driver.find_element(By.ID, element_id)

    def select(self, element_id: str, value: str) -> None:
        from selenium.webdriver.support.ui import Select

        Select(self.find(element_id)).select_by_value(value)

    def canvas(self) -> str:
        """The world canvas's pixels, as a PNG data URL."""
        return self.driver.execute_script("return document.getElementById('world').toDataURL()")

    def errors(self) -> list[str]:
        """What the page logged at error level (script errors, failed loads)."""
        return [e["message"] for e in self.driver.get_log("browser") if e["level"] == "SEVERE"]

    def shown_pose(self) -> tuple[float, float, float]:
        """The pose the panel shows: x, y (m) and heading (degrees)."""
        text = self.find("pose").text
        x, y, h = re.fullmatch(r"x (\S+) m, y (\S+) m, heading (\S+)\u00b0", text).groups()
        return float(x), float(y), float(h)

    def shown_acts(self) -> int:
        """The count of primitive acts the timeline shows."""
        return int(self.find("act-count").get_attribute("data-acts"))

    def scrub_to_end(self) -> None:
        """Drag the scrub bar's thumb to its end, as a user does with the keyboard."""
        from selenium.webdriver.common.keys import Keys

        self.find("scrub").send_keys(Keys.END)

    def click_timeline(self, fraction: float) -> None:
        """Click the timeline at ``fraction`` (0..1) of its width, half-way down."""
        from selenium.webdriver.common.action_chains import ActionChains

        bar = self.find("timeline")
        dx = round((fraction - 0.5) * bar.size["width"])
        ActionChains(self.driver).move_to_element_with_offset(bar, dx, 0).click().perform()

    def frame_index(self) -> int:
        return self.driver.execute_script("return window.snarpyPlayer.i")

    def wait_for(self, condition, timeout: float = 20.0) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return True
            time.sleep(0.1)
        return False

    def assert_pose_is(self, final: dict[str, float]) -> None:
        """The panel shows ``final`` (summary.json's ``final_pose``) to its rounding."""
        x, y, h = self.shown_pose()
        assert abs(x - final["x"]) <= 0.0015 and abs(y - final["y"]) <= 0.0015
        assert abs((h - final["heading_deg"] + 180) % 360 - 180) <= 0.06


@pytest.fixture
def page():
    """A page of a fresh headless Chromium (Selenium WebDriver), quit after the test."""
    lacking = browser.missing()
    require(lacking is None, lacking or "", browser.INSTALL)
    with browser.chromium(1100, 900, console=True) as driver:
        yield Page(driver)


class LiveRun:
    """A ``snarpy`` command with ``--view``, its address read from its stderr."""

    def __init__(self, *args: str) -> None:
        self.proc = subprocess.Popen([sys.executable, "-m", "snarpy", *args, "--view"],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.url = None
        self.lines: list[str] = []
        ready = threading.Event()

        def read() -> None:
            for line in self.proc.stderr:
                self.lines.append(line)
                if line.startswith("live view: "):
                    self.url = line.split()[2]
                    ready.set()
            ready.set()

        threading.Thread(target=read, daemon=True).start()
        ready.wait(120)
        if self.url is None:
            self.proc.kill()
            pytest.fail(f"no address printed: {''.join(self.lines)}")

    def finish(self, timeout: float = 120) -> int:
        try:
            return self.proc.wait(timeout=timeout)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()

    @property
    def port(self) -> int:
        return int(self.url.rsplit(":", 1)[1].strip("/"))

    def port_closed(self) -> bool:
        """Nothing listens on the page's port any more."""
        with socket.socket() as s:
            return s.connect_ex(("127.0.0.1", self.port)) != 0


@pytest.fixture
def live():
    """Start ``snarpy ARGS --view`` (``live(*args)``); each is ended after the test."""
    runs: list[LiveRun] = []

    def start(*args: str) -> LiveRun:
        runs.append(LiveRun(*args))
        return runs[-1]

    yield start
    for run in runs:
        if run.proc.poll() is None:  # a failed test's run: stop it as Ctrl-C does
            run.proc.send_signal(signal.SIGINT)
        run.finish(timeout=30)
