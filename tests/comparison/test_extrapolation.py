"""The mesh-limit estimates behind the stored studies, on synthetic sequences with a known
limit and order (no FE run): the error estimate of the nonlinear Kresling mesh study
(``comparison.studies.nl_mesh_study.estimate``, printed by ``bench_shell_kresling_nl.py
summary``) and the F_snap level extrapolation (``comparison.extrapolation.extrapolate``,
printed by ``bench_shell_snap.py fsnap``).  Library code only: no benchmark script is
loaded."""

from __future__ import annotations

import math

import pytest

from comparison.extrapolation import extrapolate
from comparison.studies.nl_mesh_study import estimate


def test_estimate_recovers_known_limits_and_checks_the_coarser_triplet():
    k_inf, a_inf, rho = 2.0, 2.1, 0.99
    sizes = [16.0, 8.0, 4.0, 2.0]
    along = [k_inf * (1 + 0.01 * (s / 8) ** 2) for s in sizes]  # order 2 along
    counts = [1, 2, 4, 8, 16]
    across = [a_inf * (1 + 0.05 / n) for n in counts]  # order 1 across
    across[0] = along[0]  # the coarse level is the first of both sequences
    case = {
        "along_levels": [[2 * s, s] for s in sizes],
        "across_counts": counts,
        "along": [[v, 1000, 1.0, 1.0] for v in along],
        "across": [[v, 1000, 1.0, 1.0] for v in across],
    }
    nl1 = {
        "K_B": rho * along[0],
        "K_B_tangent": along[0],
        "K_B_secant": along[0],
        "runtime": 1.0,
        "n_dofs": 1000,
    }
    nl2 = {"K_B": 1.001 * rho, "K_B_tangent": 1.0}
    e = estimate(case, nl1, nl2)
    a_ratio = a_inf / across[0]
    assert e["K_along"] == pytest.approx(k_inf, rel=1e-12)
    assert e["order_along"] == pytest.approx(2.0, rel=1e-9)
    assert e["A_inf"] == pytest.approx(a_inf, rel=1e-12)
    assert e["order_across"] == pytest.approx(1.0, rel=1e-9)
    assert e["K_NL"] == pytest.approx(rho * k_inf * a_ratio, rel=1e-12)
    assert e["e_along"] == pytest.approx(along[-1] / k_inf - 1, rel=1e-9)
    assert e["e_across"] == pytest.approx(across[-1] / a_inf - 1, rel=1e-9)
    assert e["e_rho"] == pytest.approx(1e-3, rel=1e-9)
    assert e["e_total"] == pytest.approx(e["e_along"] + e["e_across"] + 1e-3, rel=1e-12)
    # exact power laws: the coarser triplet predicts the finest mesh and the same limit
    for name, values in (("along", along), ("across", across[1:])):
        k = e["checks"][name]
        assert k["predicted_last"] == pytest.approx(values[-1], rel=1e-12)
        assert k["value_prev"] == pytest.approx(k["value_new"], rel=1e-12)
        assert k["true_e_prev_finest"] == pytest.approx(k["e_prev"], rel=1e-9)


def test_snap_extrapolation_recovers_a_known_limit_and_order():
    """extrapolate: F = 3.7 + 0.002 s^1.6 on 24, 16, 12, 8, 6 mm gives the
    order and the limit from the three finest and from the least-squares fit of all five;
    p = 1 on the two finest lies below.  Differences that do not shrink fit no order."""
    levels = [(s, 3.7 + 0.002 * s**1.6) for s in (24.0, 16.0, 12.0, 8.0, 6.0)]
    est = extrapolate(levels)
    assert est.order_three == pytest.approx(1.6, rel=1e-8)
    assert est.fitted_three == pytest.approx(3.7, rel=1e-10)
    assert est.linear < est.fitted_three
    assert est.order_all == pytest.approx(1.6, rel=1e-5)
    assert est.fitted_all == pytest.approx(3.7, rel=1e-7)
    assert est.rms_all < 1e-9
    # the measured (10, 0.9, 15) levels: the last difference is larger than the one before
    forces = (7.93102, 7.88515, 7.84202, 7.82130, 7.78554)
    measured = list(zip((24.0, 16.0, 12.0, 8.0, 6.0), forces, strict=True))
    est = extrapolate(measured)
    assert math.isnan(est.order_three)
    assert math.isnan(est.fitted_three)
    assert est.linear == pytest.approx(7.78554 - 0.03576 / (8 / 6 - 1), rel=1e-12)
    assert est.fitted_all < est.linear < 7.78554
