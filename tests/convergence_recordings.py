"""Checks shared by the convergence-command tests: the study's recording against the study's JSON record."""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from foilfsi import recording
from round_off import EPS


def check_convergence_recording(
    path: Path, quantities: Mapping[str, Mapping[str, Any]], entities: Mapping[str, str], timeline: str
) -> str:
    """Assert that ``path`` plots each quantity of ``entities`` ({record name: entity}) as its difference
    in % to the record's Richardson value (finest value when the order is undefined) against the sizes,
    that the summary has no Python reprs and that entity parts survive rerun's name normalisation
    (``.``, ``-``, spaces to ``_``) unchanged; return the summary.

    Round-off: the recording stores the float64 differences 100 (v - v_ref) / |v_ref| that the record's
    values give, computed once each way; an other order of the operations (100 v / |v_ref| first)
    rounds at most a few times on 100 |v| / |v_ref|, so 16 eps of that (measured 0).
    """
    from rerun.chunk import RrdReader

    for name, entity in entities.items():
        quantity = quantities[name]
        values = np.asarray(quantity["values"], dtype=float)
        order = quantity.get("observed_order", math.nan)
        reference = quantity["extrapolated"] if math.isfinite(order) else values[-1]
        sizes, logged = recording.read_series(path, entity, timeline=timeline)
        assert len(sizes) == len(values) and np.all(np.diff(sizes) > 0)
        round_off = 16 * EPS * 100.0 * np.abs(values).max() / abs(reference)
        np.testing.assert_allclose(
            logged, (100.0 * (values - reference) / abs(reference))[::-1], rtol=0, atol=round_off
        )
    (summary,) = recording.read_component(path, "/summary", "TextDocument:text")
    assert "array(" not in summary and "{'" not in summary and "## Levels" in summary
    parts = [
        part for chunk in RrdReader(path).store().stream().to_chunks() for part in str(chunk.entity_path).split("/")
    ]
    assert all(re.sub(r"[.\- ]", "_", part) == part for part in parts if not part.startswith("__"))
    views = recording.read_blueprint_views(path)
    assert not any(name.startswith("other quantities") for name in views)  # every quantity is in a named group
    return summary
