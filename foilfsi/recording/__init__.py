"""Rerun recordings (``.rrd`` files) of foilfsi results: a small API the commands and studies call.

- `streams`: files and streams (`open_recording`, atomic; `open_viewer`), the properties, and the
  logging primitives (surfaces, face fields, centerlines, histories, distributions, markdown) with
  the layout conventions of every recording;
- `fsi`: `record_fsi`, one FSI run: tip displacement, force and residual histories on ``iteration``,
  the deformed surfaces, pressures and free surface, a markdown summary;
- `convergence`: `record_convergence`, one mesh-convergence study: each quantity's difference to its
  Richardson (or finest) value and its GCI against the mesh size, in groups (`ConvergenceLayout`);
- `reading`: reading a recording back (tests, inspection).

The compare study and the suite build their recordings from the primitives
(`foilfsi.studies.compare.recording`, `foilfsi.studies.suite.recording`).
"""

from foilfsi.recording.convergence import (
    LIMIT_ENTITY,
    ConvergenceLayout,
    QuantityDifferences,
    QuantityGroup,
    convergence_blueprint,
    convergence_quantities,
    convergence_summary,
    entity_name,
    quantity_differences,
    record_convergence,
)
from foilfsi.recording.fsi import (
    fsi_blueprint,
    record_fsi,
)
from foilfsi.recording.reading import (
    read_blueprint_containers,
    read_blueprint_views,
    read_component,
    read_series,
)
from foilfsi.recording.streams import (
    APPLICATION_ID,
    ITERATION,
    MODEL_COLORS,
    RecordingFile,
    RecordingKind,
    colliding_names,
    colormap,
    column_name,
    flattened,
    log_centerline,
    log_distribution,
    log_face_field,
    log_history,
    log_markdown,
    log_properties,
    log_series_style,
    log_surface,
    log_surface_topology,
    log_world,
    open_recording,
    open_viewer,
    triangulated,
    viewer_available,
)

__all__ = [
    "APPLICATION_ID",
    "ITERATION",
    "LIMIT_ENTITY",
    "MODEL_COLORS",
    "ConvergenceLayout",
    "QuantityDifferences",
    "QuantityGroup",
    "RecordingFile",
    "RecordingKind",
    "colliding_names",
    "colormap",
    "column_name",
    "convergence_blueprint",
    "convergence_quantities",
    "convergence_summary",
    "entity_name",
    "flattened",
    "fsi_blueprint",
    "log_centerline",
    "log_distribution",
    "log_face_field",
    "log_history",
    "log_markdown",
    "log_properties",
    "log_series_style",
    "log_surface",
    "log_surface_topology",
    "log_world",
    "open_recording",
    "open_viewer",
    "quantity_differences",
    "read_blueprint_containers",
    "read_blueprint_views",
    "read_component",
    "read_series",
    "record_convergence",
    "record_fsi",
    "triangulated",
    "viewer_available",
]
