"""The error of a nonlinear solve that does not converge, and the check that keeps NaN and inf
out of every solver's result."""

from __future__ import annotations

import numpy as np

__all__ = ["ConvergenceError"]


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


def _check_finite(u: np.ndarray, f: np.ndarray, step: int, iteration: int, lam: float) -> None:
    """Raise :class:`ConvergenceError` if the displacements ``u`` [m] or the internal force
    ``f`` [N] of an iterate hold NaN or inf."""
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(f))):
        raise ConvergenceError(
            "NaN or inf in the solution",
            step=step,
            iteration=iteration,
            residual=float("nan"),
            load_factor=lam,
        )
