"""Verification problems: classic linear shell benchmarks (MacNeal & Harder 1985;
Belytschko et al. 1985) and the meshes used by the patch tests.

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

* Pinched hemisphere with an 18 deg hole (MacNeal & Harder 1985): ``R = 10``,
  ``t = 0.04`` (``R/t = 250``; a thin variant ``t = 0.01``, ``R/t = 1000``),
  ``E = 6.825e7``, ``nu = 0.3``, opposite radial loads 2 (1 on the quarter
  model) on the equator, alternating in sign.  Reference: radial displacement
  0.094 under a load (MacNeal & Harder's value; 0.0924 is also quoted; this
  faceted model converges to 0.0937, and to 0.0921 for ``t = 0.01``).
* Twisted beam (MacNeal & Harder 1985): ``L = 12``, width 1.1, 90 deg twist,
  ``E = 29e6``, ``nu = 0.22``, ``t = 0.32``, clamped root, unit tip load along
  the tip width ("in-plane") or normal to it ("out-of-plane").  References:
  5.424e-3 and 1.754e-3 (MacNeal & Harder).  Thin variant ``t = 0.0032`` with
  tip load 1e-6: 5.256e-3 and 1.294e-3 (Belytschko, Wong & Stolarski 1989, as
  commonly quoted).
* Raasch hook (Knight 1997): two tangent arcs (R 14 over 60 deg, R 46 over
  150 deg), width 20, ``t = 2``, ``E = 3300``, ``nu = 0.35``, unit in-plane
  shear at the free end.  Reference 5.027.

Units are those of the benchmark definitions (consistent, dimensionless).
Structured meshes (:func:`grid_mesh`, alternating diagonals); symmetric parts
where the problem allows it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..element.material import ShellMaterial
from ..element.options import ShellOptions
from ..problem.linear import solve_shell
from ..problem.mesh import ShellMesh, mesh_from_arrays
from ..problem.spec import Fix, LineLoad, PointLoad, SurfaceLoad, at_point, on_marker

__all__ = [
    "HEMISPHERE_REFERENCE",
    "PINCHED_CYLINDER_REFERENCE",
    "RAASCH_HOOK_REFERENCE",
    "SCORDELIS_LO_REFERENCE",
    "TWISTED_BEAM_REFERENCE",
    "BenchmarkResult",
    "cylinder_patch_mesh",
    "grid_mesh",
    "pinched_cylinder",
    "pinched_hemisphere",
    "raasch_hook",
    "rectangle_mesh",
    "scordelis_lo",
    "twisted_beam",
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
    assemble_s, solve_s : float
        Wall time of the assembly and of the factorization + solve [s].
    """

    name: str
    n: int
    h: float
    value: float
    reference: float
    rel_error: float
    n_dofs: int
    runtime_s: float
    assemble_s: float = float("nan")
    solve_s: float = float("nan")

    @classmethod
    def of_solve(
        cls, name: str, n: int, h: float, value: float, reference: float, sol, t0: float
    ) -> BenchmarkResult:
        """The result of a benchmark solved by ``sol`` (a ShellSolution) since ``t0``."""
        return cls(
            name,
            n,
            h,
            value,
            reference,
            abs(value / reference - 1),
            sol.n_dofs,
            time.perf_counter() - t0,
            sol.assemble_time,
            sol.solve_time,
        )


def cylinder_patch_mesh(
    R: float, length: float, phi_max: float, nx: int, nphi: int, comm=None
) -> ShellMesh:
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
        Fix(diaphragm, "u", (1, 2)),
        Fix(diaphragm, "theta", (0,)),
        Fix(mid, "u", (0,)),
        Fix(mid, "theta", (1, 2)),
        Fix(crown, "u", (1,)),
        Fix(crown, "theta", (0, 2)),
    ]
    loads = [SurfaceLoad((0.0, 0.0, -90.0))]
    sol = solve_shell(sm, mat, fixes, loads, options)
    point = (half_length, R * math.sin(phi_max), R * math.cos(phi_max))
    value = -float(sol.displacement_at(point)[2])
    ref = SCORDELIS_LO_REFERENCE
    return BenchmarkResult.of_solve(
        "scordelis_lo", n, _max_edge(R, half_length, phi_max, n, n), value, ref, sol, t0
    )


def pinched_cylinder(n: int, options: ShellOptions | None = None, comm=None) -> BenchmarkResult:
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
        Fix(diaphragm, "u", (1, 2)),
        Fix(diaphragm, "theta", (0,)),
        Fix(mid, "u", (0,)),
        Fix(mid, "theta", (1, 2)),
        Fix(sym_y, "u", (1,)),
        Fix(sym_y, "theta", (0, 2)),
        Fix(sym_z, "u", (2,)),
        Fix(sym_z, "theta", (0, 1)),
    ]
    point = (half_length, 0.0, R)
    loads = [PointLoad(point, (0.0, 0.0, -0.25), tol=1e-6)]
    sol = solve_shell(sm, mat, fixes, loads, options)
    value = -float(sol.displacement_at(point)[2])
    ref = PINCHED_CYLINDER_REFERENCE
    return BenchmarkResult.of_solve(
        "pinched_cylinder", n, _max_edge(R, half_length, phi_max, n, n), value, ref, sol, t0
    )


