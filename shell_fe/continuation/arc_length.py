"""Path following through limit points: Crisfield's cylindrical arc-length method.

For a :class:`shell_fe.problem.nonlinear.NonlinearShell` whose ``lambda`` scales either its loads
(``control="load"``, homogeneous supports) or its prescribed values (``control=
"displacement"``, no loads).  Plain stepping in ``lambda`` is
:meth:`NonlinearShell.solve_path`; this module is for the paths with a limit point in
``lambda``: the hinged cylindrical roof (:mod:`shell_fe.verification.snap`) and the Kresling
snap, whose displacement-controlled path turns back in ``u``
(:mod:`shell_fe.kresling.snap`).  ``nonlinear.py`` is used through its public methods
(``residual``, ``tangent``, ``internal_force``, ``reactions``, the fields ``w``, ``V``,
``f_ext``, ``prescribed``) and not modified.

Method (Crisfield 1981, cylindrical arc length; the constraint on the translation dofs only,
so that rotations [rad] and displacements do not mix in one norm):

* unknowns: the state ``w`` and the load factor ``lambda``; constraint per step
  ``|Delta u|_rms = Delta l``, ``Delta u`` the translation part of the step increment and
  ``|.|_rms`` the root mean square over the translation dofs (so that ``Delta l`` is a
  length comparable with the nodal displacements, independent of the mesh);
* predictor: the secant one by default (the last converged increment scaled to the new
  arc length; it carries the path through limit points and snap-backs, and it is far
  closer than the tangent one where the tangent has a soft near-mechanism, as the Kresling
  module has); on the first step, or with ``predictor="tangent"``, ``K dw_t = f_ext`` at
  the last converged state, ``Delta lambda = s Delta l / |dw_t|`` with the sign ``s`` of
  ``dw_t . Delta w_prev`` (``+1`` on the first step);
* corrector: ``K dw_r = -R``, ``K dw_t = f_ext`` with the current tangent, ``delta lambda``
  the root of the quadratic constraint that keeps the new increment closest in direction to
  the old one (largest ``Delta w_new . Delta w_old``); a negative discriminant fails the step;
* convergence (both): ``|R|_2 <= residual_rtol max(|lambda f_ext|_2, R_ref)`` on the free
  dofs (``R_ref`` the largest residual of the first corrector of any step) and
  ``|dw|_inf <= increment_rtol |w|_inf``; a step fails on no convergence in
  ``max_iterations``, a residual growing ``divergence_factor`` above ``R_ref`` from the
  third iteration on, a non-finite value or a failed/singular factorization;
* step control: a failed step is retried with half the arc length (down to
  ``Delta l_0 / 2^max_cutbacks``, or ``max_attempts`` attempts of the step, then
  :class:`shell_fe.SolverError` with the step, the iteration, the residual and the load
  factor); after a converged step
  ``Delta l <- Delta l min(2, sqrt(desired_iterations / iterations))``, capped at
  ``max_arc_factor Delta l_0``;
* factorization: MUMPS LDL^T (PETSc Cholesky, ``SYM = 2``, ``ICNTL(13) = 1`` exact
  inertia, ``ICNTL(24) = 1`` null pivots) of :meth:`NonlinearShell.tangent`; the number of
  negative pivots (``INFOG(12)``) of the tangent at every converged state is recorded (it
  is the predictor factorization of the next step, so it costs nothing extra): under load
  control it changes by one at every limit point and bifurcation.

Supports: the Dirichlet values are carried by the state ``w`` (0 from
:meth:`NonlinearShell.create`; under displacement control ``lambda`` times the prescribed
values, updated with the increments, whose prescribed rows are exactly ``dlambda g``);
``control="load"`` refuses a nonzero prescribed value and ``"displacement"`` a nonzero load.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ..linalg.solve import SolverError

__all__ = ["ArcLengthOptions", "ArcLengthPath", "solve_arc_length"]


@dataclass(frozen=True)
class ArcLengthOptions:
    """Step control and tolerances of :func:`solve_arc_length`.

    Attributes
    ----------
    arc_length : float
        Initial arc length ``Delta l_0`` (RMS of the translation increment over the
        translation dofs, in the length unit of the mesh).
    max_steps : int
        Largest number of converged steps.
    max_arc_factor : float
        The arc length never exceeds ``max_arc_factor Delta l_0``.
    max_cutbacks : int
        Halvings of ``Delta l`` below ``Delta l_0`` before a step is given up.
    max_attempts : int or None
        Failed attempts of one step (each with half the arc length of the one before)
        after which the step is given up, whatever its arc length (None: only
        ``max_cutbacks`` ends it).  For a caller that has another way on, such as the
        branch switching of the Kresling snap: a step the corrector cannot make at 1/4 of
        its arc length seldom converges at 1/1000 of it (``docs/shell_fe_snap.md``).
    desired_iterations : int
        Iterations per step the step control aims at.
    max_iterations : int
    residual_rtol, increment_rtol : float
    divergence_factor : float
    rotation_scale : float
        Length ``l_r`` that weights the rotation increments in the constraint
        (``|Delta u|^2 + l_r^2 |Delta theta|^2``); 0 (default): translations only.
    predictor : {"secant", "tangent"}
        ``"secant"`` (default): from the second step on, the last converged increment
        ``(Delta w, Delta lambda)`` scaled to the new arc length; ``"tangent"``: the
        tangent predictor with the sign rule below, every step (the first step always).
    verbose : bool
    """

    arc_length: float
    max_steps: int = 200
    max_arc_factor: float = 4.0
    max_cutbacks: int = 10
    max_attempts: int | None = None
    desired_iterations: int = 5
    max_iterations: int = 25
    residual_rtol: float = 1e-8
    increment_rtol: float = 1e-8
    divergence_factor: float = 1e3
    rotation_scale: float = 0.0
    predictor: str = "secant"
    verbose: bool = False

    def __post_init__(self) -> None:
        if self.predictor not in ("secant", "tangent"):
            raise ValueError(f"predictor must be 'secant' or 'tangent', got {self.predictor!r}")
        if not (math.isfinite(self.rotation_scale) and self.rotation_scale >= 0):
            raise ValueError(f"rotation_scale must be >= 0, got {self.rotation_scale}")
        if not (math.isfinite(self.arc_length) and self.arc_length > 0):
            raise ValueError(f"arc_length must be > 0, got {self.arc_length}")
        if not (isinstance(self.max_steps, int) and 1 <= self.max_steps <= 100_000):
            raise ValueError(f"max_steps must be an integer in [1, 100000], got {self.max_steps}")
        if not self.max_arc_factor >= 1:
            raise ValueError(f"max_arc_factor must be >= 1, got {self.max_arc_factor}")
        if not (0 <= self.max_cutbacks <= 30):
            raise ValueError(f"max_cutbacks must be in [0, 30], got {self.max_cutbacks}")
        if self.max_attempts is not None and not (
            isinstance(self.max_attempts, int) and 1 <= self.max_attempts <= 31
        ):
            raise ValueError(
                f"max_attempts must be None or an integer in [1, 31], got {self.max_attempts!r}"
            )
        if not (1 <= self.desired_iterations <= self.max_iterations):
            raise ValueError(
                "desired_iterations must be in [1, max_iterations], got "
                f"{self.desired_iterations} (max_iterations {self.max_iterations})"
            )
        if not (0 < self.residual_rtol < 1 and 0 < self.increment_rtol < 1):
            raise ValueError("residual_rtol and increment_rtol must be in (0, 1)")


@dataclass(frozen=True, eq=False)
class ArcLengthPath:
    """Converged states of an arc-length path (index 0: the reference state).

    Attributes
    ----------
    load_factor : (n + 1,) array
    probes : dict
        ``name -> (n + 1,) array`` of the probe values at every state.
    iterations : (n + 1,) int array
        Corrector iterations of the step (failed attempts included).
    residuals : (n + 1,) array
        Final residual norm of each step.
    negative_pivots : (n + 1,) int array
        Negative pivots of the tangent (load control) at each converged state.
    arc_lengths : (n + 1,) array
        Arc length of each step (0 first).
    cutbacks : int
    n_dofs : int
    runtime : float
        Wall time [s].
    """

    load_factor: np.ndarray
    probes: dict
    iterations: np.ndarray
    residuals: np.ndarray
    negative_pivots: np.ndarray
    arc_lengths: np.ndarray
    cutbacks: int
    n_dofs: int
    runtime: float


class _Failure(Exception):
    def __init__(self, reason: str, iteration: int = 0, residual: float = float("nan")):
        super().__init__(reason)
        self.reason, self.iteration, self.residual = reason, iteration, residual


class _LoadDirection:
    """The right-hand side of the response per unit ``lambda`` under load control."""

    def __init__(self, problem) -> None:
        self.f = problem.f_ext
        self.norm = float(self.f.norm())

    def __call__(self):
        return self.f

    def destroy(self) -> None:
        pass


class _DisplacementDirection:
    """``-K_fc g`` on the free rows (forward difference) and ``g`` on the prescribed rows."""

    def __init__(self, problem) -> None:
        self.problem = problem
        self.g = problem.w.x.petsc_vec.duplicate()
        self.g.set(0.0)
        arr = self.g.getArray()
        n_owned = len(arr)
        for item in problem.prescribed:
            p = item[2]
            dofs = np.asarray(p.dofs)
            arr[dofs[dofs < n_owned]] = float(p.value)
        self.g.setArray(arr)
        self.q = self.g.duplicate()
        self.free = self.g.duplicate()  # 1 on the free rows
        self.free.setArray((arr == 0).astype(float))
        for item in problem.prescribed:  # prescribed zeros are not free either
            dofs = np.asarray(item[2].dofs)
            fa = self.free.getArray()
            fa[dofs[dofs < n_owned]] = 0.0
            self.free.setArray(fa)
        self.g_inf = float(self.g.norm(_inf()))
        self.norm = 0.0

    def __call__(self):
        prob = self.problem
        w = prob.w.x.petsc_vec
        eps = 1e-7 * max(float(w.norm(_inf())), self.g_inf) / self.g_inf
        b0 = prob.internal_force()
        w.axpy(eps, self.g)
        prob.w.x.scatter_forward()
        b1 = prob.internal_force()
        w.axpy(-eps, self.g)
        prob.w.x.scatter_forward()
        b1.axpy(-1.0, b0)
        b1.scale(-1.0 / eps)
        self.q.pointwiseMult(b1, self.free)
        self.norm = float(self.q.norm())
        self.q.axpy(1.0, self.g)  # the prescribed rows: g (unit diagonal there)
        for v in (b0, b1):
            v.destroy()
        return self.q

    def destroy(self) -> None:
        for v in (self.g, self.q, self.free):
            v.destroy()


def _inf():
    from petsc4py import PETSc

    return PETSc.NormType.NORM_INFINITY


class _LDLT:
    """MUMPS LDL^T of the tangent with its inertia (own KSP, settings of ``nonlinear``)."""

    def __init__(self, comm) -> None:
        from ..problem.nonlinear import ldlt_solver

        self.ksp = ldlt_solver(comm)

    def factor(self, A) -> int:
        from ..problem.nonlinear import factor_with_inertia

        negative, why = factor_with_inertia(self.ksp, A)
        if why is not None:
            raise _Failure(why)
        return negative

    def solve(self, b, x) -> None:
        self.ksp.solve(b, x)
        if self.ksp.getConvergedReason() < 0:
            raise _Failure("linear solve failed")

    def destroy(self) -> None:
        from petsc4py import PETSc

        comm = self.ksp.getComm()
        self.ksp.destroy()
        PETSc.garbage_cleanup(comm)  # its factor, deferred in parallel (branch_switching)


def _constraint_weights(problem, rotation_scale: float):
    """A Vec with 1 on the owned translation dofs, ``rotation_scale^2`` on the rotation
    dofs, and the number of translation (and, if weighted, rotation) dofs."""
    V = problem.V
    n_owned = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
    m = problem.w.x.petsc_vec.duplicate()
    m.set(0.0)
    arr = m.getArray()
    for sub, weight in ((0, 1.0), (1, rotation_scale**2)):
        _, parent = V.sub(sub).collapse()
        parent = np.asarray(parent, dtype=np.int64).ravel()
        arr[parent[parent < n_owned]] = weight
    m.setArray(arr)
    count = m.duplicate()
    count.setArray((arr > 0).astype(float))
    n = count.sum()
    count.destroy()
    return m, n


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
