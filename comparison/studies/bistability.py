"""Prestress and bistability in the bar-hinge model (docs/bistability.md).

Two questions, both on the four Table designs (R = 30 mm, two modules for the bends, one
for the snap-through):

* **Prestress** (:func:`prestress_table`): ``K_B(0)`` of a module whose creases are at rest
  at state (1) (``rest_fold = 0``) or part way (``rest_fold > 0``), held at ``L_(0)``, against
  the stress-free state (0) (today's model) and the experiment.
* **Bistability** (:func:`bistability_point`, :func:`bistability_grid`): for each
  parameter set (mountain crease factor, mountain bar factor, rest fold) the bar-hinge
  Table (``K_B`` at both states) and the snap-through path (its smallest force after the
  peak: negative means the module rests at state (0), bistable).  Two readings of the
  model are evaluated at every point:

  - *consistent*: one rest configuration for every test; the bends at both states are
    held at the state's length (:func:`bar_hinge.prestress.prestressed_bend`) and the
    snap-through starts from the relaxed state (1);
  - *per-state stress-free* (today's Table): each bend stress-free at its own state
    (:func:`bar_hinge.bend.three_point_bend`), only the snap-through uses the rest fold.

Rows are JSON-ready dicts; every key names its unit.  A case that fails is a row with its
error, never an exception.  ``python -m comparison.studies.bistability`` runs the grid of
``docs/bistability.md`` and prints its tables.
"""

from __future__ import annotations

import itertools
import json
import sys
import time
from collections.abc import Iterable, Sequence

import numpy as np

from bar_hinge.bend import three_point_bend
from bar_hinge.design import PAPER_TABLE, TABLE_DESIGNS, KreslingDesign
from bar_hinge.kresling import KreslingStiffness
from bar_hinge.prestress import prestressed_bend, prestressed_snap
from bar_hinge.solvers import ConvergenceError

__all__ = [
    "DECADE_GRID",
    "GRID",
    "TABLE_TOLERANCE",
    "bistability_grid",
    "bistability_point",
    "markdown_tables",
    "prestress_table",
    "summarize",
]

#: The grid of docs/bistability.md: mountain crease factor, mountain bar factor, rest fold.
#: The mountain bar factor is narrow because K_B(1) is nearly proportional to it (a decade
#: scan, :data:`DECADE_GRID`, puts it 90% low at 1e2 and 8 times high at 1e4).
GRID = {
    "mountain_factor": (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0),
    "mountain_bar_factor": (900.0, 1000.0, 1100.0),
    "rest_fold": (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0),
}

#: The decade scan of the mountain bar factor (docs/bistability.md).
DECADE_GRID = {
    "mountain_factor": (0.0, 0.5),
    "mountain_bar_factor": (1e2, 1e3, 1e4, 1e5),
    "rest_fold": GRID["rest_fold"],
}

#: Largest relative difference from the paper's bar-hinge K_B (each of the 8) that counts
#: as reproducing the Table.
TABLE_TOLERANCE = 0.10

_ERRORS = (ConvergenceError, ValueError, np.linalg.LinAlgError)


def _design(key: tuple[int, float, float]) -> KreslingDesign:
    N, lam, L0_mm = key
    return KreslingDesign.from_mm(N, 30.0, L0_mm, lam)


def _label(key: tuple[int, float, float]) -> str:
    return f"({key[0]}, {key[1]:g}, {key[2]:g})"


