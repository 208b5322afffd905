"""Section 9, the axial snap-through: shell FE beside bar-hinge
(:func:`shell_fe.kresling.snap.kresling_snap_fe`, :func:`bar_hinge.snap.axial_snap_through`;
``docs/shell_fe_snap.md``).

Full report with FE.  The bar-hinge paths are computed; the whole FE paths (0.3-11
minutes each serial on the graded h = 48 mm mesh, 10 minutes on two ranks on the fine
mesh of (8, 0.8, 30)) are the stored ones of :mod:`comparison.studies.fe_snap_paths`,
each shown only where the report's own short FE run of its scene (the displacement phase
and one arc-length step) equals the stored path's first states.  ``kresling report --with
fe-snap`` computes the whole FE paths instead (cached).  A stored file that fails its
schema check (:mod:`comparison.data.schema`) fails the item "stored FE snap paths" (listed
with its reason among the report's failed items); the bar-hinge part is still shown.
"""

from __future__ import annotations

from ..._failures import is_item_failure, reason
from ..config import ReportConfig
from ..context import Context, Section
from ..page import html_table

KEY = "snap"
TITLE = "9. Axial snap-through: shell FE beside bar-hinge"

#: The designs (N, lam, L0 mm) of the section; R = 30 mm.
DESIGNS = ((8, 0.8, 30.0), (10, 0.9, 15.0), (8, 0.8, 15.0), (4, 0.7, 30.0))
#: The FE mesh: h = 48 mm, strip_along = 24 mm, graded to the ring vertices (the mesh of
#: the stored whole paths; not mesh-converged: for (8, 0.8, 30) its F_snap is 6.1 %
#: above 3.650 N, the value of a finer mesh with a mesh error estimate of 1.1 %,
#: ``docs/shell_fe_snap.md``, "F_snap of (8, 0.8, 30): mesh study and error estimate" and
#: "Stored paths and results").
FE_H_MM = 48.0
#: The stored-path meshes the section shows (``fe_snap_paths.stored_paths`` labels) and
#: their names in the tables: the graded h = 48 mm mesh of every design, and for
#: (8, 0.8, 30) the mesh of the F_snap study with a mesh error estimate of 1.1 %
#: (crease bands 16 mm along with two elements across each half strip, strip ends of
#: 0.5 mm; 142509 DOFs, ``docs/shell_fe_snap.md``, "F_snap of (8, 0.8, 30): mesh study
#: and error estimate" and "Stored paths and results", "The fine path of (8, 0.8, 30)").
FE_MESHES = (("h48g", "graded h 48 mm"), ("h48g_a4_e0.5_s16_es0.5", "fine (F_snap 1.1 %)"))


def n_steps(cfg: ReportConfig) -> int:
    """Progress items: the bar-hinge paths and one FE run per design and mesh."""
    return 1 + len(DESIGNS) * len(FE_MESHES) if (cfg.fe and not cfg.quick) else 0


def _bar_hinge() -> list[dict]:
    from bar_hinge.design import KreslingDesign
    from bar_hinge.snap import axial_snap_through

    rows = []
    for N, lam, L0 in DESIGNS:
        r = axial_snap_through(KreslingDesign.from_mm(N, 30.0, L0, lam))
        rows.append(
            {
                "N": N,
                "lam": lam,
                "L0_mm": L0,
                "stroke_mm": r.stroke * 1e3,
                "F_snap_N": r.F_snap,
                "u_snap_mm": r.u_snap * 1e3,
                "F_min_N": r.F_min,
                "bistable": r.bistable,
                "u_state0_mm": _state0(r.u * 1e3, r.force),
                "u_mm": (r.u * 1e3).tolist(),
                "F_N": r.force.tolist(),
                "runtime_s": r.runtime,
            }
        )
    return rows


def _state0(u_mm, F_N) -> float | None:
    """Where the force, negative after the peak, is 0 again (the FE's rule) [mm]."""
    from shell_fe.kresling.snap import snap_summary

    return snap_summary(u_mm, F_N)[4]


