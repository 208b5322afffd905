"""The compiled Cholesky factorization of a symmetric ``K_ff`` within the envelope of its lower
triangle (numba; the first column that any element fills in each row,
``_BlockPattern.first``), and the substitution.

:func:`envelope_cholesky` and :func:`envelope_solve` serve the displacement-control solver
(:mod:`bar_hinge.solvers.lapack`, the compiled Newton corrector) and the tangent stiffness of
the bend (:func:`bar_hinge.bend.moment_angle_slope`).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import jit


@jit
def _all_finite(A):  # pragma: no cover - compiled
    """Whether every entry of the 2-D array ``A`` is finite (``0 * a`` is 0 for a finite
    ``a``, NaN for inf or NaN; four partial sums, no branch per entry)."""
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    t3 = 0.0
    for i in range(A.shape[0]):
        Ai = A[i]
        m = Ai.shape[0]
        j = 0
        while j + 3 < m:
            t0 += 0.0 * Ai[j]
            t1 += 0.0 * Ai[j + 1]
            t2 += 0.0 * Ai[j + 2]
            t3 += 0.0 * Ai[j + 3]
            j += 4
        while j < m:
            t0 += 0.0 * Ai[j]
            j += 1
    return (t0 + t1) + (t2 + t3) == 0.0


@jit
def envelope_cholesky(A, first):  # pragma: no cover - compiled
    """Cholesky factor ``L`` (``L L^T = A``, lower triangular) of a symmetric ``A`` whose
    lower triangle is zero left of column ``first[i]`` in row ``i`` (its envelope), and a
    status: 0 positive definite, 1 not (a pivot ``<= 0`` or NaN), 2 ``A`` not finite.

    The row-by-row (bordering) algorithm on the lower triangle, by blocks of three rows: the
    nine inner products of a 3 x 3 block are summed together over the columns that the
    envelopes of both block rows reach (no fill occurs outside the envelope; the entries of a
    block left of a row's own envelope come out exactly zero), then the block is solved
    against the diagonal block of its column (a 3 x 3 Cholesky factor); the last one or two
    rows, if ``n`` is not a multiple of 3, row by row.  Only the lower triangle of ``A`` is
    read (as ``numpy.linalg.cholesky`` does).  For the bend's 148 free DOFs this is about a
    sixth of the dense work and half the time of LAPACK's ``potrf`` through numpy; the factor
    is the same to round-off (the divisions by the pivots are products with their
    reciprocals).
    """
    n = A.shape[0]
    L = np.zeros((n, n))
    if not _all_finite(A):
        return L, 2
    inv = np.empty(n)  # 1 / L[j, j]
    nb = n // 3
    fb = _block_envelope(first, nb)
    for bi in range(nb):
        i0 = 3 * bi
        fi = fb[bi]
        L0 = L[i0]
        L1 = L[i0 + 1]
        L2 = L[i0 + 2]
        for bj in range(fi // 3, bi + 1):
            j0 = 3 * bj
            fj = fb[bj]
            M0 = L[j0]
            M1 = L[j0 + 1]
            M2 = L[j0 + 2]
            s00 = 0.0
            s01 = 0.0
            s02 = 0.0
            s10 = 0.0
            s11 = 0.0
            s12 = 0.0
            s20 = 0.0
            s21 = 0.0
            s22 = 0.0
            for k in range(fi if fi > fj else fj, j0):
                a0 = L0[k]
                a1 = L1[k]
                a2 = L2[k]
                b0 = M0[k]
                b1 = M1[k]
                b2 = M2[k]
                s00 += a0 * b0
                s01 += a0 * b1
                s02 += a0 * b2
                s10 += a1 * b0
                s11 += a1 * b1
                s12 += a1 * b2
                s20 += a2 * b0
                s21 += a2 * b1
                s22 += a2 * b2
            t00 = A[i0, j0] - s00
            t10 = A[i0 + 1, j0] - s10
            t11 = A[i0 + 1, j0 + 1] - s11
            t20 = A[i0 + 2, j0] - s20
            t21 = A[i0 + 2, j0 + 1] - s21
            t22 = A[i0 + 2, j0 + 2] - s22
            if bj < bi:
                # X L_jj^T = T, row by row
                t01 = A[i0, j0 + 1] - s01
                t02 = A[i0, j0 + 2] - s02
                t12 = A[i0 + 1, j0 + 2] - s12
                d0 = inv[j0]
                d1 = inv[j0 + 1]
                d2 = inv[j0 + 2]
                m10 = M1[j0]
                m20 = M2[j0]
                m21 = M2[j0 + 1]
                x0 = t00 * d0
                x1 = (t01 - x0 * m10) * d1
                L0[j0] = x0
                L0[j0 + 1] = x1
                L0[j0 + 2] = (t02 - x0 * m20 - x1 * m21) * d2
                x0 = t10 * d0
                x1 = (t11 - x0 * m10) * d1
                L1[j0] = x0
                L1[j0 + 1] = x1
                L1[j0 + 2] = (t12 - x0 * m20 - x1 * m21) * d2
                x0 = t20 * d0
                x1 = (t21 - x0 * m10) * d1
                L2[j0] = x0
                L2[j0 + 1] = x1
                L2[j0 + 2] = (t22 - x0 * m20 - x1 * m21) * d2
            else:
                # the 3 x 3 Cholesky factor of the diagonal block
                if not t00 > 0.0:
                    return L, 1
                l00 = math.sqrt(t00)
                d0 = 1.0 / l00
                l10 = t10 * d0
                l20 = t20 * d0
                p = t11 - l10 * l10
                if not p > 0.0:
                    return L, 1
                l11 = math.sqrt(p)
                d1 = 1.0 / l11
                l21 = (t21 - l20 * l10) * d1
                p = t22 - l20 * l20 - l21 * l21
                if not p > 0.0:
                    return L, 1
                l22 = math.sqrt(p)
                L0[i0] = l00
                L1[i0] = l10
                L1[i0 + 1] = l11
                L2[i0] = l20
                L2[i0 + 1] = l21
                L2[i0 + 2] = l22
                inv[i0] = d0
                inv[i0 + 1] = d1
                inv[i0 + 2] = 1.0 / l22
    return L, _factor_rows(A, first, L, inv, 3 * nb)


@jit
def _block_envelope(first, nb):  # pragma: no cover - compiled
    """The envelope of each block of three rows: the least ``first`` of its rows."""
    fb = np.empty(nb, dtype=np.int64)
    for b in range(nb):
        m = first[3 * b]
        for a in range(1, 3):
            if first[3 * b + a] < m:
                m = first[3 * b + a]
        fb[b] = m
    return fb


@jit
def _factor_rows(A, first, L, inv, start):  # pragma: no cover - compiled
    """Rows ``start:`` of the envelope Cholesky factor ``L``, one by one (the rows left over
    by the blocks of three of :func:`envelope_cholesky`, whose rows above they use; ``inv``:
    the reciprocals of the pivots, completed in place); status 0, or 1 for a pivot ``<= 0``
    or NaN."""
    for i in range(start, A.shape[0]):
        fi = first[i]
        Li = L[i]
        for j in range(fi, i + 1):
            fj = first[j]
            Lj = L[j]
            t = A[i, j]
            for k in range(fi if fi > fj else fj, j):
                t -= Li[k] * Lj[k]
            if j < i:
                Li[j] = t * inv[j]
            elif t > 0.0:
                d = math.sqrt(t)
                Li[i] = d
                inv[i] = 1.0 / d
            else:
                return 1
    return 0


@jit
def envelope_solve(L, first, b):  # pragma: no cover - compiled
    """``x`` with ``L L^T x = b`` for the factor of :func:`envelope_cholesky`, ``b`` (n, k):
    forward substitution by rows, back substitution by the rows of ``L`` (columns of
    ``L^T``), both within the envelope."""
    n, k = b.shape
    x = np.empty((n, k))
    for c in range(k):
        for i in range(n):
            t = b[i, c]
            for j in range(first[i], i):
                t -= L[i, j] * x[j, c]
            x[i, c] = t / L[i, i]
        for i in range(n - 1, -1, -1):
            xi = x[i, c] / L[i, i]
            x[i, c] = xi
            for j in range(first[i], i):
                x[j, c] -= L[i, j] * xi
    return x
