"""Classic linear shell benchmarks (MacNeal & Harder 1985; Belytschko et al. 1985).

* Scordelis-Lo roof: ``R = 25``, ``L = 50``, opening half-angle 40 deg,
  ``t = 0.25``, ``E = 4.32e8``, ``nu = 0``, self weight 90 per unit area, rigid
  diaphragms at the curved ends, free straight edges.  Reference: vertical
  displacement 0.3024 at the midpoint of a free edge (MacNeal & Harder's
  normalization value; 0.3086 is the deep-shell Kirchhoff series solution, the
  shear-deformable elements of the benchmark literature converge to 0.3024,
  so a Reissner-Mindlin model is compared with 0.3024).
* Pinched cylinder with end diaphragms: ``R = 300``, ``L = 600``, ``t = 3``,
  ``E = 3e6``, ``nu = 0.3``, two opposite unit loads at mid-length.
  Reference: radial displacement 1.8248e-5 under a load.

Units are those of the benchmark definitions (consistent, dimensionless).
Both are solved on one symmetric part (a quarter of the roof, an octant of
the cylinder) on structured ``n x n`` meshes of the cylindrical patch.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .material import ShellMaterial
from .mesh import ShellMesh, mesh_from_arrays
from .model import ShellOptions, solve_shell
from .spec import Fix, PointLoad, SurfaceLoad, on_marker

__all__ = [
    "BenchmarkResult",
    "PINCHED_CYLINDER_REFERENCE",
    "SCORDELIS_LO_REFERENCE",
    "cylinder_patch_mesh",
    "pinched_cylinder",
    "rectangle_mesh",
    "scordelis_lo",
]

SCORDELIS_LO_REFERENCE = 0.3024
PINCHED_CYLINDER_REFERENCE = 1.8248e-5


@dataclass(frozen=True)
class BenchmarkResult:
    """One benchmark solve.

    Attributes
    ----------
    name : str
    n : int
        Elements along each side of the structured patch (2 n^2 triangles).
    h : float
        Largest element edge length (benchmark units).
    value, reference, rel_error : float
        Computed and reference displacement magnitudes; ``|value/reference - 1|``.
    n_dofs : int
    runtime_s : float
        Wall time of mesh, assembly and solve [s].
    """

    name: str
    n: int
    h: float
    value: float
    reference: float
    rel_error: float
    n_dofs: int
    runtime_s: float


def cylinder_patch_mesh(R: float, length: float, phi_max: float, nx: int, nphi: int,
                        comm=None) -> ShellMesh:
    """Structured triangles on ``x in [0, length]``, ``phi in [0, phi_max]``.

    Points are ``(x, R sin(phi), R cos(phi))``; each quad is split along
    alternating diagonals (a "union jack"-free, direction-balanced pattern).
    """
    xs = np.linspace(0.0, length, nx + 1)
    ps = np.linspace(0.0, phi_max, nphi + 1)
    X, PH = np.meshgrid(xs, ps, indexing="ij")
    pts = np.column_stack([X.ravel(), R * np.sin(PH.ravel()), R * np.cos(PH.ravel())])
    idx = np.arange((nx + 1) * (nphi + 1)).reshape(nx + 1, nphi + 1)
    tris = []
    for i in range(nx):
        for j in range(nphi):
            a, b, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            if (i + j) % 2 == 0:
                tris += [(a, b, c), (a, c, d)]
            else:
                tris += [(a, b, d), (b, c, d)]
    return mesh_from_arrays(pts, np.array(tris), comm=comm)


def rectangle_mesh(a: float, b: float, nx: int, ny: int, comm=None) -> ShellMesh:
    """Flat structured triangles on ``[0, a] x [0, b]`` in the plane ``z = 0`` [m]."""
    xs, ys = np.linspace(0.0, a, nx + 1), np.linspace(0.0, b, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    idx = np.arange(X.size).reshape(nx + 1, ny + 1)
    tris = []
    for i in range(nx):
        for j in range(ny):
            p, q, r, s = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            tris += [(p, q, r), (p, r, s)] if (i + j) % 2 == 0 else [(p, q, s), (q, r, s)]
    return mesh_from_arrays(pts, np.array(tris), comm=comm)


def _plane(axis: int, value: float, tol: float = 1e-8):
    def marker(x: np.ndarray) -> np.ndarray:
        return np.abs(x[axis] - value) <= tol * max(1.0, abs(value))
    return marker


def _max_edge(R: float, length: float, phi_max: float, nx: int, nphi: int) -> float:
    dx, ds = length / nx, 2 * R * math.sin(phi_max / nphi / 2)
    return math.hypot(dx, ds)


def scordelis_lo(n: int, options: ShellOptions | None = None, comm=None) -> BenchmarkResult:
    """Scordelis-Lo roof on a quarter model with ``n x n`` quads (``2 n^2`` triangles)."""
    t0 = time.perf_counter()
    R, half_length, phi_max = 25.0, 25.0, math.radians(40.0)
    sm = cylinder_patch_mesh(R, half_length, phi_max, n, n, comm=comm)
    mat = ShellMaterial(E=4.32e8, nu=0.0, thickness=0.25)
    diaphragm = on_marker(_plane(0, 0.0))
    mid = on_marker(_plane(0, half_length))
    crown = on_marker(_plane(1, 0.0))
    fixes = [
        Fix(diaphragm, "u", (1, 2)), Fix(diaphragm, "theta", (0,)),
        Fix(mid, "u", (0,)), Fix(mid, "theta", (1, 2)),
        Fix(crown, "u", (1,)), Fix(crown, "theta", (0, 2)),
    ]
    loads = [SurfaceLoad((0.0, 0.0, -90.0))]
    sol = solve_shell(sm, mat, fixes, loads, options)
    point = (half_length, R * math.sin(phi_max), R * math.cos(phi_max))
    value = -float(sol.displacement_at(point)[2])
    ref = SCORDELIS_LO_REFERENCE
    return BenchmarkResult("scordelis_lo", n, _max_edge(R, half_length, phi_max, n, n), value,
                           ref, abs(value / ref - 1), sol.n_dofs, time.perf_counter() - t0)


def pinched_cylinder(n: int, options: ShellOptions | None = None,
                     comm=None) -> BenchmarkResult:
    """Pinched cylinder with end diaphragms on an octant with ``n x n`` quads."""
    t0 = time.perf_counter()
    R, half_length, phi_max = 300.0, 300.0, math.pi / 2
    sm = cylinder_patch_mesh(R, half_length, phi_max, n, n, comm=comm)
    mat = ShellMaterial(E=3.0e6, nu=0.3, thickness=3.0)
    diaphragm = on_marker(_plane(0, 0.0))
    mid = on_marker(_plane(0, half_length))
    sym_y = on_marker(_plane(1, 0.0, 1e-10))
    sym_z = on_marker(lambda x: np.abs(x[2]) <= 1e-8 * R)
    fixes = [
        Fix(diaphragm, "u", (1, 2)), Fix(diaphragm, "theta", (0,)),
        Fix(mid, "u", (0,)), Fix(mid, "theta", (1, 2)),
        Fix(sym_y, "u", (1,)), Fix(sym_y, "theta", (0, 2)),
        Fix(sym_z, "u", (2,)), Fix(sym_z, "theta", (0, 1)),
    ]
    point = (half_length, 0.0, R)
    loads = [PointLoad(point, (0.0, 0.0, -0.25), tol=1e-6)]
    sol = solve_shell(sm, mat, fixes, loads, options)
    value = -float(sol.displacement_at(point)[2])
    ref = PINCHED_CYLINDER_REFERENCE
    return BenchmarkResult("pinched_cylinder", n, _max_edge(R, half_length, phi_max, n, n),
                           value, ref, abs(value / ref - 1), sol.n_dofs,
                           time.perf_counter() - t0)
