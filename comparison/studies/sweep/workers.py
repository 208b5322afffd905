"""The worker processes of a sweep's process pool: spawned, quiet, ending with the sweep.

:func:`pool_factory` starts a spawned ``ProcessPoolExecutor`` whose workers run
:func:`worker_init` (die with the parent, stdout and stderr to ``/dev/null``, SIGINT and
SIGHUP ignored) and tears it down at once when the sweep ends by an exception;
:func:`submit_all` submits the chunks with both blocked while the pool spawns.
"""

from __future__ import annotations

import os
import signal
import sys
import time
from collections.abc import Sequence
from concurrent.futures import Future
from contextlib import contextmanager

from .config import SweepConfig
from .evaluate import Evaluate, evaluate_chunk


def worker_init(parent_pid: int) -> None:
    """Initializer of every pool worker: die with the parent, stay quiet, ignore Ctrl-C.

    * Linux: ``prctl(PR_SET_PDEATHSIG, SIGKILL)``, so a worker is killed as soon as the
      sweep's main process dies, even by SIGKILL (the signal follows the *thread* that
      spawned the worker: the pool spawns in ``submit``, called by the sweep's thread, which
      lives until the pool is shut down); elsewhere (or if prctl fails) a daemon
      thread polls ``os.getppid()`` every 0.2 s and ends the worker when it changes.
    * stdout and stderr are pointed at ``/dev/null``: a worker never holds the parent's
      stdout, so ``kresling sweep ... | tee log`` sees end-of-file when the parent ends.
      (Errors of a design are returned in its row, not printed.)
    * SIGINT and SIGHUP are ignored: Ctrl-C and a terminal's hang-up reach the whole
      process group, and only the parent acts on them (it shuts the pool down and prints
      one line).
    """
    for signum in _PARENT_ACTS_ON:
        signal.signal(signum, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _PARENT_ACTS_ON)  # blocked while spawning
    armed = False
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            armed = libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
        except (OSError, AttributeError):
            armed = False
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)
    if not armed:
        import threading

        def watchdog() -> None:
            while os.getppid() == parent_pid:
                time.sleep(0.2)
            os._exit(1)

        threading.Thread(target=watchdog, name="kresling-parent-watchdog", daemon=True).start()
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        for fd in (1, 2):
            os.dup2(devnull, fd)
        os.close(devnull)
    except OSError:
        pass


#: Signals that reach the whole process group and that only the sweep's main process acts on.
_PARENT_ACTS_ON = {signal.SIGINT, signal.SIGHUP}


@contextmanager
def pool_factory(workers: int):
    """A spawned process pool whose workers end with the sweep, however it ends.

    On any exception in the block (``KeyboardInterrupt``, the command line's ``Terminated``
    on SIGTERM, an error) the queued tasks are cancelled and the workers terminated (SIGTERM,
    then SIGKILL after 2 s) instead of waiting for the running tasks; rows already written
    stay in the file.  See :func:`submit_all` for SIGINT while the workers start.
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with _blocked(_PARENT_ACTS_ON):  # the resource tracker starts here and keeps the mask
        executor = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=worker_init,
            initargs=(os.getpid(),),
        )
    try:
        yield executor
    except BaseException:
        processes = list(getattr(executor, "_processes", {}).values())
        executor.shutdown(wait=False, cancel_futures=True)
        for proc in processes:
            if proc.is_alive():
                proc.terminate()
        deadline = time.monotonic() + 2.0
        for proc in processes:
            proc.join(max(0.0, deadline - time.monotonic()))
            if proc.is_alive():
                proc.kill()
                proc.join(1.0)
        raise
    else:
        executor.shutdown(wait=True)


def submit_all(executor, tasks: Sequence, config: SweepConfig, evaluate: Evaluate) -> set[Future]:
    """Submit every chunk with SIGINT and SIGHUP blocked (the pool spawns its workers in
    ``submit``).

    A spawned worker inherits the blocked mask, so it cannot see a Ctrl-C or a hang-up before
    its initializer ignores them; a signal in that window reaches the parent when the mask
    is restored (Ctrl-C as a ``KeyboardInterrupt``).
    """
    with _blocked(_PARENT_ACTS_ON):
        return {executor.submit(evaluate_chunk, chunk, config, evaluate) for chunk in tasks}


@contextmanager
def _blocked(signals: set[int]):
    """Block ``signals`` in the main thread for the block (a no-op in other threads): the
    processes started meanwhile inherit the mask; a signal that arrives is delivered when
    the block ends."""
    import signal
    import threading

    main = threading.current_thread() is threading.main_thread()
    if main:
        signal.pthread_sigmask(signal.SIG_BLOCK, signals)
    try:
        yield
    finally:
        if main:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, signals)
