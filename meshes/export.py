"""Export of surface meshes and bar-hinge structures to VTK/XDMF files (via meshio).

The file format is chosen from the extension: ``.vtu`` (VTK XML), ``.vtk`` (legacy
binary VTK) and, for surface meshes, ``.xdmf`` (XDMF 3 with the data inline as XML,
so that no HDF5 library is needed; readable by ParaView/VTK and by meshio when
h5py is installed) and ``.msh`` (Gmsh 2.2 with the physical groups).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bar_hinge.structure import BarHingeStructure

from .surface import KreslingMesh

__all__ = [
    "BAR_HINGE_EXTENSIONS",
    "MESH_EXTENSIONS",
    "bar_hinge_to_meshio",
    "check_extension",
    "mesh_to_meshio",
    "read_xdmf",
    "write_bar_hinge",
    "write_mesh",
]

#: Extensions of :func:`write_mesh`.
MESH_EXTENSIONS = (".vtu", ".vtk", ".xdmf", ".msh")
#: Extensions of :func:`write_bar_hinge`.
BAR_HINGE_EXTENSIONS = (".vtu", ".vtk")
#: Cell data arrays of an exported surface mesh.
MESH_CELL_DATA = ("region", "group", "ring", "cell", "facet")
#: ``kind`` codes of the cells of an exported bar-hinge structure.
BAR_HINGE_KINDS = {0: "bar", 1: "hinge", 2: "face"}


def check_extension(path: str | Path, allowed: tuple[str, ...], parameter: str = "out") -> str:
    """The lower-case extension of ``path``, or ValueError naming the allowed ones."""
    ext = Path(path).suffix.lower()
    if ext not in allowed:
        raise ValueError(f"{parameter} must end in one of {', '.join(allowed)}, got {str(path)!r}")
    return ext


def mesh_to_meshio(mesh: KreslingMesh):
    """A ``meshio.Mesh`` with the region tags as integer cell data."""
    import meshio

    cell_data = {name: [np.asarray(getattr(mesh, name), dtype=np.int32)]
                 for name in MESH_CELL_DATA}
    field_data = {name: np.array([tag, 2]) for tag, name in mesh.group_names.items()}
    return meshio.Mesh(mesh.points, [("triangle", mesh.triangles)], cell_data=cell_data,
                       field_data=field_data)


def write_mesh(mesh: KreslingMesh, path: str | Path) -> Path:
    """Write a surface mesh; the format follows the extension (:data:`MESH_EXTENSIONS`)."""
    import meshio

    path = Path(path)
    ext = check_extension(path, MESH_EXTENSIONS)
    m = mesh_to_meshio(mesh)
    if ext == ".xdmf":
        _write_xdmf(path, mesh)
    elif ext == ".msh":
        group = m.cell_data["group"][0]
        m.cell_data = {"gmsh:physical": [group], "gmsh:geometrical": [group]}
        meshio.write(path, m, file_format="gmsh22", binary=False)
    elif ext == ".vtk":
        _write_legacy_vtk(path, m)
    else:
        meshio.write(path, m, file_format="vtu")
    return path


def bar_hinge_to_meshio(structure: BarHingeStructure, u: np.ndarray | None = None,
                        triangles: np.ndarray | None = None):
    """A ``meshio.Mesh`` of a bar-hinge structure, reference or deformed by ``u`` [m].

    Cells: one ``line`` block of bars, one ``line`` block of hinges drawn along their
    axis ``(j, k)`` and, if given, a ``triangle`` block of faces.  Cell data (NaN where
    an array does not apply to a block): ``kind`` (0 bar, 1 hinge, 2 face),
    ``category`` (bar or hinge category code), ``stiffness`` (bars: axial rigidity
    [N]; hinges: stiffness per unit length [N m/(rad m)]), ``strain`` (bar
    Green-Lagrange strain [-]), ``fold_angle_deg`` and ``fold_angle_change_deg``
    (hinge dihedral angle and its change from the rest angle [deg]).  Point data:
    ``displacement`` [m].
    """
    import meshio

    n = structure.n_nodes
    u = np.zeros(3 * n) if u is None else np.asarray(u, dtype=float).reshape(3 * n)
    points = structure.positions(u)
    nb, nh = len(structure.bars), len(structure.hinges)
    strain = structure.bar_strains(u)
    fold = structure.fold_angles(u) if nh else np.zeros(0)
    nan = np.full
    cells = [("line", structure.bars), ("line", structure.hinges[:, 1:3])]
    data = {
        "kind": [np.zeros(nb), np.ones(nh)],
        "category": [structure.bar_category.astype(float), structure.hinge_category.astype(float)],
        "stiffness": [structure.axial_rigidity, structure.hinge_stiffness],
        "strain": [strain, nan(nh, np.nan)],
        "fold_angle_deg": [nan(nb, np.nan), np.degrees(fold)],
        "fold_angle_change_deg": [nan(nb, np.nan), np.degrees(fold - structure.rest_angle)],
    }
    if triangles is not None:
        tri = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        cells.append(("triangle", tri))
        nt = len(tri)
        data["kind"].append(np.full(nt, 2.0))
        for key in ("category", "stiffness", "strain", "fold_angle_deg", "fold_angle_change_deg"):
            data[key].append(nan(nt, np.nan))
    return meshio.Mesh(points, cells, point_data={"displacement": u.reshape(n, 3)},
                       cell_data=data)


def write_bar_hinge(structure: BarHingeStructure, path: str | Path, u: np.ndarray | None = None,
                    triangles: np.ndarray | None = None) -> Path:
    """Write a bar-hinge structure (see :func:`bar_hinge_to_meshio`) to ``.vtu`` or ``.vtk``."""
    import meshio

    path = Path(path)
    ext = check_extension(path, BAR_HINGE_EXTENSIONS)
    m = bar_hinge_to_meshio(structure, u, triangles)
    if ext == ".vtk":
        _write_legacy_vtk(path, m)
    else:
        meshio.write(path, m, file_format="vtu")
    return path


def _write_legacy_vtk(path: Path, m) -> None:
    """Legacy binary VTK, file version 4.2 (readable by VTK/ParaView and meshio).

    meshio writes version 5.1 with ``vtktypeint32`` arrays that VTK cannot read, so
    the grid is converted with pyvista and written by VTK's own writer.
    """
    import pyvista as pv
    from vtkmodules.vtkIOLegacy import vtkUnstructuredGridWriter

    grid = pv.from_meshio(m)
    grid.field_data.clear()
    writer = vtkUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(grid)
    writer.SetFileTypeToBinary()
    writer.SetFileVersion(42)
    if not writer.Write():
        raise OSError(f"could not write {path}")


def read_xdmf(path: str | Path):
    """Read an XDMF file with VTK's reader into a ``pyvista.UnstructuredGrid``."""
    import pyvista as pv
    from vtkmodules.vtkIOXdmf2 import vtkXdmfReader

    reader = vtkXdmfReader()
    reader.SetFileName(str(path))
    reader.Update()
    return pv.wrap(reader.GetOutputDataObject(0))


