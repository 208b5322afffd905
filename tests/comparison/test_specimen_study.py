"""The gap ledger and the calibration of :mod:`comparison.studies.specimen`."""

from __future__ import annotations

import math

import pytest

from bar_hinge.design import PAPER_TABLE, TABLE_DESIGNS
from comparison.studies.discrepancies import NOT_COMPUTED, largest_discrepancies, ledger_cause
from comparison.studies.specimen import (
    COARSEST_LEVEL,
    LEDGER_STEPS,
    NARROW_STRIP_MM,
    STEP1_BOUND,
    _fit_scale,
    ledger_discrepancies,
    mean_abs_error,
)

NAMES = [name for name, _, _ in LEDGER_STEPS]


def _ledger_row(design, state, values):
    row = {"design": design, "state": state}
    row.update({f"K_B_{n}_Nm_per_rad": v for n, v in zip(NAMES, values, strict=True)})
    total = math.log(values[-1] / values[0])
    for i, n in enumerate(NAMES[1:], start=1):
        row[f"ln_change_{n}"] = math.log(values[i] / values[i - 1])
        row[f"share_{n}"] = row[f"ln_change_{n}"] / total
    return row


LEDGER = [
    #                   bh   tangent coarse refined graded bar  isotropic membrane specimen
    _ledger_row("a", 1, [3.0, 2.8, 2.5, 2.1, 2.0, 2.0, 20.0, 150.0, 110.0]),
    _ledger_row("a", 0, [0.40, 0.44, 0.45, 0.30, 0.29, 0.28, 2.0, 14.0, 13.0]),
]


def test_ledger_shares_sum_to_one_and_the_largest_step_is_found():
    for r in LEDGER:
        assert sum(r[f"share_{n}"] for n in NAMES[1:]) == pytest.approx(1.0, rel=1e-12)
    top = ledger_discrepancies(LEDGER, n=2)
    assert [t["step"] for t in top] == ["fe_isotropic", "fe_membrane"]
    assert top[0]["rel_change"] == pytest.approx(20.0 / 2.0 - 1.0)
    assert (top[0]["design"], top[0]["state"]) == ("a", 1)
    assert top[1]["rel_change"] == pytest.approx(150.0 / 20.0 - 1.0)


def test_ledger_causes_are_the_step_that_shows_them():
    # bar-hinge vs FE: the largest move between step 0 and step 5 (the refinement)
    cause = ledger_cause(LEDGER, "a", "bh vs fe", "K_B0", None)
    assert "(3) facets refined" in cause
    # against the experiment: the step at which the chain passes it
    assert "(6) isotropic bar membrane" in ledger_cause(LEDGER, "a", "bh vs exp", "K_B1", 3.5)
    assert "(7) specimen membrane" in ledger_cause(LEDGER, "a", "bh vs exp", "K_B1", 50.0)
    assert "(2) FE" in ledger_cause(LEDGER, "a", "bh vs exp", "K_B1", 2.6)
    # a value no step reaches: no cause
    assert ledger_cause(LEDGER, "a", "fe vs exp", "K_B1", 500.0) is None
    assert ledger_cause(LEDGER, "b", "bh vs fe", "K_B1", None) is None


def test_largest_discrepancies_take_their_causes_from_the_ledger():
    rows = [
        {
            "design": "a",
            "bh_vs_exp_K_B1": 3.0 / 3.5 - 1,
            "bh_vs_fe_K_B0": 0.4 / 0.28 - 1,
            "exp_K_B1_Nm_per_rad": 3.5,
            "exp_K_B0_Nm_per_rad": 0.8,
            "exp_ratio": 4.4,
        }
    ]
    fixed = largest_discrepancies(rows)
    assert {d["cause_source"] for d in fixed} == {NOT_COMPUTED}
    assert {d["likely_cause"] for d in fixed} == {None}
    out = largest_discrepancies(rows, ledger=LEDGER)
    assert {d["cause_source"] for d in out} == {"gap ledger"}
    by = {(d["comparison"], d["quantity"]): d["likely_cause"] for d in out}
    assert "(3) facets refined" in by[("bh vs fe", "K_B0")]
    assert "(6) isotropic bar membrane" in by[("bh vs exp", "K_B1")]


def test_mean_abs_error_and_the_scalar_fit():
    exact = {
        (k, s): PAPER_TABLE[k]["exp1" if s else "exp0"][0] for k in TABLE_DESIGNS for s in (1, 0)
    }
    assert mean_abs_error(exact) == 0.0
    assert mean_abs_error({ks: 1.2 * v for ks, v in exact.items()}) == pytest.approx(0.2)
    # a model 4x too stiff: the fitted scale is 1/4 (to the search tolerance)
    s = _fit_scale(lambda s: mean_abs_error({ks: 4 * s * v for ks, v in exact.items()}), 1e-2, 10)
    assert s == pytest.approx(0.25, rel=1e-3)


@pytest.mark.fe
@pytest.mark.parametrize(("key", "state"), [((10, 0.9, 15.0), 0), ((4, 0.7, 30.0), 1)])
def test_ledger_step_2_is_within_the_bound_of_the_bar_hinge_tangent(key, state):
    """The FE closest to the bar-hinge model (bar sections, coarsest mesh, narrow strips):
    |ln(K_FE / K_bh tangent)| <= STEP1_BOUND for the two worst cases of the 8."""
    import dolfinx_solver  # noqa: F401

    from bar_hinge.bend import three_point_bend
    from bar_hinge.design import KreslingDesign
    from shell_fe.kresling.bend import kresling_bend_fe

    N, lam, L0 = key
    d = KreslingDesign.from_mm(N, 30.0, L0, lam)
    bh = three_point_bend(d, state).K_B_tangent
    fe = kresling_bend_fe(d, state, strip_width=NARROW_STRIP_MM * 1e-3, **COARSEST_LEVEL).K_B
    assert abs(math.log(fe / bh)) <= STEP1_BOUND
    assert abs(math.log(fe / bh)) > 0.2  # the two worst cases (above and below)
