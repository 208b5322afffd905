"""Kinematics of the tendon-driven Kresling robotic arm (Kaufmann & Li, Section 4, Eqs. 6-12).

An arm is a chain of ``n`` identical Kresling modules, each in stable state (0) (a soft *joint*)
or (1) (a stiff *link*).  A configuration is written as in the paper, base to tip, one digit
(the module's stable state) per module: ``"101"`` is link, joint, link (``n_(0) = 1``).
Markers ``A, B, C, D, ...`` sit at the module ends (``A`` at the base); ``H_A^X`` is the
homogeneous transform from the base frame ``A`` to the frame at marker ``X`` (Eqs. 6-7).

SI units throughout (m, rad).

Tendon geometry
---------------
Three tendons run parallel to the arm axis at the distance ``d`` (``tendon_radius``, 32 mm in
the paper).  In every module frame (``z`` along the module axis, right-handed) tendon i is at the
azimuth 0, tendon ii at 120 deg and tendon iii at 240 deg.  Tendons are fixed in the body, so the
same azimuths hold in every module frame along the chain.

Joint modules (state 0): the paper's constant-curvature model (Eqs. 8-11, N = 1)
--------------------------------------------------------------------------------
With ``q = sqrt(l_i**2 + l_ii**2 + l_iii**2 - l_i l_ii - l_ii l_iii - l_i l_iii)``:

* ``theta = 2 N asin(q / (3 N d))`` with ``N = 1`` (Eq. 10);
* ``kappa = 2 q / (d (l_i + l_ii + l_iii))`` (Eq. 11);
* ``phi`` from Eq. 9, evaluated with ``atan2``:
  ``phi = atan2(sqrt(3)/3 (l_ii + l_iii - 2 l_i), l_ii - l_iii)``.

The paper's ``atan`` only fixes ``phi`` modulo pi (and is 0/0 when tendon i alone is pulled).
With the azimuths above, the geometric tendon lengths of an arc bending towards the azimuth
``beta`` are ``l_j = c - a cos(psi_j - beta)`` (``a > 0``, see below), for which the numerator is
``3 a cos(beta) / sqrt(3)`` and the denominator ``-sqrt(3) a sin(beta)``: ``atan2`` of the two
gives ``phi = beta + pi/2``.  In the paper's ``H_(0)`` (Eq. 8) the tip moves towards
``(sin phi, -cos phi) = (cos beta, sin beta)``, i.e. towards ``beta``: the ``atan2`` form is the
one consistent with Eq. 8.  Pulling tendon i (``l_i < l_ii = l_iii``) gives ``phi = pi/2``,
``beta = 0``: the module bends towards tendon i, as it must (checked in the tests).

``N = 1`` means that each tendon is one straight chord from the base plate to the tip plate of the
module (the Jones model with ``N`` segments has ``N`` chords per tendon).  The chord of a tendon
at the signed distance ``d cos(psi_j - beta)`` from the axis, towards the centre of curvature, is
``l_j = 2 sin(theta/2) (1/kappa - d cos(psi_j - beta))``, from which Eqs. 10-11 follow exactly
(so ``a = 2 d sin(theta/2)``, and the mean tendon length equals the chord of the centre line).
The arc length of the centre line is ``s = theta / kappa = mean(l) / sinc(theta/2)``.

The transform.  Eq. 8 is ``H_(0) = [Rz(phi) Rx(theta), o]`` with
``o = kappa^-1 (sin phi (1 - cos theta), -cos phi (1 - cos theta), sin theta)``.  Its rotation
carries an extra twist ``Rz(phi)`` about the tip axis compared with the body frame of a bent,
untwisted module, ``Rz(phi) Rx(theta) Rz(-phi)`` (a rotation by ``theta`` about the bending axis
``(cos phi, sin phi, 0)``).  The twist does not move the tip of that module, but chained as it
stands it would turn the next module's tendons by ``phi`` (90 deg for the paper's actuation) and
make the (000) arm non-planar, and it is discontinuous at ``theta = 0`` (``phi`` is undefined
there).  This module therefore uses the untwisted body frame ``Rz(phi) Rx(theta) Rz(-phi)`` with
the paper's translation ``o``; :func:`paper_joint_transform` gives Eq. 8 verbatim, and the tests
check that the two share the tip position and differ by ``Rz(phi)`` only.

The translation is evaluated without ``1/kappa``: ``o = mean(l) (sin(theta/2) u, cos(theta/2))``
with ``u = (cos beta, sin beta, 0)`` (the chord of the arc has the length ``mean(l)`` and makes the
angle ``theta/2`` with the base axis).  Equal tendon lengths (the straight limit) give exactly
``theta = 0``, the identity rotation and ``o = (0, 0, l)``: no 0/0 anywhere.

Rest length.  An unactuated joint module is straight with all tendon lengths equal to the
module length at state (0), ``2 L_(0)`` (``design.module_length(0)``, 30 mm for the paper's arm);
``TendonArm.joint_rest_length`` overrides it.

Link modules (state 1): straight, ``H_(1) = [I, (0, 0, L_(1))]`` with
``L_(1) = design.module_length(1)`` (111.6 mm for the paper's arm, Eq. 12).

Actuation
---------
The paper pulls tendon i by ``dl`` and releases ii and iii by ``dl/2`` each; the change is
shared equally by the ``n_(0)`` joint modules (the links do not deform).  Generalized to a bending
azimuth ``beta``, the motor displacements are ``Delta l_j = -dl cos(psi_j - beta)``
(``beta = 0``: ``(-dl, dl/2, dl/2)``): every joint module then gets the tendon lengths
``l_rest - (dl / n_(0)) cos(psi_j - beta)``, so all joints bend alike in one plane and the sum of
the tendon lengths is conserved.  Per joint, ``q = 1.5 |dl| / n_(0)`` and
``theta = 2 asin(|dl| / (2 d n_(0)))``.  Arbitrary per-joint tendon lengths are accepted as well.
A tendon length must be positive and ``q <= 3 d`` (``theta <= pi``); (11...1) is immobile
(``dl`` must be 0).

Inverse kinematics
------------------
With the two actuation inputs ``(dl, beta)`` the arm is planar, in the plane through the axis at
the azimuth ``beta``; the reachable tips of a configuration form a surface of revolution about
the base axis.  :func:`inverse_kinematics` takes ``beta`` as the target's azimuth, minimizes the
distance over ``dl`` for every configuration (grid, then bounded least squares) and returns the
configuration with the smallest distance; among configurations that reach the target (distance
below a tolerance) the one with the fewest joints, then the smallest ``|dl|``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy import optimize

from .design import KreslingDesign

__all__ = [
    "PAPER_ACTUATION_LEVELS_MM",
    "PAPER_TENDON_RADIUS",
    "TENDON_AZIMUTHS",
    "ArmPose",
    "IKCandidate",
    "IKResult",
    "JointShape",
    "TendonArm",
    "actuation_range",
    "all_configurations",
    "arc_tendon_lengths",
    "centerline",
    "forward_kinematics",
    "inverse_kinematics",
    "joint_shape",
    "joint_tendon_lengths",
    "joint_transform",
    "link_transform",
    "marker_labels",
    "paper_arm_design",
    "paper_joint_transform",
    "parse_configuration",
    "report_summary",
    "tendon_displacements",
]

#: Azimuths of tendons i, ii, iii about the module axis [rad].
TENDON_AZIMUTHS = np.array([0.0, 2.0 * np.pi / 3.0, 4.0 * np.pi / 3.0])
#: Distance of the tendons from the module axis in the paper's arm [m].
PAPER_TENDON_RADIUS = 0.032
#: The paper's actuation levels (Fig. 7): dl_i = level * n_(0) [mm].
PAPER_ACTUATION_LEVELS_MM = (0.0, 8.0, 14.0, 20.0)

_SQRT3 = math.sqrt(3.0)
# cos and sin of the tendon azimuths, exact (so that the paper's actuation gives exactly
# l_ii = l_iii and an exactly planar arm)
_TENDON_COS = np.array([1.0, -0.5, -0.5])
_TENDON_SIN = np.array([0.0, 0.5 * _SQRT3, -0.5 * _SQRT3])


def _cos_from(azimuth) -> np.ndarray:
    """``cos(psi_j - azimuth)`` for the three tendons, shape ``(..., 3)``."""
    a = np.asarray(azimuth, dtype=float)[..., None]
    return _TENDON_COS * np.cos(a) + _TENDON_SIN * np.sin(a)


def paper_arm_design() -> KreslingDesign:
    """The module design of the paper's arm: N = 10, lam = 0.9, L0 = 15 mm, R = 30 mm."""
    return KreslingDesign.from_mm(10, 30.0, 15.0, 0.9)


