"""The bar-hinge assembly as one compiled loop, and the compiled Newton corrector of a
displacement-controlled step (numba; the optional ``fast`` extra).

Division by zero gives inf or NaN as in numpy (``error_model="numpy"``), which the solvers
refuse as in the numpy path.  Imported only when the compiled kernel is chosen
(:func:`bar_hinge.structure.element_kernel`, ``KRESLING_KERNEL=numba``): importing numba
and loading this module from its cache cost about 0.5-0.7 s; compiling it, the first time
in a checkout, about 3.5-5 s (``cache=True`` keeps the machine code in ``__pycache__`` for
later processes).  See docs/performance.md for the policy.

* :func:`assemble`: the internal force and the tangent's entries, summed into their slots.
* :func:`envelope_cholesky`, :func:`envelope_solve`: the Cholesky factorization of a
  symmetric ``K_ff`` within the envelope of its lower triangle (the first column that any
  element fills in each row, ``_BlockPattern.first``), and the substitution.
* :func:`newton_iterations`: the corrector of ``solvers._newton_step`` (assembly, residual,
  acceptance test, factorization, correction, repeated) in one call.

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

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi


@njit(cache=True, nogil=True, error_model="numpy")
def _skew(v, S):  # pragma: no cover - compiled
    """``S = [v]x`` (``S y = v x y``)."""
    S[0, 0] = 0.0
    S[0, 1] = -v[2]
    S[0, 2] = v[1]
    S[1, 0] = v[2]
    S[1, 1] = 0.0
    S[1, 2] = -v[0]
    S[2, 0] = -v[1]
    S[2, 1] = v[0]
    S[2, 2] = 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def _cross(a, b, out):  # pragma: no cover - compiled
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True, nogil=True, error_model="numpy")
def _dot(a, b):  # pragma: no cover - compiled
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, nogil=True, error_model="numpy")
def _mod(a, b):  # pragma: no cover - compiled
    """``numpy.mod`` for floats: the remainder with the sign of ``b``."""
    return a % b


@njit(cache=True, nogil=True, error_model="numpy")
def assemble(
    x,
    bars,
    rest_length,
    axial_rigidity,
    hinges,
    rest_angle,
    hinge_rotational_stiffness,
    force_index,
    index,
    n_dofs,
    size,
):  # pragma: no cover - compiled
    """Internal force (n_dofs,) [N] and the stiffness entries summed into ``size`` slots [N/m].

    Parameters
    ----------
    x : (n_nodes, 3) float array
        Current node positions [m].
    bars, rest_length, axial_rigidity
        The bars (n_b, 2), their reference lengths [m] and ``EA`` [N].
    hinges, rest_angle, hinge_rotational_stiffness
        The hinges (n_h, 4), their rest angles [rad] and ``k L`` [N m/rad].
    force_index : (6 n_b + 12 n_h,) int array
        The global DOF of every element force entry.
    index : (36 n_b + 144 n_h,) int array
        The output slot of every element stiffness entry, ordered as
        ``_AssemblyPattern.dense_index`` (each bar's 6 x 6 matrix row by row, then each
        hinge's 12 x 12 matrix): the dense index, the block index or the CSR slot.
    n_dofs, size : int
        Lengths of the force vector and of the output.
    """
    force = np.zeros(n_dofs)
    out = np.zeros(size)
    nb = bars.shape[0]
    nh = hinges.shape[0]
    d = np.empty(3)
    blk = np.empty((3, 3))
    # ---------------------------------------------------------------- bars
    for e in range(nb):
        a = bars[e, 0]
        b = bars[e, 1]
        for c in range(3):
            d[c] = x[b, c] - x[a, c]
        L = rest_length[e]
        L2 = L * L
        eps = 0.5 * (_dot(d, d) / L2 - 1.0)
        ea_l = axial_rigidity[e] * L
        s = ea_l * eps
        for r in range(3):
            g = d[r] / L2
            fb = 6 * e
            force[force_index[fb + r]] -= s * g
            force[force_index[fb + 3 + r]] += s * g
            for c in range(3):
                blk[r, c] = ea_l * g * (d[c] / L2)
            blk[r, r] += s / L2
        base = 36 * e
        for r in range(3):
            for c in range(3):
                v = blk[r, c]
                out[index[base + 6 * r + c]] += v
                out[index[base + 6 * r + 3 + c]] -= v
                out[index[base + 6 * (3 + r) + c]] -= v
                out[index[base + 6 * (3 + r) + 3 + c]] += v
    # -------------------------------------------------------------- hinges
    u = np.empty(3)
    ev = np.empty(3)
    w = np.empty(3)
    m = np.empty(3)
    n = np.empty(3)
    mn = np.empty(3)
    G = np.empty(12)
    H = np.empty((12, 12))
    Se = np.empty((3, 3))
    Su = np.empty((3, 3))
    Sw = np.empty((3, 3))
    A = np.empty((3, 3))
    B = np.empty((3, 3))
    P = np.empty((3, 3))
    Q = np.empty((3, 3))
    Rw = np.empty((3, 3))
    Re = np.empty((3, 3))
    Da = np.empty(12)
    Db = np.empty(12)
    fbase = 6 * nb
    kbase = 36 * nb
    for h in range(nh):
        i = hinges[h, 0]
        j = hinges[h, 1]
        k = hinges[h, 2]
        l_ = hinges[h, 3]
        for c in range(3):
            u[c] = x[j, c] - x[i, c]
            ev[c] = x[j, c] - x[k, c]
            w[c] = x[l_, c] - x[k, c]
        _cross(u, ev, m)
        _cross(ev, w, n)
        s2 = _dot(ev, ev)
        s = math.sqrt(s2)
        q = _dot(m, m)
        p = _dot(n, n)
        # the angle (elements._angle), unwrapped around the rest angle
        _cross(m, n, mn)
        theta = _mod(math.atan2(_dot(mn, ev) / s, _dot(m, n)), TWO_PI)
        ref = rest_angle[h]
        theta = ref - _mod(ref - theta + math.pi, TWO_PI) + math.pi
        kl = hinge_rotational_stiffness[h]
        moment = kl * (theta - ref)
        # G = (g_i, g_j, g_k, g_l): the gradient of the opposite-signed angle
        aa = _dot(u, ev) / s2
        bb = _dot(w, ev) / s2
        for c in range(3):
            gi = (s / q) * m[c]
            gl = -(s / p) * n[c]
            G[c] = gi
            G[3 + c] = (aa - 1.0) * gi - bb * gl
            G[6 + c] = (bb - 1.0) * gl - aa * gi
            G[9 + c] = gl
        # rows of g_i: A [Dm], A = (s/q)(I - (2/q) m m^T), Dm = [Se, Su - Se, -Su, 0]
        # rows of g_l: B [Dn], B = -(s/p)(I - (2/p) n n^T), Dn = [0, -Sw, Sw - Se, Se]
        _skew(ev, Se)
        _skew(u, Su)
        _skew(w, Sw)
        for r in range(3):
            for c in range(3):
                dl = 1.0 if r == c else 0.0
                A[r, c] = (s / q) * (dl - (2.0 / q) * m[r] * m[c])
                B[r, c] = -(s / p) * (dl - (2.0 / p) * n[r] * n[c])
        for r in range(3):
            for c in range(3):
                P[r, c] = A[r, 0] * Se[0, c] + A[r, 1] * Se[1, c] + A[r, 2] * Se[2, c]
                Q[r, c] = A[r, 0] * Su[0, c] + A[r, 1] * Su[1, c] + A[r, 2] * Su[2, c]
                Rw[r, c] = B[r, 0] * Sw[0, c] + B[r, 1] * Sw[1, c] + B[r, 2] * Sw[2, c]
                Re[r, c] = B[r, 0] * Se[0, c] + B[r, 1] * Se[1, c] + B[r, 2] * Se[2, c]
        for r in range(3):
            ti = m[r] / (s * q)
            tl = -n[r] / (s * p)
            for c in range(3):
                # H rows 0..2 (g_i) and 9..11 (g_l), by node blocks i, j, k, l
                H[r, c] = P[r, c]
                H[r, 3 + c] = Q[r, c] - P[r, c] + ti * ev[c]
                H[r, 6 + c] = -Q[r, c] - ti * ev[c]
                H[r, 9 + c] = 0.0
                H[9 + r, c] = 0.0
                H[9 + r, 3 + c] = -Rw[r, c] + tl * ev[c]
                H[9 + r, 6 + c] = Rw[r, c] - Re[r, c] - tl * ev[c]
                H[9 + r, 9 + c] = Re[r, c]
        # a = u.e / s2, b = w.e / s2: gradients by node blocks
        for c in range(3):
            au = ev[c] / s2
            ae = (u[c] - 2.0 * aa * ev[c]) / s2
            be = (w[c] - 2.0 * bb * ev[c]) / s2
            Da[c] = -au
            Da[3 + c] = au + ae
            Da[6 + c] = -ae
            Da[9 + c] = 0.0
            Db[c] = 0.0
            Db[3 + c] = be
            Db[6 + c] = -au - be
            Db[9 + c] = au
        for r in range(3):
            gi = G[r]
            gl = G[9 + r]
            for c in range(12):
                hi = H[r, c]
                hl = H[9 + r, c]
                t = gi * Da[c] - gl * Db[c]
                H[3 + r, c] = (aa - 1.0) * hi + t - bb * hl
                H[6 + r, c] = (bb - 1.0) * hl - t - aa * hi
        # force -M G and stiffness kL G G^T - M H, summed into their slots
        fb = fbase + 12 * h
        base = kbase + 144 * h
        for r in range(12):
            force[force_index[fb + r]] -= moment * G[r]
            kg = kl * G[r]
            for c in range(12):
                out[index[base + 12 * r + c]] += kg * G[c] - moment * H[r, c]
    return force, out


def load() -> None:
    """Load the compiled :func:`assemble` from the cache (or compile it) for the argument
    types of the assembly, so that the first solve does not pay for it."""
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
    """Load (or compile) :func:`envelope_cholesky` and :func:`envelope_solve` for their
    argument types."""
    first = np.zeros(1, dtype=np.int64)
    L, _ = envelope_cholesky(np.eye(1), first)
    envelope_solve(L, first, np.ones((1, 1)))


@njit(cache=True, nogil=True, error_model="numpy")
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


@njit(cache=True, nogil=True, error_model="numpy")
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
    fb = np.empty(nb, dtype=np.int64)  # the envelope of a block: the least of its rows'
    for b in range(nb):
        m = first[3 * b]
        for a in range(1, 3):
            if first[3 * b + a] < m:
                m = first[3 * b + a]
        fb[b] = m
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
    for i in range(3 * nb, n):  # the rows left over, one by one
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
                return L, 1
    return L, 0


@njit(cache=True, nogil=True, error_model="numpy")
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


#: Outcomes of :func:`newton_iterations`.
CONVERGED, DIVERGED, NOT_FINITE, NOT_POSITIVE_DEFINITE, SINGULAR = 0, 1, 2, 3, 4


@njit(cache=True, nogil=True, error_model="numpy")
def _norm(v):  # pragma: no cover - compiled
    t = 0.0
    for i in range(v.shape[0]):
        t += v[i] * v[i]
    return math.sqrt(t)


@njit(cache=True, nogil=True, error_model="numpy")
def newton_iterations(
    nodes,
    bars,
    rest_length,
    axial_rigidity,
    hinges,
    rest_angle,
    hinge_rotational_stiffness,
    force_index,
    block_index,
    n_free,
    n_prescribed,
    first,
    free,
    u,
    f_target,
    rtol,
    atol,
    max_iterations,
    max_correction,
):  # pragma: no cover - compiled
    """The corrector of a displacement-controlled Newton step (``solvers._newton_step``) in
    one call: assembly into the free blocks, residual, acceptance test, Cholesky
    factorization within the envelope ``first`` and substitution, correction, until the
    step converges, diverges or needs numpy's LU.

    ``u`` (n_dofs,) [m], the predicted state, is updated in place.  ``f_target`` (n_dofs,)
    [N] is the external force of the step (``lam_new * f_ext_ref``); ``max_correction`` [m]
    the largest accepted correction norm (``10 * length_scale``).

    Returns ``(outcome, iteration, residual, f, out, L, factor_status)``: the internal force
    and the block output (``K_ff``, ``K_fp``, dump, as ``BarHingeStructure._force_and_blocks``
    lays it out) of the last iterate.  ``CONVERGED``: ``L`` is the envelope factor of the
    converged ``K_ff`` when ``factor_status`` is 0 (see :func:`envelope_cholesky`).
    ``DIVERGED``: a non-finite or too large correction, or ``max_iterations`` reached.
    ``NOT_FINITE``: ``u`` or ``f`` not finite at ``iteration``.  ``NOT_POSITIVE_DEFINITE``:
    ``K_ff`` of ``iteration`` (assembled, not converged) has no Cholesky factor: the caller
    continues that iteration with an LU solve.  ``SINGULAR``: the correction of
    ``iteration`` is not finite.
    """
    n = u.shape[0]
    nf = n_free
    size = nf * (nf + n_prescribed) + 1
    x = np.empty((n // 3, 3))
    r = np.empty(nf)
    b = np.empty((nf, 1))
    res = np.inf
    f = np.zeros(n)
    out = np.zeros(size)
    L = np.zeros((0, 0))
    scale_ext = _norm(f_target)
    for it in range(max_iterations + 1):
        for a in range(n // 3):
            for c in range(3):
                x[a, c] = nodes[a, c] + u[3 * a + c]
        f, out = assemble(
            x,
            bars,
            rest_length,
            axial_rigidity,
            hinges,
            rest_angle,
            hinge_rotational_stiffness,
            force_index,
            block_index,
            n,
            size,
        )
        finite = True
        for i in range(n):
            if not (math.isfinite(u[i]) and math.isfinite(f[i])):
                finite = False
        if not finite:
            return NOT_FINITE, it, np.nan, f, out, L, 2
        for i in range(nf):
            r[i] = f_target[free[i]] - f[free[i]]
        res = _norm(r)
        scale = max(_norm(f), scale_ext)
        Kff = out[: nf * nf].reshape((nf, nf))
        if res <= rtol * scale + atol:
            L, status = envelope_cholesky(Kff, first)
            return CONVERGED, it, res, f, out, L, status
        if it == max_iterations:
            break
        L, status = envelope_cholesky(Kff, first)
        if status != 0:
            return NOT_POSITIVE_DEFINITE, it, res, f, out, L, status
        for i in range(nf):
            b[i, 0] = r[i]
        du = envelope_solve(L, first, b)
        t = 0.0
        for i in range(nf):
            if not math.isfinite(du[i, 0]):
                return SINGULAR, it, res, f, out, L, status
            t += du[i, 0] * du[i, 0]
        if math.sqrt(t) > max_correction:
            return DIVERGED, it, res, f, out, L, status
        for i in range(nf):
            u[free[i]] += du[i, 0]
    return DIVERGED, max_iterations, res, f, out, L, 1


def load_newton_iterations() -> None:
    """Load (or compile) :func:`newton_iterations` for its argument types."""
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
