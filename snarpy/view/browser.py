"""A headless Chromium driven by Selenium, as the browser tests, ``benchmarks/view.py`` and
``docs/screenshots.py`` open the pages (none of snarpy's commands needs it).

Debian's ``chromium`` and ``chromium-driver`` are used as installed: nothing is downloaded.
Each browser gets a fresh profile directory, removed when it quits.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from snarpy.errors import SnarpyError

INSTALL = "apt-get install chromium chromium-driver; pip install 'snarpy[test]' (Selenium)"
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run")


def missing() -> str | None:
    """What is missing for a headless Chromium here (None: nothing)."""
    if not (shutil.which("chromium") or shutil.which("chromium-browser")):
        return "Chromium"
    if not shutil.which("chromedriver"):
        return "Chromium's driver (chromedriver)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "Selenium"
    return None


@contextmanager
def chromium(width: int = 1100, height: int = 900, console: bool = False) -> Iterator[Any]:
    """A Selenium WebDriver of a fresh headless Chromium, its window ``width`` x ``height``
    CSS pixels; ``console``: keep the pages' console messages (``get_log("browser")``).
    Quits the browser at the end of the block."""
    lacking = missing()
    if lacking is not None:
        raise SnarpyError(f"a headless browser needs {lacking}: {INSTALL}")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium") or shutil.which("chromium-browser")
    for flag in (*FLAGS, f"--window-size={width},{height}"):
        options.add_argument(flag)
    if console:
        options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    with tempfile.TemporaryDirectory(prefix="snarpy-chromium-") as profile:
        options.add_argument(f"--user-data-dir={profile}")
        driver = webdriver.Chrome(options=options,
                                  service=Service(executable_path=shutil.which("chromedriver")))
        try:
            yield driver
        finally:
            driver.quit()
