"""Loading the compiled kernels from numba's cache (or compiling them) for the argument types
of a real structure, so that the first solve does not pay for it (about 0.5-0.7 s with numba's
import from the cache, 3.5-5 s to compile; docs/performance.md)."""

from __future__ import annotations

import numpy as np

from .assembly import assemble
from .envelope import envelope_cholesky, envelope_solve
from .newton import newton_iterations


def load() -> None:
    """Load the compiled :func:`~bar_hinge._compiled.assembly.assemble` from the cache (or
    compile it) for the argument types of the assembly, so that the first solve does not pay
    for it."""
    assemble(*_empty_structure(), 3, 1)


def _empty_structure() -> tuple:
    """The element arguments of :func:`assemble` and :func:`newton_iterations` for one node
    and no element (the argument types of a real structure), for the loaders: positions,
    bars, rest lengths, ``EA``, hinges, rest angles, ``k L``, force and block indices."""
    empty = np.zeros(0)
    none = np.zeros(0, dtype=np.int64)
    return (
        np.zeros((1, 3)),
        np.zeros((0, 2), dtype=np.int64),
        empty,
        empty,
        np.zeros((0, 4), dtype=np.int64),
        empty,
        empty,
        none,
        none,
    )


def load_envelope_cholesky() -> None:
    """Load (or compile) :func:`~bar_hinge._compiled.envelope.envelope_cholesky` and
    ``envelope_solve`` for their argument types."""
    first = np.zeros(1, dtype=np.int64)
    L, _ = envelope_cholesky(np.eye(1), first)
    envelope_solve(L, first, np.ones((1, 1)))


def load_newton_iterations() -> None:
    """Load (or compile) :func:`~bar_hinge._compiled.newton.newton_iterations` for its
    argument types."""
    none = np.zeros(0, dtype=np.int64)
    newton_iterations(
        *_empty_structure(),
        0,
        0,
        none,
        none,
        np.zeros(3),
        np.zeros(3),
        1e-9,
        1e-12,
        0,
        1.0,
    )