@dataclass(frozen=True)
class TendonArm:
    """A tendon-driven arm of ``n_modules`` identical Kresling modules (immutable).

    Parameters
    ----------
    design : KreslingDesign
        The module design; a link has the length ``design.module_length(1)`` [m].
    n_modules : int
        Number of modules, >= 1 (3 in the paper).
    tendon_radius : float
        Distance ``d`` of the three tendons from the axis [m], > 0 (0.032 in the paper).
    joint_rest_length : float or None
        Tendon length of an unactuated (straight) joint module [m], > 0; ``None`` means the
        module length at state (0), ``design.module_length(0) = 2 L0``.
    """

    design: KreslingDesign
    n_modules: int = 3
    tendon_radius: float = PAPER_TENDON_RADIUS
    joint_rest_length: float | None = None

    def __post_init__(self) -> None:
        n = self.n_modules
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ValueError(f"n_modules must be an integer >= 1, got {n!r}")
        object.__setattr__(self, "n_modules", int(n))
        d = self.tendon_radius
        if not isinstance(d, int | float) or not math.isfinite(d) or d <= 0.0:
            raise ValueError(f"tendon_radius d must be a finite length > 0 m, got {d!r}")
        object.__setattr__(self, "tendon_radius", float(d))
        rest = self.joint_rest_length
        if rest is None:
            rest = self.design.module_length(0)
        if not isinstance(rest, int | float) or not math.isfinite(rest) or rest <= 0.0:
            raise ValueError(f"joint_rest_length must be a finite length > 0 m, got {rest!r}")
        object.__setattr__(self, "joint_rest_length", float(rest))

    @classmethod
    def paper(cls, n_modules: int = 3) -> TendonArm:
        """The paper's arm: ``paper_arm_design()``, d = 32 mm, rest length 2 L0 = 30 mm."""
        return cls(paper_arm_design(), n_modules=n_modules)

    @property
    def link_length(self) -> float:
        """Length ``L_(1)`` of a module at state (1) [m]."""
        return self.design.module_length(1)

    def configurations(self) -> list[str]:
        """All ``2**n_modules`` configurations, ``'00..0'`` to ``'11..1'``."""
        return all_configurations(self.n_modules)


