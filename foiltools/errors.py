"""Exceptions shared by every foilfsi package.

`InputError` is raised for anything a user can fix (case files, geometry, materials, meshes, command-line
arguments); its message names the field and the expected range. `ConvergenceError` carries the iteration
history of a solver that did not converge, so a caller can write it out.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["ConvergenceError", "FoilfsiError", "InputError"]


class FoilfsiError(Exception):
    """Base class of the errors raised on purpose by foilfsi."""


class InputError(FoilfsiError, ValueError):
    """Bad input: the message names the field and what was expected.

    Parameters
    ----------
    field
        Dotted name of the offending field, e.g. ``"geometry.chord_m"``.
    message
        What was expected and what was found.
    """

    def __init__(self, field: str, message: str) -> None:
        self.field = field
        self.detail = message
        super().__init__(f"{field}: {message}" if field else message)


class ConvergenceError(FoilfsiError, RuntimeError):
    """A nonlinear or coupled solve did not converge.

    Parameters
    ----------
    message
        What failed to converge and the criterion.
    history
        One record per iteration (dicts of plain numbers), as it was when the solver stopped.
    """

    def __init__(self, message: str, history: Sequence[dict[str, Any]] = ()) -> None:
        self.history = list(history)
        super().__init__(message)