def _xdmf_item(values: np.ndarray, number_type: str, precision: int) -> str:
    values = np.asarray(values)
    dims = " ".join(str(d) for d in values.shape)
    fmt = "%.17g" if number_type == "Float" else "%d"
    rows = "\n".join(" ".join(fmt % v for v in row) for row in values.reshape(len(values), -1))
    return (f'<DataItem Dimensions="{dims}" NumberType="{number_type}" '
            f'Precision="{precision}" Format="XML">\n{rows}\n</DataItem>')


def _write_xdmf(path: Path, mesh: KreslingMesh) -> None:
    """XDMF 3 with the data inline as XML (no HDF5 library needed), exact to the last bit."""
    n_tri = mesh.n_triangles
    parts = [
        '<?xml version="1.0"?>',
        '<Xdmf Version="3.0" xmlns:xi="http://www.w3.org/2001/XInclude">',
        "<Domain>",
        '<Grid Name="kresling" GridType="Uniform">',
        f'<Topology TopologyType="Triangle" NumberOfElements="{n_tri}" NodesPerElement="3">',
        _xdmf_item(mesh.triangles, "Int", 8),
        "</Topology>",
        '<Geometry GeometryType="XYZ">',
        _xdmf_item(mesh.points, "Float", 8),
        "</Geometry>",
    ]
    for name in MESH_CELL_DATA:
        parts += [f'<Attribute Name="{name}" AttributeType="Scalar" Center="Cell">',
                  _xdmf_item(np.asarray(getattr(mesh, name), dtype=np.int32), "Int", 4),
                  "</Attribute>"]
    parts += ["</Grid>", "</Domain>", "</Xdmf>"]
    path.write_text("\n".join(parts) + "\n", encoding="utf-8")
