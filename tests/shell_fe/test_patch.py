"""Patch tests of the linear shell: frames, rigid-body motion, membrane and bending."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401

from shell_fe import (
    Fix,
    LineLoad,
    ShellMaterial,
    SolverError,
    SurfaceLoad,
    at_point,
    mesh_from_arrays,
    on_marker,
    solve_shell,
    strain_energy_of,
)
from shell_fe.verification.linear import rectangle_mesh


def folded_mesh():
    """Triangles of every orientation, a fold and an edge shared by three triangles."""
    pts = np.array(
        [
            [0, 0, 0],
            [1, 0, 0],  # shared edge 0-1 (three triangles)
            [0.5, 0, 1.0],  # xz-plane triangle: normal along y (fallback axis)
            [0.5, 1.0, 0],  # xy-plane triangle
            [0.4, -0.7, -0.6],  # tilted
            [1.3, 0.8, 0.9],
            [0.2, 1.4, 1.1],
            [-0.5, -0.3, 1.7],
        ],
        dtype=float,
    )
    tris = np.array([[0, 1, 2], [0, 1, 3], [1, 0, 4], [1, 3, 5], [3, 2, 6], [2, 0, 7], [6, 5, 3]])
    return mesh_from_arrays(pts, tris, cell_tags=np.array([1, 1, 2, 2, 3, 3, 1]))


def test_local_frames_are_orthonormal_for_every_orientation():
    from shell_fe.element.frames import local_frame

    rng = np.random.default_rng(3)
    normals = np.vstack(
        [
            np.eye(3),
            -np.eye(3),
            rng.normal(size=(40, 3)),
            [[1e-9, 1.0, 0.0], [0.0, 1.0, 1e-9], [0.5, 0.5 * 3**0.5, 0.0]],
        ]
    )
    pts, tris = [], []
    for k, n in enumerate(normals):
        n = n / np.linalg.norm(n)
        a = np.cross(n, [0.3, 0.5, 0.7])
        a /= np.linalg.norm(a)
        b = np.cross(n, a)
        c = 3.0 * k * np.array([1.0, 0, 0])
        pts += [c, c + a, c + b]
        tris.append([3 * k, 3 * k + 1, 3 * k + 2])
    sm = mesh_from_arrays(np.array(pts), np.array(tris))
    e1, e2, e3 = (f.x.array.reshape(-1, 3) for f in local_frame(sm.mesh))
    Q = np.stack([e1, e2, e3], axis=1)
    err = np.abs(np.einsum("kij,klj->kil", Q, Q) - np.eye(3)).max()
    assert err < 1e-12
    assert np.allclose(np.linalg.det(Q), 1.0)


@pytest.mark.parametrize("seed", [0, 1])
def test_rigid_body_motion_has_zero_strain_energy(seed):
    sm = folded_mesh()
    rng = np.random.default_rng(seed)
    c, omega = rng.normal(size=3), 1e-2 * rng.normal(size=3)
    mats = {
        1: ShellMaterial(2e9, 0.3, 1e-3),
        2: ShellMaterial(5e8, 0.2, 3e-3),
        3: ShellMaterial(1e9, 0.0, 5e-4),
    }

    def u(x):
        return c[:, None] + np.cross(omega, x.T).T

    def theta(x):
        return np.repeat(omega[:, None], x.shape[1], axis=1)

    energy = strain_energy_of(sm, mats, u, theta)
    # scale: energy of a unit strain state of the same magnitude
    ref = strain_energy_of(sm, mats, lambda x: np.linalg.norm(omega) * x, theta)
    assert ref > 0
    assert abs(energy) < 1e-12 * ref


def test_membrane_tension_patch():
    a, b, t, E, nu, sigma = 2.0, 1.0, 1e-3, 2e9, 0.3, 1e6
    sm = rectangle_mesh(a, b, 4, 3)
    every = on_marker(lambda x: np.ones(x.shape[1], bool), dim=2)
    fixes = [
        Fix(on_marker(lambda x: np.isclose(x[0], 0.0)), "u", (0,)),
        Fix(at_point((0, 0, 0)), "u", (1,)),
        Fix(every, "u", (2,)),
        Fix(every, "theta"),
    ]
    loads = [LineLoad(on_marker(lambda x: np.isclose(x[0], a)), (sigma * t, 0, 0))]
    sol = solve_shell(sm, ShellMaterial(E, nu, t), fixes, loads)
    u = sol.displacement_at((a, b, 0))
    assert u[0] == pytest.approx(sigma * a / E, rel=1e-9)
    assert u[1] == pytest.approx(-nu * sigma * b / E, rel=1e-9)
    assert sol.strain_energy == pytest.approx(0.5 * sigma**2 / E * a * b * t, rel=1e-9)


def test_pure_bending_patch():
    """Edge rotations +-theta0 give uniform curvature 2 theta0 / a with free anticlastic bending."""
    a, b, t, E, nu, theta0 = 1.0, 0.6, 1e-2, 1e9, 0.3, 1e-3
    sm = rectangle_mesh(a, b, 4, 3)
    fixes = [
        Fix(at_point((0, 0, 0))),
        Fix(at_point((a, 0, 0)), "u", (1, 2)),
        Fix(at_point((0, b, 0)), "u", (2,)),
        Fix(on_marker(lambda x: np.isclose(x[0], 0.0)), "theta", (1,), theta0),
        Fix(on_marker(lambda x: np.isclose(x[0], a)), "theta", (1,), -theta0),
    ]
    mat = ShellMaterial(E, nu, t)
    sol = solve_shell(sm, mat, fixes)
    kappa = 2 * theta0 / a
    D = mat.bending_rigidity
    assert sol.strain_energy == pytest.approx(0.5 * D * (1 - nu**2) * kappa**2 * a * b, rel=1e-8)
    w_centre = sol.displacement_at((a / 2, b / 2, 0))[2]
    assert w_centre == pytest.approx(-kappa * a**2 / 8 + nu * kappa * b**2 / 8, rel=1e-8)


def _ss_plate_ratio(slenderness: float, n: int) -> float:
    """Hard simply supported square plate, uniform load: w / (Kirchhoff 0.00406235 q a^4/D)."""
    a, nu, q = 1.0, 0.3, 1.0
    mat = ShellMaterial(1e9, nu, a / slenderness)
    sm = rectangle_mesh(a, a, n, n)
    x_edges = on_marker(lambda x: np.isclose(x[0], 0.0) | np.isclose(x[0], a))
    y_edges = on_marker(lambda x: np.isclose(x[1], 0.0) | np.isclose(x[1], a))
    fixes = [
        Fix(x_edges, "u"),
        Fix(y_edges, "u"),
        Fix(x_edges, "theta", (0,)),
        Fix(y_edges, "theta", (1,)),
    ]
    sol = solve_shell(sm, mat, fixes, [SurfaceLoad((0, 0, -q))])
    w = -sol.displacement_at((a / 2, a / 2, 0))[2]
    return w * mat.bending_rigidity / (q * a**4) / 0.00406235


def test_thin_plate_does_not_lock():
    """Same answer from a / t = 1e3 to 1e5 (no shear locking), O(h^2) convergence."""
    r8 = [_ss_plate_ratio(s, 8) for s in (1e3, 1e4, 1e5)]
    assert max(r8) - min(r8) < 1e-3
    r16 = _ss_plate_ratio(1e5, 16)
    assert abs(1 - r16) < 0.015
    assert abs(1 - r16) < 0.3 * abs(1 - r8[-1])  # rate >= 1.7


def test_free_structure_raises_solver_error():
    sm = rectangle_mesh(1.0, 1.0, 2, 2)
    with pytest.raises(SolverError, match="rigid-body"):
        solve_shell(
            sm,
            ShellMaterial(1e9, 0.3, 1e-3),
            [Fix(at_point((0, 0, 0)))],
            [SurfaceLoad((0, 0, -1.0))],
        )


def test_bad_input_messages():
    with pytest.raises(ValueError, match="nu"):
        ShellMaterial(1e9, 0.5, 1e-3)
    with pytest.raises(ValueError, match="field"):
        Fix(at_point((0, 0, 0)), "w")
    sm = rectangle_mesh(1.0, 1.0, 2, 2)
    with pytest.raises(ValueError, match="no degree of freedom"):
        solve_shell(sm, ShellMaterial(1e9, 0.3, 1e-3), [Fix(at_point((5, 5, 5)))])
    with pytest.raises(ValueError, match="region"):
        solve_shell(sm, {7: ShellMaterial(1e9, 0.3, 1e-3)}, [])
    assert math.isfinite(ShellMaterial.from_rigidities(1e5, 1e-4, 0.3).thickness)
