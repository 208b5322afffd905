"""Kresling cells, modules and assemblies as bar-hinge structures.

Layout
------
An assembly is a stack of cells along ``+z``.  A *module* is two cells of the
same design and opposite chirality, so that its end polygons do not rotate
relative to each other (Section 3.1 of the paper).  Rings of ``N`` polygon
vertices separate the cells; every ring also has a centre node from which its
polygon is triangulated.  Ring ``r`` of an assembly of ``n`` modules is an *end*
ring for even ``r`` (``0, 2, ..., 2 n``) and a module's *middle* ring for odd ``r``.

A cell of chirality ``c = +1`` (``-1``) between the rings ``B`` and ``T`` has its
top ring rotated by ``+alpha`` (``-alpha``) about ``+z``.  With vertex ``k`` at the
azimuth ``offset + 2 pi k / N`` the creases are

* valley ``B_k - T_{k+c}`` (length ``V``), mountain ``B_k - T_k`` (length ``M``),
* polygon sides ``B_k - B_{k+1}`` and ``T_k - T_{k+1}`` (length ``P``),

and the facets are the triangles ``(B_k, B_{k+c}, T_{k+c})`` and ``(B_k, T_{k+c}, T_k)``.

Every hinge is oriented so that its rest angle, measured inside the structure,
is at most ``pi`` (a flat pair of triangles is ``pi``).

Stiffness categories (paper Section 3.1), see :class:`KreslingStiffness`.
Hinges with zero stiffness (by default the mountain creases, which are open
slits) are left out of the structure; their fold lines remain as bars.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from .design import DesignError, KreslingDesign
from .elements import dihedral_angle
from .structure import BarHingeStructure

__all__ = [
    "BAR_CATEGORIES",
    "FACET_CATEGORIES",
    "HINGE_CATEGORIES",
    "BarCategory",
    "HingeCategory",
    "KreslingAssembly",
    "KreslingStiffness",
    "TriangleCategory",
    "build_assembly",
    "build_cell",
    "build_cells",
]


class BarCategory(IntEnum):
    """Category of a bar (``BarHingeStructure.bar_category``)."""

    POLYGON_SIDE = 0
    POLYGON_SPOKE = 1
    VALLEY = 2
    MOUNTAIN = 3


class HingeCategory(IntEnum):
    """Category of a rotational hinge (``BarHingeStructure.hinge_category``)."""

    VALLEY = 0
    MOUNTAIN = 1
    FACET_POLYGON = 2
    POLYGON = 3


class TriangleCategory(IntEnum):
    """Category of a triangle of :attr:`KreslingAssembly.triangles`."""

    FACET = 0
    END_POLYGON = 1
    MIDDLE_POLYGON = 2


def _names(enum: type[IntEnum]) -> dict[int, str]:
    return {int(member): member.name.lower() for member in enum}


#: Bar category code -> name.
BAR_CATEGORIES = _names(BarCategory)
#: Hinge category code -> name.
HINGE_CATEGORIES = _names(HingeCategory)
#: Triangle category code -> name.
FACET_CATEGORIES = _names(TriangleCategory)


@dataclass(frozen=True)
class KreslingStiffness:
    """Stiffness categories of the Kresling bar-hinge model (paper Section 3.1).

    Parameters
    ----------
    crease : float
        Torsional stiffness per unit length of valley and facet-polygon creases,
        ``k_c^f`` [N m/(rad m)] (0.047 measured, Appendix 2).
    polygon_factor : float
        Polygon plate bending stiffness per unit length over ``crease`` (``k_e^f = 10 k_c^f``).
    mountain_factor : float
        Mountain crease stiffness per unit length over ``crease`` (0: open slits).
    bar_factor : float
        Axial rigidity of the bars over ``crease`` (``k^s = 1e5 k_c^f``, giving [N]).
    mountain_bar_factor : float
        Axial rigidity of the mountain-crease bars over ``crease`` (``1e3``).
    """

    crease: float = 0.047
    polygon_factor: float = 10.0
    mountain_factor: float = 0.0
    bar_factor: float = 1.0e5
    mountain_bar_factor: float = 1.0e3

    def __post_init__(self) -> None:
        if not (np.isfinite(self.crease) and self.crease > 0):
            raise DesignError(f"crease stiffness must be > 0 N/rad, got {self.crease}")
        for name in ("polygon_factor", "mountain_factor", "bar_factor", "mountain_bar_factor"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise DesignError(f"{name} must be finite and >= 0, got {value}")
        if self.bar_factor <= 0 or self.mountain_bar_factor <= 0:
            raise DesignError("bar_factor and mountain_bar_factor must be > 0")

    @property
    def polygon(self) -> float:
        """``k_e^f`` [N/rad]."""
        return self.polygon_factor * self.crease

    @property
    def mountain(self) -> float:
        """Mountain crease stiffness per unit length [N/rad]."""
        return self.mountain_factor * self.crease

    @property
    def bar(self) -> float:
        """Axial rigidity ``k^s`` of ordinary bars [N]."""
        return self.bar_factor * self.crease

    @property
    def mountain_bar(self) -> float:
        """Axial rigidity ``k_m^s`` of mountain-crease bars [N]."""
        return self.mountain_bar_factor * self.crease


@dataclass(frozen=True, eq=False)
class KreslingAssembly:
    """A Kresling stack as a bar-hinge structure plus its node bookkeeping.

    Attributes
    ----------
    design : KreslingDesign
    cells : tuple of (state, chirality)
        One entry per cell from the bottom (``z = 0``) up.
    stiffness : KreslingStiffness
    structure : BarHingeStructure
        Built in the configuration of the given states, which is stress-free.
    ring_nodes : (n_rings, N) int array
        Polygon vertex nodes of each ring.
    ring_centres : (n_rings,) int array
        Centre node of each ring.
    ring_z : (n_rings,) array
        Axial position of each ring [m].
    ring_offset : (n_rings,) array
        Azimuth of vertex 0 of each ring [rad].
    triangles : (n_tri, 3) int array
        Every triangle of the surface (side facets and polygon triangles).
    triangle_category : (n_tri,) int array
        Codes of :data:`FACET_CATEGORIES`.
    triangle_cell : (n_tri,) int array
        Cell of each side facet, or ``-1`` for polygon triangles.
    """

    design: KreslingDesign
    cells: tuple[tuple[int, int], ...]
    stiffness: KreslingStiffness
    structure: BarHingeStructure
    ring_nodes: np.ndarray
    ring_centres: np.ndarray
    ring_z: np.ndarray
    ring_offset: np.ndarray
    triangles: np.ndarray
    triangle_category: np.ndarray
    triangle_cell: np.ndarray

    @property
    def n_rings(self) -> int:
        return len(self.ring_z)

    @property
    def length(self) -> float:
        """Total length of the stack [m]."""
        return float(self.ring_z[-1] - self.ring_z[0])

    def ring_dofs(
        self, ring: int, components: Sequence[int] = (0, 1, 2), include_centre: bool = True
    ) -> np.ndarray:
        """Global DOF indices of one ring's nodes for the given components (0=x, 1=y, 2=z)."""
        nodes = list(self.ring_nodes[ring])
        if include_centre:
            nodes.append(int(self.ring_centres[ring]))
        nodes = np.asarray(nodes, dtype=np.int64)
        comps = np.asarray(components, dtype=np.int64)
        return (3 * nodes[:, None] + comps[None, :]).ravel()


