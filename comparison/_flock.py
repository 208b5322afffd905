"""Advisory file locks (``flock``) that the kernel releases when their process dies.

A lock is an open file with an exclusive ``flock``; the kernel drops it when the process
ends, SIGKILL and a crash included, so a lock is never left held by a dead process.  The
file records the holder's PID (for the messages of the others) and is removed by its
holder when it lets go.  Removing a lock file that others may have opened is safe because
:func:`try_lock` checks, once it holds the lock, that the path still names the file it
locked, and starts again on the current file if not.

The locks are advisory: only processes that take them are excluded.  On NFS, Linux maps
``flock`` onto byte-range locks, which work between clients of a server that supports
them.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
from collections.abc import Iterator
from pathlib import Path

__all__ = ["Lock", "holder_pid", "output_lock", "try_lock"]

#: ``flock`` is not supported on this file system: the output is written without a lock.
_NO_LOCKS = frozenset({errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS})


class Lock:
    """An exclusive ``flock`` held on ``path`` through the open descriptor ``fd``."""

    def __init__(self, path: Path, fd: int) -> None:
        self.path = path
        self.fd = fd

    def record_pid(self) -> None:
        """Write this process's PID into the lock file (read by :func:`holder_pid`).

        The PID only names the holder in the others' messages: on a full disk it is left
        out (the lock itself needs no space).
        """
        with contextlib.suppress(OSError):
            os.ftruncate(self.fd, 0)
            os.pwrite(self.fd, f"{os.getpid()}\n".encode(), 0)

    def recorded_pid(self) -> int | None:
        """The PID written into the lock file by an earlier holder, or ``None``."""
        return _parse_pid(os.pread(self.fd, 64, 0))

    def release(self, remove: bool = True) -> None:
        """Let go (removing the file first unless ``remove`` is false); never raises."""
        if self.fd < 0:
            return
        if remove:
            with contextlib.suppress(OSError):
                os.unlink(self.path)
        with contextlib.suppress(OSError):
            os.close(self.fd)  # closing the only descriptor drops the flock
        self.fd = -1


def _parse_pid(data: bytes) -> int | None:
    text = data.decode("ascii", "replace").strip()
    return int(text) if text.isdigit() else None


def _same_file(fd: int, path: Path) -> bool:
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return False
    mine = os.fstat(fd)
    return (st.st_dev, st.st_ino) == (mine.st_dev, mine.st_ino)


def try_lock(path: str | Path) -> Lock | None:
    """Take the exclusive lock of ``path`` (created if missing) without waiting.

    Returns
    -------
    Lock or None
        The held lock, or ``None`` when another process holds it.

    Raises
    ------
    OSError
        If the lock file cannot be created or opened (no such directory, read-only).
    """
    path = Path(path)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            return None
        except BaseException:
            os.close(fd)
            raise
        if _same_file(fd, path):
            return Lock(path, fd)
        os.close(fd)  # its holder removed it meanwhile: lock the current file


def holder_pid(path: str | Path) -> int | None:
    """The PID recorded in the lock file ``path`` (its holder's), or ``None``."""
    try:
        with open(path, "rb") as f:
            return _parse_pid(f.read(64))
    except OSError:
        return None


def _is_lock_file(path: Path) -> bool:
    """Whether ``path`` is missing or looks like a lock file (empty or a PID line)."""
    if not os.path.lexists(path):
        return True
    if path.is_symlink() or not path.is_file():
        return False
    try:
        with open(path, "rb") as f:
            data = f.read(65)
    except FileNotFoundError:
        return True
    except OSError:
        return False
    return len(data) < 65 and (not data.strip() or _parse_pid(data) is not None)


def _lock_path(out_dir: str | Path) -> Path:
    out = Path(out_dir).resolve()
    return out.parent / f".{out.name}.lock"


def _try_output_lock(path: Path) -> Lock | bool | None:
    """:func:`try_lock`, ``False`` on a file system without ``flock``."""
    try:
        return try_lock(path)
    except OSError as exc:
        if exc.errno in _NO_LOCKS:
            return False
        raise OSError(exc.errno, exc.strerror, str(path)) from None


@contextlib.contextmanager
def output_lock(out_dir: str | Path, option: str) -> Iterator[Path]:
    """Hold the lock of the output directory ``out_dir`` (``.NAME.lock`` beside it) for
    the block, so that two runs never write the same output; yields the lock file.

    The lock file is removed when the block ends, also when the process ends without
    unwinding (:func:`comparison._signals.on_terminate`); one left by a killed run is
    free and taken over.  On a file system without ``flock`` the block runs unlocked.

    Raises
    ------
    ValueError
        At once, if another process holds the lock (it names that process), or if
        ``.NAME.lock`` is a file that is not a lock (it is left as it is).
    """
    from ._signals import on_terminate

    path = _lock_path(out_dir)
    if not _is_lock_file(path):
        raise ValueError(
            f"{option} {out_dir}: {path} exists and is not a kresling lock file; "
            f"move it away or choose another {option}"
        )
    lock = _try_output_lock(path)
    if lock is False:
        yield path
        return
    if lock is None:
        pid = holder_pid(path)
        who = f" (PID {pid})" if pid is not None else ""
        raise ValueError(
            f"{option} {out_dir}: another kresling process{who} is writing it now; "
            f"wait for it to finish or choose another {option}"
        )
    lock.record_pid()
    try:
        with on_terminate(lock.release):
            yield path
    finally:
        lock.release()
