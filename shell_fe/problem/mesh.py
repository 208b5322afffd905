"""DOLFINx triangle meshes embedded in 3D from plain arrays (serial input, any MPI size).

The conversion is kept apart from any mesh generator: a Gmsh model, a meshio
object or a structured grid all reduce to ``points``, ``triangles`` and optional
integer ``cell_tags``.  Edges shared by more than two triangles (T-junctions of
folded structures) are allowed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["ShellMesh", "mesh_from_arrays"]

#: Largest number of triangles allowed to share one edge.
MAX_CELLS_PER_EDGE = 4


@dataclass(frozen=True, eq=False)
class ShellMesh:
    """A DOLFINx surface mesh with its region tags.

    Attributes
    ----------
    mesh : dolfinx.mesh.Mesh
        Triangles (tdim 2) in 3D (gdim 3).
    cell_tags : dolfinx.mesh.MeshTags
        One integer region tag per triangle (0 when none were given).
    region_names : dict
        ``name -> tag`` (may be empty).
    """

    mesh: object
    cell_tags: object
    region_names: Mapping[str, int] = field(default_factory=dict)

    def tag(self, name_or_tag: str | int) -> int:
        """The integer tag of a region given by name or tag."""
        if isinstance(name_or_tag, str):
            if name_or_tag not in self.region_names:
                raise ValueError(
                    f"unknown region {name_or_tag!r}; known: {sorted(self.region_names)}"
                )
            return int(self.region_names[name_or_tag])
        return int(name_or_tag)


def mesh_from_arrays(
    points: np.ndarray,
    triangles: np.ndarray,
    cell_tags: np.ndarray | None = None,
    region_names: Mapping[str, int] | None = None,
    comm=None,
) -> ShellMesh:
    """Build a distributed :class:`ShellMesh` from arrays held on rank 0.

    Parameters
    ----------
    points : (n, 3) array
        Vertex coordinates [m].  Only rank 0's arrays are used.
    triangles : (m, 3) int array
        Vertex indices of each triangle.
    cell_tags : (m,) int array, optional
        Region tag of each triangle.
    region_names : mapping, optional
        ``name -> tag``.
    comm : mpi4py communicator, optional
        Defaults to ``MPI.COMM_WORLD``.
    """
    import basix.ufl
    import dolfinx_solver  # noqa: F401  (must precede dolfinx)
    from dolfinx import mesh as dmesh
    from mpi4py import MPI

    comm = MPI.COMM_WORLD if comm is None else comm
    rank = comm.rank
    if rank == 0:
        points = np.asarray(points, dtype=np.float64)
        triangles = np.asarray(triangles, dtype=np.int64)
        if points.ndim != 2 or points.shape[1] != 3:
            raise ValueError(f"points must have shape (n, 3), got {points.shape}")
        if triangles.ndim != 2 or triangles.shape[1] != 3:
            raise ValueError(f"triangles must have shape (m, 3), got {triangles.shape}")
        tags = (
            np.zeros(len(triangles), dtype=np.int32)
            if cell_tags is None
            else np.asarray(cell_tags, dtype=np.int32)
        )
        if tags.shape != (len(triangles),):
            raise ValueError("cell_tags must have one entry per triangle")
    else:
        points = np.zeros((0, 3))
        triangles = np.zeros((0, 3), dtype=np.int64)
        tags = None
    tags = comm.bcast(tags, root=0)
    element = basix.ufl.element("Lagrange", "triangle", 1, shape=(3,))
    partitioner = None
    if comm.size > 1:
        partitioner = dmesh.create_cell_partitioner(dmesh.GhostMode.none, MAX_CELLS_PER_EDGE)
    msh = dmesh.create_mesh(
        comm,
        triangles,
        element,
        points,
        partitioner=partitioner,
        max_facet_to_cell_links=MAX_CELLS_PER_EDGE,
    )
    n_local = msh.topology.index_map(2).size_local
    original = np.asarray(msh.topology.original_cell_index, dtype=np.int64)[:n_local]
    local_cells = np.arange(n_local, dtype=np.int32)
    mt = dmesh.meshtags(msh, 2, local_cells, tags[original].astype(np.int32))
    return ShellMesh(mesh=msh, cell_tags=mt, region_names=dict(region_names or {}))