def build_cells(
    design: KreslingDesign,
    cells: Sequence[tuple[int, int]],
    stiffness: KreslingStiffness | None = None,
) -> KreslingAssembly:
    """Build a stack of cells, each given as ``(state, chirality)`` with chirality +1 or -1.

    Rings between cells are shared.  Ring ``r`` is a polygon of the middle kind if
    it joins two cells of opposite chirality inside one module, i.e. for odd ``r``
    in a stack built by :func:`build_assembly`; :func:`build_cells` marks as end
    rings the first and last ring and every ring with even index.
    """
    stiffness = stiffness or KreslingStiffness()
    if len(cells) == 0:
        raise DesignError("an assembly needs at least one cell")
    for state, chirality in cells:
        if state not in (0, 1):
            raise DesignError(f"state must be 0 or 1, got {state!r}")
        if chirality not in (1, -1):
            raise DesignError(f"chirality must be +1 or -1, got {chirality!r}")
    N = design.N
    n_rings = len(cells) + 1
    ring_z = np.zeros(n_rings)
    ring_offset = np.zeros(n_rings)
    for c, (state, chirality) in enumerate(cells):
        ring_z[c + 1] = ring_z[c] + design.cell_length(state)
        ring_offset[c + 1] = ring_offset[c] + chirality * design.alpha(state)

    k = np.arange(N)
    ring_nodes = np.arange(n_rings * N).reshape(n_rings, N)
    ring_centres = n_rings * N + np.arange(n_rings)
    azimuth = ring_offset[:, None] + 2.0 * np.pi * k[None, :] / N
    nodes = np.zeros((n_rings * (N + 1), 3))
    nodes[: n_rings * N, 0] = (design.R * np.cos(azimuth)).ravel()
    nodes[: n_rings * N, 1] = (design.R * np.sin(azimuth)).ravel()
    nodes[: n_rings * N, 2] = np.repeat(ring_z, N)
    nodes[n_rings * N :, 2] = ring_z

    topo = _topology(
        N, tuple(int(ch) for _, ch in cells), stiffness.polygon > 0, stiffness.mountain > 0
    )
    bar_value = np.array([stiffness.bar, stiffness.mountain_bar], dtype=float)
    hinge_value = np.array([stiffness.crease, stiffness.mountain, stiffness.polygon], dtype=float)

    hinge_array = topo.hinges.copy()
    # orient every hinge so that its rest angle is the one inside the cell, <= pi
    reflex = dihedral_angle(nodes, hinge_array) > np.pi + 1e-12
    hinge_array[reflex] = hinge_array[reflex][:, [0, 2, 1, 3]]
    structure = BarHingeStructure(
        nodes=nodes,
        bars=topo.bars.copy(),
        axial_rigidity=bar_value[topo.bar_value],
        hinges=hinge_array,
        hinge_stiffness=hinge_value[topo.hinge_value],
        bar_category=topo.bar_category.copy(),
        hinge_category=topo.hinge_category.copy(),
        category_names={"bar": BAR_CATEGORIES, "hinge": HINGE_CATEGORIES},
    )
    return KreslingAssembly(
        design=design,
        cells=tuple((int(s), int(c)) for s, c in cells),
        stiffness=stiffness,
        structure=structure,
        ring_nodes=ring_nodes,
        ring_centres=ring_centres,
        ring_z=ring_z,
        ring_offset=ring_offset,
        triangles=topo.triangles.copy(),
        triangle_category=topo.triangle_category.copy(),
        triangle_cell=topo.triangle_cell.copy(),
    )


