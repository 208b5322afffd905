"""Section 9 (the snap-through, shell FE beside bar-hinge) with stand-ins for the stored
FE paths and the FE check run: a stored path is shown only where the check run reproduces
its first states; otherwise the check table says so and no FE curve is drawn."""

from __future__ import annotations

import pytest

from comparison._cache import ResultCache
from comparison.report import ReportConfig
from comparison.report.context import Context
from comparison.report.sections import snap


def _stored(F_first) -> dict:
    u = [0.0, 2.0, 4.0, 8.0, 12.0, 20.0, 24.0]
    F = [0.0, F_first, 1.4, 1.6, 0.5, -0.2, 0.9]
    return {
        "design": {"N": 4, "lam": 0.7, "L0_mm": 30.0, "R_mm": 30.0},
        "h_mm": 48.0,
        "strip_width_mm": 1.0,
        "vertex_size_mm": 0.0625,
        "n_steps": 20,
        "stroke_factor": 1.1,
        "u_mm": u,
        "F_N": F,
        "negative_pivots": [0] * len(u),
        "F_snap_N": 1.6,
        "u_snap_mm": 8.0,
        "F_min_N": -0.2,
        "bistable": True,
        "u_state0_mm": 22.0,
        "complete": True,
        "n_dofs": 1000,
        "branch_switches": [{}],
        "runtime_s": 100.0,
        "stroke_mm": 22.14,
    }


@pytest.mark.fe  # matplotlib (the figure) comes with the fe extra
@pytest.mark.parametrize("matches", [True, False])
def test_snap_section_shows_a_stored_path_only_where_it_applies(tmp_path, monkeypatch, matches):
    import comparison.studies.fe_snap_paths as store

    stored = _stored(1.0)
    fine = {**_stored(1.0), "min_elements_across": 4, "strip_end_mm": 0.5}
    (graded, graded_name), (fine_mesh, fine_name) = snap.FE_MESHES
    paths = {(4, 0.7, 30.0, graded): stored, (4, 0.7, 30.0, fine_mesh): fine}
    monkeypatch.setattr(store, "stored_paths", lambda: paths)
    prefix = {"u_mm": stored["u_mm"][:4], "F_N": list(stored["F_N"][:4]), "runtime_s": 12.0}
    if not matches:
        prefix["F_N"][2] *= 1 + 1e-4  # another model: the states differ
    calls = []

    def fake_payload(design, s, whole):
        calls.append((design.N, s.get("min_elements_across", 1), whole))
        return prefix

    monkeypatch.setattr(snap, "_fe_payload", fake_payload)
    cfg = ReportConfig(fe=True)
    ctx = Context(
        cfg=cfg,
        cache=ResultCache(None),
        step=lambda label: None,
        out=tmp_path,
        cache_dir=None,
    )
    sec = snap.build(ctx)
    # only the design with stored paths runs the FE checks, one per mesh, each on its own
    assert calls == [(4, 1, False), (4, 4, False)]
    checks = {(r["design"], r["mesh"]): r for r in sec.tables["snap_fe_checks"]}
    assert checks[("(4, 0.7, 30)", graded_name)]["shown"] is matches
    assert checks[("(4, 0.7, 30)", fine_name)]["shown"] is matches
    assert checks[("(8, 0.8, 30)", graded_name)]["stored FE path"] == "none"
    fe_rows = [r for r in sec.tables["snap_summary"] if r["model"] == "shell FE"]
    curve = sec.tables["snap_fe_curve"]
    if matches:
        assert [r["mesh"] for r in fe_rows] == [graded_name, fine_name]
        assert fe_rows[0]["F_min_N"] == -0.2
        assert len(curve) == 2 * len(stored["u_mm"])
        # the bar-hinge force at the FE shortenings, None past the bar-hinge stroke
        assert curve[1]["F_bar_hinge_N"] is not None
    else:
        assert fe_rows == []
        assert curve == []
        largest = checks[("(4, 0.7, 30)", graded_name)]["largest rel. difference"]
        assert largest > store.SAME_RUN_RTOL
    bar_rows = [r for r in sec.tables["snap_summary"] if r["model"] == "bar-hinge"]
    assert len(bar_rows) == len(snap.DESIGNS)
    assert (tmp_path / "figures" / "snap_fe_bar_hinge.png").exists()


def test_snap_section_left_out_without_fe_or_quick(tmp_path):
    for cfg in (ReportConfig(fe=False), ReportConfig(fe=True, quick=True)):
        ctx = Context(cfg=cfg, cache=ResultCache(None), step=lambda label: None, out=tmp_path,
                      cache_dir=None)  # fmt: skip
        assert snap.build(ctx) is None
        assert snap.n_steps(cfg) == 0
