"""`foiltools.gmsh_session`: gmsh leaves the process's signal handlers, options and models as they were.

gmsh's Python wrapper (interruptible=True, its default) sets SIGINT to the default action for good, and
the gmsh library installs its own SIGTERM handler, which exits at once: after a mesh, Ctrl-C and
SIGTERM would kill the process with no clean-up. These tests send the signals to this process and
check that Python's handlers run.
"""

from __future__ import annotations

import os
import signal
import time

import pytest

from foiltools import gmsh_session


class _Caught(Exception):
    pass


def _raise_caught(number: int, frame: object) -> None:
    raise _Caught(number)


@pytest.fixture
def test_handlers():
    saved = {number: signal.getsignal(number) for number in (signal.SIGINT, signal.SIGTERM)}
    for number in saved:
        signal.signal(number, _raise_caught)
    yield
    for number, handler in saved.items():
        signal.signal(number, handler)


def _python_handles(number: int) -> bool:
    try:
        os.kill(os.getpid(), number)
        time.sleep(0.2)  # a C handler that exits would have ended the process by now
    except _Caught:
        return True
    return False


@pytest.mark.parametrize("number", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signals_reach_python_during_and_after_a_session(test_handlers, number: int) -> None:
    with gmsh_session("test-signals") as gmsh:
        gmsh.model.geo.addPoint(0.0, 0.0, 0.0)
        assert _python_handles(number)
    assert _python_handles(number)


def test_nested_session_restores_the_outer_options_and_model() -> None:
    with gmsh_session("outer", {"Mesh.Algorithm": 5}) as gmsh:
        with gmsh_session("inner", {"Mesh.Algorithm": 6}):
            assert gmsh.option.getNumber("Mesh.Algorithm") == 6
            assert gmsh.model.getCurrent() == "inner"
        assert gmsh.option.getNumber("Mesh.Algorithm") == 5
        assert gmsh.model.getCurrent() == "outer"
        assert "inner" not in gmsh.model.list()
    assert not gmsh.isInitialized()