def _fe_payload(design, stored: dict, whole: bool) -> dict:
    from comparison.payloads import fe_snap_payload
    from comparison.studies.fe_snap_paths import prefix_run, whole_path_kwargs
    from shell_fe.kresling.snap import kresling_snap_fe

    r = (
        kresling_snap_fe(design, **whole_path_kwargs(stored))
        if whole
        else prefix_run(design, stored)
    )
    return fe_snap_payload(r)


def _curve_rows(label: str, mesh_name: str, shown: dict, b: dict) -> list[dict]:
    """The FE force along a shown path with the bar-hinge force at the same shortening
    (``None`` past the bar-hinge stroke)."""
    import numpy as np

    return [
        {
            "design": label,
            "mesh": mesh_name,
            "u_mm": u,
            "F_shell_fe_N": f,
            "F_bar_hinge_N": float(np.interp(u, b["u_mm"], b["F_N"]))
            if u <= b["u_mm"][-1]
            else None,
            "negative_pivots_fe": n,
        }
        for u, f, n in zip(shown["u_mm"], shown["F_N"], shown["negative_pivots"], strict=True)
    ]


#: The item of the section that reads the stored FE paths (in the failed items' list).
STORED_ITEM = "stored FE snap paths"


def _stored_paths(read, failures: list[dict]) -> dict:
    """The stored FE paths (``read()``: ``fe_snap_paths.stored_paths``).  Where a stored
    file cannot be read (refused by its schema check: a one-line ``ValueError`` naming the
    file) this item fails alone: listed in ``failures`` as :data:`STORED_ITEM` with its
    reason, and no stored path is shown (the bar-hinge part of the section is)."""
    try:
        return read()
    except Exception as exc:
        if not is_item_failure(exc):
            raise
        failures.append({"item": STORED_ITEM, "reason": reason(exc)})
        return {}