# ------------------------------------------------------------------ configurations
def all_configurations(n_modules: int) -> list[str]:
    """All configurations of ``n_modules`` modules as strings of 0/1, in binary order."""
    return ["".join(bits) for bits in itertools.product("01", repeat=int(n_modules))]


def parse_configuration(configuration: str | Sequence[int], n_modules: int) -> str:
    """Validate a configuration (string or sequence of 0/1, base to tip); return it as a string.

    Raises
    ------
    ValueError
        If it is not ``n_modules`` digits, each 0 (joint) or 1 (link).
    """
    if isinstance(configuration, str):
        text = configuration.strip().strip("()")
    else:
        try:
            text = "".join(str(int(s)) if int(s) == s else "?" for s in configuration)
        except (TypeError, ValueError):
            text = "?"
    if len(text) != n_modules or any(ch not in "01" for ch in text):
        raise ValueError(
            f"configuration must be a string of {n_modules} digits 0 (joint) or 1 (link), "
            f"base to tip, got {configuration!r}"
        )
    return text


def marker_labels(n_modules: int) -> list[str]:
    """Marker names at the module ends: ``A, B, ...`` (``P0, P1, ...`` beyond 26 markers)."""
    if n_modules + 1 <= 26:
        return [chr(ord("A") + i) for i in range(n_modules + 1)]
    return [f"P{i}" for i in range(n_modules + 1)]


# ------------------------------------------------------------------ one joint module
class JointShape(NamedTuple):
    """Constant-curvature shape of joint modules (arrays over the leading dimensions).

    Attributes
    ----------
    phi : ndarray
        The paper's angle phi of Eq. 9 (atan2 form) [rad]; 0 for a straight module.
    theta : ndarray
        Bending angle, Eq. 10 with N = 1 [rad], in [0, pi].
    kappa : ndarray
        Curvature, Eq. 11 [1/m].
    bending_azimuth : ndarray
        Azimuth ``beta = phi - pi/2`` of the direction the tip moves towards [rad].
    chord : ndarray
        Base-to-tip distance = mean tendon length [m].
    arc_length : ndarray
        Centre-line arc length ``theta / kappa = chord / sinc(theta/2)`` [m].
    """

    phi: np.ndarray
    theta: np.ndarray
    kappa: np.ndarray
    bending_azimuth: np.ndarray
    chord: np.ndarray
    arc_length: np.ndarray


