"""Bad sections give an `InputError` that names the field and says what to change (CONTRIBUTING.md, "Standards")."""

from __future__ import annotations

import tomllib
from importlib import resources

import numpy as np
import pytest

from beam1d.section import (
    Section,
    analyze,
    polyline_contour,
    rectangle_contour,
    section_from_case,
    solid_section,
    uniform_skin,
)
from beam1d.settings import SectionMeshSettings
from foilfsi.setup import parse_setup
from foiltools.errors import InputError
from hydrofoil import Laminate, Ply, Skin, SkinRegion, isotropic_material, load_case
from hydrofoil.case import parse_case

GLASS = isotropic_material("glass", 20.0e9, 0.3, 1800.0)


def _default_document() -> dict:
    text = (resources.files("hydrofoil") / "cases" / "ifremer-naca0015.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def test_self_intersecting_contour() -> None:
    figure_eight = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(InputError, match="intersects itself") as error:
        polyline_contour(figure_eight)
    assert error.value.field.endswith("points")


def test_skin_thicker_than_the_section_allows_on_a_foil() -> None:
    """A 10 mm skin on the 37.5 mm thick NACA0015: its inner surface folds near the leading edge."""
    case = load_case()
    thick = Laminate((Ply(GLASS, 10e-3, 0.0),), "thick")
    section = section_from_case(case)
    bad = Section(section.contour, Skin((SkinRegion(thick),)), section.core, "thick skin")
    with pytest.raises(InputError, match="thicker than the section allows") as error:
        analyze(bad)
    assert error.value.field == "thick skin.skin"
    assert "(x, z) =" in str(error.value)


def test_skin_thicker_than_half_a_rectangle() -> None:
    section = Section(rectangle_contour(0.01, 0.004), uniform_skin(Laminate((Ply(GLASS, 2.5e-3, 0.0),), "thick")))
    with pytest.raises(InputError, match="thicker than the section allows"):
        analyze(section, SectionMeshSettings(skin_element_size=1e-3))


def test_zero_thickness_ply() -> None:
    with pytest.raises(InputError, match="thickness") as error:
        Ply(GLASS, 0.0, 0.0)
    assert error.value.field == "ply.thickness"
    document = _default_document()
    document["laminates"]["skin"]["plies"][0]["thickness_m"] = 0.0
    with pytest.raises(InputError, match="thickness_m"):
        parse_case(document)


def test_unknown_material() -> None:
    document = _default_document()
    document["laminates"]["skin"]["plies"][1]["material"] = "carbon"
    with pytest.raises(InputError, match="unknown material 'carbon'") as error:
        parse_case(document)
    assert "plies" in error.value.field
    with pytest.raises(InputError, match="unknown material"):
        Section(rectangle_contour(0.1, 0.05), None, "airex")  # a name instead of a material
    with pytest.raises(InputError, match="OrthotropicMaterial"):
        Ply("airex", 1e-3, 0.0)


def test_section_needs_a_skin_or_a_core_and_full_skin_coverage() -> None:
    with pytest.raises(InputError, match="skin, a core or both"):
        Section(rectangle_contour(0.1, 0.05))
    laminate = Laminate((Ply(GLASS, 1e-3, 0.0),), "partial")
    partial = Skin((SkinRegion(laminate, x_c_range=(0.0, 0.5)),))
    with pytest.raises(InputError, match="no skin region covers"):
        analyze(Section(rectangle_contour(0.1, 0.05), partial, GLASS))


def test_span_station_outside_the_foil() -> None:
    with pytest.raises(InputError, match="span station"):
        section_from_case(load_case(), y=10.0)


def test_solid_section_mesh_settings_are_checked_by_the_case_reader() -> None:
    document = _default_document()
    document.setdefault("mesh", {})["section"] = {"elements_per_ply": 0}
    with pytest.raises(InputError, match="elements_per_ply"):
        parse_setup(document)
    assert solid_section(rectangle_contour(0.1, 0.05), GLASS).core is GLASS
