"""Characterisation of the coarse-mesh FE snap-through: today's paths pinned at 1e-8.

The reference for the planned redesign of ``shell_fe`` (the code moved, the results
unchanged): :func:`shell_fe.kresling.snap.kresling_snap_fe` (the function behind
``kresling snap --model shell-fe``) on the coarse mesh of the existing snap tests
(``test_path_following.py``: h = 48 mm, 24 mm along the crease strips, one element
across each half strip, *ungraded*), the default method (displacement control to 0.1 of
the stroke, the arc length, branch switching, displacement steps) over the whole stroke
(1.1 x ``L_(1) - L_(0)``) in 40 target steps.  The graded mesh of the CLI
(``vertex_size=DEFAULT_VERTEX_SIZE``) on h = 48 mm took 194 s for (8, 0.8, 30): too slow
here.  Two designs, two kinds of branch switch:

* (8, 0.8, 30): 7497 DOFs, 58 states, 305 iterations; F_snap 4.834 N at 13.3 mm, one
  switch after a failed arc-length step (at 29.2 mm, 3.37 -> 1.67 N, no eigenpairs: the
  unperturbed descent found the stable state), F_min 0.407 N, every state stable.
  16-19 s on the shared 2-core machine.
* (4, 0.7, 30): 4503 DOFs, 41 states, 344 iterations; F_snap 1.742 N at 7.4 mm, one
  switch after a loss of stability (2 negative pivots at 22.2 mm, the eigenvalues
  recorded, 2.15 -> 1.80 N), F_min 1.245 N.  13-19 s.

Pinned, from the public :class:`shell_fe.kresling.snap.FESnapResult`: u [m], F [N],
the negative pivots and the strain energy by region and term [J] at every state; F_snap,
u_snap, F_min, u_state0, bistable, the stroke; the state, step, iteration and cut-back
counts, the DOFs, the method and ending strings; the shell options of the run; every
switch record (shortenings, forces, pivot counts, eigenvalues, energies, descent
iterations; the failure message it follows with the residual of the given-up Newton
iteration masked, a diverging quantity).  Reals at ``rtol = 1e-8`` elementwise (an
absolute floor only where the reference is exactly 0: the unloaded state), integers and
strings exactly: the path's step structure (the number of states, where the switch is)
is part of the result, and it depends on the round-off only through failed attempts
(``docs/shell_fe_snap.md``, "MPI"), so it holds on one machine for one code; 15 and 16
arc-length steps to the switch of another case were seen on two machines
(``test_kresling_fe_snap_resumes_from_checkpoint``).  Run three times on this machine:
bit for bit equal.

The references are ``data/characterisation_snap.json`` (the settings of each case with
it); ``KRESLING_REGENERATE=1 pytest tests/shell_fe/test_characterisation_snap.py``
rewrites them (:func:`_regenerate`).  Serial runs only.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401  (before dolfinx and petsc4py)

from ._characterisation import compare, load, machine, plain, regenerating, store

FILE = "characterisation_snap.json"

#: Every keyword of ``kresling_snap_fe`` that decides the path, given explicitly (the
#: defaults of today where the existing tests leave them), so that a changed default
#: does not change what is pinned; ``options``, ``newton`` and ``arc`` are the defaults
#: (``SNAP_OPTIONS``, recorded in the result; ``default_arc_options()``).
SETTINGS = {
    "method": "arc-length",
    "stroke_factor": 1.1,
    "n_steps": 40,
    "h": 0.048,
    "strip_width": 0.001,
    "facet_bending_factor": 100.0,
    "min_elements_across": 1,
    "strip_along": 0.024,
    "vertex_size": None,
    "grading": 0.5,
    "membrane": "bar",
    "switch_fraction": 0.1,
    "branch_switching": True,
    "max_switches": 40,
    "switch_amplitude": 0.0005,
    "switch_step": 0.005,
    "continuation": "displacement",
    "allow_partial": True,
}

#: The pinned cases: design (``KreslingDesign.from_mm`` arguments) and settings.
CASES = {
    "N8_lam0.8_L0_30mm": {
        "design_mm": {"N": 8, "R_mm": 30.0, "L0_mm": 30.0, "lam": 0.8},
        "settings": SETTINGS,
    },
    "N4_lam0.7_L0_30mm": {
        "design_mm": {"N": 4, "R_mm": 30.0, "L0_mm": 30.0, "lam": 0.7},
        "settings": SETTINGS,
    },
}

HEADER = {
    "what": "characterisation of the coarse-mesh FE snap-through "
    "(shell_fe.kresling.snap.kresling_snap_fe), serial; SI units",
    "written_by": "tests/shell_fe/test_characterisation_snap.py (KRESLING_REGENERATE=1)",
    "rtol": 1e-8,
}


def _record(r) -> dict:
    """The public result ``r`` (:class:`FESnapResult`) as a JSON record (no run times)."""
    return plain(
        {
            "complete": r.complete,
            "ending": r.ending,
            "method": r.method,
            "n_dofs": r.n_dofs,
            "n_states": len(r.u),
            "steps": r.steps,
            "newton_iterations": r.newton_iterations,
            "cutbacks": r.cutbacks,
            "stroke_m": r.stroke,
            "F_snap_N": r.F_snap,
            "u_snap_m": r.u_snap,
            "F_min_N": r.F_min,
            "bistable": r.bistable,
            "u_state0_m": r.u_state0,
            "h_m": r.h,
            "strip_width_m": r.strip_width,
            "vertex_size_m": r.vertex_size,
            "options": dataclasses.asdict(r.options),
            "u_m": r.u,
            "F_N": r.force,
            "negative_pivots": r.negative_pivots,
            "energy_regions": list(r.energy.regions),
            "energy_terms": list(r.energy.terms),
            "energy_J": r.energy.values,
            "switches": [dict(sw) for sw in r.switches],
        }
    )


def _compute(case: dict) -> dict:
    """Run ``case`` (a :data:`CASES` entry) and record it."""
    from bar_hinge.design import KreslingDesign
    from shell_fe.kresling.snap import kresling_snap_fe

    design = KreslingDesign.from_mm(**case["design_mm"])
    return _record(kresling_snap_fe(design, **case["settings"]))


def _regenerate(names=None) -> None:
    """Compute the cases ``names`` (default all) and write them into the reference file;
    only with ``KRESLING_REGENERATE=1``."""
    if not regenerating():
        raise RuntimeError("set KRESLING_REGENERATE=1 to rewrite the reference")
    for name in names or CASES:
        _store(name, _compute(CASES[name]))


def _store(name: str, result: dict) -> None:
    store(FILE, {**HEADER, "machine": machine()}, name, {**CASES[name], "result": result})


#: The summary values that the part of the path before its first branch switch decides.
BEFORE_THE_SWITCH = ("n_dofs", "stroke_m", "F_snap_N", "u_snap_m", "method", "options")


def _compare_before_the_switch(got: dict, ref: dict, name: str) -> None:
    """On another machine: the states up to the first switch (or the peak) at 1e-8.

    A path's step structure after a failed attempt depends on the round-off (the
    module docstring); before the first switch every state is a converged Newton state
    of the same steps, equal to far below 1e-8 on any machine.
    """
    u_switch = ref["switches"][0]["u_mm"] * 1e-3 if ref["switches"] else math.inf
    n = sum(u < u_switch for u in ref["u_m"])
    assert n > 2, f"{name}: no state before the first switch to compare"
    for key in BEFORE_THE_SWITCH:
        compare(got[key], ref[key], f"{name}.{key}")
    for key in ("u_m", "F_N", "negative_pivots", "energy_J"):
        compare(got[key][:n], ref[key][:n], f"{name}.{key}[:{n}]")


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_fe_snap_path_unchanged(name):
    """The whole coarse-mesh FE snap path of one design equals the reference at 1e-8."""
    case = CASES[name]
    got = _compute(case)
    if regenerating():
        _store(name, got)
    ref = load(FILE)["cases"][name]
    assert ref["design_mm"] == case["design_mm"]
    assert ref["settings"] == case["settings"], "the reference was made with other settings"
    if ref.get("machine") == machine():
        compare(got, ref["result"], name)
    else:  # the round-off differs: only the path before the first switch is comparable
        _compare_before_the_switch(got, ref["result"], name)
    # the case still shows what it was chosen for: the limit point and a branch switch
    assert ref["result"]["complete"]
    assert len(ref["result"]["switches"]) >= 1


def test_the_comparison_before_the_switch_detects_a_change():
    """The check used on another machine: the reference passes against itself, a change
    of 1e-7 in a state before the switch fails, one after the switch does not count."""
    import copy

    for name, case in load(FILE)["cases"].items():
        ref = case["result"]
        _compare_before_the_switch(copy.deepcopy(ref), ref, name)
        before, after = copy.deepcopy(ref), copy.deepcopy(ref)
        before["F_N"][2] *= 1 + 1e-7
        with pytest.raises(AssertionError):
            _compare_before_the_switch(before, ref, name)
        after["F_N"][-1] *= 1 + 1e-3
        _compare_before_the_switch(after, ref, name)