def _check_tendon_lengths(lengths: np.ndarray, d: float, name: str = "tendon_lengths") -> None:
    if lengths.shape[-1:] != (3,):
        raise ValueError(f"{name} must have 3 entries (tendons i, ii, iii) per module, "
                         f"got shape {lengths.shape}")
    if not np.all(np.isfinite(lengths)):
        raise ValueError(f"{name} must be finite")
    if np.any(lengths <= 0.0):
        raise ValueError(f"{name} must be > 0 m (a tendon chord cannot be shorter than 0), "
                         f"got min {lengths.min():.6g} m")


def _spread(lengths: np.ndarray) -> np.ndarray:
    """``q = sqrt(l1^2 + l2^2 + l3^2 - l1 l2 - l2 l3 - l1 l3)`` from differences [m]."""
    l1, l2, l3 = lengths[..., 0], lengths[..., 1], lengths[..., 2]
    return np.sqrt(0.5 * ((l1 - l2) ** 2 + (l2 - l3) ** 2 + (l3 - l1) ** 2))


def joint_shape(tendon_lengths, tendon_radius: float) -> JointShape:
    """Eqs. 9-11 (N = 1) for joint modules with the tendon lengths ``(..., 3)`` [m].

    Raises
    ------
    ValueError
        If a length is not positive or the spread exceeds ``3 d`` (bending angle above pi).
    """
    lengths = np.asarray(tendon_lengths, dtype=float)
    d = float(tendon_radius)
    _check_tendon_lengths(lengths, d)
    l1, l2, l3 = lengths[..., 0], lengths[..., 1], lengths[..., 2]
    q = _spread(lengths)
    ratio = q / (3.0 * d)
    if np.any(ratio > 1.0 + 1e-12):
        raise ValueError(
            "tendon_lengths: the spread sqrt(l1^2+l2^2+l3^2-l1 l2-l2 l3-l1 l3) must be <= 3 d "
            f"= {3.0 * d:.6g} m (bending angle <= pi), got {q.max():.6g} m"
        )
    theta = 2.0 * np.arcsin(np.minimum(ratio, 1.0))
    total = l1 + l2 + l3
    kappa = 2.0 * q / (d * total)
    phi = np.arctan2((l2 + l3 - 2.0 * l1) / _SQRT3, l2 - l3)
    chord = total / 3.0
    arc_length = chord / np.sinc(theta / (2.0 * np.pi))  # np.sinc(x) = sin(pi x)/(pi x)
    return JointShape(phi, theta, kappa, phi - 0.5 * np.pi, chord, arc_length)


def _bend_transform(theta: np.ndarray, beta: np.ndarray, chord: np.ndarray) -> np.ndarray:
    """Untwisted body frame of an arc: rotation by theta about (-sin b, cos b, 0); (..., 4, 4)."""
    theta, beta, chord = np.broadcast_arrays(theta, beta, chord)
    c, s = np.cos(theta), np.sin(theta)
    cb, sb = np.cos(beta), np.sin(beta)
    v = 1.0 - c
    H = np.zeros(theta.shape + (4, 4))
    # Rodrigues with the axis k = (-sb, cb, 0): R = I + s K + (1 - c) K^2.
    H[..., 0, 0] = 1.0 - v * cb * cb
    H[..., 0, 1] = -v * cb * sb
    H[..., 0, 2] = s * cb
    H[..., 1, 0] = -v * cb * sb
    H[..., 1, 1] = 1.0 - v * sb * sb
    H[..., 1, 2] = s * sb
    H[..., 2, 0] = -s * cb
    H[..., 2, 1] = -s * sb
    H[..., 2, 2] = c
    half = 0.5 * theta
    H[..., 0, 3] = chord * np.sin(half) * cb
    H[..., 1, 3] = chord * np.sin(half) * sb
    H[..., 2, 3] = chord * np.cos(half)
    H[..., 3, 3] = 1.0
    return H


