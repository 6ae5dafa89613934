"""The reasoner protocol: a lower brain in charge asks a KL (the paper's second architecture).

The paper's alternative: "a Python brain in charge of the decisions ... but also use an
external system for performing reasoning if needed ... control is transferred through the
robotipc subsystem to query the external system. Pyro simply waits for a response, and
continues." Here the external system is a KL served by ``snarpy reasoner FILE.snepslog``
(``snarpy.reasoner``) as **agent 0** of a robotipc bridge; the brain that asks is
**agent 1**. This page is the whole protocol; with the bridge protocol (``mqi/PROTOCOL.md``)
it is all a client in another language needs. ``Client`` (at the end) is the Python one,
for a lower brain: it needs only robotipc, never the KL.

Requests
--------
Each request is **one** robotipc message: a request word, then a space or a newline, then
its text (SNePSLOG, any length: robotipc splits and re-joins long messages)::

    TELL     <SNePSLOG>   assert wffs ending in "." (believe) or "!" (believe, infer
                          forward); several may follow each other. Replies the
                          propositions "!" newly derived, one a line.
    ASK      <wff>        backward inference (a trailing "?" is optional): replies each
                          answer, one SNePSLOG wff a line, positive instances first, then
                          negative ones ("~P").
    ASKIF    <closed wff> replies one line: yes (P is believed, after inference), no (~P
                          is), unknown (neither: the world is open) or both (P and ~P
                          are: a contradiction the KB holds).
    RETRACT  <wff>        remove the hypotheses matching it ("?x" matches anything) and
                          whatever rested only on them; replies what stopped being
                          believed, one a line.
    PERFORM  <act>        perform the act (SNeRE; the primitive acts may be the PMLa
                          module beside the served file); replies one line: the number of
                          acts done. Between two acts the reasoner answers any request
                          that arrives (so a brain may ASK how an act is going), and STOP
                          ends the performance after its current act.
    STOP                  end a running PERFORM after its current act (its PERFORM then
                          replies); with nothing performing, does nothing.
    BYE                   the client is done; the reasoner stops serving.

Replies
-------
Each request gets **one** reply message: zero or more lines, then a last line that is the
end marker ``END <REQUEST>`` (``END ASK``), or instead of everything an error line
``ERROR <REQUEST> <what went wrong>``. Errors in the text name where, as
``<request>:LINE:COLUMN: expected ..., found ...`` (the line and column count in the
request's text, from 1). A request that gets an ERROR changed nothing in the KB.

Because the end marker names the request, a client that sent PERFORM and then ASK (while
the act runs) can tell the two replies apart: the ASK's comes first unless the
performance ended before the reasoner saw the ASK.

Example session (``>`` sent by the brain, ``<`` the reasoner's replies)::

    > TELL reading(front, 0.42). reading(left, 0.9). reading(right, 1.3).
    < END TELL
    > ASK shouldgo(?d)
    < shouldgo(hardturn)        (one message of two lines)
    < END ASK
    > ASKIF near(front)
    < yes
    < END ASKIF
    > ASK shouldgo(?d
    < ERROR ASK <ask>:1:12: expected ',' or ')', found end of input
"""

from __future__ import annotations

from dataclasses import dataclass

from snarpy import robotipc
from snarpy.errors import SnarpyError

#: Request words, in the order this page describes them.
REQUESTS = ("TELL", "ASK", "ASKIF", "RETRACT", "PERFORM", "STOP", "BYE")
#: ASKIF's answers.
VERDICTS = ("yes", "no", "unknown", "both")


class ReasonerError(SnarpyError):
    """The reasoner refused a request (it replied ``ERROR ...``)."""


def request(kind: str, text: str = "") -> str:
    """The message for one request (``kind`` one of ``REQUESTS``)."""
    if kind not in REQUESTS:
        raise ValueError(f"unknown reasoner request {kind!r} (one of {', '.join(REQUESTS)})")
    return f"{kind} {text}" if text else kind


def split_request(message: str) -> tuple[str, str]:
    """(request word, its text) of a request message; the word is upper-cased."""
    word, _, rest = message.lstrip().partition(" ")
    if "\n" in word:
        word, _, more = word.partition("\n")
        rest = more + (" " + rest if rest else "")
    return word.upper(), rest


def reply(kind: str, lines: list[str]) -> str:
    """A successful reply: ``lines`` then ``END <kind>``."""
    return "\n".join([*lines, f"END {kind}"])


