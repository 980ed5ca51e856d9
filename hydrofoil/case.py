"""Case files: the foil, its lay-up, the water, the test conditions and the measurement station.

A case is a TOML document (schema in ``cases/ifremer-naca0015.toml``, the embedded default case holding
the seed paper's Tables 1-3 and test conditions). `load_case` accepts the name of an embedded case or a
path; every problem in the document raises `InputError` naming the key and the expected range.

A `Case` is the physical object only. The same file also holds each solver's settings (the
``[mesh.*]``, ``[beam]`` and ``[coupling]`` tables); the solver packages own those settings and their
readers, and the application reads them together with the case (`foilfsi.setup.load_setup`).
`parse_case` passes over those tables, `read_case` reads the physical tables of a document and leaves
the rest to its caller. `case_document` writes a `Case` back as the document `parse_case` reads
(``parse_case(case_document(case), case.source) == case``); `foilfsi.setup.dump_setup` turns it, with
the solver tables, into TOML text.
"""

from __future__ import annotations

import dataclasses
import enum
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from foiltools.schema import TableReader
from hydrofoil.flow import FlowCondition, Water
from hydrofoil.geometry import Foil, Profile, naca_profile
from hydrofoil.laminates import AngleReference, Laminate, Ply
from hydrofoil.materials import OrthotropicMaterial, isotropic_material, transversely_isotropic_material

__all__ = [
    "DEFAULT_CASE",
    "SOLVER_TABLES",
    "Case",
    "ConditionMatrix",
    "Skin",
    "SkinRegion",
    "Surface",
    "case_document",
    "embedded_case_names",
    "load_case",
    "parse_case",
    "read_case",
    "read_case_document",
]

DEFAULT_CASE = "ifremer-naca0015"
#: The top-level tables of a case file that hold solver settings, read by the application.
SOLVER_TABLES = ("mesh", "beam", "coupling")


class Surface(enum.Enum):
    """Which side of the section a skin region covers."""

    UPPER = "upper"
    LOWER = "lower"
    BOTH = "both"


@dataclass(frozen=True)
class SkinRegion:
    """A part of the contour with one laminate.

    A contour point belongs to the region when it lies on ``surface`` and its chordwise position x/c
    is in ``x_c_range`` (closed interval), or, when ``arc_range`` is given instead, when its arc-length
    fraction (0 at the trailing edge, increasing over the upper surface to the leading edge and back
    along the lower surface to 1) is in that range.
    """

    laminate: Laminate
    surface: Surface = Surface.BOTH
    x_c_range: tuple[float, float] = (0.0, 1.0)
    arc_range: tuple[float, float] | None = None

    def contains(
        self, x_over_c: FloatArray, on_upper: NDArray[np.bool_], arc_fraction: FloatArray
    ) -> NDArray[np.bool_]:
        """Membership of contour points (all arrays (n,))."""
        if self.arc_range is not None:
            return (arc_fraction >= self.arc_range[0]) & (arc_fraction <= self.arc_range[1])
        inside = (x_over_c >= self.x_c_range[0] - 1e-12) & (x_over_c <= self.x_c_range[1] + 1e-12)
        if self.surface is Surface.UPPER:
            return inside & on_upper
        if self.surface is Surface.LOWER:
            return inside & ~on_upper
        return inside


@dataclass(frozen=True)
class Skin:
    """The laminated skin: regions (the first one that contains a point wins) and the angle reference."""

    regions: tuple[SkinRegion, ...]
    angle_reference: AngleReference = AngleReference.PLANFORM

    def region_indices(self, x_over_c: ArrayLike, on_upper: ArrayLike, arc_fraction: ArrayLike) -> NDArray[np.int64]:
        """Index of the region of each contour point (n,), -1 where no region covers it."""
        x = np.asarray(x_over_c, dtype=float)
        upper = np.asarray(on_upper, dtype=bool)
        arc = np.asarray(arc_fraction, dtype=float)
        index = np.full(x.shape, -1, dtype=np.int64)
        for i, region in enumerate(self.regions):
            index[(index < 0) & region.contains(x, upper, arc)] = i
        return index

    def classify(self, profile: Profile) -> NDArray[np.int64]:
        """Region index of each contour segment (n,) of a profile (segment i from point i to i + 1)."""
        points = profile.points
        mid = profile.segment_midpoints()
        x_min, chord = points[:, 0].min(), profile.chord
        lengths = np.linalg.norm(np.roll(points, -1, axis=0) - points, axis=1)
        arc = (np.cumsum(lengths) - 0.5 * lengths) / lengths.sum()
        on_upper = np.arange(len(points)) < profile.leading_edge_index
        return self.region_indices((mid[:, 0] - x_min) / chord, on_upper, arc)

    @property
    def thickness(self) -> float:
        """Largest laminate thickness over the regions, m."""
        return max(region.laminate.thickness for region in self.regions)


