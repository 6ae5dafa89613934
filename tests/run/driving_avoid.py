"""The bundled avoid agent's PMLa (examples/avoid/avoid.py), whose moves also create the
file named by $SNARPY_TEST_DRIVING once the first one is done: the evidence a test waits
for that the agent is acting and robot time has passed, instead of sleeping and hoping.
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


def _noting(act):
    def moved(kl):
        act(kl)  # a basic_move_step: the lower brain's clock has moved on
        mark = os.environ.get("SNARPY_TEST_DRIVING")
        if mark and not os.path.exists(mark):
            open(mark, "x").close()

    return moved


for _name, _act in primactions(_avoid).items():
    globals()[_name] = primaction(_act if _name == "decidedirection" else _noting(_act),
                                  name=_name)
