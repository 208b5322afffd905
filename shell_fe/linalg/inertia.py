"""The MUMPS LDL^T factorization with its inertia (the negative pivots, the stability of a
state) and the round-off floor of the internal forces; shared by the nonlinear shell's
Newton, the arc length and the branch switching."""

from __future__ import annotations

import numpy as np

__all__ = ["ROUND_OFF_FACTOR", "factor_with_inertia", "ldlt_solver", "round_off_floor"]

#: The residual test accepts ``|R|_2 <= ROUND_OFF_FACTOR eps |K|_inf |w|_inf`` (the round-off
#: floor of the internal forces) when that exceeds ``residual_rtol R_ref``.
ROUND_OFF_FACTOR = 1e3


def round_off_floor(a_norm: float, w_norm: float) -> float:
    """The round-off floor of the internal forces, ``ROUND_OFF_FACTOR eps |K|_inf |w|_inf``
    [N], from ``|K|_inf`` of the tangent and ``|w|_inf`` of the state."""
    return ROUND_OFF_FACTOR * np.finfo(float).eps * a_norm * w_norm


def ldlt_solver(comm):
    """A PETSc KSP that factorizes by the MUMPS LDL^T (``preonly``, ``cholesky``); set up
    with :func:`factor_with_inertia`."""
    from petsc4py import PETSc

    ksp = PETSc.KSP().create(comm)
    ksp.setType("preonly")
    pc = ksp.getPC()
    pc.setType("cholesky")
    pc.setFactorSolverType("mumps")
    return ksp


def factor_with_inertia(ksp, A) -> tuple[int, str | None]:
    """The MUMPS LDL^T of ``A`` in ``ksp`` (:func:`ldlt_solver`) and its inertia.

    ``ICNTL(13) = 1`` (no ScaLAPACK root: the inertia is exact), ``ICNTL(24) = 1`` (null
    pivot detection).  Returns ``(negative pivots, None)``, or ``(-1, why)`` if the
    factorization failed or found null pivots.  No Python handle of the factor outlives
    the call, so that :func:`petsc4py.PETSc.garbage_cleanup` frees it with the solver
    (in parallel petsc4py defers the destruction: ``docs/shell_fe_snap.md``, "MPI").
    """
    from petsc4py import PETSc

    ksp.setOperators(A)
    pc = ksp.getPC()
    pc.setFactorSetUpSolverType()
    F = pc.getFactorMatrix()
    F.setMumpsIcntl(13, 1)
    F.setMumpsIcntl(24, 1)
    try:
        ksp.setUp()
    except PETSc.Error as exc:
        return -1, f"factorization failed ({exc})"
    if F.getMumpsInfog(1) < 0:
        return -1, f"MUMPS error INFOG(1) = {F.getMumpsInfog(1)}"
    if F.getMumpsInfog(28):
        return -1, f"singular tangent ({F.getMumpsInfog(28)} null pivots)"
    return int(F.getMumpsInfog(12)), None