def joint_transform(tendon_lengths, tendon_radius: float) -> np.ndarray:
    """Transform base -> tip of joint modules with the tendon lengths ``(..., 3)`` [m]; (..., 4, 4).

    The rotation is the untwisted body frame ``Rz(phi) Rx(theta) Rz(-phi)``, the translation that
    of Eq. 8 (see the module docstring); exact and finite in the straight limit.
    """
    shape = joint_shape(tendon_lengths, tendon_radius)
    return _bend_transform(shape.theta, shape.bending_azimuth, shape.chord)


def paper_joint_transform(phi: float, theta: float, kappa: float) -> np.ndarray:
    """The paper's Eq. 8, ``H_(0)``, verbatim (rotation ``Rz(phi) Rx(theta)``); needs kappa > 0.

    Parameters are in rad, rad and 1/m.  Kept for reference and the tests; the arm uses
    :func:`joint_transform`, which has the same translation and no twist ``Rz(phi)``.
    """
    if not kappa > 0.0:
        raise ValueError(f"kappa must be > 0 1/m in Eq. 8 (it divides), got {kappa!r}")
    cp, sp, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    r = 1.0 / kappa
    return np.array([
        [cp, -sp * ct, sp * st, r * sp * (1.0 - ct)],
        [sp, cp * ct, -cp * st, -r * cp * (1.0 - ct)],
        [0.0, st, ct, r * st],
        [0.0, 0.0, 0.0, 1.0],
    ])


def link_transform(length: float) -> np.ndarray:
    """Eq. 12: a straight link of the given length [m]; (4, 4)."""
    H = np.eye(4)
    H[2, 3] = float(length)
    return H


def arc_tendon_lengths(theta, bending_azimuth, arc_length, tendon_radius: float) -> np.ndarray:
    """Tendon chord lengths ``(..., 3)`` [m] of a constant-curvature module (inverse of Eqs. 9-11).

    Parameters
    ----------
    theta : array_like
        Bending angle [rad], in [0, pi].
    bending_azimuth : array_like
        Azimuth ``beta`` towards which the tip moves [rad].
    arc_length : array_like
        Centre-line arc length [m].
    tendon_radius : float
        ``d`` [m].

    Returns
    -------
    ndarray
        ``l_j = 2 sin(theta/2) (1/kappa - d cos(psi_j - beta))`` [m].  The value is signed: it is
        negative for a tendon beyond the centre of curvature, outside the model's domain
        (:func:`joint_shape` accepts positive lengths only).
    """
    theta = np.asarray(theta, dtype=float)[..., None]
    beta = np.asarray(bending_azimuth, dtype=float)[..., None]
    s = np.asarray(arc_length, dtype=float)[..., None]
    half_sin = np.sin(0.5 * theta)
    chord = s * np.sinc(theta / (2.0 * np.pi))
    return chord - 2.0 * tendon_radius * half_sin * _cos_from(beta[..., 0])


# ------------------------------------------------------------------ actuation
def tendon_displacements(dl: float, azimuth: float = 0.0) -> np.ndarray:
    """Motor displacements (tendon length changes) ``(3,)`` [m] for a pull ``dl`` [m].

    ``Delta l_j = -dl cos(psi_j - azimuth)``; ``azimuth = 0`` is the paper's actuation
    ``(-dl, dl/2, dl/2)`` (pull tendon i, release ii and iii by half).
    """
    return -float(dl) * _cos_from(float(azimuth))


def actuation_range(arm: TendonArm, configuration: str | Sequence[int],
                    azimuth: float = 0.0) -> tuple[float, float]:
    """Open interval ``(lo, hi)`` [m] of the total pull ``dl`` keeping every tendon physical.

    Per joint module ``delta = dl / n_(0)``; tendon lengths ``l_rest - delta cos(psi_j - azimuth)``
    must stay > 0 and ``|delta| <= 2 d`` (bending angle <= pi).  ``(0, 0)`` for an arm without
    joints (immobile).
    """
    config = parse_configuration(configuration, arm.n_modules)
    n0 = config.count("0")
    if n0 == 0:
        return (0.0, 0.0)
    cos = _cos_from(float(azimuth))
    rest, d = arm.joint_rest_length, arm.tendon_radius
    hi = min(rest / cos.max(), 2.0 * d)
    lo = -min(rest / -cos.min(), 2.0 * d)
    return (n0 * lo, n0 * hi)


