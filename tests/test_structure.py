"""The house's shape, checked: imports run one way, with no cycle, and no file or function
grows past what a reader holds in their head.

The layering is DESIGN's (section 6), in the paper's terms:

    KL -> PMLa -> PMLb -> directives/robotipc <- PMLc -> SAL
    cli -> launcher -> (the higher brain: KL, PMLa, PMLb) and robotipc
    SAL, launcher -> view (a run's pages: handed data, it imports neither)

The KL knows nothing of robots or queues, the SAL (``snarpy.sim``) nothing of the KL, and
robotipc nothing of either. ``ALLOWED`` below says, for each layer, which layers its
modules may import; anything else is an upward (or sideways) import and fails, named.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# Each module's layer: the first prefix that matches its dotted name wins.
LAYER_OF = [
    ("snarpy.cli", "cli"), ("snarpy.__main__", "cli"),
    ("snarpy.sweep", "cli"),  # many ordinary runs, each as the CLI would start it
    ("snarpy.launcher", "launcher"), ("snarpy.asking", "launcher"),
    ("snarpy.foreign", "launcher"), ("snarpy.sneps", "launcher"),  # other higher brains
    ("snarpy.reasoner", "reasoner"),  # the KL served over robotipc: a higher brain
    ("snarpy.pml.pmlb", "PMLb"),
    ("snarpy.pml.directives", "directives"), ("snarpy.pml.reasoner_protocol", "directives"),
    ("snarpy.pml", "PMLa"),  # pmla, its number facts, and the package's face
    ("snarpy.kl", "KL"),
    ("snarpy.robotipc", "robotipc"),
    ("snarpy.sim", "SAL"),
    ("snarpy.view", "view"),  # a run's pages: handed data by the runner and the launcher
    ("snarpy.errors", "base"), ("snarpy.resources", "base"), ("snarpy.options", "base"),
    ("snarpy.children", "base"),  # what every child process does; B started early
    ("snarpy.early", "base"),  # B spawned in a run's first milliseconds
    ("snarpy.signals", "base"),  # Ctrl-C and SIGTERM, from before anything loads
    ("snarpy.placement", "base"),  # a run's two sides on CPUs of their own
    ("snarpy.agents", "base"), ("snarpy", "base"),
    ("brains", "PMLc"),  # the lower brain's brains: PMLc, and Pyro's Avoid over the SAL
    ("examples", "agents"),  # the agents' PMLa modules
]

# What each layer may import (besides itself). Arrows of the diagram above.
ALLOWED = {
    "base": set(),
    "KL": {"base"},
    "robotipc": {"base"},
    "SAL": {"view", "base"},  # the brain runner records the run for its replay page
    "view": {"base"},
    "directives": {"robotipc", "base"},
    "PMLb": {"directives", "robotipc", "base"},
    "PMLa": {"PMLb", "KL", "base"},
    "PMLc": {"directives", "robotipc", "SAL", "base"},
    "reasoner": {"PMLa", "KL", "directives", "robotipc", "base"},
    "launcher": {"reasoner", "PMLa", "PMLb", "KL", "directives", "robotipc", "view", "base"},
    "cli": {"launcher", "reasoner", "PMLa", "PMLb", "KL", "directives", "robotipc", "SAL",
            "view", "base"},
    "agents": {"PMLa", "PMLb", "KL", "base"},
}

# Imports that break the layering today, each to be removed by the engineer named; this
# list may only shrink (the test fails when one of them is gone, so it gets deleted here).
KNOWN_UPWARD: set[tuple[str, str]] = set()


def module_files() -> dict[str, Path]:
    """Every Python module of the package, the brains and the examples, by dotted name."""
    found = {}
    for top in ("snarpy", "brains", "examples"):
        for path in sorted((ROOT / top).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join(parts)] = path
    return found


def _type_checking_only(node: ast.AST) -> bool:
    return (isinstance(node, ast.If) and isinstance(node.test, ast.Name)
            and node.test.id == "TYPE_CHECKING")


def imports_of(path: Path, name: str, modules: dict[str, Path]) -> set[str]:
    """The project modules that ``path`` imports at run time (anywhere in it, functions
    too; ``if TYPE_CHECKING:`` blocks are for the type checker and do not count)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    stack = list(ast.parse(path.read_text(encoding="utf-8")).body)
    while stack:
        node = stack.pop()
        if _type_checking_only(node):
            continue
        stack.extend(ast.iter_child_nodes(node))
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1]
                                + ([base] if base else []))
            # `from pkg import mod` imports the module pkg.mod; `from mod import name` mod
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                       for a in node.names]
        for target in targets:
            while target and target not in modules:
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def layer(name: str) -> str:
    for prefix, which in LAYER_OF:
        # "snarpy" is the package's face only: a new module must be given its layer
        if name == prefix or (name.startswith(prefix + ".") and prefix != "snarpy"):
            return which
    raise AssertionError(f"{name} has no layer: add it to LAYER_OF in tests/test_structure.py")


def import_graph() -> dict[str, set[str]]:
    modules = module_files()
    return {name: imports_of(path, name, modules) for name, path in modules.items()}


