"""The modified generalized displacement control method (Yang & Shieh 1990; Leon et al. 2011).

An arc-length type scheme under a proportional load ``lam * bc.load``: the load factor of each
step is scaled by the generalized stiffness parameter so that the steps stay about as long in
displacement, and changes sign after a limit point, so that :func:`solve_mgdc` follows limit
points and snap-through.  Each iteration solves the tangent for two right-hand sides at once
(the reference load and the out-of-balance force).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..structure import BarHingeStructure
from .conditions import BoundaryConditions
from .errors import ConvergenceError, _check_finite
from .path import PathResult
from .residual import _default_atol, _norm
from .system import _System

__all__ = ["solve_mgdc"]


def solve_mgdc(
    structure: BarHingeStructure,
    bc: BoundaryConditions,
    initial_load_factor: float,
    *,
    stop: Callable[[np.ndarray, float], bool],
    max_steps: int = 500,
    rtol: float = 1e-9,
    atol: float | None = None,
    max_iterations: int = 30,
    min_scale: float = 1.0 / 64.0,
    u0: np.ndarray | None = None,
) -> PathResult:
    """Modified generalized displacement control under the proportional load ``lam * bc.load``.

    Parameters
    ----------
    initial_load_factor : float
        Load factor increment of the first step; later steps scale it by the
        generalized stiffness parameter so that they stay about as long in
        displacement, and change sign after a limit point.
    stop : callable ``(u, lam) -> bool``
        Called after each converged step; the path ends when it returns True.
    max_steps : int
        The solver raises :class:`ConvergenceError` if ``stop`` has not fired by then.
    min_scale : float
        A step that does not converge is retried with half the increment, down to
        ``min_scale`` times the nominal one.
    """
    if bc.load is None or not np.any(bc.load):
        raise ValueError("solve_mgdc needs a nonzero reference load (bc.load)")
    if len(bc.prescribed) and np.any(bc.prescribed_values):
        raise ValueError("solve_mgdc supports fixed supports only, not prescribed values")
    atol = _default_atol(structure) if atol is None else atol
    n = structure.n_dofs
    free = bc.free(n)
    system = _System(structure, free, bc.prescribed)
    F = np.asarray(bc.load, dtype=float)[free]
    u = np.zeros(n) if u0 is None else np.array(u0, dtype=float)
    lam = 0.0
    f, K = system.assemble(u)
    out_lam, out_u, out_f, out_it, out_res = [0.0], [u.copy()], [f.copy()], [0], [0.0]
    length_scale = max(np.abs(structure.nodes).max(), 1e-12)
    sign = 1.0
    gsp_num = None  # du_I of the first step, squared
    du_I_prev = None
    for step in range(1, max_steps + 1):
        scale = 1.0
        while True:
            ok, data = _mgdc_step(
                system,
                u,
                lam,
                f,
                K,
                F,
                free,
                initial_load_factor,
                scale,
                sign,
                gsp_num,
                du_I_prev,
                rtol,
                atol,
                max_iterations,
                step,
                length_scale,
            )
            if ok:
                break
            scale *= 0.5
            if scale < min_scale:
                raise ConvergenceError(
                    "generalized displacement control did not converge",
                    step=step,
                    iteration=data["iterations"],
                    residual=data["residual"],
                    load_factor=lam,
                )
        u, lam, f, K = data["u"], data["lam"], data["f"], data["K"]
        sign, du_I_prev = data["sign"], data["du_I"]
        if gsp_num is None:
            gsp_num = data["gsp_num"]
        out_lam.append(lam)
        out_u.append(u.copy())
        out_f.append(f.copy())
        out_it.append(data["iterations"])
        out_res.append(data["residual"])
        if stop(u, lam):
            return PathResult(
                np.array(out_lam),
                np.array(out_u),
                np.array(out_f),
                np.array(out_it),
                np.array(out_res),
            )
    raise ConvergenceError(
        f"path did not reach its end within max_steps = {max_steps}",
        step=max_steps,
        iteration=0,
        residual=0.0,
        load_factor=lam,
    )


def _mgdc_step(
    system,
    u,
    lam,
    f,
    K,
    F,
    free,
    dlam0,
    scale,
    sign,
    gsp_num,
    du_I_prev,
    rtol,
    atol,
    max_iterations,
    step,
    length_scale,
):
    """One step from the converged state ``u`` [m], ``lam``, ``f`` [N], ``K``: returns
    ``(converged, data)``.

    The load increment is ``dlam0 * scale`` in the first step (``gsp_num`` None), later
    ``sign * dlam0 * scale * sqrt(|GSP|)``, the sign flipped where ``du_I`` (the response to
    the reference load ``F`` [N] on the free DOFs) turns against ``du_I_prev``.  ``data``
    holds the new ``u``, ``lam``, ``f``, ``K``, ``sign``, ``du_I`` of the predictor,
    ``gsp_num``, ``iterations`` and ``residual`` [N] (only the last two when not converged).
    """
    u = u.copy()
    res = np.inf
    r = lam * F - f[free]
    # both right-hand sides in one solve: du_I for the reference load, du_II for r
    both = system.solve(K, np.column_stack([F, r]), step, 1, 0.0, lam)
    du_I = both[:, 0]
    if gsp_num is None:
        gsp_num_here = float(du_I @ du_I)
        dl = dlam0 * scale
    else:
        gsp_num_here = gsp_num
        sign = sign * np.sign(du_I_prev @ du_I) if du_I_prev is not None else sign
        gsp = gsp_num / float(du_I @ du_I)
        dl = sign * dlam0 * scale * np.sqrt(abs(gsp))
    du_first = du_I.copy()
    du_II = both[:, 1]
    du = dl * du_I + du_II
    u[free] += du
    lam_new = lam + dl
    for it in range(1, max_iterations + 1):
        f_new, K_new = system.assemble(u)
        _check_finite(u, f_new, step, it, lam)
        r = lam_new * F - f_new[free]
        res = _norm(r)
        scale_f = max(_norm(f_new), abs(lam_new) * _norm(F))
        if res <= rtol * scale_f + atol:
            return True, {
                "u": u,
                "lam": lam_new,
                "f": f_new,
                "K": K_new,
                "sign": sign,
                "du_I": du_first,
                "gsp_num": gsp_num_here,
                "iterations": it,
                "residual": res,
            }
        both = system.solve(K_new, np.column_stack([F, r]), step, it, res, lam)
        du_I, du_II = both[:, 0], both[:, 1]
        denom = float(du_first @ du_I)
        if denom == 0.0 or not np.isfinite(denom):
            break
        dl = -float(du_first @ du_II) / denom
        du = dl * du_I + du_II
        if not np.all(np.isfinite(du)) or _norm(du) > 10.0 * length_scale:
            break
        u[free] += du
        lam_new += dl
    return False, {"iterations": max_iterations, "residual": res}