def _check_dl(arm: TendonArm, config: str, dl: float, azimuth: float) -> None:
    if not math.isfinite(dl):
        raise ValueError(f"dl must be a finite length [m], got {dl!r}")
    lo, hi = actuation_range(arm, config, azimuth)
    if config.count("0") == 0:
        if dl != 0.0:
            raise ValueError(f"configuration {config} has no joint module and is immobile: "
                             f"dl must be 0, got {dl!r} m")
        return
    if not lo < dl < hi:
        raise ValueError(
            f"dl = {dl:.6g} m gives a non-physical tendon length in configuration {config}: "
            f"valid range {lo:.6g} < dl < {hi:.6g} m"
        )


def joint_tendon_lengths(arm: TendonArm, configuration: str | Sequence[int], dl: float,
                         azimuth: float = 0.0) -> np.ndarray:
    """Tendon lengths ``(n_(0), 3)`` [m] of the joint modules for the pull ``dl`` [m]."""
    config = parse_configuration(configuration, arm.n_modules)
    dl = float(dl)
    azimuth = float(azimuth)
    _check_dl(arm, config, dl, azimuth)
    n0 = config.count("0")
    if n0 == 0:
        return np.zeros((0, 3))
    per_joint = arm.joint_rest_length + tendon_displacements(dl / n0, azimuth)
    return np.tile(per_joint, (n0, 1))


# ------------------------------------------------------------------ the chain
class ArmPose(NamedTuple):
    """Forward kinematics of one arm pose.

    Attributes
    ----------
    configuration : str
        Stable states base to tip, e.g. ``'101'``.
    frames : ndarray
        ``(n + 1, 4, 4)`` transforms ``H_A^X`` of the marker frames (``frames[0]`` = identity).
    markers : ndarray
        ``(n + 1, 3)`` marker positions in frame A [m].
    labels : tuple of str
        Marker names ``('A', 'B', ...)``.
    joint_tendon_lengths : ndarray
        ``(n_(0), 3)`` tendon lengths of the joint modules, base to tip [m].
    joints : JointShape
        Shapes of the joint modules (arrays of length ``n_(0)``).
    dl : float or None
        Total pull [m] if the pose came from the paper-style actuation.
    azimuth : float or None
        Bending azimuth of that actuation [rad].
    """

    configuration: str
    frames: np.ndarray
    markers: np.ndarray
    labels: tuple[str, ...]
    joint_tendon_lengths: np.ndarray
    joints: JointShape
    dl: float | None
    azimuth: float | None

    @property
    def tip(self) -> np.ndarray:
        """Tip marker position [m]."""
        return self.markers[-1]

    def markers_mm(self) -> dict[str, list[float]]:
        """Marker positions in mm, ``{'A': [x, y, z], ...}``."""
        return {k: [float(v) for v in p * 1e3] for k, p in zip(self.labels, self.markers,
                                                                strict=True)}


def _chain(arm: TendonArm, config: str, joint_lengths: np.ndarray) -> np.ndarray:
    """Marker frames ``(..., n + 1, 4, 4)`` for joint tendon lengths ``(..., n_(0), 3)``."""
    joint_H = joint_transform(joint_lengths, arm.tendon_radius)  # (..., n0, 4, 4)
    batch = joint_lengths.shape[:-2]
    frames = np.empty(batch + (arm.n_modules + 1, 4, 4))
    frames[..., 0, :, :] = np.eye(4)
    link = link_transform(arm.link_length)
    j = 0
    for i, state in enumerate(config):
        if state == "0":
            step = joint_H[..., j, :, :]
            j += 1
        else:
            step = link
        frames[..., i + 1, :, :] = frames[..., i, :, :] @ step
    return frames


