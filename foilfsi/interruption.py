"""Stopping a run cleanly on Ctrl-C (SIGINT) or SIGTERM.

`handle_stop_signals` makes both signals raise `Interrupted` in the main thread, so that every
``finally`` and every atomic writer runs: the temporary file being written is removed, the finished
results stay, and the command line exits with 128 + the signal number (130 for SIGINT, 143 for
SIGTERM). A signal the process was started with ignored stays ignored: a shell without job control
starts background jobs with SIGINT ignored, so that a Ctrl-C meant for the foreground does not reach
them.

Python runs a signal handler between two bytecodes of the main thread; when that happens inside a
``__del__`` method or a callback from C, the exception is printed and dropped ("Exception ignored
in ..."). The handler therefore also remembers the signal, and `raise_if_interrupted`, called between
the stages of a run, raises it again.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

__all__ = ["STOP_SIGNALS", "Interrupted", "handle_stop_signals", "raise_if_interrupted"]

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)

_received: list[int] = []


class Interrupted(KeyboardInterrupt):
    """A stop signal arrived.

    Parameters
    ----------
    signal_number
        The signal (SIGINT or SIGTERM).
    """

    def __init__(self, signal_number: int) -> None:
        self.signal_number = int(signal_number)
        super().__init__(signal.Signals(self.signal_number).name)

    @property
    def exit_code(self) -> int:
        """The shell's convention for a process ended by a signal: 128 + its number."""
        return 128 + self.signal_number


def _raise_interrupted(signal_number: int, frame: FrameType | None) -> None:
    _received.append(signal_number)
    raise Interrupted(signal_number)


@contextmanager
def handle_stop_signals() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM raise `Interrupted`; the previous handlers come back after.

    Only in the main thread (elsewhere the block changes nothing); a signal inherited as ignored
    (SIG_IGN) stays ignored.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _received.clear()
    previous = {number: signal.getsignal(number) for number in STOP_SIGNALS}
    for number, handler in previous.items():
        if handler is not signal.SIG_IGN:
            signal.signal(number, _raise_interrupted)
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler if handler is not None else signal.SIG_DFL)
        _received.clear()


def raise_if_interrupted() -> None:
    """Raise `Interrupted` again if a stop signal arrived and its exception was swallowed."""
    if _received:
        raise Interrupted(_received[-1])
