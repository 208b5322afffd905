"""Atomic file and directory writes: a failed run never leaves half-written output.

Output directories (``kresling report --out DIR``, ``kresling run SCENE --out DIR``)
follow these rules (docs/report_reliability.md):

* the tool replaces a directory only if it wrote it itself: every directory written by
  :func:`atomic_directory` holds a small stamp file (``.kresling-report``,
  ``.kresling-run``) whose first line names the kind and version of the writer.  Any
  other existing non-empty directory is refused, with a message saying how to proceed;
  an existing empty directory is used.  A regular file is never replaced by a
  directory, nor a directory by a file;
* the stamp also lists every entry the writer made (relative paths, files and directories
  at every depth): a stamped directory to which the user has since added a file of their
  own, anywhere in its tree, is refused too (move it out).  A stamp of version 1 (older
  kresling) lists the top-level entries only: there a nested entry counts as the tool's only
  if its status-change time (``ctime``) is not later than the stamp's; any entry created,
  moved in or changed since is refused;
* the current directory (or one of its parents) is never replaced: the shell of the
  user would be left in a deleted directory;
* the directory is built next to the target as ``.NAME.tmp-PID-XXXXXXXX`` and renamed
  into place; the previous report is moved to ``.NAME.old-PID-XXXXXXXX`` and removed
  after the rename.  Directories are created with mode ``0o777`` masked by the umask
  (``tempfile.mkdtemp`` would give ``0o700``);
* leftovers of an interrupted run (``SIGKILL``, power loss) are removed by the next run
  into the same target when the process named by their PID no longer exists, or when
  they carry no PID (older versions) and are older than :data:`STALE_AFTER_S`.  Only
  directories that are empty or hold a stamp are ever removed.  The PID test assumes
  one host per file system; on a shared file system a leftover of another host's live
  run is kept until its PID is free here as well.

Single output files (``pattern --out``, ``mesh --out``, figures, ``--vtk``) follow
:func:`comparison._paths.check_output_file`: an existing file is replaced only if it
carries the mark of :mod:`meshes.files` (written by kresling) or the command got
``--force``.  Paths that can never work (a name longer than ``NAME_MAX``, a path longer
than ``PATH_MAX``) are refused before any work.  A write that fails (a full disk) raises
an ``OSError`` naming the file and leaves no temporary or partial file.
"""

from __future__ import annotations

import errno
import os
import re
import secrets
import shutil
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from meshes.files import atomic_file, errors_naming

from ._paths import (  # noqa: F401 (re-exported: the path checks of every command)
    NAME_MAX,
    PATH_MAX,
    check_dir_name,
    check_output_dir,
    check_output_file,
    check_path_length,
    check_replaceable_files,
)
from ._signals import (  # noqa: F401 (no_petsc_signal_handlers re-exported)
    checkpoint,
    deferred,
    no_petsc_signal_handlers,
    on_terminate,
)

#: Version line written into the stamp file of every output directory (2: the whole tree
#: is listed; 1: the top-level entries only).
STAMP_VERSION = "2"
#: Stamp file of a report directory (``kresling report``).
REPORT_STAMP = ".kresling-report"
#: Stamp file of a scene output directory (``kresling run``).
RUN_STAMP = ".kresling-run"
#: Leftover temporary directories without a PID are removed after this age [s].
STALE_AFTER_S = 3600.0
#: errno values of a write that failed for lack of room or of the device.
WRITE_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO, errno.EROFS})


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and an atomic rename.

    The file gets mode ``0o666`` masked by the umask, like ``open(path, "w")``; the
    directory is created if needed.  A failed write (a full disk) raises an ``OSError``
    naming ``path`` and leaves ``path`` as it was, with no temporary file.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_file(path, mark=False) as tmp, open(tmp, "w") as fh:
        fh.write(text)
        fh.flush()
    return path


# ------------------------------------------------------------------ output directories
def _is_cwd_or_parent(path: Path) -> bool:
    try:
        cwd = Path.cwd().resolve()
    except OSError:  # the current directory was deleted
        return False
    return cwd == path or path in cwd.parents


def _stamp_of(path: Path) -> str | None:
    """The kind written in the stamp of directory ``path`` (None: no stamp)."""
    for name in (REPORT_STAMP, RUN_STAMP):
        stamp = path / name
        if stamp.is_file() and not stamp.is_symlink():
            return name
    return None


