"""The bar-hinge assembly as one compiled loop (numba; the optional ``fast`` extra).

Division by zero gives inf or NaN as in numpy (``error_model="numpy"``), which the solvers
refuse as in the numpy path.  Imported only when the compiled kernel is chosen
(:func:`bar_hinge.structure.element_kernel`, ``KRESLING_KERNEL=numba``): importing numba
costs about 0.3 s and loading this module from its cache about 0.3 s more; compiling it,
the first time in a checkout, about 3.5 s (``cache=True`` keeps the machine code in
``__pycache__`` for later processes).  See docs/performance.md for the policy.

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
    empty = np.zeros(0)
    assemble(
        np.zeros((1, 3)),
        np.zeros((0, 2), dtype=np.int64),
        empty,
        empty,
        np.zeros((0, 4), dtype=np.int64),
        empty,
        empty,
        np.zeros(0, dtype=np.int64),
        np.zeros(0, dtype=np.int64),
        3,
        1,
    )


@njit(cache=True, nogil=True, error_model="numpy")
def cho_solve(L, b):  # pragma: no cover - compiled
    """``x`` with ``L L^T x = b``: ``L`` (n, n) lower triangular (``numpy.linalg.cholesky``),
    ``b`` (n, k); forward and back substitution."""
    n, k = b.shape
    x = np.empty((n, k))
    for c in range(k):
        for i in range(n):
            t = b[i, c]
            for j in range(i):
                t -= L[i, j] * x[j, c]
            x[i, c] = t / L[i, i]
        for i in range(n - 1, -1, -1):
            t = x[i, c]
            for j in range(i + 1, n):
                t -= L[j, i] * x[j, c]
            x[i, c] = t / L[i, i]
    return x


def load_cho_solve() -> None:
    """Load (or compile) :func:`cho_solve` for its argument types."""
    cho_solve(np.eye(1), np.ones((1, 1)))
