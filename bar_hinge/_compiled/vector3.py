"""Compiled helpers on 3-vectors (numba): cross product, dot product, skew matrix, and the
floating-point modulo of the angle unwrapping."""

from __future__ import annotations

from .jit import jit


@jit
def skew(v, S):  # pragma: no cover - compiled
    """``S = [v]x`` (``S y = v x y``), written into the (3, 3) array ``S``."""
    S[0, 0] = 0.0
    S[0, 1] = -v[2]
    S[0, 2] = v[1]
    S[1, 0] = v[2]
    S[1, 1] = 0.0
    S[1, 2] = -v[0]
    S[2, 0] = -v[1]
    S[2, 1] = v[0]
    S[2, 2] = 0.0


@jit
def cross(a, b, out):  # pragma: no cover - compiled
    """``out = a x b``."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@jit
def dot(a, b):  # pragma: no cover - compiled
    """``a . b``."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@jit
def mod(a, b):  # pragma: no cover - compiled
    """``numpy.mod`` for floats: the remainder with the sign of ``b``."""
    return a % b
