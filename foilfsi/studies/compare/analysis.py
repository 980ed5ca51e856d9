"""The comparison of the 1D beam with the 3D model, drawn from the outcomes by pure functions.

- `compare_structure`: both models under one named load: station and tip values, the twist over
  displacement ratio, their relative differences and the speed-up;
- `compare_fsi`: the alpha sweep of each model, the differences at the angles both models ran (plain
  relative and relative to the sweep's largest 3D response), the bend-twist ratio of each
  (`hydrofoil.fit_bend_twist`) and the speed-ups;
- `compare_case`: the whole `Comparison` of a case, whose `Comparison.as_record` is ``compare.json``.

Signs and frames follow docs/conventions.md: vertical displacement positive up, twist positive
nose-up. Relative differences take the 3D model as the reference: (1D - 3D) / |3D|, nan where the 3D
value is zero. A speed-up is the 3D time over the 1D time.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from coupling.interfaces import StructuralModelKind
from foilfsi.fields import Spanwise
from foilfsi.setup import CaseSetup
from foilfsi.structural_models import StructureResult
from foilfsi.studies.compare.outcomes import (
    MODELS,
    CaseOutcomes,
    FsiOutcome,
    PerModel,
    SectionOutcome,
    StructureOutcome,
)
from foilfsi.studies.compare.settings import CompareSettings
from hydrofoil.bend_twist import BendTwistFit, fit_bend_twist
from hydrofoil.reference_data import PAPER_BEND_TWIST_RATIOS

__all__ = [
    "SCHEMA",
    "Comparison",
    "FsiComparison",
    "FsiRow",
    "FsiSeries",
    "StructureComparison",
    "compare_case",
    "compare_fsi",
    "compare_structure",
    "relative_difference",
    "speedup",
    "worst",
]

SCHEMA = "foilfsi-compare/1"

BEAM, FOIL3D = StructuralModelKind.BEAM, StructuralModelKind.FOIL3D

_SPEEDUP_NOTE = (
    "the panel method is the same for both models and its factorization at each angle is shared; total: the "
    "coupled loops and reference states (the panel method's preparation and the beam-only Archimede solve left "
    "out), which the panel method dominates. structure_solves: the structural solves of the coupled iterations "
    "(and the reference state), each model built once; structure_from_scratch: the same plus building each "
    "model once (1D: section analysis, beam, panel cutting; 3D: mesh, assembly, factorization, IDW/RBF)"
)


def relative_difference(beam: float, foil: float) -> float:
    """(1D - 3D) / |3D|; nan when the 3D value is zero or either is not finite."""
    if not (math.isfinite(beam) and math.isfinite(foil)) or foil == 0.0:
        return math.nan
    return (beam - foil) / abs(foil)


def speedup(foil_time: float, beam_time: float) -> float:
    """The 3D time over the 1D time; nan when the 1D time is not a positive number."""
    return foil_time / beam_time if math.isfinite(beam_time) and beam_time > 0.0 else math.nan


def worst(values: Sequence[float]) -> float:
    """The largest |value| of the finite ones; nan when none is."""
    finite = [abs(v) for v in values if math.isfinite(v)]
    return max(finite) if finite else math.nan


def _ratio_or_nan(numerator: float, denominator: float) -> float:
    return numerator / denominator if denominator else math.nan


# --- structure -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class StructureComparison:
    """Both models under one named load.

    Attributes
    ----------
    load
        The load's name.
    station_y
        The measurement station, m.
    station_vertical_displacement, station_twist_deg
        At the station (mid-chord point on the chord line), m and deg.
    tip_vertical_displacement, tip_twist_deg
        At the tip, m and deg.
    time_s
        One more load on the built model, s (building it excluded).
    n_dofs
        Unknowns of each model.
    spanwise
        Section motions along the span.
    records
        Each model's result.
    """

    load: str
    station_y: float
    station_vertical_displacement: PerModel[float]
    station_twist_deg: PerModel[float]
    tip_vertical_displacement: PerModel[float]
    tip_twist_deg: PerModel[float]
    time_s: PerModel[float]
    n_dofs: PerModel[int]
    spanwise: PerModel[Spanwise]
    records: PerModel[StructureResult]

    @property
    def twist_over_displacement(self) -> PerModel[float]:
        """Station twist over station vertical displacement, deg/m (nan at zero displacement)."""
        return PerModel.of(
            lambda kind: _ratio_or_nan(self.station_twist_deg[kind], self.station_vertical_displacement[kind])
        )

    @property
    def relative_differences(self) -> dict[str, float]:
        """(1D - 3D) / |3D| of each quantity."""
        pairs = {
            "station_vertical_displacement": self.station_vertical_displacement,
            "station_twist": self.station_twist_deg,
            "tip_vertical_displacement": self.tip_vertical_displacement,
            "tip_twist": self.tip_twist_deg,
            "twist_over_displacement": self.twist_over_displacement,
        }
        return {name: relative_difference(pair.beam, pair.foil) for name, pair in pairs.items()}

    @property
    def speedup(self) -> float:
        """3D time over 1D time for one more load."""
        return speedup(self.time_s.foil, self.time_s.beam)

    def as_record(self, *, with_models: bool = True) -> dict[str, Any]:
        """The ``structure.<load>`` entry of compare.json (``spanwise`` and each model's ``records`` with
        ``with_models``).
        """
        record = {
            "station_y_m": self.station_y,
            "values": {
                "station_vertical_displacement_m": self.station_vertical_displacement.as_record(),
                "station_twist_deg": self.station_twist_deg.as_record(),
                "tip_vertical_displacement_m": self.tip_vertical_displacement.as_record(),
                "tip_twist_deg": self.tip_twist_deg.as_record(),
                "twist_over_displacement_deg_per_m": self.twist_over_displacement.as_record(),
                "time_s": self.time_s.as_record(),
                "n_dofs": self.n_dofs.as_record(),
            },
            "relative_difference": self.relative_differences,
            "speedup": self.speedup,
        }
        if with_models:
            record["spanwise"] = self.spanwise.as_record(Spanwise.as_record)
            record["records"] = self.records.as_record(StructureResult.as_record)
        return record


def compare_structure(load: str, outcomes: PerModel[StructureOutcome]) -> StructureComparison:
    """Compare both models' outcomes under one load."""
    results = outcomes.mapped(lambda outcome: outcome.result)
    return StructureComparison(
        load=load,
        station_y=results.foil.station_y,
        station_vertical_displacement=results.mapped(lambda r: r.station_vertical_displacement),
        station_twist_deg=results.mapped(lambda r: r.station_twist_deg),
        tip_vertical_displacement=results.mapped(lambda r: r.tip_displacement[2]),
        tip_twist_deg=results.mapped(lambda r: r.tip_twist_deg),
        time_s=results.mapped(lambda r: r.total_time),
        n_dofs=results.mapped(lambda r: r.n_dofs),
        spanwise=outcomes.mapped(lambda outcome: outcome.spanwise),
        records=results,
    )


