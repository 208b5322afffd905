"""SIGTERM and SIGHUP as an exception in the main thread, so that clean-up code runs.

SIGHUP (the terminal closed, an SSH session lost) ends a run like SIGTERM: everything below
holds for both; :attr:`Terminated.signum` and :func:`received` say which one came.  A
SIGHUP that is ignored when :func:`install` runs (``nohup kresling ...``) stays ignored.
Once the FE stack is loaded, UCX (under MPICH) has a SIGHUP handler of its own (its debug
signal, ``UCX_DEBUG_SIGNO``), which swallowed the signal; the watcher thread below takes
it first.

The handler raises :class:`Terminated` where the main thread is.  Raised inside a
finalizer (``__del__``, e.g. of a PETSc object), Python would only print and drop it;
there the handler just records the signal, and the next :func:`checkpoint` (the report
calls it between items and before it commits its output) raises.

Once PETSc is loaded, the ``kresling`` executable does not unwind at all: unwinding runs
the destructors of solver objects that the signal may have left half-built.  There
:func:`install` takes an ``exit_now`` function; the handler runs the clean-up functions
registered with :func:`on_terminate` (the temporary directory of an unfinished report,
newest first) and calls it, and ``exit_now`` prints its line and ends the process with
``os._exit``.  "Loaded" counts from the first import of the FE stack (mpi4py, petsc4py,
dolfinx), not only once ``petsc4py.PETSc`` is in ``sys.modules``.  Inside a
:func:`deferred` block (the commit of an output directory) the signal is only recorded and
acted on when the block ends, so an output is never left half-replaced.

With ``watcher=True`` (the executable), the signal is not delivered to any thread once the
FE stack is there.  METIS, which MUMPS calls for its ordering, installs its own SIGTERM
handler while it runs (GKlib's ``gk_sigtrap``; its ``SIGERR`` is ``SIGTERM``) and leaves
the ordering with ``longjmp`` when the signal arrives: MUMPS goes on with a broken ordering
and aborts (``Internal error 3 in DMUMPS_ANA_DRIVER``, ``MPI_Abort`` with -99, exit
status 157) or crashes (segmentation fault), the Python handler never runs and the
temporary directory stays (11 of 80 reports sent SIGTERM 0.3 - 2 s after PETSc loaded).
So the first time the import system looks for a module of the FE stack (the import hook
that :func:`install` adds), the main thread blocks SIGTERM; the threads started afterwards
(MPI's, BLAS's) inherit the mask, and a daemon thread takes the signal with
``signal.sigwait`` and hands it to the handler in the main thread
(``_thread.interrupt_main``), then interrupts a blocking call of the main thread (a read
from a worker, a sleep) with a signal that no library traps (``SIGURG``, ignored by
default, with a Python handler that does nothing).  The processes started from then on
inherit the blocked SIGTERM.
"""

from __future__ import annotations

import _thread
import contextlib
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator

__all__ = [
    "ENDING",
    "Terminated",
    "checkpoint",
    "deferred",
    "install",
    "no_petsc_signal_handlers",
    "on_terminate",
    "petsc_loaded",
    "received",
    "restore",
]

#: The top-level packages of the FE stack: importing one loads MPI, PETSc or METIS.
FE_STACK = frozenset({"dolfinx", "dolfinx_solver", "mpi4py", "petsc4py", "slepc4py"})

#: Interrupts a blocking call of the main thread once the watcher has handed SIGTERM on.
_WAKE = signal.SIGURG

#: The signals that end a run (SIGTERM, SIGHUP).
ENDING = (signal.SIGTERM, signal.SIGHUP)

_pending: int | None = None  # the ending signal that arrived and was not raised yet
_handled: frozenset[int] = frozenset()  # the ending signals whose handler is ours
_deferring = 0
_exit_now: Callable[[], None] | None = None
_cleanups: list[Callable[[], None]] = []
_stack_seen = False  # the import hook saw the first import of the FE stack
_watcher_wanted = False  # install(watcher=True)
_watching = False  # SIGTERM blocked in the main thread, taken by the watcher thread
_watcher: threading.Thread | None = None
_previous_wake = None


def petsc_loaded() -> bool:
    """Whether the FE stack is loaded or being imported (PETSc, MPI, METIS may be mapped)."""
    return _stack_seen or any(name in sys.modules for name in FE_STACK)


