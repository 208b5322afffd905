"""One-line error when the optional FE stack is missing."""

from __future__ import annotations

import importlib.util

INSTALL_HINT = "pip install -e '.[fe]'  (gmsh, meshio, pyvista, matplotlib, dolfinx-solver-real)"


def fe_available() -> bool:
    return all(importlib.util.find_spec(m) is not None
               for m in ("dolfinx_solver", "gmsh", "meshio"))


def require_fe() -> None:
    """Raise a ValueError with the install command if the FE stack cannot be imported."""
    if not fe_available():
        raise ValueError(f"the shell FE model needs the fe extra: {INSTALL_HINT}")