# --- FSI -----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FsiSeries:
    """One model's coupled runs over the angles of attack, relative to the no-flow reference state.

    Attributes
    ----------
    alpha_deg
        Angles, deg, ascending.
    vertical_displacement, twist_deg
        Station response relative to the reference state, m and deg.
    cl, archimede_cl
        Lift coefficient, and the rigid foil's on the buoyancy-deformed shape (nan when not computed).
    iterations
        Coupling iterations.
    time_s
        The coupled loop and the reference state, s.
    """

    alpha_deg: tuple[float, ...]
    vertical_displacement: tuple[float, ...]
    twist_deg: tuple[float, ...]
    cl: tuple[float, ...]
    archimede_cl: tuple[float, ...]
    iterations: tuple[int, ...]
    time_s: tuple[float, ...]

    @classmethod
    def of(cls, runs: Mapping[float, FsiOutcome]) -> FsiSeries:
        """The series of a model's runs by angle."""
        ordered = [runs[alpha] for alpha in sorted(runs)]
        archimede = [run.result.archimede_cl for run in ordered]
        return cls(
            alpha_deg=tuple(sorted(runs)),
            vertical_displacement=tuple(run.relative.vertical_displacement for run in ordered),
            twist_deg=tuple(run.relative.twist_deg for run in ordered),
            cl=tuple(run.result.cl for run in ordered),
            archimede_cl=tuple(math.nan if value is None else float(value) for value in archimede),
            iterations=tuple(run.result.iterations for run in ordered),
            time_s=tuple(run.loop_time for run in ordered),
        )

    @property
    def finite_responses(self) -> tuple[np.ndarray, np.ndarray]:
        """The relative station responses (w in m, twist in deg) that are finite, (k,) each."""
        w, twist = np.asarray(self.vertical_displacement, dtype=float), np.asarray(self.twist_deg, dtype=float)
        keep = np.isfinite(w) & np.isfinite(twist)
        return w[keep], twist[keep]

    def bend_twist_fit(self) -> BendTwistFit | None:
        """The bend-twist line of the sweep, or None with fewer than two distinct finite responses."""
        w, twist = self.finite_responses
        if len(w) < 2 or np.ptp(w) == 0.0:
            return None
        return fit_bend_twist(w, twist)

    def as_record(self) -> dict[str, list[Any]]:
        """JSON form: one list per quantity (``converged`` is True for every run: one that does not raises)."""
        return {
            "alpha_deg": list(self.alpha_deg),
            "vertical_displacement_m": list(self.vertical_displacement),
            "twist_deg": list(self.twist_deg),
            "cl": list(self.cl),
            "archimede_cl": list(self.archimede_cl),
            "iterations": list(self.iterations),
            "converged": [True] * len(self.alpha_deg),
            "time_s": list(self.time_s),
        }


