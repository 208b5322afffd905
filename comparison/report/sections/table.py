"""Section 1, the Table: experiment, paper, bar-hinge and shell FE, with the moment-angle
and snap-through figures (:mod:`comparison.studies.table`)."""

from __future__ import annotations

import html

from bar_hinge.design import TABLE_DESIGNS

from ..._failures import is_item_failure, reason
from ...studies.fe_bend import level_size
from ...studies.nl_mesh_study import SAME_RUN_RTOL
from ...studies.table import design_label, table_study
from ..config import ReportConfig
from ..context import Context, Section
from ..page import DASH, abs_pct, fixed, html_table, pct

KEY = "table"
TITLE = "1. The Table: experiment, paper, bar-hinge and shell FE"


def n_steps(cfg: ReportConfig) -> int:
    """Progress items: bends at both states and the snap-through, FE per mesh and state
    (and the nonlinear FE bend per state with a three-mesh sequence)."""
    n_levels = len(cfg.fe_mesh_levels()) if cfg.fe else 0
    n_fe = 2 * n_levels + (2 if n_levels == 3 else 0)
    return len(TABLE_DESIGNS) * (3 + n_fe)


def _fe_note(cfg: ReportConfig) -> str:
    if not cfg.fe:
        return "Shell FE: not installed or switched off, not run."
    levels = cfg.fe_mesh_levels()
    sizes = ", ".join(f"{level_size(k) * 1e3:.3g}" for k in levels)
    if len(levels) == 3:
        return (
            f"Shell FE, linear: the tangent K_B, Richardson extrapolation over three meshes "
            f"(along-strip element size {sizes} mm), strip width "
            f"{cfg.fe_strip_width_mm:g} mm; the bar-hinge comparison uses the "
            "bar-hinge tangent K_B (both linear). Shell FE, nonlinear: the geometrically "
            "nonlinear bend to 5 mm in 4 steps on the coarsest mesh, its slope, tangent and "
            "secant scaled by the along-strip correction K_lin(extrapolated) / "
            "K_lin(coarsest) of the linear sequence (one element across each half strip). "
            "The discretization error shown is the along-strip error of that sequence "
            "only: the values are not corrected across the strips (a further -1.3 to "
            "-4.3 %) and the error estimate of the full mesh study "
            "(<code>docs/shell_fe.md</code>, across the strips and the "
            "nonlinear-to-linear ratio on a second mesh included) is not shown here."
        )
    return (
        f"Shell FE: linear response only (quick report), one coarse mesh ({sizes} mm "
        "along the strips, not mesh-converged)."
    )


def _nonlinear_table(rows: list[dict]) -> str:
    """Linear and nonlinear shell FE beside the bar-hinge bend: slope / tangent / secant."""
    head = (
        "<tr><th rowspan=2>design</th><th colspan=2>bar-hinge K_B / tangent / secant</th>"
        "<th colspan=2>shell FE, linear K_B</th>"
        "<th colspan=2>shell FE, nonlinear K_B / tangent / secant</th>"
        "<th rowspan=2>FE discr. error along the strips only (1) / (0)</th>"
        "<th rowspan=2>FE run time linear / nonlinear [s] (1) / (0)</th></tr><tr>"
        + "<th>state (1)</th><th>state (0)</th>" * 3
        + "</tr>"
    )

    def three(r, prefix, s):
        return (
            f"{fixed(r[f'{prefix}_K_B{s}_Nm_per_rad'])} / "
            f"{fixed(r[f'{prefix}_K_B{s}_tangent_Nm_per_rad'])} / "
            f"{fixed(r[f'{prefix}_K_B{s}_secant_Nm_per_rad'])}"
        )

    def nonlinear(r, s):
        error = r.get(f"fe_nl_K_B{s}_error")
        if error:
            return f"<td class='failed'>failed: {html.escape(error)}</td>"
        return f"<td>{three(r, 'fe_nl', s)}</td>"

    def seconds(x):
        return DASH if x is None else f"{x:.0f}"

    body = [
        f"<tr><td>{r['design']}</td><td>{three(r, 'bh', 1)}</td><td>{three(r, 'bh', 0)}</td>"
        f"<td>{fixed(r['fe_K_B1_Nm_per_rad'])}</td><td>{fixed(r['fe_K_B0_Nm_per_rad'])}</td>"
        f"{nonlinear(r, 1)}{nonlinear(r, 0)}"
        f"<td>{abs_pct(r['fe_K_B1_rel_discretization_error'])} / "
        f"{abs_pct(r['fe_K_B0_rel_discretization_error'])}</td>"
        f"<td>{seconds(r['fe_runtime1_s'])} / {seconds(r['fe_nl_runtime1_s'])} ; "
        f"{seconds(r['fe_runtime0_s'])} / {seconds(r['fe_nl_runtime0_s'])}</td></tr>"
        for r in rows
    ]
    return f"<table>{head}{''.join(body)}</table>"


