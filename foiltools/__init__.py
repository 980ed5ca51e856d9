"""The shared bottom layer: numerical and file tools every foilfsi package may use.

It knows nothing of hydrofoils; heavy third-party modules (gmsh) are imported inside the functions.
"""

from foiltools.gmsh_session import gmsh_session, kept_signal_handlers

__all__ = ["gmsh_session", "kept_signal_handlers"]