@dataclass(frozen=True)
class FsiRow:
    """Both models at one angle of attack.

    Attributes
    ----------
    alpha_deg
        Angle, deg.
    vertical_displacement, twist_deg, cl
        Relative station response (m, deg) and lift coefficient.
    iterations
        Coupling iterations.
    time_s, structure_time_s
        The coupled loop and reference state, and its structural solves alone, s.
    largest_response
        The largest |3D| relative vertical displacement (m) and twist (deg) of the sweep.
    """

    alpha_deg: float
    vertical_displacement: PerModel[float]
    twist_deg: PerModel[float]
    cl: PerModel[float]
    iterations: PerModel[int]
    time_s: PerModel[float]
    structure_time_s: PerModel[float]
    largest_response: tuple[float, float]

    @property
    def relative_differences(self) -> dict[str, float]:
        """(1D - 3D) / |3D| of the station response and C_L."""
        return {
            "vertical_displacement": relative_difference(
                self.vertical_displacement.beam, self.vertical_displacement.foil
            ),
            "twist": relative_difference(self.twist_deg.beam, self.twist_deg.foil),
            "cl": relative_difference(self.cl.beam, self.cl.foil),
        }

    @property
    def differences_over_largest_response(self) -> dict[str, float]:
        """(1D - 3D) / max |3D| over the sweep: near the angle of zero response the plain relative difference
        divides by almost nothing.
        """
        w_scale, twist_scale = self.largest_response
        return {
            "vertical_displacement": _ratio_or_nan(
                self.vertical_displacement.beam - self.vertical_displacement.foil, w_scale
            ),
            "twist": _ratio_or_nan(self.twist_deg.beam - self.twist_deg.foil, twist_scale),
        }

    @property
    def speedup(self) -> float:
        """3D loop time over 1D loop time."""
        return speedup(self.time_s.foil, self.time_s.beam)

    def as_record(self) -> dict[str, Any]:
        """One ``fsi.common_angles`` entry of compare.json."""
        return {
            "alpha_deg": self.alpha_deg,
            "vertical_displacement_m": self.vertical_displacement.as_record(),
            "twist_deg": self.twist_deg.as_record(),
            "cl": self.cl.as_record(),
            "iterations": self.iterations.as_record(),
            "time_s": self.time_s.as_record(),
            "structure_time_s": self.structure_time_s.as_record(),
            "relative_difference": self.relative_differences,
            "speedup": self.speedup,
            "difference_over_largest_response": self.differences_over_largest_response,
        }