def build(ctx: Context) -> Section | None:
    """The snap section (``None`` without the FE or in the quick report)."""
    from bar_hinge.design import KreslingDesign
    from comparison import figures
    from comparison.studies.fe_snap_paths import (
        MESH_KEYS,
        SCENE_KEYS,
        applies,
        drilling,
        stored_paths,
        summary_row,
    )

    cfg = ctx.cfg
    if not cfg.fe or cfg.quick:
        return None
    whole = cfg.runs("fe-snap")
    bh = ctx.cache.get({"what": "snap_bar_hinge", "designs": DESIGNS}, _bar_hinge)
    ctx.step("bar-hinge snap")
    failures = []
    stored = _stored_paths(stored_paths, failures)
    missing = "not read: a stored file failed its check" if failures else "none"
    summary, checks, panels, curves = [], [], [], []
    for (N, lam, L0), b in zip(DESIGNS, bh, strict=True):
        label = f"({N}, {lam:g}, {L0:g})"
        summary.append(
            {
                "design": label,
                "model": "bar-hinge",
                "F_snap_N": b["F_snap_N"],
                "u_snap_mm": b["u_snap_mm"],
                "F_min_N": b["F_min_N"],
                "bistable": b["bistable"],
                "u_state0_mm": b["u_state0_mm"],
                "stroke_mm": b["stroke_mm"],
                "complete": True,
            }
        )
        panel = {"label": label, "bar_hinge": b, "stroke_mm": b["stroke_mm"], "shell_fe": []}
        panels.append(panel)
        for mesh, mesh_name in FE_MESHES:
            s = stored.get((N, lam, L0, mesh))
            if s is None:
                if mesh == FE_MESHES[0][0]:
                    checks.append({"design": label, "mesh": mesh_name,
                                   "stored FE path": missing, "shown": False})  # fmt: skip
                ctx.step(f"FE snap {label}, {mesh_name}: no stored path")
                continue
            design = KreslingDesign.from_mm(N, 30.0, L0, lam)
            key = {
                "what": "snap_fe_whole" if whole else "snap_fe_prefix",
                "design": (N, lam, L0),
                "mesh": mesh,
                "scene": {k: s.get(k) for k in (*SCENE_KEYS, *MESH_KEYS, "strip_along_mm")},
                "drilling": drilling(s),
            }
            run = ctx.cache.get(key, lambda d=design, s=s: _fe_payload(d, s, whole))
            ctx.step(f"FE snap {label}, {mesh_name}")
            shown = run if whole else s
            chk = applies(s, run["u_mm"], run["F_N"])
            ok = whole or chk["applies"]
            checks.append(
                {
                    "design": label,
                    "mesh": mesh_name,
                    "stored FE path": "computed now (--with fe-snap)" if whole else "stored",
                    "states compared": chk["states"],
                    "largest rel. difference": chk["max_rel_diff"],
                    "shown": ok,
                    "check run time [s]": run["runtime_s"],
                }
            )
            if not ok:
                continue
            row = summary_row(shown)
            summary.append({"design": label, **row, "mesh": mesh_name,
                            "stroke_mm": shown["stroke_mm"]})  # fmt: skip
            panel["shell_fe"].append({**shown, "mesh": mesh_name})
            curves += _curve_rows(label, mesh_name, shown, b)
    img = figures.fe_snap_figure(panels, ctx.fig_dir / "snap_fe_bar_hinge.png")
    sec = Section(KEY, TITLE, failures=failures)
    sec.html += [
        "<p>Axial compression of one module from state (1), R = 30 mm: bottom polygon "
        "clamped, top polygon held in x and y and moved axially. Bar-hinge: modified "
        "generalized displacement control to the stroke L<sub>(1)</sub> - "
        "L<sub>(0)</sub>. Shell FE: the geometrically nonlinear shell with the "
        "bar-consistent sections, displacement control then the displacement-controlled "
        f"arc length on the mesh of h = {FE_H_MM:g} mm graded to the ring vertices (every "
        "design) and, for (8, 0.8, 30), on the fine mesh of the F_snap study; where the followed "
        "branch loses stability the module moves, at that shortening, to the stable state "
        "an energy descent finds (branch switching: a jump of the force at fixed "
        "shortening). F_min &lt; 0: bistable; u_state0: where the force is 0 again "
        "(the stable state (0)). The drilling penalty's length is each triangle's "
        "smallest height (with the cell diameter the long crease-band elements let the "
        "valley folds soften with every refinement across them). The graded h = 48 mm "
        "values are not mesh-converged: for (8, 0.8, 30) F_snap there is 6.1 % above "
        "3.650 N, the value of the fine mesh (crease bands 16 mm along, two elements "
        "across each half strip, refined strip ends; mesh error estimate of F_snap "
        "1.1 %), so the graded h = 48 mm F_snap values are upper bounds. F_min and "
        "u_state0 have no error estimate: the jumps after the snap reach one of several "
        "nearly equal stable states, which depends on the mesh "
        '(<code>docs/shell_fe_snap.md</code>, "The drilling length of the snap", '
        '"F_snap of (8, 0.8, 30): mesh study and error estimate" and "Known limits").</p>',
        html_table(summary),
        f'<img src="{img}" alt="force against shortening, shell FE and bar-hinge">',
        "<h3>Stored FE paths: the check that they apply</h3>",
        "<p>The whole FE paths take minutes each; they are the stored ones "
        "(<code>comparison/data/kresling_snap/</code>), shown where this report's own "
        "run of their first states (the displacement phase and one arc-length step on "
        "the same mesh) equals them to 1e-6.</p>",
        html_table(checks),
        "<h3>Shell FE force along the path, bar-hinge at the same shortening</h3>",
        html_table(curves),
    ]
    sec.tables["snap_summary"] = summary
    sec.tables["snap_fe_checks"] = checks
    sec.tables["snap_fe_curve"] = curves
    sec.data = {"bar_hinge": bh, "shell_fe_checks": checks}
    return sec
