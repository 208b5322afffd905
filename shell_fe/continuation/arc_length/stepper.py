"""The arc-length stepper: :func:`solve_arc_length`, its step and its corrector."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping

import numpy as np

from ...linalg.solve import SolverError
from .options import ArcLengthOptions, ArcLengthPath
from .parts import (
    _LDLT,
    _constraint_weights,
    _DisplacementDirection,
    _Failure,
    _LoadDirection,
)


def solve_arc_length(
    problem,
    options: ArcLengthOptions,
    probes: Mapping[str, Callable[[object], float]] | None = None,
    *,
    stop: Callable[[object, float], bool] | None = None,
    on_step: Callable[[int, float, object], None] | None = None,
    start: tuple | None = None,
    control: str = "load",
    stop_unstable: bool = False,
    on_state: Callable[[dict], None] | None = None,
    resume: tuple | None = None,
) -> ArcLengthPath:
    """Follow the equilibrium path of ``problem`` under ``lambda f_ext`` from ``w = 0``.

    Parameters
    ----------
    problem : shell_fe.problem.nonlinear.NonlinearShell
        With homogeneous supports; its state ``w`` is overwritten (the last state stays).
    options : ArcLengthOptions
    probes : dict, optional
        ``name -> f(problem)`` evaluated at every converged state.
    stop : callable, optional
        ``stop(problem, lam)`` after every converged step; the path ends when it is true
        (else after ``options.max_steps`` steps).
    on_step : callable, optional
        ``on_step(k, lam, problem)`` at the reference state and every converged step (every
        rank; it must not change the state).
    start : tuple, optional
        ``(lam_0, dw_prev, dlam_prev)``: continue a path from the current state of
        ``problem`` (in equilibrium, or nearly, under ``lam_0 f_ext``) with the previous
        increment ``dw_prev`` (the local array of ``problem.w``, owned and ghost entries)
        and ``dlam_prev`` for the secant predictor; its arc length is then
        ``options.arc_length``.  ``dw_prev = None``: the first step uses the tangent
        predictor (``lambda`` increasing).  Default: from ``w = 0``, ``lambda = 0``.
    control : {"load", "displacement"}
        ``"load"``: ``lambda`` scales the loads (homogeneous supports only).
        ``"displacement"``: ``lambda`` scales the prescribed values of the supports (the
        loads must be 0); the path may then snap back in the prescribed displacement.
        The response per unit ``lambda`` (``K dw_t = -K_fc g``, ``g`` the prescribed
        values at ``lambda = 1``) uses ``K_fc g`` by a forward difference of the internal
        forces (step ``1e-7 max(|w|_inf, |g|_inf) / |g|_inf``; one extra residual
        assembly per iteration, the residual itself is exact).
    stop_unstable : bool
        End the path at the first converged state whose tangent has a negative pivot
        (that state included; for branch switching, :mod:`shell_fe.continuation.branch_switching`).
    on_state : callable, optional
        ``on_state(state)`` after every converged step (after ``on_step`` and ``stop``), ``state`` a
        dict with what a continuation needs to repeat the rest of the path exactly:
        ``k``, ``lam``, ``dw`` (the last increment, local array), ``dlam``, ``dl`` (the
        arc length of the next step), ``r_ref``, ``cutbacks`` (so far), ``iterations``
        (of the step), ``negative_pivots`` (of the state).
    resume : tuple, optional
        ``(dl, r_ref)`` from such a state (with ``start=(lam, dw, dlam)``): the next arc
        length and the residual scale, so that the continued path is the one the
        uninterrupted run would have followed.

    Raises
    ------
    ValueError
        If a support prescribes a nonzero value.
    shell_fe.SolverError
        If a step fails with the smallest arc length (message: step, iteration, residual,
        load factor, reason); its attribute ``partial`` is the :class:`ArcLengthPath` of
        the states converged before.
    """
    from petsc4py import PETSc

    if control not in ("load", "displacement"):
        raise ValueError(f"control must be 'load' or 'displacement', got {control!r}")
    nonzero = [item[1] for item in problem.prescribed if float(item[1].value) != 0.0]
    if control == "load" and nonzero:
        raise ValueError(
            "solve_arc_length(control='load') needs homogeneous supports; a Fix "
            f"prescribes {nonzero[0].value}"
        )
    if control == "displacement" and not nonzero:
        raise ValueError("solve_arc_length(control='displacement') needs a prescribed value")
    probes = dict(probes or {})
    t0 = time.perf_counter()
    comm = problem.shell_mesh.mesh.comm
    verbose = options.verbose and comm.rank == 0
    ldl = _LDLT(comm)
    w = problem.w.x.petsc_vec
    if start is None:
        w.set(0.0)
        problem.w.x.scatter_forward()
    mask, n_u = _constraint_weights(problem, options.rotation_scale)
    if control == "load":
        f_norm = problem.f_ext.norm()
        if not f_norm > 0:
            ldl.destroy()
            mask.destroy()
            raise ValueError("solve_arc_length(control='load') needs a nonzero load")
        direction = _LoadDirection(problem)
    else:
        if problem.f_ext.norm() > 0:
            ldl.destroy()
            mask.destroy()
            raise ValueError("solve_arc_length(control='displacement') needs zero loads")
        direction = _DisplacementDirection(problem)
    inf = PETSc.NormType.NORM_INFINITY
    dw_t, dw_r, Dw, tmp = (w.duplicate() for _ in range(4))
    w_n = w.copy()
    Dw_prev = None
    dlam_prev = 0.0
    lam_n = 0.0
    if start is not None:
        lam_n, dw0, dlam_prev = float(start[0]), start[1], float(start[2])
        if dw0 is not None:
            Dw_prev = w.duplicate()
            with Dw_prev.localForm() as loc:
                loc.array[:] = np.asarray(dw0)[: len(loc.array)]

    def udot(a, b) -> float:
        tmp.pointwiseMult(a, mask)
        return float(tmp.dot(b)) / n_u

    lams, its, res, negs, arcs = [lam_n], [0], [0.0], [], [0.0]

    def _path(lams, pr, its, res, negs, arcs, cutbacks) -> ArcLengthPath:
        n = len(lams)
        return ArcLengthPath(
            load_factor=np.array(lams),
            probes={k: np.array(v[:n]) for k, v in pr.items()},
            iterations=np.array(its[:n], dtype=int),
            residuals=np.array(res[:n]),
            negative_pivots=np.array(negs[:n], dtype=int),
            arc_lengths=np.array(arcs[:n]),
            cutbacks=cutbacks,
            n_dofs=problem.n_dofs,
            runtime=time.perf_counter() - t0,
        )

    pr = {k: [f(problem)] for k, f in probes.items()}
    if on_step is not None:
        on_step(0, lam_n, problem)
    dl0 = options.arc_length
    dl = dl0
    dl_min = dl0 / 2**options.max_cutbacks
    r_ref = 0.0
    if resume is not None:
        dl, r_ref = float(resume[0]), float(resume[1])
    cutbacks = 0
    try:
        neg_n = ldl.factor(problem.tangent())  # at the reference state
        negs.append(neg_n)
        for k in range(1, options.max_steps + 1):
            spent = attempts = 0
            factored = True  # ldl holds the tangent at the converged state
            while True:
                try:
                    n_it, rnorm, lam, r_ref = _step(
                        problem, ldl, options, lam_n, dl, Dw_prev, dlam_prev, factored,
                        w_n, dw_t, dw_r, Dw, udot, direction, r_ref, inf, verbose,
                    )  # fmt: skip
                    spent += n_it
                    break
                except _Failure as exc:
                    spent += exc.iteration
                    cutbacks += 1
                    w_n.copy(w)  # restore the last converged state
                    problem.w.x.scatter_forward()
                    if verbose:
                        print(f"  step {k}: {exc.reason}; arc length {dl:.4g} halved", flush=True)
                    dl *= 0.5
                    factored = False
                    attempts += 1
                    out_of_attempts = (
                        options.max_attempts is not None and attempts >= options.max_attempts
                    )
                    if dl < dl_min * (1 - 1e-12) or out_of_attempts:
                        limit = (
                            f"after {attempts} attempts, the last with arc length {2 * dl:.3g}"
                            if out_of_attempts and not dl < dl_min * (1 - 1e-12)
                            else f"with the smallest arc length {2 * dl:.3g} "
                            f"({options.max_cutbacks} halvings of {dl0:.3g})"
                        )
                        err = SolverError(
                            f"arc length: step {k} failed {limit}: "
                            f"{exc.reason} at iteration {exc.iteration}, residual "
                            f"{exc.residual:.3e}, last converged load factor {lam_n:.6g}"
                        )
                        # the converged part of the path, for callers that report it
                        err.partial = _path(lams, pr, its, res, negs, arcs, cutbacks)
                        raise err from None
            # converged: Dw = w - w_n
            w.copy(Dw)
            Dw.axpy(-1.0, w_n)
            if Dw_prev is None:
                Dw_prev = Dw.duplicate()
            Dw.copy(Dw_prev)
            w.copy(w_n)
            dlam_prev = lam - lam_n
            try:
                neg_n = ldl.factor(problem.tangent())
            except _Failure as exc:
                raise SolverError(
                    f"arc length: step {k}: tangent at the converged state "
                    f"(load factor {lam:.6g}): {exc.reason}"
                ) from None
            lam_n = lam
            lams.append(lam)
            its.append(spent)
            res.append(rnorm)
            negs.append(neg_n)
            arcs.append(dl)
            for key, f in probes.items():
                pr[key].append(f(problem))
            if verbose:
                shown = ", ".join(f"{key} {v[-1]:.6g}" for key, v in pr.items())
                print(
                    f"step {k}: lambda {lam:.6g}, arc {dl:.4g}, {spent} iterations, "
                    f"{neg_n} negative pivots{', ' if shown else ''}{shown}",
                    flush=True,
                )
            if on_step is not None:
                on_step(k, lam, problem)
            dl_next = min(
                dl * min(2.0, math.sqrt(options.desired_iterations / max(spent, 1))),
                options.max_arc_factor * dl0,
            )
            stopping = stop is not None and stop(problem, lam)
            if on_state is not None:
                with Dw_prev.localForm() as loc:
                    dw_local = loc.array.copy()
                on_state(
                    {
                        "k": k,
                        "lam": lam,
                        "dw": dw_local,
                        "dlam": dlam_prev,
                        "dl": dl_next,
                        "r_ref": r_ref,
                        "cutbacks": cutbacks,
                        "iterations": spent,
                        "negative_pivots": neg_n,
                    }
                )
            if stopping:
                break
            if stop_unstable and neg_n > 0:
                break
            dl = dl_next
    finally:
        for v in (dw_t, dw_r, Dw, tmp, w_n, mask):
            v.destroy()
        direction.destroy()
        if Dw_prev is not None:
            Dw_prev.destroy()
        ldl.destroy()
    return _path(lams, pr, its, res, negs, arcs, cutbacks)


def _step(
    problem, ldl, options, lam_n, dl, Dw_prev, dlam_prev, factored, w_n, dw_t, dw_r, Dw,
    udot, direction, r_ref, inf, verbose,
):  # fmt: skip
    """One arc-length step from the converged state ``(w_n, lam_n)``; returns
    ``(iterations, |R|, lambda, R_ref)`` with the new state in ``problem.w``."""
    w = problem.w.x.petsc_vec
    if options.predictor == "secant" and Dw_prev is not None:
        pp = udot(Dw_prev, Dw_prev)
        if not pp > 0:
            raise _Failure("zero previous increment")
        scale_prev = dl / math.sqrt(pp)
        Dw.set(0.0)
        Dw.axpy(scale_prev, Dw_prev)
        dlam = scale_prev * dlam_prev
    else:
        # tangent predictor at the converged state
        if not factored:
            ldl.factor(problem.tangent())
        ldl.solve(direction(), dw_t)
        tt = udot(dw_t, dw_t)
        if not (math.isfinite(tt) and tt > 0):
            raise _Failure("predictor without translation")
        sign = 1.0
        if Dw_prev is not None and udot(dw_t, Dw_prev) < 0:
            sign = -1.0
        dlam = sign * dl / math.sqrt(tt)
        Dw.set(0.0)
        Dw.axpy(dlam, dw_t)
    lam = lam_n + dlam
    w_n.copy(w)
    w.axpy(1.0, Dw)
    problem.w.x.scatter_forward()
    b = problem.residual(lam)
    rnorm = b.norm()
    r_ref = max(r_ref, rnorm)
    try:
        return _corrector(problem, ldl, options, lam, dl, b, rnorm, w, dw_t, dw_r, Dw, udot,
                          direction, r_ref, inf, verbose)  # fmt: skip
    finally:
        b.destroy()


def _corrector(problem, ldl, options, lam, dl, b, rnorm, w, dw_t, dw_r, Dw, udot, direction,
               r_ref, inf, verbose):  # fmt: skip
    """Corrector iterations from the predicted state; ``b`` is its residual (reused)."""
    rprev = np.inf
    for it in range(1, options.max_iterations + 1):
        if not math.isfinite(rnorm):
            raise _Failure("non-finite residual", it, rnorm)
        q = direction()
        scale = max(abs(lam) * direction.norm, r_ref)
        if it >= 3 and rnorm > max(options.divergence_factor * scale, rprev):
            raise _Failure("divergence", it, rnorm)
        rprev = rnorm
        A = problem.tangent()
        ldl.factor(A)
        b.scale(-1.0)
        ldl.solve(b, dw_r)
        ldl.solve(q, dw_t)
        # quadratic constraint |Dw + dw_r + dlam dw_t|_u = dl
        a1 = udot(dw_t, dw_t)
        Dw.axpy(1.0, dw_r)  # Dw + dw_r
        a2 = 2.0 * udot(Dw, dw_t)
        a3 = udot(Dw, Dw) - dl * dl
        disc = a2 * a2 - 4.0 * a1 * a3
        if not math.isfinite(disc):
            raise _Failure("non-finite arc-length constraint", it, rnorm)
        # no real root: the closest point of the constraint (later iterations restore it)
        sq = math.sqrt(max(disc, 0.0))
        roots = ((-a2 + sq) / (2 * a1), (-a2 - sq) / (2 * a1))
        old = Dw.copy()
        old.axpy(-1.0, dw_r)  # the increment before this correction
        d_old_old = udot(old, old)
        best = None
        for root in roots:
            # cos of the angle between the new and the old increment
            c = udot(Dw, old) + root * udot(dw_t, old)
            if best is None or c > best[0]:
                best = (c, root)
        old.destroy()
        dlam_it = best[1] if d_old_old > 0 else roots[0]
        Dw.axpy(dlam_it, dw_t)
        lam += dlam_it
        # increment of this iteration: dw_r + dlam_it dw_t
        dw_r.axpy(dlam_it, dw_t)
        w.axpy(1.0, dw_r)
        problem.w.x.scatter_forward()
        dnorm = dw_r.norm(inf)
        wnorm = w.norm(inf)
        rb = problem.residual(lam)
        rb.copy(b)
        rb.destroy()
        rnew = rnorm = b.norm()
        if verbose:
            print(
                f"  lambda {lam:.6g} it {it}: |R| {rnew:.3e} (scale {scale:.3e}) "
                f"|dw| {dnorm:.3e} |w| {wnorm:.3e}",
                flush=True,
            )
        if not (math.isfinite(rnew) and math.isfinite(dnorm) and math.isfinite(lam)):
            raise _Failure("non-finite state", it, rnew)
        scale = max(abs(lam) * direction.norm, r_ref)
        if rnew <= options.residual_rtol * scale and dnorm <= options.increment_rtol * max(
            wnorm, 1e-300
        ):
            return it, rnew, lam, r_ref
    raise _Failure("no convergence", options.max_iterations, rnorm)