_exit_when: Callable[[], bool] = petsc_loaded


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived; unwinds like KeyboardInterrupt (not caught by ``except
    Exception``).

    Attributes
    ----------
    signum : int
        The signal (default SIGTERM).
    """

    def __init__(self, signum: int = signal.SIGTERM) -> None:
        super().__init__(signum)
        self.signum = int(signum)


def received() -> int | None:
    """The ending signal that arrived (SIGTERM or SIGHUP) and was not raised yet, or None."""
    return _pending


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
        raise Terminated(_pending or signal.SIGTERM)


def _handler(signum, frame) -> None:
    global _pending
    _pending = signum
    if not _deferring:
        _act(frame)


def _ignore(signum, frame) -> None:
    """The handler of the wake-up signal: its arrival interrupts a blocking call, no more."""


def _watch() -> None:
    """The watcher thread: the ending signals, blocked everywhere, to the main thread's
    handler."""
    while True:
        signum = signal.sigwait(set(ENDING))
        if not _watching or signum not in _handled:  # the main thread takes it again
            _redeliver(signum)
            continue
        _thread.interrupt_main(signum)
        with contextlib.suppress(OSError, ValueError):
            signal.pthread_kill(threading.main_thread().ident, _WAKE)


def _redeliver(signum: int) -> None:
    """A signal the watcher no longer hands on: deliver it to the process as it is."""
    if signal.getsignal(signum) == signal.SIG_IGN:
        return
    os.kill(os.getpid(), signum)


def _start_watching() -> None:
    global _watching, _watcher, _previous_wake
    if _watching or threading.current_thread() is not threading.main_thread():
        return  # the stack imported outside the main thread: the signal stays as it was
    _previous_wake = signal.signal(_WAKE, _ignore)  # no SA_RESTART: reads end with EINTR
    signal.pthread_sigmask(signal.SIG_BLOCK, set(ENDING))
    _watching = True
    if _watcher is None:
        _watcher = threading.Thread(target=_watch, name="kresling-sigterm", daemon=True)
        _watcher.start()


def _stop_watching() -> None:
    global _watching
    if not _watching:
        return
    _watching = False
    signal.pthread_sigmask(signal.SIG_UNBLOCK, set(ENDING))
    if _previous_wake is not None:
        signal.signal(_WAKE, _previous_wake)


class _StackImportHook:
    """A meta path finder that finds nothing: it notes the first import of the FE stack."""

    @staticmethod
    def find_spec(name, path=None, target=None):
        global _stack_seen
        if not _stack_seen and name.partition(".")[0] in FE_STACK:
            _stack_seen = True
            if _watcher_wanted:
                _start_watching()
        return None


_hook = _StackImportHook()


def checkpoint() -> None:
    """Raise :class:`Terminated` if SIGTERM or SIGHUP arrived and was not raised yet."""
    if _pending:
        raise Terminated(_pending)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold a SIGTERM (SIGHUP) that arrives inside the block until the block has finished."""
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
    exit_now: Callable[[], None] | None = None,
    exit_when: Callable[[], bool] = petsc_loaded,
    *,
    watcher: bool = False,
) -> dict | None:
    """Install the handler of SIGTERM and SIGHUP (main thread only; SIGHUP only if it is not
    ignored); returns the previous handlers (for :func:`restore`), or None.

    ``exit_now`` (the executable's, never an in-process caller's): called instead of
    raising while ``exit_when()`` holds (default: once the FE stack is loaded or being
    imported, :func:`petsc_loaded`), after the :func:`on_terminate` clean-ups; it must not
    return (``os._exit``); :func:`received` tells it which signal came.

    ``watcher`` (the executable's): from the first import of the FE stack on (at once if
    it is imported already), the signals are blocked in the main thread and taken by a
    watcher thread, which hands them to the handler in the main thread (see the module
    docstring).  The handler then runs a few bytecodes later, not inside the call that sent
    the signal.
    """
    global _pending, _exit_now, _exit_when, _watcher_wanted, _handled
    if threading.current_thread() is not threading.main_thread():
        return None
    _pending = None
    _exit_now = exit_now
    _exit_when = exit_when
    previous = {}
    for signum in ENDING:
        if signum == signal.SIGHUP and signal.getsignal(signum) == signal.SIG_IGN:
            continue  # nohup: the user asked to keep running
        previous[signum] = signal.signal(signum, _handler)
    _handled = frozenset(previous)
    _watcher_wanted = watcher
    if _hook not in sys.meta_path:
        sys.meta_path.insert(0, _hook)
    if watcher and petsc_loaded():
        _start_watching()
    return previous


def restore(previous: dict | None) -> None:
    """Put back the handlers that :func:`install` replaced."""
    global _pending, _exit_now, _exit_when, _watcher_wanted, _handled
    for signum, handler in (previous or {}).items():
        if handler is not None:
            signal.signal(signum, handler)
    _handled = frozenset()
    _watcher_wanted = False
    _stop_watching()
    with contextlib.suppress(ValueError):
        sys.meta_path.remove(_hook)
    _pending = None
    _exit_now = None
    _exit_when = petsc_loaded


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
