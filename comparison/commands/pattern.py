"""``kresling pattern``: the flat crease pattern of one cell as a true-scale SVG (mm)."""

from __future__ import annotations

import argparse
import math

from ._common import add_design_args, add_force_arg, design_from_args, print_json

#: Largest margin around the drawing [mm] (a cutting plotter's sheet is well below 1 m).
MAX_MARGIN_MM = 1000.0

NAME = "pattern"
HELP = "flat crease pattern of one Kresling cell for a cutting plotter (SVG, mm)"


def add_args(p: argparse.ArgumentParser) -> None:
    add_design_args(p)
    p.add_argument("--out", type=str, required=True, help="output file (.svg)")
    add_force_arg(p)
    p.add_argument("--margin", type=float, default=5.0, help="margin around the drawing [mm]")
    p.add_argument(
        "--polygon-pieces",
        type=int,
        default=2,
        help="number of separate end-polygon pieces to draw (0, 1 or 2)",
    )
    p.add_argument(
        "--chirality",
        type=int,
        default=1,
        help="+1 (valleys rising to the right, seen from outside) or -1 (mirrored)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    from meshes.pattern import write_pattern_svg

    design = design_from_args(args)
    if not str(args.out).lower().endswith(".svg"):
        raise ValueError(f"--out must end in .svg, got {args.out!r}")
    from comparison._io import check_output_file  # lazy: kresling --help stays light

    check_output_file(args.out, "--out", force=getattr(args, "force", False))
    if not (math.isfinite(args.margin) and 0 <= args.margin <= MAX_MARGIN_MM):
        raise ValueError(f"--margin must be in [0, {MAX_MARGIN_MM:g}] mm, got {args.margin}")
    if args.chirality not in (1, -1):
        raise ValueError(f"--chirality must be 1 or -1, got {args.chirality}")
    if args.polygon_pieces not in (0, 1, 2):
        raise ValueError(f"--polygon-pieces must be 0, 1 or 2, got {args.polygon_pieces}")
    pattern = write_pattern_svg(
        design,
        args.out,
        margin_mm=args.margin,
        polygon_pieces=args.polygon_pieces,
        chirality=args.chirality,
    )
    payload = {
        "out": args.out,
        "width_mm": pattern.width_mm,
        "height_mm": pattern.height_mm,
        "P_mm": design.P * 1e3,
        "V_mm": design.V * 1e3,
        "M_mm": design.M * 1e3,
        "layers": {name: len(lines) for name, lines in pattern.lines.items()},
    }
    if args.json:
        print_json(payload)
        return 0
    print(
        f"wrote {args.out} ({pattern.width_mm:.1f} mm x {pattern.height_mm:.1f} mm): "
        f"P = {payload['P_mm']:.3f} mm, V = {payload['V_mm']:.3f} mm, "
        f"M = {payload['M_mm']:.3f} mm"
    )
    return 0