def prestress_table(
    rest_folds: Sequence[float] = (0.0, 0.5),
    stiffness: KreslingStiffness | None = None,
    designs: Iterable[tuple[int, float, float]] = TABLE_DESIGNS,
) -> list[dict]:
    """K_B(0) prestressed (held at L_(0)) against stress-free and the experiment.

    One row per design: the stress-free K_B(0) with the roller free (today's Table) and
    held (``axial="fixed"``), the prestressed K_B(0) for each rest fold (4 steps, with
    its relative change at 16 steps, ``step_dependence``; None and an ``error_16_steps``
    when the 16-step path fails), the experiment and the paper's bar-hinge value
    [N m/rad], and the equilibrium residual of each held state [N].
    """
    rows = []
    for key in designs:
        d = _design(key)
        exp, sd = PAPER_TABLE[key]["exp0"]
        row = {
            "design": _label(key),
            "K_B0_exp_Nm_per_rad": exp,
            "K_B0_exp_sd_Nm_per_rad": sd,
            "K_B0_paper_bh_Nm_per_rad": PAPER_TABLE[key]["bh"][1],
        }
        t0 = time.perf_counter()
        row["K_B0_stress_free_Nm_per_rad"] = three_point_bend(d, 0, stiffness=stiffness).K_B
        row["K_B0_stress_free_held_Nm_per_rad"] = three_point_bend(
            d, 0, stiffness=stiffness, axial="fixed"
        ).K_B
        for s in rest_folds:
            tag = f"rest_fold_{s:g}"
            try:
                r, held = prestressed_bend(d, 0, s, stiffness=stiffness)
            except _ERRORS as exc:
                row[f"K_B0_{tag}_Nm_per_rad"] = None
                row[f"error_{tag}"] = str(exc)
                continue
            row[f"K_B0_{tag}_Nm_per_rad"] = r.K_B
            row[f"K_B0_tangent_{tag}_Nm_per_rad"] = r.K_B_tangent
            row[f"K_B0_secant_{tag}_Nm_per_rad"] = r.K_B_secant
            # the same bend with 16 steps: a different K_B means the path is close to a
            # limit point (or jumps between branches) and the 4-step K_B is not converged
            try:
                r16, _ = prestressed_bend(d, 0, s, stiffness=stiffness, n_steps=16)
                row[f"step_dependence_{tag}"] = abs(r16.K_B / r.K_B - 1)
            except _ERRORS as exc:
                row[f"step_dependence_{tag}"] = None
                row[f"error_16_steps_{tag}"] = str(exc)
            row[f"residual_{tag}_N"] = held.residual
            row[f"axial_force_{tag}_N"] = _held_axial_force(held)
        row["time_s"] = time.perf_counter() - t0
        rows.append(row)
    return rows


def _held_axial_force(held) -> float:
    """Compressive force the fixture applies to hold the assembly at its length [N]."""
    a = held.assembly
    c1 = 3 * int(a.ring_centres[a.n_rings - 1]) + 2
    return float(-held.reactions[c1])  # the reaction on the structure pulls: compression


def bistability_point(mountain_factor: float, mountain_bar_factor: float, rest_fold: float) -> dict:
    """The Table and the snap-through of the four designs at one parameter set.

    Returns one row: per design ``K_B`` at both states (consistent model and per-state
    stress-free), the snap-through peak and smallest force after it [N]; then the largest
    relative K_B difference from the paper's bar-hinge column for each model and the
    number of bistable designs.
    """
    stiffness = KreslingStiffness(
        mountain_factor=mountain_factor, mountain_bar_factor=mountain_bar_factor
    )
    row: dict = {
        "mountain_factor": mountain_factor,
        "mountain_bar_factor": mountain_bar_factor,
        "rest_fold": rest_fold,
    }
    t0 = time.perf_counter()
    err_c, err_s, n_bistable, errors = [], [], 0, []
    for key in TABLE_DESIGNS:
        d, tag = _design(key), f"{key[0]}_{key[1]:g}_{key[2]:g}"
        paper = PAPER_TABLE[key]["bh"]
        for state in (1, 0):
            try:
                kb = prestressed_bend(d, state, rest_fold, stiffness=stiffness)[0].K_B
                err_c.append(abs(kb / paper[1 - state] - 1))
            except _ERRORS as exc:
                kb = None
                errors.append(f"{tag} bend ({state}): {exc}")
            row[f"K_B{state}_{tag}_Nm_per_rad"] = kb
            kb_sf = three_point_bend(d, state, stiffness=stiffness).K_B
            row[f"K_B{state}_stress_free_{tag}_Nm_per_rad"] = kb_sf
            err_s.append(abs(kb_sf / paper[1 - state] - 1))
        try:
            snap = prestressed_snap(d, rest_fold, stiffness=stiffness)
            row[f"F_snap_{tag}_N"] = snap.F_snap
            row[f"F_min_{tag}_N"] = snap.F_min
            row[f"u_relaxed_{tag}_mm"] = float(snap.u[0] * 1e3)
            n_bistable += int(snap.F_min < 0)
        except _ERRORS as exc:
            row[f"F_snap_{tag}_N"] = row[f"F_min_{tag}_N"] = None
            errors.append(f"{tag} snap: {exc}")
    complete = len(err_c) == 2 * len(TABLE_DESIGNS)
    row["max_K_B_error_consistent"] = max(err_c) if complete else None
    row["max_K_B_error_stress_free"] = max(err_s)
    row["n_bistable"] = n_bistable
    row["bistable_8_0.8_30"] = bool((row["F_min_8_0.8_30_N"] or 0.0) < 0)
    row["errors"] = errors
    row["time_s"] = time.perf_counter() - t0
    return row


