"""What `pip install` builds: a wheel that carries mqI and the bundled data, or, with no
C compiler, a wheel without the helper whose robotipc still runs on the direct back end."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def build_wheel(tmp_path: Path, **env: str) -> zipfile.ZipFile:
    out = tmp_path / "wheel"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(out), str(ROOT)],
        check=True, capture_output=True, env={**os.environ, **env}, timeout=600,
    )
    (wheel,) = out.glob("snarpy-*.whl")
    return zipfile.ZipFile(wheel)


@pytest.mark.parametrize("compiler", ["present", "absent"])
def test_the_wheel_carries_the_package_its_data_and_the_helper_if_it_could_be_built(
    tmp_path, compiler
):
    env = {"CC": "/nonexistent/cc"} if compiler == "absent" else {}
    names = set(build_wheel(tmp_path, **env).namelist())
    assert "snarpy/robotipc/__init__.py" in names
    for data in ("worlds", "brains"):
        assert any(n.startswith(f"snarpy/{data}/") for n in names), f"no {data} in the wheel"
    assert ("snarpy/bin/mqi" in names) == (compiler == "present")
    for asset in ("player.html", "player.js", "player.css"):  # what replay.html is made of
        assert f"snarpy/view/page/{asset}" in names
