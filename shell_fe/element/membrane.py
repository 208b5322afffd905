"""Anisotropic membrane sections: the constant-strain equivalent of bar triangles.

A flat triangle of three bars (unit edge directions ``n_i``, lengths ``L_i``, axial
rigidities ``EA_i``, area ``A``) under a uniform in-plane strain ``eps`` stores

    U = sum_i 1/2 (EA_i / L_i) (L_i n_i . eps . n_i)^2 = A * 1/2 eps : C : eps,
    C = (1/A) sum_i EA_i L_i  n_i (x) n_i (x) n_i (x) n_i,

so a membrane with the (per cell constant) tensor ``C`` over the triangle's area
stores exactly the bar energy for every uniform strain.  With ``k_i = EA_i L_i / A``
[N/m] and ``n_i`` in the cell's local frame, ``(c, s) = (n_i . e1, n_i . e2)``, the
3x3 Voigt matrix (strain ``[e11, e22, 2 e12]``) is ``C = sum_i k_i v_i v_i^T`` with
``v_i = [c^2, s^2, c s]``.  Three distinct edge directions and ``k_i > 0`` make it
positive definite.  An equilateral triangle of side ``a`` with three equal shares
``EA'`` gives the isotropic sheet ``E t = 4 EA' / (sqrt(3) a)``, ``nu = 1/3``
(``E t = 2 EA / (sqrt(3) a)`` when each bar ``EA`` is shared by two triangles).

The directions are kept as 3D vectors (global frame) and projected on every rank
onto the DG0 frame the shell forms use, so the tensor does not depend on the
frame convention, the vertex order or the partition.  See ``docs/shell_fe.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "BarMembrane",
    "bar_triangle_weights",
    "isotropic_voigt",
    "membrane_field",
    "voigt_from_directions",
]


@dataclass(frozen=True, eq=False)
class BarMembrane:
    """Per-cell membrane tensors as sums of rank-one bar terms (arrays on rank 0).

    Attributes
    ----------
    directions : (k, 3, 3) array
        Unit edge directions ``n_i`` (global frame) of each of ``k`` bar triangles.
    weights : (k, 3) array
        ``k_i = EA_i' L_i / A`` [N/m] of each edge (``EA_i'`` the rigidity given to
        this triangle [N], ``L_i`` [m], ``A`` the triangle area [m^2]).
    cell_triangle : (n_cells,) int array
        Bar triangle of every mesh cell (original cell order, as given to
        :func:`shell_fe.mesh_from_arrays`); ``-1`` keeps the cell's isotropic material.
    """

    directions: np.ndarray
    weights: np.ndarray
    cell_triangle: np.ndarray


def bar_triangle_weights(
    vertices: np.ndarray, rigidities: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Edge directions and weights ``k_i = EA_i L_i / A`` of bar triangles.

    Parameters
    ----------
    vertices : (k, 3, 3) array
        Corner positions [m]; edge ``i`` joins corners ``i`` and ``(i + 1) % 3``.
    rigidities : (k, 3) array
        Axial rigidity of each edge given to the triangle [N].

    Returns
    -------
    directions : (k, 3, 3) array
    weights : (k, 3) array [N/m]
    """
    x = np.asarray(vertices, dtype=float)
    edges = np.roll(x, -1, axis=1) - x
    lengths = np.linalg.norm(edges, axis=2)
    area = 0.5 * np.linalg.norm(np.cross(edges[:, 0], -edges[:, 2]), axis=1)
    if np.any(area <= 0):
        raise ValueError("bar triangles must have positive area")
    weights = np.asarray(rigidities, dtype=float) * lengths / area[:, None]
    return edges / lengths[..., None], weights


def voigt_from_directions(
    directions: np.ndarray, weights: np.ndarray, e1: np.ndarray, e2: np.ndarray
) -> np.ndarray:
    """3x3 Voigt membrane matrices [N/m] in the frames ``(e1, e2)``.

    Parameters
    ----------
    directions : (n, 3, 3) array
        Unit edge directions (global frame), in the plane of ``e1, e2``.
    weights : (n, 3) array [N/m]
    e1, e2 : (n, 3) arrays
        Orthonormal in-plane axes of each cell.
    """
    c = np.einsum("nij,nj->ni", directions, e1)
    s = np.einsum("nij,nj->ni", directions, e2)
    v = np.stack([c * c, s * s, c * s], axis=2)  # (n, 3 edges, 3 voigt)
    return np.einsum("ni,nia,nib->nab", weights, v, v)


def isotropic_voigt(E: np.ndarray, nu: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Voigt matrices [N/m] of isotropic sections (strain ``[e11, e22, 2 e12]``)."""
    E, nu, t = (np.asarray(a, dtype=float) for a in (E, nu, t))
    k = E * t / (1.0 - nu**2)
    out = np.zeros((*E.shape, 3, 3))
    out[..., 0, 0] = out[..., 1, 1] = k
    out[..., 0, 1] = out[..., 1, 0] = k * nu
    out[..., 2, 2] = k * (1.0 - nu) / 2.0
    return out


def membrane_field(shell_mesh, membrane: BarMembrane, fields, frame):
    """DG0 ``(3, 3)`` tensor function of the membrane Voigt matrix of every cell.

    Cells with ``cell_triangle == -1`` get the isotropic matrix of their
    ``(E, nu, t)`` fields.  The tables are broadcast from rank 0 and mapped to
    the local cells through ``original_cell_index`` (serial == parallel).
    """
    import dolfinx_solver  # noqa: F401
    from dolfinx import fem

    msh = shell_mesh.mesh
    comm = msh.comm
    table = None
    if comm.rank == 0:
        table = (
            np.asarray(membrane.directions, dtype=float),
            np.asarray(membrane.weights, dtype=float),
            np.asarray(membrane.cell_triangle, dtype=np.int32),
        )
    directions, weights, cell_triangle = comm.bcast(table, root=0)
    n_local = msh.topology.index_map(2).size_local
    original = np.asarray(msh.topology.original_cell_index, dtype=np.int64)[:n_local]
    if original.size and original.max() >= len(cell_triangle):
        raise ValueError("BarMembrane.cell_triangle has fewer entries than the mesh has cells")
    which = cell_triangle[original]
    Q0 = fem.functionspace(msh, ("DG", 0))
    dof0 = Q0.dofmap.list[:n_local, 0]
    E, nu, t = (f.x.array[dof0] for f in fields)
    W = frame[0].function_space
    dofv = W.dofmap.list[:n_local, 0]
    e1 = frame[0].x.array.reshape(-1, 3)[dofv]
    e2 = frame[1].x.array.reshape(-1, 3)[dofv]
    C = isotropic_voigt(E, nu, t)
    bar = which >= 0
    if np.any(bar):
        C[bar] = voigt_from_directions(
            directions[which[bar]], weights[which[bar]], e1[bar], e2[bar]
        )
    T = fem.functionspace(msh, ("DG", 0, (3, 3)))
    field = fem.Function(T, name="membrane_voigt")
    dofs = T.dofmap.list[:n_local, 0]
    field.x.array.reshape(-1, 9)[dofs] = C.reshape(-1, 9)
    field.x.scatter_forward()
    return field
