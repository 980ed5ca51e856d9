"""Named structural load cases shared by the 1D and 3D models (docs/conventions.md).

``reference``
    Gravity and buoyancy at the case's validation depth, no flow: the no-flow shape.
``tip-force:FZ[@XC]``
    A vertical force FZ (N, positive up) on the tip section, through the chordwise position XC (a
    fraction of the chord from the leading edge, default 0.25), spread over the tip section as a rigid
    load.
``tip-torque:MY``
    A torque MY (N m) on the tip section about the spanwise axis, nose-up positive.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from foiltools.errors import InputError

__all__ = ["LoadCase", "LoadKind", "parse_load"]


class LoadKind(enum.Enum):
    """The kinds of named load cases."""

    REFERENCE = "reference"
    TIP_FORCE = "tip-force"
    TIP_TORQUE = "tip-torque"


@dataclass(frozen=True)
class LoadCase:
    """A named load case.

    Attributes
    ----------
    kind
        Which load.
    magnitude
        N for a tip force, N m for a tip torque, unused (0) for the reference load.
    chord_fraction
        Chordwise position x/c of a tip force's line of action.
    """

    kind: LoadKind
    magnitude: float = 0.0
    chord_fraction: float = 0.25

    @property
    def name(self) -> str:
        """The spelling accepted by `parse_load`."""
        if self.kind is LoadKind.REFERENCE:
            return "reference"
        if self.kind is LoadKind.TIP_TORQUE:
            return f"tip-torque:{self.magnitude:g}"
        return f"tip-force:{self.magnitude:g}@{self.chord_fraction:g}"


def parse_load(text: str) -> LoadCase:
    """Parse ``reference``, ``tip-force:FZ[@XC]`` or ``tip-torque:MY``.

    Raises
    ------
    InputError
        Naming ``--load`` and the accepted forms.
    """
    forms = "expected 'reference', 'tip-force:FZ[@XC]' (N, x/c in [0, 1]) or 'tip-torque:MY' (N m)"
    spec = text.strip().lower()
    if spec == "reference":
        return LoadCase(LoadKind.REFERENCE)
    kind_text, _, value_text = spec.partition(":")
    try:
        kind = LoadKind(kind_text)
    except ValueError:
        raise InputError("--load", f"{forms}, got {text!r}") from None
    if kind is LoadKind.REFERENCE or not value_text:
        raise InputError("--load", f"{forms}, got {text!r}")
    magnitude_text, _, position_text = value_text.partition("@")
    if kind is LoadKind.TIP_TORQUE and position_text:
        raise InputError("--load", f"a tip torque takes no '@XC' position; {forms}, got {text!r}")
    try:
        magnitude = float(magnitude_text)
        position = float(position_text) if position_text else 0.25
    except ValueError:
        raise InputError("--load", f"{forms}, got {text!r}") from None
    if not (math.isfinite(magnitude) and abs(magnitude) <= 1.0e6):
        raise InputError("--load", f"expected a magnitude with |value| <= 1e6, got {magnitude_text!r}")
    if not (0.0 <= position <= 1.0):
        raise InputError("--load", f"expected the chordwise position XC in [0, 1], got {position_text!r}")
    return LoadCase(kind, magnitude, position)
