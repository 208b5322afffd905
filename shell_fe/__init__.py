"""Linear faceted shell finite elements (DOLFINx) and the Kresling three-point bend.

Heavy packages (dolfinx, petsc4py, mpi4py) are imported inside the functions
that need them, never at package import.  See ``docs/shell_fe.md``.
"""

from __future__ import annotations

from .element.material import ShellMaterial
from .problem.linear import ShellOptions, ShellSolution, SolverError, solve_shell, strain_energy_of
from .problem.mesh import ShellMesh, mesh_from_arrays
from .problem.spec import (
    Fix,
    LineLoad,
    Locator,
    PointLoad,
    SurfaceLoad,
    at_point,
    on_marker,
    on_regions,
)

__all__ = [
    "Fix",
    "LineLoad",
    "Locator",
    "PointLoad",
    "ShellMaterial",
    "ShellMesh",
    "ShellOptions",
    "ShellSolution",
    "SolverError",
    "SurfaceLoad",
    "at_point",
    "mesh_from_arrays",
    "on_marker",
    "on_regions",
    "solve_shell",
    "strain_energy_of",
]
