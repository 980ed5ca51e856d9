"""A case and the settings of every solver, as one case file gives them.

The physical case (`hydrofoil.Case`: the foil, its lay-up, the water, the conditions, the station) and
the settings each solver package owns (`beam1d.SectionMeshSettings` and `beam1d.BeamSettings`,
`fem3d.Fem3dSettings`, `bem.BemSettings` and `bem.FreeSurfaceSettings`, `coupling.CouplingSettings`)
come from one TOML document; `load_setup` reads and validates all of it at once, before any work, so a
typo anywhere is an error naming the key. `setup_document` and `dump_setup` write a setup back
(``parse_setup(tomllib.loads(dump_setup(setup)), setup.case.source) == setup``, tested for every
embedded case).
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from beam1d.settings import BeamSettings, SectionMeshSettings, read_beam_settings, read_section_mesh_settings
from bem.settings import BemSettings, FreeSurfaceSettings, read_bem_settings, read_free_surface_settings
from coupling.settings import CouplingSettings, read_coupling_settings
from fem3d.settings import Fem3dSettings, read_fem3d_settings
from foiltools.schema import TableReader
from hydrofoil.case import Case, case_document, read_case, read_case_document

__all__ = ["CaseSetup", "dump_setup", "load_setup", "parse_setup", "setup_document"]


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


#: Settings fields whose case-file key carries the unit (the readers' ``*_m`` keys); every other key is
#: the field's name.
_UNIT_KEYS = {
    "skin_element_size": "skin_element_size_m",
    "core_element_size": "core_element_size_m",
    "rbf_support_radius": "rbf_support_radius_m",
}


def _settings_table(settings: Any) -> dict[str, Any]:
    """A settings dataclass as the table its reader reads: every field, enums by their value, nested
    dataclasses (the 3D mesh levels) as sub-tables.
    """
    table: dict[str, Any] = {}
    for field in dataclasses.fields(settings):
        value = getattr(settings, field.name)
        if isinstance(value, enum.Enum):
            value = value.value
        elif dataclasses.is_dataclass(value):
            value = _settings_table(value)
        table[_UNIT_KEYS.get(field.name, field.name)] = value
    return table


def setup_document(setup: CaseSetup) -> dict[str, Any]:
    """The case file of a setup: the physical tables (`hydrofoil.case_document`) and every solver
    table, each setting written (the defaults too).
    """
    return {
        **case_document(setup.case),
        "mesh": {
            "section": _settings_table(setup.section_mesh),
            "fem3d": _settings_table(setup.fem3d),
            "bem": _settings_table(setup.bem),
            "free_surface": _settings_table(setup.free_surface),
        },
        "beam": _settings_table(setup.beam),
        "coupling": _settings_table(setup.coupling),
    }


def dump_setup(setup: CaseSetup) -> str:
    """A setup as the TOML text of a case file (`setup_document`, written by tomli-w, which escapes
    strings and quotes keys as TOML needs, and prints floats in their shortest exact form):
    ``parse_setup(tomllib.loads(dump_setup(setup)), setup.case.source) == setup``.
    """
    return tomli_w.dumps(setup_document(setup))
