"""Matplotlib figures of the report (Agg backend, imported inside each function)."""

from __future__ import annotations

import base64
import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path: Path) -> str:
    """Save a figure as PNG to ``path`` and return it as a data URI for inline HTML.

    Written whole or not at all (:func:`meshes.files.write_bytes`); a failed write raises
    an ``OSError`` naming ``path``.
    """
    from meshes.files import write_bytes

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    data = buf.getvalue()
    _plt().close(fig)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_bytes(path, data)
    return "data:image/png;base64," + base64.b64encode(data).decode()


def moment_angle_figure(designs: Sequence[dict], path: Path) -> str:
    """Moment against bending angle for every design at both states (paper Fig. 4a).

    ``designs`` entries: ``label``, and per state ``s`` in (0, 1): ``bh_angle``, ``bh_moment``
    (bar-hinge curve), optional ``fe_K_B`` (linear FE slope), optional ``fe_nl_angle`` and
    ``fe_nl_moment`` (nonlinear FE curve [rad], [N m]), optional ``exp`` (mean, std).
    """
    plt = _plt()
    fig, axes = plt.subplots(1, len(designs), figsize=(4.2 * len(designs), 3.6), squeeze=False)
    colors = {1: "tab:blue", 0: "tab:red"}
    for ax, d in zip(axes[0], designs, strict=True):
        for s in (1, 0):
            st = d["states"][s]
            phi = np.degrees(np.asarray(st["bh_angle"]))
            M = np.asarray(st["bh_moment"])
            ax.plot(phi, M, "-", color=colors[s], lw=2, label=f"bar-hinge ({s})")
            phi_r = np.asarray(st["bh_angle"])
            if st.get("fe_K_B") is not None:
                ax.plot(
                    phi,
                    st["fe_K_B"] * phi_r,
                    "--",
                    color=colors[s],
                    lw=1.5,
                    label=f"shell FE, linear ({s})",
                )
            if st.get("fe_nl_moment") is not None:
                ax.plot(
                    np.degrees(np.asarray(st["fe_nl_angle"])),
                    st["fe_nl_moment"],
                    "-.",
                    marker="o",
                    ms=3,
                    color=colors[s],
                    lw=1.2,
                    label=f"shell FE, nonlinear ({s})",
                )
            if st.get("exp") is not None:
                mean, std = st["exp"]
                ax.fill_between(
                    phi,
                    (mean - std) * phi_r,
                    (mean + std) * phi_r,
                    color=colors[s],
                    alpha=0.18,
                    lw=0,
                )
                ax.plot(
                    phi, mean * phi_r, ":", color=colors[s], lw=1.2, label=f"experiment slope ({s})"
                )
        ax.set_title(d["label"], fontsize=10)
        ax.set_xlabel("bending angle atan(y/L) [deg]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("moment F L [N m]")
    axes[0][-1].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return save(fig, path)


def error_vs_time_figure(bar_hinge: Sequence[dict], fe: Sequence[dict], path: Path) -> str:
    """K_B relative error against wall time for both models on the same axes."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for series in bar_hinge:
        rows = [r for r in series["rows"] if r["kind"] == "steps" and r["rel_error"] > 0]
        ax.loglog(
            [r["time_s"] for r in rows],
            [r["rel_error"] for r in rows],
            "o-",
            label=f"bar-hinge, load steps, {series['label']}",
        )
        for r in rows:
            ax.annotate(
                str(r["steps"]),
                (r["time_s"], r["rel_error"]),
                fontsize=6,
                xytext=(2, 2),
                textcoords="offset points",
            )
    for series in fe:
        rows = [r for r in series["rows"] if r.get("rel_error", 0) > 0]
        if rows:
            ax.loglog(
                [r["time_s"] for r in rows],
                [r["rel_error"] for r in rows],
                "s--",
                label=f"shell FE, mesh sequence, {series['label']}",
            )
            for r in rows:
                ax.annotate(
                    f"h={r['h_mm']:.2g}",
                    (r["time_s"], r["rel_error"]),
                    fontsize=6,
                    xytext=(2, 2),
                    textcoords="offset points",
                )
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("relative error of K_B (against own converged value)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, path)


def fe_convergence_figure(fe: Sequence[dict], path: Path) -> str:
    """FE K_B against DOFs with the extrapolated limit."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    for series in fe:
        rows = series["rows"]
        ax.semilogx(
            [r["n_dofs"] for r in rows],
            [r["K_B_Nm_per_rad"] for r in rows],
            "o-",
            label=series["label"],
        )
        if series.get("extrapolated") is not None:
            ax.axhline(series["extrapolated"], ls=":", lw=1, color=ax.lines[-1].get_color())
    ax.set_xlabel("DOFs")
    ax.set_ylabel("K_B [N m/rad]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, path)


def snap_figure(paths: Sequence[dict], path: Path) -> str:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for p in paths:
        ax.plot(p["u_mm"], p["F_N"], "-", label=f"{p['label']}: F_snap = {p['F_snap_N']:.2f} N")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("axial shortening u [mm]")
    ax.set_ylabel("compressive force F [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, path)


def fe_snap_figure(panels: Sequence[dict], path: Path) -> str:
    """Force against shortening, shell FE beside bar-hinge, one panel per design.

    Each panel: ``label``, ``bar_hinge`` and ``shell_fe`` (a list of FE paths, each with
    its ``mesh`` name; may be empty), each path with ``u_mm`` [mm] and ``F_N`` [N];
    ``stroke_mm`` marks ``L_(1) - L_(0)``.
    """
    plt = _plt()
    n = len(panels)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.1 * rows), squeeze=False)
    for ax, p in zip(axes.flat, panels, strict=False):
        bh = p["bar_hinge"]
        ax.plot(bh["u_mm"], bh["F_N"], "--", color="C1", label="bar-hinge")
        for k, fe in enumerate(p.get("shell_fe") or ()):
            ax.plot(fe["u_mm"], fe["F_N"], "-", color=f"C{0 if k == 0 else k + 1}",
                    lw=1.2, label=f"shell FE, {fe['mesh']}")  # fmt: skip
        ax.axhline(0, color="k", lw=0.6)
        ax.axvline(p["stroke_mm"], color="0.6", lw=0.6, ls=":")
        ax.set_title(p["label"], fontsize=9)
        ax.set_xlabel("shortening u [mm]", fontsize=8)
        ax.set_ylabel("force F [N]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    return save(fig, path)