@dataclass(frozen=True)
class ConditionMatrix:
    """The test matrix: every combination of speed and depth ratio, over the angles of attack."""

    speeds: tuple[float, ...]
    depth_ratios: tuple[float, ...]
    alphas_deg: tuple[float, ...]
    validation_speed: float
    validation_depth_ratio: float

    def condition(self, chord: float, speed: float, alpha_deg: float, depth_ratio: float) -> FlowCondition:
        """The flow condition at a speed (m/s), angle (deg) and depth ratio h/c."""
        return FlowCondition(speed=speed, alpha_deg=alpha_deg, depth=depth_ratio * chord)

    def validation_conditions(self, chord: float) -> list[FlowCondition]:
        """The paper's validation sweep (§4.3): every angle at the validation speed and depth."""
        return [self.condition(chord, self.validation_speed, a, self.validation_depth_ratio) for a in self.alphas_deg]


@dataclass(frozen=True)
class Case:
    """A complete, validated case.

    Attributes
    ----------
    name, description
        Labels.
    foil
        Geometry.
    materials, laminates
        Named materials and laminates of the document.
    skin
        Skin regions and the ply-angle reference.
    core
        Core material filling the inside of the skin, or None for a hollow section.
    water
        Fluid and gravity.
    conditions
        Test matrix.
    station_y
        Span station of the measurements (laser sheet), m from the clamp.
    source
        Where the case came from (embedded name or file path).
    """

    name: str
    description: str
    foil: Foil
    materials: Mapping[str, OrthotropicMaterial]
    laminates: Mapping[str, Laminate]
    skin: Skin
    core: OrthotropicMaterial | None
    water: Water
    conditions: ConditionMatrix
    station_y: float
    source: str = ""

    def profile(self, y: float = 0.0, n_per_side: int = 200) -> Profile:
        """Section contour at station y (section frame, LE at x = 0), m."""
        return self.foil.profile_at(y, n_per_side)

    def replaced(self, **changes: Any) -> Case:
        """A copy with some fields replaced (e.g. ``case.replaced(station_y=1.0)``)."""
        return dataclasses.replace(self, **changes)


# --- parsing -------------------------------------------------------------------------------------

_MATERIAL_TYPES = ("isotropic", "orthotropic", "transversely-isotropic")


