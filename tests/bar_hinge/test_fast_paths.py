"""The fast paths of the engine (docs/performance.md) against the reference paths they replace.

* the 3 x 3-block element kernels against the public element functions (to round-off);
* the assembly straight into the free blocks against slices of the dense matrix (exactly);
* the assembly pattern shared by structures of one topology;
* numpy's LAPACK (``dense_lapack("numpy")``) against scipy's (results to 1e-10 relative,
  the same stability records, the same errors).
"""

from __future__ import annotations

import numpy as np
import pytest

from bar_hinge.bend import bend_boundary_conditions, three_point_bend
from bar_hinge.design import KreslingDesign
from bar_hinge.elements import (
    _bar_force_stiffness,
    _hinge_force_stiffness,
    bar_energy_force_stiffness,
    hinge_energy_force_stiffness,
)
from bar_hinge.kresling import build_assembly
from bar_hinge.snap import axial_snap_through
from bar_hinge.solvers import (
    BoundaryConditions,
    ConvergenceError,
    dense_lapack,
    solve_displacement_control,
)
from bar_hinge.structure import BarHingeStructure

DESIGN = KreslingDesign.from_mm(6, 30.0, 25.0, 0.8)


def _deformed(structure, scale, seed):
    return scale * np.random.default_rng(seed).normal(size=structure.n_dofs)


@pytest.mark.parametrize("scale", [0.0, 1e-3, 5e-3])
def test_fast_element_kernels_equal_the_public_ones(scale):
    s = build_assembly(DESIGN, [1, 0]).structure
    x = s.positions(_deformed(s, scale, 1))
    _, fb, Kb = bar_energy_force_stiffness(x, s.bars, s.rest_length, s.axial_rigidity)
    fb2, Kb2 = _bar_force_stiffness(x, s.bars, s.rest_length, s.axial_rigidity)
    np.testing.assert_array_equal(fb2, fb)
    np.testing.assert_allclose(Kb2, Kb, rtol=0, atol=1e-14 * np.abs(Kb).max())
    kl = s.hinge_stiffness * s.hinge_length
    _, fh, Kh, _ = hinge_energy_force_stiffness(x, s.hinges, s.rest_angle, kl)
    fh2, Kh2 = _hinge_force_stiffness(x, s.hinges, s.rest_angle, kl)
    np.testing.assert_array_equal(fh2, fh)
    np.testing.assert_allclose(Kh2, Kh, rtol=0, atol=1e-13 * np.abs(Kh).max())


def test_block_assembly_equals_the_dense_matrix():
    a = build_assembly(DESIGN, [1, 1])
    s = a.structure
    bc, pushed = bend_boundary_conditions(a, 5e-3)
    free = bc.free(s.n_dofs)
    u = _deformed(s, 1e-3, 2)
    f, Kd = s.force_and_stiffness(u, dense=True)
    f2, Kff, Kfp = s._force_and_blocks(u, s._blocks(free, bc.prescribed))
    np.testing.assert_array_equal(f2, f)
    np.testing.assert_array_equal(Kff, Kd[np.ix_(free, free)])
    np.testing.assert_array_equal(Kfp, Kd[np.ix_(free, pushed)])


def test_structures_of_one_topology_share_their_assembly_pattern():
    a = build_assembly(DESIGN, [1, 1]).structure
    b = build_assembly(KreslingDesign.from_mm(6, 40.0, 30.0, 0.75), [1, 1]).structure
    c = build_assembly(KreslingDesign.from_mm(8, 30.0, 25.0, 0.8), [1, 1]).structure
    assert a._assembly is b._assembly
    assert a._assembly is not c._assembly
    # the sparse pattern, built on demand, agrees with the dense matrix
    u = _deformed(a, 1e-3, 3)
    np.testing.assert_array_equal(
        a.force_and_stiffness(u)[1].toarray(), a.force_and_stiffness(u, dense=True)[1]
    )


@pytest.mark.parametrize("state", [0, 1])
def test_numpy_and_scipy_lapack_agree_on_the_bend(state):
    with dense_lapack("scipy"):
        ref = three_point_bend(DESIGN, state)
    with dense_lapack("numpy"):
        got = three_point_bend(DESIGN, state)
    for name in ("K_B_fit", "K_B_tangent", "K_B_secant"):
        assert getattr(got, name) == pytest.approx(getattr(ref, name), rel=1e-10)
    assert got.iterations == ref.iterations
    assert list(got.path.positive_definite) == list(ref.path.positive_definite)


def test_numpy_and_scipy_lapack_agree_on_the_snap_through():
    with dense_lapack("scipy"):
        ref = axial_snap_through(DESIGN, n_target_steps=15)
    with dense_lapack("numpy"):
        got = axial_snap_through(DESIGN, n_target_steps=15)
    assert got.F_snap == pytest.approx(ref.F_snap, rel=1e-10)
    assert got.F_min == pytest.approx(ref.F_min, rel=1e-10, abs=1e-12)
    assert (got.steps, got.iterations) == (ref.steps, ref.iterations)


def test_numpy_lapack_reports_a_singular_structure_and_restores():
    s = BarHingeStructure(np.array([[0.0, 0, 0], [1, 0, 0]]), [[0, 1]], 1.0, [], [])
    bc = BoundaryConditions(fixed=[0, 1, 2], prescribed=[3], prescribed_values=[0.01])
    for backend in ("numpy", "scipy"):
        with dense_lapack(backend), pytest.raises(ConvergenceError, match="singular"):
            solve_displacement_control(s, bc, n_steps=2)
    from bar_hinge import solvers

    assert len(solvers._BACKEND) == 1
    with pytest.raises(ValueError, match="backend"), dense_lapack("lapack"):
        pass


def test_the_topology_cache_hands_out_copies():
    from bar_hinge.kresling import KreslingStiffness

    first = build_assembly(DESIGN, [1, 0])
    reference = {
        name: getattr(first.structure, name).copy()
        for name in ("bars", "hinges", "bar_category", "hinge_category")
    }
    triangles = first.triangles.copy()
    for name in reference:
        getattr(first.structure, name)[:] = -7  # a user editing the arrays of one build
    first.triangles[:] = -7
    second = build_assembly(DESIGN, [1, 0])
    for name, value in reference.items():
        np.testing.assert_array_equal(getattr(second.structure, name), value)
    np.testing.assert_array_equal(second.triangles, triangles)
    # another stiffness with the same hinge kinds shares the topology, not the values
    soft = build_assembly(DESIGN, [1, 0], KreslingStiffness(crease=0.01))
    np.testing.assert_array_equal(soft.structure.hinges, second.structure.hinges)
    ratio = soft.structure.hinge_stiffness / second.structure.hinge_stiffness
    np.testing.assert_allclose(ratio, 0.01 / 0.047, rtol=1e-15)