@dataclass(frozen=True)
class FsiComparison:
    """Both models' coupled runs over the alpha sweep.

    Attributes
    ----------
    series
        Each model's sweep.
    rows
        The angles both models ran.
    structure_setup_s
        Building each model and its transfers from nothing (of the first common angle's run), s; nan
        without a common angle.
    runs
        Each model's runs, ascending in alpha.
    """

    series: PerModel[FsiSeries]
    rows: tuple[FsiRow, ...]
    structure_setup_s: PerModel[float]
    runs: PerModel[tuple[FsiOutcome, ...]]

    @property
    def fits(self) -> PerModel[BendTwistFit | None]:
        """Each model's bend-twist line over its sweep."""
        return self.series.mapped(FsiSeries.bend_twist_fit)

    @property
    def bend_twist_ratios(self) -> PerModel[float]:
        """Beta of each model, deg/m (nan when the sweep cannot define it)."""
        return self.fits.mapped(lambda fit: math.nan if fit is None else fit.ratio_deg_per_m)

    @property
    def worst_relative_difference(self) -> dict[str, float]:
        """Worst |(1D - 3D) / 3D| over the common angles."""
        keys = ("vertical_displacement", "twist", "cl")
        return {key: worst([row.relative_differences[key] for row in self.rows]) for key in keys}

    @property
    def worst_difference_over_largest_response(self) -> dict[str, float]:
        """Worst |1D - 3D| over the sweep's largest |3D| response."""
        keys = ("vertical_displacement", "twist")
        return {key: worst([row.differences_over_largest_response[key] for row in self.rows]) for key in keys}

    @property
    def speedups(self) -> dict[str, float]:
        """Over the common angles: the loops' total, the structural solves, and those plus the builds."""
        loops = PerModel.of(lambda kind: sum(row.time_s[kind] for row in self.rows))
        solves = PerModel.of(lambda kind: sum(row.structure_time_s[kind] for row in self.rows))
        return {
            "total_common_angles": speedup(loops.foil, loops.beam),
            "structure_solves_common_angles": speedup(solves.foil, solves.beam),
            "structure_from_scratch_common_angles": speedup(
                self.structure_setup_s.foil + solves.foil, self.structure_setup_s.beam + solves.beam
            ),
        }

    def bend_twist_record(self) -> dict[str, Any]:
        """Each model's fit, their relative difference and the paper's Table 4."""
        nan_fit = {"beta_deg_per_m": math.nan, "intercept_deg": math.nan, "r_squared": math.nan}
        fits = self.fits
        betas = self.bend_twist_ratios
        record: dict[str, Any] = {
            kind.value: nan_fit | {"n_points": len(self.series[kind].finite_responses[0])}
            if fit is None
            else fit.as_record()
            for kind, fit in fits
        }
        return record | {
            "relative_difference": relative_difference(betas.beam, betas.foil),
            "paper_deg_per_m": dict(PAPER_BEND_TWIST_RATIOS),
            "paper_ratio_1d_over_3d": PAPER_BEND_TWIST_RATIOS["abaqus_1d"] / PAPER_BEND_TWIST_RATIOS["abaqus_3d"],
        }

    def as_record(self, *, with_runs: bool = True) -> dict[str, Any]:
        """The ``fsi`` entry of compare.json (``records``: every run's ``fsi`` record, with ``with_runs``)."""
        record = {
            "series": self.series.as_record(FsiSeries.as_record),
            "common_angles": [row.as_record() for row in self.rows],
            "bend_twist_ratio": self.bend_twist_record(),
            "worst_relative_difference": self.worst_relative_difference,
            "worst_difference_over_largest_response": self.worst_difference_over_largest_response,
            "speedup": {
                "per_angle": [row.speedup for row in self.rows],
                **self.speedups,
                "structure_setup_s": self.structure_setup_s.as_record(),
                "note": _SPEEDUP_NOTE,
            },
        }
        if with_runs:
            record["records"] = self.runs.as_record(lambda runs: [run.as_record() for run in runs])
        return record


