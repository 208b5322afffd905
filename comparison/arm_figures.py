"""Figures and VTK export of the tendon-driven arm (the paper's Fig. 7).

The shapes are those of :mod:`bar_hinge.arm` for every configuration at the actuation levels
``dl_i = level * n_(0)`` (default levels 0, 8, 14 and 20 mm, Fig. 7).  matplotlib is imported
inside :func:`plot_arm_configurations`; :func:`write_arm_vtk` builds a ``meshio.Mesh`` (in mm)
and writes it with :mod:`meshes.writers` (meshio, pyvista).  Both write through a temporary file
and an atomic rename: a failed run leaves no partial file.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from bar_hinge.arm import (
    PAPER_ACTUATION_LEVELS_MM,
    ArmPose,
    TendonArm,
    centerline,
    forward_kinematics,
)

__all__ = [
    "VTK_SUFFIXES",
    "ArmShape",
    "arm_to_meshio",
    "fig7_shapes",
    "plot_arm_configurations",
    "write_arm_vtk",
]

#: Extensions of :func:`write_arm_vtk`.
VTK_SUFFIXES = (".vtk", ".vtu")


class ArmShape(NamedTuple):
    """One arm shape: configuration, total pull [mm], pose and centre line [m]."""

    configuration: str
    dl_mm: float
    pose: ArmPose
    centerline: np.ndarray


def fig7_shapes(
    arm: TendonArm | None = None,
    levels_mm: Sequence[float] = PAPER_ACTUATION_LEVELS_MM,
    azimuth: float = 0.0,
    configurations: Sequence[str] | None = None,
    samples_per_joint: int = 24,
) -> list[ArmShape]:
    """Shapes of all configurations at ``dl_i = level * n_(0)`` (levels in mm, azimuth in rad).

    Raises
    ------
    ValueError
        If ``levels_mm`` is empty or not finite (a level outside the physical range of a
        configuration is refused by :func:`bar_hinge.arm.forward_kinematics`).
    """
    arm = TendonArm.paper() if arm is None else arm
    _check_levels(levels_mm)
    shapes = []
    for config in configurations or arm.configurations():
        n0 = config.count("0")
        for level in levels_mm:
            dl_mm = float(level) * n0
            pose = forward_kinematics(arm, config, dl_mm * 1e-3, azimuth)
            shapes.append(ArmShape(config, dl_mm, pose, centerline(arm, pose, samples_per_joint)))
    return shapes


def _check_levels(levels_mm: Sequence[float]) -> None:
    if len(levels_mm) == 0 or not all(math.isfinite(float(v)) for v in levels_mm):
        raise ValueError(
            f"levels_mm must be a non-empty sequence of finite pulls per joint [mm], "
            f"got {list(levels_mm)!r}"
        )


def plot_arm_configurations(
    path: str | Path,
    arm: TendonArm | None = None,
    levels_mm: Sequence[float] = PAPER_ACTUATION_LEVELS_MM,
    dpi: int = 150,
) -> Path:
    """Draw the arm in the x-z plane (tendon i side, +x) for all configurations (Fig. 7).

    One panel per configuration, one centre line per actuation level, markers A, B, ...
    at the module ends.  The format follows the extension of ``path`` (png, pdf, svg);
    written atomically, with kresling's mark in the metadata (:mod:`meshes.files`).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    arm = TendonArm.paper() if arm is None else arm
    shapes = fig7_shapes(arm, levels_mm)
    configs = arm.configurations()
    ncols = min(4, len(configs))
    nrows = -(-len(configs) // ncols)
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(2.4 * ncols, 3.9 * nrows), squeeze=False, sharex=True, sharey=True
    )
    colors = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, len(levels_mm)))
    for ax, config in zip(axes.flat, configs, strict=False):
        rows = [s for s in shapes if s.configuration == config]
        for color, shape in zip(colors, rows, strict=True):
            line = shape.centerline * 1e3
            ax.plot(line[:, 0], line[:, 2], color=color, lw=1.8, label=f"dl = {shape.dl_mm:g} mm")
            m = shape.pose.markers * 1e3
            ax.plot(m[:, 0], m[:, 2], "o", color=color, ms=3.5)
        for label, p in zip(rows[-1].pose.labels, rows[-1].pose.markers * 1e3, strict=True):
            ax.annotate(label, (p[0], p[2]), textcoords="offset points", xytext=(4, -2), fontsize=7)
        ax.set_title(f"({config}), n0 = {config.count('0')}", fontsize=9)
        ax.set_aspect("equal")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=5.5, loc="upper right", framealpha=0.8)
    x_max = max(float(s.centerline[:, 0].max()) for s in shapes) * 1e3
    axes[0, 0].set_xlim(-20.0, max(x_max, 50.0) + 80.0)
    for ax in axes.flat[len(configs) :]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("x [mm]")
    for ax in axes[:, 0]:
        ax.set_ylabel("z [mm]")
    fig.suptitle(
        f"Kresling arm, dl_i = {', '.join(f'{v:g}' for v in levels_mm)} x n0 mm "
        f"(d = {arm.tendon_radius * 1e3:g} mm, L1 = {arm.link_length * 1e3:.1f} mm)",
        fontsize=10,
    )
    fig.tight_layout()
    from meshes.files import save_figure

    path = Path(path)
    try:
        save_figure(fig, path, dpi=dpi)
    finally:
        plt.close(fig)
    return path