@dataclass(frozen=True)
class _Topology:
    """The index arrays of a stack of cells (they depend on ``N``, the chiralities and which
    hinge kinds exist, not on the geometry or the stiffness values): bars and hinges with
    their categories and value codes (bars: 0 ``stiffness.bar``, 1 ``stiffness.mountain_bar``;
    hinges: 0 crease, 1 mountain, 2 polygon), triangles.  Built once per key and shared
    (read-only; :func:`build_cells` copies what it hands out)."""

    bars: np.ndarray
    bar_category: np.ndarray
    bar_value: np.ndarray
    hinges: np.ndarray
    hinge_category: np.ndarray
    hinge_value: np.ndarray
    triangles: np.ndarray
    triangle_category: np.ndarray
    triangle_cell: np.ndarray


_TOPOLOGIES: dict[tuple, _Topology] = {}


def _topology(N: int, chiralities: tuple[int, ...], polygon: bool, mountain: bool) -> _Topology:
    key = (N, chiralities, polygon, mountain)
    topo = _TOPOLOGIES.get(key)
    if topo is None:
        if len(_TOPOLOGIES) >= 64:
            _TOPOLOGIES.pop(next(iter(_TOPOLOGIES)))
        topo = _TOPOLOGIES[key] = _build_topology(N, chiralities, polygon, mountain)
    return topo