def _read_material(name: str, table: TableReader) -> OrthotropicMaterial:
    kind = table.string("type", choices=_MATERIAL_TYPES)
    modulus: dict[str, Any] = {"minimum": 0.0, "maximum": 1.0e13, "exclusive_minimum": True, "unit": "Pa"}
    ratio: dict[str, Any] = {"minimum": -1.0, "maximum": 10.0, "exclusive_minimum": True}
    # Every material has mass: the section's mass center (and the beam's inertia) needs a mass > 0.
    density = table.number("density_kg_m3", minimum=0.0, maximum=1.0e5, exclusive_minimum=True, unit="kg/m^3")
    material: OrthotropicMaterial
    try:
        if kind == "isotropic":
            material = isotropic_material(
                name, table.number("e_pa", **modulus), table.number("nu", minimum=-1.0, maximum=0.5), density
            )
        elif kind == "transversely-isotropic":
            material = transversely_isotropic_material(
                name,
                e1=table.number("e1_pa", **modulus),
                e2=table.number("e2_pa", **modulus),
                nu12=table.number("nu12", **ratio),
                g12=table.number("g12_pa", **modulus),
                nu23=table.number("nu23", minimum=-1.0, maximum=1.0),
                density=density,
            )
        else:
            material = OrthotropicMaterial(
                name,
                e1=table.number("e1_pa", **modulus),
                e2=table.number("e2_pa", **modulus),
                e3=table.number("e3_pa", **modulus),
                nu12=table.number("nu12", **ratio),
                nu13=table.number("nu13", **ratio),
                nu23=table.number("nu23", **ratio),
                g12=table.number("g12_pa", **modulus),
                g13=table.number("g13_pa", **modulus),
                g23=table.number("g23_pa", **modulus),
                density=density,
            )
    except InputError as error:
        if error.field.startswith(table.path):
            raise
        # Material-level checks name "<material>.<constant>": point at the case key instead.
        constant = error.field.split(".")[-1]
        suffix = "" if constant.startswith("nu") else ("_kg_m3" if constant == "density" else "_pa")
        raise InputError(table.key_path(constant + suffix), error.detail) from None
    table.finish()
    return material


def _read_laminate(name: str, table: TableReader, materials: Mapping[str, OrthotropicMaterial]) -> Laminate:
    plies = []
    for ply_table in table.tables("plies"):
        material_name = ply_table.string("material")
        if material_name not in materials:
            known = ", ".join(sorted(materials)) or "none"
            raise InputError(ply_table.key_path("material"), f"unknown material {material_name!r}; defined: {known}")
        plies.append(
            Ply(
                materials[material_name],
                thickness=ply_table.number("thickness_m", minimum=0.0, maximum=0.1, exclusive_minimum=True, unit="m"),
                angle_deg=ply_table.number("angle_deg", minimum=-180.0, maximum=180.0, unit="deg"),
            )
        )
        ply_table.finish()
    table.finish()
    return Laminate(tuple(plies), name=name)


def _read_range(table: TableReader, key: str) -> tuple[float, float] | None:
    if key not in table:
        return None
    low, high = table.numbers(key, minimum=0.0, maximum=1.0, length=2)
    if high <= low:
        raise InputError(table.key_path(key), f"expected [low, high] with low < high, got [{low:g}, {high:g}]")
    return (low, high)


def _read_skin(table: TableReader, laminates: Mapping[str, Laminate], foil: Foil) -> Skin:
    reference = table.choice("angle_reference", AngleReference, AngleReference.PLANFORM)
    regions = []
    for region_table in table.tables("regions"):
        laminate_name = region_table.string("laminate")
        if laminate_name not in laminates:
            known = ", ".join(sorted(laminates)) or "none"
            raise InputError(region_table.key_path("laminate"), f"unknown laminate {laminate_name!r}; defined: {known}")
        if "arc_range" in region_table and ("x_c_range" in region_table or "surface" in region_table):
            raise InputError(region_table.key_path("arc_range"), "give either arc_range or x_c_range/surface, not both")
        regions.append(
            SkinRegion(
                laminates[laminate_name],
                surface=region_table.choice("surface", Surface, Surface.BOTH),
                x_c_range=_read_range(region_table, "x_c_range") or (0.0, 1.0),
                arc_range=_read_range(region_table, "arc_range"),
            )
        )
        region_table.finish()
    table.finish()
    skin = Skin(tuple(regions), reference)
    uncovered = skin.classify(foil.profile_at(0.0, 200)) < 0
    if uncovered.any():
        profile = foil.profile_at(0.0, 200)
        mid = profile.segment_midpoints()[uncovered]
        x_c = (mid[:, 0] - profile.points[:, 0].min()) / profile.chord
        raise InputError(
            table.key_path("regions"),
            f"the regions leave part of the contour without skin (x/c from {x_c.min():.3f} to {x_c.max():.3f}); "
            "cover the whole contour, e.g. with a last region {laminate = ...} that has no range",
        )
    return skin


