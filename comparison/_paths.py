"""Checks, before any work, of the paths a command will write.

A path that can never work (a name longer than ``NAME_MAX``, a path longer than
``PATH_MAX``, a missing or read-only parent) is bad input; a single output file is replaced
only if it carries the mark of :mod:`meshes.files` (written by kresling) or the command got
``--force`` (docs/report_reliability.md).  Each check raises a one-line ``ValueError``
naming the option.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

from meshes.files import has_mark

__all__ = [
    "NAME_MAX",
    "PATH_MAX",
    "check_dir_name",
    "check_output_dir",
    "check_output_file",
    "check_path_length",
    "check_replaceable_files",
]

#: Longest file name [bytes] where the file system does not tell (Linux ``NAME_MAX``).
NAME_MAX = 255
#: Longest path [bytes] including the terminating NUL (Linux ``PATH_MAX``).
PATH_MAX = 4096
#: Bytes that the temporary directory ``.NAME.tmp-PID-XXXXXXXX`` adds to a directory's name
#: (a PID has at most 7 digits on Linux).
TMP_DIR_NAME_EXTRA = len("..tmp--") + 7 + 8


def _describe_parent(parent: Path) -> str | None:
    """Why files cannot be created in ``parent`` (None if they can)."""
    if not parent.exists():
        ancestor = parent
        while not ancestor.exists() and ancestor != ancestor.parent:
            ancestor = ancestor.parent
        if ancestor.exists() and not ancestor.is_dir():
            return f"{ancestor} is a file, not a directory"
        return f"directory {parent} does not exist"
    if not parent.is_dir():
        return f"{parent} is a file, not a directory"
    try:  # a real probe: permission bits say nothing for root or on read-only mounts
        fd, probe = tempfile.mkstemp(prefix=".kresling-probe-", dir=parent)
    except OSError as exc:
        return f"directory {parent} is not writable ({exc.strerror})"
    os.close(fd)
    os.unlink(probe)
    return None


def _shown(text: str, width: int = 120) -> str:
    """``text`` cut to about ``width`` characters for a one-line message: the start of its
    directory, ``...`` and its file name (itself cut in the middle if it is that long)."""
    if len(text) <= width:
        return text
    head, name = os.path.split(text)
    if len(name) > width // 2:
        name = f"{name[: width // 4]}...{name[-width // 4 :]}"
    keep = max(0, width - len(name) - 4)
    return f"{head[:keep]}.../{name}" if head else name


def _limit(path: str, name: str, default: int) -> int:
    """``os.pathconf`` of the nearest existing ancestor of ``path`` (``default`` if unknown)."""
    ancestor = Path(path)
    for _ in range(64):
        try:
            if ancestor.exists():
                return int(os.pathconf(ancestor, name)) or default
        except (OSError, ValueError):
            return default
        if ancestor == ancestor.parent:
            break
        ancestor = ancestor.parent
    return default


def check_path_length(path: str | Path, option: str) -> None:
    """Refuse a path that can never be written (one-line ``ValueError`` naming ``option``).

    Every component of ``path`` must fit ``NAME_MAX`` of its file system (255 bytes where
    it does not tell) and the absolute path ``PATH_MAX`` (4096 bytes with its NUL).
    Checked first: longer names make ``stat`` itself fail.
    """
    text = str(path)
    raw = os.fsencode(text)
    try:
        full = os.fsencode(os.path.abspath(text))
    except OSError:  # the current directory was deleted
        full = raw
    head = os.fsdecode(full[: PATH_MAX - 1]).rsplit("/", 1)[0] or "/"
    name_max = _limit(head, "PC_NAME_MAX", NAME_MAX)
    for part in raw.split(b"/"):
        if len(part) > name_max:
            raise ValueError(
                f"{option} {_shown(text)!r} can never be written: the name "
                f"{_shown(os.fsdecode(part), 40)!r} has {len(part)} bytes, more than the "
                f"{name_max} a file name may have here"
            )
    path_max = _limit(head, "PC_PATH_MAX", PATH_MAX)
    if len(full) >= path_max:
        raise ValueError(
            f"{option} {_shown(text)!r} can never be written: the path has {len(full)} "
            f"bytes, more than the {path_max - 1} a path may have"
        )


def check_dir_name(text: str, option: str) -> None:
    """Refuse an output directory whose temporary name beside it cannot exist."""
    name = os.fsencode(os.path.basename(os.path.normpath(text)))
    try:
        parent = os.path.dirname(os.path.abspath(text))
    except OSError:  # the current directory was deleted
        parent = "/"
    limit = _limit(parent, "PC_NAME_MAX", NAME_MAX)
    if len(name) + TMP_DIR_NAME_EXTRA > limit:
        raise ValueError(
            f"{option} {_shown(text)!r} cannot be created: its name has {len(name)} bytes, "
            f"more than the {limit - TMP_DIR_NAME_EXTRA} an output directory may have (its "
            f"temporary directory .NAME.tmp-PID-XXXXXXXX must fit in {limit})"
        )


def check_replaceable_files(paths: Iterable[str | Path], option: str, force: bool = False) -> None:
    """Refuse to replace an existing file that kresling did not write, unless ``force``.

    A file is kresling's if it carries the mark of :mod:`meshes.files`
    (:func:`meshes.files.has_mark`).  Raises a one-line ``ValueError`` naming ``option``,
    the file(s) and ``--force``.
    """
    if force:
        return
    foreign = [str(p) for p in paths if os.path.lexists(p) and not has_mark(p)]
    if not foreign:
        return
    shown = ", ".join(repr(_shown(p)) for p in foreign[:3]) + (", ..." if len(foreign) > 3 else "")
    raise ValueError(
        f"{option}: {shown} already exists and was not written by kresling (it has no "
        f"kresling mark); it is never replaced: choose another {option}, move the file away, "
        f"or add --force to replace it"
    )


def check_output_file(
    path: str | Path, option: str, *, force: bool = False, resumable: bool = False
) -> Path:
    """Check, before any work starts, that a file can be written at ``path``.

    The path must fit the system's limits (:func:`check_path_length`); the parent
    directory must exist and be writable; ``path`` must not be an existing directory, nor
    an existing file that cannot be overwritten, nor (unless ``force`` or ``resumable``) an
    existing file kresling did not write (:func:`check_replaceable_files`).  Raises
    ``ValueError`` with one line naming ``option`` otherwise.

    Parameters
    ----------
    path : str or Path
    option : str
        The option that gave ``path``, for the message.
    force : bool
        Replace an existing file without the kresling mark (the ``--force`` option).
    resumable : bool
        ``path`` is a file the command reads back and continues (``sweep --out``'s CSV, the
        FE snap's ``--checkpoint``), with checks of its own: not checked for the mark.
    """
    text = str(path)
    if not text.strip():
        raise ValueError(f"{option} must be a file path, got an empty string")
    check_path_length(text, option)
    path = Path(text)
    if path.is_dir():
        raise ValueError(f"{option} {text!r} is a directory; give a file path")
    parent = path.parent if str(path.parent) else Path(".")
    reason = _describe_parent(parent)
    if reason is not None:
        raise ValueError(f"{option} {text!r} cannot be written: {reason}")
    if path.exists() and not path.is_file():
        raise ValueError(
            f"{option} {text!r} is not a regular file (a device or a pipe); give a file path"
        )
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"{option} {text!r} cannot be written: the file is read-only")
    if not resumable:
        check_replaceable_files([path], option, force)
    return path


def check_output_dir(path: str | Path, option: str) -> Path:
    """Check, before any work starts, that ``path`` can be a directory of output files.

    ``path`` may exist as a writable directory, or not exist with a writable parent
    (it is then created by the writer).  A regular file is refused, never replaced.
    """
    text = str(path)
    if not text.strip():
        raise ValueError(f"{option} must be a directory path, got an empty string")
    check_path_length(text, option)
    path = Path(text)
    if path.exists() or path.is_symlink():
        if not path.is_dir():
            raise ValueError(f"{option} {text!r} is a file, not a directory; give a directory")
        reason = _describe_parent(path)
        if reason is not None:
            raise ValueError(f"{option} {text!r} cannot be written: {reason}")
        return path
    parent = path.parent if str(path.parent) else Path(".")
    reason = _describe_parent(parent)
    if reason is not None:
        raise ValueError(f"{option} {text!r} cannot be created: {reason}")
    return path