def _converged_table(rows: list[dict]) -> str:
    """The stored mesh study's converged nonlinear FE K_B beside its check against this
    report's coarse-mesh runs (:func:`comparison.studies.nl_mesh_study.study_rows`)."""
    head = (
        "<tr><th>design</th><th>state</th><th>converged nonlinear FE K_B / tangent / "
        "secant</th><th>est. discretization error: along + across + nonlinear ratio = "
        "total</th><th>across-strip correction</th><th>DOFs of the finest mesh</th>"
        "<th>study vs this report's coarse-mesh K_B, linear / nonlinear</th></tr>"
    )

    def diff(x):
        return DASH if x is None else f"{x:.1e}"

    body = []
    for r in rows:
        label = design_label(*r["design"])
        check = f"{diff(r.get('rel_diff_linear'))} / {diff(r.get('rel_diff_nonlinear'))}"
        if r["status"] != "ok":
            body.append(
                f"<tr><td>{label}</td><td>{r['state']}</td><td colspan=4>not shown: "
                f"{r['status']}</td><td>{check}</td></tr>"
            )
            continue
        body.append(
            f"<tr><td>{label}</td><td>{r['state']}</td>"
            f"<td>{r['K_B_Nm_per_rad']:.4f} / {r['K_B_tangent_Nm_per_rad']:.4f} / "
            f"{r['K_B_secant_Nm_per_rad']:.4f}</td>"
            f"<td>{abs_pct(r['rel_error_along'])} + {abs_pct(r['rel_error_across'])} + "
            f"{abs_pct(r['rel_error_rho'])} = {abs_pct(r['rel_error'])}</td>"
            f"<td>{pct(r['across_correction'])}</td><td>{r['n_dofs_finest']}</td>"
            f"<td>{check}</td></tr>"
        )
    return f"<table>{head}{''.join(body)}</table>"


def _coarse_runs(fe_runs: dict) -> dict:
    """``(design, state) -> (K_lin, K_NL)`` of this report's coarse-mesh FE runs [N m/rad]."""
    out = {}
    for key in TABLE_DESIGNS:
        fe = fe_runs.get(design_label(*key))
        if not fe:
            continue
        for state in (1, 0):
            if fe[state].get("nonlinear_error"):
                continue  # no nonlinear run to check the study against
            nl = fe[state].get("nonlinear")
            out[(key, state)] = (
                fe[state]["runs"][0]["K_B_Nm_per_rad"],
                None if nl is None else nl["K_B_coarse_Nm_per_rad"],
            )
    return out


#: The item of the Table that shows the stored mesh study (in the failed items' list).
STUDY_ITEM = "stored nonlinear FE mesh study"


