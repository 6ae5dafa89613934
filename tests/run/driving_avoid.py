"""The bundled avoid agent's PMLa (examples/avoid/avoid.py), whose second decision also
creates the file named by $SNARPY_TEST_DRIVING: the evidence a test waits for that the
agent is acting and robot time has passed, instead of sleeping and hoping. (Not its first
move: in lockstep PMLb says a sleep and goes on; the next decision's questions read the
sleep's OK, which the lower brain sends once the world has moved.)
tests/run/conftest.py puts it, as avoid.py, beside a copy of avoid.snepslog."""

import importlib.util
import os

from snarpy.pml import primaction
from snarpy.pml.pmla import primactions
from snarpy.resources import data_dir

_spec = importlib.util.spec_from_file_location(
    "bundled_avoid_pmla", data_dir("examples") / "avoid" / "avoid.py")
_avoid = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_avoid)


_decided = 0


@primaction
def decidedirection(kl):
    global _decided
    _avoid.decidedirection(kl)  # from the second on, after a sleep that has been slept
    _decided += 1
    mark = os.environ.get("SNARPY_TEST_DRIVING")
    if _decided > 1 and mark and not os.path.exists(mark):
        open(mark, "x").close()


for _name, _act in primactions(_avoid).items():
    if _name != "decidedirection":
        globals()[_name] = primaction(_act, name=_name)
