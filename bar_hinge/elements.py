"""Vectorized bar and hinge element kernels (Liu & Paulino 2017; paper Appendix 1).

Every function takes arrays for many elements at once and returns per-element
values; assembly into global vectors and matrices lives in :mod:`bar_hinge.structure`.

Bars
    Green-Lagrange strain ``eps = (l**2 - L**2) / (2 L**2)`` and energy
    ``0.5 EA L eps**2`` (``EA`` the axial rigidity [N], ``L`` the reference length [m]).
Hinges
    The dihedral angle of Liu & Paulino over the hinge axis ``j -> k`` with wing
    nodes ``i`` and ``l``: ``theta = pi`` for a flat pair of facets, in ``[0, 2 pi)``.
    The angle is evaluated with ``atan2`` (no ``acos``) and unwrapped around the
    rest angle, so it is smooth through 0, pi and 2 pi.  Energy
    ``0.5 k L (theta - theta0)**2`` with ``k`` the stiffness per unit length
    [N m/(rad m) = N/rad] and ``L`` the reference hinge length [m].
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "bar_strain",
    "bar_energy_force_stiffness",
    "dihedral_angle",
    "dihedral_gradient",
    "dihedral_gradient_hessian",
    "hinge_energy_force_stiffness",
]

TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------- bars
def bar_strain(x: np.ndarray, bars: np.ndarray, rest_length: np.ndarray) -> np.ndarray:
    """Green-Lagrange strain of each bar.

    Parameters
    ----------
    x : (n_nodes, 3) array
        Current node positions [m].
    bars : (n_bars, 2) int array
        Node indices of each bar.
    rest_length : (n_bars,) array
        Reference lengths [m].
    """
    d = x[bars[:, 1]] - x[bars[:, 0]]
    return 0.5 * (np.einsum("ij,ij->i", d, d) / rest_length**2 - 1.0)


def bar_energy_force_stiffness(
    x: np.ndarray,
    bars: np.ndarray,
    rest_length: np.ndarray,
    axial_rigidity: np.ndarray,
    want_stiffness: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Energy [J], internal force (n_bars, 6) [N] and stiffness (n_bars, 6, 6) [N/m] of bars.

    The 6-vectors are ordered ``[x_a, y_a, z_a, x_b, y_b, z_b]`` for ``bars[:, 0] = a``
    and ``bars[:, 1] = b``.  The stiffness is the Appendix-1 matrix
    ``EA L (B + D u)(B + D u)^T + f L D`` written in current coordinates.
    """
    d = x[bars[:, 1]] - x[bars[:, 0]]
    L2 = rest_length**2
    eps = 0.5 * (np.einsum("ij,ij->i", d, d) / L2 - 1.0)
    energy = 0.5 * axial_rigidity * rest_length * eps**2
    # d eps / d x_b = d / L^2, d eps / d x_a = -d / L^2
    g = d / L2[:, None]
    s = axial_rigidity * rest_length * eps  # energy derivative w.r.t. eps
    force = np.concatenate([-s[:, None] * g, s[:, None] * g], axis=1)
    if not want_stiffness:
        return energy, force, None
    gg = np.concatenate([-g, g], axis=1)
    K = (axial_rigidity * rest_length)[:, None, None] * gg[:, :, None] * gg[:, None, :]
    geo = (s / L2)[:, None, None] * np.eye(3)[None]
    K[:, :3, :3] += geo
    K[:, 3:, 3:] += geo
    K[:, :3, 3:] -= geo
    K[:, 3:, :3] -= geo
    return energy, force, K


# ------------------------------------------------------------------------- hinges
def _hinge_vectors(x: np.ndarray, hinges: np.ndarray):
    xi, xj, xk, xl = (x[hinges[:, c]] for c in range(4))
    u = xj - xi  # r_ij
    e = xj - xk  # r_kj, along the hinge axis
    w = xl - xk  # r_kl
    m = np.cross(u, e)
    n = np.cross(e, w)
    return u, e, w, m, n


def dihedral_angle(
    x: np.ndarray, hinges: np.ndarray, reference: np.ndarray | None = None
) -> np.ndarray:
    """Dihedral angle of each hinge [rad].

    Parameters
    ----------
    x : (n_nodes, 3) array
        Node positions [m].
    hinges : (n_hinges, 4) int array
        ``(i, j, k, l)``: wing node, the two axis nodes, wing node.
    reference : (n_hinges,) array, optional
        Angles to unwrap around (normally the rest angles).  Without it the angle is
        returned in ``[0, 2 pi)``; with it, in ``(reference - pi, reference + pi]``.
    """
    _, e, _, m, n = _hinge_vectors(x, hinges)
    e_hat = e / np.linalg.norm(e, axis=1)[:, None]
    cos_part = np.einsum("ij,ij->i", m, n)
    sin_part = np.einsum("ij,ij->i", np.cross(m, n), e_hat)
    theta = np.mod(np.arctan2(sin_part, cos_part), TWO_PI)
    if reference is not None:
        theta = reference + np.angle(np.exp(1j * (theta - reference)))
    return theta


def dihedral_gradient(x: np.ndarray, hinges: np.ndarray) -> np.ndarray:
    """Gradient of the dihedral angle w.r.t. the 12 coordinates ``(x_i, x_j, x_k, x_l)``."""
    u, e, w, m, n = _hinge_vectors(x, hinges)
    return -_gradient_parts(u, e, w, m, n)[0]


