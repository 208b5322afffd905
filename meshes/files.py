"""Output files written whole or not at all, and the mark that says kresling wrote them.

:func:`atomic_file` yields a temporary file beside the target; the caller's writer fills it,
then it gets the mark (:func:`add_mark`), is flushed to disk (``fsync``), given the
permissions of an ordinary new file (``0o666 & ~umask``) and renamed over the target.  On any
exception the temporary file is removed and the target is left as it was, so that a full
disk leaves neither a ``.tmp`` nor a 0-byte nor a half-written file; an ``OSError`` that names
no file (a failed ``write``) or the temporary one is raised again naming the target
(:func:`named_error`).

The mark is the text :data:`MARK`, put where each format allows free text:

* XML (``.svg``, ``.vtu``, ``.xdmf``, ``.pvd``, ...): a comment right after the XML declaration;
* legacy VTK (``.vtk``): the header (the second line);
* Gmsh (``.msh``): a ``$Comments`` section after ``$EndMeshFormat`` (readers skip sections
  they do not know);
* matplotlib figures (``.png``, ``.pdf``, ``.svg``): the ``Software`` / ``Creator`` metadata
  (:func:`figure_metadata`, given to ``savefig``).

:func:`has_mark` looks for it in the first :data:`HEAD_BYTES` of a file (the last
:data:`TAIL_BYTES` too for a PDF, whose metadata come last).  The command line replaces an
existing output file only if it carries the mark (``comparison._io.check_output_file``).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = [
    "MARK",
    "OutputNotWritten",
    "add_mark",
    "atomic_file",
    "errors_naming",
    "figure_metadata",
    "has_mark",
    "named_error",
    "save_figure",
    "umask",
    "write_bytes",
]

#: The text that marks a file written by kresling (a rerun may replace such a file).
MARK = "written by kresling; a rerun of kresling may replace this file"
#: Bytes read from the start of a file to find the mark.
HEAD_BYTES = 8192
#: Bytes read from the end of a PDF to find the mark (its Info dictionary).
TAIL_BYTES = 65536
#: Extensions of XML formats, marked by a comment.
XML_EXTENSIONS = (".svg", ".vtu", ".vtp", ".vts", ".vtr", ".vti", ".pvtu", ".xdmf", ".xmf", ".pvd")
#: Longest file-name prefix of a temporary file [bytes] (the target's name is cut to it).
TMP_PREFIX_BYTES = 200


class OutputNotWritten(OSError):
    """A computed result whose output file could not be written.

    An ``OSError`` naming the file (``filename``); ``result`` holds what was computed, so that
    a caller can report it before the error.
    """

    def __init__(self, exc: OSError, result: object) -> None:
        super().__init__(exc.errno, exc.strerror or str(exc), exc.filename)
        self.result = result


def umask() -> int:
    """The process umask, read without changing it where /proc tells it (Linux >= 4.7)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def named_error(exc: OSError, path: str | Path, tmp: str | Path | None = None) -> OSError:
    """``exc`` naming ``path`` if it named no file or the temporary file ``tmp``.

    ``BrokenPipeError`` (standard output closed) is returned unchanged.
    """
    if isinstance(exc, BrokenPipeError):
        return exc
    if exc.filename is not None and (tmp is None or str(exc.filename) != str(tmp)):
        return exc
    named = OSError(exc.errno, exc.strerror or str(exc), str(path))
    named.__cause__ = exc
    return named


@contextmanager
def errors_naming(path: str | Path) -> Iterator[None]:
    """Raise an ``OSError`` of the block that names no file as one naming ``path``."""
    try:
        yield
    except OSError as exc:
        error = named_error(exc, path)
        if error is exc:
            raise
        raise error from exc


def figure_metadata(fmt: str) -> dict[str, str]:
    """The ``metadata=`` of ``Figure.savefig`` carrying the mark, for ``fmt`` (png, pdf, svg)."""
    return {"Software" if fmt.lower().lstrip(".") == "png" else "Creator": MARK}