def _build_topology(
    N: int, chiralities: tuple[int, ...], polygon: bool, mountain: bool
) -> _Topology:
    n_rings = len(chiralities) + 1
    k = np.arange(N)
    ring_nodes = np.arange(n_rings * N).reshape(n_rings, N)
    ring_centres = n_rings * N + np.arange(n_rings)
    is_end = np.zeros(n_rings, dtype=bool)
    is_end[::2] = True
    is_end[[0, -1]] = True

    bars, bar_cat, bar_code = [], [], []
    hinges, hinge_cat, hinge_code = [], [], []
    tris, tri_cat, tri_cell = [], [], []

    def add(lst, cat, val, items, code, value):
        lst.append(items)
        cat.append(np.full(len(items), code, dtype=np.int64))
        val.append(np.full(len(items), value, dtype=np.int64))

    # polygons: sides, spokes, plate bending hinges, triangles
    for r in range(n_rings):
        V = ring_nodes[r]
        C = ring_centres[r]
        nxt, prv = np.roll(V, -1), np.roll(V, 1)
        add(bars, bar_cat, bar_code, np.stack([V, nxt], 1), BarCategory.POLYGON_SIDE, 0)
        add(
            bars,
            bar_cat,
            bar_code,
            np.stack([np.full(N, C), V], 1),
            BarCategory.POLYGON_SPOKE,
            0,
        )
        if polygon:
            add(
                hinges,
                hinge_cat,
                hinge_code,
                np.stack([prv, np.full(N, C), V, nxt], 1),
                HingeCategory.POLYGON,
                2,
            )
        tris.append(np.stack([np.full(N, C), V, nxt], 1))
        tri_cat.append(
            np.full(
                N,
                TriangleCategory.END_POLYGON if is_end[r] else TriangleCategory.MIDDLE_POLYGON,
                dtype=np.int64,
            )
        )
        tri_cell.append(np.full(N, -1))

    for c, ch in enumerate(chiralities):
        B, T = ring_nodes[c], ring_nodes[c + 1]
        CB, CT = ring_centres[c], ring_centres[c + 1]
        Bk, Bkc, Bmc = B[k], B[(k + ch) % N], B[(k - ch) % N]
        Tk, Tkc = T[k], T[(k + ch) % N]
        add(bars, bar_cat, bar_code, np.stack([Bk, Tkc], 1), BarCategory.VALLEY, 0)
        add(
            bars,
            bar_cat,
            bar_code,
            np.stack([Bk, Tk], 1),
            BarCategory.MOUNTAIN,
            1,
        )
        # valley: axis B_k - T_{k+c}, wings B_{k+c} (lower facet) and T_k (upper facet)
        add(
            hinges,
            hinge_cat,
            hinge_code,
            np.stack([Bkc, Bk, Tkc, Tk], 1),
            HingeCategory.VALLEY,
            0,
        )
        if mountain:
            # mountain: axis B_k - T_k, wings T_{k+c} and B_{k-c}
            add(
                hinges,
                hinge_cat,
                hinge_code,
                np.stack([Tkc, Bk, Tk, Bmc], 1),
                HingeCategory.MOUNTAIN,
                1,
            )
        # facet-polygon creases along the bottom and top polygon sides
        add(
            hinges,
            hinge_cat,
            hinge_code,
            np.stack([Tkc, Bk, Bkc, np.full(N, CB)], 1),
            HingeCategory.FACET_POLYGON,
            0,
        )
        add(
            hinges,
            hinge_cat,
            hinge_code,
            np.stack([Bk, Tkc, Tk, np.full(N, CT)], 1),
            HingeCategory.FACET_POLYGON,
            0,
        )
        tris.append(np.stack([Bk, Bkc, Tkc], 1))
        tris.append(np.stack([Bk, Tkc, Tk], 1))
        tri_cat.append(np.full(2 * N, TriangleCategory.FACET, dtype=np.int64))
        tri_cell.append(np.full(2 * N, c))

    def cat(parts):
        out = np.concatenate(parts).astype(np.int64)
        out.flags.writeable = False
        return out

    return _Topology(
        bars=cat(bars).reshape(-1, 2),
        bar_category=cat(bar_cat),
        bar_value=cat(bar_code),
        hinges=cat(hinges).reshape(-1, 4),
        hinge_category=cat(hinge_cat),
        hinge_value=cat(hinge_code),
        triangles=cat(tris).reshape(-1, 3),
        triangle_category=cat(tri_cat),
        triangle_cell=cat(tri_cell),
    )


def build_cell(
    design: KreslingDesign,
    state: int,
    chirality: int = 1,
    stiffness: KreslingStiffness | None = None,
) -> KreslingAssembly:
    """One cell at a stable state, with both end polygons."""
    return build_cells(design, [(state, chirality)], stiffness)


def build_assembly(
    design: KreslingDesign,
    states: Sequence[int] | int,
    stiffness: KreslingStiffness | None = None,
) -> KreslingAssembly:
    """Modules stacked base to top, each two cells of chirality +1 then -1.

    Parameters
    ----------
    states : sequence of 0/1, or int
        The stable state of each module, base first (an int means one module).
    """
    if isinstance(states, int | np.integer):
        states = [int(states)]
    states = list(states)
    if not states:
        raise DesignError("states must name at least one module")
    cells = []
    for s in states:
        cells += [(s, 1), (s, -1)]
    return build_cells(design, cells, stiffness)