def forward_kinematics(arm: TendonArm, configuration: str | Sequence[int], dl: float = 0.0,
                       azimuth: float = 0.0, tendon_lengths=None) -> ArmPose:
    """Marker frames and positions of the arm (Eqs. 6-7 with Eqs. 8-12).

    Parameters
    ----------
    arm : TendonArm
    configuration : str or sequence of int
        Stable state of each module, base to tip (``'101'``).
    dl : float
        Total pull of the paper-style actuation [m], shared by the joint modules (ignored when
        ``tendon_lengths`` is given).
    azimuth : float
        Bending azimuth of the actuation [rad]; 0 = the paper's (pull tendon i).
    tendon_lengths : array_like, optional
        ``(n_(0), 3)`` tendon lengths [m] of the joint modules, base to tip (any values).
    """
    config = parse_configuration(configuration, arm.n_modules)
    n0 = config.count("0")
    if tendon_lengths is None:
        lengths = joint_tendon_lengths(arm, config, dl, azimuth)
        dl_out, az_out = float(dl), float(azimuth)
    else:
        lengths = np.asarray(tendon_lengths, dtype=float).reshape(-1, 3) if np.size(
            tendon_lengths) else np.zeros((0, 3))
        if lengths.shape[0] != n0:
            raise ValueError(f"tendon_lengths must have one row of 3 lengths per joint module "
                             f"({n0} for configuration {config}), got {lengths.shape[0]}")
        dl_out, az_out = None, None
    shape = joint_shape(lengths, arm.tendon_radius)
    frames = _chain(arm, config, lengths)
    labels = tuple(marker_labels(arm.n_modules))
    return ArmPose(config, frames, frames[:, :3, 3].copy(), labels, lengths, shape, dl_out,
                   az_out)


def centerline(arm: TendonArm, pose: ArmPose, samples_per_joint: int = 24) -> np.ndarray:
    """Points ``(m, 3)`` [m] along the arm's centre line (arcs sampled, links straight)."""
    pts = [pose.frames[0, :3, 3]]
    t = np.linspace(0.0, 1.0, int(samples_per_joint) + 1)[1:]
    j = 0
    for i, state in enumerate(pose.configuration):
        if state == "1":
            pts.append(pose.frames[i + 1, :3, 3])
            continue
        theta = pose.joints.theta[j] * t
        beta = pose.joints.bending_azimuth[j]
        s = pose.joints.arc_length[j] * t
        chord = s * np.sinc(theta / (2.0 * np.pi))
        local = _bend_transform(theta, beta, chord)[:, :, 3]  # (m, 4) homogeneous points
        pts.extend((pose.frames[i] @ local.T).T[:, :3])
        j += 1
    return np.array(pts)


# ------------------------------------------------------------------ inverse kinematics
class IKCandidate(NamedTuple):
    """Best pose of one configuration for a target: pull ``dl`` [m], azimuth [rad], tip [m]."""

    configuration: str
    dl: float
    azimuth: float
    tip: np.ndarray
    distance: float


class IKResult(NamedTuple):
    """Inverse kinematics of a tip target.

    Attributes
    ----------
    configuration : str
        Chosen configuration.
    dl : float
        Total pull [m] (paper-style actuation, shared by the joints).
    azimuth : float
        Bending azimuth [rad].
    tendon_displacements : ndarray
        ``(3,)`` motor displacements of tendons i, ii, iii [m] (negative = pulled).
    tip : ndarray
        Reached (or nearest reachable) tip [m].
    distance : float
        Distance from the target [m].
    reachable : bool
        ``distance <= tolerance``.
    candidates : tuple of IKCandidate
        Best pose of every configuration, in binary order.
    """

    configuration: str
    dl: float
    azimuth: float
    tendon_displacements: np.ndarray
    tip: np.ndarray
    distance: float
    reachable: bool
    candidates: tuple[IKCandidate, ...]


def _tips(arm: TendonArm, config: str, dl: np.ndarray, azimuth: float) -> np.ndarray:
    n0 = config.count("0")
    per = arm.joint_rest_length - np.multiply.outer(dl / n0, _cos_from(azimuth))
    lengths = np.repeat(per[:, None, :], n0, axis=1)
    return _chain(arm, config, lengths)[:, -1, :3, 3]


def _best_for_configuration(arm: TendonArm, config: str, target: np.ndarray, azimuth: float,
                            samples: int) -> IKCandidate:
    if config.count("0") == 0:
        tip = np.array([0.0, 0.0, arm.n_modules * arm.link_length])
        return IKCandidate(config, 0.0, azimuth, tip, float(np.linalg.norm(tip - target)))
    lo, hi = actuation_range(arm, config, azimuth)
    margin = 1e-9 * (hi - lo)
    lo, hi = lo + margin, hi - margin
    grid = np.linspace(lo, hi, samples)
    dist = np.linalg.norm(_tips(arm, config, grid, azimuth) - target, axis=1)
    # seeds: local minima of the sampled distance, best first
    interior = np.flatnonzero((dist[1:-1] <= dist[:-2]) & (dist[1:-1] <= dist[2:])) + 1
    seeds = np.concatenate([interior, [0, samples - 1]])
    seeds = seeds[np.argsort(dist[seeds])][:4]
    scale = hi - lo
    best = None
    for k in seeds:
        x0 = (grid[k] - lo) / scale

        def residual(x):
            return (_tips(arm, config, lo + x * scale, azimuth)[0] - target) / scale

        sol = optimize.least_squares(residual, [x0], bounds=([0.0], [1.0]), xtol=1e-15,
                                     ftol=1e-15, gtol=1e-15, method="trf")
        dl = float(lo + sol.x[0] * scale)
        tip = _tips(arm, config, np.array([dl]), azimuth)[0]
        cand = IKCandidate(config, dl, azimuth, tip, float(np.linalg.norm(tip - target)))
        if best is None or cand.distance < best.distance:
            best = cand
    return best


