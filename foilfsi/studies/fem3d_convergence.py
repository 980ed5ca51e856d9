"""``foilfsi convergence fem3d``: mesh convergence of the 3D reference model (observed order and GCI).

The three mesh levels of the case (coarse, medium, fine: a uniform refinement ratio of about 1.5 along
the chord, across the thickness and along the span) are solved under the three named loads of the
1D-vs-3D comparison; for the station's vertical displacement and twist the study gives the observed
order, the Richardson extrapolation and the grid convergence index (Roache 1994, Celik et al. 2008,
`foiltools.gci`). Each level is factorized once and solves the three loads. The driver
(`foilfsi.studies.mesh_convergence`) writes ``fem3d_convergence.json`` and ``fem3d_convergence.png``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fem3d.settings import MeshLevel
from foilfsi.recording import ConvergenceLayout, QuantityGroup
from foilfsi.setup import CaseSetup
from foilfsi.studies.mesh_convergence import QuantitySeries, run_mesh_convergence
from hydrofoil import parse_load

__all__ = ["COMPARISON_LOADS", "Fem3dConvergence", "format_convergence", "recording_layout", "run_convergence"]

COMPARISON_LOADS = ("reference", "tip-force:100@0.25", "tip-torque:5")
QUANTITIES = (
    ("vertical_displacement_m", "station vertical displacement", 1e3, "mm"),
    ("twist_deg", "station twist", 1.0, "deg"),
)


@dataclass(frozen=True)
class Fem3dConvergence:
    """The plan of the study (`foilfsi.studies.mesh_convergence.ConvergencePlan`): the case's three mesh
    levels, each factorized once and solved under the named loads.
    """

    name: str = "fem3d"
    loads: tuple[str, ...] = COMPARISON_LOADS
    figure_size: tuple[float, float] = (4.2 * len(COMPARISON_LOADS), 6.4)

    def levels(self, setup: CaseSetup) -> tuple[MeshLevel, ...]:
        """Coarse, medium, fine."""
        return tuple(MeshLevel)

    def solve(self, setup: CaseSetup, level: MeshLevel) -> dict[str, Any]:
        """Mesh, build and factorize the level, solve every load: the level's station and tip results."""
        from fem3d import build_foil_model, foil_mesh

        start = time.perf_counter()
        mesh = foil_mesh(setup.case, level, settings=setup.fem3d)
        meshed = time.perf_counter()
        model = build_foil_model(setup.case, mesh, settings=setup.fem3d)
        results = {}
        solve_time = model.times["factorize"]
        for name in self.loads:
            solve_start = time.perf_counter()
            response = model.solve(model.load_vector(parse_load(name)))
            solve_time += time.perf_counter() - solve_start
            station, tip = model.station_motion(response), model.tip_motion(response)
            results[name] = {
                "vertical_displacement_m": station.vertical_displacement,
                "twist_deg": station.twist_deg,
                "tip_displacement_m": tip.displacement.tolist(),
                "tip_twist_deg": tip.twist_deg,
                "backward_error": response.backward_error,
            }
        return {
            "level": level.value,
            "n_dofs": model.n_dofs,
            "n_tetrahedra": len(mesh.tetrahedra),
            "element_size_m": mesh.element_size,
            "time_s": {
                "mesh": meshed - start,
                "assemble": model.times["assemble"],
                "solve": solve_time,
                "total": time.perf_counter() - start,
            },
            "results": results,
        }

    def size(self, record: Mapping[str, Any]) -> float:
        """The level's element size, m."""
        return float(record["element_size_m"])

    def series(self, setup: CaseSetup, levels: Sequence[Mapping[str, Any]]) -> dict[str, QuantitySeries]:
        """The station's vertical displacement and twist under each load."""
        return {
            f"{load}/{key}": QuantitySeries(tuple(level["results"][load][key] for level in levels))
            for load in self.loads
            for key, *_ in QUANTITIES
        }

    def record(
        self, setup: CaseSetup, levels: list[dict[str, Any]], quantities: dict[str, dict[str, Any]]
    ) -> dict[str, Any]:
        """The study's record."""
        return {
            "study": self.name,
            "case": setup.name,
            "loads": list(self.loads),
            "levels": levels,
            "quantities": quantities,
            "gci_fine_max": max(q["gci_fine"] for q in quantities.values()),
            "comparison_level": MeshLevel.FINE.value,
        }

    def draw(self, figure: Any, record: Mapping[str, Any]) -> None:
        """Each quantity against the element size under each load, with its Richardson value."""
        loads = record["loads"]
        axes = figure.subplots(len(QUANTITIES), len(loads), squeeze=False)
        for row, (key, label, scale, unit) in enumerate(QUANTITIES):
            for col, load in enumerate(loads):
                study = record["quantities"][f"{load}/{key}"]
                ax = axes[row][col]
                h = [1e3 * s for s in study["sizes"]]
                ax.plot(h, [scale * v for v in study["values"]], "o-", label="3D levels")
                ax.axhline(scale * study["extrapolated"], color="k", ls="--", lw=0.8, label="Richardson")
                ax.set_xlabel("element size h (mm)")
                ax.set_ylabel(f"{label} ({unit})")
                ax.set_title(
                    f"{load}\np = {study['observed_order']:.2f}, GCI = {100 * study['gci_fine']:.2f} %", fontsize=9
                )
                ax.invert_xaxis()
                ax.grid(alpha=0.3)
        axes[0][0].legend(fontsize=8)
        figure.suptitle(f"fem3d mesh convergence, case {record['case']}")


