"""Supports, prescribed displacements and loads of a solve, by global DOF index."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["BoundaryConditions"]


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
        """The fixed, then the prescribed DOFs."""
        return np.concatenate([self.fixed, self.prescribed])

    def free(self, n_dofs: int) -> np.ndarray:
        """The DOFs of ``range(n_dofs)`` that are neither fixed nor prescribed, ascending."""
        mask = np.ones(n_dofs, dtype=bool)
        mask[self.constrained()] = False
        return np.flatnonzero(mask)
