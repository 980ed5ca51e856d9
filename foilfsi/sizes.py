"""Early size checks of the commands: refuse a case whose models would not fit before building any.

Each solver package estimates its own model (`beam1d.section.estimate_section_analysis` and
`estimate_end_compliance`, `fem3d.estimate_foil_model`, `bem.estimate_flow_problem`);
`check_run` adds up what one run holds at the same time and lets `foiltools.machine.check_fits`
refuse it with one `InputError` naming the case keys. The beam's stages (the section analysis, then
the clamp's prism) run one after the other; the panel system and the 3D model are held while they do.
"""

from __future__ import annotations

from collections.abc import Sequence

from beam1d.settings import BeamClamp, SectionMeshSettings
from bem.settings import FreeSurfaceModel
from coupling.interfaces import StructuralModelKind
from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup
from foiltools.machine import SizeEstimate, check_fits

__all__ = ["beam_estimates", "check_run", "check_section_levels", "model_estimates"]


def beam_estimates(setup: CaseSetup) -> list[SizeEstimate]:
    """The 1D beam's stages, one after the other: the section analysis and, when the clamp holds the
    warping, the clamp's prism.
    """
    from beam1d.section import estimate_end_compliance, estimate_section_analysis

    stages = [estimate_section_analysis(setup.case, setup.section_mesh)]
    if setup.beam.clamp is not BeamClamp.FREE_WARPING:
        stages.append(estimate_end_compliance(setup.case, setup.section_mesh))
    return stages


def check_section_levels(setup: CaseSetup, levels: Sequence[SectionMeshSettings]) -> None:
    """Refuse a section mesh level (e.g. of the convergence study) that would not fit, finest first.

    Raises
    ------
    InputError
        Naming ``geometry.chord_m, mesh.section``.
    """
    from beam1d.section import estimate_section_analysis

    for settings in sorted(levels, key=lambda level: level.skin_element_size):
        check_fits([estimate_section_analysis(setup.case, settings)])


def check_run(
    setup: CaseSetup,
    *,
    models: Sequence[tuple[StructuralModelKind, MeshLevel | None]] = (),
    flow: FreeSurfaceModel | None = None,
    flow_case: CaseSetup | None = None,
    available_bytes: int | None = None,
    where: str = "this machine",
) -> None:
    """Refuse a run whose models would exceed their limits or, held together, the memory.

    Parameters
    ----------
    setup
        The case and its settings.
    models
        The structural models the run builds, as (kind, 3D mesh level) pairs (`model_estimates`): the
        3D models are held while the beam's stages run one after the other.
    flow
        The free-surface model of the panel system the run builds, or None for none.
    flow_case
        The setup whose panel meshes the run uses (default ``setup``; e.g. `compare --quick`'s coarser one).
    available_bytes, where
        Memory a run may use and what it is (default: this machine's; a sweep passes its workers').

    Raises
    ------
    InputError
        From `foiltools.machine.check_fits`, naming the case keys of the model that does not fit.
    """
    from bem import estimate_flow_problem

    panels = flow_case or setup
    held = [] if flow is None else [estimate_flow_problem(panels.case, flow, panels.bem, panels.free_surface)]
    held_structures: list[SizeEstimate] = []
    stages: list[SizeEstimate] = []
    for kind, level in models:
        kept, passing = model_estimates(setup, kind, level)
        held_structures += kept
        stages += passing
    groups = [[*held, structure] for structure in held_structures] or [held]
    for group in groups:
        for stage in stages:
            check_fits([*group, stage], available_bytes, where=where)
        if not stages:
            check_fits(group, available_bytes, where=where)


def model_estimates(
    setup: CaseSetup, kind: StructuralModelKind, level: MeshLevel | None
) -> tuple[list[SizeEstimate], list[SizeEstimate]]:
    """What a structural model holds while it lives, and the stages it passes through while it is built."""
    return _ESTIMATES[kind](setup, level)


def _beam_estimates(setup: CaseSetup, level: MeshLevel | None) -> tuple[list[SizeEstimate], list[SizeEstimate]]:
    del level
    return [], beam_estimates(setup)


def _foil_estimates(setup: CaseSetup, level: MeshLevel | None) -> tuple[list[SizeEstimate], list[SizeEstimate]]:
    from fem3d import estimate_foil_model

    return [estimate_foil_model(setup.case, level or setup.fem3d.level, settings=setup.fem3d)], []


_ESTIMATES = {StructuralModelKind.BEAM: _beam_estimates, StructuralModelKind.FOIL3D: _foil_estimates}