HEMISPHERE_REFERENCE = 0.094
TWISTED_BEAM_REFERENCE = {
    (0.32, "in_plane"): 5.424e-3,
    (0.32, "out_of_plane"): 1.754e-3,
    (0.0032, "in_plane"): 5.256e-3,
    (0.0032, "out_of_plane"): 1.294e-3,
}
RAASCH_HOOK_REFERENCE = 5.027


def grid_mesh(points: np.ndarray, comm=None) -> ShellMesh:
    """Structured triangles on a ``(n1 + 1, n2 + 1, 3)`` grid of points.

    Every quad is split along alternating diagonals (direction-balanced).
    """
    n1, n2 = points.shape[0] - 1, points.shape[1] - 1
    idx = np.arange((n1 + 1) * (n2 + 1)).reshape(n1 + 1, n2 + 1)
    tris = []
    for i in range(n1):
        for j in range(n2):
            a, b, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            tris += [(a, b, c), (a, c, d)] if (i + j) % 2 == 0 else [(a, b, d), (b, c, d)]
    return mesh_from_arrays(points.reshape(-1, 3), np.array(tris), comm=comm)


def pinched_hemisphere(
    n: int, thickness: float = 0.04, options: ShellOptions | None = None, comm=None
) -> BenchmarkResult:
    """Pinched hemisphere with an 18 deg hole, quarter model, ``n x n`` quads.

    ``R = 10``, ``E = 6.825e7``, ``nu = 0.3``; load 1 outward along ``x`` at
    ``(R, 0, 0)`` and 1 inward along ``y`` at ``(0, R, 0)`` (the quarter of the
    +-2 loads); symmetry on ``y = 0`` and ``x = 0``, ``u_z = 0`` at one hole
    node.  Value: ``u_x`` at ``(R, 0, 0)``.  The load scales with ``t^3``
    relative to ``t = 0.04`` so that the value stays O(0.1) for the thin variant.
    """
    t0 = time.perf_counter()
    R = 10.0
    th = np.linspace(math.radians(18.0), math.pi / 2, n + 1)  # polar angle from the z axis
    ph = np.linspace(0.0, math.pi / 2, n + 1)
    TH, PH = np.meshgrid(th, ph, indexing="ij")
    pts = np.stack(
        [R * np.sin(TH) * np.cos(PH), R * np.sin(TH) * np.sin(PH), R * np.cos(TH)], axis=2
    )
    sm = grid_mesh(pts, comm=comm)
    mat = ShellMaterial(E=6.825e7, nu=0.3, thickness=thickness)
    sym_y = on_marker(lambda x: np.abs(x[1]) <= 1e-9 * R)  # plane y = 0
    sym_x = on_marker(lambda x: np.abs(x[0]) <= 1e-9 * R)  # plane x = 0
    top = tuple(pts[0, n // 2])
    fixes = [
        Fix(sym_y, "u", (1,)),
        Fix(sym_y, "theta", (0, 2)),
        Fix(sym_x, "u", (0,)),
        Fix(sym_x, "theta", (1, 2)),
        Fix(at_point(top, 1e-9 * R), "u", (2,)),
    ]
    p = (thickness / 0.04) ** 3
    loads = [
        PointLoad((R, 0.0, 0.0), (p, 0.0, 0.0), tol=1e-9 * R),
        PointLoad((0.0, R, 0.0), (0.0, -p, 0.0), tol=1e-9 * R),
    ]
    sol = solve_shell(sm, mat, fixes, loads, options)
    value = float(sol.displacement_at((R, 0.0, 0.0), tol=1e-9 * R)[0])
    ref = HEMISPHERE_REFERENCE
    h = float(max(R * (th[1] - th[0]), R * (ph[1] - ph[0])))
    return BenchmarkResult.of_solve(f"pinched_hemisphere_t{thickness:g}", n, h, value, ref, sol, t0)


def twisted_beam(
    n: int,
    thickness: float = 0.32,
    load: str = "in_plane",
    options: ShellOptions | None = None,
    comm=None,
) -> BenchmarkResult:
    """MacNeal-Harder twisted beam on ``n x 6 n`` quads (``n`` across the width).

    Mid-surface ``(x, s cos a, s sin a)``, ``a = (pi/2) x / L``, ``s in [-w/2, w/2]``;
    clamped at ``x = 0``; tip force ``P`` (1 for ``t = 0.32``, scaled with ``t^3``)
    spread uniformly along the tip edge, along the tip width (``"in_plane"``, global
    ``z``) or normal to it (``"out_of_plane"``, global ``y``).  Value: tip-centre
    displacement along the load (references at the published loads, scaled with
    ``P``: 1 for ``t = 0.32``, 1e-6 for ``t = 0.0032``).
    """
    t0 = time.perf_counter()
    L, w = 12.0, 1.1
    xs = np.linspace(0.0, L, 6 * n + 1)
    ss = np.linspace(-w / 2, w / 2, n + 1)
    X, S = np.meshgrid(xs, ss, indexing="ij")
    A = 0.5 * math.pi * X / L
    pts = np.stack([X, S * np.cos(A), S * np.sin(A)], axis=2)
    sm = grid_mesh(pts, comm=comm)
    mat = ShellMaterial(E=29.0e6, nu=0.22, thickness=thickness)
    root = on_marker(_plane(0, 0.0))
    tip = on_marker(_plane(0, L))
    P = (thickness / 0.32) ** 3
    if load == "in_plane":
        direction = np.array([0.0, 0.0, 1.0])
    elif load == "out_of_plane":
        direction = np.array([0.0, 1.0, 0.0])
    else:
        raise ValueError(f"load must be 'in_plane' or 'out_of_plane', got {load!r}")
    fixes = [Fix(root, "u"), Fix(root, "theta")]
    loads = [LineLoad(tip, tuple(P / w * direction))]
    sol = solve_shell(sm, mat, fixes, loads, options)
    value = float(sol.displacement_at((L, 0.0, 0.0)) @ direction)
    if (thickness, load) not in TWISTED_BEAM_REFERENCE:
        raise ValueError(f"no reference for t = {thickness}; use 0.32 or 0.0032")
    published_load = 1.0 if thickness == 0.32 else 1e-6
    ref = TWISTED_BEAM_REFERENCE[(thickness, load)] * P / published_load
    h = float(max(L / (6 * n), w / n))
    return BenchmarkResult.of_solve(
        f"twisted_beam_t{thickness:g}_{load}", n, h, value, ref, sol, t0
    )


def raasch_hook(n: int, options: ShellOptions | None = None, comm=None) -> BenchmarkResult:
    """Raasch's hook (Knight 1997): an S-shaped strip of two tangent arcs.

    Arc 1: radius 14, 60 deg; arc 2: radius 46, 150 deg, opposite curvature;
    width 20 (along ``z``), ``t = 2``, ``E = 3300``, ``nu = 0.35``; clamped at the
    start of arc 1, unit shear force along ``z`` spread along the free end.
    ``n`` elements across the width, ``9 n`` along the length.  Value: ``u_z`` at
    the free end's centre.
    """
    t0 = time.perf_counter()
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    r1, a1, r2, a2, width = 14.0, math.radians(60.0), 46.0, math.radians(150.0), 20.0
    s1, s2 = r1 * a1, r2 * a2
    n_along = 9 * n
    # keep the arc junction on a grid line
    k1 = max(1, round(n_along * s1 / (s1 + s2)))
    s = np.concatenate(
        [np.linspace(0.0, s1, k1 + 1), np.linspace(s1, s1 + s2, n_along - k1 + 1)[1:]]
    )
    cx = np.empty_like(s)
    cy = np.empty_like(s)
    # arc 1: centre (0, 0), from angle 0 counter-clockwise
    m = s <= s1
    cx[m], cy[m] = r1 * np.cos(s[m] / r1), r1 * np.sin(s[m] / r1)
    # arc 2: tangent continuation with reversed curvature
    p1 = np.array([r1 * math.cos(a1), r1 * math.sin(a1)])
    c2 = p1 + (r2 + 0.0) * np.array([math.cos(a1), math.sin(a1)])
    phi = a1 + math.pi - (s[~m] - s1) / r2
    cx[~m], cy[~m] = c2[0] + r2 * np.cos(phi), c2[1] + r2 * np.sin(phi)
    zs = np.linspace(0.0, width, n + 1)
    pts = np.stack(
        [
            np.repeat(cx[:, None], n + 1, axis=1),
            np.repeat(cy[:, None], n + 1, axis=1),
            np.repeat(zs[None, :], len(s), axis=0),
        ],
        axis=2,
    )
    sm = grid_mesh(pts, comm=comm)
    mat = ShellMaterial(E=3300.0, nu=0.35, thickness=2.0)
    end = (float(cx[-1]), float(cy[-1]))

    def at_root(x):
        return (np.abs(x[1]) <= 1e-9) & (x[0] > 0)

    def at_end(x):
        return np.hypot(x[0] - end[0], x[1] - end[1]) <= 1e-8

    fixes = [Fix(on_marker(at_root), "u"), Fix(on_marker(at_root), "theta")]
    loads = [LineLoad(on_marker(at_end), (0.0, 0.0, 1.0 / width))]
    sol = solve_shell(sm, mat, fixes, loads, options)
    value = float(sol.displacement_at((end[0], end[1], width / 2))[2])  # a P2 node
    ref = RAASCH_HOOK_REFERENCE
    h = float(max(np.diff(s).max(), width / n))  # largest quad side
    return BenchmarkResult.of_solve("raasch_hook", n, h, value, ref, sol, t0)
