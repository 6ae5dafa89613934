"""The KL as a reasoning service: the paper's second architecture, a brain in charge asks.

``snarpy reasoner FILE.snepslog`` loads FILE (and the PMLa module beside it) into a KL and
serves it as agent 0 of a robotipc bridge; a lower brain in charge (agent 1) tells it
what it perceives and asks what to do, as the paper's "Pyro simply waits for a response,
and continues". The requests and replies (TELL, ASK, ASKIF, RETRACT, PERFORM, STOP, BYE)
are written down once, in ``snarpy.pml.reasoner_protocol``, with ``Client``, which hides
them (it lives there, so a lower brain reaches it without the KL's side; it is also
``snarpy.reasoner.Client``)::

    from snarpy.reasoner import Client

    with Client(q1, q2) as kl:                 # agent 1 of the bridge
        kl.tell("reading(front, 0.42).")
        kl.ask("shouldgo(?d)")                 # ["shouldgo(hardturn)"]
        kl.askif("near(front)")                # "yes", "no", "unknown" or "both"
        kl.retract("reading(?s, ?d)")

``Reasoner`` is the serving side; ``serve_file`` what the command runs. ``snarpy run --brain
AskingAvoid --reasoner FILE`` (``snarpy.launcher``) starts both processes as ``snarpy run``
does.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path

from snarpy import robotipc
from snarpy.errors import SnarpyError
from snarpy.kl import KL, Statement, Term
from snarpy.pml import numbers
from snarpy.pml.reasoner_protocol import Client, ReasonerError, error_reply, reply, split_request

__all__ = ["Client", "Reasoner", "ReasonerError", "serve_file"]

IDLE_S = 0.2  # how often serve() asks its idle() whether to stop, busy or not


class _Refused(SnarpyError):
    """A request that gets an ERROR reply."""


class Reasoner:
    """Serves ``kl`` over ``bridge`` (its agent 0 side), one request at a time.

    ``served`` counts the requests answered by kind; ``seconds`` the wall-clock time
    spent answering them (the reasoner's thinking, which the world waits for in lockstep).
    """

    def __init__(self, kl: KL, bridge: robotipc.Bridge) -> None:
        numbers.install(kl)
        self.kl, self.bridge = kl, bridge
        self.served: Counter[str] = Counter()
        self.seconds = 0.0
        self.done = False
        self.ended: str | None = None  # why serve() returned
        self._performing = False
        self._stop_asked = False

    # -- serving --------------------------------------------------------------------
    def serve(self, idle: Callable[[], bool] | None = None) -> str:
        """Answer requests until BYE (returns ``"bye"``) or the client is gone (``"peer
        gone"``). ``idle()`` is called about every 0.2 s, between requests while they come
        and as the wait for one times out; when it returns True serving ends
        (``"stopped"``). The reason is also kept in ``ended``."""
        self.ended = self._serve(idle)
        return self.ended

    def _serve(self, idle: Callable[[], bool] | None) -> str:
        asked = time.monotonic()  # when idle() was last asked
        while not self.done:
            if idle is not None and time.monotonic() - asked >= IDLE_S:
                asked = time.monotonic()  # a busy run is asked too: a stop is never missed
                if idle():
                    return "stopped"
            try:
                message = self.bridge.receive(timeout=IDLE_S)
            except robotipc.ReceiveTimeout:
                continue
            except robotipc.PeerGone:
                return "peer gone"
            try:
                self.bridge.send(self.answer(message))
            except robotipc.PeerGone:
                return "peer gone"
        return "bye"

    def answer(self, message: str) -> str:
        """The reply to one request message (see ``snarpy.pml.reasoner_protocol``)."""
        start = time.perf_counter()
        kind, text = split_request(message)
        handler = _HANDLERS.get(kind)
        try:
            if handler is None:
                raise _Refused(f"unknown request {kind!r} (one of {', '.join(_HANDLERS)})")
            lines = handler(self, text)
            out = reply(kind, lines)
        except SnarpyError as error:  # KLSyntaxError names <request>:LINE:COLUMN
            out = error_reply(kind or "?", str(error))
        self.served[kind] += 1
        self.seconds += time.perf_counter() - start
        return out

    def _between_acts(self) -> bool:
        """During a PERFORM: answer what has arrived; True once STOP (or BYE) came."""
        try:
            while self.bridge.query():
                self.bridge.send(self.answer(self.bridge.receive()))
        except robotipc.PeerGone:
            self.done = True
        return self._stop_asked or self.done

    # -- the requests -----------------------------------------------------------------
    def tell(self, text: str) -> list[str]:
        statements = self.kl.reader.program(text, "<tell>")
        for st in statements:
            if st.kind != "wff" or st.punct not in (".", "!"):
                where = _where(text, st)
                raise _Refused(f"<tell>:{where}: TELL takes assertions ending in '.' or '!'"
                               " (ask with ASK, act with PERFORM)")
        replies = self.kl.run(statements)
        return [r.text for r in replies if r.kind in ("derived", "contradiction")]

    def ask(self, text: str) -> list[str]:
        return self.kl.ask(self._wff(text, "<ask>"))

    def askif(self, text: str) -> list[str]:
        t = self._wff(text, "<askif>")
        if t.vars:
            raise _Refused(f"ASKIF takes a closed wff (no ?x): {t}; ask for instances with ASK")
        self.kl.infer(t)
        yes, no = t.believed, self.kl.terms.complement(t).believed
        return ["both" if yes and no else "yes" if yes else "no" if no else "unknown"]

    def retract(self, text: str) -> list[str]:
        return [str(t) for t in self.kl.retract(self._wff(text, "<retract>"))]

    def perform(self, text: str) -> list[str]:
        if self._performing:
            raise _Refused("PERFORM while another act is performing (send STOP first)")
        act = self._wff(text, "<perform>")
        self._performing, self._stop_asked = True, False
        try:
            record = self.kl.perform(act, stop=self._between_acts)
        finally:
            self._performing = False
        return [f"{record.acts} acts ({record.stopped})"]

    def stop(self, text: str) -> list[str]:
        self._stop_asked = self._performing
        return []

    def bye(self, text: str) -> list[str]:
        self.done = True
        return []

    def _wff(self, text: str, source: str) -> Term:
        if not text.strip():
            raise _Refused(f"{source}:1:1: expected a wff, found nothing")
        return self.kl.reader.term(text.strip(), source)


_HANDLERS: dict[str, Callable[[Reasoner, str], list[str]]] = {
    "TELL": Reasoner.tell, "ASK": Reasoner.ask, "ASKIF": Reasoner.askif,
    "RETRACT": Reasoner.retract, "PERFORM": Reasoner.perform, "STOP": Reasoner.stop,
    "BYE": Reasoner.bye,
}


def _where(text: str, st: Statement) -> str:
    """``LINE:COLUMN`` of a statement in ``text`` (its first word on its line)."""
    line = text.splitlines()[st.line - 1] if text.splitlines() else ""
    word = st.command or line.strip().split(" ")[0]
    column = line.find(word) + 1 if word and word in line else 1
    return f"{st.line}:{column}"


def serve_file(path: str | Path, q1: int, q2: int, backend: str = "mqi",
               prefix: str = robotipc.DEFAULT_PREFIX, seed: int = 0,
               idle: Callable[[], bool] | None = None,
               announce: Callable[[str], None] | None = None) -> Reasoner:
    """Load ``path`` (with its PMLa module) and serve it until BYE or the client is gone;
    returns the ``Reasoner`` (its ``served`` counts). A bad file costs no bridge.
    ``announce(line)`` is told where it serves, once the file has loaded."""
    from snarpy.pml.pmla import load_agent

    kl = KL()
    load_agent(kl, path, seed=seed)
    if announce is not None:
        announce(f"reasoner: serving {path} as agent 0 on /{prefix}.{q1} and /{prefix}.{q2}")
    bridge = robotipc.open_bridge(0, q1, q2, backend=backend, prefix=prefix)
    try:
        reasoner = Reasoner(kl, bridge)
        reasoner.serve(idle)
        return reasoner
    finally:
        bridge.shutdown()
        robotipc.unlink_queues(robotipc.queue_name(q1, prefix), robotipc.queue_name(q2, prefix))


def add_arguments(parser) -> None:
    """``snarpy reasoner FILE [--q1 N --q2 N --backend B --prefix P]``."""
    parser.add_argument("file", help="the SNePSLOG file to serve (its PMLa module beside it)")
    parser.add_argument("--q1", type=int, default=500, help="queue the reasoner sends on (500)")
    parser.add_argument("--q2", type=int, default=501, help="queue it receives on (501)")
    parser.add_argument("--backend", default="mqi", choices=["mqi", "direct", "auto"],
                        help="how robotipc reaches the queues (mqi: the C helper)")
    parser.add_argument("--prefix", default=None,
                        help="queue name prefix (default $SNARPY_PREFIX, else snarpy)")
    parser.add_argument("--seed", type=int, default=0, help="seed for the acting RNG (0)")


def serve_from_args(args) -> int:
    import sys

    prefix = args.prefix or robotipc.DEFAULT_PREFIX
    reasoner = serve_file(args.file, args.q1, args.q2, args.backend, prefix, args.seed,
                          announce=lambda line: print(line, file=sys.stderr, flush=True))
    total = sum(reasoner.served.values())
    print(f"reasoner: {total} requests answered ({reasoner.ended})", file=sys.stderr)
    return 0
