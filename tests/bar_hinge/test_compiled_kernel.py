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
* the compiled Cholesky factorization within the envelope of ``K_ff`` and its substitution
  (``envelope_cholesky``, ``envelope_solve``) against numpy's to 1e-12, its status for a
  matrix that is not positive definite or not finite, the envelope of the block pattern;
* the compiled Newton corrector on a path through unstable states (where it hands the
  iterations with a tangent that is not positive definite back to numpy's or scipy's LU):
  the same stability record, iterations and K_B as the numpy kernel; a NaN state refused;
* the numba cache of every compiled kernel tied to the sources of the whole package;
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


def _kff(design, scale=None):
    """``K_ff`` and its envelope at a converged state of the bend at state (1) (positive
    definite), or at a random deformation of that size [m]."""
    bend = three_point_bend(design, 1)
    s = bend.assembly.structure
    bc, _ = bend_boundary_conditions(bend.assembly, 5e-3)
    blocks = s._blocks(bc.free(s.n_dofs), bc.prescribed)
    u = bend.path.displacements[2] if scale is None else _deformed(s, scale, 3)
    with element_kernel("numba"):
        _, Kff, _ = s._force_and_blocks(u, blocks)
    return Kff, blocks.first


def _spd(n, seed):
    m = np.random.default_rng(seed).normal(size=(n, n))
    return m @ m.T + n * np.eye(n)


@pytest.mark.parametrize("design", DESIGNS, ids=["6-0.8-25", "10-0.9-15"])
def test_the_envelope_covers_the_tangent(design):
    """``first`` of the block pattern: every nonzero of row i of K_ff's lower triangle lies
    at or right of column ``first[i]`` (checked on a tangent at a random deformation)."""
    Kff, first = _kff(design, 5e-3)
    assert np.all(first <= np.arange(len(first)))
    cols = np.arange(len(first))
    assert np.all(Kff[cols[None, :] < first[:, None]] == 0.0)
    assert np.any(first > 0)  # the envelope is narrower than the dense triangle


def test_envelope_cholesky_and_solve_equal_numpy():
    from bar_hinge._compiled import envelope_cholesky, envelope_solve

    cases = [_kff(d) for d in DESIGNS]  # 92 and 148 free DOFs: n % 3 = 2 and 1
    cases += [(_spd(n, n), np.zeros(n, dtype=np.int64)) for n in (1, 2, 3, 4, 5, 9, 147)]
    for A, first in cases:
        L, status = envelope_cholesky(A, first)
        assert status == 0
        L0 = np.linalg.cholesky(A)
        np.testing.assert_allclose(L, L0, rtol=0, atol=TOL * np.abs(L0).max())
        b = np.random.default_rng(len(A)).normal(size=(len(A), 2))
        x0 = np.linalg.solve(A, b)
        x = envelope_solve(L, first, b)
        np.testing.assert_allclose(x, x0, rtol=0, atol=TOL * np.abs(x0).max() * np.linalg.cond(A))


def test_envelope_cholesky_status():
    from bar_hinge._compiled import envelope_cholesky

    Kff, first = _kff(DESIGNS[1])
    n = len(Kff)
    assert envelope_cholesky(Kff, first)[1] == 0
    for row in (0, 1, 2, 100, n - 1):  # in a block of three rows and in the rows left over
        A = Kff.copy()
        A[row, row] = -abs(A[row, row])
        assert envelope_cholesky(A, first)[1] == 1
        assert np.linalg.eigvalsh(A).min() < 0
    for i, j, value in ((100, 97, np.inf), (7, 100, np.nan), (n - 1, n - 1, np.inf)):
        A = Kff.copy()
        A[i, j] = value  # also in the upper triangle, which the factorization does not read
        assert envelope_cholesky(A, first)[1] == 2


