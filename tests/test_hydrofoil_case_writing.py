"""Case files written back: `hydrofoil.case_document` and `foilfsi.setup.dump_setup` against their readers.

The reader is the oracle: a case document read back by `parse_case`, and a setup written as TOML text
and read back by `parse_setup`, equal the object they were written from, field by field and float by float (the writer prints each float's
shortest round-tripping repr, so equality is exact, not a tolerance). This holds for every embedded
case, and for random valid cases with names that need escaping (quotes, backslashes, control and
non-ASCII characters in strings and in table keys), every choice of every enum and random numbers.
"""

from __future__ import annotations

import dataclasses
import tomllib
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from beam1d.settings import BeamClamp
from bem.settings import FactorizationPrecision, FreeSurfaceModel, KernelBackend, KuttaCondition
from coupling.settings import RbfKernelKind, Relaxation
from fem3d.settings import Fem3dMeshSizes, MeshLevel, RootClamp, SkinModel, SolidElement
from foilfsi.setup import CaseSetup, dump_setup, load_setup, parse_setup
from foiltools.sparse_solvers import SparseSolver
from hydrofoil import (
    AngleReference,
    Case,
    Laminate,
    NacaProfile,
    Ply,
    SkinRegion,
    Surface,
    Water,
    case_document,
    embedded_case_names,
    load_case,
    parse_case,
)
from hydrofoil.case import ConditionMatrix, Skin


@pytest.mark.parametrize("name", embedded_case_names())
def test_every_embedded_case_round_trips(name: str) -> None:
    case = load_case(name)
    document = case_document(case)
    assert parse_case(document, case.source) == case
    assert not {"mesh", "beam", "coupling"} & set(document)  # the physical tables only


@pytest.mark.parametrize("name", embedded_case_names())
def test_every_embedded_setup_round_trips(name: str) -> None:
    setup = load_setup(name)
    assert parse_setup(tomllib.loads(dump_setup(setup)), setup.case.source) == setup


def test_materials_are_written_as_the_type_that_gives_them_back() -> None:
    """The carbon case declares one material of each type; the writer finds the same types."""
    document = case_document(load_case("naca0015-carbon"))
    types = {name: table["type"] for name, table in document["materials"].items()}
    assert types == {
        "taffeta": "orthotropic",
        "ud-glass": "orthotropic",
        "carbon-epoxy": "transversely-isotropic",
        "airex": "isotropic",
    }


def test_a_case_that_is_no_case_file_is_refused() -> None:
    case = load_case()
    thicker = dataclasses.replace(case.foil.section, thickness=0.153)  # designation "0015" gives 0.15
    with pytest.raises(ValueError, match="not a NACA 4-digit designation"):
        case_document(case.replaced(foil=dataclasses.replace(case.foil, section=thicker)))
    skin = case.laminates["skin"]
    stranger = dataclasses.replace(skin.plies[0].material, name="kevlar", e1=skin.plies[0].material.e1 * 2)
    laminate = Laminate((Ply(stranger, 1e-4, 0.0),), name="skin")
    with pytest.raises(ValueError, match="'kevlar' is not one of the case's materials"):
        case_document(case.replaced(laminates={"skin": laminate}))


# --- random valid cases ----------------------------------------------------------------------------

# Any text but lone surrogates (not encodable, so in no TOML file): quotes, backslashes, newlines, tabs,
# other control characters and non-ASCII letters all need escaping or quoting.
texts = st.text(st.characters(exclude_categories=("Cs",)), max_size=12)
keys = st.text(st.characters(exclude_categories=("Cs",)), min_size=1, max_size=8)


def _floats(low: float, high: float) -> st.SearchStrategy[float]:
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


def _renamed_materials(case: Case, names: list[str]) -> Case:
    """The case with its materials (and laminates) under new keys and names, the plies following."""
    material_names = dict(zip(case.materials, names, strict=False))
    materials = {
        material_names[key]: dataclasses.replace(m, name=material_names[key]) for key, m in case.materials.items()
    }
    laminates = {
        key: Laminate(
            tuple(
                dataclasses.replace(ply, material=materials[material_names[ply.material.name]])
                for ply in laminate.plies
            ),
            name=key,
        )
        for key, laminate in case.laminates.items()
    }
    regions = tuple(
        dataclasses.replace(region, laminate=laminates[region.laminate.name]) for region in case.skin.regions
    )
    core = None if case.core is None else materials[material_names[case.core.name]]
    return case.replaced(
        materials=materials, laminates=laminates, skin=dataclasses.replace(case.skin, regions=regions), core=core
    )


