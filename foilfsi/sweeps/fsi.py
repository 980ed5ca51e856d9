"""The case function of FSI sweeps: `coupling.fsi.run_fsi` on one `SweepCase`, with its recording.

Each case is the coupled solve of `coupling.fsi.run_fsi` (no-flow reference state, then the
partitioned loop); it returns its ``fsi`` record (docs/cli.md: ``cl``, ``relative.station``,
``iterations``, ``history``, ``time_s``, ...) and writes its rerun recording. The rigid buoyancy-shaped solve ("Archimede") of
``foilfsi fsi`` is skipped: the sweep's figures do not use it.

The structural model (section analysis, beam or 3D mesh, transfers) does not depend on the flow
condition, so each worker process keeps the last few it prepared and reuses one when the next case has
the same structure and the same fluid mesh; results are identical either way (tested: a sweep on a
cluster matches the serial run value for value).
"""

from __future__ import annotations

import collections
import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np

from foilfsi.sweeps.definition import SweepCase, canonical_form

__all__ = ["PREPARED_STRUCTURES_KEPT", "run_fsi_case"]

# Prepared structures kept per process: a lay-up sweep alternates between a few of them at most
# between angles, and a 3D model can take hundreds of MB.
PREPARED_STRUCTURES_KEPT = 2

_prepared: collections.OrderedDict[str, tuple[Any, Any]] = collections.OrderedDict()


def _structure_key(case: SweepCase) -> str:
    """Hash of what the prepared structure depends on: the setup without its test matrix, and the model."""
    content = canonical_form(case.setup.replaced(case=dataclasses.replace(case.case, source="")))
    del content["case"]["conditions"]  # the test matrix: the prepared structure does not depend on it
    text = json.dumps({"model": case.model.value, "case": content}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _prepared_structure(case: SweepCase, fluid: Any) -> Any:
    """The structure prepared for ``fluid``'s mesh, reused while the setup and the fluid mesh are the same."""
    from foilfsi.runs import prepared_structure

    key = _structure_key(case)
    vertices = np.asarray(fluid.reference_vertices)
    kept = _prepared.get(key)
    if kept is not None and kept[0].shape == vertices.shape and np.array_equal(kept[0], vertices):
        _prepared.move_to_end(key)
        return kept[1]
    structure = prepared_structure(case.setup, case.model, fluid)
    _prepared[key] = (vertices.copy(), structure)
    while len(_prepared) > PREPARED_STRUCTURES_KEPT:
        _prepared.popitem(last=False)
    return structure


def run_fsi_case(case: SweepCase, recording: Path) -> dict[str, Any]:
    """Coupled FSI of one sweep case; returns the ``fsi`` record and writes its rerun recording.

    The recording (`foilfsi.recording.record_fsi`, written atomically at ``recording``) holds the
    iteration histories, the deformed surfaces, the panel pressures and the free surface, like the one
    of ``foilfsi fsi --out``, with the sweep's parameters among its properties.

    Raises
    ------
    ConvergenceError
        When the coupling does not converge (the sweep records it with its history).
    """
    from foilfsi.observers import ObservedFluid, ObservedStructure, coupled_run_fields
    from foilfsi.provenance import case_record, software_versions
    from foilfsi.recording import record_fsi
    from foilfsi.runs import prepared_fluid, run_fsi

    condition = case.condition
    fluid = ObservedFluid(prepared_fluid(case.setup, condition))
    structure = ObservedStructure(_prepared_structure(case, fluid))
    result = run_fsi(case.setup, case.model, condition, structure=structure, fluid=fluid, archimede=False)
    record = result.as_dict()
    fields, _ = coupled_run_fields(case.setup, structure, fluid, result.iterations, case.setup.fem3d.level)
    record_fsi(
        result,
        recording,
        recording_id=case.name,
        properties={
            "case": case_record(case.case),
            "condition": record["condition"],
            "sweep": case.parameters(),
            "versions": software_versions(),
        },
        fields=fields,
    )
    return record
