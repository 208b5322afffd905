"""Kinematics of the tendon-driven arm (bar_hinge.arm, paper Section 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bar_hinge.arm import (
    PAPER_ACTUATION_LEVELS_MM,
    TENDON_AZIMUTHS,
    TendonArm,
    actuation_range,
    all_configurations,
    arc_tendon_lengths,
    centerline,
    forward_kinematics,
    inverse_kinematics,
    joint_shape,
    joint_transform,
    paper_joint_transform,
    parse_configuration,
    report_summary,
    tendon_displacements,
)
from bar_hinge.design import KreslingDesign

ARM = TendonArm.paper()
D = ARM.tendon_radius
REST = ARM.joint_rest_length


def _rotz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rotx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _independent_arc(theta: float, beta: float, s: float, d: float):
    """Tip frame and tendon chords of a constant-curvature arc, built from 3D points.

    The arc lies in the plane spanned by z and u = (cos b, sin b, 0), centre of curvature at
    r u with r = s / theta.  The tendon attachment points of the base plate are d (cos psi,
    sin psi, 0); those of the tip plate are the same points carried by the rigid motion of the
    plate (rotation by theta about the axis through the centre, direction z x u).
    """
    u = np.array([math.cos(beta), math.sin(beta), 0.0])
    axis = np.cross([0.0, 0.0, 1.0], u)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    Rm = np.eye(3) + math.sin(theta) * K + (1 - math.cos(theta)) * K @ K
    r = s / theta
    centre = r * u
    base_pts = d * np.stack([np.cos(TENDON_AZIMUTHS), np.sin(TENDON_AZIMUTHS),
                             np.zeros(3)], axis=1)
    tip_pts = (Rm @ (base_pts - centre).T).T + centre
    tip = Rm @ (-centre) + centre
    return tip, Rm, np.linalg.norm(tip_pts - base_pts, axis=1)


def _assert_rigid(H: np.ndarray) -> None:
    R = H[..., :3, :3]
    eye = np.broadcast_to(np.eye(3), R.shape)
    np.testing.assert_allclose(np.swapaxes(R, -1, -2) @ R, eye, atol=1e-13)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-13)
    bottom = np.broadcast_to([0, 0, 0, 1.0], H.shape[:-2] + (4,))
    np.testing.assert_array_equal(H[..., 3, :], bottom)


def test_every_transform_is_rigid():
    rng = np.random.default_rng(7)
    lengths = REST + rng.uniform(-0.02, 0.02, size=(500, 3))
    _assert_rigid(joint_transform(lengths, D))
    for config in ARM.configurations():
        lo, hi = actuation_range(ARM, config, azimuth=0.7)
        for dl in np.linspace(lo, hi, 7)[1:-1] if hi > lo else [0.0]:
            _assert_rigid(forward_kinematics(ARM, config, dl, azimuth=0.7).frames)


def test_joint_shape_recovers_independent_arc():
    """Tendon chords built from 3D points -> Eqs. 9-11 -> the same arc and tip frame."""
    for theta, beta, s in [(0.3, 0.0, 0.03), (1.1, 2.0, 0.04), (2.5, -2.6, 0.09),
                           (0.01, 4.0, 0.03)]:
        tip, Rm, chords = _independent_arc(theta, beta, s, D)
        np.testing.assert_allclose(arc_tendon_lengths(theta, beta, s, D), chords, rtol=1e-13)
        shape = joint_shape(chords, D)
        assert shape.theta == pytest.approx(theta, rel=1e-12)
        assert shape.kappa == pytest.approx(theta / s, rel=1e-12)
        assert shape.arc_length == pytest.approx(s, rel=1e-12)
        assert math.cos(shape.bending_azimuth - beta) == pytest.approx(1.0, abs=1e-13)
        H = joint_transform(chords, D)
        np.testing.assert_allclose(H[:3, 3], tip, atol=1e-15)
        np.testing.assert_allclose(H[:3, :3], Rm, atol=1e-13)


def test_paper_eq8_same_tip_and_differs_by_twist_only():
    chords = arc_tendon_lengths(0.8, 1.3, 0.03, D)
    shape = joint_shape(chords, D)
    H_paper = paper_joint_transform(float(shape.phi), float(shape.theta), float(shape.kappa))
    H = joint_transform(chords, D)
    np.testing.assert_allclose(H_paper[:3, 3], H[:3, 3], atol=1e-15)
    np.testing.assert_allclose(H_paper[:3, :3], _rotz(shape.phi) @ _rotx(shape.theta))
    np.testing.assert_allclose(H_paper[:3, :3], H[:3, :3] @ _rotz(shape.phi), atol=1e-13)


def test_pulling_tendon_i_bends_towards_tendon_i():
    for j in range(3):
        lengths = np.full(3, REST)
        lengths[j] -= 0.005
        shape = joint_shape(lengths, D)
        tip = joint_transform(lengths, D)[:3, 3]
        assert math.cos(shape.bending_azimuth - TENDON_AZIMUTHS[j]) == pytest.approx(1.0)
        assert math.atan2(tip[1], tip[0]) == pytest.approx(
            math.atan2(math.sin(TENDON_AZIMUTHS[j]), math.cos(TENDON_AZIMUTHS[j])), abs=1e-12)
    pose = forward_kinematics(ARM, "000", 0.03)
    assert pose.tip[0] > 0.0 and pose.tip[1] == 0.0
    assert float(pose.joints.phi[0]) == pytest.approx(math.pi / 2)  # the paper's phi, atan2
    np.testing.assert_allclose(tendon_displacements(0.008), [-0.008, 0.004, 0.004])


def test_continuous_at_zero_curvature():
    straight = joint_transform(np.full(3, REST), D)
    np.testing.assert_array_equal(straight, np.array(
        [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, REST], [0, 0, 0, 1.0]]))
    shape = joint_shape(np.full(3, REST), D)
    assert shape.theta == 0.0 and shape.kappa == 0.0 and shape.arc_length == REST
    for beta in (0.0, 1.0, 4.0):
        for eps in (1e-4, 1e-7, 1e-10):
            H = joint_transform(REST - eps * np.cos(TENDON_AZIMUTHS - beta), D)
            assert np.all(np.isfinite(H))
            assert np.max(np.abs(H - straight)) < 2.0 * eps / D  # O(eps) approach


def test_link_only_configurations_are_straight():
    L1 = ARM.link_length
    assert L1 * 1e3 == pytest.approx(111.6, abs=0.05)
    for n in (1, 2, 3, 5):
        arm = TendonArm.paper(n_modules=n)
        pose = forward_kinematics(arm, "1" * n)
        np.testing.assert_allclose(pose.markers[:, :2], 0.0, atol=0.0)
        np.testing.assert_allclose(pose.markers[:, 2], L1 * np.arange(n + 1), rtol=1e-15)
        with pytest.raises(ValueError, match="immobile"):
            forward_kinematics(arm, "1" * n, 0.001)
    # unactuated: straight, joints at the rest length 2 L0
    pose = forward_kinematics(ARM, "010", 0.0)
    assert pose.tip[2] == pytest.approx(2 * REST + L1, rel=1e-15)
    assert REST == pytest.approx(2 * ARM.design.L0)


def test_paper_actuation_shared_by_joints_and_planar():
    for config in all_configurations(3):
        n0 = config.count("0")
        for level in PAPER_ACTUATION_LEVELS_MM:
            pose = forward_kinematics(ARM, config, level * n0 * 1e-3)
            assert np.all(pose.markers[:, 1] == 0.0)  # the x-z plane of tendon i
            if n0:
                # per joint theta = 2 asin(dl_per_joint / (2 d))
                np.testing.assert_allclose(pose.joints.theta,
                                           2 * np.arcsin(level * 1e-3 / (2 * D)), rtol=1e-13)
                np.testing.assert_allclose(pose.joint_tendon_lengths.sum(axis=1), 3 * REST)


def test_marker_positions_regression_101():
    """Independent composition for (101): link, arc, link."""
    L1 = ARM.link_length
    for dl in (0.008, 0.014, 0.020):
        theta = 2 * math.asin(dl / (2 * D))
        s = REST / np.sinc(theta / (2 * np.pi))
        tip_arc, Rm, _ = _independent_arc(theta, 0.0, s, D)
        expected_C = np.array([0, 0, L1]) + tip_arc
        expected_D = expected_C + Rm @ np.array([0, 0, L1])
        pose = forward_kinematics(ARM, "101", dl)
        np.testing.assert_allclose(pose.markers[2], expected_C, atol=1e-15)
        np.testing.assert_allclose(pose.markers[3], expected_D, atol=1e-15)
    # regression value (mm) of the tip at dl = 20 mm
    np.testing.assert_allclose(pose.tip * 1e3, [75.655, 0.0, 229.971], atol=1e-3)


def test_arbitrary_tendon_lengths_and_rest_length_parameter():
    arm = TendonArm(ARM.design, n_modules=2, joint_rest_length=0.025)
    pose = forward_kinematics(arm, "00", 0.0)
    assert pose.tip[2] == pytest.approx(0.05)
    lengths = [[0.028, 0.031, 0.030], [0.030, 0.030, 0.026]]
    pose = forward_kinematics(arm, "00", tendon_lengths=lengths)
    H = joint_transform(lengths[0], D) @ joint_transform(lengths[1], D)
    np.testing.assert_allclose(pose.frames[-1], H)
    with pytest.raises(ValueError, match="one row"):
        forward_kinematics(arm, "00", tendon_lengths=lengths[:1])


@pytest.mark.parametrize("bad", ["12", "1010", "", "ab", [0, 2, 1]])
def test_bad_configuration(bad):
    with pytest.raises(ValueError, match="configuration"):
        parse_configuration(bad, 3)


def test_bad_actuation_and_lengths():
    lo, hi = actuation_range(ARM, "101")
    assert (lo, hi) == pytest.approx((-2 * REST, REST))  # l_i > 0, l_ii = l_iii > 0
    assert actuation_range(ARM, "000") == pytest.approx((-6 * REST, 3 * REST))
    for dl in (hi, hi + 1e-3, lo, float("nan")):
        with pytest.raises(ValueError, match="dl"):
            forward_kinematics(ARM, "101", dl)
    with pytest.raises(ValueError, match="> 0"):
        joint_shape([0.03, -0.01, 0.03], D)
    with pytest.raises(ValueError, match="3 d"):
        joint_shape([0.001, 0.2, 0.2], D)
    with pytest.raises(ValueError, match="n_modules"):
        TendonArm(ARM.design, n_modules=0)
    with pytest.raises(ValueError, match="tendon_radius"):
        TendonArm(ARM.design, tendon_radius=-1.0)


def test_inverse_kinematics_reaches_forward_tips():
    rng = np.random.default_rng(3)
    for config in ("101", "000", "011", "010", "001", "110"):
        lo, hi = actuation_range(ARM, config)
        dl = float(rng.uniform(0.1 * lo, 0.9 * hi))
        az = float(rng.uniform(-math.pi, math.pi))
        target = forward_kinematics(ARM, config, dl, az).tip
        result = inverse_kinematics(ARM, target)
        assert result.reachable
        assert result.distance < 1e-9  # 1e-6 mm
        reached = forward_kinematics(ARM, result.configuration, result.dl, result.azimuth).tip
        assert np.linalg.norm(reached - target) < 1e-9
        # the configuration used to build the target reaches it as well
        own = next(c for c in result.candidates if c.configuration == config)
        assert own.distance < 1e-9


def test_inverse_kinematics_unreachable_and_immobile():
    result = inverse_kinematics(ARM, [0.0, 0.0, 3 * ARM.link_length])
    assert result.configuration == "111" and result.distance == 0.0 and result.reachable
    target = np.array([0.0, 0.0, 0.5])  # beyond the straight arm
    result = inverse_kinematics(ARM, target)
    assert not result.reachable
    assert result.distance == pytest.approx(0.5 - 3 * ARM.link_length, rel=1e-9)
    assert result.distance == min(c.distance for c in result.candidates)
    with pytest.raises(ValueError, match="target"):
        inverse_kinematics(ARM, [0.0, 1.0])


def test_centerline_and_summary():
    pose = forward_kinematics(ARM, "000", 0.05, azimuth=0.4)
    pts = centerline(ARM, pose, samples_per_joint=400)
    np.testing.assert_allclose(pts[-1], pose.tip, atol=1e-15)
    length = np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))
    assert length == pytest.approx(np.sum(pose.joints.arc_length), rel=1e-5)
    summary = report_summary()
    assert list(summary["configurations"]) == all_configurations(3)
    row = summary["configurations"]["101"]["levels"][3]
    assert row["dl_mm"] == pytest.approx(20.0)
    assert row["markers_mm"]["D"] == pytest.approx([75.655, 0.0, 229.971], abs=1e-3)
    assert summary["configurations"]["000"]["levels"][1]["dl_mm"] == pytest.approx(24.0)


def test_other_design():
    arm = TendonArm(KreslingDesign.from_mm(8, 30.0, 30.0, 0.8), n_modules=4, tendon_radius=0.02)
    pose = forward_kinematics(arm, "0110", 0.01)
    _assert_rigid(pose.frames)
    assert len(pose.markers_mm()) == 5
