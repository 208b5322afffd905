"""Planar surface patches of a Kresling assembly with crease strips (pure numpy, no Gmsh).

Each side facet of :class:`bar_hinge.kresling.KreslingAssembly` (a flat triangle
whose three edges are a polygon side, a valley and a mountain fold line) is split
into its *interior* -- the triangle inset by ``w/2`` from every edge, homothetic
about the incentre -- and three trapezoids, one per edge, bounded by the edge, the
inset edge and the two angle bisectors.  Every point of a trapezoid is within
``w/2`` of its edge, and the bisectors split the band of width ``w/2`` along the
boundary by the nearest edge.  Each polygon plate is split in the same way into
the inset polygon (the plate interior, with the centre node embedded) and one
trapezoid per side.  The two half strips on either side of a fold line make the
crease strip of width ``w``.

The result, :class:`SurfaceLayout`, lists points, straight curves and plane
surfaces (curve loops) that :mod:`meshes.gmsh_model` turns into a Gmsh model.
The first ``n_nodes`` points are the bar-hinge nodes, in order, so that fold-line
vertices are exactly the bar-hinge node positions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bar_hinge.kresling import BarCategory, KreslingAssembly, TriangleCategory

from .regions import (
    GROUP_CREASE_FACET_POLYGON,
    GROUP_CREASE_MOUNTAIN,
    GROUP_CREASE_VALLEY,
    GROUP_FACET,
    REGION_CREASE_FACET_POLYGON,
    REGION_CREASE_MOUNTAIN,
    REGION_CREASE_VALLEY,
    REGION_END_POLYGON,
    REGION_FACET,
    REGION_MIDDLE_POLYGON,
    polygon_group_name,
)

__all__ = [
    "CURVE_BISECTOR",
    "CURVE_CROSS",
    "CURVE_INSET",
    "MOUNTAIN_MODES",
    "SurfaceLayout",
    "SurfacePatch",
    "build_layout",
    "facet_inradius",
    "max_strip_width",
]

#: Ways to represent the mountain crease: an open cut, or a conforming strip.
MOUNTAIN_MODES = ("slit", "strip")
#: Curve kinds besides the bar categories 0 (polygon side), 2 (valley), 3 (mountain).
CURVE_INSET = -1
CURVE_BISECTOR = -2
#: The cross line of a half strip between its unstructured end and its structured middle.
CURVE_CROSS = -3
#: Largest strip width as a fraction of the facet's incircle diameter (the facet interior
#: keeps at least 10 % of its inradius).
STRIP_WIDTH_FRACTION = 0.9

_BAR_POLYGON_SIDE, _BAR_VALLEY, _BAR_MOUNTAIN = (
    BarCategory.POLYGON_SIDE,
    BarCategory.VALLEY,
    BarCategory.MOUNTAIN,
)
_STRIP_OF_FOLD = {
    _BAR_POLYGON_SIDE: (REGION_CREASE_FACET_POLYGON, GROUP_CREASE_FACET_POLYGON),
    _BAR_VALLEY: (REGION_CREASE_VALLEY, GROUP_CREASE_VALLEY),
    _BAR_MOUNTAIN: (REGION_CREASE_MOUNTAIN, GROUP_CREASE_MOUNTAIN),
}


@dataclass(frozen=True)
class SurfacePatch:
    """One plane surface: a closed loop of curves and its tags.

    Attributes
    ----------
    loop : tuple of int
        Curve indices, signed as ``+ (c + 1)`` (curve run forward) or ``- (c + 1)``.
    region : int
        Region code (:data:`meshes.regions.REGION_NAMES`).
    group : str
        Physical group name.
    ring, cell, facet : int
        Ring of a polygon plate, cell and assembly triangle index of a side facet
        (``-1`` where it does not apply).
    embedded : tuple of int
        Points embedded in the surface (the polygon centre node).
    strip_end : bool
        An unstructured end of a half strip (``build_layout(strip_end=...)``): meshed
        from the size field, never as a structured band.
    """

    loop: tuple[int, ...]
    region: int
    group: str
    ring: int = -1
    cell: int = -1
    facet: int = -1
    embedded: tuple[int, ...] = ()
    strip_end: bool = False


@dataclass(frozen=True, eq=False)
class SurfaceLayout:
    """Points [m], straight curves and plane surface patches of an assembly.

    Attributes
    ----------
    points : (n_points, 3) array
        The first ``n_nodes`` rows are the bar-hinge nodes [m].
    n_nodes : int
    curves : (n_curves, 2) int array
        End points of each straight curve.
    curve_kind : (n_curves,) int array
        Bar category of a fold-line curve (:class:`bar_hinge.kresling.BarCategory`),
        :data:`CURVE_INSET` or :data:`CURVE_BISECTOR`.
    patches : tuple of SurfacePatch
    junction_curves : tuple of int
        Polygon-side curves shared by three surfaces.
    slit_curves : tuple of int
        Mountain curves with ``mountain="slit"`` (each fold line twice).
    strip_width : float
        Crease strip width ``w`` [m].
    mountain : str
        ``"slit"`` or ``"strip"``.
    strip_end : float or None
        The ``strip_end`` of :func:`build_layout` [m].
    """

    points: np.ndarray
    n_nodes: int
    curves: np.ndarray
    curve_kind: np.ndarray
    patches: tuple[SurfacePatch, ...]
    junction_curves: tuple[int, ...]
    slit_curves: tuple[int, ...]
    strip_width: float
    mountain: str
    strip_end: float | None = None

    @property
    def fold_curves(self) -> np.ndarray:
        """Indices of the curves that lie on fold lines."""
        return np.flatnonzero(self.curve_kind >= 0)


def facet_inradius(assembly: KreslingAssembly) -> float:
    """Smallest incircle radius of the side facets [m]."""
    x = assembly.structure.nodes
    tri = assembly.triangles[assembly.triangle_category == TriangleCategory.FACET]
    a = np.linalg.norm(x[tri[:, 1]] - x[tri[:, 2]], axis=1)
    b = np.linalg.norm(x[tri[:, 2]] - x[tri[:, 0]], axis=1)
    c = np.linalg.norm(x[tri[:, 0]] - x[tri[:, 1]], axis=1)
    area = 0.5 * np.linalg.norm(
        np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]]), axis=1
    )
    return float(np.min(2.0 * area / (a + b + c)))


def max_strip_width(assembly: KreslingAssembly) -> float:
    """Largest strip width the facets allow [m] (90 % of the smallest incircle diameter)."""
    return STRIP_WIDTH_FRACTION * 2.0 * facet_inradius(assembly)


def ring_is_end(assembly: KreslingAssembly) -> np.ndarray:
    """Boolean per ring: True for an end polygon, False for a module's middle polygon."""
    is_end = np.ones(assembly.n_rings, dtype=bool)
    polygon = assembly.triangle_category != TriangleCategory.FACET
    centres = assembly.triangles[polygon, 0]
    categories = assembly.triangle_category[polygon]
    ring_of_centre = {int(c): r for r, c in enumerate(assembly.ring_centres)}
    for centre, category in zip(centres, categories, strict=True):
        is_end[ring_of_centre[int(centre)]] = category == TriangleCategory.END_POLYGON
    return is_end


