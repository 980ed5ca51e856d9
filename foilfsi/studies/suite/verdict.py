"""Whether the beam is good enough on a case: the differences a verdict rests on, and the verdict.

A plain relative difference (1D - 3D) / |3D| explodes where a response is nearly zero (the twist of an
uncoupled lay-up under its buoyancy), so each station quantity q (vertical displacement, twist) is
compared against the case's scale S_q, the largest |3D| value of q over the named loads:

- structure: |q_1D - q_3D| / S_q under each load (the error as a fraction of the largest response);
- FSI: |q_1D - q_3D| / max(|q_3D|, SIGNIFICANT S_q, floor_q), a relative difference at the operating
  condition, floored where the FSI response is below SIGNIFICANT (10 %) of the scale or below
  `ABSOLUTE_FLOORS` (0.1 deg of twist, 0.5 mm);
- the FSI C_L by its plain relative difference (it sees the absolute shape, the buoyancy twist included).

The verdict: ``good`` when the worst of them is within `GOOD_ENOUGH` (6 %, the agreement the 3D
model's acceptance asks of the structural models alone), ``marginal`` within `MARGINAL` (10 %), else
``not good enough``, naming the quantity and the load where the beam departs from the 3D model.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from foilfsi.studies.compare.analysis import FsiComparison, StructureComparison

__all__ = ["ABSOLUTE_FLOORS", "GOOD_ENOUGH", "MARGINAL", "SIGNIFICANT", "Agreement", "Verdict", "agreement", "verdict"]

GOOD_ENOUGH = 0.06
MARGINAL = 0.10
SIGNIFICANT = 0.10
# Smallest FSI differences that matter: a twist error of 0.1 deg is 2.5 % of the 4 deg incidence (about
# the 2 % C_L agreement the coupling asks of the two models); 0.5 mm is 0.04 % of the span.
ABSOLUTE_FLOORS: Mapping[str, float] = {"vertical_displacement": 0.5e-3, "twist": 0.1}
QUANTITIES = ("vertical_displacement", "twist")


def _station_values(entry: StructureComparison, quantity: str) -> tuple[float, float]:
    pair = entry.station_vertical_displacement if quantity == "vertical_displacement" else entry.station_twist_deg
    return pair.beam, pair.foil


def _fsi_values(row: Any, quantity: str) -> tuple[float, float]:
    pair = row.vertical_displacement if quantity == "vertical_displacement" else row.twist_deg
    return pair.beam, pair.foil


@dataclass(frozen=True)
class Agreement:
    """The differences of one case the verdict rests on (module docstring).

    Attributes
    ----------
    structure
        Per quantity, the worst |q_1D - q_3D| / S_q over the loads and the load where it is.
    fsi
        Per quantity, the worst floored relative FSI difference (nan without FSI runs).
    scale
        S_q per quantity (m, deg).
    """

    structure: Mapping[str, tuple[float, str]]
    fsi: Mapping[str, float]
    scale: Mapping[str, float]

    def as_record(self) -> dict[str, Any]:
        """``{"structure": {q: [worst, load]}, "fsi": {q: worst}, "scale": {q: S_q}}``."""
        return {
            "structure": {name: list(value) for name, value in self.structure.items()},
            "fsi": dict(self.fsi),
            "scale": dict(self.scale),
        }


def _worst_structure(structure: Sequence[StructureComparison], quantity: str, scale: float) -> tuple[float, str]:
    best = (math.nan, "")
    if not scale > 0:
        return best
    for entry in structure:
        beam, foil = _station_values(entry, quantity)
        value = abs(beam - foil) / scale
        if math.isfinite(value) and not value <= best[0]:
            best = (value, entry.load)
    return best


def _worst_fsi(fsi: FsiComparison | None, quantity: str, scale: float) -> float:
    floor = max(SIGNIFICANT * scale if math.isfinite(scale) else 0.0, ABSOLUTE_FLOORS[quantity])
    values = []
    for row in fsi.rows if fsi is not None else ():
        beam, foil = _fsi_values(row, quantity)
        denominator = max(abs(foil), floor)
        if denominator > 0:
            values.append(abs(beam - foil) / denominator)
    return max(values) if values else math.nan


def agreement(structure: Sequence[StructureComparison], fsi: FsiComparison | None) -> Agreement:
    """The differences of one case (module docstring)."""
    scale = {
        quantity: max((abs(_station_values(entry, quantity)[1]) for entry in structure), default=math.nan)
        for quantity in QUANTITIES
    }
    return Agreement(
        structure={quantity: _worst_structure(structure, quantity, scale[quantity]) for quantity in QUANTITIES},
        fsi={quantity: _worst_fsi(fsi, quantity, scale[quantity]) for quantity in QUANTITIES},
        scale=scale,
    )


@dataclass(frozen=True)
class Verdict:
    """How well the beam reproduces the 3D model on one case.

    Attributes
    ----------
    label
        ``good``, ``marginal``, ``not good enough`` or ``not compared``.
    worst_difference
        The worst of the measures (nan when not compared).
    worst_at
        Where it is, in words.
    measures
        The measures.
    """

    label: str
    worst_difference: float
    worst_at: str
    measures: Agreement

    def as_record(self) -> dict[str, Any]:
        """``verdict``, ``worst_difference``, ``worst_at``, ``measures``."""
        return {
            "verdict": self.label,
            "worst_difference": self.worst_difference,
            "worst_at": self.worst_at,
            "measures": self.measures.as_record(),
        }


def verdict(structure: Sequence[StructureComparison], fsi: FsiComparison | None) -> Verdict:
    """Classify one case from its `agreement` and the FSI C_L's relative difference."""
    measures = agreement(structure, fsi)
    worst_value, worst_where = -1.0, ""
    for name, (value, load) in measures.structure.items():
        if math.isfinite(value) and value > worst_value:
            worst_value, worst_where = value, f"station {name.replace('_', ' ')} under {load}"
    for name, value in measures.fsi.items():
        if math.isfinite(value) and value > worst_value:
            worst_value, worst_where = value, f"FSI station {name.replace('_', ' ')}"
    lift = fsi.worst_relative_difference["cl"] if fsi is not None else math.nan
    if math.isfinite(lift) and lift > worst_value:
        worst_value, worst_where = lift, "FSI C_L"
    if not worst_where:
        return Verdict("not compared", math.nan, "", measures)
    label = "good" if worst_value <= GOOD_ENOUGH else "marginal" if worst_value <= MARGINAL else "not good enough"
    return Verdict(label, worst_value, worst_where, measures)
