"""Where boundary conditions and loads act, and what they are (plain immutable data).

All lengths [m], forces [N], line loads [N/m], surface loads [Pa = N/m^2].
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Fix",
    "LineLoad",
    "Locator",
    "PointLoad",
    "SurfaceLoad",
    "at_point",
    "on_marker",
    "on_regions",
]

FIELDS = ("u", "theta")


@dataclass(frozen=True)
class Locator:
    """A set of mesh entities.

    Exactly one of ``regions`` (cells with these tags or names) or ``marker``
    (a vectorized ``x -> bool`` of coordinates with shape ``(3, n)``, true at
    every vertex of an entity of dimension ``dim``) is given.
    """

    dim: int
    regions: tuple[int | str, ...] | None = None
    marker: Callable[[np.ndarray], np.ndarray] | None = None

    def __post_init__(self) -> None:
        if self.dim not in (0, 1, 2):
            raise ValueError(f"dim must be 0 (vertices), 1 (edges) or 2 (cells), got {self.dim}")
        if (self.regions is None) == (self.marker is None):
            raise ValueError("give exactly one of regions or marker")
        if self.regions is not None and self.dim != 2:
            raise ValueError("regions select cells: dim must be 2")


def on_regions(*regions: int | str) -> Locator:
    """All cells of the given region tags or names."""
    return Locator(dim=2, regions=tuple(regions))


def on_marker(marker: Callable[[np.ndarray], np.ndarray], dim: int = 1) -> Locator:
    """Entities of dimension ``dim`` whose vertices all satisfy ``marker``."""
    return Locator(dim=dim, marker=marker)


def at_point(point: Sequence[float], tol: float = 1e-9) -> Locator:
    """Mesh vertices within ``tol`` [m] of ``point``."""
    p = np.asarray(point, dtype=float).reshape(3, 1)

    def marker(x: np.ndarray) -> np.ndarray:
        return np.linalg.norm(x - p, axis=0) <= tol

    return Locator(dim=0, marker=marker)


@dataclass(frozen=True)
class Fix:
    """A Dirichlet condition on components of the displacement or the rotation.

    Parameters
    ----------
    where : Locator
    field : {"u", "theta"}
        Displacement [m] or rotation vector [rad], global components.
    components : tuple of int
        Global components (0 = x, 1 = y, 2 = z).
    value : float
        Prescribed value of every listed component [m or rad].
    """

    where: Locator
    field: str = "u"
    components: tuple[int, ...] = (0, 1, 2)
    value: float = 0.0

    def __post_init__(self) -> None:
        if self.field not in FIELDS:
            raise ValueError(f"field must be one of {FIELDS}, got {self.field!r}")
        if not self.components or any(c not in (0, 1, 2) for c in self.components):
            raise ValueError(
                f"components must be a non-empty subset of (0, 1, 2), got {self.components}"
            )


@dataclass(frozen=True)
class PointLoad:
    """A force [N] at the mesh vertex nearest ``point`` (within ``tol`` [m])."""

    point: tuple[float, float, float]
    force: tuple[float, float, float]
    tol: float = 1e-9


@dataclass(frozen=True)
class LineLoad:
    """A force per unit length [N/m] on boundary edges (``where.dim == 1``)."""

    where: Locator
    force_per_length: tuple[float, float, float]

    def __post_init__(self) -> None:
        if self.where.dim != 1:
            raise ValueError("LineLoad needs edges: where.dim must be 1")


@dataclass(frozen=True)
class SurfaceLoad:
    """A force per unit area [Pa] on cells (``where=None``: the whole surface)."""

    force_per_area: tuple[float, float, float]
    where: Locator | None = None

    def __post_init__(self) -> None:
        if self.where is not None and self.where.dim != 2:
            raise ValueError("SurfaceLoad needs cells: where.dim must be 2")
