"""Importing brain files: a bundled brain by name, or any ``.py`` by path (finding the file
is ``snarpy.resources.resolve_brain``'s, which the launcher's side uses too)."""

from __future__ import annotations

import importlib.util
import inspect
from pathlib import Path

from snarpy.errors import SnarpyError
from snarpy.resources import resolve_brain
from snarpy.sim.brain import Brain


def load_brain(name_or_path: str | Path) -> type[Brain]:
    """Import a brain file and return its ``Brain`` subclass."""
    path = resolve_brain(name_or_path)
    module_name = f"snarpy_brain_{path.stem}"
    spec = importlib.util.spec_from_file_location(module_name, path)
    if spec is None or spec.loader is None:
        raise SnarpyError(f"{path}: cannot be imported as a Python module")
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except SnarpyError:
        raise
    except Exception as error:
        raise SnarpyError(f"{path}: importing the brain failed: {error!r}") from error
    found = [
        value for value in vars(module).values()
        if inspect.isclass(value) and issubclass(value, Brain) and value is not Brain
        and value.__module__ == module_name
    ]
    if len(found) > 1:
        found = [c for c in found if c.__name__.lower() == path.stem.lower()] or found
    if len(found) != 1:
        what = "no" if not found else "more than one"
        raise SnarpyError(f"{path}: defines {what} subclass of snarpy.sim.Brain")
    return found[0]

