"""Faceted shell finite elements (DOLFINx), linear and geometrically nonlinear, and the
Kresling scenes on them (three-point bend, axial snap).

Heavy packages (dolfinx, petsc4py, mpi4py) are imported inside the functions that need them,
never at package import.  This module exports the public names of the linear model; every
other name is imported from its module.  See ``docs/shell_fe.md``.

Layout (the subpackages group the modules by subject; the import layers of
``docs/STANDARDS.md`` cut across them):

* ``element/`` -- the element in UFL: ``options`` (:class:`ShellOptions`), ``frames``,
  ``material``, ``membrane`` (the bar-consistent membrane), ``forms`` (the linear energy
  forms), ``kinematics`` (the nonlinear strains and energy).
* ``problem/`` -- a problem on a mesh: ``mesh``, ``spec`` (supports, loads, locators),
  ``nonlinear_spec`` (line moments, Newton options, the path record), ``linear``
  (assembly and :func:`solve_shell`), ``nonlinear`` (a split module: ``shell``, the
  ``NonlinearShell`` with its residual, tangent, reactions and probes, and ``path``, its
  set-up and Newton path).
* ``linalg/`` -- ``solve`` (the direct solve, :class:`SolverError`), ``inertia`` (the MUMPS
  LDL^T with its negative pivots, the round-off floor).
* ``continuation/`` -- ``arc_length`` (a split module: options and records, the step's
  parts, the stepper), ``branch_switching`` (eigenpairs of the tangent, the energy
  descent), ``checkpoint`` (the snap path's checkpoints).
* ``verification/`` -- ``linear``, ``nonlinear``, ``snap`` (problems with known answers).
* ``kresling/`` -- ``sections``, ``specimen``, ``scene`` (the meshes and supports of the bend
  and the snap), ``bend``, ``bend_nl``, ``snap`` (a split module: options, result, records,
  path).
* ``availability`` and ``jit`` stay at the top: the command line and the tests import them
  without the FE stack.

A split module (``problem.nonlinear``, ``continuation.arc_length``, ``kresling.snap``) is a
subpackage whose files share their private names (``SPLIT_MODULES`` of
``tests/test_import_directions.py``); every name is imported from the subpackage.

Where this differs from the plan of the redesign: the prescribed-displacement record stays a
private class of ``problem.nonlinear`` and the probes are methods of the nonlinear shell
(moving them out would make private names cross modules); eigenpairs stay in
``continuation.branch_switching`` with the descent that uses them, which, like
``checkpoint``, still imports dolfinx and UFL inside its functions (the continuation has no
problem protocol yet); ``kresling.snap.path`` keeps :func:`kresling_snap_fe` whole, so it is
over 500 lines (the function alone is 620), and the helpers with more than eight arguments
stay in its file because the per-file ignores of the size gates may not grow.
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