def check_replaceable_dir(path: str | Path, option: str, stamp: str) -> Path:
    """Check that the output directory ``path`` may be (re)written by a writer of ``stamp``.

    Allowed: no such path, an empty directory, or a directory holding the file
    ``stamp`` (written by this tool).  Refused with one-line ``ValueError`` naming
    ``option``: a file or a symbolic link where a directory is expected, a directory
    with other content, the current directory or one of its parents.
    """
    text = str(path)
    if text.strip():
        check_path_length(text, option)
        check_dir_name(text, option)
    path = Path(text)
    if path.is_symlink():
        raise ValueError(
            f"{option} {text!r} is a symbolic link; give the directory itself or another {option}"
        )
    if not path.exists():
        return path
    if not path.is_dir():
        raise ValueError(
            f"{option} {text!r} is a file, not a directory; choose another "
            f"{option} or remove the file"
        )
    resolved = path.resolve()
    # A directory made read-only (chmod a-w) is refused even for root, who could replace it.
    if path.stat().st_mode & 0o222 == 0 or not os.access(path, os.W_OK | os.X_OK):
        raise ValueError(
            f"{option} {text!r} is a read-only directory; choose another "
            f"{option} or make it writable"
        )
    parent = resolved.parent
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(
            f"{option} {text!r} cannot be replaced: directory {parent} is not writable"
        )
    if _is_cwd_or_parent(resolved):
        raise ValueError(
            f"{option} {text!r} is the current directory or one of its parents; "
            f"choose a new directory, e.g. {option} report"
        )
    try:
        empty = next(resolved.iterdir(), None) is None
    except OSError as exc:
        raise ValueError(f"{option} {text!r} cannot be read ({exc.strerror})") from None
    if empty:
        return path
    found = _stamp_of(resolved)
    if found == stamp:
        foreign = _foreign_entries(resolved, stamp)
        if foreign:
            shown = ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")
            raise ValueError(
                f"{option} {text!r} is an earlier kresling output that now also "
                f"holds files kresling did not write ({shown}); move them out, or "
                f"choose another {option}"
            )
        return path
    what = "written by another kresling command" if found is not None else "not written by kresling"
    if found is None and stamp == REPORT_STAMP and _looks_like_old_report(resolved):
        what = "that looks like a report of an older kresling (it has no stamp file)"
    raise ValueError(
        f"{option} {text!r} is a non-empty directory {what}; choose another "
        f"{option} or remove it first (it is never replaced)"
    )


def _stamp_text(stamp: str, names: list[str] | None = None) -> str:
    """The stamp file: a version line, then every entry the writer made (relative paths)."""
    lines = [f"{stamp.lstrip('.')} output, stamp version {STAMP_VERSION}"]
    lines += sorted(names or [])
    return "\n".join(lines) + "\n"


def _tree(root: Path) -> list[str]:
    """Every entry below ``root`` (files, directories, links; not followed), as relative
    POSIX paths.  ``OSError`` if a directory of the tree cannot be read."""

    def fail(exc: OSError) -> None:
        raise exc

    found = []
    for top, dirs, files in os.walk(root, onerror=fail):
        rel = Path(top).relative_to(root).as_posix()
        found += [name if rel == "." else f"{rel}/{name}" for name in dirs + files]
    return found


def _read_stamp(path: Path) -> tuple[int, set[str], float]:
    """The version, the listed entries and the ``ctime`` [s] of the stamp file ``path``."""
    text = path.read_text(encoding="utf-8", errors="surrogateescape")
    first, *listed = text.split("\n")
    version = re.search(r"stamp version (\d+)\s*$", first)
    return (int(version.group(1)) if version else 1), set(listed), path.lstat().st_ctime


def _foreign_entries(path: Path, stamp: str) -> list[str]:
    """Entries of the stamped directory ``path``, at any depth, that kresling did not write.

    Version 2 stamps list the whole tree: an entry not listed is foreign.  Version 1 stamps
    list the top-level entries only: a top-level entry not listed is foreign, and so is a
    nested entry whose ``ctime`` is later than the stamp's (created, moved in or changed
    after the stamp was written).  A stamp with no listing (written while the directory was
    being built) lists nothing to protect: every entry but the stamp is foreign.  A stamp or
    a directory that cannot be read makes the whole directory foreign.
    """
    try:
        version, listed, written = _read_stamp(path / stamp)
        present = [e for e in _tree(path) if e != stamp]
        if version >= 2:
            return sorted(e for e in present if e not in listed)
        return sorted(
            e
            for e in present
            if ("/" not in e and e not in listed)
            or ("/" in e and (path / e).lstat().st_ctime > written)
        )
    except OSError:
        return ["(a stamp or a directory that cannot be read)"]


def _looks_like_old_report(path: Path) -> bool:
    """A report written before stamps existed (never replaced: only named in the message)."""
    return (path / "index.html").is_file() and (path / "results.json").is_file()


_LEFTOVER = re.compile(r"^\.(?P<name>.+)\.(?:tmp|old)-(?:(?P<pid>\d+)-)?[A-Za-z0-9_]+$")


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    except OSError as exc:
        return exc.errno != errno.ESRCH
    return True


