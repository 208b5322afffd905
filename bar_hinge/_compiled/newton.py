"""The compiled Newton corrector of a displacement-controlled step (numba).

:func:`newton_iterations` runs the corrector of ``bar_hinge.solvers.newton._newton_step``
(assembly into the free blocks, residual, acceptance test, the envelope Cholesky
factorization, correction, repeated) in one call, and returns one of the outcomes below;
:meth:`bar_hinge.solvers.system._System.newton_iterations` calls it and the solver continues
in Python where the outcome asks for it.
"""

from __future__ import annotations

import math

import numpy as np

from .assembly import assemble
from .envelope import envelope_cholesky, envelope_solve
from .jit import jit

#: Outcomes of :func:`newton_iterations`.
CONVERGED, DIVERGED, NOT_FINITE, NOT_POSITIVE_DEFINITE, SINGULAR = 0, 1, 2, 3, 4


@jit
def _norm(v):  # pragma: no cover - compiled
    """Euclidean norm of the vector ``v``."""
    t = 0.0
    for i in range(v.shape[0]):
        t += v[i] * v[i]
    return math.sqrt(t)


@jit
def newton_iterations(
    nodes,
    bars,
    rest_length,
    axial_rigidity,
    hinges,
    rest_angle,
    hinge_rotational_stiffness,
    force_index,
    block_index,
    n_free,
    n_prescribed,
    first,
    free,
    u,
    f_target,
    rtol,
    atol,
    max_iterations,
    max_correction,
):  # pragma: no cover - compiled
    """The corrector of a displacement-controlled Newton step
    (``bar_hinge.solvers.newton._newton_step``) in one call: assembly into the free blocks,
    residual, acceptance test, Cholesky factorization within the envelope ``first`` and
    substitution, correction, until the step converges, diverges or needs numpy's LU.

    ``u`` (n_dofs,) [m], the predicted state, is updated in place.  ``f_target`` (n_dofs,)
    [N] is the external force of the step (``lam_new * f_ext_ref``); ``max_correction`` [m]
    the largest accepted correction norm (``10 * length_scale``).

    Returns ``(outcome, iteration, residual, f, out, L, factor_status)``: the internal force
    and the block output (``K_ff``, ``K_fp``, dump, as ``BarHingeStructure._force_and_blocks``
    lays it out) of the last iterate.  ``CONVERGED``: ``L`` is the envelope factor of the
    converged ``K_ff`` when ``factor_status`` is 0 (see :func:`envelope_cholesky`).
    ``DIVERGED``: a non-finite or too large correction, or ``max_iterations`` reached.
    ``NOT_FINITE``: ``u`` or ``f`` not finite at ``iteration``.  ``NOT_POSITIVE_DEFINITE``:
    ``K_ff`` of ``iteration`` (assembled, not converged) has no Cholesky factor: the caller
    continues that iteration with an LU solve.  ``SINGULAR``: the correction of
    ``iteration`` is not finite.
    """
    n = u.shape[0]
    nf = n_free
    size = nf * (nf + n_prescribed) + 1
    x = np.empty((n // 3, 3))
    r = np.empty(nf)
    b = np.empty((nf, 1))
    res = np.inf
    f = np.zeros(n)
    out = np.zeros(size)
    L = np.zeros((0, 0))
    scale_ext = _norm(f_target)
    for it in range(max_iterations + 1):
        _positions(nodes, u, x)
        f, out = assemble(
            x,
            bars,
            rest_length,
            axial_rigidity,
            hinges,
            rest_angle,
            hinge_rotational_stiffness,
            force_index,
            block_index,
            n,
            size,
        )
        if not _state_finite(u, f):
            return NOT_FINITE, it, np.nan, f, out, L, 2
        for i in range(nf):
            r[i] = f_target[free[i]] - f[free[i]]
        res = _norm(r)
        scale = max(_norm(f), scale_ext)
        Kff = out[: nf * nf].reshape((nf, nf))
        if res <= rtol * scale + atol:
            L, status = envelope_cholesky(Kff, first)
            return CONVERGED, it, res, f, out, L, status
        if it == max_iterations:
            break
        L, status = envelope_cholesky(Kff, first)
        if status != 0:
            return NOT_POSITIVE_DEFINITE, it, res, f, out, L, status
        for i in range(nf):
            b[i, 0] = r[i]
        du = envelope_solve(L, first, b)
        t = 0.0
        for i in range(nf):
            if not math.isfinite(du[i, 0]):
                return SINGULAR, it, res, f, out, L, status
            t += du[i, 0] * du[i, 0]
        if math.sqrt(t) > max_correction:
            return DIVERGED, it, res, f, out, L, status
        for i in range(nf):
            u[free[i]] += du[i, 0]
    return DIVERGED, max_iterations, res, f, out, L, 1


@jit
def _positions(nodes, u, x):  # pragma: no cover - compiled
    """``x = nodes + u`` [m], ``u`` (3 n_nodes,) by node, into ``x`` (n_nodes, 3)."""
    for a in range(u.shape[0] // 3):
        for c in range(3):
            x[a, c] = nodes[a, c] + u[3 * a + c]


@jit
def _state_finite(u, f):  # pragma: no cover - compiled
    """Whether every entry of ``u`` and ``f`` (of equal length) is finite."""
    finite = True
    for i in range(u.shape[0]):
        if not (math.isfinite(u[i]) and math.isfinite(f[i])):
            finite = False
    return finite
