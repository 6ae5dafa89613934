"""Ctrl-C and SIGTERM are never lost (``snarpy.signals``), even where Python drops the
exception a signal handler raised (inside a finalizer or a weakref callback)."""

from __future__ import annotations

import gc
import os
import signal
import sys
import time
import weakref

import pytest

from snarpy.signals import Interrupted, Signals


def _signal_inside_a_weakref_callback(signum: int) -> None:
    """Deliver ``signum`` to this process while a weakref callback runs: the handler's
    raise happens there, and Python prints it as ignored and goes on."""

    class Thing:
        pass

    def callback(_: object) -> None:
        os.kill(os.getpid(), signum)
        time.sleep(0.05)  # the handler runs here, inside the callback

    thing = Thing()
    ref = weakref.ref(thing, callback)
    del thing
    gc.collect()
    assert ref() is None


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_a_stop_lost_before_the_launcher_took_over_is_raised_at_its_first_check():
    # snarpy run takes the signals before it loads anything; the launcher takes them again
    # around the run: a SIGTERM lost while loading must not be forgotten in between
    with Signals() as outer:
        _signal_inside_a_weakref_callback(signal.SIGTERM)  # (the exception was dropped)
        assert outer.received == signal.SIGTERM
        with Signals() as inner:
            with pytest.raises(Interrupted) as stop:
                inner.check()
    assert stop.value.ended == "terminated"



def test_a_stop_whose_raise_is_lost_is_not_reported_but_other_lost_errors_are(monkeypatch):
    # Python reports a raise it drops ("Exception ignored in ...", a traceback on
    # stderr); a stop that Signals remembers is not one to report (check raises it)
    reported = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: reported.append(u.exc_type))

    class Thing:
        pass

    with Signals() as signals:
        _signal_inside_a_weakref_callback(signal.SIGINT)
        thing = Thing()
        ref = weakref.ref(thing, lambda _: 1 / 0)  # a real error, dropped the same way
        del thing
        gc.collect()
        assert ref() is None and signals.received == signal.SIGINT
        with pytest.raises(Interrupted):
            signals.check()
    assert reported == [ZeroDivisionError]
    assert sys.unraisablehook is not signals._unraisable  # given back
