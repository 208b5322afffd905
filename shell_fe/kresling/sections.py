"""Shell sections of a Kresling module from the bar-hinge stiffness parameters.

One object, two models: the sections are derived from the same
:class:`bar_hinge.kresling.KreslingStiffness` (``k_c``, ``k_e``, bar rigidities)
and the crease strip width ``w`` (``docs/shell_fe.md``, "Kresling sections").

* Membrane (default, ``kresling_bend_fe(membrane="bar")``): every cell of a side
  facet (interior and its three half strips) gets the anisotropic constant-strain
  tensor ``C = (1/A) sum_i EA_i' L_i n_i n_i n_i n_i`` of its bar-hinge facet triangle,
  every polygon-plate cell that of its bar-hinge polygon triangle
  (:func:`kresling_bar_membrane`, :func:`bar_triangle_rigidities`: each bar's ``EA``
  shared equally among the triangles on it; the soft mountain bars make every facet
  soft along its mountain edge).  A membrane with this ``C`` stores exactly the bar
  energy under every uniform strain.
* Isotropic sheet (``membrane="isotropic"``, for comparison,
  and the ``E t`` that sets the thickness below): ``E t = 2 EA / (sqrt(3) a)``,
  ``nu = 1/3``, ``a`` the side of the equilateral triangle with the area of a facet.
* Crease strip (valley, facet-polygon; a perforated crease): a strip of width
  ``w`` bent uniformly has rotational stiffness per unit length ``D / w``, so
  ``D_c = k_c w``.
* Polygon plates: ``D_e = k_e P`` (the hinge stiffness per unit length times
  the spacing ``P`` of the bar-hinge polygon hinges at the rim).
* Facet interiors (reinforced, near rigid in bending): ``D_f = beta k_c a`` with
  ``beta = 100`` by default (a facet bent across its size ``a`` is ``beta``
  times stiffer than a crease).
* Mountain creases are open slits (the mesh cuts them); the half strips along
  the slit edges carry the crease bending section (bare, unreinforced sheet) and,
  with the bar membrane, their facet's tensor (``EA_m / 2`` along each bank).

A section with membrane rigidity ``E t`` and bending rigidity ``D`` has
``t = sqrt(12 (1 - nu^2) D / (E t))`` and ``E = (E t) / t``; with the bar membrane the
sections set bending, transverse shear and drilling only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..element.material import ShellMaterial

__all__ = [
    "KreslingSections",
    "bar_triangle_rigidities",
    "kresling_bar_membrane",
    "kresling_sections",
]


@dataclass(frozen=True)
class KreslingSections:
    """Shell sections of the Kresling regions (SI units).

    Attributes
    ----------
    facet, crease, polygon, mountain : ShellMaterial
    membrane_rigidity : float
        ``E t`` of every region [N/m].
    facet_size : float
        ``a`` [m].
    strip_width : float
        ``w`` [m].
    """

    facet: ShellMaterial
    crease: ShellMaterial
    polygon: ShellMaterial
    mountain: ShellMaterial
    membrane_rigidity: float
    facet_size: float
    strip_width: float

    def by_group(self, group_names) -> dict[str, ShellMaterial]:
        """Material of each physical group name of a :class:`meshes.surface.KreslingMesh`."""
        out = {}
        for name in group_names:
            if name == "facet":
                out[name] = self.facet
            elif name in ("crease_valley", "crease_facet_polygon"):
                out[name] = self.crease
            elif name == "crease_mountain":
                out[name] = self.mountain
            elif name.startswith(("end_polygon", "middle_polygon")):
                out[name] = self.polygon
            else:
                raise ValueError(f"no section for mesh group {name!r}")
        return out


def kresling_sections(
    design,
    stiffness=None,
    strip_width: float = 1e-3,
    facet_bending_factor: float = 100.0,
    nu: float = 1.0 / 3.0,
) -> KreslingSections:
    """Sections from a :class:`bar_hinge.design.KreslingDesign` and ``KreslingStiffness``.

    Parameters
    ----------
    design : KreslingDesign
    stiffness : KreslingStiffness, optional
        Paper defaults (``k_c = 0.047 N/rad``, ``k_e = 10 k_c``, ``EA = 1e5 k_c``).
    strip_width : float
        Crease strip width ``w`` [m] (> 0).
    facet_bending_factor : float
        ``beta`` of ``D_f = beta k_c a`` (> 0).
    nu : float
        Poisson's ratio of every region (1/3: the triangular-lattice value).
    """
    from bar_hinge.kresling import KreslingStiffness

    stiffness = stiffness or KreslingStiffness()
    if not (math.isfinite(strip_width) and strip_width > 0):
        raise ValueError(f"strip_width must be > 0 m, got {strip_width}")
    if not facet_bending_factor > 0:
        raise ValueError(f"facet_bending_factor must be > 0, got {facet_bending_factor}")
    P, V, M = design.P, design.V, design.M
    s = 0.5 * (P + V + M)
    area = math.sqrt(max(s * (s - P) * (s - V) * (s - M), 0.0))
    a = math.sqrt(4.0 * area / math.sqrt(3.0))
    Et = 2.0 * stiffness.bar / (math.sqrt(3.0) * a)
    kc, ke = stiffness.crease, stiffness.polygon
    crease = ShellMaterial.from_rigidities(Et, kc * strip_width, nu)
    return KreslingSections(
        facet=ShellMaterial.from_rigidities(Et, facet_bending_factor * kc * a, nu),
        crease=crease,
        polygon=ShellMaterial.from_rigidities(Et, ke * P, nu),
        mountain=crease,
        membrane_rigidity=Et,
        facet_size=a,
        strip_width=strip_width,
    )


def bar_triangle_rigidities(assembly, stiffness=None) -> np.ndarray:
    """Axial rigidity of each edge of every ``assembly.triangles`` row, apportioned [N].

    Edge ``i`` of a triangle joins its corners ``i`` and ``(i + 1) % 3``.  A bar
    shared by ``n`` triangles gives each ``EA / n``: a valley, mountain or polygon
    spoke bar is shared by two triangles (``EA / 2``), a polygon side by a facet
    and a polygon triangle at an end ring (``EA / 2``) or by two facets and a
    polygon triangle at an interior ring (``EA / 3``).  The shares of every bar sum
    to its ``EA``, so a uniform strain of the whole assembly stores the bar energy.

    Parameters
    ----------
    assembly : bar_hinge.kresling.KreslingAssembly
    stiffness : KreslingStiffness, optional
        Bar rigidities (``bar`` for polygon sides, spokes and valleys,
        ``mountain_bar`` for mountains); default: the assembly's own.
    """
    st = assembly.structure
    if stiffness is None:
        ea_of_bar = np.asarray(st.axial_rigidity, dtype=float)
    else:
        ea_of_bar = np.where(st.bar_category == 3, stiffness.mountain_bar, stiffness.bar)
    key = {(min(a, b), max(a, b)): i for i, (a, b) in enumerate(st.bars.tolist())}
    tri = np.asarray(assembly.triangles, dtype=np.int64)
    bar_of_edge = np.empty(tri.shape, dtype=np.int64)
    for i in range(3):
        a, b = tri[:, i], tri[:, (i + 1) % 3]
        bar_of_edge[:, i] = [
            key[(min(p, q), max(p, q))] for p, q in zip(a.tolist(), b.tolist(), strict=True)
        ]
    shares = np.bincount(bar_of_edge.ravel(), minlength=len(st.bars))
    return ea_of_bar[bar_of_edge] / shares[bar_of_edge]


def kresling_bar_membrane(kmesh, stiffness=None):
    """The bar-consistent membrane of a :class:`meshes.surface.KreslingMesh` (rank 0).

    Every side-facet cell (interior and its three half strips, ``kmesh.facet``)
    gets the constant-strain tensor of its bar-hinge facet triangle, every
    polygon-plate cell (interior and half strips, ``kmesh.ring``) the tensor of the
    polygon triangle ``(centre, V_k, V_k+1)`` whose sector contains its centroid.
    Rigidities from :func:`bar_triangle_rigidities`.  See ``docs/shell_fe.md``.
    """
    from ..element.membrane import BarMembrane, bar_triangle_weights

    asm = kmesh.assembly
    x = asm.structure.nodes
    tri = np.asarray(asm.triangles, dtype=np.int64)
    directions, weights = bar_triangle_weights(x[tri], bar_triangle_rigidities(asm, stiffness))
    which = np.asarray(kmesh.facet, dtype=np.int64).copy()
    ring = np.asarray(kmesh.ring, dtype=np.int64)
    polygon_cells = np.flatnonzero(ring >= 0)
    if len(polygon_cells):
        N = asm.design.N
        lookup = {}
        for j in np.flatnonzero(asm.triangle_category > 0):
            c, v, _ = tri[j]
            lookup[(int(c), int(v))] = int(j)
        centroid = kmesh.points[kmesh.triangles[polygon_cells]].mean(axis=1)
        r = ring[polygon_cells]
        centre = x[asm.ring_centres[r]]
        phi = np.arctan2(centroid[:, 1] - centre[:, 1], centroid[:, 0] - centre[:, 0])
        sector = np.floor(np.mod(phi - asm.ring_offset[r], 2 * np.pi) / (2 * np.pi / N))
        sector = np.clip(sector.astype(np.int64), 0, N - 1)
        start = asm.ring_nodes[r, sector]
        which[polygon_cells] = [
            lookup[(int(c), int(v))]
            for c, v in zip(asm.ring_centres[r].tolist(), start.tolist(), strict=True)
        ]
    if np.any(which < 0):
        raise ValueError("kresling_bar_membrane: cells outside every facet and polygon plate")
    return BarMembrane(directions=directions, weights=weights, cell_triangle=which)