def _converged(fe_runs: dict, failures: list[dict]) -> tuple[list[dict], str]:
    """The rows of the stored mesh study checked against this report's coarse-mesh runs
    (:func:`comparison.studies.nl_mesh_study.study_rows`) and their table.  A study that
    cannot be read (a stored line refused by its schema check, one-line ``ValueError``
    naming the file) fails this item alone: listed in ``failures`` as :data:`STUDY_ITEM`
    with its reason, shown as not computed; the rest of the Table is unaffected."""
    from ...studies.nl_mesh_study import study_rows

    try:
        rows = study_rows(TABLE_DESIGNS, _coarse_runs(fe_runs))
    except Exception as exc:
        if not is_item_failure(exc):
            raise
        why = reason(exc)
        failures.append({"item": STUDY_ITEM, "reason": why})
        return [], f"<div class='failed'><p>Not shown: {html.escape(why)}</p></div>"
    return rows, _converged_table(rows)


def _values_table(rows: list[dict]) -> str:
    head = (
        "<tr><th rowspan=2>design</th><th colspan=3>experiment</th>"
        "<th colspan=3>paper bar-hinge</th><th colspan=3>our bar-hinge</th>"
        "<th colspan=3>our shell FE</th></tr><tr>" + "<th>K_B(1)</th><th>K_B(0)</th>"
        "<th>ratio</th>" * 4 + "</tr>"
    )
    body = [
        f"<tr><td>{r['design']}</td>"
        f"<td>{r['exp_K_B1_Nm_per_rad']:.2f} &plusmn; {r['exp_K_B1_std']:.2f}</td>"
        f"<td>{r['exp_K_B0_Nm_per_rad']:.2f} &plusmn; {r['exp_K_B0_std']:.2f}</td>"
        f"<td>{r['exp_ratio']:.1f}</td>"
        f"<td>{r['paper_bh_K_B1_Nm_per_rad']:.2f}</td>"
        f"<td>{r['paper_bh_K_B0_Nm_per_rad']:.2f}</td><td>{r['paper_bh_ratio']:.1f}</td>"
        f"<td>{fixed(r['bh_K_B1_Nm_per_rad'])}</td><td>{fixed(r['bh_K_B0_Nm_per_rad'])}</td>"
        f"<td>{fixed(r['bh_ratio'], 2)}</td>"
        f"<td>{fixed(r['fe_K_B1_Nm_per_rad'])}</td><td>{fixed(r['fe_K_B0_Nm_per_rad'])}</td>"
        f"<td>{fixed(r['fe_ratio'], 2)}</td></tr>"
        for r in rows
    ]
    return f"<table>{head}{''.join(body)}</table>"


def _differences_table(rows: list[dict]) -> str:
    head = (
        "<tr><th>design</th><th>bar-hinge vs exp. K_B(1) / K_B(0) / ratio</th>"
        "<th>shell FE vs exp.</th><th>bar-hinge tangent vs shell FE</th>"
        "<th>bar-hinge vs paper's bar-hinge</th><th>FE discretization error along the "
        "strips only (1) / (0)</th></tr>"
    )
    body = [
        f"<tr><td>{r['design']}</td>"
        f"<td>{pct(r['bh_vs_exp_K_B1'])} / {pct(r['bh_vs_exp_K_B0'])} / "
        f"{pct(r['bh_vs_exp_ratio'])}</td>"
        f"<td>{pct(r['fe_vs_exp_K_B1'])} / {pct(r['fe_vs_exp_K_B0'])} / "
        f"{pct(r['fe_vs_exp_ratio'])}</td>"
        f"<td>{pct(r['bh_vs_fe_K_B1'])} / {pct(r['bh_vs_fe_K_B0'])} / "
        f"{pct(r['bh_vs_fe_ratio'])}</td>"
        f"<td>{pct(r['bh_vs_paper_bh_K_B1'])} / {pct(r['bh_vs_paper_bh_K_B0'])}</td>"
        f"<td>{abs_pct(r['fe_K_B1_rel_discretization_error'])} / "
        f"{abs_pct(r['fe_K_B0_rel_discretization_error'])}</td></tr>"
        for r in rows
    ]
    return f"<table>{head}{''.join(body)}</table>"


