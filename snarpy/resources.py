"""Where the bundled data and the mqI helper are, in a checkout or an installed wheel, and
which file a brain's name means (``resolve_brain``: both the simulator and the launcher's
side ask, so it lives below both).

``brains/``, ``worlds/`` and ``examples/`` sit at the top of the source checkout so
users can read and edit them; a wheel carries copies inside the package. In an
editable install the Python sources stay in the checkout while the compiled helper
lands in site-packages, so each lookup tries both places rather than trusting
``Path(__file__)``.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

from snarpy.errors import SnarpyError

_PACKAGE_DIR = Path(__file__).resolve().parent
_CHECKOUT = _PACKAGE_DIR.parent


def _candidates(relative: str) -> Iterator[Path]:
    """Where ``relative`` may be, in order: the checkout, beside this file, where the
    installed package says (asked last: importlib.resources costs a run's start 10 ms)."""
    if (_CHECKOUT / "pyproject.toml").is_file():
        yield _CHECKOUT / relative
    yield _PACKAGE_DIR / relative
    import importlib.resources

    try:
        installed = importlib.resources.files("snarpy") / relative
    except (ModuleNotFoundError, TypeError):
        return
    yield Path(str(installed))


def data_dir(kind: str) -> Path:
    """The directory of bundled ``brains``, ``worlds`` or ``examples``."""
    for place in _candidates(kind):
        if place.is_dir():
            return place
    raise FileNotFoundError(f"snarpy's bundled {kind}/ directory is missing from this install")


def mqi_path() -> Path | None:
    """The compiled mqI helper, or None when this install has none.

    ``SNARPY_MQI`` in the environment overrides the search (for a helper built by hand).
    """
    override = os.environ.get("SNARPY_MQI")
    if override:
        return Path(override)
    for place in _candidates("bin/mqi"):
        if place.is_file() and os.access(place, os.X_OK):
            return place
    return None


def resolve_brain(name_or_path: str | Path) -> Path:
    """A bundled brain's file by name (``Avoid``), or the given path to a ``.py`` file."""
    text = str(name_or_path)
    candidate = Path(text).expanduser()
    if candidate.suffix or "/" in text:
        if not candidate.is_file():
            raise SnarpyError(f"{candidate}: no such brain file")
        return candidate
    bundled = data_dir("brains")
    for path in bundled.glob("*.py"):
        if path.stem.lower() == text.lower():
            return path
    names = ", ".join(brain_names())
    raise SnarpyError(f"no bundled brain '{text}' (bundled: {names}; or give a path)")


def brain_names() -> list[str]:
    """The bundled brains' names (``brains/*.py``), sorted."""
    return sorted(p.stem for p in data_dir("brains").glob("*.py") if not p.stem.startswith("_"))
