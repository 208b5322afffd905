"""Figures of the parametric study (paper Figs. 4b, 4c and 5) from sweep rows.

matplotlib is imported inside the functions (object-oriented API, no pyplot state), so
importing this module costs nothing.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["FIGURE_NAMES", "rank_correlation", "save_png", "sweep_figures"]

#: File names written by :func:`sweep_figures`.
FIGURE_NAMES = {
    "ratio": "sweep_stiffness_ratio.png",  # Fig. 4b
    "snap": "sweep_snap_force.png",  # Fig. 4c
    "facet": "sweep_facet_angle_ratio.png",  # Fig. 5
}


def rank_correlation(x: Sequence[float], y: Sequence[float]) -> float:
    """Spearman's rank correlation coefficient of two samples (ties get mean ranks)."""
    from scipy.stats import spearmanr

    return float(spearmanr(np.asarray(x, float), np.asarray(y, float)).statistic)


def _ok(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in rows if r["status"] == "ok"]


def save_png(fig, path: Path, dpi: int = 150) -> Path:
    """Write ``fig`` as PNG to ``path``: atomically, with kresling's mark in its metadata
    (:mod:`meshes.files`); a failed write raises an ``OSError`` naming ``path`` and leaves
    ``path`` as it was.  ``dpi`` in dots per inch."""
    from meshes.files import save_figure

    return save_figure(fig, path, dpi=dpi, fmt="png")


def _map_figure(
    rows, column: str, label: str, title: str, path: Path, log: bool = False, snap: bool = False
):
    """Maps over (lam, L0), one panel per N.  ``snap``: grey out the designs without a limit
    point on the snap path and draw the boundary of the bistable designs (dashed)."""
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.figure import Figure

    Ns = sorted({r["N"] for r in rows})
    shown = [r for r in rows if not snap or r["snap_limit_point"]]
    values = np.array([r[column] for r in shown], dtype=float)
    finite = values[np.isfinite(values)]
    norm_cls = LogNorm if log and finite.min() > 0 else Normalize
    norm = norm_cls(vmin=finite.min(), vmax=finite.max())
    fig = Figure(figsize=(3.2 * len(Ns) + 1.2, 3.4), layout="constrained")
    axes = fig.subplots(1, len(Ns), sharey=True, squeeze=False)[0]
    mesh = None
    for ax, N in zip(axes, Ns, strict=True):
        sub = [r for r in rows if r["N"] == N]
        lams = sorted({r["lam"] for r in sub})
        L0s = sorted({r["L0_mm"] for r in sub})
        grid = np.full((len(L0s), len(lams)), np.nan)
        bistable = np.full((len(L0s), len(lams)), np.nan)
        for r in sub:
            i, j = L0s.index(r["L0_mm"]), lams.index(r["lam"])
            if not snap or r["snap_limit_point"]:
                grid[i, j] = r[column]
            bistable[i, j] = float(bool(r["bistable"]))
        grid = np.ma.masked_invalid(grid)
        ax.set_facecolor("0.85")
        mesh = ax.pcolormesh(lams, L0s, grid, shading="nearest", norm=norm, cmap="viridis")
        if len(lams) > 1 and len(L0s) > 1 and grid.count() >= 4:
            levels = np.unique(np.round(np.quantile(finite, [0.1, 0.3, 0.5, 0.7, 0.9]), 1))
            cs = ax.contour(lams, L0s, grid, levels=levels, colors="white", linewidths=0.6)
            ax.clabel(cs, fontsize=6, fmt="%g")
            if snap and 0 < np.nansum(bistable) < np.isfinite(bistable).sum():
                ax.contour(
                    lams,
                    L0s,
                    np.ma.masked_invalid(bistable),
                    levels=[0.5],
                    colors="black",
                    linewidths=0.9,
                    linestyles="--",
                )
        ax.set_title(f"N = {N}")
        ax.set_xlabel(r"angle ratio $\lambda$")
    axes[0].set_ylabel(r"$L_{(0)}$ [mm]")
    if mesh is not None:
        fig.colorbar(mesh, ax=list(axes), label=label)
    fig.suptitle(title)
    return save_png(fig, path)


def _facet_figure(rows, path: Path):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.0, 4.0), layout="constrained")
    ax = fig.subplots()
    for N in sorted({r["N"] for r in rows}):
        sub = [r for r in rows if r["N"] == N]
        ax.scatter(
            [r["facet_angle_ratio"] for r in sub],
            [r["stiffness_ratio"] for r in sub],
            s=6,
            label=f"N = {N}",
        )
    rho = (
        rank_correlation(
            [r["facet_angle_ratio"] for r in rows], [r["stiffness_ratio"] for r in rows]
        )
        if len(rows) > 2
        else np.nan
    )
    ax.set_xlabel("facet angle ratio (state 1 / state 0)")
    ax.set_ylabel(r"stiffness ratio $K_B^{(1)} / K_B^{(0)}$")
    ax.set_title(f"{len(rows)} designs, Spearman rank correlation {rho:.3f}", fontsize=9)
    ax.legend(fontsize=7)
    return save_png(fig, path)


def sweep_figures(rows: Sequence[dict[str, Any]], out_dir: str | os.PathLike) -> list[Path]:
    """Write the three figures of the study into ``out_dir``; return their paths.

    * stiffness ratio maps over (lam, L0), one panel per N (paper Fig. 4b);
    * snap-through force maps [N] (Fig. 4c); designs without a limit point on the snap path
      (no snap-through, only the force at full stroke) are grey, and a dashed line bounds
      the bistable designs;
    * facet angle ratio against stiffness ratio for every design (Fig. 5).

    Only rows with status "ok" are drawn.  Each file is written whole or not at all and
    carries kresling's mark (:func:`save_png`); existing files of these names are replaced
    (``kresling sweep --plot`` refuses, before any work, those kresling did not write).

    Raises
    ------
    ValueError
        If no row has status "ok".
    """
    ok = _ok(rows)
    if not ok:
        raise ValueError("no successful design to plot")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [
        _map_figure(
            ok,
            "stiffness_ratio",
            r"$K_B^{(1)} / K_B^{(0)}$",
            "bending stiffness ratio (bar-hinge)",
            out / FIGURE_NAMES["ratio"],
            log=True,
        ),
        _map_figure(
            ok,
            "F_snap_N",
            r"$F_{snap}$ [N]",
            "axial snap-through force (bar-hinge); grey: no limit point, "
            "dashed: bistable boundary (bistable at high lam, low L0)",
            out / FIGURE_NAMES["snap"],
            snap=True,
        ),
        _facet_figure(ok, out / FIGURE_NAMES["facet"]),
    ]