def inverse_kinematics(arm: TendonArm, target, tolerance: float = 1e-9, samples: int = 201,
                       configurations: Sequence[str] | None = None) -> IKResult:
    """Configuration and actuation ``(dl, azimuth)`` that reach a target tip position.

    Parameters
    ----------
    arm : TendonArm
    target : array_like
        Target tip position ``(x, y, z)`` in frame A [m].
    tolerance : float
        Distance [m] below which the target counts as reached.
    samples : int
        Grid points over the actuation range before the local refinement.
    configurations : sequence of str, optional
        Configurations to consider (default all ``2**n``).

    Returns
    -------
    IKResult
        The reaching configuration with the fewest joints (then smallest ``|dl|``), or the
        nearest reachable point of all configurations and its distance.
    """
    p = np.asarray(target, dtype=float).reshape(-1)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"target must be a finite point (x, y, z) [m], got {target!r}")
    if not tolerance > 0.0:
        raise ValueError(f"tolerance must be > 0 m, got {tolerance!r}")
    configs = (arm.configurations() if configurations is None
               else [parse_configuration(c, arm.n_modules) for c in configurations])
    radial = math.hypot(p[0], p[1])
    azimuth = math.atan2(p[1], p[0]) if radial > 1e-15 else 0.0
    candidates = tuple(_best_for_configuration(arm, c, p, azimuth, int(samples))
                       for c in configs)
    reached = [c for c in candidates if c.distance <= tolerance]
    if reached:
        best = min(reached, key=lambda c: (c.configuration.count("0"), abs(c.dl)))
    else:
        best = min(candidates, key=lambda c: c.distance)
    return IKResult(best.configuration, best.dl, best.azimuth,
                    tendon_displacements(best.dl, best.azimuth), best.tip, best.distance,
                    bool(reached), candidates)


# ------------------------------------------------------------------ report
def report_summary(arm: TendonArm | None = None,
                   levels_mm: Sequence[float] = PAPER_ACTUATION_LEVELS_MM) -> dict:
    """Marker positions of all configurations at the actuation levels ``dl_i = level * n_(0)``.

    Returns a JSON-ready dict in mm / deg: the arm parameters and, per configuration,
    ``n0`` and a list of ``{'dl_mm', 'markers_mm', 'tip_mm', 'theta_deg'}`` (``theta_deg``: the
    bending angle of every joint module).  Default: the paper's arm and Fig. 7's levels.
    """
    arm = TendonArm.paper() if arm is None else arm
    out = {
        "design": {"N": arm.design.N, "lam": arm.design.lam, "L0_mm": arm.design.L0 * 1e3,
                   "R_mm": arm.design.R * 1e3},
        "n_modules": arm.n_modules,
        "d_mm": arm.tendon_radius * 1e3,
        "link_length_mm": arm.link_length * 1e3,
        "joint_rest_length_mm": arm.joint_rest_length * 1e3,
        "levels_mm": [float(v) for v in levels_mm],
        "configurations": {},
    }
    for config in arm.configurations():
        n0 = config.count("0")
        rows = []
        for level in levels_mm:
            dl = float(level) * n0 * 1e-3
            pose = forward_kinematics(arm, config, dl)
            rows.append({
                "dl_mm": dl * 1e3,
                "markers_mm": pose.markers_mm(),
                "tip_mm": [float(v) for v in pose.tip * 1e3],
                "theta_deg": [float(v) for v in np.degrees(pose.joints.theta)],
            })
        out["configurations"][config] = {"n0": n0, "levels": rows}
    return out
