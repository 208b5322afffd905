"""The drilling penalty's length ``h_d`` (``ShellOptions.drilling_length``).

The penalty is ``alpha_d E t^3 / h_d^2``; on a long, narrow triangle the cell diameter
(the default) makes it ``(diameter / height)^2`` times weaker than the smallest height.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401

from shell_fe import ShellMaterial, ShellOptions, mesh_from_arrays, strain_energy_of

E, NU, T = 2.0e9, 0.3, 1.0e-3
ALPHA_D = 7.0


def _triangles():
    """Three tilted triangles in 3D: a sliver 16 mm x 0.25 mm, half a square, equilateral."""
    rng = np.random.default_rng(5)
    flat = [
        [[0, 0], [16e-3, 0], [5e-3, 0.25e-3]],
        [[0, 0], [4e-3, 0], [0, 4e-3]],
        [[0, 0], [3e-3, 0], [1.5e-3, 1.5e-3 * math.sqrt(3)]],
    ]
    pts = []
    for k, tri in enumerate(flat):
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        for p in tri:
            pts.append(q @ np.array([p[0], p[1], 0.0]) + [0.05 * k, 0, 0])
    return np.array(pts), np.arange(9).reshape(3, 3)


def _diameter_height_area(pts, tris):
    x = pts[tris]
    edges = np.linalg.norm(x[:, [1, 2, 0]] - x, axis=2)
    area = 0.5 * np.linalg.norm(np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]), axis=1)
    diameter = edges.max(axis=1)
    return diameter, 2 * area / diameter, area


@pytest.mark.parametrize("kind", ["diameter", "height"])
def test_drilling_length_integrates_to_the_triangles_diameter_or_height(kind):
    import ufl
    from dolfinx import fem

    from shell_fe.element.forms import drilling_length

    pts, tris = _triangles()
    msh = mesh_from_arrays(pts, tris).mesh
    integral = fem.assemble_scalar(fem.form(drilling_length(msh, kind) * ufl.dx(domain=msh)))
    diameter, height, area = _diameter_height_area(pts, tris)
    expected = float(np.sum((diameter if kind == "diameter" else height) * area))
    assert integral == pytest.approx(expected, rel=1e-12)


def test_drilling_length_rejects_unknown_kinds():
    with pytest.raises(ValueError, match="drilling_length must be"):
        ShellOptions(drilling_length="area")
    with pytest.raises(ValueError, match="drilling_factor must be > 0"):
        ShellOptions(drilling_factor=0.0)


@pytest.mark.parametrize("kind", ["diameter", "height"])
def test_a_pure_drilling_rotation_has_the_penalty_energy_of_each_length(kind):
    """``u = 0``, ``theta = c n`` on one flat triangle: only the drilling strain ``-c``
    is nonzero, so ``U = alpha_d E t^3 / h_d^2 c^2 A / 2`` exactly."""
    pts, tris = _triangles()
    pts, tris = pts[:3], tris[:1]  # the sliver
    normal = np.cross(pts[1] - pts[0], pts[2] - pts[0])
    normal /= np.linalg.norm(normal)
    c = 0.02
    sm = mesh_from_arrays(pts, tris)
    energy = strain_energy_of(
        sm,
        ShellMaterial(E, NU, T),
        lambda x: np.zeros((3, x.shape[1])),
        lambda x: np.outer(c * normal, np.ones(x.shape[1])),
        ShellOptions(drilling_factor=ALPHA_D, drilling_length=kind),
    )
    diameter, height, area = _diameter_height_area(pts, tris)
    h_d = (diameter if kind == "diameter" else height)[0]
    assert energy == pytest.approx(0.5 * ALPHA_D * E * T**3 / h_d**2 * c**2 * area[0], rel=1e-10)


def test_the_nonlinear_drilling_energy_uses_the_same_length():
    """The nonlinear drilling strain of ``theta = c n`` (``u = 0``) is ``-sin c``."""
    from dolfinx import fem

    from shell_fe.element.kinematics import nonlinear_energy
    from shell_fe.problem.linear import function_space, shell_fields

    pts, tris = _triangles()
    pts, tris = pts[:3], tris[:1]
    normal = np.cross(pts[1] - pts[0], pts[2] - pts[0])
    normal /= np.linalg.norm(normal)
    c = 0.3
    sm = mesh_from_arrays(pts, tris)
    diameter, height, area = _diameter_height_area(pts, tris)
    for kind, h_d in (("diameter", diameter[0]), ("height", height[0])):
        options = ShellOptions(drilling_factor=ALPHA_D, drilling_length=kind)
        w = fem.Function(function_space(sm.mesh, options))
        w.sub(1).interpolate(lambda x: np.outer(c * normal, np.ones(x.shape[1])))
        fields = shell_fields(sm, ShellMaterial(E, NU, T))
        terms = nonlinear_energy(w, sm.mesh, fields, options)
        drilling = fem.assemble_scalar(fem.form(terms["drilling"]))
        others = fem.assemble_scalar(fem.form(sum(v for k, v in terms.items() if k != "drilling")))
        expected = 0.5 * ALPHA_D * E * T**3 / h_d**2 * math.sin(c) ** 2 * area[0]
        assert drilling == pytest.approx(expected, rel=1e-10)
        assert abs(others) < 1e-12 * expected
