"""Branch switching (``shell_fe.branch_switching``) on a buckled strip: the eigenpairs of
the tangent against a dense solve, their signs against the MUMPS inertia, and the energy
descent from the unstable flat state to the stable buckled one (the Euler load)."""

from __future__ import annotations

import math

import numpy as np
import pytest

L, B, T, E = 1.0, 0.1, 0.01, 1e6
#: Critical strain of the hinged strip (nu = 0): pi^2 E I / L^2 / (E B T).
EPS_CR = math.pi**2 * T**2 / (12 * L**2)


def _strip(factor: float, n: int = 16):
    """The flat strip shortened by ``factor`` times the critical shortening (the flat state
    is an equilibrium: no imperfection) and its NonlinearShell."""
    from shell_fe.material import ShellMaterial
    from shell_fe.nonlinear import NewtonOptions, NonlinearShell
    from shell_fe.spec import Fix, on_marker
    from shell_fe.verification import grid_mesh

    x = np.linspace(0.0, L, n + 1)
    y = np.linspace(0.0, B, 3)
    X, Y = np.meshgrid(x, y, indexing="ij")
    sm = grid_mesh(np.stack([X, Y, 0 * X], axis=-1))

    def end(x0):
        return lambda xx: np.abs(xx[0] - x0) <= 1e-9

    fixes = [
        Fix(on_marker(end(0.0)), "u"),
        Fix(on_marker(end(L)), "u", (1, 2)),
        Fix(on_marker(end(L)), "u", (0,), -factor * EPS_CR * L),
    ]
    prob = NonlinearShell.create(sm, ShellMaterial(E, 0.0, T), fixes)
    prob.solve_path(NewtonOptions(n_steps=2, require_stable=False))
    return prob


def _dense_spectrum(prob) -> np.ndarray:
    """Eigenvalues of K x = mu |diag K| x on the free rows (dense, scipy)."""
    from scipy.linalg import eigh

    A = prob.tangent()
    K = A.copy().convert("dense").getDenseArray().copy()  # (convert would change A)
    fixed = np.unique(np.concatenate([np.asarray(p.dofs) for _, _, p in prob.prescribed]))
    free = np.setdiff1d(np.arange(K.shape[0]), fixed)
    Kf = K[np.ix_(free, free)]
    return eigh(Kf, np.diag(np.abs(np.diag(Kf))), eigvals_only=True)


def test_eigenpairs_match_dense_and_inertia():
    """Shortened 2.5 x critical: mode 1 (eps_cr) unstable, mode 2 (4 eps_cr) stable; the
    lowest generalized eigenvalues equal the dense ones (1e-6) and the negative ones are as
    many as the negative pivots (1)."""
    from shell_fe.branch_switching import lowest_eigenpairs

    prob = _strip(2.5)
    neg = prob.negative_pivots()
    assert neg == 1
    eig = lowest_eigenpairs(prob, 3)
    dense = _dense_spectrum(prob)[:3]
    np.testing.assert_allclose(eig.values, dense, rtol=1e-6, atol=1e-12 * abs(dense).max())
    assert int(np.sum(eig.values < 0)) == neg
    # the unstable mode is the half sine: transverse, no value on the fixed dofs
    mode = eig.vectors[0]
    for _, _, p in prob.prescribed:
        assert np.all(mode[p.dofs] == 0.0)
    prob.destroy()


def test_descent_reaches_the_buckled_stable_state():
    """From the flat unstable state along the lowest mode: a stable state (0 negative
    pivots) of lower energy whose axial force is the Euler load (the flat state carries
    2.5 P_cr; the elastica's post-buckling rise at this shortening is 1e-4 relative; the
    16 x 2 mesh: within 2 %)."""
    from shell_fe.branch_switching import descend_to_stable, lowest_eigenpairs

    prob = _strip(2.5)
    p_cr = math.pi**2 * E * B * T**3 / 12 / L**2
    f_flat = -float(prob.reactions()[-1])
    assert f_flat == pytest.approx(2.5 * p_cr, rel=1e-3)  # Green-Lagrange: O(eps) = 3e-4
    eig = lowest_eigenpairs(prob, 2)
    res = descend_to_stable(prob, 1.0, eig.vectors[0], 0.01 * L, eigenvalue=eig.values[0])
    assert res.converged
    assert res.negative_pivots == 0
    assert prob.negative_pivots() == 0
    assert res.energy_end < res.energy_start
    f_buckled = -float(prob.reactions()[-1])
    assert f_buckled == pytest.approx(p_cr, rel=2e-2)
    # the amplitude: the end shortening less the membrane part is the arc-length excess of
    # the half sine, (pi a / 2 L)^2 L = 2.5 eps_cr L - P/(E B T) L
    a = np.max(np.abs(prob.w.sub(0).collapse().x.array.reshape(-1, 3)[:, 2]))
    excess = 2.5 * EPS_CR - f_buckled / (E * B * T)
    assert a == pytest.approx(2 * L / math.pi * math.sqrt(excess), rel=3e-2)
    prob.destroy()


@pytest.mark.slow
def test_switching_on_two_ranks_matches_serial():
    """The eigenpairs (SLEPc, MUMPS) and the energy descent under mpiexec -n 2 give the
    serial eigenvalues (1e-8), pivot counts, and the serial stable state (force and
    amplitude to 1e-6: both converge to |R| <= 1e-9 |f_int| from partition-dependent
    round-off)."""
    import importlib.util
    import json
    import os
    import pathlib
    import shutil
    import subprocess
    import sys

    case = pathlib.Path(__file__).with_name("_parallel_case_switch.py")
    mpiexec = pathlib.Path(sys.executable).with_name("mpiexec")
    mpiexec = str(mpiexec) if mpiexec.exists() else shutil.which("mpiexec")
    assert mpiexec, "mpiexec not found next to the interpreter or on PATH"
    out = subprocess.run(
        [mpiexec, "-n", "2", sys.executable, str(case)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=case.parents[2],
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )
    assert out.returncode == 0, out.stderr
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
    assert len(lines) == 1, out.stdout  # only rank 0 prints
    par = json.loads(lines[0])
    spec = importlib.util.spec_from_file_location("_parallel_case_switch", case)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    ser = mod.switch_case()
    assert par["negative_pivots_flat"] == ser["negative_pivots_flat"] == 1
    np.testing.assert_allclose(par["eigenvalues"], ser["eigenvalues"], rtol=1e-8)
    assert par["converged"]
    assert ser["converged"]
    assert par["negative_pivots_end"] == ser["negative_pivots_end"] == 0
    assert par["force"] == pytest.approx(ser["force"], rel=1e-6)
    assert par["amplitude"] == pytest.approx(ser["amplitude"], rel=1e-6)
    assert par["energy_end"] == pytest.approx(ser["energy_end"], rel=1e-9)
