"""Conforming triangle meshes of Kresling cells, modules and assemblies with crease strips.

The mesh is built from the same :class:`bar_hinge.kresling.KreslingAssembly` as
the bar-hinge model, so both describe one object: every bar-hinge node is a mesh
vertex at exactly its position, and every fold line (bar) is a chain of mesh
edges.  See :mod:`meshes.layout` for how facets are split into strips and
interiors, :mod:`meshes.regions` for the region names and ``docs/meshes.md``.

Examples
--------
>>> from bar_hinge.design import KreslingDesign
>>> from meshes.surface import MeshOptions, mesh_modules
>>> d = KreslingDesign.from_mm(8, 30, 30, 0.8)
>>> m = mesh_modules(d, [1, 1], MeshOptions(strip_width=1e-3, h=3e-3))  # doctest: +SKIP
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from bar_hinge.design import KreslingDesign
from bar_hinge.kresling import BarCategory, KreslingAssembly, build_assembly, build_cell

from .layout import MOUNTAIN_MODES, SurfaceLayout, build_layout
from .quality import MeshQuality, triangle_areas, triangle_quality
from .regions import REGION_CODES, REGION_NAMES

__all__ = ["KreslingMesh", "MeshOptions", "mesh_assembly", "mesh_cell", "mesh_modules"]

#: Refuse meshes whose estimated triangle count exceeds this (h far too small).
MAX_TRIANGLES = 3_000_000


@dataclass(frozen=True)
class MeshOptions:
    """Mesh size and crease representation.

    Parameters
    ----------
    strip_width : float
        Crease strip width ``w`` [m] (default 1 mm), centred on each fold line.
    h : float
        Global element size away from the strips [m] (default 4 mm).
    min_elements_across : int
        Minimum number of elements across a strip of width ``w``: the strip element
        size is ``h_strip = min(h, w / min_elements_across)`` (default 2, one element
        across each half strip; see ``docs/meshes.md`` for the choice).
    grading : float
        Growth of the element size per unit distance from a strip [-] (default 0.5):
        the size goes linearly from ``h_strip`` at the strip edge to ``h``.
    mountain : {"slit", "strip"}
        ``"slit"`` (default): the mountain fold line is an open cut, as in the paper;
        ``"strip"``: the two mountain half strips share the fold line (closed surface).
    strip_along : float or None
        Element length along the strips [m].  ``None`` (default): unstructured strips
        with isotropic elements of size ``h_strip``.  A value: every half strip is a
        structured (transfinite) band of ``ceil((w/2) / h_strip)`` elements across
        and elements of length about ``strip_along`` along its fold line (elongated
        elements, aspect ``strip_along / h_strip``); the plate interiors grade from
        ``strip_along`` to ``h``.
    vertex_size : float or None
        With ``strip_along``: element length along the strips at the ring vertices
        (the ends of every fold line and of the mountain slits) [m].  The size along
        every strip grows from ``vertex_size`` at both ends to ``strip_along`` in the
        middle (parabolic profile), and the plate interiors grade from ``vertex_size``
        at their corners (rate ``grading``).  ``None`` (default): uniform along.
    strip_end : float or None
        With ``strip_along``: mesh the ends of every half strip at the ring vertices
        unstructured (:func:`meshes.layout.build_layout`, ``strip_end`` [m]: how far
        each end reaches past its corner's bisector foot along the fold line), at most
        the band's size across ``(w/2) / n_across_half`` and graded to ``vertex_size``
        at the vertex, so that the elements there are small in every direction, not
        only along the fold line (the structured band ends in needles as long as the
        bisector, ``(w/2) / sin(alpha/2)`` = 2.9 mm at a 20 degree corner); the band in
        between grades from that size to ``strip_along``.  ``None`` (default): whole
        structured half strips.  ``docs/shell_fe_snap.md``, "F_snap of (8, 0.8, 30):
        mesh study and error estimate" (strip ends).
    strip_end_size : float or None
        With ``strip_end``: the largest element size in the unstructured ends [m]
        (graded to ``vertex_size`` at the vertex as before).  ``None`` (default): the
        band's size across, ``(w/2) / n_across_half``.  A value decouples the ends from
        the bands, so that the bands can be refined across without refining the ends
        (which F_snap of the snap scene hardly depends on: -0.13 % from 0.5 to 0.125 mm,
        ``docs/shell_fe_snap.md``, "F_snap of (8, 0.8, 30): mesh study and error
        estimate"); the bands still grade along from their own size across.
    """

    strip_width: float = 1.0e-3
    h: float = 4.0e-3
    min_elements_across: int = 2
    grading: float = 0.5
    mountain: str = "slit"
    strip_along: float | None = None
    vertex_size: float | None = None
    strip_end: float | None = None
    strip_end_size: float | None = None

    def __post_init__(self) -> None:
        for name in ("strip_width", "h", "grading"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        n = self.min_elements_across
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 1 <= n <= 100:
            raise ValueError(f"min_elements_across must be an integer in [1, 100], got {n!r}")
        sa = self.strip_along
        if sa is not None and not (isinstance(sa, int | float) and math.isfinite(sa) and sa > 0):
            raise ValueError(f"strip_along must be None or a finite number > 0, got {sa!r}")
        vs = self.vertex_size
        if vs is not None and not (isinstance(vs, int | float) and math.isfinite(vs) and vs > 0):
            raise ValueError(f"vertex_size must be None or a finite number > 0, got {vs!r}")
        if vs is not None and sa is None:
            raise ValueError("vertex_size needs strip_along (structured strips)")
        se = self.strip_end
        if se is not None and not (isinstance(se, int | float) and math.isfinite(se) and se > 0):
            raise ValueError(f"strip_end must be None or a finite number > 0, got {se!r}")
        if se is not None and sa is None:
            raise ValueError("strip_end needs strip_along (structured strips)")
        es = self.strip_end_size
        if es is not None and not (isinstance(es, int | float) and math.isfinite(es) and es > 0):
            raise ValueError(f"strip_end_size must be None or a finite number > 0, got {es!r}")
        if es is not None and se is None:
            raise ValueError("strip_end_size needs strip_end (unstructured strip ends)")
        if self.mountain not in MOUNTAIN_MODES:
            raise ValueError(f"mountain must be one of {MOUNTAIN_MODES}, got {self.mountain!r}")

    @property
    def h_strip(self) -> float:
        """Element size in the strips [m] (across the strips if ``strip_along`` is set)."""
        return min(self.h, self.strip_width / self.min_elements_across)

    @property
    def n_across_half(self) -> int:
        """Elements across a half strip of a structured strip."""
        return max(1, math.ceil(0.5 * self.strip_width / self.h_strip - 1e-9))


@dataclass(frozen=True, eq=False)
class KreslingMesh:
    """A triangle surface mesh of a Kresling assembly with tagged regions.

    Attributes
    ----------
    assembly : KreslingAssembly
        The bar-hinge model the mesh was built from.
    options : MeshOptions
    points : (n_vertices, 3) array
        Vertex positions [m].
    triangles : (n_triangles, 3) int array
        Oriented with the normal pointing away from the axis on the side facets and
        along ``+z`` on the polygon plates.
    region : (n_triangles,) int array
        Region codes (:data:`meshes.regions.REGION_NAMES`).
    group : (n_triangles,) int array
        Physical group tag; names in ``group_names``.
    group_names : dict int -> str
    ring : (n_triangles,) int array
        Ring of a polygon plate triangle, else -1.
    cell : (n_triangles,) int array
        Cell of a side facet triangle, else -1.
    facet : (n_triangles,) int array
        Index into ``assembly.triangles`` of the side facet, else -1.
    node_vertex : (n_nodes,) int array
        Mesh vertex of each bar-hinge node (``points[node_vertex] == structure.nodes``).
    slit_edges, junction_edges : (k, 2) int arrays
        Mesh edges along the mountain slits (both sides) and the three-surface junctions.
    quality : MeshQuality
    runtime_s : float
        Wall time of building and meshing [s].
    """

    assembly: KreslingAssembly
    options: MeshOptions
    points: np.ndarray
    triangles: np.ndarray
    region: np.ndarray
    group: np.ndarray
    group_names: dict[int, str]
    ring: np.ndarray
    cell: np.ndarray
    facet: np.ndarray
    node_vertex: np.ndarray
    slit_edges: np.ndarray
    junction_edges: np.ndarray
    quality: MeshQuality
    runtime_s: float
    layout: SurfaceLayout = field(repr=False)

    @property
    def n_vertices(self) -> int:
        return self.points.shape[0]

    @property
    def n_triangles(self) -> int:
        return self.triangles.shape[0]

    @property
    def region_names(self) -> dict[int, str]:
        """Region code -> name."""
        return dict(REGION_NAMES)

    @property
    def group_tags(self) -> dict[str, int]:
        """Physical group name -> tag."""
        return {name: tag for tag, name in self.group_names.items()}

    def select(self, name: str) -> np.ndarray:
        """Indices of the triangles of a physical group or region, by name.

        Region names (``facet``, ``crease_valley``, ``end_polygon``, ...) select every
        triangle of that kind; per-ring names (``end_polygon_0``, ``middle_polygon_1``)
        the interior of one polygon plate.
        """
        tags = self.group_tags
        if name in tags:
            return np.flatnonzero(self.group == tags[name])
        if name in REGION_CODES:
            return np.flatnonzero(self.region == REGION_CODES[name])
        raise KeyError(f"no region or group named {name!r}; groups: {sorted(tags)}")

    def group_counts(self) -> dict[str, int]:
        """Physical group name -> triangle count (groups partition the triangles)."""
        counts = np.bincount(self.group, minlength=max(self.group_names) + 1)
        return {name: int(counts[tag]) for tag, name in sorted(self.group_names.items())}

    def region_counts(self) -> dict[str, int]:
        """Region name -> triangle count."""
        counts = np.bincount(self.region, minlength=len(REGION_NAMES))
        return {name: int(counts[code]) for code, name in REGION_NAMES.items()}

    def areas(self) -> np.ndarray:
        """Area of every triangle [m^2]."""
        return triangle_areas(self.points, self.triangles)


def _estimated_triangles(assembly: KreslingAssembly, options: MeshOptions) -> float:
    x = assembly.structure.nodes
    total = triangle_areas(x, assembly.triangles).sum()
    st = assembly.structure
    length = st.rest_length[st.bar_category != BarCategory.POLYGON_SPOKE].sum()
    strip = min(total, 2.0 * length * options.strip_width)
    if options.strip_along is not None:
        return (strip / (options.h_strip * options.strip_along) + total / options.h**2) / 0.433
    return (strip / options.h_strip**2 + total / options.h**2) / 0.433


def _orient(points: np.ndarray, triangles: np.ndarray, ring: np.ndarray) -> np.ndarray:
    p = points[triangles]
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    centroid = p.mean(axis=1)
    outward = np.where(
        ring[:, None] >= 0, np.array([0.0, 0.0, 1.0]), centroid * np.array([1.0, 1.0, 0.0])
    )
    flip = np.einsum("ij,ij->i", normal, outward) < 0
    out = triangles.copy()
    out[flip] = out[flip][:, [0, 2, 1]]
    return out


def mesh_assembly(assembly: KreslingAssembly, options: MeshOptions | None = None) -> KreslingMesh:
    """Mesh a Kresling assembly (a cell, module or stack of modules) with Gmsh.

    Raises
    ------
    ValueError
        A strip wider than the facets allow, or sizes giving an absurd triangle count.
    """
    from .gmsh_model import add_layout, extract_mesh, mesh_options
    from .gmsh_session import gmsh_session

    options = options or MeshOptions()
    start = time.perf_counter()
    layout = build_layout(assembly, options.strip_width, options.mountain, options.strip_end)
    estimate = _estimated_triangles(assembly, options)
    if estimate > MAX_TRIANGLES:
        raise ValueError(
            f"h = {options.h * 1e3:.4g} mm and h_strip = {options.h_strip * 1e3:.4g} mm give about "
            f"{estimate:.3g} triangles (more than {MAX_TRIANGLES}); increase h or the strip "
            "width, or decrease min_elements_across"
        )
    with gmsh_session(
        "kresling-mesh",
        mesh_options(options.h, min(options.h_strip, options.vertex_size or options.h_strip)),
    ) as gmsh:
        tags = add_layout(
            gmsh,
            layout,
            options.h,
            options.h_strip,
            options.grading,
            strip_along=options.strip_along,
            n_across=options.n_across_half,
            vertex_size=options.vertex_size,
            strip_end_size=options.strip_end_size,
        )
        gmsh.model.mesh.generate(2)
        raw = extract_mesh(gmsh, layout)
    patches = layout.patches
    pick = np.asarray
    region = pick([p.region for p in patches], dtype=np.int64)[raw.patch]
    group = pick([tags[p.group] for p in patches], dtype=np.int64)[raw.patch]
    ring = pick([p.ring for p in patches], dtype=np.int64)[raw.patch]
    cell = pick([p.cell for p in patches], dtype=np.int64)[raw.patch]
    facet = pick([p.facet for p in patches], dtype=np.int64)[raw.patch]
    triangles = _orient(raw.points, raw.triangles, ring)
    quality = triangle_quality(raw.points, triangles)
    return KreslingMesh(
        assembly=assembly,
        options=options,
        points=raw.points,
        triangles=triangles,
        region=region,
        group=group,
        group_names={tag: name for name, tag in tags.items()},
        ring=ring,
        cell=cell,
        facet=facet,
        node_vertex=raw.node_vertex,
        slit_edges=raw.slit_edges,
        junction_edges=raw.junction_edges,
        quality=quality,
        runtime_s=time.perf_counter() - start,
        layout=layout,
    )


def mesh_modules(
    design: KreslingDesign, states: Sequence[int] | int, options: MeshOptions | None = None
) -> KreslingMesh:
    """Mesh modules stacked base to top, each in state 0 or 1 (see ``build_assembly``)."""
    return mesh_assembly(build_assembly(design, states), options)


def mesh_cell(
    design: KreslingDesign, state: int, chirality: int = 1, options: MeshOptions | None = None
) -> KreslingMesh:
    """Mesh a single cell with both end polygons."""
    return mesh_assembly(build_cell(design, state, chirality), options)
