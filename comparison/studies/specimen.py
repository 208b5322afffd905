"""The specimen model of the shell FE and the gap ledger from the bar-hinge model to it.

Three studies on the four designs of :data:`bar_hinge.design.TABLE_DESIGNS`, both states,
every FE run the *linear* FE (:func:`shell_fe.kresling.bend.kresling_bend_fe`) through the
cache (:func:`.fe_bend.fe_bend_cached`); ``docs/specimen.md`` has the tables and the
reasons:

* :func:`specimen_table` - K_B with :class:`shell_fe.kresling.specimen.SpecimenSections` and a band
  from one-at-a-time extremes of ``k_c``, ``E``, the density (the thickness) and the
  perforation factor; whether each experimental mean lies inside its band.
* :func:`calibration` - one scalar per model fitted once over the 8 experimental K_B
  (minimum mean |relative error|): the membrane scale, i.e. ``membrane_scale`` of the
  specimen FE and the factor on every bar rigidity (``bar_factor`` and
  ``mountain_bar_factor``) of the bar-hinge model.
* :func:`ledger` - a chain of models, each step changing one thing (:data:`LEDGER_STEPS`),
  the K_B of every step and the share ``ln(K_i / K_i-1) / ln(K_last / K_first)`` of the
  total (log) difference each step explains.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable

from bar_hinge.design import PAPER_TABLE, TABLE_DESIGNS, KreslingDesign

from .._cache import ResultCache
from .fe_bend import fe_bend_cached
from .table import design_label

__all__ = [
    "BAND_PARAMETERS",
    "CALIBRATION_GRID",
    "COARSEST_LEVEL",
    "LEDGER_STEPS",
    "NARROW_STRIP_MM",
    "STEP1_BOUND",
    "STEPS_PER_CASE",
    "bar_hinge_from_rows",
    "calibration",
    "ledger",
    "ledger_discrepancies",
    "mean_abs_error",
    "specimen_level",
    "specimen_study",
    "specimen_table",
]

#: The parameters of the band (one-at-a-time, each at both ends of its range).
BAND_PARAMETERS = ("crease_stiffness", "E", "density", "perforation_factor")

#: The membrane scales at which the specimen FE is tabulated for the calibration (the
#: optimum is found on a log-log monotone interpolation, then computed).
CALIBRATION_GRID = (1.0, 1.0 / 4, 1.0 / 16, 1.0 / 64, 1.0 / 256)

#: Step (2) of the ledger: the coarsest mesh the mesher makes (every facet interior a few
#: P2 triangles, one element along and one across each half strip), no slit-tip grading
#: (mesh keyword arguments, SI).
COARSEST_LEVEL = {
    "h": 128e-3,
    "strip_along": 128e-3,
    "min_elements_across": 2,
    "vertex_size": None,
}

#: The narrow strip width of ledger steps (2)-(4) [mm] (the smallest the scenes accept).
NARROW_STRIP_MM = 0.05

#: The bound of ledger step (2) against step (1) (the bar-hinge tangent) on
#: ``|ln(K_FE / K_bh)|``: the largest over the 8 K_B is 0.396 ((10, 0.9, 15) state (0),
#: FE / bar-hinge 1.49; the others 0.81-1.27, ``docs/specimen.md``), so 0.42 (a factor 1.52).
STEP1_BOUND = 0.42

#: ``(key, label, what changes)`` of the ledger, in order.
LEDGER_STEPS = (
    ("bh", "(0) bar-hinge, Table K_B", "the bar-hinge model (moment-angle slope over 0-5 mm)"),
    (
        "bh_tangent",
        "(1) bar-hinge tangent",
        "the nonlinear path replaced by the tangent (linear), in the bar-hinge model",
    ),
    (
        "fe_coarse",
        "(2) FE, bar sections, coarsest mesh",
        "bar-hinge -> shell FE with bar-consistent sections on the coarsest mesh, creases as "
        f"{NARROW_STRIP_MM:g} mm strips, ungraded slit tips",
    ),
    ("fe_refined", "(3) facets refined", "the facets refined (h = 16 mm, 8 mm along strips)"),
    ("fe_graded", "(4) slit tips graded", "the mesh graded to 62.5 um at the slit tips"),
    (
        "fe_bar",
        "(5) strips 1 mm",
        "the crease strips at the nominal width 1 mm (the Table's FE, its coarse mesh)",
    ),
    (
        "fe_isotropic",
        "(6) isotropic bar membrane",
        "the bar-consistent membrane (each facet soft along its mountain edge, EA_m = 1e3 k_c) "
        "replaced by the isotropic sheet of the stiff bars, E t = 2 EA / (sqrt(3) a)",
    ),
    (
        "fe_membrane",
        "(7) specimen membrane",
        "the membrane E t of the paper specimen per region (sheet and panel, perforated "
        "creases, bare slit banks and polygons) instead of the isotropic bar sheet",
    ),
    (
        "fe_specimen",
        "(8) specimen bending",
        "the bending rigidities of the specimen (laminate facets, bare sheet polygons and "
        "slit banks) instead of the bar-hinge ones",
    ),
)


def specimen_level() -> dict:
    """The mesh of the specimen runs: the coarse level ``(16, 8, 1)`` of
    ``MESH_LEVELS["full"]`` (graded), 1-1.5 % above the extrapolated K_B with the bar
    sections (``docs/shell_fe.md``)."""
    from shell_fe.kresling.bend import MESH_LEVELS, mesh_level_kwargs

    return mesh_level_kwargs(MESH_LEVELS["full"][0])


def _design(key) -> KreslingDesign:
    N, lam, L0 = key
    return KreslingDesign.from_mm(N, 30.0, L0, lam)


def _exp(key, state: int) -> tuple[float, float]:
    return PAPER_TABLE[key]["exp1" if state == 1 else "exp0"]


def mean_abs_error(values: dict, designs=TABLE_DESIGNS) -> float:
    """Mean ``|K / K_exp - 1|`` over the designs and both states; ``values[(key, state)]``."""
    errs = [abs(values[(k, s)] / _exp(k, s)[0] - 1.0) for k in designs for s in (1, 0)]
    return sum(errs) / len(errs)


def _fe(cache, key, state, level, w_mm, step, label, **kwargs) -> float:
    entry = fe_bend_cached(cache, _design(key), state, level, w_mm, **kwargs)
    step(f"specimen {label} {key} ({state})")
    return float(entry["K_B_Nm_per_rad"])


def specimen_table(
    cache: ResultCache, step: Callable[[str], None], designs=TABLE_DESIGNS, w_mm: float = 1.0
) -> list[dict]:
    """K_B with the specimen sections at both states and its one-at-a-time band.

    Returns one row per design and state: ``K_B_Nm_per_rad`` (nominal), ``band_low/high``,
    the parameter and end giving each, every variant's K_B
    (``K_B_<name>_<low|high>_Nm_per_rad``), the experimental mean and sd, ``exp_inside_band``
    and ``rel_to_exp`` (nominal / experiment - 1).
    """
    from shell_fe.kresling.specimen import SpecimenSections

    level, nominal = specimen_level(), SpecimenSections()
    rows = []
    for key in designs:
        for state in (1, 0):
            k = _fe(cache, key, state, level, w_mm, step, "nominal", sections=nominal)
            row = {"design": design_label(*key), "state": state, "K_B_Nm_per_rad": k}
            values = [(k, "nominal")]
            for name, end, variant in nominal.extremes(BAND_PARAMETERS):
                kv = _fe(cache, key, state, level, w_mm, step, name, sections=variant)
                row[f"K_B_{name}_{end}_Nm_per_rad"] = kv
                values.append((kv, f"{name} {end}"))
            lo, hi = min(values), max(values)
            mean, sd = _exp(key, state)
            row.update(
                {
                    "band_low_Nm_per_rad": lo[0],
                    "band_low_from": lo[1],
                    "band_high_Nm_per_rad": hi[0],
                    "band_high_from": hi[1],
                    "exp_Nm_per_rad": mean,
                    "exp_std_Nm_per_rad": sd,
                    "exp_inside_band": bool(lo[0] <= mean <= hi[0]),
                    "rel_to_exp": k / mean - 1.0,
                }
            )
            rows.append(row)
    return rows


def _fit_scale(evaluate: Callable[[float], float], lo: float, hi: float) -> float:
    """The ``s`` in ``[lo, hi]`` minimizing ``evaluate(s)`` (bounded search in ``ln s``)."""
    from scipy.optimize import minimize_scalar

    r = minimize_scalar(
        lambda x: evaluate(math.exp(x)),
        bounds=(math.log(lo), math.log(hi)),
        method="bounded",
        options={"xatol": 1e-4},
    )
    return math.exp(float(r.x))


def _bar_hinge_scaled(cache, key, state: int, scale: float) -> float:
    """The Table's bar-hinge K_B (its scene's settings) with every bar rigidity x ``scale``."""
    from bar_hinge.kresling import KreslingStiffness

    from ..scene import Case, default_scenes, public, run_bar_hinge_case

    def compute():
        scene = next(
            s
            for s in default_scenes()
            if (s.design.N, s.design.lam, round(s.design.L0 * 1e3, 6)) == key
        )
        st = scene.bar_hinge.stiffness
        stiff = KreslingStiffness(
            crease=st.crease,
            polygon_factor=st.polygon_factor,
            mountain_factor=st.mountain_factor,
            bar_factor=st.bar_factor * scale,
            mountain_bar_factor=st.mountain_bar_factor * scale,
        )
        sc = dataclasses.replace(
            scene, bar_hinge=dataclasses.replace(scene.bar_hinge, stiffness=stiff)
        )
        return public(run_bar_hinge_case(sc, Case("bend", (state, state))))["K_B_Nm_per_rad"]

    return float(
        cache.get(
            {"what": "bh_bend_bar_scale", "design": list(key), "state": state, "scale": scale},
            compute,
        )
    )


def calibration(
    cache: ResultCache,
    step: Callable[[str], None],
    specimen_rows: list[dict],
    designs=TABLE_DESIGNS,
    w_mm: float = 1.0,
) -> dict:
    """One scalar per model fitted once over the 8 experimental K_B (mean |error|).

    Specimen FE: ``membrane_scale`` (every region's ``E t``; the bending rigidities, k_c
    included, stay as measured/nominal), tabulated on :data:`CALIBRATION_GRID`, the
    optimum found on a monotone (PCHIP) interpolation of ``ln K`` over ``ln s`` and then
    computed.  Bar-hinge: the factor on every bar rigidity, fitted directly (bounded
    search, every evaluation a nonlinear bend).  Paper: its bar-hinge column, not refitted.

    Returns ``{"rows": [...], "grid": [...]}``; a row per model: ``model``, ``scalar``,
    ``value``, ``mean_abs_error_before``, ``mean_abs_error_after``.
    """
    import numpy as np
    from scipy.interpolate import PchipInterpolator

    from shell_fe.kresling.specimen import SpecimenSections

    level = specimen_level()
    by_label = {design_label(*k): k for k in designs}
    nominal = {(by_label[r["design"]], r["state"]): r["K_B_Nm_per_rad"] for r in specimen_rows}
    grid = {}
    for s in CALIBRATION_GRID:
        for key in designs:
            for state in (1, 0):
                if s == 1.0:
                    grid[(key, state, s)] = nominal[(key, state)]
                else:
                    sp = SpecimenSections(membrane_scale=s)
                    grid[(key, state, s)] = _fe(
                        cache, key, state, level, w_mm, step, f"scale {s:g}", sections=sp
                    )
    xs = np.log(np.array(sorted(CALIBRATION_GRID)))
    interp = {
        (key, state): PchipInterpolator(
            xs, np.log([grid[(key, state, s)] for s in sorted(CALIBRATION_GRID)])
        )
        for key in designs
        for state in (1, 0)
    }

    def fe_error(s: float) -> float:
        x = math.log(s)
        return mean_abs_error({ks: math.exp(float(f(x))) for ks, f in interp.items()}, designs)

    s_fe = _fit_scale(fe_error, min(CALIBRATION_GRID), max(CALIBRATION_GRID))
    sp = SpecimenSections(membrane_scale=round(s_fe, 6))
    fe_after = {
        (key, state): _fe(cache, key, state, level, w_mm, step, "calibrated", sections=sp)
        for key in designs
        for state in (1, 0)
    }

    def bh_error(s: float) -> float:
        return mean_abs_error(
            {
                (k, st): _bar_hinge_scaled(cache, k, st, round(s, 6))
                for k in designs
                for st in (1, 0)
            },
            designs,
        )

    s_bh = round(_fit_scale(bh_error, 0.05, 20.0), 6)
    step("bar-hinge calibration")
    bh_before = {(k, st): _bar_hinge_scaled(cache, k, st, 1.0) for k in designs for st in (1, 0)}
    bh_after = {(k, st): _bar_hinge_scaled(cache, k, st, s_bh) for k in designs for st in (1, 0)}
    paper = {(k, st): PAPER_TABLE[k]["bh"][0 if st == 1 else 1] for k in designs for st in (1, 0)}
    rows = [
        {
            "model": "shell FE, specimen sections (linear)",
            "scalar": "membrane_scale (E t of every region)",
            "value": sp.membrane_scale,
            "mean_abs_error_before": mean_abs_error(nominal, designs),
            "mean_abs_error_after": mean_abs_error(fe_after, designs),
            "mean_abs_error_interpolated": fe_error(sp.membrane_scale),
        },
        {
            "model": "bar-hinge (Table K_B)",
            "scalar": "factor on every bar rigidity (bar_factor, mountain_bar_factor)",
            "value": s_bh,
            "mean_abs_error_before": mean_abs_error(bh_before, designs),
            "mean_abs_error_after": mean_abs_error(bh_after, designs),
        },
        {
            "model": "paper's bar-hinge (its Table)",
            "scalar": "none (not refitted)",
            "value": None,
            "mean_abs_error_before": mean_abs_error(paper, designs),
            "mean_abs_error_after": None,
        },
    ]
    per_case = [
        {
            "design": design_label(*k),
            "state": st,
            "exp_Nm_per_rad": _exp(k, st)[0],
            "fe_before_Nm_per_rad": nominal[(k, st)],
            "fe_after_Nm_per_rad": fe_after[(k, st)],
            "bh_before_Nm_per_rad": bh_before[(k, st)],
            "bh_after_Nm_per_rad": bh_after[(k, st)],
            "paper_bh_Nm_per_rad": paper[(k, st)],
        }
        for k in designs
        for st in (1, 0)
    ]
    grid_rows = [
        {"design": design_label(*k), "state": st, "membrane_scale": s, "K_B_Nm_per_rad": v}
        for (k, st, s), v in sorted(grid.items(), key=lambda x: (str(x[0][0]), -x[0][1], -x[0][2]))
    ]
    return {"rows": rows, "per_case": per_case, "grid": grid_rows}


def ledger(
    cache: ResultCache,
    step: Callable[[str], None],
    bar_hinge: dict,
    specimen_rows: list[dict],
    designs=TABLE_DESIGNS,
) -> list[dict]:
    """The gap ledger: K_B of every step of :data:`LEDGER_STEPS` and each step's share.

    Parameters
    ----------
    bar_hinge : dict
        ``(key, state) -> (K_B, K_B_tangent)`` of the bar-hinge model [N m/rad].
    specimen_rows : list of dict
        :func:`specimen_table` (the last step).

    Returns one row per design and state: ``K_B_<step>_Nm_per_rad`` for every step,
    ``share_<step>`` (steps after the first), ``total_ln_change``, ``largest_step``.
    """
    from shell_fe.kresling.specimen import SpecimenSections

    level = specimen_level()
    coarse = dict(COARSEST_LEVEL)
    refined = {**level, "vertex_size": None}
    nominal = {(r["design"], r["state"]): r["K_B_Nm_per_rad"] for r in specimen_rows}
    rows = []
    for key in designs:
        for state in (1, 0):
            label = design_label(*key)
            kb, kt = bar_hinge[(key, state)]
            k = {"bh": kb, "bh_tangent": kt}
            w = NARROW_STRIP_MM
            k["fe_coarse"] = _fe(cache, key, state, coarse, w, step, "ledger 2")
            k["fe_refined"] = _fe(cache, key, state, refined, w, step, "ledger 3")
            k["fe_graded"] = _fe(cache, key, state, level, w, step, "ledger 4")
            k["fe_bar"] = _fe(cache, key, state, level, 1.0, step, "ledger 5")
            k["fe_isotropic"] = _fe(
                cache, key, state, level, 1.0, step, "ledger 6", membrane="isotropic"
            )
            k["fe_membrane"] = _fe(
                cache,
                key,
                state,
                level,
                1.0,
                step,
                "ledger 7",
                sections=SpecimenSections(bending="bar"),
            )
            k["fe_specimen"] = nominal[(label, state)]
            row = {"design": label, "state": state}
            row.update({f"K_B_{name}_Nm_per_rad": k[name] for name, _, _ in LEDGER_STEPS})
            names = [name for name, _, _ in LEDGER_STEPS]
            total = math.log(k[names[-1]] / k[names[0]])
            row["total_ln_change"] = total
            moves = {}
            for prev, name in itertools.pairwise(names):
                moves[name] = math.log(k[name] / k[prev])
                row[f"ln_change_{name}"] = moves[name]
                row[f"share_{name}"] = moves[name] / total if total else None
            row["largest_step"] = max(moves, key=lambda n: abs(moves[n]))
            row["exp_Nm_per_rad"] = _exp(key, state)[0]
            row["step1_ln_ratio"] = math.log(k["fe_coarse"] / k["bh_tangent"])
            rows.append(row)
    return rows


def ledger_discrepancies(ledger_rows: list[dict], n: int = 3) -> list[dict]:
    """The steps of the ledger that move K_B most (largest ``|ln change|`` first).

    One entry per step (its largest move over the designs and states): ``step``, ``label``,
    ``what_changes`` (the cause the step shows), ``design``, ``state``, ``rel_change``
    (``K_i / K_i-1 - 1``), ``share`` of that case's total change.
    """
    steps = {name: (label, what) for name, label, what in LEDGER_STEPS}
    found = []
    for r in ledger_rows:
        for name in list(steps)[1:]:
            d = r[f"ln_change_{name}"]
            found.append((abs(d), name, r, d))
    found.sort(key=lambda x: -x[0])
    out, seen = [], set()
    for _, name, r, d in found:
        if name in seen:
            continue
        seen.add(name)
        out.append(
            {
                "step": name,
                "label": steps[name][0],
                "what_changes": steps[name][1],
                "design": r["design"],
                "state": r["state"],
                "rel_change": math.exp(d) - 1.0,
                "share": r[f"share_{name}"],
            }
        )
        if len(out) == n:
            break
    return out


def bar_hinge_from_rows(rows: list[dict]) -> dict:
    """``(key, state) -> (K_B, K_B_tangent)`` from the rows of the Table study."""
    out = {}
    for r in rows:
        key = (r["N"], r["lam"], float(r["L0_mm"]))
        for s in (1, 0):
            out[(key, s)] = (r[f"bh_K_B{s}_Nm_per_rad"], r[f"bh_K_B{s}_tangent_Nm_per_rad"])
    return out


def specimen_study(
    cache: ResultCache, step: Callable[[str], None], bar_hinge: dict, designs=TABLE_DESIGNS
) -> dict:
    """All three studies: ``{"table", "calibration", "ledger", "discrepancies"}``.

    ``bar_hinge``: ``(key, state) -> (K_B, K_B_tangent)`` [N m/rad] (the Table's).
    """
    table = specimen_table(cache, step, designs)
    cal = calibration(cache, step, table, designs)
    led = ledger(cache, step, bar_hinge, table, designs)
    return {
        "table": table,
        "calibration": cal,
        "ledger": led,
        "discrepancies": ledger_discrepancies(led),
    }


#: Progress items of :func:`specimen_study` per design and state: the band (1 + 8), the
#: calibration grid and the calibrated run, the ledger's FE steps (2) to (7); the study
#: adds one for the bar-hinge fit.
STEPS_PER_CASE = 1 + 2 * len(BAND_PARAMETERS) + (len(CALIBRATION_GRID) - 1) + 1 + 6
