"""The stored mesh study of the nonlinear FE bend and its check against a report's runs."""

from __future__ import annotations

import pytest

from bar_hinge.design import TABLE_DESIGNS
from comparison.report.sections.table import _converged_table
from comparison.studies.nl_mesh_study import SAME_RUN_RTOL, applies, stored_study, study_rows

#: docs/shell_fe.md, "Mesh convergence of the nonlinear K_B": converged K_B [N m/rad] and
#: the estimated error [%] (4 and 2 decimals there).
DOCUMENTED = {
    ((8, 0.8, 30.0), 1): (1.9854, 0.38),
    ((8, 0.8, 30.0), 0): (0.2813, 0.15),
    ((8, 0.8, 15.0), 1): (2.1506, 0.49),
    ((8, 0.8, 15.0), 0): (0.1538, 0.28),
    ((4, 0.7, 30.0), 1): (2.1707, 0.11),
    ((4, 0.7, 30.0), 0): (0.9155, 0.11),
    ((10, 0.9, 15.0), 1): (2.3064, 0.60),
    ((10, 0.9, 15.0), 0): (0.1170, 0.33),
}


@pytest.fixture(scope="module")
def study():
    return stored_study()


def test_the_stored_study_gives_the_documented_table_under_one_percent(study):
    assert set(study) == set(DOCUMENTED)
    for key, (k_nl, e_pct) in DOCUMENTED.items():
        assert study[key]["K_NL"] == pytest.approx(k_nl, abs=5e-5)
        assert 100 * study[key]["e_total"] == pytest.approx(e_pct, abs=5e-3)
        assert study[key]["e_total"] < 0.01


def _coarse(study, factor: float = 1.0) -> dict:
    return {k: (e["K_lin_coarse"] * factor, e["K_NL_coarse"]) for k, e in study.items()}


def test_rows_are_shown_only_where_the_coarse_runs_match(study):
    rows = study_rows(TABLE_DESIGNS, _coarse(study), study)
    assert [r["status"] for r in rows] == ["ok"] * 8
    assert rows[0]["K_B_Nm_per_rad"] == study[(TABLE_DESIGNS[0], 1)]["K_NL"]
    off = study_rows(TABLE_DESIGNS, _coarse(study, 1 + 10 * SAME_RUN_RTOL), study)
    assert {r["status"] for r in off} == {"the study was made with another model or mesh"}
    assert all("K_B_Nm_per_rad" not in r for r in off)
    html = _converged_table(off)
    assert html.count("not shown") == 8
    assert "1.0e-05" in html


def test_a_case_without_study_or_run_says_so(study):
    partial = {k: v for k, v in study.items() if k[0] != TABLE_DESIGNS[0]}
    rows = study_rows(TABLE_DESIGNS[:1], _coarse(study), partial)
    assert [r["status"] for r in rows] == ["not in the stored study"] * 2
    rows = study_rows(TABLE_DESIGNS[:1], {}, study)
    assert [r["status"] for r in rows] == ["no coarse-mesh run to check the study against"] * 2


def test_applies_checks_the_nonlinear_run_too(study):
    case = study[(TABLE_DESIGNS[0], 1)]
    assert applies(case, case["K_lin_coarse"], None)["applies"]
    assert not applies(case, case["K_lin_coarse"], case["K_NL_coarse"] * (1 + 1e-5))["applies"]