def test_every_import_runs_down_the_layers():
    graph = import_graph()
    upward = {(a, b) for a, targets in graph.items() for b in targets
              if layer(b) != layer(a) and layer(b) not in ALLOWED[layer(a)]}
    new = sorted(upward - KNOWN_UPWARD)
    assert not new, "upward imports (module -> what it must not import): " + ", ".join(
        f"{a} ({layer(a)}) -> {b} ({layer(b)})" for a, b in new)
    gone = sorted(KNOWN_UPWARD - upward)
    assert not gone, f"fixed, so delete them from KNOWN_UPWARD: {gone}"


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import cycles (strongly connected components of more than one module)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_no_module_imports_itself_round_a_cycle():
    graph = import_graph()
    pairs = [f"{a} <-> {b}" for group in cycles(graph) for a in group for b in group
             if a < b and (b in graph[a] or a in graph[b])]
    assert not cycles(graph), "import cycles: " + "; ".join(pairs)


def test_the_import_finder_sees_every_kind_of_import(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    mod = pkg / "mod.py"
    mod.write_text("from typing import TYPE_CHECKING\nimport pkg.a\nfrom . import b\n"
                   "from .c import thing\nif TYPE_CHECKING:\n    from pkg import d\n"
                   "def f():\n    from pkg.e import other\n")
    modules = dict.fromkeys(["pkg", "pkg.mod", "pkg.a", "pkg.b", "pkg.c", "pkg.d", "pkg.e"])
    assert imports_of(mod, "pkg.mod", modules) == {"pkg.a", "pkg.b", "pkg.c", "pkg.e"}


def test_the_cycle_finder_finds_a_cycle_and_names_it():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


# -- sizes -----------------------------------------------------------------------------

MAX_FILE_LINES = 500
MAX_FUNCTION_LINES = 60
# Data tables (named) may be longer than a function: they are read, not followed.
DATA_TABLES: dict[str, str] = {}
# Offenders today, with their size now: each may only shrink, and comes off this list
# once it fits (the test fails until it is removed).
KNOWN_LONG: dict[str, int] = {}


_C_HEAD = re.compile(r"^(?:[A-Za-z_][\w \t*]*?[\s*])?(\w+)\s*\([^;]*$")


def c_functions(path: Path) -> dict[str, int]:
    """The functions of a C file and their lengths in lines (from the line that names
    the function to its closing brace at the start of a line)."""
    lengths = {}
    lines = path.read_text(encoding="utf-8").splitlines()
    number = 0
    while number < len(lines):
        head = _C_HEAD.match(lines[number])
        number += 1
        if not head or lines[number - 1].startswith(("typedef", "struct ", "#")):
            continue
        start, body = number - 1, number - 1
        while body < len(lines) and "{" not in lines[body] and not lines[body].endswith(";"):
            body += 1
        if body == len(lines) or "{" not in lines[body]:
            continue  # a prototype
        end = body
        while end < len(lines) and not lines[end].startswith("}"):
            end += 1
        lengths[head.group(1)] = end - start + 1
        number = end + 1
    return lengths


def py_functions(path: Path) -> dict[str, int]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {f"{node.name}@{node.lineno}": node.end_lineno - node.lineno + 1
            for node in ast.walk(tree)
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)}


def too_long() -> dict[str, int]:
    """Files over MAX_FILE_LINES and functions over MAX_FUNCTION_LINES, by name."""
    found = {}
    sources = sorted((ROOT / "snarpy").rglob("*.py")) + sorted((ROOT / "mqi").glob("*.[ch]"))
    for path in sources:
        rel = str(path.relative_to(ROOT))
        count = len(path.read_text(encoding="utf-8").splitlines())
        if count > MAX_FILE_LINES:
            found[rel] = count
        functions = py_functions(path) if path.suffix == ".py" else c_functions(path)
        for name, length in functions.items():
            key = f"{rel}:{name.split('@')[0]}"
            if length > MAX_FUNCTION_LINES and key not in DATA_TABLES:
                found[key] = max(length, found.get(key, 0))
    return found


def test_no_file_over_500_lines_and_no_function_over_60():
    found = too_long()
    new = {k: v for k, v in found.items() if k not in KNOWN_LONG}
    assert not new, f"over {MAX_FILE_LINES} lines a file or {MAX_FUNCTION_LINES} a " \
                    f"function: {new}"
    grown = {k: (KNOWN_LONG[k], v) for k, v in found.items() if k in KNOWN_LONG
             and v > KNOWN_LONG[k]}
    assert not grown, f"known long ones grew (was, now): {grown}"
    fits = sorted(set(KNOWN_LONG) - set(found))
    assert not fits, f"these fit now, so delete them from KNOWN_LONG: {fits}"


def test_the_c_function_finder_measures_functions(tmp_path):
    source = tmp_path / "x.c"
    source.write_text("static int f(int a);\n\nstatic int\nlong_one(int a,\n         int b)\n{\n"
                      + "    a++;\n" * 5 + "}\n\nint main(void) {\n    return 0;\n}\n")
    assert c_functions(source) == {"long_one": 9, "main": 3}
