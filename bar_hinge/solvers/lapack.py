"""The dense LAPACK in use and the factorizations of a dense ``K_ff`` (docs/performance.md).

numpy's (``numpy.linalg.solve``, ``numpy.linalg.cholesky``; no scipy import) or scipy's
(``potrf``/``potrs``, ``getrf``/``getrs`` called directly, imported at the first solve), chosen
once per process from ``OPENBLAS_NUM_THREADS`` when this module is imported, or inside
:func:`dense_lapack`; and, with the compiled element kernel, the compiled Cholesky
factorization within the envelope of ``K_ff`` (:func:`_cholesky_factor`).  Every factorization
returns ``(solve, positive_definite)``.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from ..structure import _compiled_module

__all__ = ["dense_lapack", "load_dense_lapack"]

#: The dense LAPACK in use, last entry (see :func:`dense_lapack`).  The default, fixed when
#: this module is imported, is numpy's when numpy's BLAS is declared single-threaded
#: (``OPENBLAS_NUM_THREADS=1``: the command line, the sweep's workers, the tests and the
#: benchmarks set it before numpy is imported), else scipy's.  One choice per process, so
#: that every result of a process (a report and the commands it quotes) is computed alike.
_BACKEND = ["numpy" if os.environ.get("OPENBLAS_NUM_THREADS") == "1" else "scipy"]
_LAPACK: dict[str, object] = {}


def _scipy_factor(Kff: np.ndarray):
    """Cholesky (``potrf``) of a symmetric ``K_ff``, LU (``getrf``) if it is not positive
    definite; ``(solve, positive_definite)``.  scipy's LAPACK directly: its wrappers cost
    as much as the factorization at this size."""
    if not _LAPACK:
        import scipy.linalg as sla

        funcs = sla.lapack.get_lapack_funcs(("potrf", "potrs", "getrf", "getrs"), (np.zeros(1),))
        _LAPACK.update(zip(("potrf", "potrs", "getrf", "getrs"), funcs, strict=True))
    if not np.all(np.isfinite(Kff)):
        raise np.linalg.LinAlgError("non-finite tangent")
    chol, info = _LAPACK["potrf"](Kff, lower=1, clean=0, overwrite_a=0)
    if info == 0:
        potrs = _LAPACK["potrs"]
        return (lambda b: potrs(chol, b, lower=1)[0]), True
    lu, piv, info = _LAPACK["getrf"](Kff, overwrite_a=0)
    if info != 0 or np.any(np.abs(np.diag(lu)) <= 1e-14 * np.abs(np.diag(Kff)).max()):
        raise np.linalg.LinAlgError("singular")
    getrs = _LAPACK["getrs"]
    return (lambda b: getrs(lu, piv, b)[0]), False


def _cholesky_factor(Kff: np.ndarray, first: np.ndarray, L: np.ndarray | None = None):
    """``(solve, positive_definite)`` of ``K_ff`` by the compiled Cholesky factorization and
    substitution within the envelope ``first`` of its lower triangle
    (:func:`bar_hinge._compiled.envelope_cholesky`, ``envelope_solve``; ``L``: its factor,
    already computed); where ``K_ff`` is not positive definite (or not finite: then the
    solve's result is refused), the LU solve of the dense LAPACK in use."""
    compiled = _compiled_module()
    status = 0
    if L is None:
        L, status = compiled.envelope_cholesky(Kff, first)
    if status == 0:
        envelope_solve = compiled.envelope_solve

        def solve(b: np.ndarray) -> np.ndarray:
            b = np.asarray(b, dtype=float)
            return envelope_solve(L, first, b.reshape(len(b), -1)).reshape(b.shape)

        return solve, True
    if _BACKEND[-1] == "scipy":
        return _scipy_factor(Kff)
    return (lambda b: np.linalg.solve(Kff, b)), False


def load_dense_lapack() -> None:
    """Import the dense LAPACK in use now (scipy's on first use), so that a timed solve
    does not include its import."""
    if _BACKEND[-1] == "scipy" and not _LAPACK:
        _scipy_factor(np.eye(1))


@contextmanager
def dense_lapack(backend: str) -> Iterator[None]:
    """Solve dense systems with ``"scipy"`` or ``"numpy"`` LAPACK inside the block.

    ``"scipy"``: Cholesky factorization and solve (``potrf``/``potrs``), LU where the tangent
    is not positive definite; the fastest per iteration (about 0.04 ms less per solve of
    150 unknowns) and robust to a multithreaded BLAS.  ``"numpy"``: ``numpy.linalg.solve``
    (LU) for every solve and ``numpy.linalg.cholesky`` for the stability record; needs no
    scipy import (about 0.2 s, ten bends), which decides a single bend in a fresh process.
    The results agree to round-off (tests).  ``"numpy"`` needs a single-threaded BLAS:
    numpy's multithreaded LU of these small systems was measured a thousand times slower on
    a loaded machine (docs/performance.md).  Outside this block the process default holds
    (numpy's with ``OPENBLAS_NUM_THREADS=1`` at import, else scipy's).
    """
    if backend not in ("scipy", "numpy"):
        raise ValueError(f"backend must be 'scipy' or 'numpy', got {backend!r}")
    _BACKEND.append(backend)
    try:
        yield
    finally:
        _BACKEND.pop()
