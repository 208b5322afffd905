"""Characterisation of the Table's coarse-mesh FE K_B: today's values pinned at 1e-8.

The reference for the planned redesign of ``shell_fe`` (the code moved, the results
unchanged).  The calls are those of the Table (``comparison/studies/table.py``,
``fe_sequence`` and ``_nonlinear_item`` through ``comparison/studies/fe_bend.py``) on the
report's coarsest FE mesh: the first level of ``MESH_LEVELS["quick"]``, (32 mm, 16 mm
along the strips, one element across each half strip), which is the one level of
``kresling report --quick`` (``fe_levels="coarse"``) and the level of the nonlinear bend
of the quick report; strip width 1 mm, the other arguments the Table's (defaults: graded
to ``DEFAULT_VERTEX_SIZE`` at the ring vertices, two modules, the bar membrane).

* Linear (:func:`shell_fe.kresling.bend.kresling_bend_fe`): all four Table designs at
  both states (8 cases, 1-7 s each on the shared machine, 19-41 s in all; 58827-125133
  DOFs; all but the two of (4, 0.7, 30), 1-3 s each, marked slow).  K_B from
  0.105 N m/rad ((10, 0.9, 15), state 0) to 2.48 N m/rad ((10, 0.9, 15), state 1).
  Pinned: K_B, the lateral stiffness, the module length, the DOF and triangle counts,
  the mesh sizes of the result, and the strain energy shares per group and per term.
* Nonlinear (:func:`shell_fe.kresling.bend_nl.kresling_bend_fe_nonlinear`, ``NL_STEPS``
  = 4 push steps to 5 mm): (4, 0.7, 30) at both states only.  Measured on this mesh
  before choosing: 16 s (state 0) and 28 s (state 1) for (4, 0.7, 30), 27 s and 44 s
  for (8, 0.8, 30); the eight cases would take 4-5 minutes, so the cheapest design (the
  fewest DOFs, 58827) stands for them, at both states (13-24 s each in the test).  K_B
  2.225 (state 1, 0.3 % below the linear one) and 0.942 N m/rad (state 0, 0.8 % above).
  Pinned: the three K_B (fit, tangent, secant), the push y, force, moment and angle at
  every step, the Newton iteration and cut-back counts, the negative pivots per step,
  the DOFs.

Reals at ``rtol = 1e-8`` elementwise (an absolute floor only where the reference is
exactly 0: the unloaded first state of the nonlinear push), integers exactly.  Run three
times on this machine: bit for bit equal.  The references are
``data/characterisation_bend.json`` (the settings of each case with it);
``KRESLING_REGENERATE=1 pytest tests/shell_fe/test_characterisation_bend.py`` rewrites
them (:func:`_regenerate`).  Serial runs only.
"""

from __future__ import annotations

import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401  (before dolfinx and petsc4py)

from ._characterisation import compare, load, plain, regenerating, store

FILE = "characterisation_bend.json"

#: The report's coarsest FE level, ``mesh_level_kwargs(MESH_LEVELS["quick"][0])`` (SI),
#: with the Table's strip width (``ReportConfig.fe_strip_width_mm`` = 1 mm).
SETTINGS = {"strip_width": 0.001, "h": 0.032, "strip_along": 0.016, "min_elements_across": 2}
#: The nonlinear bend's push steps (``comparison.studies.fe_bend.NL_STEPS``).
NL_SETTINGS = {"n_steps": 4, **SETTINGS}

#: The Table designs (``bar_hinge.design.TABLE_DESIGNS``, R = 30 mm as the shipped scenes).
DESIGNS = {
    "N8_lam0.8_L0_30mm": {"N": 8, "R_mm": 30.0, "L0_mm": 30.0, "lam": 0.8},
    "N8_lam0.8_L0_15mm": {"N": 8, "R_mm": 30.0, "L0_mm": 15.0, "lam": 0.8},
    "N4_lam0.7_L0_30mm": {"N": 4, "R_mm": 30.0, "L0_mm": 30.0, "lam": 0.7},
    "N10_lam0.9_L0_15mm": {"N": 10, "R_mm": 30.0, "L0_mm": 15.0, "lam": 0.9},
}

#: The pinned cases: ``"<kind>/<design>/state<s>"``.
CASES = {
    f"linear/{name}/state{state}": {
        "kind": "linear",
        "design_mm": design,
        "state": state,
        "settings": SETTINGS,
    }
    for name, design in DESIGNS.items()
    for state in (1, 0)
} | {
    f"nonlinear/N4_lam0.7_L0_30mm/state{state}": {
        "kind": "nonlinear",
        "design_mm": DESIGNS["N4_lam0.7_L0_30mm"],
        "state": state,
        "settings": NL_SETTINGS,
    }
    for state in (1, 0)
}
LINEAR = [k for k, c in CASES.items() if c["kind"] == "linear"]
NONLINEAR = [k for k, c in CASES.items() if c["kind"] == "nonlinear"]

