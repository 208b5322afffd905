"""End-to-end: the quick report (bar-hinge only) and its agreement with the commands."""

from __future__ import annotations

import errno
import json
import types

import pytest

from comparison.cli import main
from comparison.report import ReportConfig, build_report
from comparison.report.sections import SECTIONS

pytestmark = pytest.mark.fe  # the report draws its figures with matplotlib


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "report"
    doc = build_report(
        out, ReportConfig(quick=True, fe=False, sweep=False), progress=False, cache_dir=None
    )
    return out, doc


def test_report_files(quick_report):
    out, _doc = quick_report
    for name in (
        "index.html",
        "results.json",
        "table.csv",
        "accuracy_bar_hinge.csv",
        "stability_bar_hinge.csv",
        "calibration_bar_hinge.csv",
    ):
        assert (out / name).exists(), name
    assert any((out / "vtk").glob("*.vtu"))
    arm_vtk = out / "vtk" / "arm_configurations.vtk"  # written by meshes.writers
    assert arm_vtk.read_bytes().startswith(b"# vtk DataFile Version 4.2")
    page = (out / "index.html").read_text()
    assert page.count("<img") >= 4
    assert "data:image/png;base64," in page

    def refuse(token):
        raise AssertionError(f"results.json is not strict JSON: {token}")

    assert (
        json.loads((out / "results.json").read_text(), parse_constant=refuse)["meta"]["quick"]
        is True
    )
    stamp = (out / ".kresling-report").read_text().splitlines()
    assert stamp[0] == "kresling-report output, stamp version 2"
    assert {"index.html", "results.json", "vtk", "vtk/arm_configurations.vtk"} <= set(stamp[1:])


def test_report_numbers_equal_the_commands(quick_report, capsys):
    _, doc = quick_report
    rows = {(r["N"], r["lam"], r["L0_mm"]): r for r in doc["sections"]["table"]["rows"]}
    row = rows[(8, 0.8, 15.0)]
    assert main(["bend", "--N", "8", "--lam", "0.8", "--L0", "15", "--state", "0", "--json"]) == 0
    bend = json.loads(capsys.readouterr().out)
    assert row["bh_K_B0_Nm_per_rad"] == bend["K_B_Nm_per_rad"]
    assert row["bh_K_B0_tangent_Nm_per_rad"] == bend["K_B_tangent_Nm_per_rad"]
    assert main(["snap", "--N", "8", "--lam", "0.8", "--L0", "15", "--json"]) == 0
    snap = json.loads(capsys.readouterr().out)
    assert row["F_snap_N"] == snap["F_snap_N"]


def test_stability_cases_never_end_in_nan(quick_report):
    _, doc = quick_report
    stab = doc["sections"]["stability"]["bar_hinge"]
    for row in stab["ratio_scan"] + stab["extreme_designs"]:
        assert row["status"] in (
            "converged",
            "converged, step-dependent",
            "error",
            "invalid design",
        ), row
        if row["status"].startswith("converged"):
            assert row["K_B_Nm_per_rad"] > 0
            dependent = row["step_dependence"] > 1e-3
            assert dependent == (row["status"] == "converged, step-dependent"), row
        else:
            assert row["error"]


def _with_build(module, build):
    """The section ``module`` with another ``build``; the registry with it in its place."""
    fake = types.SimpleNamespace(
        KEY=module.KEY, TITLE=module.TITLE, n_steps=module.n_steps, build=build
    )
    return tuple(fake if m is module else m for m in SECTIONS)


def test_failed_report_leaves_the_old_one(tmp_path):
    out = tmp_path / "rep"
    out.mkdir()
    (out / ".kresling-report").write_text("kresling report output, stamp version 1\nindex.html\n")
    (out / "index.html").write_text("old")
    from comparison.report.sections import accuracy

    def boom(*a, **k):  # a failed item alone would be listed; a full disk ends the report
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "f.png"))

    with pytest.raises(OSError, match="No space left"):
        build_report(
            out,
            ReportConfig(quick=True, fe=False, sweep=False, arm=False, pictures=False),
            progress=False,
            cache_dir=None,
            sections=_with_build(accuracy, boom),
        )
    assert (out / "index.html").read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["rep"]


def test_interrupted_report_resumes_from_cache(tmp_path):
    from comparison.report.sections import stability

    cache = tmp_path / "cache"

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    cfg = ReportConfig(quick=True, fe=False, sweep=False, arm=False, pictures=False)
    with pytest.raises(KeyboardInterrupt):
        build_report(
            tmp_path / "r",
            cfg,
            progress=False,
            cache_dir=cache,
            sections=_with_build(stability, interrupted),
        )
    n_cached = len(list(cache.glob("*.json")))
    assert n_cached >= 12  # the Table and the accuracy study were kept
    doc = build_report(tmp_path / "r", cfg, progress=False, cache_dir=cache)
    assert doc["meta"]["cache_hits"] >= n_cached


def test_quick_report_with_shell_fe(tmp_path):
    doc = build_report(
        tmp_path / "r",
        ReportConfig(quick=True, fe=True, sweep=False, arm=False),
        progress=False,
        cache_dir=None,
    )
    rows = doc["sections"]["table"]["rows"]
    assert len(rows) == 4
    for r in rows:
        assert r["fe_K_B1_Nm_per_rad"] > r["fe_K_B0_Nm_per_rad"] > 0, r["design"]
        assert r["bh_vs_fe_K_B1"] is not None
    summary = doc["sections"]["summary"]["discrepancies"]
    assert len(summary) == 3
    assert all(d["likely_cause"] is None for d in summary)  # no ledger: no cause
    assert all("--with specimen" in d["cause_source"] for d in summary)
    assert abs(summary[0]["rel_difference"]) >= abs(summary[-1]["rel_difference"])
    assert list((tmp_path / "r" / "vtk").glob("fe_bend_state*_deformed.vtu"))