def leftover_dirs(path: str | Path) -> list[Path]:
    """The temporary directories of interrupted runs into ``path`` that may be removed."""
    path = Path(path).resolve()
    try:
        entries = list(path.parent.iterdir())
    except OSError:
        return []
    found = []
    for entry in entries:
        m = _LEFTOVER.match(entry.name)
        if m is None or m.group("name") != path.name:
            continue
        if entry.is_symlink() or not entry.is_dir():
            continue
        pid = m.group("pid")
        if pid is not None:
            if int(pid) == os.getpid() or _pid_alive(int(pid)):
                continue
        else:
            try:
                age = time.time() - entry.stat().st_mtime
            except OSError:
                continue
            if age < STALE_AFTER_S:
                continue
        try:
            ours = next(entry.iterdir(), None) is None or _stamp_of(entry) is not None
        except OSError:
            continue
        if ours:
            found.append(entry)
    return sorted(found)


def _make_dir(parent: Path, prefix: str) -> Path:
    """A new directory ``parent/prefixXXXXXXXX`` with mode 0o777 masked by the umask."""
    for _ in range(100):
        candidate = parent / f"{prefix}{secrets.token_hex(4)}"
        try:
            candidate.mkdir(mode=0o777)
        except FileExistsError:
            continue
        return candidate
    raise FileExistsError(errno.EEXIST, f"no free temporary name in {parent}", str(parent))


@contextmanager
def atomic_directory(
    path: str | Path, stamp: str = REPORT_STAMP, option: str = "--out"
) -> Iterator[Path]:
    """Yield a temporary directory that replaces ``path`` only if the block succeeds.

    The temporary directory holds the stamp file ``stamp`` from the start.  ``path`` is
    checked with :func:`check_replaceable_dir` before the block runs (``ValueError``
    naming ``option``) and again before the rename.  The old directory (if any) stays in
    place until the new one is complete; on any exception, ``KeyboardInterrupt`` and
    :class:`comparison._signals.Terminated` included (and when SIGTERM ends the executable
    without unwinding, :func:`comparison._signals.on_terminate`), the temporary directory is
    removed and ``path`` is untouched; a SIGTERM during the renames waits for them.
    Leftovers of interrupted runs are removed first (:func:`leftover_dirs`).
    """
    check_replaceable_dir(path, option, stamp)
    text = str(path)
    path = Path(path).resolve()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        for old in leftover_dirs(path):
            shutil.rmtree(old, ignore_errors=True)
        tmp = _make_dir(path.parent, f".{path.name}.tmp-{os.getpid()}-")
    except OSError as exc:  # before any work: a bad path, as one line
        if exc.errno in WRITE_ERRNOS:  # a full disk is no bad input: exit 1
            raise OSError(exc.errno, exc.strerror, text) from None
        raise ValueError(
            f"{option} {text!r} cannot be created: {exc.strerror or exc} in {path.parent}"
        ) from None
    try:
        with on_terminate(lambda: shutil.rmtree(tmp, ignore_errors=True)):
            _write_stamp(tmp / stamp, _stamp_text(stamp))
            yield tmp
            checkpoint()  # a SIGTERM that arrived inside a finalizer stops the commit too
            with deferred():  # never half-replaced: a SIGTERM waits for the renames
                _write_stamp(tmp / stamp, _stamp_text(stamp, [e for e in _tree(tmp) if e != stamp]))
                check_replaceable_dir(path, option, stamp)
                old = None
                if path.exists():
                    old = path.parent / f".{path.name}.old-{os.getpid()}-{secrets.token_hex(4)}"
                    os.replace(path, old)
                try:
                    os.replace(tmp, path)
                except BaseException:
                    if old is not None and not path.exists():
                        os.replace(old, path)
                    raise
                if old is not None:
                    shutil.rmtree(old, ignore_errors=True)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):
            public = _public_error(exc, tmp, text)
            if public is not exc:
                raise public from exc
        raise


def _write_stamp(path: Path, text: str) -> None:
    """Write the stamp file ``path``; an ``OSError`` names it."""
    with errors_naming(path):
        path.write_text(text, encoding="utf-8", errors="surrogateescape")


def _public_error(exc: OSError, tmp: Path, text: str) -> OSError:
    """``exc`` naming the file under the output directory ``text`` instead of under ``tmp``.

    A write error that names no file (a failed ``write``) names ``text`` itself; other
    errors, and ``BrokenPipeError`` (standard output), are returned unchanged.
    """
    if isinstance(exc, BrokenPipeError):
        return exc
    if exc.filename is None:
        if exc.errno not in WRITE_ERRNOS:
            return exc
        return OSError(exc.errno, exc.strerror or str(exc), text)
    try:
        rel = Path(os.fsdecode(exc.filename)).relative_to(tmp)
    except (TypeError, ValueError):
        return exc
    shown = text if str(rel) == "." else os.path.join(text, rel)
    return OSError(exc.errno, exc.strerror or str(exc), shown)
