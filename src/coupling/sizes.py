"""Early size checks of the commands: refuse a case whose models would not fit before building any.

Each solver package estimates its own model (`beam1d.section.estimate_section_analysis` and
`estimate_end_compliance`, `fem3d.estimate_foil_model`, `bem.estimate_flow_problem`);
`check_run` adds up what one run holds at the same time and lets `hydrofoil.machine.check_fits`
refuse it with one `InputError` naming the case keys. The beam's stages (the section analysis, then
the clamp's prism) run one after the other; the panel system and the 3D model are held while they do.
"""

from __future__ import annotations

from collections.abc import Sequence

from hydrofoil.case import Case
from hydrofoil.machine import SizeEstimate, check_fits
from hydrofoil.settings import BeamClamp, FreeSurfaceModel, MeshLevel, SectionMeshSettings

__all__ = ["beam_estimates", "check_run", "check_section_levels"]


def beam_estimates(case: Case) -> list[SizeEstimate]:
    """The 1D beam's stages, one after the other: the section analysis and, when the clamp holds the
    warping, the clamp's prism."""
    from beam1d.section import estimate_end_compliance, estimate_section_analysis

    stages = [estimate_section_analysis(case)]
    if case.beam.clamp is not BeamClamp.FREE_WARPING:
        stages.append(estimate_end_compliance(case))
    return stages


def check_section_levels(case: Case, levels: Sequence[SectionMeshSettings]) -> None:
    """Refuse a section mesh level (e.g. of the convergence study) that would not fit, finest first.

    Raises
    ------
    InputError
        Naming ``geometry.chord_m, mesh.section``.
    """
    from beam1d.section import estimate_section_analysis

    for settings in sorted(levels, key=lambda level: level.skin_element_size):
        check_fits([estimate_section_analysis(case, settings)])


def check_run(
    case: Case,
    *,
    beam: bool = False,
    fem3d_levels: Sequence[MeshLevel] = (),
    flow: FreeSurfaceModel | None = None,
    flow_case: Case | None = None,
    available_bytes: int | None = None,
    where: str = "this machine",
) -> None:
    """Refuse a run whose models would exceed their limits or, held together, the memory.

    Parameters
    ----------
    case
        The case.
    beam
        The run builds the 1D beam (section analysis, clamp prism).
    fem3d_levels
        The 3D model's levels the run builds (one at a time).
    flow
        The free-surface model of the panel system the run builds, or None for none.
    flow_case
        The case whose panel meshes the run uses (default ``case``; e.g. `compare --quick`'s coarser one).
    available_bytes, where
        Memory a run may use and what it is (default: this machine's; a sweep passes its workers').

    Raises
    ------
    InputError
        From `hydrofoil.machine.check_fits`, naming the case keys of the model that does not fit.
    """
    from bem import estimate_flow_problem
    from fem3d import estimate_foil_model

    held = [] if flow is None else [estimate_flow_problem(flow_case or case, flow)]
    structures = [estimate_foil_model(case, level) for level in fem3d_levels]
    stages = beam_estimates(case) if beam else []
    groups = [[*held, structure] for structure in structures] or [held]
    for group in groups:
        for stage in stages:
            check_fits([*group, stage], available_bytes, where=where)
        if not stages:
            check_fits(group, available_bytes, where=where)
