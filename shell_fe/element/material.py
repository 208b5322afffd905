"""Isotropic shell materials per tagged region as DG0 fields."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

__all__ = ["ShellMaterial", "material_fields"]


@dataclass(frozen=True)
class ShellMaterial:
    """A homogeneous isotropic shell section.

    Parameters
    ----------
    E : float
        Young's modulus [Pa].
    nu : float
        Poisson's ratio [-], in (-1, 0.5).
    thickness : float
        Shell thickness [m].
    """

    E: float
    nu: float
    thickness: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.E) and self.E > 0):
            raise ValueError(f"E must be > 0 Pa, got {self.E}")
        if not (-1.0 < self.nu < 0.5):
            raise ValueError(f"nu must be in (-1, 0.5), got {self.nu}")
        if not (math.isfinite(self.thickness) and self.thickness > 0):
            raise ValueError(f"thickness must be > 0 m, got {self.thickness}")

    @property
    def membrane_rigidity(self) -> float:
        """``E t / (1 - nu^2)`` [N/m]."""
        return self.E * self.thickness / (1.0 - self.nu**2)

    @property
    def bending_rigidity(self) -> float:
        """``D = E t^3 / (12 (1 - nu^2))`` [N m]."""
        return self.E * self.thickness**3 / (12.0 * (1.0 - self.nu**2))

    @classmethod
    def from_rigidities(cls, Et: float, D: float, nu: float) -> ShellMaterial:
        """The section with membrane stiffness ``E t`` [N/m] and bending rigidity ``D`` [N m]."""
        if Et <= 0 or D <= 0:
            raise ValueError(f"E t and D must be > 0, got {Et}, {D}")
        t = math.sqrt(12.0 * (1.0 - nu**2) * D / Et)
        return cls(E=Et / t, nu=nu, thickness=t)


def material_fields(shell_mesh, materials: ShellMaterial | Mapping[int | str, ShellMaterial]):
    """DG0 functions ``(E, nu, t)`` from one material or a map ``region -> material``.

    Every cell's tag must have a material when a mapping is given.
    """
    import dolfinx_solver  # noqa: F401
    from dolfinx import fem

    msh = shell_mesh.mesh
    Q = fem.functionspace(msh, ("DG", 0))
    fields = [fem.Function(Q, name=n) for n in ("E", "nu", "thickness")]
    n_local = msh.topology.index_map(2).size_local
    if isinstance(materials, ShellMaterial):
        table = {None: materials}
        cell_key = np.full(n_local, None, dtype=object)
    else:
        table = {shell_mesh.tag(k): m for k, m in materials.items()}
        tag_of_cell = np.zeros(n_local, dtype=np.int64)
        tag_of_cell[shell_mesh.cell_tags.indices] = shell_mesh.cell_tags.values
        missing = set(np.unique(tag_of_cell).tolist()) - set(table)
        missing = set().union(*msh.comm.allgather(missing))
        if missing:
            raise ValueError(f"materials: no material for region tag(s) {sorted(missing)}")
        cell_key = tag_of_cell
    for key, mat in table.items():
        cells = np.arange(n_local) if key is None else np.flatnonzero(cell_key == key)
        for f, value in zip(fields, (mat.E, mat.nu, mat.thickness), strict=True):
            dofs = Q.dofmap.list[cells, 0]
            f.x.array[dofs] = value
    for f in fields:
        f.x.scatter_forward()
    return tuple(fields)