def bistability_grid(grid: dict | None = None, progress=None) -> list[dict]:
    """:func:`bistability_point` over the product of ``grid`` (default :data:`GRID`)."""
    grid = GRID if grid is None else grid
    rows = []
    for mf, mbf, s in itertools.product(
        grid["mountain_factor"], grid["mountain_bar_factor"], grid["rest_fold"]
    ):
        rows.append(bistability_point(mf, mbf, s))
        if progress is not None:
            progress(rows[-1])
    return rows


def summarize(rows: Sequence[dict], tolerance: float = TABLE_TOLERANCE) -> dict:
    """Which grid points reproduce the Table within ``tolerance`` and keep all four bistable.

    Returns, for each model reading, the points meeting both, the Table alone, and
    bistability alone, and the best Table error among the all-bistable points.
    """
    out = {"tolerance": tolerance, "n_points": len(rows)}
    for model, key in (
        ("consistent", "max_K_B_error_consistent"),
        ("stress_free", "max_K_B_error_stress_free"),
    ):
        ok_table = [r for r in rows if r[key] is not None and r[key] <= tolerance]
        ok_bist = [r for r in rows if r["n_bistable"] == len(TABLE_DESIGNS)]
        both = [r for r in ok_table if r["n_bistable"] == len(TABLE_DESIGNS)]
        best = min((r for r in ok_bist if r[key] is not None), key=lambda r: r[key], default=None)
        out[model] = {
            "table_and_bistable": [_point(r) for r in both],
            "n_table": len(ok_table),
            "n_all_bistable": len(ok_bist),
            "best_all_bistable": None if best is None else _point(best) | {"error": best[key]},
        }
    return out


def markdown_tables(rows: Sequence[dict], tolerance: float = TABLE_TOLERANCE) -> str:
    """The grid as markdown: for each model reading and mountain bar factor, a table of
    ``max |K_B error| [%] / bistable designs`` over mountain factor (rows) and rest fold
    (columns); bold where the Table is within ``tolerance`` and all four are bistable; a
    dash where a bend failed (an unstable held state)."""
    mfs = sorted({r["mountain_factor"] for r in rows})
    mbfs = sorted({r["mountain_bar_factor"] for r in rows})
    folds = sorted({r["rest_fold"] for r in rows})
    index = {(r["mountain_factor"], r["mountain_bar_factor"], r["rest_fold"]): r for r in rows}
    out = []
    for model in ("consistent", "stress_free"):
        for mbf in mbfs:
            out += [
                f"{model}, mountain_bar_factor {mbf:g}:",
                "",
                "| mountain_factor | " + " | ".join(f"s = {s:g}" for s in folds) + " |",
                "|---|" + "---|" * len(folds),
            ]
            for mf in mfs:
                cells = []
                for s in folds:
                    r = index.get((mf, mbf, s))
                    if r is None:
                        cells.append("")
                        continue
                    e = r[f"max_K_B_error_{model}"]
                    text = f"{'-' if e is None else f'{100 * e:.0f}%'} / {r['n_bistable']}"
                    good = e is not None and e <= tolerance and r["n_bistable"] == 4
                    cells.append(f"**{text}**" if good else text)
                out.append(f"| {mf:g} | " + " | ".join(cells) + " |")
            out.append("")
    return "\n".join(out)


def _point(r: dict) -> dict:
    return {k: r[k] for k in ("mountain_factor", "mountain_bar_factor", "rest_fold")}


def main(argv: Sequence[str] | None = None) -> int:
    """Run :data:`GRID` (``--decade``: :data:`DECADE_GRID`) and write the rows as JSON lines
    to the file named in ``argv`` (default standard output)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    grid = GRID
    if "--decade" in argv:
        argv.remove("--decade")
        grid = DECADE_GRID
    out = open(argv[0], "w") if argv else sys.stdout  # noqa: SIM115 - closed below
    try:

        def progress(row: dict) -> None:
            out.write(json.dumps(row) + "\n")
            out.flush()

        bistability_grid(grid, progress=progress)
    finally:
        if argv:
            out.close()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
