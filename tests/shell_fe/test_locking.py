"""No membrane locking on thin curved and twisted shells, and no spurious modes.

Converged values are the Richardson limits / finest values of
``benchmarks/bench_shell_thin.py`` (docs/shell_fe.md, "Thin shells").
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401

from shell_fe import ShellMaterial, ShellOptions, mesh_from_arrays
from shell_fe.problem.linear import stiffness_matrix
from shell_fe.verification.linear import (
    cylinder_patch_mesh,
    pinched_hemisphere,
    raasch_hook,
    twisted_beam,
)

#: Converged values of the PSRI element (benchmarks/bench_shell_thin.py): hemisphere R/t = 250
#: Richardson limit of n = 32, 64, 128; R/t = 1000 the exact-membrane Richardson limit (PSRI
#: n = 128: 0.092136); the twisted beam the finest PSRI mesh (16 x 96).  The exact-membrane
#: element tends to the same values (0.09366, 0.09206 at n = 128).
HEMISPHERE_250 = 0.09373
HEMISPHERE_1000 = 0.09213
TWISTED_THIN_IN_PLANE = 5.249e-3
TWISTED_THIN_OUT_OF_PLANE = 1.2929e-3


def _eigenvalues(sm, mat, options):
    A, _ = stiffness_matrix(sm, mat, options)
    n = A.getSize()[0]
    ai, aj, av = A.getValuesCSR()
    K = np.zeros((n, n))
    for i in range(n):
        K[i, aj[ai[i] : ai[i + 1]]] = av[ai[i] : ai[i + 1]]
    A.destroy()
    assert np.allclose(K, K.T, atol=1e-12 * abs(K).max())
    return np.linalg.eigvalsh(K)


def _curved_patch():
    """A free 3 x 3 cylindrical patch (R = 1, 60 deg, 18 triangles)."""
    return cylinder_patch_mesh(1.0, 0.9, math.radians(60.0), 3, 3)


def _folded_flap_mesh():
    """A curved strip of 2 x 3 quads with two kinked flaps (one on an interior edge, which
    is then shared by three triangles)."""
    th = np.linspace(0.0, math.radians(50.0), 4)
    xs = np.linspace(0.0, 0.6, 3)
    pts = [(x, math.sin(t), math.cos(t)) for x in xs for t in th]
    idx = np.arange(len(pts)).reshape(3, 4)
    tris = []
    for i in range(2):
        for j in range(3):
            a, b, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            tris += [(a, b, c), (a, c, d)]
    p, q = idx[1, 1], idx[1, 2]
    mid = 0.5 * (np.array(pts[p]) + np.array(pts[q]))
    pts.append(tuple(mid + np.array([0.0, -0.3, 0.5])))
    tris.append((p, q, len(pts) - 1))
    pts.append(tuple(np.array(pts[idx[0, 0]]) + np.array([0.3, 0.0, 0.4])))
    tris.append((idx[0, 0], idx[1, 0], len(pts) - 1))
    return mesh_from_arrays(np.array(pts), np.array(tris))


@pytest.mark.parametrize("integration", ["psri", "full"])
@pytest.mark.parametrize("mesh", ["cylinder", "folded"])
def test_free_patch_has_exactly_six_zero_energy_modes(integration, mesh):
    sm = _curved_patch() if mesh == "cylinder" else _folded_flap_mesh()
    ev = _eigenvalues(
        sm, ShellMaterial(1.0, 0.3, 0.01), ShellOptions(membrane_integration=integration)
    )
    scale = ev.max()
    assert abs(ev[:6]).max() < 1e-11 * scale  # the six rigid-body modes
    assert ev[6] > 1e-8 * scale  # then a clear gap (>= 3 decades)


def test_one_point_membrane_alone_has_spurious_modes():
    """The exact part of PSRI is needed: with alpha -> 0 zero-energy modes appear."""
    sm = _curved_patch()
    ev = _eigenvalues(sm, ShellMaterial(1.0, 0.3, 0.01), ShellOptions(psri_factor=1e-14))
    scale = ev.max()
    assert np.sum(ev < 1e-11 * scale) > 6


@pytest.mark.parametrize(
    ("thickness", "converged"), [(0.04, HEMISPHERE_250), (0.01, HEMISPHERE_1000)]
)
def test_pinched_hemisphere_coarse_meshes_within_bounds(thickness, converged):
    """R/t = 250 and 1000: within 2 % at 8 x 8 and 1 % at 16 x 16 (before: 0.37 / 0.04)."""
    r8, r16 = (pinched_hemisphere(n, thickness) for n in (8, 16))
    assert abs(r8.value / converged - 1) < 0.02
    assert abs(r16.value / converged - 1) < 0.01
    # the published 0.094 is for R/t = 250; the thin variant tends to the inextensional 0.0921
    assert abs(r16.value / r16.reference - 1) < 0.025


def test_pinched_hemisphere_old_element_locks():
    """The exactly integrated membrane (membrane_integration="full") locks: 0.37 on 8 x 8."""
    r = pinched_hemisphere(8, options=ShellOptions(membrane_integration="full"))
    assert r.value / HEMISPHERE_250 < 0.5


@pytest.mark.parametrize(
    ("load", "converged"),
    [("in_plane", TWISTED_THIN_IN_PLANE), ("out_of_plane", TWISTED_THIN_OUT_OF_PLANE)],
)
def test_thin_twisted_beam_coarse_meshes(load, converged):
    """t / width = 0.003: MacNeal's 2 x 12 mesh within 2 %, 4 x 24 within 1 %."""
    r2, r4 = (twisted_beam(n, 0.0032, load) for n in (2, 4))
    assert abs(r2.value / converged - 1) < 0.02
    assert abs(r4.value / converged - 1) < 0.01
    assert abs(r4.value / r4.reference - 1) < 0.01  # Belytschko et al.


def test_thick_twisted_beam_and_raasch_hook():
    """MacNeal-Harder 5.424e-3 / 1.754e-3 and Knight's 5.027 (coarsest meshes overshoot:
    docs)."""
    tb = twisted_beam(2, 0.32, "in_plane")
    assert tb.rel_error < 0.015  # 1.0112
    tb = twisted_beam(4, 0.32, "out_of_plane")
    assert tb.rel_error < 0.015  # 1.0099
    hooks = [raasch_hook(n) for n in (4, 8)]
    assert abs(hooks[0].value / hooks[0].reference - 1) < 0.03
    assert abs(hooks[1].value / hooks[1].reference - 1) < 0.01
