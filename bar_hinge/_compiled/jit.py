"""How the kernels of :mod:`bar_hinge._compiled` are compiled and cached: the one module of
the project that imports numba (``tests/test_import_directions.py``).

:func:`jit` compiles as ``numba.njit(cache=True, nogil=True, error_model="numpy")`` (division
by zero gives inf or NaN as in numpy, which the solvers refuse) and ties the cache of every
kernel to the sources of the whole package.  numba invalidates a cached function only when
its own file changes, not when a function it calls, defined in another file, does
(numba's "Cache invalidation" limitation): a kernel calls kernels of other modules (the
assembly the bars and hinges, the Newton corrector the assembly and the envelope Cholesky),
so numba's source stamp of each kernel is extended by a hash of every module of the package.
An edit of any of them recompiles all kernels once (about 3.5-5 s), as the single module did.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from numba import njit

_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy"}

#: The kernels compiled by :func:`jit`, in the order of their definition.
KERNELS: list = []


def _package_sources_hash() -> str:
    """SHA-256 (hex) of the names and texts of the package's modules."""
    h = hashlib.sha256()
    for path in sorted(Path(__file__).resolve().parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


SOURCES_HASH = _package_sources_hash()


def jit(func):
    """``func`` compiled with the package's numba options, its cache tied to the package's
    sources (where numba caches it: not if no cache directory is writable)."""
    kernel = njit(**_OPTIONS)(func)
    cache_file = getattr(getattr(kernel, "_cache", None), "_cache_file", None)
    if cache_file is not None and hasattr(cache_file, "_source_stamp"):
        cache_file._source_stamp = (cache_file._source_stamp, SOURCES_HASH)
    KERNELS.append(kernel)
    return kernel