@st.composite
def cases(draw: st.DrawFn) -> Case:
    """An embedded case with random geometry, stiffnesses, lay-up angles, skin regions, water,
    conditions and station; materials under random (escaped) names."""
    case = load_case(draw(st.sampled_from(embedded_case_names())))
    foil = dataclasses.replace(
        case.foil,
        section=NacaProfile(0.0, 0.0, draw(st.integers(10, 30)) / 100.0, draw(st.booleans())),
        chord=draw(_floats(0.1, 2.0)),
        span=draw(_floats(0.5, 20.0)),
        tip_chord_ratio=draw(_floats(0.5, 2.0)),
        tip_twist_deg=draw(_floats(-45.0, 45.0)),
    )
    stiffness = draw(_floats(0.5, 2.0))  # the same factor on every modulus keeps each material admissible
    materials = {
        key: dataclasses.replace(
            m, e1=m.e1 * stiffness, e2=m.e2 * stiffness, e3=m.e3 * stiffness,
            g12=m.g12 * stiffness, g13=m.g13 * stiffness, g23=m.g23 * stiffness,
        )
        for key, m in case.materials.items()
    }  # fmt: skip
    laminates = {
        key: Laminate(
            tuple(
                Ply(materials[ply.material.name], ply.thickness * draw(_floats(0.5, 1.5)), draw(_floats(-180.0, 180.0)))
                for ply in laminate.plies
            ),
            name=key,
        )
        for key, laminate in case.laminates.items()
    }
    first = next(iter(laminates.values()))
    low, high = sorted(draw(st.lists(_floats(0.0, 1.0), min_size=2, max_size=2, unique=True)))
    regions = draw(
        st.sampled_from(
            [
                (SkinRegion(first),),
                (SkinRegion(first, draw(st.sampled_from(list(Surface))), (low, high)), SkinRegion(first)),
                (SkinRegion(first, arc_range=(low, high)), SkinRegion(first)),
            ]
        )
    )
    speeds = tuple(draw(st.lists(_floats(0.1, 50.0), min_size=1, max_size=3)))
    depth_ratios = tuple(draw(st.lists(_floats(0.2, 1000.0), min_size=1, max_size=3)))
    modified = case.replaced(
        name=draw(texts),
        description=draw(texts),
        foil=foil,
        materials=materials,
        laminates=laminates,
        skin=Skin(regions, draw(st.sampled_from(list(AngleReference)))),
        core=draw(st.sampled_from([None, case.core])),
        water=Water(draw(_floats(500.0, 2000.0)), draw(_floats(0.1, 100.0)), draw(_floats(1e-7, 1e-3))),
        conditions=ConditionMatrix(
            speeds=speeds,
            depth_ratios=depth_ratios,
            alphas_deg=tuple(draw(st.lists(_floats(-30.0, 30.0), min_size=1, max_size=9))),
            validation_speed=draw(st.sampled_from(speeds)),
            validation_depth_ratio=draw(st.sampled_from(depth_ratios)),
        ),
        station_y=foil.span * draw(_floats(0.01, 1.0)),
        source="random",
    )
    names = draw(st.lists(keys, min_size=len(materials), max_size=len(materials), unique=True))
    return _renamed_materials(modified, names)


def _replaced(settings: Any, draw: st.DrawFn, **strategies: st.SearchStrategy[Any]) -> Any:
    return dataclasses.replace(settings, **{field: draw(strategy) for field, strategy in strategies.items()})


@st.composite
def setups(draw: st.DrawFn) -> CaseSetup:
    """A random case with every enum of every solver table drawn, and some numbers of each."""
    setup = CaseSetup(draw(cases()))
    sizes = st.builds(Fem3dMeshSizes, st.integers(5, 2000), st.integers(2, 5000), st.integers(1, 200))
    return setup.replaced(
        section_mesh=_replaced(
            setup.section_mesh, draw, skin_element_size=_floats(1e-6, 1.0), core_quadrilaterals=st.booleans()
        ),
        beam=_replaced(
            setup.beam,
            draw,
            n_elements=st.integers(1, 5000),
            nonlinear=st.booleans(),
            k45_scale=_floats(0.0, 2.0),
            clamp=st.sampled_from(list(BeamClamp)),
        ),
        fem3d=_replaced(
            setup.fem3d,
            draw,
            level=st.sampled_from(list(MeshLevel)),
            coarse=sizes,
            element=st.sampled_from(list(SolidElement)),
            skin_model=st.sampled_from(list(SkinModel)),
            solver=st.sampled_from(list(SparseSolver)),
            tip_skin=st.booleans(),
            clamp=st.sampled_from(list(RootClamp)),
        ),
        bem=_replaced(
            setup.bem,
            draw,
            chordwise_panels=st.integers(4, 1000).map(lambda n: 2 * n),
            free_surface=st.sampled_from(list(FreeSurfaceModel)),
            kutta=st.sampled_from(list(KuttaCondition)),
            kernels=st.sampled_from(list(KernelBackend)),
            precision=st.sampled_from(list(FactorizationPrecision)),
            gmres_tolerance=_floats(1e-14, 0.1),
        ),
        free_surface=_replaced(setup.free_surface, draw, width_spans=_floats(1.0, 100.0)),
        coupling=_replaced(
            setup.coupling,
            draw,
            relaxation=st.sampled_from(list(Relaxation)),
            rbf_kernel=st.sampled_from(list(RbfKernelKind)),
            rbf_support_radius=_floats(1e-3, 100.0),
            eps_structure=_floats(1e-9, 1.0),
            cut_panels=st.booleans(),
        ),
    )


# No deadline and no too-slow health check: both time the examples, and the machine may be loaded.
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases())
def test_random_cases_round_trip(case: Case) -> None:
    assert parse_case(case_document(case), case.source) == case
    assert parse_setup(tomllib.loads(dump_setup(CaseSetup(case))), case.source).case == case  # as text


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(setups())
def test_random_setups_round_trip(setup: CaseSetup) -> None:
    assert parse_setup(tomllib.loads(dump_setup(setup)), setup.case.source) == setup
