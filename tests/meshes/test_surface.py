"""Surface meshes with crease strips: topology, areas, bar-hinge coincidence, regions, sizes."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from bar_hinge.design import KreslingDesign
from bar_hinge.kresling import BarCategory, TriangleCategory, build_cell
from meshes.layout import build_layout, max_strip_width
from meshes.quality import edge_counts, triangle_areas
from meshes.regions import REGION_NAMES
from meshes.surface import MeshOptions, mesh_assembly, mesh_cell, mesh_modules

from .conftest import COARSE


def _edge_set(edges: np.ndarray) -> set[tuple[int, int]]:
    return {tuple(e) for e in np.sort(np.asarray(edges), axis=1).tolist()}


@pytest.mark.parametrize("which", ["slit_mesh", "strip_mesh"])
def test_edges_are_manifold_except_at_junctions_and_slits(which, request):
    mesh = request.getfixturevalue(which)
    edges, counts = edge_counts(mesh.triangles)
    assert counts.max() == 3
    triple = _edge_set(edges[counts == 3])
    assert triple == _edge_set(mesh.junction_edges)
    # junctions: the polygon sides of the interior rings 1 .. n_rings - 2, three surfaces each
    a = mesh.assembly
    x = a.structure.nodes
    n_inner = a.n_rings - 2
    side = np.linalg.norm(x[a.ring_nodes[0, 1]] - x[a.ring_nodes[0, 0]])
    lengths = np.linalg.norm(np.diff(mesh.points[mesh.junction_edges], axis=1)[:, 0], axis=1)
    assert lengths.sum() == pytest.approx(n_inner * a.design.N * side, rel=1e-12)
    z = mesh.points[mesh.junction_edges][..., 2]
    assert np.all(np.isin(np.round(z, 12), np.round(a.ring_z[1:-1], 12)))
    boundary = _edge_set(edges[counts == 1])
    if mesh.options.mountain == "slit":
        assert boundary == _edge_set(mesh.slit_edges)
    else:
        assert boundary == set()
        assert len(mesh.slit_edges) == 0


def test_boundary_is_exactly_the_mountain_slits(slit_mesh):
    mesh = slit_mesh
    st = mesh.assembly.structure
    mountains = st.bars[st.bar_category == BarCategory.MOUNTAIN]
    x = st.nodes
    p = mesh.points[mesh.slit_edges]  # (k, 2, 3)
    a, b = x[mountains[:, 0]], x[mountains[:, 1]]
    # every slit edge lies on one mountain fold line
    on_line = np.zeros(len(p), dtype=bool)
    for i in range(len(mountains)):
        t = b[i] - a[i]
        both = np.ones(len(p), dtype=bool)
        for end in (0, 1):
            d = p[:, end] - a[i]
            s = d @ t / (t @ t)
            off = np.linalg.norm(d - s[:, None] * t, axis=1)
            both &= (off < 1e-12) & (s > -1e-12) & (s < 1 + 1e-12)
        on_line |= both
    assert on_line.all()
    # both sides of every mountain line are boundary: total boundary length = 2 * sum(M)
    total = np.linalg.norm(p[:, 1] - p[:, 0], axis=1).sum()
    mountain = st.rest_length[st.bar_category == BarCategory.MOUNTAIN]
    assert total == pytest.approx(2 * mountain.sum(), rel=1e-12)
    assert mountain == pytest.approx(mesh.assembly.design.M, rel=1e-12)


@pytest.mark.parametrize("which", ["slit_mesh", "strip_mesh"])
def test_facet_and_polygon_areas_equal_analytic_areas(which, request):
    mesh = request.getfixturevalue(which)
    d = mesh.assembly.design
    area = mesh.areas()
    facet_area = 0.5 * d.P * d.V * math.sin(d.theta)  # analytic facet area (sides P, V, angle)
    sides = mesh.assembly.triangles[mesh.assembly.triangle_category == TriangleCategory.FACET]
    per_facet = np.bincount(
        mesh.facet[mesh.facet >= 0],
        weights=area[mesh.facet >= 0],
        minlength=len(mesh.assembly.triangles),
    )
    facets = np.flatnonzero(mesh.assembly.triangle_category == TriangleCategory.FACET)
    assert len(facets) == len(sides)
    np.testing.assert_allclose(per_facet[facets], facet_area, rtol=1e-9)
    polygon_area = 0.5 * d.N * d.R**2 * math.sin(2 * math.pi / d.N)
    per_ring = np.bincount(mesh.ring[mesh.ring >= 0], weights=area[mesh.ring >= 0])
    np.testing.assert_allclose(per_ring, polygon_area, rtol=1e-9)
    # the facet interior is the triangle inset by w/2: area scales with ((r - w/2) / r)^2
    r_in = 2 * facet_area / (d.P + d.V + d.M)
    interior = np.bincount(
        mesh.facet[mesh.region == 0],
        weights=area[mesh.region == 0],
        minlength=len(mesh.assembly.triangles),
    )[facets]
    half = 0.5 * mesh.options.strip_width
    np.testing.assert_allclose(interior, facet_area * ((r_in - half) / r_in) ** 2, rtol=1e-9)


def test_strip_triangles_lie_within_half_width_of_their_fold_line(slit_mesh):
    mesh = slit_mesh
    x = mesh.assembly.structure.nodes
    half = 0.5 * mesh.options.strip_width
    centroid = mesh.points[mesh.triangles].mean(axis=1)
    for code in (1, 2, 3):
        sel = np.flatnonzero((mesh.region == code) & (mesh.facet >= 0))
        tri = mesh.assembly.triangles[mesh.facet[sel]]
        dist = np.full(len(sel), np.inf)
        for i in range(3):
            a, b = x[tri[:, i]], x[tri[:, (i + 1) % 3]]
            t = b - a
            s = np.clip(
                np.einsum("ij,ij->i", centroid[sel] - a, t) / np.einsum("ij,ij->i", t, t), 0, 1
            )
            dist = np.minimum(dist, np.linalg.norm(centroid[sel] - a - s[:, None] * t, axis=1))
        assert dist.max() < half
    inner = mesh.region == 0
    assert inner.any()


@pytest.mark.parametrize("which", ["slit_mesh", "strip_mesh"])
def test_fold_line_vertices_coincide_with_bar_hinge_nodes(which, request):
    mesh = request.getfixturevalue(which)
    st = mesh.assembly.structure
    np.testing.assert_array_equal(mesh.points[mesh.node_vertex], st.nodes)
    assert len(np.unique(mesh.node_vertex)) == st.n_nodes
    # every fold line (all bars but the polygon spokes) is a chain of mesh edges
    edges, _ = edge_counts(mesh.triangles)
    pe = mesh.points[edges]
    for bar, cat, length in zip(st.bars, st.bar_category, st.rest_length, strict=True):
        if cat == 1:
            continue
        a, b = st.nodes[bar[0]], st.nodes[bar[1]]
        t = (b - a) / length
        on = np.ones(len(edges), dtype=bool)
        for end in (0, 1):
            dv = pe[:, end] - a
            s = dv @ t
            on &= (
                (np.linalg.norm(dv - s[:, None] * t, axis=1) < 1e-12)
                & (s > -1e-12)
                & (s < length + 1e-12)
            )
        covered = np.linalg.norm(pe[on, 1] - pe[on, 0], axis=1).sum()
        copies = 2 if (cat == 3 and mesh.options.mountain == "slit") else 1
        assert covered == pytest.approx(copies * length, rel=1e-12)


def test_every_named_region_exists_and_is_not_empty(slit_mesh):
    counts = slit_mesh.group_counts()
    expected = {
        "facet",
        "crease_valley",
        "crease_mountain",
        "crease_facet_polygon",
        "end_polygon_0",
        "middle_polygon_1",
        "end_polygon_2",
        "middle_polygon_3",
        "end_polygon_4",
    }
    assert set(counts) == expected
    tags = slit_mesh.group_tags  # fixed tags documented in docs/meshes.md
    assert [
        tags[g]
        for g in (
            "facet",
            "crease_valley",
            "crease_mountain",
            "crease_facet_polygon",
            "end_polygon_0",
        )
    ] == [1, 2, 3, 4, 5]
    assert all(n > 0 for n in counts.values())
    assert sum(counts.values()) == slit_mesh.n_triangles
    assert all(n > 0 for n in slit_mesh.region_counts().values())
    assert set(slit_mesh.region_counts()) == set(REGION_NAMES.values())
    # load and support patches found by name: the polygon plate interiors at the ring heights
    for name, ring in (
        ("end_polygon_0", 0),
        ("middle_polygon_1", 1),
        ("end_polygon_2", 2),
        ("end_polygon_4", 4),
    ):
        z = slit_mesh.points[slit_mesh.triangles[slit_mesh.select(name)], 2]
        np.testing.assert_allclose(z, slit_mesh.assembly.ring_z[ring], atol=1e-15)
    with pytest.raises(KeyError):
        slit_mesh.select("no_such_region")


def test_triangles_are_oriented_outward(slit_mesh):
    p = slit_mesh.points[slit_mesh.triangles]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    c = p.mean(axis=1)
    side = slit_mesh.ring < 0
    assert np.all(np.einsum("ij,ij->i", n[side], c[side] * [1, 1, 0]) > 0)
    assert np.all(n[~side, 2] > 0)


def test_strip_size_and_quality_figures(slit_mesh):
    mesh = slit_mesh
    q = mesh.quality
    h_strip = mesh.options.h_strip
    assert h_strip == pytest.approx(1e-3)
    crease = np.isin(mesh.region, [1, 2, 3])
    e = np.linalg.norm(
        mesh.points[mesh.triangles[crease]]
        - mesh.points[np.roll(mesh.triangles[crease], 1, axis=1)],
        axis=2,
    )
    assert np.median(e) < 1.5 * h_strip
    assert e.max() < 2.5 * h_strip
    d = mesh.assembly.design
    # the smallest angle is set by the bisector split: half the smallest facet angle
    facet_angles = [d.theta, math.acos((d.V**2 + d.M**2 - d.P**2) / (2 * d.V * d.M))]
    facet_angles.append(math.pi - sum(facet_angles))
    assert 0 < q.min_angle_deg <= math.degrees(min(facet_angles)) / 2 + 1e-6
    assert q.min_angle_deg > 0.9 * math.degrees(min(facet_angles)) / 2
    assert 1.0 <= q.mean_aspect_ratio < 1.3
    assert q.max_aspect_ratio < 10


def test_triangle_count_grows_like_h_to_minus_two():
    """Uniform size (h <= w): count = a h^-2 + b h^-1 (the boundary layer of the many patches)."""
    design = KreslingDesign.from_mm(4, 30.0, 30.0, 0.7)
    sizes = np.array([4e-3, 2e-3, 1e-3])
    counts = [
        mesh_cell(
            design, 1, options=MeshOptions(strip_width=6e-3, h=h, min_elements_across=1)
        ).n_triangles
        for h in sizes
    ]
    slopes = np.diff(np.log(counts)) / np.diff(np.log(sizes))
    assert -2.1 < slopes[-1] < -1.9
    assert slopes[-1] < slopes[0] < -1.5  # approaches -2 from above as h -> 0
    # the h^-2 coefficient matches the surface area: a = area / (sqrt(3)/4) within 15 %
    area = mesh_cell(design, 1, options=MeshOptions(strip_width=6e-3, h=4e-3)).areas().sum()
    A = np.stack([sizes**-2.0, sizes**-1.0], axis=1)
    a, _ = np.linalg.lstsq(A, np.asarray(counts, dtype=float), rcond=None)[0]
    assert a == pytest.approx(area / (math.sqrt(3) / 4), rel=0.15)


def test_invalid_options_raise_value_errors(design):
    cell = build_cell(design, 1)
    w_max = max_strip_width(cell)
    with pytest.raises(ValueError, match="strip_width"):
        mesh_assembly(cell, replace(COARSE, strip_width=1.01 * w_max))
    with pytest.raises(ValueError, match="strip_width"):
        build_layout(cell, -1e-3)
    for kwargs in (
        {"h": 0.0},
        {"h": -1.0},
        {"h": math.nan},
        {"strip_width": 0.0},
        {"min_elements_across": 0},
        {"grading": 0.0},
        {"mountain": "glued"},
    ):
        with pytest.raises(ValueError, match=next(iter(kwargs))):
            MeshOptions(**kwargs)
    with pytest.raises(ValueError, match="triangles"):
        mesh_assembly(cell, MeshOptions(h=1e-5, strip_width=1e-3))


def test_meshes_are_deterministic_and_do_not_leak_gmsh_state(design):
    import gmsh

    cell = build_cell(design, 0)
    options = replace(COARSE, h=8e-3)
    a = mesh_assembly(cell, options)
    assert not gmsh.isInitialized()
    b = mesh_assembly(cell, options)
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.triangles, b.triangles)
    np.testing.assert_array_equal(a.group, b.group)
    assert not gmsh.isInitialized()


def test_gmsh_session_finalizes_on_error_and_respects_a_callers_session(design):
    import gmsh

    from meshes.gmsh_session import gmsh_session

    def fail_inside_a_session():
        with gmsh_session("t"):
            assert gmsh.isInitialized()
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        fail_inside_a_session()
    assert not gmsh.isInitialized()

    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("caller")
        gmsh.model.geo.addPoint(0, 0, 0)
        gmsh.model.geo.synchronize()
        algorithm = gmsh.option.getNumber("Mesh.Algorithm")
        mesh = mesh_assembly(build_cell(design, 1), replace(COARSE, h=8e-3))
        assert mesh.n_triangles > 0
        assert gmsh.isInitialized()
        assert gmsh.model.getCurrent() == "caller"
        assert gmsh.model.getEntities(0) == [(0, 1)]
        assert gmsh.option.getNumber("Mesh.Algorithm") == algorithm
    finally:
        gmsh.finalize()


def test_triangle_areas_of_a_unit_triangle():
    pts = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert triangle_areas(pts, np.array([[0, 1, 2]]))[0] == pytest.approx(0.5)


def test_structured_strips_strip_along():
    import numpy as np
    import pytest

    from bar_hinge.design import KreslingDesign
    from meshes.quality import triangle_areas
    from meshes.surface import MeshOptions, mesh_modules

    d = KreslingDesign.from_mm(8, 30, 30, 0.8)
    base = dict(strip_width=1e-3, h=8e-3, min_elements_across=2)
    m = mesh_modules(d, [1], MeshOptions(strip_along=4e-3, **base))
    ref = mesh_modules(d, [1], MeshOptions(**base))
    asm = m.assembly
    total = triangle_areas(asm.structure.nodes, asm.triangles).sum()
    assert m.areas().sum() == pytest.approx(total, rel=1e-12)
    assert np.allclose(m.points[m.node_vertex], asm.structure.nodes, atol=0)
    strips = m.region_counts()
    assert strips["crease_valley"] < 0.5 * ref.region_counts()["crease_valley"]
    assert m.n_triangles < ref.n_triangles
    # one element across each half strip: no strip vertex strictly inside the half strip band
    valley = m.select("crease_valley")
    assert len(valley) % 2 == 0
    with pytest.raises(ValueError, match="strip_along"):
        MeshOptions(strip_along=-1.0)


def test_vertex_grading_refines_strips_at_ring_vertices():
    from meshes.gmsh_model import _along_count
    from meshes.surface import mesh_modules

    # the Bump count: coefficient 1 gives the uniform count, the integral is atanh(sqrt k)/sqrt k
    assert _along_count(40e-3, 4e-3, None) == (11, 1.0)
    n, coef = _along_count(40e-3, 4e-3, 0.04e-3)
    k = 1 - 0.01
    assert coef == pytest.approx(0.01)
    assert n - 1 == math.ceil(10 * math.atanh(math.sqrt(k)) / math.sqrt(k))
    d = KreslingDesign.from_mm(8, 30, 30, 0.8)
    base = dict(strip_width=1e-3, h=8e-3, min_elements_across=2, strip_along=4e-3)
    uniform = mesh_modules(d, [1], MeshOptions(**base))
    graded = mesh_modules(d, [1], MeshOptions(vertex_size=0.1e-3, **base))
    asm = graded.assembly
    assert graded.areas().sum() == pytest.approx(uniform.areas().sum(), rel=1e-12)
    assert np.allclose(graded.points[graded.node_vertex], asm.structure.nodes, atol=0)
    # the slit edges next to the ring vertices are about vertex_size long, in the middle ~4 mm
    e = graded.slit_edges
    length = np.linalg.norm(graded.points[e[:, 1]] - graded.points[e[:, 0]], axis=1)
    ring = set(graded.node_vertex.tolist()) - set(graded.node_vertex[asm.ring_centres].tolist())
    at_vertex = np.array([a in ring or b in ring for a, b in e.tolist()])
    assert at_vertex.sum() == 2 * len(graded.layout.slit_curves)
    assert np.all(length[at_vertex] < 0.2e-3)
    assert length.max() == pytest.approx(4e-3, rel=0.25)
    u = uniform.slit_edges
    assert np.linalg.norm(uniform.points[u[:, 1]] - uniform.points[u[:, 0]], axis=1).min() > 3e-3
    assert graded.n_triangles > uniform.n_triangles
    with pytest.raises(ValueError, match="vertex_size"):
        MeshOptions(vertex_size=1e-4)  # needs strip_along
    with pytest.raises(ValueError, match="vertex_size"):
        MeshOptions(strip_along=4e-3, vertex_size=0.0)


def test_elements_across_a_half_strip_follow_min_elements_across():
    """``min_elements_across`` counts elements across the whole strip: 1 and 2 both give one
    element across each half strip, 4 gives two (the snap's across study needs 4 and 8)."""
    counts = {
        k: MeshOptions(strip_width=1e-3, h=48e-3, min_elements_across=k).n_across_half
        for k in (1, 2, 3, 4, 8)
    }
    assert counts == {1: 1, 2: 1, 3: 2, 4: 2, 8: 4}
    d = KreslingDesign.from_mm(8, 30, 30, 0.8)
    valley = {}
    for k in (2, 4):
        opts = MeshOptions(strip_width=1e-3, h=48e-3, strip_along=16e-3, min_elements_across=k)
        valley[k] = len(mesh_modules(d, [1], opts).select("crease_valley"))
    assert valley[4] == 2 * valley[2]


def test_strip_ends_make_the_elements_at_the_ring_vertices_small_in_every_direction():
    """``strip_end``: the structured half strips end in needles as long as the corner's
    bisector (2.9 mm at the 20 degree corners of (8, 0.8, 30)); unstructured ends graded to
    ``vertex_size`` make every edge at a ring vertex about that size, keep the surface, the
    nodes, the regions and the slits, and leave the bands in the middle structured."""
    d = KreslingDesign.from_mm(8, 30, 30, 0.8)
    base = dict(
        strip_width=1e-3, h=32e-3, min_elements_across=2, strip_along=16e-3, vertex_size=62.5e-6
    )
    meshes = {se: mesh_modules(d, [1], MeshOptions(strip_end=se, **base)) for se in (None, 5e-4)}

    def longest_edge_at_ring_vertices(m):
        ring = np.setdiff1d(m.node_vertex, m.node_vertex[m.assembly.ring_centres])
        tri = m.triangles
        touching = tri[np.isin(tri, ring).any(axis=1)]
        p = m.points
        edges = [p[touching[:, a]] - p[touching[:, b]] for a, b in ((0, 1), (1, 2), (2, 0))]
        return max(float(np.linalg.norm(e, axis=1).max()) for e in edges)

    # the needle: one edge is the whole bisector of the 20.1 degree corner (one element
    # across the half strip), 0.5 mm / sin(10.05 deg) = 2.87 mm
    needle = 0.5e-3 / math.sin(math.radians(20.1 / 2))
    assert needle < longest_edge_at_ring_vertices(meshes[None]) < 1.1 * needle
    ended = meshes[5e-4]
    assert longest_edge_at_ring_vertices(ended) < 2 * 62.5e-6
    asm = ended.assembly
    assert ended.areas().sum() == pytest.approx(meshes[None].areas().sum(), rel=1e-12)
    assert np.allclose(ended.points[ended.node_vertex], asm.structure.nodes, atol=0)
    assert set(ended.region_counts()) == set(meshes[None].region_counts())
    layout = ended.layout
    n_half_strips = sum(1 for p in meshes[None].layout.patches if p.group.startswith("crease"))
    assert sum(p.strip_end for p in layout.patches) == 2 * n_half_strips
    # every slit bank is cut in three; the slit is still the whole mountain fold line
    assert len(layout.slit_curves) == 3 * len(meshes[None].layout.slit_curves)
    e = ended.slit_edges
    slit_length = np.linalg.norm(ended.points[e[:, 1]] - ended.points[e[:, 0]], axis=1).sum()
    mountains = asm.structure.bars[asm.structure.bar_category == 3]
    x = asm.structure.nodes
    fold_length = np.linalg.norm(x[mountains[:, 1]] - x[mountains[:, 0]], axis=1).sum()
    assert slit_length == pytest.approx(2 * fold_length, rel=1e-12)
    with pytest.raises(ValueError, match="strip_end"):
        MeshOptions(strip_end=5e-4)  # needs strip_along
    with pytest.raises(ValueError, match="strip_end must be in"):
        build_layout(asm, 1e-3, strip_end=10e-3)


def test_strip_end_size_coarsens_the_ends_and_leaves_the_bands_alone():
    """``strip_end_size``: the ends at a ring vertex get elements up to that size while
    the bands keep their elements across; ``None`` and the band's size across give the
    same mesh, bit for bit."""
    d = KreslingDesign.from_mm(8, 30, 30, 0.8)
    base = dict(
        strip_width=1e-3,
        h=32e-3,
        min_elements_across=8,  # four elements, 0.125 mm, across each half strip
        strip_along=16e-3,
        vertex_size=62.5e-6,
        strip_end=5e-4,
    )
    meshes = {
        es: mesh_modules(d, [1], MeshOptions(strip_end_size=es, **base))
        for es in (None, 0.125e-3, 0.5e-3)
    }
    default, coarse = meshes[None], meshes[0.5e-3]
    assert np.array_equal(default.points, meshes[0.125e-3].points)
    assert np.array_equal(default.triangles, meshes[0.125e-3].triangles)
    crease = [code for code, name in REGION_NAMES.items() if name.startswith("crease")]

    def near_ring_vertices(m, radius):
        ring = np.setdiff1d(m.node_vertex, m.node_vertex[m.assembly.ring_centres])
        near = np.zeros(len(m.points), dtype=bool)
        for v in ring:
            near |= np.linalg.norm(m.points - m.points[v], axis=1) < radius
        return near

    def longest_crease_edge_near_ring_vertices(m):
        # every half strip end reaches at least 0.91 mm from its vertex along the fold
        # line: crease triangles within 0.9 mm of a ring vertex lie in the ends
        near = near_ring_vertices(m, 0.9e-3)
        tri = m.triangles[np.isin(m.region, crease) & near[m.triangles].all(axis=1)]
        p = m.points
        edges = [p[tri[:, a]] - p[tri[:, b]] for a, b in ((0, 1), (1, 2), (2, 0))]
        return max(float(np.linalg.norm(e, axis=1).max()) for e in edges)

    def band_middles(m):
        # the ends reach at most 3.34 mm from their vertex (the 20.1 degree corners)
        far = ~near_ring_vertices(m, 3.5e-3)
        tri = m.triangles[np.isin(m.region, crease) & far[m.triangles].all(axis=1)]
        centroids = np.round(m.points[tri].mean(axis=1), 12)
        return centroids[np.lexsort(centroids.T[::-1])]  # rows in lexicographic order

    assert longest_crease_edge_near_ring_vertices(default) < 1.5 * 0.125e-3
    assert 2 * 0.125e-3 < longest_crease_edge_near_ring_vertices(coarse) < 1.5 * 0.5e-3
    assert len(coarse.triangles) < 0.6 * len(default.triangles)
    assert coarse.areas().sum() == pytest.approx(default.areas().sum(), rel=1e-12)
    assert np.allclose(coarse.points[coarse.node_vertex], coarse.assembly.structure.nodes, atol=0)
    middles = band_middles(default)
    assert len(middles) > 1000
    assert np.array_equal(middles, band_middles(coarse))
    with pytest.raises(ValueError, match="strip_end_size needs strip_end"):
        MeshOptions(strip_along=16e-3, strip_end_size=5e-4)
    with pytest.raises(ValueError, match="strip_end_size must be"):
        MeshOptions(strip_along=16e-3, strip_end=5e-4, strip_end_size=-1.0)