def parse_case(document: Any, source: str = "") -> Case:
    """Validate a parsed TOML document into a `Case` (its solver tables, `SOLVER_TABLES`, are not read).

    Raises
    ------
    InputError
        Naming the first offending key and the expected range.
    """
    root = TableReader(document, "")
    case = read_case(root, source)
    for name in SOLVER_TABLES:
        root.table(name)  # the application validates these (foilfsi.setup.load_setup)
    root.finish()
    return case


def read_case(root: TableReader, source: str = "") -> Case:
    """Read the physical tables of a case document; the caller reads the rest and calls ``root.finish()``.

    Raises
    ------
    InputError
        Naming the first offending key and the expected range.
    """
    name = root.string("name")
    description = root.string("description", "")
    foil = _read_foil(root.table("geometry", required=True))
    materials = _read_named(root.table("materials", required=True), "material", _read_material)
    laminates = _read_named(
        root.table("laminates", required=True), "laminate", lambda key, table: _read_laminate(key, table, materials)
    )
    skin = _read_skin(root.table("skin", required=True), laminates, foil)
    core = _read_core(root.table("core"), materials)
    half_thickness = 0.5 * foil.section.thickness * foil.chord * min(1.0, foil.tip_chord_ratio)
    if skin.thickness >= half_thickness:
        raise InputError(
            "laminates",
            f"the skin ({skin.thickness * 1e3:.3g} mm) must be thinner than half the section thickness "
            f"({half_thickness * 1e3:.3g} mm)",
        )
    water = _read_water(root.table("water"))
    conditions = _read_conditions(root.table("conditions", required=True), foil)
    measurement = root.table("measurement", required=True)
    station_y = measurement.number("station_y_m", minimum=0.0, maximum=foil.span, exclusive_minimum=True, unit="m")
    measurement.finish()
    return Case(
        name=name,
        description=description,
        foil=foil,
        materials=materials,
        laminates=laminates,
        skin=skin,
        core=core,
        water=water,
        conditions=conditions,
        station_y=station_y,
        source=source,
    )


def _read_foil(geometry: TableReader) -> Foil:
    section = naca_profile(geometry.string("profile"), geometry.boolean("closed_trailing_edge", True))
    foil = Foil(
        section,
        chord=geometry.number("chord_m", minimum=0.0, maximum=100.0, exclusive_minimum=True, unit="m"),
        span=geometry.number("span_m", minimum=0.0, maximum=1000.0, exclusive_minimum=True, unit="m"),
        tip_chord_ratio=geometry.number("tip_chord_ratio", 1.0, minimum=0.05, maximum=20.0),
        tip_twist_deg=geometry.number("tip_twist_deg", 0.0, minimum=-45.0, maximum=45.0, unit="deg"),
    )
    geometry.finish()
    return foil


def _read_named(table: TableReader, kind: str, read: Callable[[str, TableReader], Any]) -> dict[str, Any]:
    """The subtables of ``[materials]`` or ``[laminates]``, each read by name; at least one."""
    entries = {key: read(key, subtable) for key, subtable in table.subtables()}
    table.finish()
    if not entries:
        raise InputError(f"{kind}s", f"define at least one {kind}")
    return entries


def _read_core(table: TableReader, materials: Mapping[str, OrthotropicMaterial]) -> OrthotropicMaterial | None:
    core = None
    if "material" in table:
        core_name = table.string("material")
        if core_name not in materials:
            raise InputError(
                table.key_path("material"),
                f"unknown material {core_name!r}; defined: {', '.join(sorted(materials))}",
            )
        core = materials[core_name]
    table.finish()
    return core


def _read_water(table: TableReader) -> Water:
    water = Water(
        density=table.number("density_kg_m3", 1000.0, minimum=500.0, maximum=2000.0, unit="kg/m^3"),
        gravity=table.number("gravity_m_s2", 9.81, minimum=0.0, maximum=100.0, exclusive_minimum=True, unit="m/s^2"),
        kinematic_viscosity=table.number(
            "kinematic_viscosity_m2_s", 1.0e-6, minimum=0.0, maximum=1.0e-3, exclusive_minimum=True, unit="m^2/s"
        ),
    )
    table.finish()
    return water


