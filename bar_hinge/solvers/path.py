"""The equilibrium path a solver returns: one record per converged state."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PathResult"]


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
        """Converged steps after the reference state."""
        return len(self.load_factor) - 1

    @property
    def total_iterations(self) -> int:
        """Newton iterations over the whole path."""
        return int(self.iterations.sum())
