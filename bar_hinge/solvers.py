"""Nonlinear static solvers for bar-hinge structures.

* :func:`solve_displacement_control` - Newton-Raphson with prescribed
  displacements applied in adaptive load steps.
* :func:`solve_mgdc` - the modified generalized displacement control method
  (Yang & Shieh 1990; Leon et al. 2011), an arc-length type scheme that follows
  limit points and snap-through under a proportional load.

Both raise :class:`ConvergenceError` with the step, iteration and residual when
they fail, and never return a state with NaN or inf.

Linear solves (docs/performance.md)
    Below ``DENSE_LIMIT`` free DOFs the tangent is assembled straight into its dense
    free-free and free-prescribed blocks (scatter indices built once per structure and
    boundary conditions) and solved with LAPACK: numpy's (``numpy.linalg.solve``, and
    ``numpy.linalg.cholesky`` for the stability record; no scipy import) when numpy's BLAS
    is declared single-threaded (``OPENBLAS_NUM_THREADS=1`` when this module is imported, as
    the command line, the sweep and the tests do), else scipy's Cholesky (``potrf``/
    ``potrs``, LU where the block is not positive definite) called directly and imported at
    the first solve; :func:`dense_lapack` chooses explicitly.  The factorization at a
    converged state serves both its stability record and the next predictor; MGDC solves
    its two right-hand sides at once.  With the compiled element kernel
    (:func:`bar_hinge.structure.element_kernel`), a displacement-control path runs the
    corrector of each Newton step as one compiled call
    (:func:`bar_hinge._compiled.newton_iterations`: assembly into the free blocks, residual,
    the same acceptance test, a compiled Cholesky factorization within the envelope of
    ``K_ff`` and its substitution, the same correction checks), and hands an iteration whose
    ``K_ff`` is not positive definite, and the rest of that step, back to the Python loop and
    the LU solve of the dense LAPACK in use; the factor of the converged state serves its
    stability record and the next predictor.  Above
    ``DENSE_LIMIT`` the tangent is assembled sparse and solved with SuperLU.  A singular
    free-free block raises :class:`ConvergenceError`.  The Newton and MGDC iterations
    themselves (predictors, corrections, acceptance tests) are those of the first version:
    the results agree with it to round-off (tests/bar_hinge/test_results_unchanged.py).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from .structure import BarHingeStructure, _compiled_module, kernel_in_use

__all__ = [
    "BoundaryConditions",
    "ConvergenceError",
    "PathResult",
    "dense_lapack",
    "load_dense_lapack",
    "solve_displacement_control",
    "solve_mgdc",
]

DENSE_LIMIT = 1500

#: Outcomes of the compiled corrector, as ``bar_hinge._compiled`` numbers them (not imported
#: from there: that would import numba; a test checks that they agree).
_CONVERGED, _DIVERGED, _NOT_FINITE, _NOT_POSITIVE_DEFINITE, _SINGULAR = 0, 1, 2, 3, 4


class ConvergenceError(RuntimeError):
    """A nonlinear solve did not converge.

    Attributes
    ----------
    step : int
        Load step that failed (1-based).
    iteration : int
        Iterations done in that step.
    residual : float
        Norm of the out-of-balance force at the last iterate [N].
    load_factor : float
        Load factor reached by the last converged step.
    """

    def __init__(
        self, message: str, *, step: int, iteration: int, residual: float, load_factor: float
    ) -> None:
        super().__init__(
            f"{message} (step {step}, iteration {iteration}, residual {residual:.3e} N, "
            f"last converged load factor {load_factor:.6g})"
        )
        self.step = step
        self.iteration = iteration
        self.residual = residual
        self.load_factor = load_factor


def _sorted_unique(a: np.ndarray) -> np.ndarray:
    """``numpy.unique`` of a 1-D integer array (whose first call imports numpy.ma, 20-30 ms)."""
    a = np.sort(a.ravel())
    keep = np.ones(len(a), dtype=bool)
    keep[1:] = a[1:] != a[:-1]
    return a[keep]


@dataclass(frozen=True)
class BoundaryConditions:
    """Supports, prescribed displacements and loads, all by global DOF index.

    Parameters
    ----------
    fixed : int array
        DOFs held at zero displacement.
    prescribed : int array
        DOFs with prescribed displacement ``load_factor * prescribed_values``.
    prescribed_values : float array
        Reference displacement of each prescribed DOF [m].
    load : (n_dofs,) float array, optional
        Reference load vector [N], applied as ``load_factor * load``.
    """

    fixed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    prescribed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    prescribed_values: np.ndarray = field(default_factory=lambda: np.zeros(0))
    load: np.ndarray | None = None

    def __post_init__(self) -> None:
        fixed = _sorted_unique(np.asarray(self.fixed, dtype=np.int64))
        pres = np.asarray(self.prescribed, dtype=np.int64).ravel()
        vals = np.broadcast_to(np.asarray(self.prescribed_values, dtype=float), pres.shape).copy()
        if len(_sorted_unique(pres)) != len(pres):
            raise ValueError("prescribed DOFs must be unique")
        if len(_sorted_unique(np.concatenate([fixed, pres]))) != len(fixed) + len(pres):
            raise ValueError("a DOF cannot be both fixed and prescribed")
        object.__setattr__(self, "fixed", fixed)
        object.__setattr__(self, "prescribed", pres)
        object.__setattr__(self, "prescribed_values", vals)

    def constrained(self) -> np.ndarray:
        return np.concatenate([self.fixed, self.prescribed])

    def free(self, n_dofs: int) -> np.ndarray:
        mask = np.ones(n_dofs, dtype=bool)
        mask[self.constrained()] = False
        return np.flatnonzero(mask)


@dataclass(frozen=True)
class PathResult:
    """An equilibrium path.

    Attributes
    ----------
    load_factor : (n_steps + 1,) array
        Load factor of each converged state (the first is the reference state, 0).
    displacements : (n_steps + 1, n_dofs) array
        Displacements [m] at each converged state.
    reactions : (n_steps + 1, n_dofs) array
        Internal force ``f_int`` [N]; on constrained DOFs this is the support reaction.
    iterations : (n_steps + 1,) int array
        Newton iterations of each step (summed over its sub-steps when a step was cut).
    residuals : (n_steps + 1,) array
        Final out-of-balance norm of each step [N].
    positive_definite : (n_steps + 1,) object array or None
        Whether the tangent on the free DOFs is positive definite at each converged state
        (a stable equilibrium); None where unknown (sparse solver) or not recorded.
    """

    load_factor: np.ndarray
    displacements: np.ndarray
    reactions: np.ndarray
    iterations: np.ndarray
    residuals: np.ndarray
    positive_definite: np.ndarray | None = None

    @property
    def n_steps(self) -> int:
        return len(self.load_factor) - 1

    @property
    def total_iterations(self) -> int:
        return int(self.iterations.sum())


class _System:
    """Assembly and linear solves on the free DOFs of one structure under its supports.

    ``assemble(u)`` returns the internal force [N] and a tangent: ``(K_ff, K_fp)`` dense
    blocks below ``DENSE_LIMIT`` free DOFs (straight from the element arrays when the
    structure uses :meth:`BarHingeStructure.force_and_stiffness` as it is, else cut from
    its dense matrix), a CSR matrix above.
    """

    def __init__(
        self,
        structure: BarHingeStructure,
        free: np.ndarray,
        pres: np.ndarray,
        records_stability: bool = False,
    ) -> None:
        self.structure = structure
        self.free = free
        self.pres = pres
        self.dense = len(free) <= DENSE_LIMIT
        own = type(structure).force_and_stiffness is BarHingeStructure.force_and_stiffness
        self.blocks = structure._blocks(free, pres) if self.dense and own else None
        # with the compiled kernel a path that records its stability factorizes by the
        # compiled envelope Cholesky (LU of the LAPACK in use where K_ff is not positive
        # definite): one factorization serves the stability record and the next predictor
        self.cholesky = records_stability and kernel_in_use() == "numba"
        # the envelope of K_ff's lower triangle (dense where the pattern is not known)
        self.first = self.blocks.first if self.blocks is not None else np.zeros(len(free), int)
        # ... and the whole corrector of a Newton step compiled (see newton_iterations)
        self.compiled_newton = self.cholesky and self.blocks is not None
        self._cached = None
        self._pending = None  # (K, L): the envelope factor of K from newton_iterations

    def assemble(self, u: np.ndarray):
        if self.blocks is not None:
            f, Kff, Kfp = self.structure._force_and_blocks(u, self.blocks)
            return f, (Kff, Kfp)
        if self.dense:
            f, Kd = self.structure.force_and_stiffness(u, dense=True)
            return f, (Kd[np.ix_(self.free, self.free)], Kd[np.ix_(self.free, self.pres)])
        return self.structure.force_and_stiffness(u)

    def newton_iterations(
        self,
        u: np.ndarray,
        f_target: np.ndarray,
        rtol: float,
        atol: float,
        max_iterations: int,
        max_correction: float,
    ):
        """The corrector of a Newton step in one compiled call
        (:func:`bar_hinge._compiled.newton_iterations`; only where ``compiled_newton``):
        ``(outcome, iteration, residual, f, K)``, ``u`` updated in place.  The factor of a
        converged ``K_ff`` is kept for its stability record and the next predictor."""
        s = self.structure
        blocks = self.blocks
        nf, npres = blocks.n_free, blocks.n_prescribed
        outcome, it, res, f, out, L, status = _compiled_module().newton_iterations(
            s.nodes,
            s.bars,
            s.rest_length,
            s.axial_rigidity,
            s.hinges,
            s.rest_angle,
            s._hinge_rotational_stiffness,
            s._assembly.force_index,
            blocks.index,
            nf,
            npres,
            self.first,
            self.free,
            u,
            f_target,
            float(rtol),  # one compiled signature whatever number types the caller passed
            float(atol),
            int(max_iterations),
            float(max_correction),
        )
        K = (out[: nf * nf].reshape(nf, nf), out[nf * nf : nf * (nf + npres)].reshape(nf, npres))
        if outcome == _CONVERGED and status == 0:
            self._pending = (K, L)
        return outcome, it, res, f, K

    def coupling(self, K, du_p: np.ndarray) -> np.ndarray:
        """``K_fp du_p`` [N]."""
        if self.dense:
            return K[1] @ du_p
        return K[self.free][:, self.pres] @ du_p

    def solve(self, K, b: np.ndarray, step: int, iteration: int, residual: float, lam: float):
        """``K_ff^-1 b`` for one (n_f,) or several (n_f, k) right-hand sides."""
        return self._factor(K, step, iteration, residual, lam)[0](b)

    def positive_definite(
        self, K, step: int = 0, iteration: int = 0, residual: float = 0.0, lam: float = 0.0
    ) -> bool | None:
        """Whether ``K_ff`` is positive definite (a Cholesky factorization succeeds); None for
        a sparse tangent (not checked)."""
        if not self.dense:
            return None
        if not self.cholesky and _BACKEND[-1] == "numpy":
            Kff = K[0]
            if Kff.size == 0:
                return True
            if not np.all(np.isfinite(Kff)):
                return False
            try:
                np.linalg.cholesky(Kff)
            except np.linalg.LinAlgError:
                return False
            return True
        return self._factor(K, step, iteration, residual, lam)[1]

    def _factor(self, K, step: int, iteration: int, residual: float, lam: float):
        """``(solve, positive_definite)`` of ``K_ff``; the last factorization is kept, so that
        the stability check and the next predictor at a converged state share one."""
        cached = self._cached
        if cached is not None and cached[0] is K:
            return cached[1]

        def singular(exc: Exception) -> ConvergenceError:
            return ConvergenceError(
                f"singular tangent stiffness on the free DOFs ({exc})",
                step=step,
                iteration=iteration,
                residual=residual,
                load_factor=lam,
            )

        try:
            if not self.dense:
                from scipy.sparse.linalg import splu

                solve, pd = splu(K[self.free][:, self.free].tocsc()).solve, None
            elif K[0].size == 0:  # every DOF constrained
                solve, pd = (lambda b: np.zeros(np.shape(b))), True
            elif self.cholesky:
                pending = self._pending
                L = pending[1] if pending is not None and pending[0] is K else None
                solve, pd = _cholesky_factor(K[0], self.first, L)
            elif _BACKEND[-1] == "numpy":
                Kff = K[0]
                solve, pd = (lambda b: np.linalg.solve(Kff, b)), None
            else:
                solve, pd = _scipy_factor(K[0])
        except (np.linalg.LinAlgError, RuntimeError, ValueError) as exc:
            raise singular(exc) from exc

        def checked(b: np.ndarray) -> np.ndarray:
            try:
                x = solve(b)
                if not np.all(np.isfinite(x)):
                    raise np.linalg.LinAlgError("non-finite solution")
            except (np.linalg.LinAlgError, RuntimeError, ValueError) as exc:
                raise singular(exc) from exc
            return x

        self._cached = (K, (checked, pd))
        return checked, pd


#: The dense LAPACK in use, last entry (see :func:`dense_lapack`).  The default, fixed when
#: this module is imported, is numpy's when numpy's BLAS is declared single-threaded
#: (``OPENBLAS_NUM_THREADS=1``: the command line, the sweep's workers, the tests and the
#: benchmarks set it before numpy is imported), else scipy's.  One choice per process, so
#: that every result of a process (a report and the commands it quotes) is computed alike.
_BACKEND = ["numpy" if os.environ.get("OPENBLAS_NUM_THREADS") == "1" else "scipy"]
_LAPACK: dict[str, object] = {}


def _scipy_factor(Kff: np.ndarray):
    """Cholesky (``potrf``) of a symmetric ``K_ff``, LU (``getrf``) if it is not positive
    definite; ``(solve, positive_definite)``.  scipy's LAPACK directly: its wrappers cost
    as much as the factorization at this size."""
    if not _LAPACK:
        import scipy.linalg as sla

        funcs = sla.lapack.get_lapack_funcs(("potrf", "potrs", "getrf", "getrs"), (np.zeros(1),))
        _LAPACK.update(zip(("potrf", "potrs", "getrf", "getrs"), funcs, strict=True))
    if not np.all(np.isfinite(Kff)):
        raise np.linalg.LinAlgError("non-finite tangent")
    chol, info = _LAPACK["potrf"](Kff, lower=1, clean=0, overwrite_a=0)
    if info == 0:
        potrs = _LAPACK["potrs"]
        return (lambda b: potrs(chol, b, lower=1)[0]), True
    lu, piv, info = _LAPACK["getrf"](Kff, overwrite_a=0)
    if info != 0 or np.any(np.abs(np.diag(lu)) <= 1e-14 * np.abs(np.diag(Kff)).max()):
        raise np.linalg.LinAlgError("singular")
    getrs = _LAPACK["getrs"]
    return (lambda b: getrs(lu, piv, b)[0]), False


def _cholesky_factor(Kff: np.ndarray, first: np.ndarray, L: np.ndarray | None = None):
    """``(solve, positive_definite)`` of ``K_ff`` by the compiled Cholesky factorization and
    substitution within the envelope ``first`` of its lower triangle
    (:func:`bar_hinge._compiled.envelope_cholesky`, ``envelope_solve``; ``L``: its factor,
    already computed); where ``K_ff`` is not positive definite (or not finite: then the
    solve's result is refused), the LU solve of the dense LAPACK in use."""
    compiled = _compiled_module()
    status = 0
    if L is None:
        L, status = compiled.envelope_cholesky(Kff, first)
    if status == 0:
        envelope_solve = compiled.envelope_solve

        def solve(b: np.ndarray) -> np.ndarray:
            b = np.asarray(b, dtype=float)
            return envelope_solve(L, first, b.reshape(len(b), -1)).reshape(b.shape)

        return solve, True
    if _BACKEND[-1] == "scipy":
        return _scipy_factor(Kff)
    return (lambda b: np.linalg.solve(Kff, b)), False


def load_dense_lapack() -> None:
    """Import the dense LAPACK in use now (scipy's on first use), so that a timed solve
    does not include its import."""
    if _BACKEND[-1] == "scipy" and not _LAPACK:
        _scipy_factor(np.eye(1))


@contextmanager
def dense_lapack(backend: str) -> Iterator[None]:
    """Solve dense systems with ``"scipy"`` or ``"numpy"`` LAPACK inside the block.

    ``"scipy"``: Cholesky factorization and solve (``potrf``/``potrs``), LU where the tangent
    is not positive definite; the fastest per iteration (about 0.04 ms less per solve of
    150 unknowns) and robust to a multithreaded BLAS.  ``"numpy"``: ``numpy.linalg.solve``
    (LU) for every solve and ``numpy.linalg.cholesky`` for the stability record; needs no
    scipy import (about 0.2 s, ten bends), which decides a single bend in a fresh process.
    The results agree to round-off (tests).  ``"numpy"`` needs a single-threaded BLAS:
    numpy's multithreaded LU of these small systems was measured a thousand times slower on
    a loaded machine (docs/performance.md).  Outside this block the process default holds
    (numpy's with ``OPENBLAS_NUM_THREADS=1`` at import, else scipy's).
    """
    if backend not in ("scipy", "numpy"):
        raise ValueError(f"backend must be 'scipy' or 'numpy', got {backend!r}")
    _BACKEND.append(backend)
    try:
        yield
    finally:
        _BACKEND.pop()


def _norm(x: np.ndarray) -> float:
    """Euclidean norm (``numpy.linalg.norm`` of a vector, without its argument handling)."""
    return math.sqrt(float(x @ x))


def _default_atol(structure: BarHingeStructure) -> float:
    """Round-off level of the internal forces [N]."""
    ea = structure.axial_rigidity.max() if len(structure.axial_rigidity) else 1.0
    return 1e-12 * float(ea)


def _check_finite(u: np.ndarray, f: np.ndarray, step: int, iteration: int, lam: float) -> None:
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(f))):
        raise ConvergenceError(
            "NaN or inf in the solution",
            step=step,
            iteration=iteration,
            residual=float("nan"),
            load_factor=lam,
        )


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
        outcome, it, res, f, K = system.newton_iterations(
            u, lam_new * f_ext_ref, rtol, atol, max_iterations, 10.0 * length_scale
        )
        if outcome == _CONVERGED:
            return True, u, f, K, it, res
        if outcome == _DIVERGED:
            return False, u, f, K, it, res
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
            return False, u, f, K, it, res
        u[free] += du
        it0 = it + 1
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
