"""The bar-hinge assembly as one compiled loop, and the compiled Newton corrector of a
displacement-controlled step (numba; the optional ``fast`` extra).

Division by zero gives inf or NaN as in numpy (``error_model="numpy"``), which the solvers
refuse as in the numpy path.  Imported only when the compiled kernel is chosen
(:func:`bar_hinge.structure.element_kernel`, ``KRESLING_KERNEL=numba``): importing numba
and loading this package from its cache cost about 0.5-0.7 s; compiling it, the first time
in a checkout, about 3.5-5 s (``cache=True`` keeps the machine code in ``__pycache__`` for
later processes; an edit of any module of the package recompiles every kernel, see
:mod:`.jit`).  See docs/performance.md for the policy.

* :func:`assemble` (:mod:`.assembly`, from :mod:`.bars` and :mod:`.hinges`, helpers in
  :mod:`.vector3`): the internal force and the tangent's entries, summed into their slots.
* :func:`envelope_cholesky`, :func:`envelope_solve` (:mod:`.envelope`): the Cholesky
  factorization of a symmetric ``K_ff`` within the envelope of its lower triangle (the first
  column that any element fills in each row, ``_BlockPattern.first``), and the substitution.
* :func:`newton_iterations` (:mod:`.newton`): the corrector of
  ``bar_hinge.solvers.newton._newton_step`` (assembly, residual, acceptance test,
  factorization, correction, repeated) in one call; its outcomes ``CONVERGED`` ...
  ``SINGULAR``.
* :func:`load`, :func:`load_envelope_cholesky`, :func:`load_newton_iterations`
  (:mod:`.loader`): each kernel loaded from the cache (or compiled) before the first solve.

:func:`assemble` computes the same force and stiffness as the numpy kernels of
:mod:`bar_hinge.elements` (``_bar_force_stiffness``, ``_hinge_force_stiffness``: the
Appendix-1 bar matrix and the dihedral-angle Hessian of
:func:`bar_hinge.elements.dihedral_gradient_hessian`), element by element, and adds every
entry straight into its slot of the output (the scatter indices of
:class:`bar_hinge.structure._AssemblyPattern`), so no element array is ever formed.  The
arithmetic differs from the numpy kernels only in the order of the floating-point
operations: the results agree to round-off (tests/bar_hinge/test_compiled_kernel.py).
"""

from __future__ import annotations

from .assembly import assemble
from .envelope import envelope_cholesky, envelope_solve
from .hinges import TWO_PI
from .loader import load, load_envelope_cholesky, load_newton_iterations
from .newton import (
    CONVERGED,
    DIVERGED,
    NOT_FINITE,
    NOT_POSITIVE_DEFINITE,
    SINGULAR,
    newton_iterations,
)

__all__ = [
    "CONVERGED",
    "DIVERGED",
    "NOT_FINITE",
    "NOT_POSITIVE_DEFINITE",
    "SINGULAR",
    "TWO_PI",
    "assemble",
    "envelope_cholesky",
    "envelope_solve",
    "load",
    "load_envelope_cholesky",
    "load_newton_iterations",
    "newton_iterations",
]