class _Builder:
    def __init__(self, nodes: np.ndarray):
        self.points = [p for p in np.asarray(nodes, dtype=float)]
        self.curves: list[tuple[int, int]] = []
        self.kinds: list[int] = []
        self.key_to_curve: dict[tuple, int] = {}

    def point(self, xyz: np.ndarray) -> int:
        self.points.append(np.asarray(xyz, dtype=float))
        return len(self.points) - 1

    def curve(self, p: int, q: int, kind: int, owner: int | None = None) -> int:
        """Signed curve reference from ``p`` to ``q``; shared unless ``owner`` is given."""
        key = (min(p, q), max(p, q), owner)
        c = self.key_to_curve.get(key)
        if c is None:
            c = len(self.curves)
            self.curves.append((p, q))
            self.kinds.append(kind)
            self.key_to_curve[key] = c
        return c + 1 if self.curves[c] == (p, q) else -(c + 1)


def build_layout(
    assembly: KreslingAssembly,
    strip_width: float,
    mountain: str = "slit",
    strip_end: float | None = None,
) -> SurfaceLayout:
    """Split the assembly's surfaces into strips and interiors.

    Parameters
    ----------
    assembly : KreslingAssembly
    strip_width : float
        Crease strip width ``w`` [m], in ``(0, max_strip_width(assembly)]``.
    mountain : {"slit", "strip"}
        ``"slit"``: the mountain fold line is an open cut (the facets on its two
        sides have separate curves); ``"strip"``: the two half strips share the curve.
    strip_end : float, optional
        Split every half strip into two *ends* at the ring vertices and a middle: the
        cut at the vertex ``p`` of a fold line lies ``(w/2) cot(alpha/2) + strip_end``
        [m] from ``p`` along it, ``alpha`` the smallest corner angle at ``p`` of the
        strips on that fold line (``(w/2) cot(alpha/2)`` is where the corner's bisector
        meets the inset line, 2.8 mm from the vertex at the 20 degree corners of
        (8, 0.8, 30) with ``w`` = 1 mm), with a cross line to the inset line.  The ends are
        meshed unstructured (:attr:`SurfacePatch.strip_end`), so that a mesh graded at
        the ring vertices has small elements there in every direction; the middle
        stays a trapezoid for the structured band.  ``None`` (default): whole half strips.
        Valid range: ``> 0`` and both cuts of every fold line at most 0.4 of its length
        from their vertex.
    """
    if mountain not in MOUNTAIN_MODES:
        raise ValueError(f"mountain must be one of {MOUNTAIN_MODES}, got {mountain!r}")
    w_max = max_strip_width(assembly)
    if not (np.isfinite(strip_width) and 0.0 < strip_width <= w_max):
        raise ValueError(
            f"strip_width must be in (0, {w_max * 1e3:.4g}] mm for this design "
            f"(90 % of the smallest facet incircle diameter), got {strip_width * 1e3:.4g} mm"
        )
    if strip_end is not None and not (
        isinstance(strip_end, int | float) and np.isfinite(strip_end) and strip_end > 0
    ):
        raise ValueError(f"strip_end must be None or a finite length > 0 m, got {strip_end!r}")
    half = 0.5 * strip_width
    x = assembly.structure.nodes
    st = assembly.structure
    bar_kind = {
        (min(a, b), max(a, b)): int(k) for (a, b), k in zip(st.bars, st.bar_category, strict=True)
    }
    b = _Builder(x)
    patches: list[SurfacePatch] = []
    is_end = ring_is_end(assembly)
    edge_surfaces: dict[int, int] = {}
    facets = np.flatnonzero(assembly.triangle_category == TriangleCategory.FACET)
    N = assembly.design.N
    cuts = (
        None
        if strip_end is None
        else _strip_cuts(assembly, facets, bar_kind, half, strip_end, mountain)
    )
    cut_points: dict[tuple, dict[int, int]] = {}  # fold key -> {end node: cut point}

    def half_strip(p, q, inset_p, inset_q, bis_p, bis_q, kind, owner, **tags):
        """Patches of the half strip on fold ``p -> q``; returns its inset curves in order."""
        region, group = _STRIP_OF_FOLD[kind]
        if cuts is None:
            fold = b.curve(p, q, kind, owner)
            edge_surfaces[abs(fold) - 1] = edge_surfaces.get(abs(fold) - 1, 0) + 1
            ins = b.curve(inset_p, inset_q, CURVE_INSET)
            patches.append(SurfacePatch((fold, bis_q, -ins, -bis_p), region, group, **tags))
            return [ins]
        fold_key = (min(p, q), max(p, q), owner)
        if fold_key not in cut_points:
            distance = cuts[fold_key]
            cut_points[fold_key] = {
                end: b.point(
                    x[end] + distance[end] * (x[other] - x[end]) / np.linalg.norm(x[other] - x[end])
                )
                for end, other in ((p, q), (q, p))
            }
        a_p, a_q = cut_points[fold_key][p], cut_points[fold_key][q]
        direction = b.points[inset_q] - b.points[inset_p]
        direction = direction / np.linalg.norm(direction)

        def foot(a):
            return b.point(
                b.points[inset_p] + np.dot(b.points[a] - b.points[inset_p], direction) * direction
            )

        c_p, c_q = foot(a_p), foot(a_q)
        folds = [
            b.curve(p, a_p, kind, owner),
            b.curve(a_p, a_q, kind, owner),
            b.curve(a_q, q, kind, owner),
        ]
        for fold in folds:
            edge_surfaces[abs(fold) - 1] = edge_surfaces.get(abs(fold) - 1, 0) + 1
        insets = [
            b.curve(inset_p, c_p, CURVE_INSET),
            b.curve(c_p, c_q, CURVE_INSET),
            b.curve(c_q, inset_q, CURVE_INSET),
        ]
        cross_p, cross_q = b.curve(a_p, c_p, CURVE_CROSS), b.curve(a_q, c_q, CURVE_CROSS)
        patches.append(
            SurfacePatch(
                (folds[0], cross_p, -insets[0], -bis_p), region, group, strip_end=True, **tags
            )
        )
        patches.append(
            SurfacePatch((folds[1], cross_q, -insets[1], -cross_p), region, group, **tags)
        )
        patches.append(
            SurfacePatch(
                (folds[2], bis_q, -insets[2], -cross_q), region, group, strip_end=True, **tags
            )
        )
        return insets

    for f in facets:
        tri = [int(v) for v in assembly.triangles[f]]
        p = x[tri]
        lengths = np.array([np.linalg.norm(p[(i + 1) % 3] - p[(i + 2) % 3]) for i in range(3)])
        incentre = lengths @ p / lengths.sum()
        area = 0.5 * np.linalg.norm(np.cross(p[1] - p[0], p[2] - p[0]))
        r_in = 2.0 * area / lengths.sum()
        scale = (r_in - half) / r_in
        inset = [b.point(incentre + scale * (p[i] - incentre)) for i in range(3)]
        cell = int(assembly.triangle_cell[f])
        bis = [b.curve(tri[i], inset[i], CURVE_BISECTOR) for i in range(3)]
        inner = []
        for i in range(3):
            j = (i + 1) % 3
            kind = bar_kind[(min(tri[i], tri[j]), max(tri[i], tri[j]))]
            owner = f if (kind == _BAR_MOUNTAIN and mountain == "slit") else None
            # trapezoid tri[i] -> tri[j] -> inset[j] -> inset[i] -> tri[i]
            inner += half_strip(
                tri[i],
                tri[j],
                inset[i],
                inset[j],
                bis[i],
                bis[j],
                kind,
                owner,
                cell=cell,
                facet=int(f),
            )
        patches.append(
            SurfacePatch(tuple(inner), REGION_FACET, GROUP_FACET, cell=cell, facet=int(f))
        )

    for r in range(assembly.n_rings):
        ring = [int(v) for v in assembly.ring_nodes[r]]
        centre = int(assembly.ring_centres[r])
        c = x[centre]
        apothem = np.linalg.norm(0.5 * (x[ring[0]] + x[ring[1]]) - c)
        scale = (apothem - half) / apothem
        inset = [b.point(c + scale * (x[v] - c)) for v in ring]
        bis = [b.curve(ring[k], inset[k], CURVE_BISECTOR) for k in range(N)]
        inner = []
        for k in range(N):
            m = (k + 1) % N
            inner += half_strip(
                ring[k],
                ring[m],
                inset[k],
                inset[m],
                bis[k],
                bis[m],
                _BAR_POLYGON_SIDE,
                None,
                ring=r,
            )
        region = REGION_END_POLYGON if is_end[r] else REGION_MIDDLE_POLYGON
        patches.append(
            SurfacePatch(
                tuple(inner),
                region,
                polygon_group_name(r, bool(is_end[r])),
                ring=r,
                embedded=(centre,),
            )
        )

    kinds = np.asarray(b.kinds, dtype=np.int64)
    junction = tuple(sorted(c for c, n in edge_surfaces.items() if n > 2))
    slit = (
        tuple(int(c) for c in np.flatnonzero(kinds == _BAR_MOUNTAIN)) if mountain == "slit" else ()
    )
    return SurfaceLayout(
        points=np.asarray(b.points),
        n_nodes=x.shape[0],
        curves=np.asarray(b.curves, dtype=np.int64),
        curve_kind=kinds,
        patches=tuple(patches),
        junction_curves=junction,
        slit_curves=slit,
        strip_width=float(strip_width),
        mountain=mountain,
        strip_end=None if strip_end is None else float(strip_end),
    )


