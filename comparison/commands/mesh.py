"""``kresling mesh``: a Gmsh surface mesh of Kresling modules with crease strips."""

from __future__ import annotations

import argparse
import math

from ._common import (
    LIMITS,
    add_design_args,
    add_force_arg,
    check_count,
    design_from_args,
    positive_mm,
    print_json,
)

#: Upper limits of the mesh options (their triangle count is bounded by meshes.MAX_TRIANGLES).
MAX_ELEMENTS_ACROSS = 20
MAX_GRADING = 100.0

NAME = "mesh"
HELP = "triangle surface mesh of Kresling modules with crease strips (lengths in mm)"


def add_args(p: argparse.ArgumentParser) -> None:
    add_design_args(p)
    p.add_argument("--state", type=int, default=1, help="stable state of every module, 0 or 1")
    p.add_argument("--modules", type=int, default=2, help="number of modules (default 2)")
    p.add_argument(
        "--states",
        type=str,
        default=None,
        help="state of each module, base first, as digits (e.g. 10); "
        "overrides --state and --modules",
    )
    p.add_argument(
        "--strip-width", type=float, default=1.0, help="crease strip width w [mm] (default 1)"
    )
    p.add_argument("--h", type=float, default=4.0, help="global element size [mm] (default 4)")
    p.add_argument(
        "--min-across",
        type=int,
        default=2,
        help="minimum number of elements across a strip (default 2)",
    )
    p.add_argument(
        "--grading",
        type=float,
        default=0.5,
        help="element size growth per unit distance from a strip (default 0.5)",
    )
    p.add_argument(
        "--mountain",
        choices=("slit", "strip"),
        default="slit",
        help="mountain crease as an open cut (slit) or a conforming strip",
    )
    p.add_argument("--out", type=str, default=None, help="output file: .vtu, .vtk, .xdmf or .msh")
    add_force_arg(p)
    p.add_argument("--json", action="store_true", help="print JSON")


def module_states(args: argparse.Namespace) -> list[int]:
    """The state of each module from ``--states`` or ``--state``/``--modules``."""
    if args.states is not None:
        text = args.states.strip()
        if not text or any(ch not in "01" for ch in text):
            raise ValueError(
                f"--states must be a non-empty string of 0/1 digits, got {args.states!r}"
            )
        if len(text) > LIMITS["modules"][1]:
            raise ValueError(
                f"--states must have at most {LIMITS['modules'][1]} digits "
                f"(modules), got {len(text)}"
            )
        return [int(ch) for ch in text]
    if args.state not in (0, 1):
        raise ValueError(f"--state must be 0 or 1, got {args.state}")
    check_count("--modules", args.modules)
    return [args.state] * args.modules


def run(args: argparse.Namespace) -> int:
    from meshes.export import MESH_EXTENSIONS, check_extension
    from meshes.surface import MeshOptions

    design = design_from_args(args)
    states = module_states(args)
    if args.out is not None:
        check_extension(args.out, MESH_EXTENSIONS, "--out")
        from comparison._io import check_output_file  # lazy: kresling --help stays light

        check_output_file(args.out, "--out", force=getattr(args, "force", False))
    positive_mm("--h", args.h)
    positive_mm("--strip-width", args.strip_width)
    if not 1 <= args.min_across <= MAX_ELEMENTS_ACROSS:
        raise ValueError(
            f"--min-across must be in [1, {MAX_ELEMENTS_ACROSS}], got {args.min_across}"
        )
    if not (math.isfinite(args.grading) and 0 < args.grading <= MAX_GRADING):
        raise ValueError(f"--grading must be in (0, {MAX_GRADING:g}], got {args.grading}")
    options = MeshOptions(
        strip_width=args.strip_width * 1e-3,
        h=args.h * 1e-3,
        min_elements_across=args.min_across,
        grading=args.grading,
        mountain=args.mountain,
    )

    from bar_hinge.kresling import build_assembly
    from meshes.layout import max_strip_width
    from meshes.surface import mesh_assembly

    assembly = build_assembly(design, states)
    w_max = max_strip_width(assembly)
    if options.strip_width > w_max:
        raise ValueError(
            f"--strip-width must be in (0, {w_max * 1e3:.4g}] mm for this design "
            f"(90 % of the smallest facet incircle diameter), got {args.strip_width}"
        )
    mesh = mesh_assembly(assembly, options)
    if args.out is not None:
        from meshes.export import write_mesh

        write_mesh(mesh, args.out)
    q = mesh.quality
    payload = {
        "states": states,
        "n_vertices": mesh.n_vertices,
        "n_triangles": mesh.n_triangles,
        "regions": mesh.group_counts(),
        "region_kinds": mesh.region_counts(),
        "min_angle_deg": q.min_angle_deg,
        "mean_min_angle_deg": q.mean_min_angle_deg,
        "max_aspect_ratio": q.max_aspect_ratio,
        "min_edge_mm": q.min_edge * 1e3,
        "max_edge_mm": q.max_edge * 1e3,
        "h_mm": options.h * 1e3,
        "h_strip_mm": options.h_strip * 1e3,
        "strip_width_mm": options.strip_width * 1e3,
        "max_strip_width_mm": w_max * 1e3,
        "mountain": options.mountain,
        "n_slit_edges": len(mesh.slit_edges),
        "n_junction_edges": len(mesh.junction_edges),
        "length_mm": assembly.length * 1e3,
        "runtime_s": mesh.runtime_s,
        "out": args.out,
    }
    if args.json:
        print_json(payload)
        return 0
    print(
        f"mesh of {len(states)} module(s), states {''.join(map(str, states))}: "
        f"{mesh.n_vertices} vertices, {mesh.n_triangles} triangles, "
        f"min angle {q.min_angle_deg:.2f} deg, max aspect ratio {q.max_aspect_ratio:.2f}, "
        f"{mesh.runtime_s:.2f} s"
    )
    for name, count in payload["regions"].items():
        print(f"  {name:24s} {count}")
    if args.out:
        print(f"wrote {args.out}")
    return 0
