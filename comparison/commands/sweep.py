"""``kresling sweep``: the parametric study (paper Section 3.2), parallel and resumable."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ._common import add_force_arg, print_json
from ._grid_args import add_config_args, add_grid_args, add_run_args
from ._sweep_run import execute, report_run_failure

NAME = "sweep"
HELP = (
    "bar-hinge parametric study over (N, lam, L0): K_B at both states, their ratio, "
    "snap-through force; one CSV row per design, resumable"
)


def add_args(p: argparse.ArgumentParser) -> None:
    add_grid_args(p)
    p.add_argument(
        "--out", required=True, help="CSV file; an existing file of the same settings is resumed"
    )
    add_config_args(p)
    add_run_args(p)
    p.add_argument(
        "--plot",
        metavar="DIR",
        default=None,
        help="also write the figures (Figs. 4b, 4c, 5) into DIR",
    )
    add_force_arg(p, "a figure of --plot")
    p.add_argument(
        "--json",
        action="store_true",
        help="print a JSON summary (strict JSON: null where a number is missing)",
    )


def _where(row: dict[str, Any]) -> str:
    return f"N={row['N']}, lam={row['lam']:g}, L0={row['L0_mm']:g} mm"


def check_some_ok(rows: list[dict[str, Any]]) -> None:
    """Refuse a sweep in which no design succeeded (one line: how many, the first error)."""
    if rows and all(r["status"] != "ok" for r in rows):
        first = rows[0]
        raise ValueError(
            f"every design of the sweep failed ({len(rows)} of {len(rows)}); "
            f"first error at {_where(first)}: {first['error']}"
        )


def summary_payload(result) -> dict[str, Any]:
    """The JSON contract of ``kresling sweep --json`` (strict JSON, no NaN/Infinity)."""
    failed = [r for r in result.rows if r["status"] != "ok"]
    return {
        "designs": len(result.rows),
        "computed": result.computed,
        "skipped": result.skipped,
        "ok": len(result.rows) - result.errors,
        "errors": result.errors,
        "wall_time_s": result.wall_time,
        "path": None if result.path is None else str(result.path),
        "first_error": None
        if not failed
        else {
            "N": failed[0]["N"],
            "lam": failed[0]["lam"],
            "L0_mm": failed[0]["L0_mm"],
            "error": failed[0]["error"],
        },
    }


def run(args: argparse.Namespace) -> int:
    from comparison.studies.sweep import WorkerDied

    try:
        result = execute(args, args.out)
    except (WorkerDied, OSError) as exc:  # not bad input, not a solver failure: exit 1
        return report_run_failure(exc)
    if result is None:  # MPI worker rank
        return 0
    check_some_ok(result.rows)
    if args.json:
        print_json(summary_payload(result))
    else:
        ok = len(result.rows) - result.errors
        print(
            f"sweep: {len(result.rows)} designs in {result.path} ({result.computed} "
            f"computed, {result.skipped} already there), {ok} ok, {result.errors} errors, "
            f"{result.wall_time:.1f} s"
        )
    for row in result.rows:
        if row["status"] != "ok":
            print(f"  error at {_where(row)}: {row['error']}", file=sys.stderr)
            break
    if args.plot:
        from comparison.sweep_figures import sweep_figures

        for path in sweep_figures(result.rows, args.plot):
            if not args.json:
                print(f"  figure {path}")
    return 0