def _strip_cuts(
    assembly, facets, bar_kind: dict, half: float, strip_end: float, mountain: str
) -> dict:
    """Distance [m] of the cut from each end of every fold line: ``{fold key: {end: d}}``.

    ``d = (w/2) cot(alpha/2) + strip_end`` with the smallest corner angle ``alpha`` at that
    end among the strips on the fold line, so that the cross line meets the inset line of
    every one of them beyond its bisector's foot.
    """
    x = assembly.structure.nodes
    cuts: dict[tuple, dict[int, float]] = {}

    def add(p, q, alpha_p, alpha_q, owner):
        cut = cuts.setdefault((min(p, q), max(p, q), owner), {})
        for end, alpha in ((p, alpha_p), (q, alpha_q)):
            cut[end] = max(cut.get(end, 0.0), half / np.tan(0.5 * alpha) + strip_end)

    def angle(at, u, v):
        e, g = x[u] - x[at], x[v] - x[at]
        return float(np.arccos(np.clip(e @ g / np.linalg.norm(e) / np.linalg.norm(g), -1, 1)))

    for f in facets:
        tri = [int(v) for v in assembly.triangles[f]]
        alphas = [angle(tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3]) for i in range(3)]
        for i in range(3):
            j = (i + 1) % 3
            kind = bar_kind[(min(tri[i], tri[j]), max(tri[i], tri[j]))]
            owner = int(f) if (kind == _BAR_MOUNTAIN and mountain == "slit") else None
            add(tri[i], tri[j], alphas[i], alphas[j], owner)
    N = assembly.design.N
    interior = np.pi * (N - 2) / N
    for r in range(assembly.n_rings):
        ring = [int(v) for v in assembly.ring_nodes[r]]
        for k in range(N):
            add(ring[k], ring[(k + 1) % N], interior, interior, None)
    for (p, q, _), cut in cuts.items():
        length = float(np.linalg.norm(x[q] - x[p]))
        worst = max(cut.values())
        if worst > 0.4 * length:
            raise ValueError(
                f"strip_end = {strip_end * 1e3:.4g} mm puts a cut {worst * 1e3:.4g} mm from "
                f"the end of a {length * 1e3:.4g} mm fold line (at most 0.4 of it): strip_end "
                f"must be in (0, {(0.4 * length - (worst - strip_end)) * 1e3:.4g}] mm here"
            )
    return cuts
