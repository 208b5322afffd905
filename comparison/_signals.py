"""SIGTERM as an exception in the main thread, so that clean-up code runs.

The handler raises :class:`Terminated` where the main thread is.  Raised inside a
finalizer (``__del__``, e.g. of a PETSc object), Python would only print and drop it;
there the handler just records the signal, and the next :func:`checkpoint` (the report
calls it between items and before it commits its output) raises.

Once PETSc is loaded, the ``kresling`` executable does not unwind at all: unwinding runs
the destructors of solver objects that the signal may have left half-built (a
segmentation fault with nothing printed was seen once, in CI).  There :func:`install`
takes an ``exit_now`` function; the handler runs the clean-up functions registered with
:func:`on_terminate` (the temporary directory of an unfinished report, newest first) and
calls it, and ``exit_now`` prints its line and ends the process with ``os._exit``.
Inside a :func:`deferred` block (the commit of an output directory) the signal is only
recorded and acted on when the block ends, so an output is never left half-replaced.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator

__all__ = [
    "Terminated",
    "checkpoint",
    "deferred",
    "install",
    "no_petsc_signal_handlers",
    "on_terminate",
    "restore",
]

_pending = False
_deferring = 0
_exit_now: Callable[[], None] | None = None
_cleanups: list[Callable[[], None]] = []


def _petsc_loaded() -> bool:
    return "petsc4py.PETSc" in sys.modules


_exit_when: Callable[[], bool] = _petsc_loaded


class Terminated(BaseException):
    """SIGTERM arrived; unwinds like KeyboardInterrupt (not caught by ``except Exception``)."""


def _in_finalizer(frame) -> bool:
    while frame is not None:
        if frame.f_code.co_name == "__del__":
            return True
        frame = frame.f_back
    return False


def _terminate_without_unwinding() -> None:
    for cleanup in reversed(_cleanups):
        with contextlib.suppress(Exception):
            cleanup()
    assert _exit_now is not None
    _exit_now()


def _act(frame) -> None:
    if _exit_now is not None and _exit_when():
        _terminate_without_unwinding()
    if not _in_finalizer(frame):
        raise Terminated()


def _handler(signum, frame) -> None:
    global _pending
    _pending = True
    if not _deferring:
        _act(frame)


def checkpoint() -> None:
    """Raise :class:`Terminated` if SIGTERM arrived and was not raised yet."""
    if _pending:
        raise Terminated()


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold a SIGTERM that arrives inside the block until the block has finished."""
    global _deferring
    _deferring += 1
    try:
        yield
    finally:
        _deferring -= 1
    if _pending and not _deferring:
        _act(None)


@contextlib.contextmanager
def on_terminate(cleanup: Callable[[], None]) -> Iterator[None]:
    """Run ``cleanup`` if the process is ended without unwinding inside the block."""
    _cleanups.append(cleanup)
    try:
        yield
    finally:
        _cleanups.remove(cleanup)


def install(
    exit_now: Callable[[], None] | None = None, exit_when: Callable[[], bool] = _petsc_loaded
):
    """Install the handler (main thread only); returns the previous one, or None.

    ``exit_now`` (the executable's, never an in-process caller's): called instead of
    raising while ``exit_when()`` holds (default: once PETSc is loaded), after the
    :func:`on_terminate` clean-ups; it must not return (``os._exit``).
    """
    global _pending, _exit_now, _exit_when
    if threading.current_thread() is not threading.main_thread():
        return None
    _pending = False
    _exit_now = exit_now
    _exit_when = exit_when
    previous = signal.signal(signal.SIGTERM, _handler)
    # system calls interrupted by the signal are restarted (SA_RESTART) instead of failing
    # with EINTR inside C libraries: a SIGTERM during a MUMPS solve crashed the report
    # (segmentation fault, 2 of 4 fresh-clone CI runs) before the handler could run
    signal.siginterrupt(signal.SIGTERM, False)
    return previous


def restore(previous) -> None:
    """Put back the handler that :func:`install` replaced."""
    global _pending, _exit_now, _exit_when
    if previous is not None:
        signal.signal(signal.SIGTERM, previous)
    _pending = False
    _exit_now = None
    _exit_when = _petsc_loaded


def no_petsc_signal_handlers() -> None:
    """Keep PETSc from installing its signal handlers (call before petsc4py is imported).

    PETSc replaces the Python handler of SIGTERM by one that prints a crash dump
    (``PETSC ERROR: Caught signal number 15``) and aborts MPI, so the clean-up of
    :func:`atomic_directory` never runs.  ``-no_signal_handler`` in ``PETSC_OPTIONS``
    (read when petsc4py initializes PETSc) keeps the Python handler of
    :mod:`comparison.cli` in place.  Does nothing once petsc4py is loaded.
    """
    if "petsc4py.PETSc" in sys.modules:
        return
    options = os.environ.get("PETSC_OPTIONS", "")
    if "-no_signal_handler" not in options.split():
        os.environ["PETSC_OPTIONS"] = f"{options} -no_signal_handler".strip()
