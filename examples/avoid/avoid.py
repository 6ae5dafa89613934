"""The obstacle-avoid agent's PMLa, as the paper gives it (in Python instead of Lisp).

``decidedirection`` asks PMLb for the distances to the obstacles in front of the robot
(in robot units) and, based on the answers, adds one of four motion decisions to the KL;
the paper's Lisp asks the three in a ``let`` before deciding, here asked together
(``ask_distances``: the same three DISTANCEQs, one hand-over to the bridge);
each motion act is a single PMLb ``basic_move_step`` (translate, rotate), with the
paper's numbers.
"""

from snarpy.pml import primaction
from snarpy.pml.pmlb import ask_distances, basic_move_step


@primaction
def decidedirection(kl):
    f, fl, fr = ask_distances("front", "left-front", "right-front")
    if f < 0.5:
        kl.add("shouldgo(hardturn)")
    elif fl < 0.8:
        kl.add("shouldgo(right)")
    elif fr < 0.8:
        kl.add("shouldgo(left)")
    else:
        kl.add("shouldgo(straight)")


@primaction
def hardturn(kl):
    basic_move_step(0.0, 0.3)


@primaction
def right(kl):
    basic_move_step(0.1, -0.3)


@primaction
def left(kl):
    basic_move_step(0.1, 0.3)


@primaction
def straight(kl):
    basic_move_step(0.5, 0.0)
