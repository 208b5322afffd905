"""Running a sweep: serial, on a process pool or under MPI, resumable, one row per design.

:func:`run_sweep` locks the output file, keeps the trusted rows already in it, evaluates the
other designs in chunks (in this process, on a spawned process pool, or on the ranks of
``mpiexec`` through ``mpi4py.futures.MPICommExecutor``), appends and flushes each row as it
comes, and rewrites the file sorted when it finishes, so that the output depends neither on
the number of workers nor on interruptions.  The per-design function is an argument
(default :func:`~comparison.studies.sweep.evaluate.evaluate_design`).
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from pathlib import Path
from typing import Any, NamedTuple

from .config import SweepConfig
from .evaluate import Evaluate, evaluate_chunk, evaluate_design
from .grid import DesignPoint, point_key, point_key_of_row
from .storage import exclusive, prepare, real_path, row_line, write_sorted
from .workers import pool_factory, submit_all

#: Most worker processes of one sweep (each imports numpy and scipy: ~100 MB); the pool
#: never starts more workers than it has tasks.
MAX_WORKERS = 128


class WorkerDied(RuntimeError):
    """A worker process of the pool ended abruptly (killed, out of memory)."""


class SweepResult(NamedTuple):
    """Outcome of :func:`run_sweep`."""

    rows: list[dict[str, Any]]  #: the rows of the requested designs, in sorted order
    computed: int  #: designs computed by this call
    skipped: int  #: designs found in the existing file
    errors: int  #: rows with status "error" among ``rows``
    wall_time: float  #: [s]
    path: Path | None


def _chunks(items: Sequence, size: int) -> list[Sequence]:
    return [items[i : i + size] for i in range(0, len(items), size)]


def run_sweep(
    points: Iterable[Sequence[Any]],
    out: str | os.PathLike | None = None,
    config: SweepConfig | None = None,
    *,
    workers: int | None = None,
    mpi: bool = False,
    chunksize: int | None = None,
    progress: bool = True,
    evaluate: Evaluate = evaluate_design,
) -> SweepResult | None:
    """Evaluate every design of ``points``, appending rows to ``out`` as they come.

    Parameters
    ----------
    points : iterable of (N, lam, L0_mm)
        The designs (see :func:`grid_points`); duplicates are evaluated once.
    out : path, optional
        The CSV file.  If it exists, its header must record the same ``config``
        (else :class:`SweepConfigError`) and the designs already in it are skipped.
        ``None`` keeps the rows in memory only.
    config : SweepConfig, optional
    workers : int, optional
        Worker processes (default ``os.cpu_count()``); ``1`` evaluates in this process.
        Ignored with ``mpi=True``.
    mpi : bool
        Use ``mpi4py.futures.MPICommExecutor`` on ``MPI.COMM_WORLD`` (run under
        ``mpiexec -n K`` with ``K >= 2``): rank 0 dispatches and writes, the others compute.
    chunksize : int, optional
        Designs per task (default: about 8 tasks per worker, at most 16 designs).
    progress : bool
        Show a tqdm progress bar on stderr.
    evaluate : callable
        ``evaluate(point, config) -> row`` of one design (default :func:`evaluate_design`).
        Worker processes receive it by pickling, so with ``workers > 1`` or ``mpi`` it must
        be a module-level function.

    Returns
    -------
    SweepResult, or None on the MPI worker ranks.
    """
    config = config or SweepConfig()
    if mpi:
        from mpi4py import MPI
        from mpi4py.futures import MPICommExecutor

        comm = MPI.COMM_WORLD
        if comm.Get_size() < 2:
            raise ValueError(
                "--mpi needs at least 2 MPI processes (mpiexec -n K, K >= 2): "
                "rank 0 dispatches, ranks 1..K-1 compute"
            )
        with MPICommExecutor(comm, root=0) as executor:
            if executor is None:
                return None  # a worker rank: served tasks until the root finished
            return _run(
                points, out, config, executor, comm.Get_size() - 1, chunksize, progress, evaluate
            )
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= MAX_WORKERS
    ):
        raise ValueError(f"--workers must be an integer in [1, {MAX_WORKERS}], got {workers!r}")
    workers = workers or min(os.cpu_count() or 1, MAX_WORKERS)
    if workers == 1:
        return _run(points, out, config, None, 1, chunksize, progress, evaluate)
    # the workers are spawned and read the BLAS thread count from the environment at import
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    return _run(points, out, config, pool_factory(workers), workers, chunksize, progress, evaluate)


def _run(
    points, out, config, executor, n_workers, chunksize, progress, evaluate: Evaluate
) -> SweepResult:
    """Lock the resolved file, start a pool factory's pool, run; the result names ``out``."""
    path = real_path(out) if out is not None else None
    with exclusive(path):
        if hasattr(executor, "__enter__") and not hasattr(executor, "submit"):
            with executor as pool:  # a pool started only once the file is locked
                result = _run_locked(
                    points, path, config, pool, n_workers, chunksize, progress, evaluate
                )
        else:
            result = _run_locked(
                points, path, config, executor, n_workers, chunksize, progress, evaluate
            )
    return result._replace(path=Path(out)) if out is not None else result


