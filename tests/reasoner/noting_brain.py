"""The bundled AskingAvoid, which also creates the file named by $SNARPY_TEST_DRIVING once
the reasoner has answered it and robot time has passed: the evidence a test waits for that
both brains are driving (instead of sleeping and hoping they are)."""

import os

from snarpy.sim.loader import load_brain

AskingAvoid = load_brain("AskingAvoid")


class NotingAvoid(AskingAvoid):
    def step(self):
        super().step()  # it asked, and was answered
        mark = os.environ.get("SNARPY_TEST_DRIVING")
        if mark and self.clock.time > 0 and not os.path.exists(mark):
            open(mark, "x").close()
