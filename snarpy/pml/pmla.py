"""PMLa: primitive acts written in Python, with direct access to the KL.

A PMLa module is a Python file beside the agent's KL file, with the same stem
(``avoid.snepslog`` and ``avoid.py``). Each primitive act is a function decorated with
``@primaction`` (named after the function) or ``@primaction("name")``; the KL calls it
as ``fn(kl, *args)`` with the act's arguments as Python values: symbols and strings as
``str``, numbers as ``int``/``float``, sets as ``frozenset``, other terms as KL terms
(whose ``str()`` is SNePSLOG). Inside, ``kl.add("shouldgo(hardturn)")`` is the paper's
``#!((add shouldgo hardturn))``::

    from snarpy.pml import primaction
    from snarpy.pml.pmlb import basic_move_step

    @primaction
    def hardturn(kl):
        basic_move_step(0.0, 0.3)

The decorator only marks the function; ``load_pmla`` imports the module afresh for each
KL (as its own module object) and defines the marked functions it finds there, so two
agents in one process never share or mix their acts. A KL file may also name more PMLa
modules with ``load-pmla FILE.py``; ``load OTHER.snepslog`` loads ``OTHER.py`` too.

``load_agent(kl, path)`` is what a launcher calls: acting installed, the PMLa module
loaded, then the KL file.
"""

from __future__ import annotations

import importlib.util
import itertools
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from types import ModuleType

from snarpy.agents import pmla_beside
from snarpy.errors import SnarpyError
from snarpy.kl import KL, Reply
from snarpy.kl.acting import Acting
from snarpy.kl.acting import install as install_acting
from snarpy.kl.syntax import Reader
from snarpy.pml import memory, numbers

MARK = "__primaction__"
EXTENSION = "pmla"  # kl.extensions[EXTENSION]: the modules loaded into a KL, by path
_modules = itertools.count(1)


def primaction(fn: Callable | str | None = None, /, name: str | None = None):
    """Mark ``fn`` as the primitive act ``name`` (default: the function's name).

    Use as ``@primaction``, ``@primaction("name")`` or ``@primaction(name="name")``."""
    if isinstance(fn, str):
        name, fn = fn, None
    if fn is None:
        return lambda f: primaction(f, name=name)
    if not callable(fn):
        raise TypeError(f"@primaction decorates a function, not {fn!r}")
    setattr(fn, MARK, name or fn.__name__)
    return fn


def primactions(source: ModuleType | Iterable[Callable]) -> dict[str, Callable]:
    """The marked functions of a module (or in an iterable), by act name."""
    items = vars(source).values() if isinstance(source, ModuleType) else source
    out: dict[str, Callable] = {}
    for fn in items:
        name = getattr(fn, MARK, None) if callable(fn) else None
        if isinstance(name, str):
            out[name] = fn
    return out


def attach(kl: KL, source: ModuleType | Iterable[Callable]) -> list[str]:
    """Define the ``@primaction`` functions of ``source`` in ``kl``; returns their names
    (the SNePS ``attach-primaction``, from Python)."""
    acting = install(kl)
    acts = primactions(source)
    for name, fn in acts.items():
        acting.define(name, fn)
    return sorted(acts)


def load_pmla(kl: KL, path: str | Path) -> ModuleType:
    """Import the PMLa module at ``path`` for ``kl`` and define its primitive acts.

    The module's directory is on ``sys.path`` while it is imported, so it may import
    helper modules beside it. A module already loaded into this KL is not loaded again."""
    p = Path(path).expanduser().resolve()
    install(kl)
    loaded: dict[Path, ModuleType] = kl.extensions[EXTENSION]
    if p in loaded:
        return loaded[p]
    if not p.is_file():
        raise SnarpyError(f"cannot load the PMLa module {path}: no such file")
    modname = f"snarpy_pmla_{p.stem.replace('-', '_')}_{next(_modules)}"
    spec = importlib.util.spec_from_file_location(modname, p)
    if spec is None or spec.loader is None:
        raise SnarpyError(f"cannot load the PMLa module {path}: not a Python file")
    module = importlib.util.module_from_spec(spec)
    sys.modules[modname] = module
    sys.path.insert(0, str(p.parent))
    try:
        spec.loader.exec_module(module)
    except SnarpyError:
        del sys.modules[modname]
        raise
    except Exception as e:
        del sys.modules[modname]
        raise SnarpyError(
            f"cannot load the PMLa module {path}: {type(e).__name__}: {e}"
        ) from e
    finally:
        try:
            sys.path.remove(str(p.parent))
        except ValueError:
            pass
    loaded[p] = module
    attach(kl, module)
    return module


def load_agent(kl: KL, path: str | Path, seed: int | None = None) -> list[Reply]:
    """Load an agent into ``kl``: acting, the PMLa module beside ``path``, then the KL
    file itself (whose ``load`` and ``load-pmla`` lines bring their modules too).

    Then ``kl.perform("avoid", max_acts=..., deadline=..., timeout=..., stop=...)``
    performs it; see ``snarpy.kl.acting.Acting.perform``. Returns the file's replies."""
    acting = install(kl)
    if seed is not None:
        acting.seed(seed)
    p = Path(path).expanduser()
    if not p.is_file():
        raise SnarpyError(f"cannot read {path}: No such file or directory")
    return kl.load(p)


def install(kl: KL, seed: int = 0) -> Acting:
    """Acting for ``kl``, comparisons of numbers (``snarpy.pml.numbers``), the act
    ``forget(P)`` (``snarpy.pml.memory``), plus PMLa
    loading: ``kl.load(FILE)`` and the SNePSLOG ``load
    FILE`` also load the PMLa module beside FILE, and ``load-pmla FILE.py`` the one it
    names (through the KL's load hook)."""
    acting = install_acting(kl, seed=seed)
    if EXTENSION in kl.extensions:
        return acting
    kl.extend(EXTENSION, {})  # the PMLa modules loaded into this KL, by path
    numbers.install(kl)  # less(x, y) and greater(x, y) of numbers, known when wondered
    memory.install(kl)  # the mental act forget(P): gone from belief and from memory

    def beside(path: Path) -> None:
        py = pmla_beside(path)
        if py is not None:
            load_pmla(kl, py)

    def load_pmla_command(kl_: KL, st) -> list[Reply]:
        name = st.text.strip()
        if name[:1] == name[-1:] == '"' and len(name) > 1:
            name = name[1:-1]
        if not name:
            raise SnarpyError(f"{st.source}:{st.line}: load-pmla needs a Python file name")
        load_pmla(kl_, _relative(st, name))
        return []

    kl.add_load_hook(beside)
    kl.register_command("load-pmla", load_pmla_command, arg="line",
                        help="load a PMLa module of primitive acts (a Python file)")
    return acting


def _relative(st, name: str) -> Path:
    """``name`` as the reader resolves it: as given, else beside the statement's file."""
    return Reader.resolve(name, None if st.source.startswith("<") else Path(st.source).parent)


def agent_kl(seed: int = 0) -> KL:
    """A new KL with acting and PMLa loading (``install``): what ``snarpy kl`` and
    ``snarpy ask`` run files in."""
    kl = KL()
    install(kl, seed=seed)
    return kl
