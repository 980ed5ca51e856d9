"""Reading recordings back (tests, inspection): series, components and the stored blueprint."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from foilfsi.recording.streams import ITERATION
from foiltools.arrays import FloatArray

__all__ = [
    "read_blueprint_containers",
    "read_blueprint_views",
    "read_component",
    "read_series",
]

# --- reading recordings back (tests, inspection) -------------------------------------------------


def read_series(path: str | Path, entity: str, timeline: str = ITERATION) -> tuple[NDArray[np.int64], FloatArray]:
    """The (times, values) of a scalar series logged with `log_history`, sorted by time."""
    import pyarrow.compute as pc
    from rerun.chunk import RrdReader

    times, values = [], []
    for chunk in RrdReader(path).store().stream().filter(content=entity, is_static=False).to_chunks():
        batch = chunk.to_record_batch()
        if "Scalars:scalars" not in batch.schema.names or timeline not in batch.schema.names:
            continue
        times.append(batch.column(timeline).to_numpy())
        values.append(pc.list_flatten(batch.column("Scalars:scalars")).to_numpy())
    if not times:
        raise KeyError(f"no scalar series {entity!r} on timeline {timeline!r} in {path}")
    t = np.concatenate(times).astype(np.int64)
    v = np.concatenate(values).astype(float)
    order = np.argsort(t, kind="stable")
    return t[order], v[order]


def read_component(path: str | Path, entity: str, component: str, *, static: bool | None = None) -> list[Any]:
    """Every logged value of one component of an entity (``"Mesh3D:vertex_positions"``, ``"pressure_pa"``,
    ``"BarChart:values"``, ...), in file order, as numpy arrays (lists flattened) or python values.
    """
    from rerun.chunk import RrdReader

    stream = RrdReader(path).store().stream().filter(content=entity)
    if static is not None:
        stream = stream.filter(is_static=static)
    found: list[Any] = []
    for chunk in stream.to_chunks():
        batch = chunk.to_record_batch()
        if component not in batch.schema.names:
            continue
        column = batch.column(component)
        for row in range(batch.num_rows):
            cell = column[row]
            if not cell.is_valid:
                continue
            value = cell.as_py()
            if isinstance(value, list) and value and isinstance(value[0], dict) and "buffer" in value[0]:
                tensor = value[0]
                found.append(np.asarray(tensor["buffer"]).reshape(tensor["shape"]))
            elif isinstance(value, list) and len(value) == 1 and isinstance(value[0], str):
                found.append(value[0])
            else:
                found.append(np.asarray(value))
    return found


_CONTAINER_KINDS = {1: "tabs", 2: "horizontal", 3: "vertical", 4: "grid"}


def _blueprint_entities(path: str | Path) -> dict[str, dict[str, Any]]:
    """Every blueprint entity (``/view/<id>``, ``/container/<id>``) with its components' first values."""
    from rerun.chunk import RrdReader

    reader = RrdReader(path)
    entities: dict[str, dict[str, Any]] = {}
    for blueprint in reader.blueprints():
        for chunk in reader.stream(store=blueprint).to_chunks():
            batch = chunk.to_record_batch()
            values = entities.setdefault(str(chunk.entity_path), {})
            for name in batch.schema.names:
                if ":" in name:
                    cell = batch.column(name)[batch.num_rows - 1]
                    values[name] = cell.as_py() if cell.is_valid else None
    return entities


def read_blueprint_views(path: str | Path) -> dict[str, tuple[str, str]]:
    """The views of the blueprint stored in a recording: ``{display name: (class, origin)}``."""
    views = {}
    for entity, values in _blueprint_entities(path).items():
        if "ViewBlueprint:class_identifier" in values:
            name = (values.get("ViewBlueprint:display_name") or [entity])[0]
            views[name] = (values["ViewBlueprint:class_identifier"][0], values["ViewBlueprint:space_origin"][0])
    return views


def read_blueprint_containers(path: str | Path) -> list[tuple[str, str, list[str]]]:
    """The containers of the stored blueprint: ``[(kind, display name, [child display names])]``.

    ``kind`` is ``tabs``, ``horizontal``, ``vertical`` or ``grid``; a Horizontal container holding the
    1D and 3D views is what "side by side" means.
    """
    entities = _blueprint_entities(path)

    def display(child: str) -> str:
        values = entities.get("/" + child.lstrip("/"), {})
        name = values.get("ViewBlueprint:display_name") or values.get("ContainerBlueprint:display_name")
        return name[0] if name else child

    containers = []
    for entity, values in entities.items():
        if "ContainerBlueprint:container_kind" in values:
            kind = _CONTAINER_KINDS.get(int(values["ContainerBlueprint:container_kind"][0]), "?")
            name = (values.get("ContainerBlueprint:display_name") or [entity])[0]
            children = [display(child) for child in values.get("ContainerBlueprint:contents") or []]
            containers.append((kind, name, children))
    return containers