def _read_conditions(table: TableReader, foil: Foil) -> ConditionMatrix:
    speeds = table.numbers("speeds_m_s", minimum=0.0, maximum=50.0, exclusive_minimum=True, unit="m/s")
    depth_ratios = table.numbers("depth_ratios", minimum=0.0, maximum=1000.0, exclusive_minimum=True)
    alphas = table.numbers("alphas_deg", minimum=-30.0, maximum=30.0, unit="deg")
    conditions = ConditionMatrix(
        speeds=speeds,
        depth_ratios=depth_ratios,
        alphas_deg=alphas,
        validation_speed=table.number(
            "validation_speed_m_s", speeds[0], minimum=0.0, maximum=50.0, exclusive_minimum=True, unit="m/s"
        ),
        validation_depth_ratio=table.number(
            "validation_depth_ratio", max(depth_ratios), minimum=0.0, maximum=1000.0, exclusive_minimum=True
        ),
    )
    table.finish()
    if min(depth_ratios) * foil.chord <= 0.5 * foil.chord * foil.section.thickness:
        raise InputError(
            "conditions.depth_ratios",
            f"h/c = {min(depth_ratios):g} puts the foil through the free surface; expected h/c > "
            f"{0.5 * foil.section.thickness:.3g}",
        )
    return conditions


def embedded_case_names() -> list[str]:
    """Names of the cases shipped with the package."""
    folder = resources.files("hydrofoil") / "cases"
    return sorted(entry.name.removesuffix(".toml") for entry in folder.iterdir() if entry.name.endswith(".toml"))


def read_case_document(source: str | Path | None = None) -> tuple[dict[str, Any], str]:
    """The parsed TOML document of an embedded case (by name) or a case file (by path), and its label.

    Parameters
    ----------
    source
        ``None`` for the default case (`DEFAULT_CASE`), the name of an embedded case, or a path.

    Raises
    ------
    InputError
        No such case or file, a file that cannot be read, or text that is not TOML.
    """
    if source is None:
        source = DEFAULT_CASE
    label = str(source)
    if isinstance(source, str) and source in embedded_case_names():
        text = (resources.files("hydrofoil") / "cases" / f"{source}.toml").read_text(encoding="utf-8")
    else:
        path = Path(source)
        if not path.is_file():
            raise InputError(
                "--case",
                f"no embedded case and no file named {label!r}; embedded cases: {', '.join(embedded_case_names())}",
            )
        try:
            text = path.read_text(encoding="utf-8-sig")  # a byte-order mark (some Windows editors) is not TOML
        except (OSError, UnicodeDecodeError) as error:
            raise InputError(f"case file {label}", f"cannot be read ({error})") from None
    try:
        return tomllib.loads(text), label
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"case file {label}", f"not valid TOML ({error})") from None


def load_case(source: str | Path | None = None) -> Case:
    """Load the physical case of an embedded case (by name) or of a TOML case file (by path).

    Parameters
    ----------
    source
        ``None`` for the default case (`DEFAULT_CASE`), the name of an embedded case, or a path.
    """
    document, label = read_case_document(source)
    return parse_case(document, label)


# --- writing -------------------------------------------------------------------------------------


