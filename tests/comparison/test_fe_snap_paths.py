"""The stored FE snap paths (comparison.studies.fe_snap_paths): reading, the check that a
stored path applies, and the stored files themselves (their summary values follow from
their own path)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from comparison.studies.fe_snap_paths import (
    SAME_RUN_RTOL,
    STORE_DIR,
    applies,
    stored_paths,
    summary_row,
)


def _payload(u, F, **extra) -> dict:
    return {
        "design": {"N": 8, "lam": 0.8, "L0_mm": 30.0, "R_mm": 30.0},
        "h_mm": 48.0,
        "u_mm": list(u),
        "F_N": list(F),
        **extra,
    }


def test_stored_paths_reads_a_folder(tmp_path):
    # a shipped path (the files are checked against their schema when read), F_snap_N changed
    shipped = json.loads((STORE_DIR / "N8_lam0.8_L0_30mm_h48g.json").read_text())
    for mesh in ("h48g", "h48g_a4_e0.5_s16_es0.5"):
        path = tmp_path / f"N8_lam0.8_L0_30mm_{mesh}.json"
        path.write_text(json.dumps({**shipped, "F_snap_N": len(mesh)}))
    got = stored_paths(tmp_path)
    assert sorted(got) == [(8, 0.8, 30.0, "h48g"), (8, 0.8, 30.0, "h48g_a4_e0.5_s16_es0.5")]
    assert got[(8, 0.8, 30.0, "h48g")]["F_snap_N"] == 4
    assert stored_paths(tmp_path / "missing") == {}


def test_applies_compares_the_first_states():
    s = _payload([0.0, 2.0, 5.0, 9.0], [0.0, 1.5, 3.0, 3.5])
    assert applies(s, [0.0, 2.0, 5.0], [0.0, 1.5, 3.0])["applies"]
    near = applies(s, [0.0, 2.0, 5.0], [0.0, 1.5, 3.0 * (1 + 0.5 * SAME_RUN_RTOL)])
    assert near["applies"]
    assert near["states"] == 3
    off = applies(s, [0.0, 2.0, 5.0], [0.0, 1.5, 3.0 * (1 + 3 * SAME_RUN_RTOL)])
    assert not off["applies"]
    assert off["max_rel_diff"] == pytest.approx(3 * SAME_RUN_RTOL, rel=1e-6)
    assert not applies(s, [0.0], [0.0])["applies"]  # nothing to compare


@pytest.mark.parametrize("key", sorted(stored_paths()), ids=str)
def test_stored_path_summary_follows_from_its_path(key):
    """F_snap, F_min, bistability and u_state0 of every stored file are those of its own
    force-shortening path (snap_summary), and its states are stable except isolated ones
    (each followed by a stable state at the same shortening: a branch switch)."""
    from shell_fe.kresling.snap import snap_summary

    s = stored_paths()[key]
    u, F = np.array(s["u_mm"]), np.array(s["F_N"])
    F_snap, u_snap, F_min, bistable, u0 = snap_summary(u, F)
    assert s["F_snap_N"] == pytest.approx(F_snap, rel=1e-12)
    assert s["u_snap_mm"] == pytest.approx(u_snap, rel=1e-12)
    assert s["F_min_N"] == pytest.approx(F_min, rel=1e-12)
    assert s["bistable"] is bistable
    assert (s["u_state0_mm"] is None) == (u0 is None)
    neg = np.array(s["negative_pivots"])
    for i in np.flatnonzero(neg > 0):
        assert i + 1 < len(neg)
        assert neg[i + 1] == 0
        assert u[i + 1] == pytest.approx(u[i])
    row = summary_row(s)
    assert row["states"] == len(u)
    assert row["branch_switches"] == len(s["branch_switches"])


def test_the_report_designs_have_stored_paths():
    """Every design of the report has its graded h = 48 mm path, recorded with the snap's
    drilling penalty, and (8, 0.8, 30) its fine-mesh path."""
    from comparison.report.sections.snap import DESIGNS, FE_MESHES
    from comparison.studies.fe_snap_paths import drilling
    from shell_fe.kresling.snap import SNAP_OPTIONS

    have = stored_paths()
    assert STORE_DIR.is_dir()
    (graded, _), (fine, _) = FE_MESHES
    for design in DESIGNS:
        s = have[(*design, graded)]
        assert drilling(s) == {"drilling_factor": SNAP_OPTIONS.drilling_factor,
                               "drilling_length": SNAP_OPTIONS.drilling_length}  # fmt: skip
        assert s["complete"]
    assert (8, 0.8, 30.0, fine) in have
    assert {k[:3] for k in have} <= set(DESIGNS)


def test_whole_path_kwargs_carry_the_stored_run_limits():
    """A recomputation of a whole stored path gets the limits its run had (a file that
    says none: the defaults, 40 switches and 400 steps); the stored graded h = 48 mm path
    of (10, 0.9, 15) needs more than the defaults and was run with 120 switches and 800
    steps (docs/shell_fe_snap.md, "Reproducing the numbers")."""
    from comparison.studies.fe_snap_paths import scene_kwargs, whole_path_kwargs

    old = _payload([0, 1], [0, 2], h_mm=48.0, strip_width_mm=1.0, vertex_size_mm=0.0625,
                   n_steps=20, stroke_factor=1.1)  # fmt: skip
    kw = whole_path_kwargs(old)
    assert kw["max_switches"] == 40
    assert kw["arc"].max_steps == 400
    assert {k: v for k, v in kw.items() if k not in ("arc", "max_switches")} == scene_kwargs(old)
    stored = stored_paths()[(10, 0.9, 15.0, "h48g")]
    kw = whole_path_kwargs(stored)
    assert kw["max_switches"] == 120
    assert kw["arc"].max_steps == 800
    assert len(stored["branch_switches"]) <= kw["max_switches"]
    assert stored["steps"] <= kw["arc"].max_steps
    assert stored["complete"]


def test_scene_kwargs_carry_the_stored_drilling_penalty():
    """A stored path recomputes with the drilling penalty it records; a file that records
    none was computed before ``drilling_length`` existed, with the cell diameter and a
    factor of 1, and gets those, whatever the snap's default is now."""
    from comparison.studies.fe_snap_paths import scene_kwargs
    from shell_fe.kresling.snap import SNAP_OPTIONS

    mesh = dict(h_mm=48.0, strip_width_mm=1.0, vertex_size_mm=0.0625, n_steps=20,
                stroke_factor=1.1)  # fmt: skip
    old = scene_kwargs(_payload([0, 1], [0, 2], **mesh))["options"]
    assert (old.drilling_factor, old.drilling_length) == (1.0, "diameter")
    new = scene_kwargs(
        _payload([0, 1], [0, 2], drilling_factor=3.0, drilling_length="height", **mesh)
    )["options"]
    assert (new.drilling_factor, new.drilling_length) == (3.0, "height")
    assert new.membrane_integration == SNAP_OPTIONS.membrane_integration == "full"


def test_scene_kwargs_carry_the_stored_mesh():
    """A stored path of the bands family recomputes on its own mesh; a file without the
    mesh keys gets the graded h meshes' (strip_along = h / 2, nothing else)."""
    from comparison.studies.fe_snap_paths import scene_kwargs

    mesh = dict(h_mm=48.0, strip_width_mm=1.0, vertex_size_mm=0.0625, n_steps=40,
                stroke_factor=1.1)  # fmt: skip
    plain = scene_kwargs(_payload([0, 1], [0, 2], **mesh))
    assert plain["strip_along"] == pytest.approx(24e-3)
    assert not {"min_elements_across", "grading", "strip_end", "strip_end_size"} & set(plain)
    bands = dict(strip_along_mm=16.0, min_elements_across=4, grading=0.5, strip_end_mm=0.5,
                 strip_end_size_mm=0.5)  # fmt: skip
    fine = scene_kwargs(_payload([0, 1], [0, 2], **bands, **mesh))
    assert fine["strip_along"] == pytest.approx(16e-3)
    assert fine["min_elements_across"] == 4
    assert fine["grading"] == 0.5
    assert fine["strip_end"] == pytest.approx(0.5e-3)
    assert fine["strip_end_size"] == pytest.approx(0.5e-3)
