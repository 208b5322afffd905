"""One registry of mesh file writers, chosen by the extension of the path (as meshio does).

Every writer takes a path and a ``meshio.Mesh`` and writes that one file; :func:`write`
checks the extension, runs the writer on a temporary file in the target directory, puts the
mark of :mod:`meshes.files` into it (the text that lets a rerun replace the file) and renames
it into place, so that a failed write never leaves a partial file; an ``OSError`` names the
target file.  Registered extensions:

* ``.vtu``: VTK XML unstructured grid, written by meshio;
* ``.vtk``: legacy binary VTK, file version 4.2, written by VTK itself through pyvista
  (meshio writes version 5.1 with ``vtktypeint32`` arrays that VTK cannot read);
* ``.xdmf``: XDMF 3 with the data inline as XML, exact to the last bit (no HDF5 library):
  one cell block, integer and float point and cell data (:mod:`meshes._xdmf`);
* ``.msh``: Gmsh 2.2 (ASCII), the physical and geometrical tags from the cell data
  ``"group"`` (or ``"gmsh:physical"``) and the group names from the field data; point data
  and the other cell-data arrays are not written (meshio 5.3 writes ASCII ``$NodeData`` of
  numpy-2 scalars as ``np.float64(...)``, which no reader can read).

:func:`write_time_series` writes a ``.pvd`` collection (a ParaView time series): one ``.vtu``
per step in the sibling directory ``<stem>_steps/`` and the ``.pvd`` that lists them.

meshio, pyvista and VTK are imported by the writers that need them.  Coordinates and data are
written as given: the writers know no units.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from .files import atomic_file, has_mark

__all__ = [
    "WRITERS",
    "Writer",
    "check_time_series_path",
    "register_writer",
    "registered_writer",
    "series_step_files",
    "unregister_writer",
    "write",
    "write_time_series",
]

#: A writer: ``writer(path, mesh)`` writes the ``meshio.Mesh`` ``mesh`` to ``path``.
Writer = Callable[[Path, Any], None]


def _write_vtu(path: Path, mesh: Any) -> None:
    """VTK XML unstructured grid (meshio, zlib-compressed binary)."""
    import meshio

    meshio.write(path, mesh, file_format="vtu")


def _write_legacy_vtk(path: Path, mesh: Any) -> None:
    """Legacy binary VTK, file version 4.2 (readable by VTK/ParaView and meshio).

    meshio writes version 5.1 with ``vtktypeint32`` arrays that VTK cannot read, so the grid
    is converted with pyvista and written by VTK's own writer (without the field data).  The
    point data keep their dtype (``pyvista.from_meshio`` would make them float64).
    """
    import pyvista as pv
    from vtkmodules.vtkIOLegacy import vtkUnstructuredGridWriter

    grid = pv.from_meshio(mesh)
    grid.field_data.clear()
    for name, values in mesh.point_data.items():
        grid.point_data[name] = np.asarray(values)
    writer = vtkUnstructuredGridWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(grid)
    writer.SetFileTypeToBinary()
    writer.SetFileVersion(42)
    _vtk_write(writer, path)


def _vtk_write(writer: Any, path: Path) -> None:
    """``writer.Write()`` without VTK's error window; a failure as ``OSError`` naming ``path``.

    VTK keeps no errno: a stream that failed while writing (``OutOfDiskSpaceError``, also
    for a file-size limit) is reported as ``ENOSPC``, any other failure as ``EIO``.
    """
    from vtkmodules.vtkCommonCore import vtkObject
    from vtkmodules.vtkCommonMisc import vtkErrorCode

    shown = vtkObject.GetGlobalWarningDisplay()
    vtkObject.GlobalWarningDisplayOff()
    try:
        ok = writer.Write()
    finally:
        vtkObject.SetGlobalWarningDisplay(shown)
    if not ok:
        code = (
            errno.ENOSPC if writer.GetErrorCode() == vtkErrorCode.OutOfDiskSpaceError else errno.EIO
        )
        raise OSError(code, os.strerror(code), str(path))


def _write_xdmf(path: Path, mesh: Any) -> None:
    """XDMF 3 with the data inline as XML (see :func:`meshes._xdmf.xdmf_text`)."""
    from ._xdmf import xdmf_text

    path.write_text(xdmf_text(mesh), encoding="utf-8")


def _write_msh(path: Path, mesh: Any) -> None:
    """Gmsh 2.2 (ASCII) with the physical groups of the cell data ``"group"``.

    Only the points, the cells, their tags and the field data (group names) are written.

    Raises
    ------
    ValueError
        If the mesh has neither a ``"group"`` nor a ``"gmsh:physical"`` cell-data array.
    """
    import meshio

    key = next((k for k in ("group", "gmsh:physical") if k in mesh.cell_data), None)
    if key is None:
        raise ValueError(
            '.msh needs the physical group of every cell: a "group" (or '
            '"gmsh:physical") cell-data array'
        )
    group = [np.asarray(g) for g in mesh.cell_data[key]]
    tags = meshio.Mesh(
        mesh.points,
        mesh.cells,
        cell_data={"gmsh:physical": group, "gmsh:geometrical": group},
        field_data=mesh.field_data,
    )
    meshio.write(path, tags, file_format="gmsh22", binary=False)


_WRITERS: dict[str, Writer] = {
    ".vtu": _write_vtu,
    ".vtk": _write_legacy_vtk,
    ".xdmf": _write_xdmf,
    ".msh": _write_msh,
}

#: The registered writers by lower-case extension (read-only; see :func:`register_writer`).
WRITERS: Mapping[str, Writer] = MappingProxyType(_WRITERS)


def _extension(ext: str) -> str:
    key = str(ext).lower()
    if len(key) < 2 or not key.startswith(".") or any(c in key[1:] for c in "./\\"):
        raise ValueError(
            f"an extension is a dot and a name without dots, such as .vtu, got {ext!r}"
        )
    return key


def register_writer(ext: str, func: Writer, *, replace: bool = False) -> None:
    """Register ``func(path, mesh)`` as the writer of the extension ``ext`` (such as ``".vtp"``).

    Raises
    ------
    ValueError
        If ``ext`` is not a dot and a name, or already has a writer and ``replace`` is false.
    TypeError
        If ``func`` is not callable.
    """
    key = _extension(ext)
    if not callable(func):
        raise TypeError(f"the writer of {key} must be callable, got {func!r}")
    if key in _WRITERS and not replace:
        raise ValueError(
            f"{key} already has a writer ({_WRITERS[key].__name__}); "
            "pass replace=True to replace it"
        )
    _WRITERS[key] = func


def unregister_writer(ext: str) -> Writer:
    """Remove the writer of ``ext`` and return it (KeyError if it has none)."""
    key = _extension(ext)
    if key not in _WRITERS:
        raise KeyError(f"no writer is registered for {key}")
    return _WRITERS.pop(key)


@contextmanager
def registered_writer(ext: str, func: Writer) -> Iterator[None]:
    """Register ``func`` for ``ext`` inside a ``with`` block, then restore the previous state."""
    key = _extension(ext)
    previous = _WRITERS.get(key)
    register_writer(key, func, replace=True)
    try:
        yield
    finally:
        if previous is None:
            _WRITERS.pop(key, None)
        else:
            _WRITERS[key] = previous


def write(
    path: str | Path, mesh: Any, *, allowed: tuple[str, ...] | None = None, option: str = "path"
) -> Path:
    """Write ``mesh`` (a ``meshio.Mesh``) to ``path`` with the writer of its extension.

    The writer writes a temporary file in the directory of ``path`` (same suffix), which is
    marked (:func:`meshes.files.add_mark`), flushed to disk, given the permissions of an
    ordinary new file (``0o666 & ~umask``) and renamed to ``path``; on any exception the
    temporary file is removed and ``path`` is left as it was (an ``OSError`` names
    ``path``).  The directory must exist.

    Parameters
    ----------
    path : str or Path
        Output file; the extension (case-insensitive) selects the writer.
    mesh : meshio.Mesh
        Points and data as they are to be stored (the writers do not convert units).
    allowed : tuple of str, optional
        Extensions accepted here (default: every registered one).
    option : str
        Name of the parameter or command-line option that gave ``path``, for the error.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ValueError
        If the extension is not in ``allowed`` or has no registered writer; the message
        names ``option`` and the accepted extensions.
    """
    path = Path(path)
    accepted = tuple(WRITERS) if allowed is None else tuple(e.lower() for e in allowed)
    ext = path.suffix.lower()
    if ext not in accepted:
        raise ValueError(f"{option} must end in one of {', '.join(accepted)}, got {str(path)!r}")
    if ext not in _WRITERS:
        raise ValueError(
            f"{option}: no writer is registered for {ext} (registered: {', '.join(WRITERS)})"
        )
    _atomic(path, _WRITERS[ext], mesh)
    return path


def _atomic(path: Path, writer: Callable[[Path, Any], None], data: Any) -> None:
    """``writer(tmp, data)`` on a temporary file next to ``path``, marked and renamed to
    ``path`` (:func:`meshes.files.atomic_file`)."""
    with atomic_file(path) as tmp:
        writer(tmp, data)


def check_time_series_path(path: str | Path, option: str = "path") -> Path:
    """Check that ``path`` can name a time series: a ``.pvd`` whose ``<stem>_steps`` is no file.

    Cheap and without side effects, to be called before any work starts.

    Raises
    ------
    ValueError
        Naming ``option``: another extension, or ``<stem>_steps`` exists and is not a directory.
    """
    path = Path(path)
    if path.suffix.lower() != ".pvd":
        raise ValueError(f"{option} must end in .pvd, got {str(path)!r}")
    steps = path.with_name(f"{path.stem}_steps")
    if (steps.exists() or steps.is_symlink()) and not steps.is_dir():
        raise ValueError(
            f"{option} {str(path)!r}: {str(steps)!r} (the directory of the steps) is a file"
        )
    return path


def write_time_series(
    path: str | Path, meshes: Sequence[Any], times: Sequence[float], *, option: str = "path"
) -> Path:
    """Write ``meshes`` (``meshio.Mesh``) as a ParaView time series ``path`` (``.pvd``).

    Step ``i`` goes to ``<stem>_steps/<stem>_<i>.vtu`` (``i`` with at least 3 digits) next to
    ``path``, each file through :func:`write` (atomically); the directory is created if needed
    and older ``<stem>_<digits>.vtu`` files in it that are not part of this series and carry
    the mark of :mod:`meshes.files` (written by kresling) are removed once the collection is
    written.  The ``.pvd``, a ``VTKFile`` of type ``Collection`` with one
    ``DataSet`` (``timestep``, ``part="0"``, ``file`` relative to the ``.pvd``) per step, is
    written last and atomically, so that it never lists a missing step.  A failed write (a
    full disk) removes the step files this call created and raises an ``OSError`` naming
    the file.

    Parameters
    ----------
    path : str or Path
        The ``.pvd`` file (its directory must exist).
    meshes : sequence of meshio.Mesh
        One mesh per step, written as given.
    times : sequence of float
        The time value of every step: finite and strictly increasing (any unit).
    option : str
        Name of the parameter or option that gave ``path``, for the errors.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ValueError
        Naming ``option``: not a ``.pvd``, ``<stem>_steps`` is a file, no mesh, as many times
        as meshes, or times that are not finite and increasing.
    """
    import xml.etree.ElementTree as ET

    path = check_time_series_path(path, option)
    meshes = list(meshes)
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or len(meshes) < 1 or len(meshes) != len(t):
        raise ValueError(
            f"{option}: a time series needs one time per mesh and at least one mesh, "
            f"got {len(meshes)} meshes and {t.size} times"
        )
    if not np.isfinite(t).all() or (np.diff(t) <= 0).any():
        raise ValueError(f"{option}: the times must be finite and increasing, got {t.tolist()}")
    width = max(3, len(str(len(meshes) - 1)))
    names = [f"{path.stem}_{i:0{width}d}.vtu" for i in range(len(meshes))]
    steps = path.with_name(f"{path.stem}_steps")
    _write_steps(steps, names, meshes, option)
    root = ET.Element(
        "VTKFile", {"type": "Collection", "version": "0.1", "byte_order": "LittleEndian"}
    )
    collection = ET.SubElement(root, "Collection")
    for name, time_value in zip(names, t, strict=True):
        ET.SubElement(
            collection,
            "DataSet",
            {"timestep": repr(float(time_value)), "part": "0", "file": f"{steps.name}/{name}"},
        )
    ET.indent(root)
    text = ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"
    _atomic(path, lambda tmp, data: tmp.write_text(data, encoding="utf-8"), text)
    for old in series_step_files(path):
        if old.name not in names and has_mark(old):
            old.unlink()
    return path


def _write_steps(steps: Path, names: list[str], meshes: list[Any], option: str) -> None:
    """Write ``meshes`` as ``steps/<name>`` (:func:`write`); on an error, the files that did
    not exist before (and ``steps``, if this call made it and it is empty) are removed."""
    made_dir = not steps.exists()
    steps.mkdir(exist_ok=True)
    new: list[Path] = []
    try:
        for name, mesh in zip(names, meshes, strict=True):
            target = steps / name
            fresh = not os.path.lexists(target)
            write(target, mesh, allowed=(".vtu",), option=option)
            if fresh:
                new.append(target)
    except BaseException:
        for target in new:
            target.unlink(missing_ok=True)
        if made_dir:
            with contextlib.suppress(OSError):
                steps.rmdir()
        raise


def series_step_files(path: str | Path) -> list[Path]:
    """The existing step files of the time series ``path`` (``<stem>_steps/<stem>_<i>.vtu``).

    Those :func:`write_time_series` may replace or, if they carry the mark of
    :mod:`meshes.files`, remove; files of other names in ``<stem>_steps/`` are never touched.
    """
    path = Path(path)
    steps = path.with_name(f"{path.stem}_steps")
    step = re.compile(rf"{re.escape(path.stem)}_\d+\.vtu")
    try:
        entries = sorted(steps.iterdir()) if steps.is_dir() and not steps.is_symlink() else []
    except OSError:
        return []
    return [p for p in entries if step.fullmatch(p.name) and (p.is_file() or p.is_symlink())]
