"""Cross-validation: the bar-hinge model against the experiments of the paper's Table.

Tolerances are measured values with a margin, justified per test (docs/bend.md has the
numbers).  The bar-hinge/shell-FE comparison is in tests/shell_fe and in the report.
"""

from __future__ import annotations

import math

import pytest

from bar_hinge.bend import three_point_bend
from bar_hinge.design import PAPER_TABLE, TABLE_DESIGNS, KreslingDesign


@pytest.fixture(scope="module")
def model():
    out = {}
    for key in TABLE_DESIGNS:
        N, lam, L0 = key
        d = KreslingDesign.from_mm(N, 30.0, L0, lam)
        out[key] = {s: three_point_bend(d, s).K_B for s in (0, 1)}
    return out


def _exp_ratio(key):
    (m1, s1), (m0, s0) = PAPER_TABLE[key]["exp1"], PAPER_TABLE[key]["exp0"]
    ratio = m1 / m0
    return ratio, ratio * math.hypot(s1 / m1, s0 / m0)


def test_ratio_ordering_as_in_the_experiments(model):
    """Experiments: (4,0.7,30) < (8,0.8,30) < both L0 = 15 mm designs, each step by > 10 sigma.

    The two L0 = 15 mm designs are tied in the experiments (ratios of the means 12.4 +/- 0.7
    against 11.5 +/- 0.9, 0.8 combined sigma apart), so their mutual order is not a property
    the data establish; the model puts (10, 0.9, 15) above (8, 0.8, 15), as the paper's
    bar-hinge model does.
    """
    r = {k: v[1] / v[0] for k, v in model.items()}
    order = [(4, 0.7, 30.0), (8, 0.8, 30.0)]
    assert r[order[0]] < r[order[1]] < min(r[(8, 0.8, 15.0)], r[(10, 0.9, 15.0)])
    assert r[(10, 0.9, 15.0)] > r[(8, 0.8, 15.0)]


def test_every_design_switches_stiffness_by_a_factor_of_two_or_more(model):
    """All four modules are at least twice as stiff at state (1): measured 2.26 .. 20.7."""
    for key, v in model.items():
        assert v[1] / v[0] > 2.0, key


def test_state_1_against_experiment(model):
    """K_B(1): the model is 16-27% below the experiments for three designs and 13% above for
    (10, 0.9, 15) (measured -22.2, -16.5, -18.9, +12.8%). Tolerance: 30%."""
    for key, v in model.items():
        assert v[1] == pytest.approx(PAPER_TABLE[key]["exp1"][0], rel=0.30), key


def test_state_0_against_experiment(model):
    """K_B(0): the model is 26-45% soft (measured -44.7, -25.5, -29.7, -37.4%): the paper's
    own bar-hinge column is also 7-40% soft. Tolerance: 50%, and always below experiment."""
    for key, v in model.items():
        exp = PAPER_TABLE[key]["exp0"][0]
        assert v[0] == pytest.approx(exp, rel=0.50), key
        assert v[0] < exp, key


def test_ratio_against_experiment(model):
    """Ratio against the ratio of the experimental means: measured +40.6, +12.0, +15.3 and
    +80.1% (the Table's own ratio column, 4.9 / 12.3 / 2.0 / 11.5, averages per sample and
    differs from the ratio of the means by up to 12%). The (10, 0.9, 15) ratio is high because
    its state (0) is the softest (0.157 against 0.25 +/- 0.02 N m/rad).
    Tolerance: within a factor 2 of the experimental ratio."""
    for key, v in model.items():
        exp_ratio = _exp_ratio(key)[0]
        assert 0.5 < (v[1] / v[0]) / exp_ratio < 2.0, key
