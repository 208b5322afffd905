"""``kresling sweep``: the parametric study (paper Section 3.2), parallel and resumable."""

from __future__ import annotations

import argparse
import sys

from ._common import add_stiffness_args, positive_mm, stiffness_from_args

NAME = "sweep"
HELP = ("bar-hinge parametric study over (N, lam, L0): K_B at both states, their ratio, "
        "snap-through force; one CSV row per design, resumable")


def add_grid_args(p: argparse.ArgumentParser) -> None:
    """``--N --lam --L0 --R`` as grid axes (defaults: the paper's grid)."""
    from comparison.sweep import PAPER_GRID

    p.add_argument("--N", default=PAPER_GRID["N"],
                   help="polygon sides: list a,b,c or start:stop:count "
                        f"(default {PAPER_GRID['N']})")
    p.add_argument("--lam", default=PAPER_GRID["lam"],
                   help="angle ratios: list or start:stop:count, both ends included "
                        f"(default {PAPER_GRID['lam']})")
    p.add_argument("--L0", default=PAPER_GRID["L0"],
                   help=f"contracted lengths L_(0) [mm] (default {PAPER_GRID['L0']})")
    p.add_argument("--R", type=float, default=PAPER_GRID["R_mm"],
                   help=f"polygon radius [mm] (default {PAPER_GRID['R_mm']:g})")


def add_config_args(p: argparse.ArgumentParser) -> None:
    """The settings recorded in the sweep file (a resume must use the same)."""
    from comparison.sweep import DEFAULT_BEND_STEPS, DEFAULT_SNAP_STEPS

    g = p.add_argument_group("model settings (recorded in the file; a resume must match)")
    g.add_argument("--bend-steps", type=int, default=DEFAULT_BEND_STEPS,
                   help=f"displacement steps per bend (>= 2, default {DEFAULT_BEND_STEPS})")
    g.add_argument("--snap-steps", type=int, default=DEFAULT_SNAP_STEPS,
                   help=f"target snap-through path steps (>= 4, default {DEFAULT_SNAP_STEPS})")
    g.add_argument("--y-max", type=float, default=5.0,
                   help="final mid-span deflection of the bend [mm] (default 5)")
    add_stiffness_args(p)


def add_run_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("execution")
    g.add_argument("--workers", type=int, default=None,
                   help="worker processes (default: all CPUs; 1 runs in this process)")
    g.add_argument("--mpi", action="store_true",
                   help="distribute with mpi4py.futures; run under mpiexec -n K (K >= 2): "
                        "rank 0 writes, ranks 1..K-1 compute")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_args(p: argparse.ArgumentParser) -> None:
    add_grid_args(p)
    p.add_argument("--out", required=True,
                   help="CSV file; an existing file of the same settings is resumed")
    add_config_args(p)
    add_run_args(p)
    p.add_argument("--plot", metavar="DIR", default=None,
                   help="also write the figures (Figs. 4b, 4c, 5) into DIR")


def points_from_args(args: argparse.Namespace):
    from comparison.sweep import grid_points, parse_values

    return grid_points(parse_values(args.N, "--N", integer=True),
                       parse_values(args.lam, "--lam"), parse_values(args.L0, "--L0"))


def config_from_args(args: argparse.Namespace):
    from comparison.sweep import SweepConfig

    return SweepConfig(R=positive_mm("--R", args.R), bend_steps=args.bend_steps,
                       snap_steps=args.snap_steps, y_max=positive_mm("--y-max", args.y_max),
                       stiffness=stiffness_from_args(args))


def check_run_args(args: argparse.Namespace) -> None:
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if args.bend_steps < 2:
        raise ValueError(f"--bend-steps must be >= 2, got {args.bend_steps}")
    if args.snap_steps < 4:
        raise ValueError(f"--snap-steps must be >= 4, got {args.snap_steps}")


def execute(args: argparse.Namespace, out):
    """Run the sweep of the arguments; None on MPI worker ranks."""
    from comparison.sweep import run_sweep

    check_run_args(args)
    points = points_from_args(args)
    config = config_from_args(args)
    return run_sweep(points, out, config, workers=args.workers, mpi=args.mpi,
                     progress=not args.no_progress)


def run(args: argparse.Namespace) -> int:
    result = execute(args, args.out)
    if result is None:  # MPI worker rank
        return 0
    ok = len(result.rows) - result.errors
    print(f"sweep: {len(result.rows)} designs in {result.path} ({result.computed} computed, "
          f"{result.skipped} already there), {ok} ok, {result.errors} errors, "
          f"{result.wall_time:.1f} s")
    for row in result.rows:
        if row["status"] != "ok":
            print(f"  error at N={row['N']}, lam={row['lam']:g}, L0={row['L0_mm']:g} mm: "
                  f"{row['error']}", file=sys.stderr)
            break
    if args.plot:
        from comparison.sweep_figures import sweep_figures

        for path in sweep_figures(result.rows, args.plot):
            print(f"  figure {path}")
    return 0
