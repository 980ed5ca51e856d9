"""What a sweep is: the grid of angles, speeds, depths and lay-up angles, and its independent cases.

A `Sweep` is the product of its value lists; `sweep_cases` expands it into `SweepCase` items, each a
complete, self-contained set of inputs with a stable name (the same parameters always give the same
name, so a rerun finds its earlier results) and `case_key`, a SHA-256 of everything that determines the
result (the case with all its settings, the parameters, the model and the case function), so a
changed case is never taken for a finished one.

The lay-up angle is the angle of the skin's unidirectional plies: every ply of the skin made of the
skin's most anisotropic material (largest E1/E2; the UD glass of the seed paper's foil, -30 deg). The
case of each lay-up angle is a modified copy of the sweep's case (`with_layup_angle`).
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import math
import re
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from coupling.interfaces import StructuralModelKind
from foilfsi.setup import CaseSetup
from foiltools.errors import InputError
from hydrofoil.case import Case
from hydrofoil.flow import FlowCondition
from hydrofoil.laminates import Laminate, Ply

__all__ = [
    "KEY_SCHEME",
    "MAX_CASES",
    "MAX_VALUES",
    "Sweep",
    "SweepCase",
    "canonical_form",
    "case_key",
    "default_sweep",
    "function_identifier",
    "parse_values",
    "sweep_cases",
    "unidirectional_plies",
    "with_layup_angle",
]

# Part of every case key: bump it when the meaning of a stored result changes, so old results rerun.
KEY_SCHEME = "foilfsi-sweep-case/2"  # 2: the case and its solver settings are separate objects

ALPHA_RANGE_DEG = (-30.0, 30.0)  # the range FlowCondition accepts
SPEED_RANGE_M_S = (0.0, 50.0)
LAYUP_RANGE_DEG = (-90.0, 90.0)
# A:B:STEP ranges include B when it lies within this fraction of a step (round-off of the steps).
_RANGE_END_TOLERANCE = 1e-9
#: most values of one swept parameter (`parse_values`)
MAX_VALUES = 10_000
#: The most cases one sweep may hold (its manifest and summary table list every one).
MAX_CASES = 100_000


def _number_label(value: float) -> str:
    """A short, exact-enough label for a parameter value (10 significant digits)."""
    text = f"{value:.10g}"
    return "0" if text == "-0" else text


@dataclass(frozen=True)
class SweepCase:
    """One independent case of a sweep: everything its case function needs.

    Attributes
    ----------
    index
        Position in the sweep's order (lay-up angle, speed, depth ratio, angle of attack).
    name
        Stable identifier, also the stem of its result files, e.g. ``1d_U0.8_hc2.76_a+4``
        (``..._ply-30`` appended when lay-up angles are swept).
    model
        Structural model.
    speed
        Free-stream speed, m/s.
    alpha_deg
        Angle of attack, deg.
    depth_ratio
        Depth of the mid-chord axis over the chord, h/c.
    layup_angle_deg
        Angle of the skin's UD plies, deg, or None for the case's own lay-up.
    setup
        The case and its settings to run (for a lay-up angle, the modified copy).
    """

    index: int
    name: str
    model: StructuralModelKind
    speed: float
    alpha_deg: float
    depth_ratio: float
    layup_angle_deg: float | None
    setup: CaseSetup

    @property
    def case(self) -> Case:
        """The physical case."""
        return self.setup.case

    @property
    def condition(self) -> FlowCondition:
        """The flow condition (speed, angle, depth h = depth_ratio * chord)."""
        return self.case.conditions.condition(self.case.foil.chord, self.speed, self.alpha_deg, self.depth_ratio)

    def parameters(self) -> dict[str, Any]:
        """The swept parameters as a JSON-able dict (SI units, degrees in ``_deg`` keys)."""
        return {
            "model": self.model.value,
            "speed_m_s": self.speed,
            "depth_ratio": self.depth_ratio,
            "alpha_deg": self.alpha_deg,
            "layup_angle_deg": self.layup_angle_deg,
        }


@dataclass(frozen=True)
class Sweep:
    """A sweep: every combination of the value lists, run with one structural model.

    Attributes
    ----------
    setup
        The base case and its solver settings.
    alphas_deg, speeds, depth_ratios
        Angles of attack (deg), speeds (m/s) and depth ratios h/c.
    model
        Structural model of every case.
    layup_angles_deg
        Angles of the skin's UD plies (deg), or None to keep the case's own lay-up.
    out_dir
        Output folder: per-case results in ``cases/``, the summary and figures at the top.
    """

    setup: CaseSetup
    alphas_deg: tuple[float, ...]
    speeds: tuple[float, ...]
    depth_ratios: tuple[float, ...]
    model: StructuralModelKind = StructuralModelKind.BEAM
    layup_angles_deg: tuple[float, ...] | None = None
    out_dir: Path = Path("sweep")

    def __post_init__(self) -> None:
        object.__setattr__(self, "out_dir", Path(self.out_dir))
        if not isinstance(self.model, StructuralModelKind):
            raise InputError(
                "sweep.model", f"expected a StructuralModelKind ({', '.join(m.value for m in StructuralModelKind)})"
            )
        chord = self.setup.case.foil.chord
        half_thickness_ratio = 0.5 * self.setup.case.foil.section.thickness
        checks: tuple[tuple[str, tuple[float, ...] | None, float, float, bool], ...] = (
            ("sweep.alphas_deg", self.alphas_deg, *ALPHA_RANGE_DEG, False),
            ("sweep.speeds", self.speeds, *SPEED_RANGE_M_S, True),
            ("sweep.depth_ratios", self.depth_ratios, half_thickness_ratio, 1.0e4 / chord, True),
            ("sweep.layup_angles_deg", self.layup_angles_deg, *LAYUP_RANGE_DEG, False),
        )
        for field, values, low, high, exclusive in checks:
            if values is None:
                continue
            values = tuple(float(v) for v in values)
            object.__setattr__(self, field.split(".")[1], values)
            _check_values(field, values, low, high, exclusive)
        if self.size > MAX_CASES:
            raise InputError(
                "sweep",
                f"the grid of angles x speeds x depths x lay-ups gives {self.size} cases; expected at most {MAX_CASES}",
            )

    @property
    def size(self) -> int:
        """Number of cases."""
        layups = 1 if self.layup_angles_deg is None else len(self.layup_angles_deg)
        return layups * len(self.speeds) * len(self.depth_ratios) * len(self.alphas_deg)

    def description(self) -> dict[str, Any]:
        """The definition as a JSON-able dict (for ``sweep.json``)."""
        return {
            "case": self.setup.case.name,
            "case_source": self.setup.case.source,
            "model": self.model.value,
            "alphas_deg": list(self.alphas_deg),
            "speeds_m_s": list(self.speeds),
            "depth_ratios": list(self.depth_ratios),
            "layup_angles_deg": None if self.layup_angles_deg is None else list(self.layup_angles_deg),
            "n_cases": self.size,
        }


def _check_values(field: str, values: Sequence[float], low: float, high: float, exclusive_low: bool) -> None:
    if not values:
        raise InputError(field, "expected at least one value")
    for value in values:
        below = value <= low if exclusive_low else value < low
        if not math.isfinite(value) or below or value > high:
            bracket = "(" if exclusive_low else "["
            raise InputError(field, f"expected values in {bracket}{low:g}, {high:g}], got {value:g}")
    labels = [_number_label(v) for v in values]
    repeated = sorted({label for label in labels if labels.count(label) > 1})
    if repeated:
        raise InputError(field, f"repeated value {repeated[0]}")


def default_sweep(
    setup: CaseSetup, out_dir: Path | str = "sweep", model: StructuralModelKind = StructuralModelKind.BEAM
) -> Sweep:
    """The case's own test matrix (the seed paper: 9 angles x 2 speeds x 4 depths)."""
    conditions = setup.case.conditions
    return Sweep(
        setup=setup,
        alphas_deg=conditions.alphas_deg,
        speeds=conditions.speeds,
        depth_ratios=conditions.depth_ratios,
        model=model,
        out_dir=Path(out_dir),
    )


