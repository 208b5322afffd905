"""The hinges of the compiled assembly (numba): the force and stiffness of a rotational
spring between two triangles, summed straight into their slots.

The same as :func:`bar_hinge.elements._hinge_force_stiffness`: the moment ``k L (theta -
theta_0)`` with the angle unwrapped around the rest angle (``elements._angle``), the
gradient ``G`` of the angle and its Hessian ``H`` (:func:`_outer_rows`, :func:`_inner_rows`;
:func:`bar_hinge.elements.dihedral_gradient_hessian`), the force ``-M G`` and the stiffness
``k L G G^T - M H``.
"""

from __future__ import annotations

import math

import numpy as np

from .jit import jit
from .vector3 import cross, dot, mod, skew

TWO_PI = 2.0 * math.pi


@jit
def add_hinges(
    x,
    hinges,
    rest_angle,
    hinge_rotational_stiffness,
    force_index,
    index,
    fbase,
    kbase,
    force,
    out,
):  # pragma: no cover - compiled
    """Add the internal force [N] and the stiffness entries [N/m] of every hinge to
    ``force`` and ``out``.

    Parameters
    ----------
    x : (n_nodes, 3) float array
        Current node positions [m].
    hinges, rest_angle, hinge_rotational_stiffness
        The hinges (n_h, 4), their rest angles [rad] and ``k L`` [N m/rad].
    force_index, index : int arrays
        The global DOF of every element force entry and the output slot of every element
        stiffness entry (see :func:`bar_hinge._compiled.assembly.assemble`).
    fbase, kbase : int
        Where the hinges' entries begin in ``force_index`` (``6 n_b``) and ``index``
        (``36 n_b``): each hinge has 12 force entries and its 12 x 12 matrix row by row.
    force, out : float arrays
        The internal force (n_dofs,) and the output slots, added to in place.
    """
    nh = hinges.shape[0]
    u = np.empty(3)
    ev = np.empty(3)
    w = np.empty(3)
    m = np.empty(3)
    n = np.empty(3)
    mn = np.empty(3)
    G = np.empty(12)
    H = np.empty((12, 12))
    work = np.empty((9, 3, 3))  # the 3 x 3 products of _outer_rows
    D = np.empty((2, 12))  # the gradients of a and b (_inner_rows)
    for h in range(nh):
        i = hinges[h, 0]
        j = hinges[h, 1]
        k = hinges[h, 2]
        l_ = hinges[h, 3]
        for c in range(3):
            u[c] = x[j, c] - x[i, c]
            ev[c] = x[j, c] - x[k, c]
            w[c] = x[l_, c] - x[k, c]
        cross(u, ev, m)
        cross(ev, w, n)
        s2 = dot(ev, ev)
        s = math.sqrt(s2)
        q = dot(m, m)
        p = dot(n, n)
        # the angle (elements._angle), unwrapped around the rest angle
        cross(m, n, mn)
        theta = mod(math.atan2(dot(mn, ev) / s, dot(m, n)), TWO_PI)
        ref = rest_angle[h]
        theta = ref - mod(ref - theta + math.pi, TWO_PI) + math.pi
        kl = hinge_rotational_stiffness[h]
        moment = kl * (theta - ref)
        # G = (g_i, g_j, g_k, g_l): the gradient of the opposite-signed angle
        aa = dot(u, ev) / s2
        bb = dot(w, ev) / s2
        for c in range(3):
            gi = (s / q) * m[c]
            gl = -(s / p) * n[c]
            G[c] = gi
            G[3 + c] = (aa - 1.0) * gi - bb * gl
            G[6 + c] = (bb - 1.0) * gl - aa * gi
            G[9 + c] = gl
        _outer_rows(u, ev, w, m, n, s, q, p, H, work)
        _inner_rows(u, ev, w, s2, aa, bb, G, H, D)
        # force -M G and stiffness kL G G^T - M H, summed into their slots
        fb = fbase + 12 * h
        base = kbase + 144 * h
        for r in range(12):
            force[force_index[fb + r]] -= moment * G[r]
            kg = kl * G[r]
            for c in range(12):
                out[index[base + 12 * r + c]] += kg * G[c] - moment * H[r, c]


@jit
def _outer_rows(u, ev, w, m, n, s, q, p, H, work):  # pragma: no cover - compiled
    """Rows 0..2 (of ``g_i``) and 9..11 (of ``g_l``) of the Hessian ``H`` (12, 12), by node
    blocks i, j, k, l, for the hinge vectors ``u = x_j - x_i``, ``ev = x_j - x_k``, ``w = x_l -
    x_k`` [m], ``m = u x ev``, ``n = ev x w``, ``s = |ev|``, ``q = |m|^2``, ``p = |n|^2``;
    ``work`` (9, 3, 3) is scratch."""
    Se = work[0]
    Su = work[1]
    Sw = work[2]
    A = work[3]
    B = work[4]
    P = work[5]
    Q = work[6]
    Rw = work[7]
    Re = work[8]
    # rows of g_i: A [Dm], A = (s/q)(I - (2/q) m m^T), Dm = [Se, Su - Se, -Su, 0]
    # rows of g_l: B [Dn], B = -(s/p)(I - (2/p) n n^T), Dn = [0, -Sw, Sw - Se, Se]
    skew(ev, Se)
    skew(u, Su)
    skew(w, Sw)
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


@jit
def _inner_rows(u, ev, w, s2, aa, bb, G, H, D):  # pragma: no cover - compiled
    """Rows 3..5 (of ``g_j``) and 6..8 (of ``g_k``) of the Hessian ``H`` from its rows of
    ``g_i`` and ``g_l`` (:func:`_outer_rows`) and the gradient ``G``, by the chain rule on
    ``g_j = (a - 1) g_i - b g_l``, ``g_k = (b - 1) g_l - a g_i``; ``s2 = |ev|^2`` [m^2],
    ``aa = a = u.ev / s2``, ``bb = b = w.ev / s2``; ``D`` (2, 12) is scratch."""
    Da = D[0]
    Db = D[1]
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