def build(ctx: Context) -> Section:
    """The Table section; puts the raw model results into ``ctx.models``."""
    from ... import figures

    cfg = ctx.cfg
    study = table_study(ctx.cache, ctx.fe_levels, cfg.fe_strip_width_mm, ctx.step)
    ctx.models.update(study.models)
    rows = study.rows
    img = figures.moment_angle_figure(study.curves, ctx.fig_dir / "moment_angle.png")
    snaps = study.models["bar_hinge"]
    snap_img = figures.snap_figure(
        [
            {
                "label": label,
                "u_mm": snaps[label]["snap"]["u_mm"],
                "F_N": snaps[label]["snap"]["F_N"],
                "F_snap_N": snaps[label]["snap"]["F_snap_N"],
            }
            for label in (design_label(*k) for k in TABLE_DESIGNS)
        ],
        ctx.fig_dir / "snap_through.png",
    )
    nonlinear = any(
        r.get(f"fe_nl_K_B{s}_Nm_per_rad") is not None or r.get(f"fe_nl_K_B{s}_error")
        for r in rows
        for s in (1, 0)
    )
    failures = list(study.failures)
    converged, converged_html = _converged(study.fe_runs, failures) if nonlinear else ([], "")
    sec = Section(KEY, TITLE, failures=failures)
    sec.html += [
        "<p>K_B in N m/rad. Bar-hinge K_B: slope of the moment-angle curve over 0-5 mm "
        "(<code>docs/bend.md</code>); tangent and 5 mm secant are in <code>table.csv</code>. "
        f"{_fe_note(cfg)}</p>",
        _values_table(rows),
        "<h3>Relative differences</h3>",
        _differences_table(rows),
        *(
            [
                "<h3>Shell FE, linear and geometrically nonlinear (K_B over 0-5 mm)</h3>",
                "<p>K_B in N m/rad; the nonlinear FE values carry the along-strip "
                "correction only (one element across each half strip) and the error column "
                "is the along-strip error only (see the note above); the nonlinear FE run "
                "time includes the linear mesh sequence its correction comes from.</p>",
                _nonlinear_table(rows),
                "<h3>Shell FE, nonlinear, mesh-converged (the stored mesh study)</h3>",
                "<p>K_B in N m/rad. The converged nonlinear FE K_B and its discretization "
                "error estimate, across the strips included, from the mesh study of "
                "<code>docs/shell_fe.md</code> (up to 1.8M DOFs; stored in "
                "<code>comparison/data/kresling_nl_study/</code>, not rerun by the "
                "report: <code>benchmarks/bench_shell_kresling_nl.py study</code>). A value "
                "is shown only where the study's coarse-mesh linear and nonlinear K_B equal "
                "this report's own coarse-mesh runs to "
                f"{SAME_RUN_RTOL:.0e} (last column), i.e. the study was made with the model "
                "and mesh this report runs.</p>",
                converged_html,
            ]
            if nonlinear
            else []
        ),
        "<h3>Moment against bending angle (paper Fig. 4a)</h3>",
        "<p>Solid: bar-hinge (nonlinear). Dashed: shell FE, linear (the tangent). "
        "Dash-dot with markers: shell FE, geometrically nonlinear (full report only). "
        "Dotted with band: the experimental slope, mean &plusmn; standard deviation (the "
        "paper gives slopes, not the curves).</p>",
        f'<img src="{img}" alt="moment-angle curves">',
        "<h3>Axial snap-through (bar-hinge)</h3>",
        f'<img src="{snap_img}" alt="snap-through paths">',
        html_table(
            [
                {"design": r["design"], "F_snap [N]": r["F_snap_N"], "bistable": r["bistable"]}
                for r in rows
            ]
        ),
    ]
    sec.data = {"rows": rows, "fe_runs": study.fe_runs, "converged_nonlinear": converged}
    sec.tables["table"] = rows
    return sec
