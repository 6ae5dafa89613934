"""snarpy.view.show: a run's replay inline in a notebook, without Jupyter installed."""

from __future__ import annotations

import html
import re
import subprocess
import sys

import pytest

from snarpy.errors import SnarpyError
from snarpy.view import show


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("nb") / "avoid"
    subprocess.run([sys.executable, "-m", "snarpy", "brain", "Avoid", "--duration", "10",
                    "--out", str(out)], check=True, capture_output=True, timeout=300)
    return out


def test_show_gives_jupyter_the_replay_in_an_iframe(run_dir):
    shown = show(run_dir)._repr_html_()
    srcdoc = re.fullmatch(r'<iframe srcdoc="([^"]*)" sandbox="allow-scripts".*</iframe>',
                          shown, re.DOTALL).group(1)
    assert html.unescape(srcdoc) == (run_dir / "replay.html").read_text()


def test_the_notebooks_iframe_draws_in_a_browser(run_dir, tmp_path, page):
    cell = tmp_path / "cell.html"  # what a notebook's output area holds
    cell.write_text(f"<!DOCTYPE html><html><body>{show(run_dir)._repr_html_()}</body></html>")
    page.open(cell.as_uri())
    page.driver.switch_to.frame(0)
    first = page.canvas()
    page.find("play").click()
    assert page.wait_for(lambda: page.canvas() != first)
    assert page.errors() == []


def test_show_without_a_replay_says_so(tmp_path):
    with pytest.raises(SnarpyError, match="no replay page"):
        show(tmp_path)
