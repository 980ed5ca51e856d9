"""One way to use gmsh: a session that leaves the process as it found it.

`gmsh.initialize` changes process-wide state that outlives the session: with its default
``interruptible=True`` the Python wrapper sets SIGINT to its default action (Ctrl-C then kills the
process with no clean-up, and gmsh 4.x never puts the old handler back), and the gmsh library installs
its own handler for SIGTERM (which exits at once). Options set in one session persist in the next.
`gmsh_session` initialises gmsh without interruption, puts Python's handlers of SIGINT and SIGTERM
back, sets the options it is given, and on leaving restores the options, the caller's current model
and the handlers; it finalises gmsh only if it initialised it, so it nests inside a caller's session.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

__all__ = ["gmsh_session", "kept_signal_handlers"]

_KEPT_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def kept_signal_handlers() -> Iterator[None]:
    """Re-install Python's SIGINT and SIGTERM handlers after the block (and if it raises).

    ``signal.signal`` with the handler Python already knows installs it again at the C level, over
    whatever a C library put there meanwhile. Python sets handlers from the main thread only; in
    another thread (a dask worker's) the block changes nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    saved = {number: signal.getsignal(number) for number in _KEPT_SIGNALS}
    try:
        yield
    finally:
        for number, handler in saved.items():
            if handler is not None:
                signal.signal(number, handler)


@contextmanager
def gmsh_session(model_name: str, options: Mapping[str, float] | None = None) -> Iterator[Any]:
    """A gmsh session with a fresh model and the given numeric options.

    Parameters
    ----------
    model_name
        Name of the model added for the session (removed when the session ends).
    options
        gmsh numeric options, e.g. ``{"General.Terminal": 0, "Mesh.Algorithm": 6}``; their previous
        values come back when the session ends.

    Yields
    ------
    module
        The ``gmsh`` module, with ``model_name`` as the current model.
    """
    import gmsh

    owner = not gmsh.isInitialized()
    if owner:
        with kept_signal_handlers():
            gmsh.initialize(["-nopopup"], readConfigFiles=False, interruptible=False)
    previous_model = None if owner else gmsh.model.getCurrent()
    settings = {"General.Terminal": 0, **(options or {})}
    saved = {name: gmsh.option.getNumber(name) for name in settings}
    try:
        with kept_signal_handlers():  # gmsh's meshing may install handlers too
            for name, value in settings.items():
                gmsh.option.setNumber(name, value)
            gmsh.model.add(model_name)
            yield gmsh
    finally:
        if owner:
            with kept_signal_handlers():
                gmsh.finalize()
        else:
            gmsh.model.setCurrent(model_name)
            gmsh.model.remove()
            for name, value in saved.items():
                gmsh.option.setNumber(name, value)
            if previous_model:
                gmsh.model.setCurrent(previous_model)
