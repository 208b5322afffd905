"""``kresling arm``: marker positions of the tendon-driven arm (paper Section 4, Eqs. 6-12).

The number of modules is the length of ``--config`` (base to tip, 0 = joint, 1 = link).
``--dl`` is the paper's actuation in mm (pull tendon i by dl, release ii and iii by dl/2,
shared by the joint modules); ``--azimuth`` turns the bending plane.  ``--target X Y Z`` (mm)
runs the inverse kinematics instead.  ``--plot`` draws all configurations at dl_i = 0, 8 n0,
14 n0, 20 n0 mm (Fig. 7); ``--vtk`` writes the same shapes as VTK lines (``.vtk`` or ``.vtu``,
through :mod:`meshes.writers`).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from comparison.cli import EXIT_NOT_CONVERGED, report_error

from ._common import add_force_arg, check_count, check_design_mm, print_json

NAME = "arm"
HELP = "forward/inverse kinematics of the tendon-driven Kresling arm (lengths in mm)"


def add_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--config",
        default="101",
        help="stable states base to tip, 0 = joint, 1 = link, 1 to 20 modules (default 101)",
    )
    p.add_argument(
        "--dl",
        type=float,
        default=0.0,
        help="total pull of tendon i [mm] (ii, iii released by dl/2; default 0), "
        "inside the physical range of the configuration",
    )
    p.add_argument(
        "--azimuth",
        type=float,
        default=0.0,
        help="bending azimuth [deg] in [-360, 360] (0 = towards tendon i, the paper's)",
    )
    p.add_argument(
        "--target",
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="inverse kinematics: target tip position [mm], each in [-1e6, 1e6]; at most 8 modules",
    )
    p.add_argument("--N", type=int, default=10, help="number of polygon sides (default 10)")
    p.add_argument("--lam", type=float, default=0.9, help="angle ratio lambda (default 0.9)")
    p.add_argument(
        "--L0", type=float, default=15.0, help="contracted cell length L_(0) [mm] (default 15)"
    )
    p.add_argument("--R", type=float, default=30.0, help="polygon radius [mm] (default 30)")
    p.add_argument(
        "--d",
        type=float,
        default=32.0,
        help="tendon distance from the axis [mm] in [0.001, 1e4] (default 32)",
    )
    p.add_argument(
        "--rest-length",
        type=float,
        default=None,
        help="tendon length of a straight joint module [mm] in [0.001, 2e4] (default 2 L0)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--plot", metavar="OUT", help="write the Fig. 7 figure (png, pdf, svg); at most 6 modules"
    )
    p.add_argument(
        "--vtk",
        metavar="OUT.vtk",
        help="write the Fig. 7 shapes (centre lines and markers, mm) as legacy VTK "
        "(.vtk) or VTK XML (.vtu); needs meshio and pyvista; at most 10 modules",
    )
    add_force_arg(p, "an existing --plot or --vtk file")


#: Valid ranges of the arm options (docs/arm.md, "Output"); --dl has the range of the
#: configuration (actuation_range), the design options those of ``check_design_mm``.
D_RANGE_MM = (1e-3, 1e4)
REST_RANGE_MM = (1e-3, 2e4)
AZIMUTH_RANGE_DEG = (-360.0, 360.0)
TARGET_LIMIT_MM = 1e6
#: Most modules for the options that go through all 2**n configurations (run time, figure size).
ENUMERATING_MAX_MODULES = {"--target": 8, "--vtk": 10, "--plot": 6}
PLOT_SUFFIXES = (".png", ".pdf", ".svg")
#: Packages of the --vtk writers (meshes.writers) by extension; the extensions are those of
#: comparison.arm_figures.VTK_SUFFIXES (not imported here: it would bind bar_hinge.arm early).
VTK_PACKAGES = {".vtk": ("meshio", "pyvista", "vtkmodules"), ".vtu": ("meshio",)}
VTK_SUFFIXES = tuple(VTK_PACKAGES)


def _check_range(name: str, value: float, bounds: tuple[float, float], unit: str) -> float:
    lo, hi = bounds
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ValueError(f"{name} must be in [{lo:g}, {hi:g}] {unit}, got {value!r}")
    return float(value)


def _check_config(args: argparse.Namespace) -> str:
    config = str(args.config).strip().strip("()")
    if not config or any(ch not in "01" for ch in config):
        raise ValueError(
            f"--config must be a non-empty string of digits 0 (joint) or 1 (link), "
            f"base to tip, got {args.config!r}"
        )
    check_count("--config length (number of modules)", len(config), "modules")
    for option, limit in ENUMERATING_MAX_MODULES.items():
        if getattr(args, option[2:]) is not None and len(config) > limit:
            raise ValueError(
                f"{option} goes through all 2**n configurations: --config must have "
                f"at most {limit} modules with it, got {len(config)}"
            )
    return config


def _check_outputs(
    args: argparse.Namespace, vtk_packages: Mapping[str, tuple[str, ...]] = VTK_PACKAGES
) -> None:
    """Output paths: writable and of a supported format, checked before any work."""
    for option, path, suffixes in (
        ("--plot", args.plot, PLOT_SUFFIXES),
        ("--vtk", args.vtk, VTK_SUFFIXES),
    ):
        if path is None:
            continue
        from comparison._io import check_output_file  # lazy: kresling --help stays light

        check_output_file(path, option, force=getattr(args, "force", False))
        if Path(path).suffix.lower() not in suffixes:
            kinds = " or ".join(suffixes)
            raise ValueError(f"{option} must name a {kinds} file, got {path!r}")
    if args.vtk is not None:
        _check_vtk_packages(args.vtk, vtk_packages)


def _check_vtk_packages(
    path: str, vtk_packages: Mapping[str, tuple[str, ...]] = VTK_PACKAGES
) -> None:
    """The packages of the --vtk writer (``vtk_packages`` by extension) must be installed
    (the fe extra)."""
    import importlib.util

    suffix = Path(path).suffix.lower()
    missing = [m for m in vtk_packages[suffix] if importlib.util.find_spec(m) is None]
    if missing:
        raise ValueError(f"--vtk {suffix} needs {', '.join(missing)}: pip install -e '.[fe]'")


def _check_args(
    args: argparse.Namespace, vtk_packages: Mapping[str, tuple[str, ...]] = VTK_PACKAGES
) -> str:
    """Every option against its documented range (before any work); returns the configuration."""
    config = _check_config(args)
    check_design_mm(args.N, args.R, args.L0, args.lam)
    _check_range("--d", args.d, D_RANGE_MM, "mm")
    rest = 2.0 * args.L0 if args.rest_length is None else args.rest_length
    name = "--rest-length (default 2 L0)" if args.rest_length is None else "--rest-length"
    _check_range(name, rest, REST_RANGE_MM, "mm")
    _check_range("--azimuth", args.azimuth, AZIMUTH_RANGE_DEG, "deg")
    if args.target is not None:
        for axis, value in zip("XYZ", args.target, strict=True):
            _check_range(f"--target {axis}", value, (-TARGET_LIMIT_MM, TARGET_LIMIT_MM), "mm")
    if not math.isfinite(args.dl):  # refused with --target too, where it is not used
        raise ValueError(f"--dl must be a finite length in mm, got {args.dl}")
    _check_outputs(args, vtk_packages)
    return config


def _arm_from_args(args: argparse.Namespace, config: str):
    from bar_hinge.arm import TendonArm
    from bar_hinge.design import KreslingDesign

    rest = args.rest_length
    design = KreslingDesign.from_mm(args.N, args.R, args.L0, args.lam)
    return TendonArm(
        design,
        n_modules=len(config),
        tendon_radius=args.d * 1e-3,
        joint_rest_length=None if rest is None else rest * 1e-3,
    )


def _check_dl(arm, config: str, dl_mm: float, azimuth: float) -> None:
    from bar_hinge.arm import actuation_range

    if config.count("0") == 0:
        if dl_mm != 0.0:
            raise ValueError(
                f"--dl must be 0 for configuration {config}: it has no joint module "
                f"and is immobile, got {dl_mm:g} mm"
            )
        return
    lo, hi = (v * 1e3 for v in actuation_range(arm, config, azimuth))
    if not lo < dl_mm < hi:
        raise ValueError(
            f"--dl = {dl_mm:g} mm gives a non-physical tendon length in "
            f"configuration {config}: valid range {lo:.6g} < dl < {hi:.6g} mm"
        )


def _write_outputs(args: argparse.Namespace, arm) -> dict:
    written = {}
    if args.plot is not None:
        from comparison.arm_figures import plot_arm_configurations

        written["plot"] = str(plot_arm_configurations(args.plot, arm))
    if args.vtk is not None:
        from comparison.arm_figures import fig7_shapes, write_arm_vtk

        written["vtk"] = str(write_arm_vtk(args.vtk, fig7_shapes(arm)))
    return written


def _inverse(arm, target, inverse_kinematics: Callable[..., Any]):
    """Inverse kinematics, or None after one line on stderr if a solve did not converge."""
    from bar_hinge.arm import IKConvergenceError

    try:
        return inverse_kinematics(arm, target)
    except IKConvergenceError as exc:
        report_error(f"kresling: did not converge: {exc}. Try another --target or --config")
        return None


def run(
    args: argparse.Namespace,
    *,
    forward_kinematics: Callable[..., Any] | None = None,
    inverse_kinematics: Callable[..., Any] | None = None,
    vtk_packages: Mapping[str, tuple[str, ...]] = VTK_PACKAGES,
) -> int:
    """Run ``kresling arm``; returns the exit status.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (:func:`add_args`).
    forward_kinematics, inverse_kinematics : callable, optional
        The kinematics, called like :func:`bar_hinge.arm.forward_kinematics` and
        :func:`bar_hinge.arm.inverse_kinematics` (``None``: those, imported only when the
        options are valid).
    vtk_packages : mapping
        The packages the ``--vtk`` writer needs, by extension (default
        :data:`VTK_PACKAGES`), checked before any work.

    Returns
    -------
    int
        0, or :data:`comparison.cli.EXIT_NOT_CONVERGED` if an inverse-kinematics solve did
        not converge.

    Raises
    ------
    ValueError
        If an option is outside its documented range (before any kinematics runs).
    """
    import numpy as np

    config = _check_args(args, vtk_packages)
    if forward_kinematics is None or inverse_kinematics is None:
        import bar_hinge.arm

        forward_kinematics = forward_kinematics or bar_hinge.arm.forward_kinematics
        inverse_kinematics = inverse_kinematics or bar_hinge.arm.inverse_kinematics
    arm = _arm_from_args(args, config)
    azimuth = math.radians(args.azimuth)
    payload: dict = {}
    if args.target is not None:
        ik = _inverse(arm, np.array(args.target) * 1e-3, inverse_kinematics)
        if ik is None:
            return EXIT_NOT_CONVERGED
        pose = forward_kinematics(arm, ik.configuration, ik.dl, ik.azimuth)
        payload.update(
            {
                "target_mm": [float(v) for v in args.target],
                "reachable": ik.reachable,
                "distance_mm": ik.distance * 1e3,
                "tip_mm": [float(v) for v in ik.tip * 1e3],
                "azimuth_deg": math.degrees(ik.azimuth),
                "tendon_displacements_mm": [float(v) for v in ik.tendon_displacements * 1e3],
            }
        )
        config, dl_mm = ik.configuration, ik.dl * 1e3
    else:
        _check_dl(arm, config, args.dl, azimuth)
        dl_mm = float(args.dl)
        pose = forward_kinematics(arm, config, dl_mm * 1e-3, azimuth)
        payload["azimuth_deg"] = float(args.azimuth)
    payload.update(
        {
            "configuration": config,
            "n0": config.count("0"),
            "dl_mm": dl_mm,
            "markers_mm": pose.markers_mm(),
            "theta_deg": [float(v) for v in np.degrees(pose.joints.theta)],
            "d_mm": arm.tendon_radius * 1e3,
            "link_length_mm": arm.link_length * 1e3,
            "joint_rest_length_mm": arm.joint_rest_length * 1e3,
        }
    )
    payload.update({f"{k}_file": v for k, v in _write_outputs(args, arm).items()})
    if args.json:
        print_json(payload)
        return 0
    if args.target is not None:
        state = "reached" if payload["reachable"] else "not reachable, nearest point"
        print(
            f"target {payload['target_mm']} mm: {state} with ({config}), dl = {dl_mm:.6g} mm, "
            f"azimuth = {payload['azimuth_deg']:.3f} deg, distance = "
            f"{payload['distance_mm']:.3g} mm"
        )
    print(
        f"arm ({config}), n0 = {payload['n0']}, dl = {dl_mm:.6g} mm, "
        f"L1 = {payload['link_length_mm']:.3f} mm, d = {payload['d_mm']:g} mm"
    )
    for label, p in payload["markers_mm"].items():
        print(f"  {label}: x = {p[0]:9.3f}  y = {p[1]:9.3f}  z = {p[2]:9.3f} mm")
    for key in ("plot_file", "vtk_file"):
        if key in payload:
            print(f"  wrote {payload[key]}")
    return 0
