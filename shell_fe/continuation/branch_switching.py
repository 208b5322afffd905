"""Leaving an unstable equilibrium of a :class:`shell_fe.problem.nonlinear.NonlinearShell`.

Used by the FE snap (:mod:`shell_fe.kresling.snap`) where the displacement-controlled
path of the N-fold symmetric module loses stability (several negative pivots at once: a
multiple bifurcation; or one at a turn in the prescribed displacement).  Under
displacement control a quasi-static test follows stable states only: where the followed
branch loses stability at a shortening ``u``, the module moves at that fixed ``u`` to a
stable state (on a secondary branch close by when the bifurcation is supercritical, a
dynamic jump to a distant one otherwise).  This module finds that state:

* :func:`lowest_eigenpairs`: the eigenvalues of the tangent nearest a shift (SLEPc
  Krylov-Schur, shift-and-invert with a MUMPS Cholesky) of ``K x = mu |diag K| x`` (the
  diagonal scaling makes rotations and translations alike and keeps the many decoupled soft
  rotation modes away from 0), the Dirichlet rows made harmless (``mu = 1e6`` there);
* :func:`descend_to_stable`: from the unstable state perturbed along the most negative
  eigenvector (both signs tried, the lower energy kept), a Levenberg-Marquardt minimization
  of the strain energy at the fixed prescribed values: ``(K + mu |diag K|) dx = -R`` with
  ``mu`` raised until the shifted matrix has no negative pivot and until a step (halved up
  to 3 times along ``dx``) lowers the energy (or, near the minimum, where energy
  differences are round-off, the residual),
  lowered 10-fold after every accepted step (to ``mu = 0``: Newton), raised 4-fold after a
  rejected one; converged when ``|R| <= rtol |f_int|`` (or, where round-off keeps the
  residual above that, when it is below the round-off floor and the state has settled:
  :data:`SETTLED_RTOL`) and the tangent there has no negative pivot (a stable state, a
  local minimum of the energy at the prescribed values).

The public methods of ``nonlinear.py`` are used, and its MUMPS LDL^T with the inertia
(:func:`shell_fe.linalg.inertia.factor_with_inertia`, shared with the arc length and Newton);
the FE snap uses its ``_factor``/``_tangent_predictor`` for the shifted predictor of a
switch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DescentResult", "Eigenpairs", "descend_to_stable", "lowest_eigenpairs"]


@dataclass(frozen=True, eq=False)
class Eigenpairs:
    """Eigenvalues of the tangent nearest the shift, ascending, and their eigenvectors.

    Attributes
    ----------
    values : (k,) array
        Eigenvalues ``mu`` of ``K x = mu |diag K| x`` (dimensionless).
    vectors : list of (n_local,) arrays
        Local arrays (owned and ghost entries, as ``problem.w.x.array``), ``B``-normalized,
        0 on the prescribed dofs.
    """

    values: np.ndarray
    vectors: list


@dataclass(frozen=True)
class DescentResult:
    """Outcome of :func:`descend_to_stable`.

    Attributes
    ----------
    converged : bool
    negative_pivots : int
        Negative pivots of the tangent at the final state (-1 if not converged).
    iterations : int
    energy_start, energy_end : float
        Strain energy at the unstable state and at the final one [J].
    sign : float
        The sign of the eigenvector perturbation that was kept.
    amplitude : float
        Largest nodal translation of the perturbation [m].
    eigenvalue : float
        The eigenvalue of the perturbation mode.
    chord_iterations : int
        Iterations that reused an earlier factorization (:data:`CHORD_STEPS`; not in
        ``iterations``).
    """

    converged: bool
    negative_pivots: int
    iterations: int
    energy_start: float
    energy_end: float
    sign: float
    amplitude: float
    eigenvalue: float
    chord_iterations: int = 0


def _prescribed_rows(problem, A) -> np.ndarray:
    rstart, _ = A.getOwnershipRange()
    owned = [np.asarray(p.owned, dtype=np.int64) for _, _, p in problem.prescribed]
    rows = np.unique(np.concatenate(owned)) if owned else np.zeros(0, dtype=np.int64)
    return (rows + rstart).astype(np.int32)


def lowest_eigenpairs(
    problem, n: int = 4, *, shift: float = 0.0, tol: float = 1e-7, max_it: int = 1000
) -> Eigenpairs:
    """The ``n`` eigenpairs of ``K x = mu |diag K| x`` nearest ``shift`` (the tangent ``K``
    at the current state; the negative ``mu`` are as many as the negative pivots of ``K``).

    Parameters
    ----------
    problem : shell_fe.problem.nonlinear.NonlinearShell
    n : int
        Number of eigenpairs (>= 1).
    shift : float
        The shift of shift-and-invert (the eigenvalues nearest it on the real axis).
    tol : float
        Relative residual tolerance of SLEPc.

    Raises
    ------
    ValueError
        If ``n < 1``.
    RuntimeError
        If fewer than ``n`` eigenpairs converge.
    """
    import dolfinx_solver  # noqa: F401
    from dolfinx import fem
    from petsc4py import PETSc
    from slepc4py import SLEPc

    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    A = problem.tangent().copy()
    rows = _prescribed_rows(problem, A)
    A.zeroRowsColumns(rows, diag=1.0)
    # B = |diag K| (1 on the prescribed rows): K x = mu B x is scale-free (a rotation and a
    # translation dof weigh alike, and the many decoupled soft rotation modes sit at mu ~ 1
    # instead of near 0) and has the inertia of K (Sylvester, B > 0)
    d = A.getDiagonal()
    d.abs()
    B = A.duplicate(copy=False)
    B.zeroEntries()
    B.setDiagonal(d)
    B.assemble()
    d.destroy()
    A.zeroRowsColumns(rows, diag=1e6)  # mu = 1e6 on the prescribed rows: far from 0
    comm = A.getComm()
    eps = SLEPc.EPS().create(comm)
    st = ksp = pc = None  # the handles of the shift-and-invert factor, released below
    try:
        eps.setOperators(A, B)
        eps.setProblemType(SLEPc.EPS.ProblemType.GHEP)
        eps.setType(SLEPc.EPS.Type.KRYLOVSCHUR)
        eps.setDimensions(n, max(2 * n + 1, n + 15))
        eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_REAL)
        eps.setTarget(shift)
        st = eps.getST()
        st.setType(SLEPc.ST.Type.SINVERT)
        st.setShift(shift)
        ksp = st.getKSP()
        ksp.setType("preonly")
        pc = ksp.getPC()
        pc.setType("cholesky")
        pc.setFactorSolverType("mumps")
        eps.setTolerances(tol, max_it)
        eps.solve()
        nconv = eps.getConverged()
        if nconv < n:
            raise RuntimeError(
                f"lowest_eigenpairs: {nconv} of {n} eigenpairs converged (shift {shift})"
            )
        vr = A.createVecRight()
        pairs = []
        for i in range(n):  # the n nearest the shift (SLEPc's order)
            val = eps.getEigenpair(i, vr)
            f = fem.Function(problem.V)
            vr.copy(f.x.petsc_vec)
            f.x.scatter_forward()
            arr = f.x.array.copy()
            for _, _, p in problem.prescribed:
                arr[p.dofs] = 0.0  # exactly (the eigensolver leaves round-off there)
            pairs.append((float(np.real(val)), arr))
        vr.destroy()
    finally:
        eps.destroy()
        A.destroy()
        B.destroy()
        del st, ksp, pc
        PETSc.garbage_cleanup(comm)  # the factor of the shift-and-invert (see below)
    pairs.sort(key=lambda p: p[0])
    return Eigenpairs(np.array([p[0] for p in pairs]), [p[1] for p in pairs])


class _Energy:
    """Total strain energy of the current state (the compiled form, summed over ranks)."""

    def __init__(self, problem) -> None:
        from dolfinx import fem

        from ..element.kinematics import nonlinear_energy
        from ..jit import nonlinear_jit_options

        msh = problem.shell_mesh.mesh
        energy = sum(nonlinear_energy(problem.w, msh, problem.fields, problem.options).values())
        self.form = fem.form(energy, jit_options=nonlinear_jit_options())
        self.comm = msh.comm

    def __call__(self) -> float:
        from dolfinx.fem import assemble_scalar
        from mpi4py import MPI

        return float(self.comm.allreduce(assemble_scalar(self.form), op=MPI.SUM))


def _translation_max(problem, arr: np.ndarray) -> float:
    from mpi4py import MPI

    V = problem.V
    n_owned = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
    _, parent = V.sub(0).collapse()
    parent = np.asarray(parent, dtype=np.int64).ravel()
    parent = parent[parent < n_owned]
    comm = problem.shell_mesh.mesh.comm
    local = float(np.max(np.abs(arr[parent]))) if len(parent) else 0.0
    return float(comm.allreduce(local, op=MPI.MAX))


#: Factors of the shift ``mu`` of :func:`descend_to_stable`: divided by ``MU_DOWN`` after a
#: full accepted step, multiplied by ``MU_UP_INDEFINITE`` where the shifted tangent has a
#: negative pivot and by ``MU_UP_REJECTED`` after a refused step.
MU_DOWN, MU_UP_INDEFINITE, MU_UP_REJECTED = 10.0, 10.0, 4.0
#: Iterations that may reuse the last factorization (chord iterations: no assembly, no
#: factorization) after a full step from a fresh one that lowered the residual; a chord
#: step that does not lower the energy is undone and the tangent factorized there.  0:
#: every iteration assembles and factorizes.  Measured on the (8, 0.8, 30) continuation
#: (graded h = 48 mm, the same checkpoint at 26.54 mm, 50 steps, the two runs side by
#: side): 2 gave 10.81 mm of path in 168.9 s, 0 gave 7.71 mm in 217.0 s (1.8 x per mm).
CHORD_STEPS = 2
#: A state of :func:`descend_to_stable` is also converged when the last accepted step, a
#: full one with the shift at its end (``mu`` 0, or its least value 1e-9 in the
#: factorization used: Newton or a chord step), moved the state by at most
#: ``SETTLED_RTOL |w|_inf`` (it has settled to the round-off of ``w``; its residual
#: cannot fall further) and the residual is below both the round-off floor of the
#: internal forces, ``ROUND_OFF_FACTOR eps |K|_inf |w|_inf`` (the floor of
#: :class:`shell_fe.problem.nonlinear.NonlinearShell`'s Newton, ``|K|`` of the last tangent
#: assembled), and ``SETTLED_RESIDUAL_RTOL |f_int|``.  Without it, on the graded
#: h = 32 mm mesh of the FE snap (50835 DOFs), where the residual's round-off (6-7e-9
#: N) is above ``1e-9 |f_int|`` (5.5e-9 N) near state (0), 45 % of the descent iterations
#: of a path (chord ones included) repeated steps of 5e-12 until the residual happened to
#: fall below the tolerance.
SETTLED_RTOL = 1e-9
SETTLED_RESIDUAL_RTOL = 1e-7


def _drop(*vecs) -> None:
    for v in vecs:
        if v is not None:
            v.destroy()


def descend_to_stable(
    problem,
    lam: float,
    mode: np.ndarray,
    amplitude: float,
    *,
    eigenvalue: float = float("nan"),
    rtol: float = 1e-9,
    max_iterations: int = 1000,
    mu_start: float = 1e-3,
    verbose: bool = False,
) -> DescentResult:
    """Move the current (unstable) state of ``problem`` at fixed ``lambda`` to a stable one.

    Parameters
    ----------
    problem : shell_fe.problem.nonlinear.NonlinearShell
        In equilibrium (or nearly) at ``lambda`` (its prescribed values in ``w``); on
        return it holds the final state (the start state if not converged).
    lam : float
        The load factor; the loads are ``lam f_ext`` (0 under displacement control).
    mode : array
        The perturbation direction (a local array as ``problem.w.x.array``; 0 on the
        prescribed dofs), e.g. the most negative eigenvector of the tangent.
    amplitude : float
        Largest nodal translation of the perturbation [m] (0: no perturbation, a
        globalized Newton from the current state).
    rtol : float
        Convergence: ``|R|_2 <= rtol |f_int|_2`` (the free rows; ``f_int`` on all rows, i.e.
        the reactions included), or ``|R|_2`` below the round-off floor after a settled
        step (:data:`SETTLED_RTOL`), and no negative pivot there.
    max_iterations : int
        Iterations (each one factorization of the shifted tangent) before giving up.
    mu_start : float
        The first shift ``mu`` (relative to ``|diag K|``): the default damps the first
        steps from a perturbed, unstable state; 0 starts as Newton's method with the
        energy line search (a displacement step from a nearby equilibrium), the shift
        raised only where the tangent has a negative pivot or a step is refused.

    Returns
    -------
    DescentResult
    """
    from petsc4py import PETSc

    from ..linalg.inertia import factor_with_inertia, round_off_floor
    from ..problem.nonlinear import _StepFailure

    w = problem.w
    start = w.x.array.copy()
    mode = np.asarray(mode, dtype=float)
    rms = _translation_max(problem, mode) if amplitude > 0 else 1.0
    if not rms > 0:
        raise ValueError("descend_to_stable: the mode has no translation part")
    energy = _Energy(problem)
    e_start = energy()

    def residual_norms():
        b, scale = problem.residual_and_force_norm(lam)
        return b, float(b.norm()), scale

    # the sign with the lower energy
    trial = []
    for sign in (1.0, -1.0):
        w.x.array[:] = start + sign * (amplitude / rms) * mode
        w.x.scatter_forward()
        trial.append((energy(), sign))
    e_cur, sign = min(trial)
    w.x.array[:] = start + sign * (amplitude / rms) * mode
    w.x.scatter_forward()
    ksp = problem.shifted_solver()  # its analysis kept from the last descent
    inf = PETSc.NormType.NORM_INFINITY
    if not (math.isfinite(mu_start) and mu_start >= 0):
        raise ValueError(f"descend_to_stable: mu_start must be >= 0, got {mu_start}")
    mu, mu_min = float(mu_start), 1e-9
    it = 0
    converged = False
    neg_end = -1
    dx = w.x.petsc_vec.duplicate()
    diag = abs_diag = None
    chord_left = chord_its = 0
    a_norm = floor = 0.0  # |K|_inf of the last tangent assembled, the residual's floor
    settled = False  # the last accepted step: unshifted, full, at the round-off of w
    try:
        b, rnorm, scale = residual_norms()
        while it < max_iterations:
            near = rnorm <= rtol * scale or (
                settled and rnorm <= min(floor, SETTLED_RESIDUAL_RTOL * scale)
            )
            chord = chord_left > 0 and not near
            if chord:
                chord_left -= 1
                chord_its += 1
            else:
                it += 1
                if near:
                    mu = 0.0  # converged in the residual: the stability check (mu = 0)
                if diag is None:
                    # the tangent of this state, assembled once for every shift tried at it
                    A = problem.tangent()
                    a_norm = float(A.norm(inf))
                    diag = A.getDiagonal()
                    abs_diag = diag.copy()
                    abs_diag.abs()
                shifted = diag.copy()
                shifted.axpy(mu, abs_diag)
                A.setDiagonal(shifted, addv=PETSc.InsertMode.INSERT_VALUES)
                shifted.destroy()
                neg = factor_with_inertia(ksp, A)[0]  # -1: failed, or null pivots
                if near:
                    converged = neg == 0
                    neg_end = neg
                    break  # a stable state, or a saddle (not converged: the caller decides)
                if neg != 0:  # indefinite, or the factorization failed
                    mu = max(MU_UP_INDEFINITE * mu, mu_min) if mu > 0 else mu_min
                    continue
            b.scale(-1.0)
            ksp.solve(b, dx)
            b.scale(-1.0)
            saved = w.x.array.copy()
            # backtracking on the energy along dx (a cheap scalar per trial)
            alpha, e_new = 1.0, float("inf")
            for _ in range(4):
                w.x.array[:] = saved
                w.x.petsc_vec.axpy(alpha, dx)
                w.x.scatter_forward()
                e_new = energy()
                if math.isfinite(e_new) and e_new < e_cur + 1e-12 * abs(e_cur):
                    break
                alpha *= 0.5
            b_new, r_new, scale = residual_norms()
            dnorm = alpha * float(dx.norm(inf))
            wnorm = float(w.x.petsc_vec.norm(inf))
            floor = round_off_floor(a_norm, wnorm)
            # accept a lower energy; near the minimum (mu = 0) energy differences are below
            # round-off: a smaller residual is accepted there
            ok = math.isfinite(e_new) and (
                e_new < e_cur + 1e-12 * abs(e_cur) or (r_new < rnorm and r_new < 1e-3 * scale)
            )
            if verbose and problem.shell_mesh.mesh.comm.rank == 0:
                print(
                    f"  descent it {it}{' (chord)' if chord else ''}: mu {mu:.2e} alpha "
                    f"{alpha:g} E {e_new:.9e} "
                    f"({'ok' if ok else 'no'}) |R| {r_new:.3e} / {scale:.3e} (floor "
                    f"{floor:.3e}) |dx| {dnorm:.3e} |w| {wnorm:.3e}",
                    flush=True,
                )
            if ok:
                settled = mu == 0.0 and alpha == 1.0 and dnorm <= SETTLED_RTOL * wnorm
                improved = r_new < rnorm
                b.destroy()
                b, rnorm, e_cur = b_new, r_new, e_new
                _drop(diag, abs_diag)
                diag = abs_diag = None  # a new state: its tangent is assembled next
                if not chord and alpha == 1.0:
                    mu = 0.0 if mu / MU_DOWN < mu_min else mu / MU_DOWN
                    chord_left = CHORD_STEPS if improved else 0
                elif chord and (alpha < 1.0 or not improved):
                    chord_left = 0
            else:
                b_new.destroy()
                w.x.array[:] = saved
                w.x.scatter_forward()
                if chord:
                    chord_left = 0  # the next iteration factorizes the tangent here
                else:
                    mu = max(MU_UP_REJECTED * mu, mu_min)
            if mu > 1e12:
                break
        b.destroy()
    except _StepFailure:
        converged = False
    finally:
        dx.destroy()
        _drop(diag, abs_diag)
        # the PETSc objects released by Python only: in parallel petsc4py defers their
        # destruction to this collective call (measured on two ranks before it was made,
        # when every descent had a solver of its own: 2-6 MB per call on 7.5k DOFs;
        # 9.78 GB summed over the ranks at the peak of a whole 32k-DOF path)
        PETSc.garbage_cleanup(problem.shell_mesh.mesh.comm)
    if not converged:
        w.x.array[:] = start
        w.x.scatter_forward()
        e_cur = e_start
    return DescentResult(
        converged=converged,
        negative_pivots=neg_end,
        iterations=it,
        energy_start=e_start,
        energy_end=e_cur,
        sign=sign,
        amplitude=amplitude,
        eigenvalue=eigenvalue,
        chord_iterations=chord_its,
    )
