"""Newton-Raphson under prescribed displacements, applied in adaptive load steps.

:func:`solve_displacement_control` takes the load factor from 0 to 1 in steps that are halved
when they do not converge and grow again after easy ones; every step starts with a tangent
predictor from the converged state before it.  With the compiled element kernel the corrector
of a step runs as one compiled call (:meth:`bar_hinge.solvers.system._System.newton_iterations`)
and hands an iteration whose ``K_ff`` is not positive definite, and the rest of the step, back
to the Python loop here.
"""

from __future__ import annotations

import numpy as np

from ..structure import BarHingeStructure
from .conditions import BoundaryConditions
from .errors import ConvergenceError, _check_finite
from .path import PathResult
from .residual import _default_atol, _norm
from .system import (
    _CONVERGED,
    _DIVERGED,
    _NOT_FINITE,
    _SINGULAR,
    _System,
)

__all__ = ["solve_displacement_control"]


def solve_displacement_control(
    structure: BarHingeStructure,
    bc: BoundaryConditions,
    n_steps: int = 10,
    *,
    rtol: float = 1e-9,
    atol: float | None = None,
    max_iterations: int = 25,
    adaptive: bool = True,
    min_step: float = 1e-5,
    u0: np.ndarray | None = None,
) -> PathResult:
    """Newton-Raphson under prescribed displacements, load factor 0 -> 1.

    Parameters
    ----------
    n_steps : int
        Number of equal steps tried first.  With ``adaptive`` a step that does
        not converge is halved (down to ``min_step``); after easy steps the step
        grows again, but never past the next multiple of ``1 / n_steps`` so that
        the output contains every requested point.
    rtol, atol : float
        Convergence when the out-of-balance force on the free DOFs satisfies
        ``|r_free| <= rtol * max(|f_int|, |f_ext|) + atol`` [N], with ``f_int``
        over all DOFs (reactions included).  ``atol`` defaults to the round-off
        level of the bar forces, ``1e-12 * max(EA)`` [N].
    """
    if n_steps < 1:
        raise ValueError(f"n_steps must be >= 1, got {n_steps}")
    atol = _default_atol(structure) if atol is None else atol
    n = structure.n_dofs
    free = bc.free(n)
    pres = bc.prescribed
    system = _System(structure, free, pres, records_stability=True)
    f_ext_ref = np.zeros(n) if bc.load is None else np.asarray(bc.load, dtype=float)
    u = np.zeros(n) if u0 is None else np.array(u0, dtype=float)
    f, K = system.assemble(u)
    lam = 0.0
    out_lam, out_u, out_f, out_it, out_res = [0.0], [u.copy()], [f.copy()], [0], [0.0]
    out_pd = [system.positive_definite(K)]  # raises if singular (scipy LAPACK)
    targets = np.linspace(0.0, 1.0, n_steps + 1)[1:]
    dlam = 1.0 / n_steps
    step = 0
    length_scale = max(np.abs(structure.nodes).max(), 1e-12)
    for target in targets:
        step_iterations = 0  # over the sub-steps that reach this target
        while lam < target - 1e-14:
            step += 1
            trial = min(lam + dlam, target)
            ok, u_new, f_new, K_new, its, res = _newton_step(
                system,
                u,
                f,
                K,
                lam,
                trial,
                pres,
                bc.prescribed_values,
                f_ext_ref,
                free,
                rtol,
                atol,
                max_iterations,
                step,
                length_scale,
            )
            if not ok:
                if not adaptive or dlam <= min_step:
                    raise ConvergenceError(
                        "Newton iteration did not converge",
                        step=step,
                        iteration=its,
                        residual=res,
                        load_factor=lam,
                    )
                dlam *= 0.5
                continue
            u, f, K, lam = u_new, f_new, K_new, trial
            # the stability record; the next step's predictor reuses its factorization
            pd_here = system.positive_definite(K, step, its, res, lam)
            step_iterations += its
            if adaptive and its <= 4:
                dlam = min(dlam * 1.5, 1.0 / n_steps)
        out_lam.append(lam)
        out_u.append(u.copy())
        out_f.append(f.copy())
        out_it.append(step_iterations)
        out_res.append(res)
        out_pd.append(pd_here)
    return PathResult(
        np.array(out_lam),
        np.array(out_u),
        np.array(out_f),
        np.array(out_it),
        np.array(out_res),
        np.array(out_pd, dtype=object),
    )