def _gradient_parts(u, e, w, m, n):
    s2 = np.einsum("ij,ij->i", e, e)
    s = np.sqrt(s2)
    q = np.einsum("ij,ij->i", m, m)
    p = np.einsum("ij,ij->i", n, n)
    gi = (s / q)[:, None] * m
    gl = -(s / p)[:, None] * n
    a = np.einsum("ij,ij->i", u, e) / s2
    b = np.einsum("ij,ij->i", w, e) / s2
    gj = (a - 1.0)[:, None] * gi - b[:, None] * gl
    gk = (b - 1.0)[:, None] * gl - a[:, None] * gi
    grad = np.concatenate([gi, gj, gk, gl], axis=1)
    return grad, (s, s2, q, p, a, b, gi, gl)


def _skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices ``[v]x`` with ``[v]x y = v x y``, shape (n, 3, 3)."""
    S = np.zeros((v.shape[0], 3, 3))
    S[:, 0, 1] = -v[:, 2]
    S[:, 0, 2] = v[:, 1]
    S[:, 1, 0] = v[:, 2]
    S[:, 1, 2] = -v[:, 0]
    S[:, 2, 0] = -v[:, 1]
    S[:, 2, 1] = v[:, 0]
    return S


# Selection matrices (3 x 12) of u = x_j - x_i, e = x_j - x_k, w = x_l - x_k.
_I3 = np.eye(3)
_Z3 = np.zeros((3, 3))
_SEL_U = np.hstack([-_I3, _I3, _Z3, _Z3])
_SEL_E = np.hstack([_Z3, _I3, -_I3, _Z3])
_SEL_W = np.hstack([_Z3, _Z3, -_I3, _I3])


def dihedral_gradient_hessian(x: np.ndarray, hinges: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Analytic gradient (n, 12) and Hessian (n, 12, 12) of the dihedral angle.

    The gradient is Liu & Paulino's closed form (up to the sign convention of the
    difference vectors).  The Hessian is its exact
    derivative, written with the Jacobians of ``m = u x e`` and ``n = e x w``; it is
    symmetric and checked against finite differences in the tests.
    """
    u, e, w, m, n = _hinge_vectors(x, hinges)
    grad, (s, s2, q, p, a, b, gi, gl) = _gradient_parts(u, e, w, m, n)
    nh = u.shape[0]
    I3 = np.eye(3)[None]
    Su, Se, Sw = _skew(u), _skew(e), _skew(w)
    # Jacobians (n, 3, 12)
    Dm = -Se @ _SEL_U[None] + Su @ _SEL_E[None]
    Dn = -Sw @ _SEL_E[None] + Se @ _SEL_W[None]
    De = np.broadcast_to(_SEL_E, (nh, 3, 12))
    # g_i = s m / q
    dgi_dm = (s / q)[:, None, None] * (I3 - 2.0 * m[:, :, None] * m[:, None, :] / q[:, None, None])
    dgi_de = m[:, :, None] * e[:, None, :] / (s * q)[:, None, None]
    Dgi = dgi_dm @ Dm + dgi_de @ De
    # g_l = -s n / p
    dgl_dn = -(s / p)[:, None, None] * (I3 - 2.0 * n[:, :, None] * n[:, None, :] / p[:, None, None])
    dgl_de = -n[:, :, None] * e[:, None, :] / (s * p)[:, None, None]
    Dgl = dgl_dn @ Dn + dgl_de @ De
    # a = u.e / s2, b = w.e / s2  -> gradients (n, 12)
    Da = (
        np.einsum("ni,ij->nj", e, _SEL_U)
        + np.einsum("ni,ij->nj", u - 2.0 * a[:, None] * e, _SEL_E)
    ) / s2[:, None]
    Db = (
        np.einsum("ni,ij->nj", e, _SEL_W)
        + np.einsum("ni,ij->nj", w - 2.0 * b[:, None] * e, _SEL_E)
    ) / s2[:, None]
    Dgj = (
        (a - 1.0)[:, None, None] * Dgi
        + gi[:, :, None] * Da[:, None, :]
        - b[:, None, None] * Dgl
        - gl[:, :, None] * Db[:, None, :]
    )
    Dgk = (
        (b - 1.0)[:, None, None] * Dgl
        + gl[:, :, None] * Db[:, None, :]
        - a[:, None, None] * Dgi
        - gi[:, :, None] * Da[:, None, :]
    )
    H = np.concatenate([Dgi, Dgj, Dgk, Dgl], axis=1)
    H = 0.5 * (H + np.transpose(H, (0, 2, 1)))
    # The parts above differentiate the opposite-signed angle (r_ij = x_i - x_j in
    # Liu & Paulino's notation); flip to the angle of dihedral_angle().
    return -grad, -H


def hinge_energy_force_stiffness(
    x: np.ndarray,
    hinges: np.ndarray,
    rest_angle: np.ndarray,
    rotational_stiffness: np.ndarray,
    want_stiffness: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
    """Energy [J], internal force (n, 12) [N], stiffness (n, 12, 12) [N/m] and angle [rad].

    ``rotational_stiffness`` is the total spring constant ``k L`` of each hinge
    [N m/rad]; the stiffness matrix is Appendix 1's
    ``k L dtheta (x) dtheta + M d2theta`` with ``M = k L (theta - theta0)``.
    """
    theta = dihedral_angle(x, hinges, reference=rest_angle)
    moment = rotational_stiffness * (theta - rest_angle)
    energy = 0.5 * moment * (theta - rest_angle)
    if want_stiffness:
        grad, hess = dihedral_gradient_hessian(x, hinges)
        K = rotational_stiffness[:, None, None] * grad[:, :, None] * grad[:, None, :]
        K += moment[:, None, None] * hess
    else:
        grad = dihedral_gradient(x, hinges)
        K = None
    force = moment[:, None] * grad
    return energy, force, K, theta