def run_convergence(setup: CaseSetup, out_dir: str | Path) -> dict[str, Any]:
    """Solve the three levels, compute order/GCI of the station results, write JSON and PNG."""
    return run_mesh_convergence(Fem3dConvergence(), setup, out_dir)


def format_convergence(record: dict[str, Any]) -> str:
    """A short table of the study."""
    lines = [f"fem3d mesh convergence ({record['case']}), GCI of the finest level (Roache, Fs = 1.25):"]
    lines.append(
        "  levels: "
        + ", ".join(
            f"{lv['level']} {lv['n_dofs']} DOFs h={1e3 * lv['element_size_m']:.2f} mm" for lv in record["levels"]
        )
    )
    for name, study in record["quantities"].items():
        load, key = name.split("/")
        scale, unit = (1e3, "mm") if key.endswith("_m") else (1.0, "deg")
        values = ", ".join(f"{scale * v:.5g}" for v in study["values"])
        lines.append(
            f"  {load:22s} {key:24s} {values} {unit} -> {scale * study['extrapolated']:.5g}; "
            f"p = {study['observed_order']:.2f}, GCI = {100 * study['gci_fine']:.3f} %"
        )
    lines.append(
        f"  largest GCI {100 * record['gci_fine_max']:.3f} % (files: {record['files']['json']}, {record['files']['png']})"
    )
    return "\n".join(lines)


def recording_layout(record: dict[str, Any]) -> ConvergenceLayout:
    """How `foilfsi.recording.record_convergence` shows the study: against the element size, the station's
    vertical displacement and twist under each load in two plots, the levels table.
    """
    loads = record["loads"]
    groups = tuple(QuantityGroup(label, {f"{load}/{key}": load for load in loads}) for key, label, *_ in QUANTITIES)
    levels = record["levels"]
    return ConvergenceLayout(
        title=f"fem3d mesh convergence, case {record['case']}",
        sizes=tuple(level["element_size_m"] for level in levels),
        size_timeline="element size (µm)",
        size_scale=1e6,
        groups=groups,
        level_rows=tuple(
            {
                "level": level["level"],
                "element size (mm)": 1e3 * level["element_size_m"],
                "tetrahedra": level["n_tetrahedra"],
                "DOFs": level["n_dofs"],
                "mesh (s)": level["time_s"]["mesh"],
                "assemble (s)": level["time_s"]["assemble"],
                "solve (s)": level["time_s"]["solve"],
                "total (s)": level["time_s"]["total"],
            }
            for level in levels
        ),
        notes=(
            "Station vertical displacement in m and twist in deg (foil frame), at the case's measuring "
            "station; loads: `reference` (gravity and buoyancy), `tip-force:100@0.25` (100 N up at the "
            "quarter chord), `tip-torque:5` (5 N m nose-up).",
            f"Largest GCI: {100 * record['gci_fine_max']:.3g} %; the 1D-3D comparison uses the "
            f"{record['comparison_level']} level.",
        ),
    )