# --- lay-up -----------------------------------------------------------------------------------------


def _anisotropy(ply: Ply) -> float:
    return ply.material.e1 / ply.material.e2


def unidirectional_plies(case: Case) -> dict[str, tuple[int, ...]]:
    """Indices of the UD plies in each skin laminate (by laminate name).

    The UD plies are those made of the skin's most anisotropic material (largest E1/E2 over all the
    skin's plies). Laminates of the skin without such a ply are omitted.

    Raises
    ------
    InputError
        When every ply of the skin is quasi-isotropic in its plane (E1/E2 within 1 %): there is no
        fibre direction to sweep.
    """
    laminates = {region.laminate.name: region.laminate for region in case.skin.regions}
    plies = [ply for laminate in laminates.values() for ply in laminate.plies]
    largest = max(_anisotropy(ply) for ply in plies)
    if largest < 1.01:
        raise InputError(
            "--layup-angle",
            f"the skin of case {case.name!r} has no unidirectional ply (largest E1/E2 = {largest:.3g}); "
            "nothing to rotate",
        )
    selected = {}
    for name, laminate in laminates.items():
        indices = tuple(i for i, ply in enumerate(laminate.plies) if _anisotropy(ply) >= largest * (1 - 1e-12))
        if indices:
            selected[name] = indices
    return selected


