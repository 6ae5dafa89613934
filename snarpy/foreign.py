"""Higher brains in other languages: which program runs an agent file, and what it is told.

``snarpy run FILE.lisp`` runs the file with SBCL, ``snarpy run FILE.pl`` with SWI-Prolog;
``higher_command`` says how, or names the Debian package to install when the interpreter
is missing. ``bridge_environment`` is the contract such a brain is started with (README,
"Heterogeneous brains"): the mqI helper's path, the agent number, the two queue numbers,
the queue prefix, the seed, and where the client libraries (``clients/lisp``,
``clients/prolog``) are. The launcher (``ChildBrain``) starts every such brain with it.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from snarpy.errors import SnarpyError
from snarpy.resources import data_dir, mqi_path

# suffix -> (interpreter, its arguments before the file, what it is, the Debian package).
# Both make a brain's own failure one line on stderr, as the launcher reports it: SBCL
# loads the file through clients/lisp/run.lisp (SBCL alone prints a backtrace), and
# SWI-Prolog halts on a file's first error (alone it would go on without the clause).
INTERPRETERS = {
    ".lisp": ("sbcl", ["--script", "{clients}/lisp/run.lisp"], "SBCL (Common Lisp)", "sbcl"),
    ".pl": ("swipl", ["--on-error=halt"], "SWI-Prolog", "swi-prolog-nox"),
}


def is_foreign(agent: str | Path) -> bool:
    """Whether ``agent`` names a higher brain in another language (by its suffix)."""
    return Path(agent).suffix in INTERPRETERS


def higher_command(agent: str | Path) -> list[str]:
    """The command that runs the higher brain in ``agent`` (a ``.lisp`` or ``.pl`` file)."""
    path = Path(agent).expanduser()
    if path.suffix not in INTERPRETERS:
        known = ", ".join(INTERPRETERS)
        raise SnarpyError(f"{agent}: a foreign higher brain is a file ending {known}")
    if not path.is_file():
        raise SnarpyError(f"cannot read {agent}: No such file or directory")
    program, arguments, what, package = INTERPRETERS[path.suffix]
    found = shutil.which(program)
    if found is None:
        raise SnarpyError(f"{path.name} needs {what} ({program}), which is not installed: "
                          f"apt-get install {package}")
    clients = data_dir("clients")
    return [found, *(a.format(clients=clients) for a in arguments), str(path.resolve())]


def bridge_environment(q1: int, q2: int, prefix: str, seed: int = 0) -> dict[str, str]:
    """What a higher brain in another process is told (added to its environment): where
    its side of the bridge is, the run's seed, and where the client libraries are."""
    return {"SNARPY_MQI": str(mqi_path()), "SNARPY_AGENT": "0",
            "SNARPY_Q1": str(q1), "SNARPY_Q2": str(q2), "SNARPY_PREFIX": prefix,
            "SNARPY_SEED": str(seed), "SNARPY_CLIENTS": str(data_dir("clients"))}