def arm_to_meshio(shapes: Sequence[ArmShape]):
    """A ``meshio.Mesh`` of arm shapes; coordinates in **mm** (the shapes are in m).

    Points: the centre lines of all shapes, then their markers (A, B, ... base to tip).
    Cells: one ``vertex`` block (the markers, shape by shape) and one ``line`` block (the
    segments of the centre lines).  Cell data (int32 except ``dl_mm``): ``shape`` (index in
    ``shapes``), ``configuration`` (the configuration read as a binary number), ``n0``
    (number of joint modules) and ``dl_mm`` (total pull of tendon i [mm]).  Point data:
    ``marker`` (index along the arm, -1 on centre-line points).

    Raises
    ------
    ValueError
        If ``shapes`` is empty.
    """
    import meshio

    if not shapes:
        raise ValueError("shapes must contain at least one arm shape")
    lines = [np.asarray(s.centerline, dtype=float) * 1e3 for s in shapes]
    markers = [np.asarray(s.pose.markers, dtype=float) * 1e3 for s in shapes]
    starts = np.cumsum([0] + [len(c) for c in lines])
    segments = np.vstack(
        [
            np.column_stack([np.arange(a, b - 1), np.arange(a + 1, b)])
            for a, b in itertools.pairwise(starts)
        ]
    )
    n_line_points = int(starts[-1])
    n_markers = sum(len(m) for m in markers)
    vertices = np.arange(n_line_points, n_line_points + n_markers).reshape(-1, 1)
    vertex_shape = np.repeat(np.arange(len(shapes)), [len(m) for m in markers])
    segment_shape = np.repeat(np.arange(len(shapes)), [len(c) - 1 for c in lines])
    per_shape = {
        "shape": np.arange(len(shapes), dtype=np.int32),
        "configuration": np.array([int(s.configuration, 2) for s in shapes], dtype=np.int32),
        "n0": np.array([s.configuration.count("0") for s in shapes], dtype=np.int32),
        "dl_mm": np.array([s.dl_mm for s in shapes], dtype=float),
    }
    cell_data = {name: [v[vertex_shape], v[segment_shape]] for name, v in per_shape.items()}
    marker = np.concatenate(
        [
            np.full(n_line_points, -1, dtype=np.int32),
            *[np.arange(len(m), dtype=np.int32) for m in markers],
        ]
    )
    return meshio.Mesh(
        np.vstack(lines + markers),
        [("vertex", vertices), ("line", segments)],
        point_data={"marker": marker},
        cell_data=cell_data,
    )


def write_arm_vtk(path: str | Path, shapes: Sequence[ArmShape]) -> Path:
    """Write arm shapes (:func:`arm_to_meshio`, coordinates in mm) to ``.vtk`` or ``.vtu``.

    ``.vtk`` is legacy binary VTK 4.2, ``.vtu`` VTK XML; written atomically by
    :func:`meshes.writers.write` (needs meshio, and pyvista for ``.vtk``).  The directory of
    ``path`` is created if needed.

    Raises
    ------
    ValueError
        If the extension is neither ``.vtk`` nor ``.vtu`` or ``shapes`` is empty.
    """
    from meshes.writers import write

    path = Path(path)
    if path.suffix.lower() not in VTK_SUFFIXES:
        raise ValueError(f"--vtk must end in one of {', '.join(VTK_SUFFIXES)}, got {str(path)!r}")
    mesh = arm_to_meshio(shapes)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write(path, mesh, allowed=VTK_SUFFIXES, option="--vtk")
