"""Nonlinear static solvers for bar-hinge structures.

* :func:`solve_displacement_control` - Newton-Raphson with prescribed
  displacements applied in adaptive load steps (:mod:`.newton`).
* :func:`solve_mgdc` - the modified generalized displacement control method
  (Yang & Shieh 1990; Leon et al. 2011), an arc-length type scheme that follows
  limit points and snap-through under a proportional load (:mod:`.mgdc`).

Both raise :class:`ConvergenceError` (:mod:`.errors`) with the step, iteration and residual
when they fail, and never return a state with NaN or inf.  They take
:class:`BoundaryConditions` (:mod:`.conditions`) and return a :class:`PathResult`
(:mod:`.path`).

Modules
    ``errors`` (the error, the finiteness check), ``conditions`` (supports, prescribed
    displacements, loads), ``path`` (the result), ``residual`` (the norm and round-off level
    of the acceptance tests), ``lapack`` (the dense LAPACK in use and the factorizations),
    ``system`` (assembly and linear solves on the free DOFs), ``newton``, ``mgdc`` (the two
    solvers).  Every name of this package's API is imported from here.

Linear solves (docs/performance.md)
    Below ``DENSE_LIMIT`` free DOFs the tangent is assembled straight into its dense
    free-free and free-prescribed blocks (scatter indices built once per structure and
    boundary conditions) and solved with LAPACK: numpy's (``numpy.linalg.solve``, and
    ``numpy.linalg.cholesky`` for the stability record; no scipy import) when numpy's BLAS
    is declared single-threaded (``OPENBLAS_NUM_THREADS=1`` when this package is imported, as
    the command line, the sweep and the tests do), else scipy's Cholesky (``potrf``/
    ``potrs``, LU where the block is not positive definite) called directly and imported at
    the first solve; :func:`dense_lapack` chooses explicitly.  The factorization at a
    converged state serves both its stability record and the next predictor; MGDC solves
    its two right-hand sides at once.  With the compiled element kernel
    (:func:`bar_hinge.structure.element_kernel`), a displacement-control path runs the
    corrector of each Newton step as one compiled call
    (:func:`bar_hinge._compiled.newton_iterations`: assembly into the free blocks, residual,
    the same acceptance test, a compiled Cholesky factorization within the envelope of
    ``K_ff`` and its substitution, the same correction checks), and hands an iteration whose
    ``K_ff`` is not positive definite, and the rest of that step, back to the Python loop and
    the LU solve of the dense LAPACK in use; the factor of the converged state serves its
    stability record and the next predictor.  Above
    ``DENSE_LIMIT`` the tangent is assembled sparse and solved with SuperLU.  A singular
    free-free block raises :class:`ConvergenceError`.  The Newton and MGDC iterations
    themselves (predictors, corrections, acceptance tests) are those of the first version:
    the results agree with it to round-off (tests/bar_hinge/test_results_unchanged.py).
"""

from __future__ import annotations

from .conditions import BoundaryConditions
from .errors import ConvergenceError
from .lapack import _BACKEND as _BACKEND
from .lapack import dense_lapack, load_dense_lapack
from .mgdc import solve_mgdc
from .newton import solve_displacement_control
from .path import PathResult
from .system import _CONVERGED as _CONVERGED
from .system import _DIVERGED as _DIVERGED
from .system import _NOT_FINITE as _NOT_FINITE
from .system import _NOT_POSITIVE_DEFINITE as _NOT_POSITIVE_DEFINITE
from .system import _SINGULAR as _SINGULAR
from .system import DENSE_LIMIT as DENSE_LIMIT
from .system import _System as _System

__all__ = [
    "BoundaryConditions",
    "ConvergenceError",
    "PathResult",
    "dense_lapack",
    "load_dense_lapack",
    "solve_displacement_control",
    "solve_mgdc",
]
