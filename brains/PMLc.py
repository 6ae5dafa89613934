"""PMLc: the paper's lower-brain brain. Each step, while robotipc has a message, process
a directive from the higher brain (PMLb) and act on the robot.

The paper's ``if query(): processDirective()`` is taken as "while": every directive already
waiting is answered before the world moves on (one a step made each avoid step cost five
ticks in realtime), until a SLEEP lets it. In lockstep the world is frozen meanwhile: a
step answers what the runner has taken off the bridge (``wait``) and the runner waits for
the rest, so a step never asks the bridge itself, and one at a tick with nothing taken
leaves the bridge alone. A directive that comes during a lockstep SLEEP waits until
the sleep is over, so PMLb may say what it does next without waiting for the OK; and
the OK goes with the request for what comes next, which the runner makes at once. At a
sleep's last tick PMLc asks the bridge for what has come meanwhile without waiting for
the answer (``Endpoint.prefetch``), so that question is in hand when the world stops and
its answer goes out with the OK. Placed on CPUs of its own by ``snarpy run``, a lockstep
PMLc polls its bridge briefly before it blocks (``directives.POLL_S``).

The directives and their replies are in ``snarpy/pml/directives.py`` (the protocol a
higher brain in any language follows); ``Endpoint`` is this brain's side of the bridge
(agent 1; the ``--set`` options q1, q2, backend, prefix, idle_timeout, agent).
"""

from snarpy.pml import directives as d
from snarpy.sim import Brain


class PMLc(Brain):
    gates_time = True  # in lockstep the world moves only while the higher brain sleeps
    robotipc = None

    def setup(self):
        self.robotipc = d.Endpoint(self.options, finish=self.finish, lockstep=self.clock.gated)

    def step(self):
        if self.clock.gated and (self.clock.sleeping or not self.robotipc.ahead):
            if self.clock.wakes_within(self.clock.steps_per_tick):
                self.robotipc.prefetch()  # the sleep's last tick: what has come is
                # fetched while the world moves on, in hand when it stops
            return  # lockstep: what comes during a SLEEP is done after it, in order; the
            # runner waits for the next directive, then steps again
        while not self.finished and self.robotipc.query():
            was_sleeping = self.clock.sleeping
            self.processDirective()
            if self.clock.sleeping and not was_sleeping:
                break  # time passes first: what comes next is answered when it has
            if self.clock.gated and not self.robotipc.ahead:
                break  # lockstep: the world stays frozen and the runner steps again at
                # once, after waiting for the next directive (one query fewer each)

    def processDirective(self):
        match self.robotipc.receive():
            case [d.DISTANCEQ, vector]:
                self.robotipc.answer(lambda: min([s.distance() for s in self.robot.range[vector]]))
            case [d.MOVE, trans, rot]:
                self.robot.move(trans, rot)
            case [d.STOP]:
                self.robot.stop()
            case [d.SLEEP, _] if self.clock.sleeping:
                self.robotipc.error("SLEEP while already sleeping")
            case [d.SLEEP, seconds]:
                self.clock.sleep(seconds, then=self._slept)
            case [d.POSEQ]:
                self.robotipc.send(d.write_pose(self.robot.pose))
            case [d.SHADEQ]:
                self.robotipc.send(self.robot.camera.shade())
            case [d.BLOBQ, colour]:
                self.robotipc.answer(lambda: d.write_blob(self.robot.camera.blobs(colour)))
            case [d.END]:
                self.robotipc.send(d.BYE)
                self.finish("END")

    def _slept(self):
        # in lockstep the runner asks for what comes next at once, the world frozen: the
        # OK goes with that request (one hand-over to the mqI helper for both)
        self.robotipc.send(d.OK, at_once=not self.clock.gated)

    def wait(self, timeout):
        if not self.finished:
            self.robotipc.wait(timeout, frozen=self.clock.gated)

    def teardown(self):
        if self.robotipc is not None:
            self.robotipc.close()

    def report(self):
        return self.robotipc.report()
