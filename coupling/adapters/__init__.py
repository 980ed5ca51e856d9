"""Adapters that make the solver packages satisfy `coupling.interfaces` (one module per solver)."""

__all__: list[str] = []
