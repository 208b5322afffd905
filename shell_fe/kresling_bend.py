"""The three-point bend of a Kresling module assembly with the shell model (linear).

Mirrors the bar-hinge scene (:mod:`bar_hinge.bend`, ``support="axis"``,
``axial="free"``) on the mesh of :mod:`meshes` (same geometry, same nodes):

* the centre vertex of the first end polygon is held in ``x, y, z`` (pin), the
  centre vertex of the last end polygon in ``x, y`` (roller along the axis);
  vertex 0 of the first end polygon is held in ``y`` (the rigid spin); all
  rotations are free, so the end polygons turn about their centres;
* the polygon plate at mid-span (the tagged load patch, ``end_polygon_{mid}``)
  is pushed by ``u_y = -y`` on all its nodes (a rigid indenter), free in
  ``x, z`` and in rotation.

With ``F`` the total force on the pushed patch and ``L`` the module length, the
linear (tangent) ``K_B = L^2 dF/dy``; ``F y / 2`` is the strain energy ``U``, so
``K_B = 2 U L^2 / y^2`` (no reaction bookkeeping, identical in serial and MPI).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .kresling_sections import kresling_sections
from .mesh import mesh_from_arrays
from .model import ShellOptions, solve_shell
from .spec import Fix, at_point, on_regions

__all__ = ["FEBendResult", "Richardson", "kresling_bend_fe", "kresling_bend_converged",
           "richardson"]


@dataclass(frozen=True)
class FEBendResult:
    """Linear FE three-point bend.

    Attributes
    ----------
    state : int
    K_B_Nm_per_rad : float
        Tangent bending stiffness ``L^2 dF/dy`` [N m/rad].
    stiffness_N_per_m : float
        ``dF/dy`` [N/m].
    module_length_m : float
    n_dofs, n_triangles : int
    h_mm, strip_width_mm : float
    mesh_time_s, solve_time_s, runtime_s : float
        Gmsh meshing, assembly + factorization + solve, and total wall time [s].
    energy_fraction : dict
        Share of the strain energy per mesh group (facet, creases, polygons).
    """

    state: int
    K_B_Nm_per_rad: float
    stiffness_N_per_m: float
    module_length_m: float
    n_dofs: int
    n_triangles: int
    h_mm: float
    strip_width_mm: float
    mesh_time_s: float
    solve_time_s: float
    runtime_s: float
    energy_fraction: dict


def kresling_bend_fe(design, state: int, *, h: float = 2e-3, strip_width: float = 1e-3,
                     n_modules: int = 2, stiffness=None, facet_bending_factor: float = 100.0,
                     min_elements_across: int = 2, options: ShellOptions | None = None,
                     comm=None) -> FEBendResult:
    """Linear K_B of ``n_modules`` modules at one state with the shell model.

    Parameters
    ----------
    design : bar_hinge.design.KreslingDesign
    state : {0, 1}
    h : float
        Global mesh size [m].
    strip_width : float
        Crease strip width ``w`` [m].
    n_modules : int
        Even number of modules (a polygon at mid-span), default 2.
    stiffness : bar_hinge.kresling.KreslingStiffness, optional
    facet_bending_factor : float
        See :func:`shell_fe.kresling_sections.kresling_sections`.
    min_elements_across : int
        Elements across a strip (mesh option).
    """
    from mpi4py import MPI

    comm = MPI.COMM_WORLD if comm is None else comm
    if state not in (0, 1):
        raise ValueError(f"state must be 0 or 1, got {state!r}")
    if n_modules < 2 or n_modules % 2:
        raise ValueError(f"n_modules must be even and >= 2, got {n_modules}")
    t0 = time.perf_counter()
    payload = None
    if comm.rank == 0:
        from meshes.surface import MeshOptions, mesh_modules

        km = mesh_modules(design, [state] * n_modules,
                          MeshOptions(strip_width=strip_width, h=h,
                                      min_elements_across=min_elements_across))
        asm = km.assembly
        first, last = 0, asm.n_rings - 1
        mid = asm.n_rings // 2
        vx = km.points[km.node_vertex]
        payload = dict(
            points=km.points, triangles=km.triangles, group=km.group,
            group_tags=km.group_tags,
            c0=vx[asm.ring_centres[first]], c1=vx[asm.ring_centres[last]],
            v0=vx[asm.ring_nodes[first][0]],
            mid_group=f"end_polygon_{mid}",
            L=float(asm.ring_z[2] - asm.ring_z[0]),
        )
    meta = comm.bcast(None if payload is None else
                      {k: v for k, v in payload.items()
                       if k not in ("points", "triangles", "group")}, root=0)
    t_mesh = time.perf_counter() - t0
    if meta["mid_group"] not in meta["group_tags"]:
        raise RuntimeError(f"mesh has no load patch {meta['mid_group']!r}")
    sm = mesh_from_arrays(
        payload["points"] if payload else None, payload["triangles"] if payload else None,
        payload["group"] if payload else None, region_names=meta["group_tags"], comm=comm)
    sections = kresling_sections(design, stiffness, strip_width, facet_bending_factor)
    materials = sections.by_group(meta["group_tags"])
    y = 1e-3
    tol = 1e-9
    fixes = [
        Fix(at_point(meta["c0"], tol), "u", (0, 1, 2)),
        Fix(at_point(meta["c1"], tol), "u", (0, 1)),
        Fix(at_point(meta["v0"], tol), "u", (1,)),
        Fix(on_regions(meta["mid_group"]), "u", (1,), -y),
    ]
    sol = solve_shell(sm, materials, fixes, (), options)
    U = sol.strain_energy
    L = meta["L"]
    k = 2.0 * U / y**2
    by_tag = sol.energy_by_region()
    names = {t: n for n, t in meta["group_tags"].items()}
    frac: dict[str, float] = {}
    for tag, e in by_tag.items():
        key = names.get(tag, str(tag))
        key = "polygon" if key.startswith(("end_polygon", "middle_polygon")) else key
        frac[key] = frac.get(key, 0.0) + e / U
    n_tri = comm.allreduce(sm.mesh.topology.index_map(2).size_local)
    return FEBendResult(
        state=state, K_B_Nm_per_rad=k * L**2, stiffness_N_per_m=k, module_length_m=L,
        n_dofs=sol.n_dofs, n_triangles=int(n_tri), h_mm=h * 1e3,
        strip_width_mm=strip_width * 1e3, mesh_time_s=t_mesh,
        solve_time_s=sol.assemble_time + sol.solve_time, runtime_s=time.perf_counter() - t0,
        energy_fraction=frac)


@dataclass(frozen=True)
class Richardson:
    """Richardson extrapolation over three meshes.

    Attributes
    ----------
    extrapolated : float
        Limit estimate.
    order : float
        Observed convergence order ``p`` (in the mesh size).
    rel_error : float
        Estimated relative discretization error of the finest value,
        ``|fine - extrapolated| / |extrapolated|``.
    values, sizes : tuple of float
    """

    extrapolated: float
    order: float
    rel_error: float
    values: tuple[float, ...]
    sizes: tuple[float, ...]


def richardson(values: Sequence[float], sizes: Sequence[float]) -> Richardson:
    """Richardson extrapolation from three values on meshes of sizes ``sizes`` (coarse first).

    Uses a constant refinement ratio ``r = sizes[0]/sizes[1] = sizes[1]/sizes[2]``
    (checked to 1 %).  If the differences do not decay monotonically the order is
    undefined: the estimate falls back to the finest value with the error bound
    ``|f3 - f2|`` (returned with ``order = nan``).
    """
    f1, f2, f3 = (float(v) for v in values)
    h1, h2, h3 = (float(s) for s in sizes)
    r = h1 / h2
    if not (r > 1 and abs(h2 / h3 - r) < 0.01 * r):
        raise ValueError(f"sizes must shrink by a constant ratio > 1, got {tuple(sizes)}")
    d1, d2 = f2 - f1, f3 - f2
    if d1 == 0 or d2 == 0 or d2 / d1 <= 0 or abs(d2) >= abs(d1):
        return Richardson(f3, math.nan, abs(d2) / abs(f3), (f1, f2, f3), (h1, h2, h3))
    p = math.log(d1 / d2) / math.log(r)
    f_inf = f3 + d2 / (r**p - 1)
    return Richardson(f_inf, p, abs(f3 - f_inf) / abs(f_inf), (f1, f2, f3), (h1, h2, h3))


def kresling_bend_converged(design, state: int, h_coarse: float = 4e-3,
                            ratio: float = math.sqrt(2), **kwargs
                            ) -> tuple[Richardson, list[FEBendResult]]:
    """:func:`kresling_bend_fe` on three meshes ``h, h/r, h/r^2`` and their extrapolation."""
    hs = [h_coarse / ratio**i for i in range(3)]
    runs = [kresling_bend_fe(design, state, h=h, **kwargs) for h in hs]
    return richardson([r.K_B_Nm_per_rad for r in runs], hs), runs


def _finite(x: float) -> bool:
    return bool(np.isfinite(x))
