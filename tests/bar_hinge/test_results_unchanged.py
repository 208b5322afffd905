"""The bar-hinge results do not change with the speed work (docs/performance.md): regression values.

The values were computed with the code before the speed-up (the engine of main at e97b994: sparse
assembly scattered densely, scipy LAPACK ``potrf``/``potrs``/``getrf``), four designs of the
paper's Table, default steps.  The faster engine must reproduce them to ``REL`` = 1e-9 relative.

Why 1e-9 holds and what it means: the Newton sequence (predictor, corrections, acceptance test)
is the same as before; only the order of floating-point operations changed (element kernels,
assembly, LAPACK routine), so the converged states differ at round-off times the condition of the
tangent, far below the acceptance tolerance ``|r| <= 1e-9 |f| + 1e-12 max(EA)`` (the accepted
residuals are 1e-11 .. 9e-9 of ``|f|`` on these designs).  A change of the iteration path (another
predictor, an iteration more or less) would move the states by up to that tolerance, and the
values here by up to about 1e-8: the test would catch it.  Both dense LAPACKs
(:func:`bar_hinge.solvers.dense_lapack`) and both element kernels
(:func:`bar_hinge.structure.element_kernel`: numpy's and the compiled one) are checked.
"""

from __future__ import annotations

import pytest

from bar_hinge.bend import three_point_bend
from bar_hinge.design import KreslingDesign
from bar_hinge.snap import axial_snap_through
from bar_hinge.solvers import dense_lapack
from bar_hinge.structure import element_kernel

REL = 1e-9

#: (N, lam, L0_mm, state): (K_B_fit, K_B_tangent, K_B_secant) [N m/rad], n_steps = 4
BEND = {
    (8, 0.8, 30.0, 1): (2.7235360691342905, 2.7349926128059554, 2.7168747668623325),  # 12 its
    (8, 0.8, 30.0, 0): (0.4427077306268023, 0.439763329685991, 0.4452328917232293),  # 14 its
    (8, 0.8, 15.0, 1): (2.9967529434462303, 3.016207041281734, 2.98666010940949),  # 13 its
    (8, 0.8, 15.0, 0): (0.21608253645495767, 0.19374486180029207, 0.22711619317426027),  # 16 its
    (4, 0.7, 30.0, 1): (3.4934493799481046, 3.5334274299734547, 3.4688156860849344),  # 16 its
    (4, 0.7, 30.0, 0): (1.5469780139424447, 1.5445527494845908, 1.549890368530886),  # 12 its
    (10, 0.9, 15.0, 1): (3.2489492359096905, 3.2595476627455393, 3.2429881599413863),  # 12 its
    (10, 0.9, 15.0, 0): (0.15661145872423188, 0.1369927093834207, 0.16560702993257964),  # 18 its
}

#: (N, lam, L0_mm): (F_snap [N], u_snap [m], F_min [N]), n_target_steps = 40
SNAP = {
    (8, 0.8, 30.0): (
        4.342291762724172,
        0.011948078764719008,
        -0.10624189409677025,
    ),  # 40 steps 168 its
    (8, 0.8, 15.0): (
        4.988948745292397,
        0.012912095332967279,
        -0.4245805569553248,
    ),  # 38 steps 157 its
    (4, 0.7, 30.0): (
        1.5392307997364947,
        0.0066208368910986885,
        0.1897121971917737,
    ),  # 43 steps 139 its
    (10, 0.9, 15.0): (
        8.98010271529214,
        0.013514425151436759,
        -2.0168037286552982,
    ),  # 35 steps 156 its
}


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
@pytest.mark.parametrize("backend", ["scipy", "numpy"])
@pytest.mark.parametrize("key", sorted(BEND))
def test_bend_values_unchanged(key, backend, kernel):
    N, lam, L0, state = key
    with dense_lapack(backend), element_kernel(kernel):
        result = three_point_bend(KreslingDesign.from_mm(N, 30.0, L0, lam), state)
    got = (result.K_B_fit, result.K_B_tangent, result.K_B_secant)
    assert got == pytest.approx(BEND[key], rel=REL, abs=0.0)


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
@pytest.mark.parametrize("backend", ["scipy", "numpy"])
@pytest.mark.parametrize("key", sorted(SNAP))
def test_snap_values_unchanged(key, backend, kernel):
    N, lam, L0 = key
    with dense_lapack(backend), element_kernel(kernel):
        result = axial_snap_through(KreslingDesign.from_mm(N, 30.0, L0, lam))
    got = (result.F_snap, result.u_snap, result.F_min)
    assert got == pytest.approx(SNAP[key], rel=REL, abs=0.0)