HEADER = {
    "what": "characterisation of the Table's coarse-mesh FE K_B "
    "(shell_fe.kresling.bend.kresling_bend_fe, shell_fe.kresling.bend_nl."
    "kresling_bend_fe_nonlinear), serial; SI units",
    "written_by": "tests/shell_fe/test_characterisation_bend.py (KRESLING_REGENERATE=1)",
    "rtol": 1e-8,
}


def _linear_record(r) -> dict:
    """The public :class:`FEBendResult` as a JSON record (no run times, no field)."""
    return plain(
        {
            "state": r.state,
            "K_B_Nm_per_rad": r.K_B,
            "lateral_stiffness_N_per_m": r.lateral_stiffness,
            "module_length_m": r.module_length,
            "n_dofs": r.n_dofs,
            "n_triangles": r.n_triangles,
            "n_ranks": r.n_ranks,
            "h_m": r.h,
            "strip_width_m": r.strip_width,
            "strip_along_m": r.strip_along,
            "vertex_size_m": r.vertex_size,
            "membrane": r.membrane,
            "sections": r.sections,
            "energy_fraction": r.energy_fraction,
            "energy_fraction_by_term": r.energy_fraction_by_term,
        }
    )


def _nonlinear_record(r) -> dict:
    """The public :class:`FENonlinearBendResult` as a JSON record (no run times)."""
    return plain(
        {
            "state": r.state,
            "K_B_Nm_per_rad": r.K_B,
            "K_B_tangent_Nm_per_rad": r.K_B_tangent,
            "K_B_secant_Nm_per_rad": r.K_B_secant,
            "y_m": r.y,
            "force_N": r.force,
            "moment_Nm": r.moment,
            "angle_rad": r.angle,
            "module_length_m": r.module_length,
            "n_dofs": r.n_dofs,
            "h_m": r.h,
            "strip_width_m": r.strip_width,
            "newton_iterations": r.newton_iterations,
            "cutbacks": r.cutbacks,
            "negative_pivots": r.negative_pivots,
        }
    )


def _compute(case: dict) -> dict:
    """Run ``case`` (a :data:`CASES` entry) and record it."""
    from bar_hinge.design import KreslingDesign

    design = KreslingDesign.from_mm(**case["design_mm"])
    if case["kind"] == "linear":
        from shell_fe.kresling.bend import kresling_bend_fe

        return _linear_record(kresling_bend_fe(design, case["state"], **case["settings"]))
    from shell_fe.kresling.bend_nl import kresling_bend_fe_nonlinear

    r = kresling_bend_fe_nonlinear(design, case["state"], **case["settings"])
    return _nonlinear_record(r)


def _regenerate(names=None) -> None:
    """Compute the cases ``names`` (default all) and write them into the reference file;
    only with ``KRESLING_REGENERATE=1``."""
    if not regenerating():
        raise RuntimeError("set KRESLING_REGENERATE=1 to rewrite the reference")
    for name in names or CASES:
        _store(name, _compute(CASES[name]))


def _store(name: str, result: dict) -> None:
    store(FILE, HEADER, name, {**CASES[name], "result": result})


def _check(name: str) -> None:
    case = CASES[name]
    got = _compute(case)
    if regenerating():
        _store(name, got)
    ref = load(FILE)["cases"][name]
    for key in ("kind", "design_mm", "state", "settings"):
        assert ref[key] == case[key], f"the reference was made with another {key}"
    compare(got, ref["result"], name)


#: The designs whose linear cases are not marked slow: the cheapest (1-3 s each).
QUICK = ("N4_lam0.7_L0_30mm",)


@pytest.mark.parametrize(
    "name",
    [pytest.param(k, marks=() if k.split("/")[1] in QUICK else pytest.mark.slow) for k in LINEAR],
)
def test_linear_K_B_unchanged(name):
    """The linear coarse-mesh FE bend of one Table design and state equals the
    reference at 1e-8 (K_B, lateral stiffness, energy shares, mesh counts)."""
    _check(name)


@pytest.mark.slow
@pytest.mark.parametrize("name", NONLINEAR)
def test_nonlinear_K_B_unchanged(name):
    """The nonlinear coarse-mesh FE bend (4 steps to 5 mm) equals the reference at 1e-8
    (the three K_B, the push at every step, the iteration counts)."""
    _check(name)


def test_pinned_settings_are_the_reports_coarsest_level():
    """The pinned settings are still those of the report's coarsest FE level and its
    nonlinear bend, and the designs those of the Table (no FE run): if the report
    changes them, the characterisation no longer describes the Table's numbers."""
    from bar_hinge.design import TABLE_DESIGNS
    from comparison.report.config import ReportConfig
    from comparison.studies.fe_bend import NL_STEPS

    cfg = ReportConfig(fe_levels="coarse")
    (level,) = cfg.fe_mesh_levels()
    assert {"strip_width": cfg.fe_strip_width_mm * 1e-3, **level} == SETTINGS
    assert ReportConfig(fe_levels="quick").fe_mesh_levels()[0] == level
    assert NL_SETTINGS == {"n_steps": NL_STEPS, **SETTINGS}
    assert [(d["N"], d["lam"], d["L0_mm"]) for d in DESIGNS.values()] == list(TABLE_DESIGNS)
