"""Bar-consistent anisotropic membrane: tensor algebra, exact bar energy, Kresling tables."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401

from shell_fe import ShellMaterial, mesh_from_arrays, strain_energy_of
from shell_fe.element.membrane import (
    BarMembrane,
    bar_triangle_weights,
    isotropic_voigt,
    voigt_from_directions,
)


def _frame_of(normal):
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    a = np.cross(n, [0.3, 0.5, 0.7])
    a /= np.linalg.norm(a)
    return a, np.cross(n, a), n


def test_equilateral_triangle_of_shared_bars_is_the_isotropic_sheet():
    EA, a = 4700.0, 0.0385
    rng = np.random.default_rng(0)
    for _ in range(5):
        e1, e2, _e3 = _frame_of(rng.normal(size=3))
        rot = rng.uniform(0, 2 * np.pi)
        corners = [
            a
            * (math.cos(rot + k * 2 * np.pi / 3) * e1 + math.sin(rot + k * 2 * np.pi / 3) * e2)
            / math.sqrt(3)
            for k in range(3)
        ]
        dirs, wts = bar_triangle_weights(np.array([corners]), np.full((1, 3), EA / 2))
        C = voigt_from_directions(dirs, wts, e1[None], e2[None])[0]
        Et = 2 * EA / (math.sqrt(3) * a)
        iso = isotropic_voigt(np.array(Et), np.array(1 / 3), np.array(1.0))
        assert np.allclose(C, iso, rtol=1e-12, atol=1e-9 * Et)


def test_voigt_energy_equals_bar_energy_for_any_uniform_strain():
    rng = np.random.default_rng(1)
    x = np.array([[0.0, 0.0, 0.0], [0.05, 0.01, 0.0], [0.012, 0.04, 0.0]])
    EA = np.array([4700.0, 47.0, 2350.0])
    dirs, wts = bar_triangle_weights(x[None], EA[None])
    C = voigt_from_directions(dirs, wts, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))[0]
    area = 0.5 * abs(np.cross(x[1] - x[0], x[2] - x[0])[2])
    for _ in range(5):
        e = rng.normal(size=(2, 2))
        e = 0.5 * (e + e.T)
        ev = np.array([e[0, 0], e[1, 1], 2 * e[0, 1]])
        bars = 0.0
        for i in range(3):
            d = x[(i + 1) % 3, :2] - x[i, :2]
            L = np.linalg.norm(d)
            bars += 0.5 * EA[i] / L * (d @ e @ d / L) ** 2
        assert area * 0.5 * ev @ C @ ev == pytest.approx(bars, rel=1e-12)
    assert np.all(np.linalg.eigvalsh(C) > 0)


def _fine_triangle_mesh(x, n):
    """Triangle ``x`` split into n^2 similar triangles; returns points, triangles."""
    pts, index = [], {}
    for i in range(n + 1):
        for j in range(n + 1 - i):
            index[i, j] = len(pts)
            pts.append(x[0] + (x[1] - x[0]) * i / n + (x[2] - x[0]) * j / n)
    tris = []
    for i in range(n):
        for j in range(n - i):
            tris.append([index[i, j], index[i + 1, j], index[i, j + 1]])
            if i + j < n - 1:
                tris.append([index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]])
    return np.array(pts), np.array(tris)


def test_finely_meshed_triangle_stores_the_bar_energy_under_uniform_strain():
    """A tilted flat triangle, 8x8 subdivided, every cell with the tensor of the whole triangle."""
    e1, e2, _e3 = _frame_of([0.3, -0.8, 0.5])
    x2 = np.array([[0.0, 0.0], [0.05, 0.01], [0.012, 0.04]])
    x = np.array([p[0] * e1 + p[1] * e2 for p in x2]) + np.array([0.1, 0.2, 0.3])
    EA = np.array([4700.0, 47.0, 2350.0])
    dirs, wts = bar_triangle_weights(x[None], EA[None])
    pts, tris = _fine_triangle_mesh(x, 8)
    sm = mesh_from_arrays(pts, tris)
    membrane = BarMembrane(dirs, wts, np.zeros(len(tris), dtype=np.int64))
    mat = ShellMaterial(1e9, 0.3, 1e-4)
    rng = np.random.default_rng(2)
    P = np.stack([e1, e2], axis=1)
    for _ in range(2):
        e = rng.normal(size=(2, 2)) * 1e-3
        e = 0.5 * (e + e.T)  # symmetric in-plane gradient: pure membrane
        G = P @ e @ P.T
        energy = strain_energy_of(
            sm,
            mat,
            lambda p, G=G: G @ (p - x[0][:, None]),
            lambda p: np.zeros((3, p.shape[1])),
            membrane=membrane,
        )
        bars = 0.0
        for i in range(3):
            d = x[(i + 1) % 3] - x[i]
            L = np.linalg.norm(d)
            bars += 0.5 * EA[i] / L * (d @ G @ d / L) ** 2
        assert energy == pytest.approx(bars, rel=1e-9)
    # the same strain with the isotropic material instead differs (the option is effective)
    iso = strain_energy_of(
        sm, mat, lambda p: G @ (p - x[0][:, None]), lambda p: np.zeros((3, p.shape[1]))
    )
    assert abs(iso - bars) > 1e-3 * bars


def test_kresling_bar_membrane_tables():
    pytest.importorskip("gmsh")
    from bar_hinge.design import KreslingDesign
    from bar_hinge.kresling import KreslingStiffness, build_assembly
    from meshes.surface import MeshOptions, mesh_modules
    from shell_fe.kresling.sections import bar_triangle_rigidities, kresling_bar_membrane

    d = KreslingDesign.from_mm(8, 30, 30, 0.8)
    k = KreslingStiffness()
    asm = build_assembly(d, [1, 1])
    ea = bar_triangle_rigidities(asm, k)
    st = asm.structure
    # the shares of every bar sum to its rigidity
    key = {(min(a, b), max(a, b)): i for i, (a, b) in enumerate(st.bars.tolist())}
    total = np.zeros(len(st.bars))
    for t, row in zip(asm.triangles, ea, strict=True):
        for i in range(3):
            a, b = int(t[i]), int(t[(i + 1) % 3])
            total[key[min(a, b), max(a, b)]] += row[i]
    assert np.allclose(total, np.where(st.bar_category == 3, k.mountain_bar, k.bar), rtol=1e-12)
    assert set(np.round(ea[asm.triangle_category == 0].ravel() / k.bar, 6)) == {
        0.005,
        round(1 / 3, 6),
        0.5,
    }
    km = mesh_modules(d, [1, 1], MeshOptions(strip_width=3e-3, h=12e-3, min_elements_across=1))
    bm = kresling_bar_membrane(km, k)
    assert np.all(bm.cell_triangle >= 0)
    side = km.facet >= 0
    assert np.array_equal(bm.cell_triangle[side], km.facet[side])
    # every polygon cell lies in the sector (centre, V_k, V_k+1) of its bar triangle
    poly = np.flatnonzero(km.ring >= 0)
    tri = asm.triangles[bm.cell_triangle[poly]]
    assert np.all(asm.triangle_category[bm.cell_triangle[poly]] > 0)
    c = km.points[km.triangles[poly]].mean(axis=1)
    x = st.nodes
    for j in (1, 2):
        other = 3 - j
        edge = x[tri[:, j]] - x[tri[:, 0]]
        to_c = c - x[tri[:, 0]]
        to_o = x[tri[:, other]] - x[tri[:, 0]]
        same = np.einsum("ij,ij->i", np.cross(edge, to_c), np.cross(edge, to_o)) >= -1e-12
        assert same.mean() > 0.97  # cells straddling a spoke go by their centroid
