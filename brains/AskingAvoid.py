"""Pyro's Avoid with its choice of direction made by a reasoner: the paper's second
architecture, a Python brain in charge that "waits for a response, and continues".

Each step the brain tells the reasoner its readings, ``reading(front, F)``, ``reading(left,
L)`` and ``reading(right, R)`` (in ROBOT units; ``left``/``right`` are Pyro's
``left-front``/``right-front``), asks ``shouldgo(?d)?``, forgets the readings, and moves as
the first answer says. The rules are in a KL file (``examples/asking/rules.snepslog``),
served by ``snarpy run --brain AskingAvoid --reasoner FILE`` (or ``snarpy reasoner FILE``).
No answer, or one this brain has no move for, stops the robot.

Options (``--set KEY=VALUE``): q1, q2 (the reasoner's queues, 500 and 501), backend (mqi
or direct), prefix (queue-name prefix).
"""

from snarpy.pml.reasoner_protocol import Client
from snarpy.sim import Brain

MOVES = {  # translate, rotate: Avoid's four motions
    "shouldgo(hardturn)": (0, 0.3),  # hard turn, in place
    "shouldgo(right)": (0.1, -0.3),  # veer right
    "shouldgo(left)": (0.1, 0.3),  # veer left
    "shouldgo(straight)": (0.5, 0),  # straight on
}


class AskingAvoid(Brain):
    def setup(self):
        o = self.options
        self.reasoner = Client(int(o.get("q1", 500)), int(o.get("q2", 501)),
                               backend=o.get("backend", "mqi"), prefix=o.get("prefix", "snarpy"))

    def step(self):
        readings = [f"reading({name}, {self.nearest(group)!r})."
                    for name, group in (("front", "front"), ("left", "left-front"),
                                        ("right", "right-front"))]
        self.reasoner.tell(" ".join(readings))
        answers = self.reasoner.ask("shouldgo(?d)?")
        self.reasoner.retract("reading(?s, ?d)")
        self.robot.move(*MOVES.get(answers[0] if answers else "", (0, 0)))

    def nearest(self, group):
        return float(min(s.distance() for s in self.robot.range[group]))

    def teardown(self):
        if hasattr(self, "reasoner"):
            self.reasoner.close()
