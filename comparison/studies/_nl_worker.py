"""Worker process of the Table's nonlinear FE bends (:func:`comparison.studies.table`).

``python -m comparison.studies._nl_worker`` reads a pickled list of jobs
``(index, design, state, level, w_mm, n_steps)`` from stdin and writes one JSON line per job, in
order: ``{"index": i, "value": payload}`` (:func:`comparison.studies.fe_bend.fe_bend_nl_entry`)
or ``{"index": i, "error": message, "type": class name, "solver": bool}`` (``solver``: a
solver that did not converge, :class:`shell_fe.SolverError` or
:class:`bar_hinge.solvers.ConvergenceError`; any other error keeps its class name); it
stops before the next job once its caller is gone.  A separate interpreter (not
``multiprocessing``), so the caller's ``__main__`` is never imported again.  The form
compiler's JIT locks (:mod:`comparison._jit_locks`) are installed before the FE stack.
"""

from __future__ import annotations

import json
import os
import pickle
import sys


def error_message(index: int, exc: Exception) -> dict:
    """The JSON line of a failed job."""
    from bar_hinge.solvers import ConvergenceError
    from shell_fe import SolverError

    return {
        "index": index,
        "error": " ".join(str(exc).split()),
        "type": type(exc).__name__,
        "solver": isinstance(exc, (SolverError, ConvergenceError)),
    }


def main() -> None:
    from .. import _jit_locks

    _jit_locks.watch()
    import dolfinx_solver  # noqa: F401

    from ..payloads import dumps_strict
    from .fe_bend import fe_bend_nl_entry

    parent = os.getppid()
    jobs = pickle.loads(sys.stdin.buffer.read())
    for i, design, state, level, w_mm, n_steps in jobs:
        if os.getppid() != parent:  # the caller is gone
            return
        try:
            value = fe_bend_nl_entry(design, state, level, w_mm, n_steps)
            line = dumps_strict({"index": i, "value": value})
        except Exception as exc:  # reported to the caller, which raises
            line = json.dumps(error_message(i, exc))
        sys.stdout.write(line + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