def with_layup_angle(case: Case, angle_deg: float) -> Case:
    """A copy of the case whose skin UD plies (`unidirectional_plies`) have the given angle (deg).

    The angle follows the case's angle reference (planform for the seed paper's foil, docs/conventions.md).
    Only the skin laminates change; the case keeps its name, the description says what changed.
    """
    selected = unidirectional_plies(case)

    def rotated(laminate: Laminate) -> Laminate:
        indices = selected.get(laminate.name, ())
        plies = tuple(
            dataclasses.replace(ply, angle_deg=float(angle_deg)) if i in indices else ply
            for i, ply in enumerate(laminate.plies)
        )
        return dataclasses.replace(laminate, plies=plies)

    regions = tuple(dataclasses.replace(region, laminate=rotated(region.laminate)) for region in case.skin.regions)
    laminates = {name: (rotated(lam) if name in selected else lam) for name, lam in case.laminates.items()}
    return case.replaced(
        skin=dataclasses.replace(case.skin, regions=regions),
        laminates=laminates,
        description=f"{case.description} [UD plies at {_number_label(angle_deg)} deg]",
    )


# --- cases ------------------------------------------------------------------------------------------


def sweep_cases(sweep: Sweep) -> tuple[SweepCase, ...]:
    """The independent cases, in the order lay-up angle, speed, depth ratio, angle of attack."""
    layups: tuple[float | None, ...] = (None,) if sweep.layup_angles_deg is None else sweep.layup_angles_deg
    cases: list[SweepCase] = []
    for layup in layups:
        setup = sweep.setup if layup is None else sweep.setup.replaced(case=with_layup_angle(sweep.setup.case, layup))
        for speed in sweep.speeds:
            for depth_ratio in sweep.depth_ratios:
                for alpha in sweep.alphas_deg:
                    name = (
                        f"{sweep.model.value}_U{_number_label(speed)}_hc{_number_label(depth_ratio)}"
                        f"_a{'+' if alpha >= 0 else ''}{_number_label(alpha)}"
                    )
                    if layup is not None:
                        name += f"_ply{'+' if layup >= 0 else ''}{_number_label(layup)}"
                    cases.append(SweepCase(len(cases), name, sweep.model, speed, alpha, depth_ratio, layup, setup))
    return tuple(cases)


# --- keys -------------------------------------------------------------------------------------------


