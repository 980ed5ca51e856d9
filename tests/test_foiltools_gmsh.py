"""`foiltools.gmsh_session`: gmsh leaves the process's signal handlers, options and models as they were.

gmsh's Python wrapper (interruptible=True, its default) sets SIGINT to the default action for good, and
the gmsh library installs its own SIGTERM handler, which exits at once: after a mesh, Ctrl-C and
SIGTERM would kill the process with no clean-up. These tests raise the signals in this process's main
thread and check that Python's handlers run.

`signal.raise_signal` delivers the signal to the calling (main) thread before it returns, so Python's
handler runs at the next bytecode, and a C handler that exits ends the process at once: the outcome
does not depend on timing (a signal sent with os.kill may land on one of gmsh's threads and wait).
"""

from __future__ import annotations

import signal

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
        signal.raise_signal(number)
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