def _run_locked(
    points, path, config, executor, n_workers, chunksize, progress, evaluate: Evaluate
) -> SweepResult:
    """Resume from the file, evaluate the missing designs, append and finally sort."""
    from tqdm import tqdm

    t0 = time.perf_counter()
    requested: dict[tuple, DesignPoint] = {}
    for p in points:
        key = point_key(p)
        requested.setdefault(key, DesignPoint(*key))
    done = prepare(path, config, requested.keys())
    todo = [p for k, p in requested.items() if k not in done]
    skipped = len(requested) - len(todo)
    new_rows: list[dict[str, Any]] = []
    size = chunksize or max(1, min(16, math.ceil(len(todo) / (8 * n_workers))))
    # closed in the finally below, after the pool (a with block would close it first)
    handle = open(path, "a", newline="") if path is not None else None  # noqa: SIM115
    bar = tqdm(
        total=len(requested),
        initial=skipped,
        unit="design",
        file=sys.stderr,
        disable=not progress,
        desc="sweep",
        dynamic_ncols=True,
    )
    try:

        def record(rows: list[dict[str, Any]]) -> None:
            for row in rows:
                new_rows.append(row)
                if handle is not None:
                    handle.write(row_line(row))
            if handle is not None:
                handle.flush()
            bar.update(len(rows))

        if executor is None:
            for chunk in _chunks(todo, size):
                record(evaluate_chunk(chunk, config, evaluate))
        else:
            from concurrent.futures.process import BrokenProcessPool

            pending: set[Future] = submit_all(executor, _chunks(todo, size), config, evaluate)
            try:
                while pending:
                    finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for future in finished:
                        record(future.result())
            except BrokenProcessPool:
                time.sleep(0.5)  # a SIGTERM/SIGINT that killed the workers reaches us here
                raise WorkerDied(
                    f"a worker process ended abruptly (killed or out of memory) after "
                    f"{len(new_rows)} of {len(todo)} designs; the finished rows are kept in "
                    "the file, run the same command again to resume"
                ) from None
            except BaseException:
                for future in pending:
                    future.cancel()
                raise
    finally:
        bar.close()
        if handle is not None:
            handle.close()
    all_rows = dict(done)
    all_rows.update((point_key_of_row(r), r) for r in new_rows)
    if path is not None:
        write_sorted(path, config, all_rows.values())
    rows = sorted((all_rows[k] for k in requested), key=point_key_of_row)
    return SweepResult(
        rows=rows,
        computed=len(new_rows),
        skipped=skipped,
        errors=sum(r["status"] != "ok" for r in rows),
        wall_time=time.perf_counter() - t0,
        path=path,
    )
