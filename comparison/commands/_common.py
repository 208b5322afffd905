"""Shared argument helpers of the subcommands (lengths in mm on the command line)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any


def add_design_args(p: argparse.ArgumentParser, R_default: float = 30.0) -> None:
    """``--N --lam --L0 --R`` (lengths in mm)."""
    p.add_argument("--N", type=int, required=True, help="number of polygon sides (>= 3)")
    p.add_argument("--lam", type=float, required=True, help="angle ratio lambda, in (0.5, 1)")
    p.add_argument("--L0", type=float, required=True, help="contracted cell length L_(0) [mm]")
    p.add_argument("--R", type=float, default=R_default,
                   help=f"polygon radius [mm] (default {R_default})")


def design_from_args(args: argparse.Namespace):
    from bar_hinge.design import KreslingDesign

    return KreslingDesign.from_mm(args.N, args.R, args.L0, args.lam)


def finite_json(value: Any) -> Any:
    """Replace non-finite floats by None so that the output is strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_json(v) for v in value]
    return value


def print_json(payload: dict) -> None:
    json.dump(finite_json(payload), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