def canonical_form(value: Any) -> Any:
    """A JSON-able form of a value that is equal exactly when the values are.

    Dataclasses become ``{"type": qualified name, field: ...}``; mappings are sorted by key; enums
    give their value; arrays and tuples become lists; floats keep every bit (JSON writes repr).
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = {field.name: canonical_form(getattr(value, field.name)) for field in dataclasses.fields(value)}
        return {"type": f"{type(value).__module__}.{type(value).__qualname__}", **fields}
    if isinstance(value, enum.Enum):
        return canonical_form(value.value)
    if isinstance(value, Mapping):
        return {str(key): canonical_form(value[key]) for key in sorted(value, key=str)}
    if isinstance(value, np.ndarray):
        return [canonical_form(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [canonical_form(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TypeError(f"cannot form a case key from a {type(value).__name__}")


def function_identifier(function: Callable[..., Any]) -> str:
    """``module:qualified_name`` of a case function (part of the case key)."""
    module = getattr(function, "__module__", None)
    qualname = getattr(function, "__qualname__", None)
    if not module or not qualname or "<" in qualname:
        raise InputError("case function", f"expected a module-level function, got {function!r}")
    return f"{module}:{qualname}"


def case_key(sweep_case: SweepCase, function: Callable[..., Any]) -> str:
    """SHA-256 (hex) of everything that determines a case's result.

    It covers the case with all its settings (its ``source`` label aside: the same content from
    another path is the same case), the swept parameters, the model, the case function and
    `KEY_SCHEME`. The case's position and name are not part of it.
    """
    content = {
        "scheme": KEY_SCHEME,
        "function": function_identifier(function),
        "parameters": sweep_case.parameters(),
        "case": canonical_form(sweep_case.setup.replaced(case=dataclasses.replace(sweep_case.case, source=""))),
    }
    text = json.dumps(content, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# --- parsing value lists ------------------------------------------------------------------------------

_RANGE = re.compile(r"^\s*([^:]+):([^:]+):([^:]+)\s*$")


def _parse_number(text: str, option: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(option, f"expected a number, got {text.strip()!r}") from None
    if not math.isfinite(value):
        raise InputError(option, f"expected a finite number, got {text.strip()!r}")
    return value


def parse_values(
    text: str,
    option: str,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    exclusive_minimum: bool = False,
    unit: str = "",
    max_count: int = MAX_VALUES,
    count_reason: str = "",
) -> tuple[float, ...]:
    """Parse ``A,B,C`` or ``START:STOP:STEP`` (STOP included when the steps reach it).

    Parameters
    ----------
    text
        The option's value, e.g. ``"-4:4:1"`` or ``"0.8,1.2"``.
    option
        The option's name for messages, e.g. ``"--alpha"``.
    minimum, maximum, exclusive_minimum, unit
        Admissible range of every value.
    max_count
        Most values accepted (a range is counted before any value is made).
    count_reason
        Why there is that limit, for the message.

    Raises
    ------
    InputError
        Naming the option: not a number, an empty list, a step of the wrong sign, more than
        ``max_count`` values, a repeated value or a value out of range.
    """
    reason = f" ({count_reason})" if count_reason else ""
    match = _RANGE.match(text)
    if match:
        start, stop, step = (_parse_number(part, option) for part in match.groups())
        if step == 0 or (stop - start) * step < 0:
            raise InputError(
                option, f"in START:STOP:STEP the step must go from {start:g} toward {stop:g}, got {step:g}"
            )
        steps = (stop - start) / step  # may overflow to infinity for a tiny step
        if not math.isfinite(steps):
            raise InputError(
                option,
                f"the range {text.strip()} has a step too small to count its values; expected at most "
                f"{max_count} values{reason}",
            )
        if steps + 1 > max_count:
            counted = math.floor(steps + _RANGE_END_TOLERANCE) + 1
            raise InputError(
                option, f"the range {text.strip()} gives {counted} values; expected at most {max_count}{reason}"
            )
        count = math.floor(steps + _RANGE_END_TOLERANCE) + 1
        # Rounded to 12 significant digits so that e.g. 0.1 steps give 0.3, not 0.30000000000000004.
        values = tuple(float(f"{start + i * step:.12g}") for i in range(count))
    elif ":" in text:
        raise InputError(option, f"expected a list A,B,C or a range START:STOP:STEP, got {text!r}")
    else:
        parts = [part for part in text.split(",")]
        if not text.strip() or any(not part.strip() for part in parts):
            raise InputError(option, f"expected a comma-separated list of numbers, got {text!r}")
        if len(parts) > max_count:
            raise InputError(option, f"the list gives {len(parts)} values; expected at most {max_count}{reason}")
        values = tuple(_parse_number(part, option) for part in parts)
    unit_text = f" {unit}" if unit else ""
    for value in values:
        if minimum is not None and (value <= minimum if exclusive_minimum else value < minimum):
            relation = ">" if exclusive_minimum else ">="
            raise InputError(option, f"expected values {relation} {minimum:g}{unit_text}, got {value:g}")
        if maximum is not None and value > maximum:
            raise InputError(option, f"expected values <= {maximum:g}{unit_text}, got {value:g}")
    counts = Counter(_number_label(v) for v in values)
    repeated = [label for label, times in counts.items() if times > 1]
    if repeated:
        raise InputError(option, f"repeated value {repeated[0]}")
    return values
