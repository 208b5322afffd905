"""The compiled element kernel (numba, ``bar_hinge._compiled``) against the numpy kernels.

* the internal force and the tangent (dense, free blocks, CSR) at deformed states: to 1e-12
  of the largest entry;
* K_B (fit, tangent, secant) of both states and the snap-through values of two designs: to
  ``RESULT_TOL`` = 1e-11 relative, with the same iteration counts (the regression values of
  both kernels are in test_results_unchanged.py).  Measured on five designs (the Table's and
  (6, 0.8, 25)): K_B within 3.6e-12, the snap values within 6e-14; the converged states carry
  the round-off of the kernels times the condition of the tangent (the two dense LAPACKs
  differ by as much, up to 3.4e-12), so 1e-12 cannot be promised for the condensed tangent
  K_B_tangent;
* the kernel switch: names, ``auto``, the default restored after the block, a clear error for
  an unknown name or a missing numba, the process default from ``KRESLING_KERNEL`` (fresh
  processes), and the sweep's choice.
"""

from __future__ import annotations

import numpy as np
import pytest

from bar_hinge import structure as structure_module
from bar_hinge.bend import bend_boundary_conditions, three_point_bend
from bar_hinge.design import KreslingDesign
from bar_hinge.kresling import build_assembly
from bar_hinge.snap import axial_snap_through
from bar_hinge.structure import element_kernel, kernel_in_use

DESIGNS = [KreslingDesign.from_mm(6, 30.0, 25.0, 0.8), KreslingDesign.from_mm(10, 30.0, 15.0, 0.9)]
TOL = 1e-12  # forces and tangents, of the largest entry
RESULT_TOL = 1e-11  # K_B and the snap values, relative (see the module docstring)


def _deformed(structure, scale, seed):
    return scale * np.random.default_rng(seed).normal(size=structure.n_dofs)


@pytest.mark.parametrize("scale", [0.0, 1e-3, 5e-3])
@pytest.mark.parametrize("design", DESIGNS, ids=["6-0.8-25", "10-0.9-15"])
def test_force_and_stiffness_equal_the_numpy_kernel(design, scale):
    a = build_assembly(design, [1, 0])
    s = a.structure
    u = _deformed(s, scale, 3)
    bc, _ = bend_boundary_conditions(a, 5e-3)
    blocks = s._blocks(bc.free(s.n_dofs), bc.prescribed)
    with element_kernel("numpy"):
        f0, K0 = s.force_and_stiffness(u, dense=True)
        _, S0 = s.force_and_stiffness(u)
        b0 = s._force_and_blocks(u, blocks)
    with element_kernel("numba"):
        f1, K1 = s.force_and_stiffness(u, dense=True)
        _, S1 = s.force_and_stiffness(u)
        b1 = s._force_and_blocks(u, blocks)
    Kscale = np.abs(K0).max()
    # at u = 0 the force is round-off: compare it on the scale of a 1 mm displacement
    fscale = max(np.abs(f0).max(), 1e-3 * Kscale)
    np.testing.assert_allclose(f1, f0, rtol=0, atol=TOL * fscale)
    np.testing.assert_allclose(K1, K0, rtol=0, atol=TOL * Kscale)
    np.testing.assert_allclose(S1.toarray(), S0.toarray(), rtol=0, atol=TOL * Kscale)
    for x1, x0 in zip(b1, b0, strict=True):
        np.testing.assert_allclose(x1, x0, rtol=0, atol=TOL * max(fscale, Kscale))
    # the compiled tangent is the derivative of its own force (central differences)
    h = 1e-7
    du = _deformed(s, 1.0, 4)
    with element_kernel("numba"):
        fp, _ = s.force_and_stiffness(u + h * du, dense=True)
        fm, _ = s.force_and_stiffness(u - h * du, dense=True)
    np.testing.assert_allclose((fp - fm) / (2 * h), K1 @ du, rtol=0, atol=1e-6 * Kscale)


@pytest.mark.parametrize("design", DESIGNS, ids=["6-0.8-25", "10-0.9-15"])
def test_results_equal_the_numpy_kernel(design):
    out = {}
    for kernel in ("numpy", "numba"):
        with element_kernel(kernel):
            bends = [three_point_bend(design, state) for state in (0, 1)]
            snap = axial_snap_through(design, n_target_steps=15)
        out[kernel] = (
            [(b.K_B_fit, b.K_B_tangent, b.K_B_secant) for b in bends],
            (snap.F_snap, snap.u_snap, snap.F_min),
            [b.iterations for b in bends] + [snap.iterations],
        )
    for got, want in zip(out["numba"][0], out["numpy"][0], strict=True):
        assert got == pytest.approx(want, rel=RESULT_TOL, abs=0.0)
    assert out["numba"][1] == pytest.approx(out["numpy"][1], rel=RESULT_TOL, abs=0.0)
    assert out["numba"][2] == out["numpy"][2]


def test_the_kernel_switch():
    default = kernel_in_use()
    assert default == "numpy"  # the tests run without KRESLING_KERNEL
    with element_kernel("auto") as chosen:
        assert chosen == "numba"  # numba is in the dev extra
        assert kernel_in_use() == "numba"
        with element_kernel("numpy"):
            assert kernel_in_use() == "numpy"
        assert kernel_in_use() == "numba"
    assert kernel_in_use() == default
    with (
        pytest.raises(ValueError, match="kernel must be 'numpy', 'numba' or 'auto'"),
        element_kernel("fortran"),
    ):
        pass
    assert kernel_in_use() == default


def test_a_missing_numba_is_a_clear_error_and_auto_falls_back(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "numba" else real(name, *a)
    )
    with pytest.raises(ValueError, match=r"KRESLING_KERNEL = 'numba' needs numba"):
        structure_module._resolve_kernel("numba", "KRESLING_KERNEL")
    with element_kernel("auto") as chosen:
        assert chosen == "numpy"


def test_the_sweep_evaluates_with_the_compiled_kernel():
    from comparison.studies.sweep import SweepConfig
    from comparison.studies.sweep.evaluate import evaluate_chunk
    from comparison.studies.sweep.grid import DesignPoint

    seen = []

    def probe(point, config):
        seen.append(kernel_in_use())
        raise RuntimeError("probe")

    rows = evaluate_chunk([DesignPoint(6, 0.8, 30.0)], SweepConfig(), probe)
    assert seen == ["numba"]
    assert rows[0]["status"] == "error"
    assert kernel_in_use() == "numpy"


@pytest.mark.parametrize(
    ("value", "expected"),
    [("numba", "numba"), ("auto", "numba"), ("numpy", "numpy"), ("fortran", "ValueError")],
)
def test_the_process_default_from_the_environment(value, expected):
    import os
    import subprocess
    import sys

    code = "from bar_hinge.structure import kernel_in_use; print(kernel_in_use())"
    env = dict(os.environ, KRESLING_KERNEL=value)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    if expected == "ValueError":
        assert proc.returncode != 0
        assert "ValueError" in proc.stderr
        assert "KRESLING_KERNEL must be 'numpy', 'numba' or 'auto', got 'fortran'" in proc.stderr
    else:
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.strip() == expected
