"""The one line of an MPI run whose rank 0 did not end by itself.

Under ``mpiexec -n N`` (N > 1) only rank 0 prints errors.  When one rank dies (SIGKILL, a
crash, or SIGTERM to a rank other than 0, which ends that rank with its line unprinted),
MPICH's launcher (Hydra) kills every other rank with SIGKILL at once, so no rank can say
anything; Hydra prints its ``BAD TERMINATION OF ONE OF YOUR APPLICATION PROCESSES``
banner (on standard output) only for a rank killed by a signal, nothing for one that
exited with a status.

So the executable's rank 0 starts a small watch process (:func:`start`, in a session of
its own, so that the launcher's kill of rank 0 does not reach it) that holds the read end
of a pipe from rank 0.  Rank 0 writes ``done`` into it when it ends by itself
(:func:`finish`: any exit status, the ``os._exit`` of SIGTERM included); if the pipe
closes without it, rank 0 was killed, and the watch process prints :data:`LINE` on the
launcher's stderr (which ``mpiexec`` forwards) and ends.  ``mpiexec``'s exit status stays
that of the rank that ended first (143 for a SIGTERM, 9 for a SIGKILL).

What cannot be done: a rank killed with SIGKILL runs no code, and the others are killed
with SIGKILL by the launcher, so the line is generic (it cannot name the rank or the
signal); Hydra's banner on standard output for a rank killed by a signal stays.
"""

from __future__ import annotations

import contextlib
import os
import sys

__all__ = ["LINE", "finish", "mpi_size", "start"]

#: What the watch process prints when rank 0 was killed.
LINE = (
    "kresling: the MPI run ended early: a rank was killed, terminated or crashed, and the "
    "launcher ended the other ranks"
)

_WATCH = f"""
import os
data = b""
while True:
    chunk = os.read(0, 64)
    if not chunk:
        break
    data += chunk
if b"done" not in data:
    os.write(2, {(LINE + chr(10)).encode()!r})
"""

_proc = None  # the watch process (subprocess.Popen)


def mpi_size() -> int:
    """The number of MPI ranks from the launcher's environment (1 outside ``mpiexec``)."""
    for key in ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"):
        value = os.environ.get(key, "").strip()
        if value.isdigit():
            return int(value)
    return 1


def _launcher_stderr() -> int | None:
    """A descriptor of the launcher's stderr (Linux), or ``None``.

    The watch process writes there rather than into rank 0's own stderr: holding rank 0's
    stderr open after rank 0 died makes Hydra report rank 0's SIGKILL (exit status 9 and
    its banner) instead of the status of the rank that ended first.
    """
    try:
        return os.open(f"/proc/{os.getppid()}/fd/2", os.O_WRONLY | os.O_APPEND | os.O_CLOEXEC)
    except OSError:
        return None


def start(rank: int) -> None:
    """Start the watch process on rank 0 of a run on more than one rank (else nothing)."""
    global _proc
    if _proc is not None or rank != 0 or mpi_size() < 2:
        return
    import subprocess

    err = _launcher_stderr()
    try:
        _proc = subprocess.Popen(
            [sys.executable, "-S", "-c", _WATCH],
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=err,
            start_new_session=True,
        )
    except OSError:
        _proc = None
    finally:
        if err is not None:
            os.close(err)


def finish() -> None:
    """Tell the watch process that rank 0 ends by itself (idempotent; never raises)."""
    if _proc is None or _proc.stdin is None or _proc.stdin.closed:
        return
    with contextlib.suppress(OSError, ValueError):
        _proc.stdin.write(b"done")
        _proc.stdin.close()