def error_reply(kind: str, what: str) -> str:
    """A refusal: one line ``ERROR <kind> <what>`` (newlines in ``what`` become spaces)."""
    return f"ERROR {kind} {' '.join(what.split())}"


@dataclass(frozen=True)
class Reply:
    """A parsed reply: the request it answers, its lines, and the error if refused."""

    kind: str
    lines: tuple[str, ...]
    error: str | None = None


def parse_reply(message: str) -> Reply:
    """Read a reply message (see the module doc); raises ``ReasonerError`` if it is not one."""
    if message.startswith("ERROR "):
        kind, _, what = message[6:].partition(" ")
        return Reply(kind, (), what)
    *lines, last = message.split("\n")
    word, _, kind = last.partition(" ")
    if word != "END" or kind not in REQUESTS:
        raise ReasonerError(f"not a reasoner reply: {message[:80]!r}")
    return Reply(kind, tuple(lines))


class Client:
    """A lower brain's side of the reasoner protocol (agent 1 of the bridge).

    Give a bridge already open as agent 1, or the queue numbers to open one (``backend``
    and ``prefix`` as for ``robotipc.open_bridge``). Each method sends one request and
    waits for its reply; a refusal raises ``ReasonerError`` with the reasoner's words.
    """

    def __init__(self, q1: int = 500, q2: int = 501, backend: str = "mqi",
                 prefix: str = robotipc.DEFAULT_PREFIX,
                 bridge: robotipc.Bridge | None = None) -> None:
        self.owns_bridge = bridge is None
        self.bridge = bridge or robotipc.open_bridge(1, q1, q2, backend=backend, prefix=prefix)
        self._performing = False
        self._performed: list[str] | None = None

    def tell(self, text: str) -> list[str]:
        """Assert SNePSLOG (``.`` or ``!`` ends each wff); returns what ``!`` derived."""
        return self._call("TELL", text)

    def ask(self, query: str) -> list[str]:
        """The answers to a query (``?`` optional), as SNePSLOG wffs."""
        return self._call("ASK", query)

    def askif(self, wff: str) -> str:
        """``"yes"``, ``"no"``, ``"unknown"`` or ``"both"`` for a closed wff."""
        return self._call("ASKIF", wff)[0]

    def retract(self, wff: str) -> list[str]:
        """Retract matching hypotheses; returns what stopped being believed."""
        return self._call("RETRACT", wff)

    def perform(self, act: str, wait: bool = True) -> str | None:
        """Perform an act; returns ``"N acts (why it ended)"``. With ``wait=False`` it
        returns at once: ask meanwhile, then ``finish()`` (or ``stop()``) for the result."""
        if not wait:
            self.bridge.send(request("PERFORM", act))
            self._performing, self._performed = True, None
            return None
        return self._call("PERFORM", act)[0]

    def stop(self) -> str | None:
        """End a running performance after its current act; returns its result."""
        self._call("STOP")
        return self.finish() if self._performing or self._performed else None

    def finish(self) -> str:
        """Wait for a performance started with ``wait=False``; returns its result."""
        while self._performed is None:
            self._take(self.bridge.receive(), "PERFORM")
        lines, self._performed, self._performing = self._performed, None, False
        return lines[0]

    def close(self) -> None:
        """Say BYE (the reasoner stops serving) and close the bridge if this client opened it."""
        try:
            if self._performing:
                self.stop()
            self._call("BYE")
        except (robotipc.RobotIPCError, ReasonerError):
            pass  # the reasoner is gone, or an interrupted request's reply came first
        finally:
            if self.owns_bridge:
                self.bridge.shutdown()

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _call(self, kind: str, text: str = "") -> list[str]:
        self.bridge.send(request(kind, text))
        while True:
            lines = self._take(self.bridge.receive(), kind)
            if lines is not None:
                return lines

    def _take(self, message: str, kind: str) -> list[str] | None:
        answer = parse_reply(message)
        if answer.kind == "PERFORM" and kind != "PERFORM" and self._performing:
            if answer.error is not None:
                self._performing = False
                raise ReasonerError(f"PERFORM refused: {answer.error}")
            self._performed = list(answer.lines)  # the performance ended meanwhile
            return None
        if answer.kind != kind:
            raise ReasonerError(f"expected the reply to {kind}, got one to {answer.kind}")
        if answer.error is not None:
            raise ReasonerError(answer.error)
        if kind == "PERFORM":
            self._performed = list(answer.lines)
        return list(answer.lines)
