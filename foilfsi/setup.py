"""A case and the settings of every solver, as one case file gives them.

The physical case (`hydrofoil.Case`: the foil, its lay-up, the water, the conditions, the station) and
the settings each solver package owns (`beam1d.SectionMeshSettings` and `beam1d.BeamSettings`,
`fem3d.Fem3dSettings`, `bem.BemSettings` and `bem.FreeSurfaceSettings`, `coupling.CouplingSettings`)
come from one TOML document; `load_setup` reads and validates all of it at once, before any work, so a
typo anywhere is an error naming the key.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from beam1d.settings import BeamSettings, SectionMeshSettings, read_beam_settings, read_section_mesh_settings
from bem.settings import BemSettings, FreeSurfaceSettings, read_bem_settings, read_free_surface_settings
from coupling.settings import CouplingSettings, read_coupling_settings
from fem3d.settings import Fem3dSettings, read_fem3d_settings
from foiltools.schema import TableReader
from hydrofoil.case import Case, read_case, read_case_document

__all__ = ["CaseSetup", "load_setup", "parse_setup"]


@dataclass(frozen=True)
class CaseSetup:
    """A case with the settings of every solver.

    Attributes
    ----------
    case
        The physical case.
    section_mesh, beam
        The cross-section mesh (``[mesh.section]``) and the 1D beam (``[beam]``).
    fem3d
        The 3D model (``[mesh.fem3d]``).
    bem, free_surface
        The panel method (``[mesh.bem]``) and its free-surface grid (``[mesh.free_surface]``).
    coupling
        The FSI loop and its transfers (``[coupling]``).
    """

    case: Case
    section_mesh: SectionMeshSettings = SectionMeshSettings()
    beam: BeamSettings = BeamSettings()
    fem3d: Fem3dSettings = Fem3dSettings()
    bem: BemSettings = BemSettings()
    free_surface: FreeSurfaceSettings = FreeSurfaceSettings()
    coupling: CouplingSettings = CouplingSettings()

    @property
    def name(self) -> str:
        """The case's name."""
        return self.case.name

    def replaced(self, **changes: Any) -> CaseSetup:
        """A copy with some parts replaced (e.g. ``setup.replaced(beam=dataclasses.replace(setup.beam, ...))``)."""
        return dataclasses.replace(self, **changes)


def parse_setup(document: Any, source: str = "") -> CaseSetup:
    """Validate a parsed TOML case document into a `CaseSetup`.

    Raises
    ------
    InputError
        Naming the first offending key and the expected range.
    """
    root = TableReader(document, "")
    case = read_case(root, source)
    mesh = root.table("mesh")
    section_mesh = read_section_mesh_settings(mesh.table("section"))
    fem3d = read_fem3d_settings(mesh.table("fem3d"))
    bem = read_bem_settings(mesh.table("bem"))
    free_surface = read_free_surface_settings(mesh.table("free_surface"))
    mesh.finish()
    beam = read_beam_settings(root.table("beam"))
    coupling = read_coupling_settings(root.table("coupling"))
    root.finish()
    setup = CaseSetup(case, section_mesh, beam, fem3d, bem, free_surface, coupling)
    return setup


def load_setup(source: str | Path | None = None) -> CaseSetup:
    """The case and solver settings of an embedded case (by name) or of a TOML case file (by path).

    Parameters
    ----------
    source
        ``None`` for the default case (the seed paper's foil), the name of an embedded case, or a path.
    """
    document, label = read_case_document(source)
    return parse_setup(document, label)