def _newton_step(
    system,
    u,
    f,
    K,
    lam,
    lam_new,
    pres,
    pres_vals,
    f_ext_ref,
    free,
    rtol,
    atol,
    max_iterations,
    step,
    length_scale,
):
    """One load step; returns (converged, u, f, K, iterations, residual).

    ``K`` is the tangent of the converged state the step starts from.
    """
    u = u.copy()
    du_p = (lam_new - lam) * pres_vals
    # tangent predictor: free DOFs follow the prescribed increment linearly
    if len(pres):
        coupling = system.coupling(K, du_p)
        rhs = (lam_new - lam) * f_ext_ref[free] - coupling
        u[pres] += du_p
    else:
        rhs = (lam_new - lam) * f_ext_ref[free] + (lam * f_ext_ref - f)[free]
    u[free] += system.solve(K, rhs, step, 0, 0.0, lam)
    res = np.inf
    it0 = 0
    if system.compiled_newton:
        # the same iterations compiled; numpy's or scipy's LU where K_ff is not positive
        # definite: that iteration and the rest of the step continue below
        done, it0 = _compiled_corrector(
            system, u, lam, lam_new, f_ext_ref, free, rtol, atol, max_iterations, step, length_scale
        )
        if done is not None:
            return done
    for it in range(it0, max_iterations + 1):
        f, K = system.assemble(u)
        _check_finite(u, f, step, it, lam)
        r = lam_new * f_ext_ref[free] - f[free]
        res = _norm(r)
        scale = max(_norm(f), _norm(lam_new * f_ext_ref))
        if res <= rtol * scale + atol:
            return True, u, f, K, it, res
        if it == max_iterations:
            break
        du = system.solve(K, r, step, it, res, lam)
        if not np.all(np.isfinite(du)) or _norm(du) > 10.0 * length_scale:
            return False, u, f, K, it, res
        u[free] += du
    return False, u, f, K, max_iterations, res


def _compiled_corrector(
    system, u, lam, lam_new, f_ext_ref, free, rtol, atol, max_iterations, step, length_scale
):
    """The corrector of :func:`_newton_step` compiled, from the predicted ``u`` [m] (updated in
    place): ``(result, it0)``.

    ``result`` is the step's ``(converged, u, f, K, iterations, residual)`` where the compiled
    iterations end the step (converged or diverged), else None: then ``K_ff`` of iteration
    ``it0 - 1`` is not positive definite, its correction is solved here by the LU of the
    dense LAPACK in use and applied to ``u``, and the Python loop goes on from iteration
    ``it0``.  Raises :class:`ConvergenceError` for a state or a correction that is not finite.
    """
    outcome, it, res, f, K = system.newton_iterations(
        u, lam_new * f_ext_ref, rtol, atol, max_iterations, 10.0 * length_scale
    )
    if outcome == _CONVERGED:
        return (True, u, f, K, it, res), it
    if outcome == _DIVERGED:
        return (False, u, f, K, it, res), it
    if outcome == _NOT_FINITE:
        raise ConvergenceError(
            "NaN or inf in the solution",
            step=step,
            iteration=it,
            residual=float("nan"),
            load_factor=lam,
        )
    if outcome == _SINGULAR:
        raise ConvergenceError(
            "singular tangent stiffness on the free DOFs (non-finite solution)",
            step=step,
            iteration=it,
            residual=res,
            load_factor=lam,
        )
    # _NOT_POSITIVE_DEFINITE: iteration ``it`` is assembled and not converged
    r = lam_new * f_ext_ref[free] - f[free]
    du = system.solve(K, r, step, it, res, lam)
    if not np.all(np.isfinite(du)) or _norm(du) > 10.0 * length_scale:
        return (False, u, f, K, it, res), it
    u[free] += du
    return None, it + 1
