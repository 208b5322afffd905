"""Inputs and results of the nonlinear shell: line moments, Newton options, the path."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .spec import Locator

__all__ = ["LineMoment", "NewtonOptions", "NonlinearPath"]


@dataclass(frozen=True)
class LineMoment:
    """A distributed moment [N m/m] on boundary edges, conjugate to the rotation vector.

    The potential is ``-m . theta``: exact (conservative, a true moment) for rotations
    about a fixed axis ``m`` (the roll-up of a cantilever); a pseudo-moment otherwise.
    """

    where: Locator
    moment_per_length: tuple[float, float, float]

    def __post_init__(self) -> None:
        if self.where.dim != 1:
            raise ValueError("LineMoment needs edges: where.dim must be 1")


#: Step predictors of :class:`NewtonOptions`.
PREDICTORS = ("tangent", "secant")


@dataclass(frozen=True)
class NewtonOptions:
    """Newton and load-stepping options.

    Parameters
    ----------
    n_steps : int
        Uniform target steps ``lambda_k = k / n_steps``; the results are reported there.
    max_cutbacks : int
        Largest number of halvings of a step that failed (non-convergence, a failed or
        singular factorization, non-finite values).
    max_iterations : int
        Newton iterations per (sub)step.
    residual_rtol : float
        Converged when ``|R|_2 <= residual_rtol * R_ref`` on the free degrees of freedom,
        ``R_ref`` the largest of ``lambda |f_ext|_2`` and the first residuals of all steps
        (after the predictor: small with the tangent predictor, which makes the test
        stricter than with the secant start), or below the round-off floor
        ``ROUND_OFF_FACTOR eps |K|_inf |w|_inf`` if that is larger ...
    increment_rtol : float
        ... and the last Newton correction ``|dw|_inf <= increment_rtol * |w|_inf``.
    check_stability : bool
        Count the negative pivots of the tangent at every converged state.
    require_stable : bool
        Raise :class:`SolverError` at the first converged state with a negative pivot.
    divergence_factor : float
        A (sub)step fails as soon as, from the third iteration on, ``|R|_2`` grows and
        exceeds ``divergence_factor * R_ref``.
    verbose : bool
        Print every Newton iteration (rank 0).
    predictor : str
        Start of a target step.  ``"tangent"`` (default): from the converged state ``w_n``,
        the solution of ``K(w_n) dw = -R(w_n)`` with the prescribed increment imposed on
        ``dw`` (its coupling term lifted to the right-hand side), which reuses the
        factorization of the stability check (one factorization more when the check is
        off); at ``w = 0`` that is the linear solution.  ``"secant"``: the last converged
        increment scaled (the first step starts from ``w_n`` with the prescribed values
        imposed on it alone).  Sub-steps after a cut-back use the secant predictor in both
        cases.  The converged states are the same to the Newton tolerances.
    """

    n_steps: int = 10
    max_cutbacks: int = 8
    max_iterations: int = 20
    residual_rtol: float = 1e-9
    increment_rtol: float = 1e-9
    check_stability: bool = True
    require_stable: bool = True
    divergence_factor: float = 1e3
    verbose: bool = False
    predictor: str = "tangent"

    def __post_init__(self) -> None:
        if self.predictor not in PREDICTORS:
            raise ValueError(f"predictor must be one of {PREDICTORS}, got {self.predictor!r}")
        if self.n_steps < 1 or self.max_iterations < 1 or self.max_cutbacks < 0:
            raise ValueError("n_steps, max_iterations >= 1 and max_cutbacks >= 0 required")
        if not (self.residual_rtol > 0 and self.increment_rtol > 0):
            raise ValueError("tolerances must be > 0")


@dataclass(frozen=True, eq=False)
class NonlinearPath:
    """Converged states at the target load factors (index 0: the reference state).

    Attributes
    ----------
    load_factor : (n + 1,) array
    reactions : (n + 1, n_fixes) array
        Sum of the internal forces [N] (or moments [N m]) over the owned degrees of
        freedom of every :class:`shell_fe.problem.spec.Fix` (the force the support exerts).
    probes : dict
        ``name -> (n + 1,) array`` of the user probes.
    iterations : (n + 1,) int array
        Newton iterations spent to reach each target state (sub-steps included).
    residuals : (n + 1,) array
        Final ``|R|_2`` of each state [N].
    negative_pivots : (n + 1,) int array
        Negative pivots of the tangent (``-1``: not checked).
    cutbacks : int
        Number of step halvings.
    n_dofs : int
    runtime : float
        Wall time [s].
    timings : dict
        Wall time [s] by part: ``"matrix_assembly"`` (tangents), ``"vector_assembly"``
        (residuals, reactions, liftings), ``"factorization"`` (MUMPS LDL^T, symbolic and
        numeric), ``"first_factorization"`` (the first of the path; it includes the
        symbolic analysis unless the problem was factorized before, e.g. by
        :meth:`NonlinearShell.linear_reactions`),
        ``"solve"`` (triangular solves), ``"factorizations"`` (their count), and
        ``"failed_iterations"`` (Newton iterations of sub-steps that were cut back).
    """

    load_factor: np.ndarray
    reactions: np.ndarray
    probes: dict
    iterations: np.ndarray
    residuals: np.ndarray
    negative_pivots: np.ndarray
    cutbacks: int
    n_dofs: int
    runtime: float
    timings: dict = field(default_factory=dict)