def _fsi_row(pair: PerModel[FsiOutcome], largest: tuple[float, float]) -> FsiRow:
    return FsiRow(
        alpha_deg=pair.beam.alpha_deg,
        vertical_displacement=pair.mapped(lambda run: run.relative.vertical_displacement),
        twist_deg=pair.mapped(lambda run: run.relative.twist_deg),
        cl=pair.mapped(lambda run: run.result.cl),
        iterations=pair.mapped(lambda run: run.result.iterations),
        time_s=pair.mapped(lambda run: run.loop_time),
        structure_time_s=pair.mapped(lambda run: run.timings.structure_only),
        largest_response=largest,
    )


def compare_fsi(runs: PerModel[Mapping[float, FsiOutcome]]) -> FsiComparison:
    """Compare both models' coupled runs (by angle, deg)."""
    common = sorted(set(runs.beam) & set(runs.foil))
    largest = (
        max((abs(runs.foil[alpha].relative.vertical_displacement) for alpha in common), default=math.nan),
        max((abs(runs.foil[alpha].relative.twist_deg) for alpha in common), default=math.nan),
    )
    rows = tuple(_fsi_row(PerModel(runs.beam[alpha], runs.foil[alpha]), largest) for alpha in common)
    setup = PerModel.of(lambda kind: runs[kind][common[0]].timings.structure_setup if common else math.nan)
    return FsiComparison(
        series=runs.mapped(FsiSeries.of),
        rows=rows,
        structure_setup_s=setup,
        runs=runs.mapped(lambda by_alpha: tuple(by_alpha[alpha] for alpha in sorted(by_alpha))),
    )