def case_document(case: Case) -> dict[str, Any]:
    """The physical tables of a case file that `parse_case` reads back into ``case``.

    Every key is written, the defaults too (a skin region's default surface and range excepted), so the
    document states the whole case. A material is written as the most specific ``type`` that
    reproduces its constants exactly (isotropic, then transversely isotropic, else orthotropic); plies
    and regions name their material and laminate by their key in ``case.materials`` and
    ``case.laminates``. ``case.source`` is not part of the document. The values are TOML's (strings,
    numbers, booleans, lists, tables): ``tomli_w.dumps`` writes them as text, as
    `foilfsi.setup.dump_setup` does.

    Raises
    ------
    ValueError
        When the case cannot be written as a case file: a section that is not a NACA 4-digit
        designation, or a ply (region) whose material (laminate) is not among the case's.
    """
    section = case.foil.section
    if naca_profile(section.designation, section.closed_trailing_edge) != section:
        raise ValueError(f"the section {section} is not a NACA 4-digit designation")
    return {
        "name": case.name,
        "description": case.description,
        "geometry": {
            "profile": section.designation,
            "closed_trailing_edge": section.closed_trailing_edge,
            "chord_m": case.foil.chord,
            "span_m": case.foil.span,
            "tip_chord_ratio": case.foil.tip_chord_ratio,
            "tip_twist_deg": case.foil.tip_twist_deg,
        },
        "materials": {key: _material_table(material) for key, material in case.materials.items()},
        "laminates": {
            key: {
                "plies": [
                    {
                        "material": _key_of(ply.material, case.materials, "material"),
                        "thickness_m": ply.thickness,
                        "angle_deg": ply.angle_deg,
                    }
                    for ply in laminate.plies
                ]
            }
            for key, laminate in case.laminates.items()
        },
        "skin": {
            "angle_reference": case.skin.angle_reference.value,
            "regions": [_region_table(region, case.laminates) for region in case.skin.regions],
        },
        "core": {} if case.core is None else {"material": _key_of(case.core, case.materials, "material")},
        "water": {
            "density_kg_m3": case.water.density,
            "gravity_m_s2": case.water.gravity,
            "kinematic_viscosity_m2_s": case.water.kinematic_viscosity,
        },
        "conditions": {
            "speeds_m_s": list(case.conditions.speeds),
            "depth_ratios": list(case.conditions.depth_ratios),
            "alphas_deg": list(case.conditions.alphas_deg),
            "validation_speed_m_s": case.conditions.validation_speed,
            "validation_depth_ratio": case.conditions.validation_depth_ratio,
        },
        "measurement": {"station_y_m": case.station_y},
    }


def _key_of(value: Any, named: Mapping[str, Any], kind: str) -> str:
    """The key of ``value`` (a material or laminate) in ``named``: its own name when that is its key."""
    if named.get(value.name) == value:
        return value.name
    for key, candidate in named.items():
        if candidate == value:
            return key
    raise ValueError(f"the {kind} {value.name!r} is not one of the case's {kind}s ({', '.join(named)})")


def _material_table(material: OrthotropicMaterial) -> dict[str, Any]:
    """A ``[materials.NAME]`` table: the most specific type whose constructor gives ``material`` back."""
    m = material
    isotropic = {"type": "isotropic", "e_pa": m.e1, "nu": m.nu12}
    transversely_isotropic = {
        "type": "transversely-isotropic",
        **{"e1_pa": m.e1, "e2_pa": m.e2, "nu12": m.nu12, "g12_pa": m.g12, "nu23": m.nu23},
    }
    candidates = (
        (isotropic, lambda: isotropic_material(m.name, m.e1, m.nu12, m.density)),
        (
            transversely_isotropic,
            lambda: transversely_isotropic_material(m.name, m.e1, m.e2, m.nu12, m.g12, m.nu23, m.density),
        ),
    )
    for table, build in candidates:
        try:
            if build() == m:
                return {**table, "density_kg_m3": m.density}
        except InputError:  # constants this type cannot have (nu >= 0.5 for an isotropic solid)
            pass
    constants = {"e1_pa": m.e1, "e2_pa": m.e2, "e3_pa": m.e3, "nu12": m.nu12, "nu13": m.nu13, "nu23": m.nu23}
    moduli = {"g12_pa": m.g12, "g13_pa": m.g13, "g23_pa": m.g23}
    return {"type": "orthotropic", **constants, **moduli, "density_kg_m3": m.density}


def _region_table(region: SkinRegion, laminates: Mapping[str, Laminate]) -> dict[str, Any]:
    """One entry of ``skin.regions``: the default surface and range are left out."""
    table: dict[str, Any] = {"laminate": _key_of(region.laminate, laminates, "laminate")}
    if region.arc_range is not None:
        table["arc_range"] = list(region.arc_range)
        return table
    if region.surface is not Surface.BOTH:
        table["surface"] = region.surface.value
    if region.x_c_range != (0.0, 1.0):
        table["x_c_range"] = list(region.x_c_range)
    return table
