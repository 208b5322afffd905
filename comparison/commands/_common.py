"""Shared argument helpers of the subcommands (lengths in mm on the command line)."""

from __future__ import annotations

import argparse
import json
import math
import sys

from ..limits import (  # noqa: F401 (re-exported for the commands)
    L0_RANGE_MM,
    LIMITS,
    MAX_LENGTH_MM,
    R_RANGE_MM,
    STIFFNESS_RANGES,
    check_count,
    check_design_mm,
    check_rest_fold,
)


def add_design_args(p: argparse.ArgumentParser, R_default: float = 30.0) -> None:
    """``--N --lam --L0 --R`` (lengths in mm)."""
    p.add_argument("--N", type=int, required=True, help="number of polygon sides (>= 3)")
    p.add_argument("--lam", type=float, required=True, help="angle ratio lambda, in (0.5, 1)")
    p.add_argument("--L0", type=float, required=True, help="contracted cell length L_(0) [mm]")
    p.add_argument(
        "--R", type=float, default=R_default, help=f"polygon radius [mm] (default {R_default})"
    )


def add_force_arg(p: argparse.ArgumentParser, what: str = "an existing output file") -> None:
    """``--force``: replace ``what`` even without kresling's mark (docs/report_reliability.md)."""
    p.add_argument(
        "--force",
        action="store_true",
        help=f"replace {what} that kresling did not write (without it only a file that "
        "carries kresling's mark is replaced)",
    )


def check_time_series_output(path: str, option: str, force: bool = False) -> None:
    """A ``.pvd`` time series (``bend``/``snap --vtk``): ``<stem>_steps`` no file, and none
    of its step files a file kresling did not write (unless ``force``); one-line
    ``ValueError`` naming ``option``."""
    from comparison._io import check_replaceable_files
    from meshes.writers import check_time_series_path, series_step_files

    check_time_series_path(path, option)
    check_replaceable_files(series_step_files(path), option, force)


def design_from_args(args: argparse.Namespace):
    from bar_hinge.design import KreslingDesign

    check_design_mm(args.N, args.R, args.L0, args.lam)
    return KreslingDesign.from_mm(args.N, args.R, args.L0, args.lam)


def print_json(payload: dict) -> None:
    """Print strict JSON: a non-finite number becomes null with a ``<key>_note`` beside it."""
    from ..payloads import strict_json

    json.dump(strict_json(payload), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def add_stiffness_args(p: argparse.ArgumentParser) -> None:
    """Overrides of the paper's stiffness categories (Section 3.1)."""
    g = p.add_argument_group("bar-hinge stiffness (paper Section 3.1 defaults)")
    g.add_argument(
        "--kf",
        type=float,
        default=0.047,
        help="crease stiffness per unit length k_c^f [N/rad] (default 0.047)",
    )
    g.add_argument(
        "--polygon-factor",
        type=float,
        default=10.0,
        help="end/middle polygon bending stiffness over k_c^f (default 10)",
    )
    g.add_argument(
        "--mountain-factor",
        type=float,
        default=0.0,
        help="mountain crease stiffness over k_c^f (default 0: open slits)",
    )
    g.add_argument(
        "--bar-factor", type=float, default=1e5, help="bar axial rigidity over k_c^f (default 1e5)"
    )
    g.add_argument(
        "--mountain-bar-factor",
        type=float,
        default=1e3,
        help="mountain bar axial rigidity over k_c^f (default 1e3)",
    )


def check_stiffness_args(args: argparse.Namespace) -> None:
    """Refuse stiffness options outside :data:`STIFFNESS_RANGES`, naming the option."""
    for option, (lo, hi) in STIFFNESS_RANGES.items():
        value = getattr(args, option.lstrip("-").replace("-", "_"))
        if not (math.isfinite(value) and lo <= value <= hi):
            unit = " N/rad" if option == "--kf" else ""
            raise ValueError(f"{option} must be in [{lo:g}, {hi:g}]{unit}, got {value}")


def stiffness_from_args(args: argparse.Namespace):
    from bar_hinge.kresling import KreslingStiffness

    check_stiffness_args(args)
    return KreslingStiffness(
        crease=args.kf,
        polygon_factor=args.polygon_factor,
        mountain_factor=args.mountain_factor,
        bar_factor=args.bar_factor,
        mountain_bar_factor=args.mountain_bar_factor,
    )


def positive_mm(name: str, value: float, upper: float = MAX_LENGTH_MM) -> float:
    """Check a length given in mm on the command line (in (0, upper]) and return it in m."""
    if not (isinstance(value, int | float) and math.isfinite(value) and 0 < value <= upper):
        raise ValueError(f"{name} must be in (0, {upper:g}] mm, got {value}")
    return value * 1e-3


def add_rest_fold_arg(p: argparse.ArgumentParser) -> None:
    """``--rest-fold``: prestressed bar-hinge model (:mod:`bar_hinge.prestress`)."""
    p.add_argument(
        "--rest-fold",
        type=float,
        default=None,
        help="bar-hinge: the creases at rest at this point of the fold, in [0, 1] (0 state "
        "(1), 1 state (0)); the module is held at its length (prestressed). Default: every "
        "state stress-free",
    )