# --- the case ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Comparison:
    """The 1D beam against the 3D model on one case: ``compare.json`` as typed data.

    Attributes
    ----------
    setup
        The case and its settings (as run: the FSI's panel counts when ``settings.coarse_flow``).
    settings
        What the run computed.
    versions
        Software versions of the run.
    section
        The beam's section stage.
    structure
        One per named load, in the run's order.
    fsi
        The coupled runs.
    compute_wall_time_s
        The run up to this comparison, s.
    """

    setup: CaseSetup
    settings: CompareSettings
    versions: Mapping[str, str]
    section: SectionOutcome
    structure: tuple[StructureComparison, ...]
    fsi: FsiComparison
    compute_wall_time_s: float

    @property
    def worst_structure_difference(self) -> dict[str, float]:
        """Worst |(1D - 3D) / 3D| of the station response over the loads."""
        return {
            key: worst([entry.relative_differences[key] for entry in self.structure])
            for key in ("station_vertical_displacement", "station_twist")
        }

    def summary(self) -> dict[str, Any]:
        """The ``summary`` of compare.json (and of ``foilfsi compare --json``)."""
        speedups = self.fsi.speedups
        betas = self.fsi.bend_twist_ratios
        return {
            "structure_worst_relative_difference": self.worst_structure_difference,
            "fsi_worst_relative_difference": self.fsi.worst_relative_difference,
            "fsi_worst_difference_over_largest_response": self.fsi.worst_difference_over_largest_response,
            "bend_twist_ratio_deg_per_m": {"1d": betas.beam, "3d": betas.foil, "paper": dict(PAPER_BEND_TWIST_RATIOS)},
            "speedup": {
                "structure": {entry.load: entry.speedup for entry in self.structure},
                "fsi_total_common_angles": speedups["total_common_angles"],
                "fsi_structure_solves": speedups["structure_solves_common_angles"],
                "fsi_structure_from_scratch": speedups["structure_from_scratch_common_angles"],
            },
        }

    def figure_records(self) -> dict[str, Any]:
        """The data of every figure (stored in compare.json; the PNGs are drawn from it)."""
        series = self.fsi.series
        condition = {
            "speed_m_s": self.settings.speed,
            "depth_ratio": self.settings.depth_ratio,
            "station_y_m": self.setup.case.station_y,
        }
        station = series.as_record(
            lambda s: {
                "alpha_deg": list(s.alpha_deg),
                "twist_deg": list(s.twist_deg),
                "vertical_displacement_m": list(s.vertical_displacement),
            }
        )
        fits = self.fsi.bend_twist_record()
        bend_twist = {
            kind.value: {
                "vertical_displacement_m": list(series[kind].vertical_displacement),
                "twist_deg": list(series[kind].twist_deg),
                "beta_deg_per_m": fits[kind.value]["beta_deg_per_m"],
                "intercept_deg": fits[kind.value]["intercept_deg"],
            }
            for kind in MODELS
        }
        lift: dict[str, Any] = series.as_record(lambda s: {"alpha_deg": list(s.alpha_deg), "cl": list(s.cl)})
        rigid = [
            (a, c) for a, c in zip(series.beam.alpha_deg, series.beam.archimede_cl, strict=True) if math.isfinite(c)
        ]
        if rigid:  # the paper's "Archimede shaped" foil: rigid, on the beam's buoyancy-deformed shape
            lift["rigid"] = {"alpha_deg": [a for a, _ in rigid], "cl": [c for _, c in rigid]}
        structural = {
            kind.value: {
                "vertical_displacement_m": [entry.station_vertical_displacement[kind] for entry in self.structure],
                "twist_deg": [entry.station_twist_deg[kind] for entry in self.structure],
            }
            for kind in MODELS
        }
        return {
            "figure15_station_response": {**condition, "models": station},
            "figure16_bend_twist": {**condition, "models": bend_twist, "paper": dict(PAPER_BEND_TWIST_RATIOS)},
            "figure18_lift": {**condition, "models": lift},
            "structure_loads": {
                "station_y_m": self.setup.case.station_y,
                "loads": [entry.load for entry in self.structure],
                "models": structural,
            },
        }

    def as_record(self) -> dict[str, Any]:
        """``compare.json`` (the run adds ``files`` and ``wall_time_s``)."""
        from foilfsi.provenance import case_record, settings_record

        return {
            "schema": SCHEMA,
            "case": case_record(self.setup.case),
            "inputs": self.settings.as_record() | {"station_y_m": self.setup.case.station_y},
            "settings": settings_record(self.setup) | {"fem3d_level_used": self.settings.fem3d_level.value},
            "versions": dict(self.versions),
            "section": self.section.as_record(),
            "structure": {entry.load: entry.as_record() for entry in self.structure},
            "fsi": self.fsi.as_record(),
            "summary": self.summary(),
            "figures": self.figure_records(),
            "compute_wall_time_s": self.compute_wall_time_s,
        }


def compare_case(
    setup: CaseSetup,
    settings: CompareSettings,
    outcomes: CaseOutcomes,
    *,
    versions: Mapping[str, str],
    compute_wall_time_s: float,
) -> Comparison:
    """The comparison of one case's outcomes."""
    return Comparison(
        setup=setup,
        settings=settings,
        versions=versions,
        section=outcomes.section,
        structure=tuple(compare_structure(load, pair) for load, pair in outcomes.structure.items()),
        fsi=compare_fsi(outcomes.fsi),
        compute_wall_time_s=compute_wall_time_s,
    )