def has_mark(path: str | Path) -> bool:
    """Whether the regular file ``path`` carries :data:`MARK` (False if it cannot be read;
    a device, a pipe or a directory is never opened)."""
    needle = MARK.encode()
    if not os.path.isfile(path):
        return False
    try:
        with open(path, "rb") as fh:
            if needle in fh.read(HEAD_BYTES):
                return True
            if Path(path).suffix.lower() != ".pdf":
                return False
            size = os.fstat(fh.fileno()).st_size
            fh.seek(max(0, size - TAIL_BYTES))
            return needle in fh.read()
    except OSError:
        return False


def _splice(path: Path, start: int, end: int, text: bytes) -> None:
    """Replace bytes ``[start, end)`` of the file ``path`` by ``text``."""
    with open(path, "r+b") as fh:
        fh.seek(end)
        rest = fh.read()
        fh.seek(start)
        fh.write(text + rest)
        fh.truncate()


def add_mark(path: str | Path, suffix: str | None = None) -> bool:
    """Put :data:`MARK` into the written file ``path``, by its format; False if it has no place.

    Parameters
    ----------
    path : str or Path
        The file, complete.
    suffix : str, optional
        Its format's extension (default: the extension of ``path``).
    """
    path = Path(path)
    ext = (suffix or path.suffix).lower()
    with open(path, "rb") as fh:
        head = fh.read(HEAD_BYTES)
    if ext in XML_EXTENSIONS:
        end = head.find(b"?>") + 2 if head.startswith(b"<?xml") else 0
        if head.startswith(b"<?xml") and end < 2:
            return False
        comment = f"<!-- {MARK} -->".encode()
        _splice(path, end, end, (b"\n" + comment) if end else (comment + b"\n"))
        return True
    if ext == ".vtk" and head.startswith(b"# vtk DataFile"):
        first = head.find(b"\n") + 1
        second = head.find(b"\n", first)
        if first < 1 or second < 0:
            return False
        _splice(path, first, second, MARK.encode())
        return True
    if ext == ".msh":
        anchor = head.find(b"$EndMeshFormat\n")
        if anchor < 0:
            return False
        at = anchor + len(b"$EndMeshFormat\n")
        _splice(path, at, at, f"$Comments\n{MARK}\n$EndComments\n".encode())
        return True
    return False


def _tmp_prefix(name: str) -> str:
    """``.NAME.`` with NAME cut to :data:`TMP_PREFIX_BYTES` (the temporary name must fit)."""
    raw = os.fsencode(name)[:TMP_PREFIX_BYTES]
    return f".{raw.decode('utf-8', 'ignore')}."


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_file(path: str | Path, *, mark: bool = True) -> Iterator[Path]:
    """Yield a temporary file beside ``path`` that replaces ``path`` when the block succeeds.

    Parameters
    ----------
    path : str or Path
        The target file; its directory must exist.
    mark : bool
        Put :data:`MARK` into the file (:func:`add_mark`, by the extension of ``path``)
        before the rename.

    Raises
    ------
    OSError
        Any error of the block or of the commit, naming ``path`` when it named no file or
        the temporary one; the temporary file is removed and ``path`` is untouched.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    try:
        fd, name = tempfile.mkstemp(
            prefix=_tmp_prefix(path.name), suffix=path.suffix, dir=directory
        )
    except OSError as exc:
        raise named_error(exc, path) from None
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        if mark:
            add_mark(tmp, path.suffix)
        _fsync(tmp)
        os.chmod(tmp, 0o666 & ~umask())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        error = named_error(exc, path, tmp)
        if error is exc:
            raise
        raise error from exc
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def save_figure(fig, path: str | Path, *, dpi: int, fmt: str | None = None) -> Path:
    """``fig.savefig`` (matplotlib) to ``path`` atomically (:func:`atomic_file`), with
    :data:`MARK` in its metadata (:func:`figure_metadata`); ``fmt`` defaults to the extension
    of ``path`` (png if it has none).  Returns ``path``."""
    path = Path(path)
    fmt = fmt or path.suffix.lstrip(".").lower() or None
    with atomic_file(path, mark=False) as tmp:
        fig.savefig(tmp, dpi=dpi, format=fmt, metadata=figure_metadata(fmt or "png"))
    return path


def write_bytes(path: str | Path, data: bytes, *, mark: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically (:func:`atomic_file`); returns ``path``."""
    with atomic_file(path, mark=mark) as tmp, open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
    return Path(path)