@pytest.mark.parametrize("lapack", ["numpy", "scipy"])
def test_a_path_through_unstable_states_equals_the_numpy_kernel(lapack, monkeypatch):
    """Ring supports, (8, 0.8, 15) at state (0): the path loses stability near 3.75 mm, so the
    compiled corrector meets tangents that are not positive definite and hands those
    iterations to the LU solve of the LAPACK in use; the path equals the numpy kernel's."""
    from bar_hinge import _compiled, solvers

    design = KreslingDesign.from_mm(8, 30.0, 15.0, 0.8)
    outcomes = []
    original = solvers._System.newton_iterations

    def counted(self, *args):
        result = original(self, *args)
        outcomes.append(result[0])
        return result

    monkeypatch.setattr(solvers._System, "newton_iterations", counted)
    out = {}
    with solvers.dense_lapack(lapack):
        for kernel in ("numpy", "numba"):
            with element_kernel(kernel):
                out[kernel] = three_point_bend(
                    design, 0, support="ring", check_stability=False, n_steps=10
                )
    assert _compiled.NOT_POSITIVE_DEFINITE in outcomes
    assert _compiled.CONVERGED in outcomes
    got, want = out["numba"], out["numpy"]
    assert list(got.path.positive_definite) == list(want.path.positive_definite)
    assert not all(want.path.positive_definite)
    assert list(got.path.iterations) == list(want.path.iterations)
    for name in ("K_B_fit", "K_B_tangent", "K_B_secant"):
        assert getattr(got, name) == pytest.approx(getattr(want, name), rel=RESULT_TOL, abs=0.0)
    u = want.path.displacements
    np.testing.assert_allclose(got.path.displacements, u, rtol=0, atol=1e-11 * np.abs(u).max())


def test_the_compiled_corrector_refuses_a_nan_state():
    from bar_hinge import _compiled
    from bar_hinge.solvers import _System

    a = build_assembly(DESIGNS[0], [1, 0])
    s = a.structure
    bc, _ = bend_boundary_conditions(a, 5e-3)
    free = bc.free(s.n_dofs)
    with element_kernel("numba"):
        system = _System(s, free, bc.prescribed, records_stability=True)
        assert system.compiled_newton
        u = np.zeros(s.n_dofs)
        u[free[3]] = np.nan
        outcome, it, *_ = system.newton_iterations(u, np.zeros(s.n_dofs), 1e-9, 0.0, 5, 1.0)
        assert (outcome, it) == (_compiled.NOT_FINITE, 0)
    # the solver's copy of the outcome codes (it does not import numba)
    from bar_hinge import solvers

    assert (
        solvers._CONVERGED,
        solvers._DIVERGED,
        solvers._NOT_FINITE,
        solvers._NOT_POSITIVE_DEFINITE,
        solvers._SINGULAR,
    ) == (
        _compiled.CONVERGED,
        _compiled.DIVERGED,
        _compiled.NOT_FINITE,
        _compiled.NOT_POSITIVE_DEFINITE,
        _compiled.SINGULAR,
    )


def test_every_kernel_cache_is_tied_to_the_package_sources():
    """numba checks a cached kernel only against its own file, not against the kernels it
    calls from other files (the assembly calls the bars' and hinges' modules, the corrector
    the assembly and the envelope Cholesky); ``bar_hinge._compiled.jit`` extends the stamp of
    every kernel by a hash of all modules of the package, so that an edit of any of them
    recompiles every kernel (as the single module did)."""
    from pathlib import Path

    from bar_hinge._compiled import jit

    with element_kernel("numba"):
        pass  # imports and loads the whole package
    package = Path(jit.__file__).parent
    with_kernels = {p.stem for p in package.glob("*.py")} - {"__init__", "jit", "loader"}
    # every module's kernels are compiled by jit.jit, and every kernel carries the stamp
    assert {k.py_func.__module__.rpartition(".")[2] for k in jit.KERNELS} == with_kernels
    assert len(jit.KERNELS) == len({id(k) for k in jit.KERNELS})
    for kernel in jit.KERNELS:
        stamp = kernel._cache._cache_file._source_stamp
        assert isinstance(stamp, tuple)
        assert stamp[1] == jit.SOURCES_HASH
    assert jit._package_sources_hash() == jit.SOURCES_HASH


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
