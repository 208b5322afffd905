"""Snap-through benchmark of the arc-length solver: the hinged cylindrical roof.

Sze, K. Y., Liu, X. H. and Lo, S. H., "Popular benchmark problems for geometric nonlinear
analysis of shells", Finite Elements in Analysis and Design 40 (2004) 1551-1569, section 3.6
(after Sabir & Lock 1972): a cylindrical panel of radius ``R = 2540``, straight edges of
length ``2 L = 508`` along the axis, opening angle ``2 theta = 0.2 rad``, ``E = 3102.75``,
``nu = 0.3``, thickness ``t = 12.7`` or ``6.35``; the straight edges hinged (``u = 0``,
rotations free), the curved edges free; a point load ``P`` at the centre of the panel,
toward the axis.  Under load control the path has a limit point (``t = 12.7``) and, for
``t = 6.35``, a snap-back in the central deflection too: both need the arc-length method.

The reference is the first limit point of the published paths, ``P/P_max`` (``P_max =
3000``) and the central deflection ``-W_C`` there (:data:`ROOF_REFERENCE`).  Units those of
the paper (consistent: mm, N, N/mm^2).  The full panel is meshed (no symmetry), ``nx``
quads along the axis and ``nphi`` around, two triangles each (both even: the centre is a
node).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..element.material import ShellMaterial
from ..element.options import ShellOptions
from ..problem.spec import Fix, PointLoad, at_point, on_marker
from .linear import grid_mesh

__all__ = ["ROOF_REFERENCE", "RoofResult", "hinged_roof"]

#: Sze et al. (2004), the first limit point of the hinged roof paths (isotropic):
#: ``t -> (P_lim / P_max, -W_C at P_lim)``, ``P_max = 3000``.  Transcribed from its
#: Tables 9a (t = 12.7) and 9d (t = 6.35) (read through a public transcription of the
#: tables, not from the paper itself; 4 and 5 significant digits as printed there).
ROOF_REFERENCE = {12.7: (0.7421, 11.293), 6.35: (0.1953, 12.892)}
ROOF_P_MAX = 3000.0
ROOF_R, ROOF_HALF_LENGTH, ROOF_THETA, ROOF_E, ROOF_NU = 2540.0, 254.0, 0.1, 3102.75, 0.3


@dataclass(frozen=True)
class RoofResult:
    """The hinged roof path and its first limit point.

    Attributes
    ----------
    thickness : float
    P : (n + 1,) array
        Central load along the path.
    W : (n + 1,) array
        Central deflection ``-W_C`` (toward the axis).
    P_limit, W_limit : float
        First local maximum of ``P`` (parabola through the three states around it) and
        ``-W_C`` there.
    reference : tuple
        ``(P_lim, -W_C)`` of :data:`ROOF_REFERENCE` (``P_lim = ratio * P_max``).
    negative_pivots : (n + 1,) int array
    snap_back : bool
        Whether ``W`` decreases somewhere after the limit point (the path turns back in
        the deflection too).
    n_dofs, steps, iterations, cutbacks : int
    runtime : float
        Wall time of the path [s].
    """

    thickness: float
    P: np.ndarray
    W: np.ndarray
    P_limit: float
    W_limit: float
    reference: tuple
    negative_pivots: np.ndarray
    snap_back: bool
    n_dofs: int
    steps: int
    iterations: int
    cutbacks: int
    runtime: float

    @property
    def P_error(self) -> float:
        """Relative error of the limit load."""
        return abs(self.P_limit - self.reference[0]) / self.reference[0]

    @property
    def W_error(self) -> float:
        """Relative error of the deflection at the limit load."""
        return abs(self.W_limit - self.reference[1]) / self.reference[1]


def hinged_roof(
    nx: int,
    nphi: int,
    thickness: float = 12.7,
    *,
    arc_length: float | None = None,
    w_max: float = 30.0,
    max_steps: int = 200,
    options: ShellOptions | None = None,
    arc=None,
    control: str = "load",
    comm=None,
) -> RoofResult:
    """Sze 3.6: the hinged roof under a central point load, followed to ``-W_C = w_max``.

    ``arc_length`` (default ``w_max / 60``) is the initial RMS translation increment;
    ``arc`` other :class:`shell_fe.continuation.arc_length.ArcLengthOptions`.  ``control="load"``:
    the point load scaled by ``lambda``; ``"displacement"``: the central deflection
    prescribed (``lambda w_max``) and ``P`` its reaction (the arc length then passes the
    turning points of the deflection too).
    """
    from dataclasses import replace

    from ..continuation.arc_length import ArcLengthOptions, solve_arc_length
    from ..problem.nonlinear import NonlinearShell

    if nx < 2 or nphi < 2 or nx % 2 or nphi % 2:
        raise ValueError(f"nx and nphi must be even and >= 2, got {nx}, {nphi}")
    if thickness not in ROOF_REFERENCE:
        raise ValueError(f"thickness must be one of {sorted(ROOF_REFERENCE)}, got {thickness}")
    if control not in ("load", "displacement"):
        raise ValueError(f"control must be 'load' or 'displacement', got {control!r}")
    R, Lh, th = ROOF_R, ROOF_HALF_LENGTH, ROOF_THETA
    x = np.linspace(0.0, 2 * Lh, nx + 1)
    phi = np.linspace(-th, th, nphi + 1)
    X, PH = np.meshgrid(x, phi, indexing="ij")
    pts = np.stack([X, R * np.sin(PH), R * np.cos(PH) - R], axis=-1)
    sm = grid_mesh(pts, comm=comm)
    y_edge = R * math.sin(th)

    def hinged(xx):
        return np.abs(np.abs(xx[1]) - y_edge) <= 1e-9 * R

    centre = (Lh, 0.0, 0.0)
    fixes = [Fix(on_marker(hinged), "u")]
    loads = [PointLoad(centre, (0.0, 0.0, -1.0))]
    if control == "displacement":
        fixes.append(Fix(at_point(centre, 1e-9 * R), "u", (2,), -w_max))
        loads = []
    problem = NonlinearShell.create(
        sm, ShellMaterial(ROOF_E, ROOF_NU, thickness), fixes, loads, options
    )
    arc = replace(
        arc or ArcLengthOptions(1.0), arc_length=arc_length or w_max / 60, max_steps=max_steps
    )

    def deflection(p) -> float:
        return float(-p.displacement_at(centre)[2])

    probes = {"W": deflection}
    if control == "displacement":
        probes["P"] = lambda p: float(-p.reactions()[-1])
    try:
        path = solve_arc_length(
            problem,
            arc,
            probes,
            stop=lambda p, lam: deflection(p) >= w_max * (1 - 1e-9),
            control=control,
        )
    finally:
        problem.destroy()
    W = path.probes["W"]
    P = path.load_factor if control == "load" else path.probes["P"]
    P_lim, W_lim = _first_limit(P, W)
    i = int(np.flatnonzero(np.diff(P) < 0)[0]) if np.any(np.diff(P) < 0) else len(P) - 1
    ratio, w_ref = ROOF_REFERENCE[thickness]
    return RoofResult(
        thickness=float(thickness),
        P=P,
        W=W,
        P_limit=P_lim,
        W_limit=W_lim,
        reference=(ratio * ROOF_P_MAX, w_ref),
        negative_pivots=path.negative_pivots,
        snap_back=bool(np.any(np.diff(W[i:]) < 0)),
        n_dofs=path.n_dofs,
        steps=len(P) - 1,
        iterations=int(path.iterations.sum()),
        cutbacks=path.cutbacks,
        runtime=path.runtime,
    )


def _first_limit(P: np.ndarray, W: np.ndarray) -> tuple[float, float]:
    """First local maximum of ``P`` along the path, refined by the parabola ``P(s)``
    through the three states around it (``s`` the state index), ``W`` interpolated."""
    falling = np.flatnonzero(np.diff(P) < 0)
    if not len(falling):
        raise ValueError("the path has no limit point (follow it further: w_max)")
    i = int(falling[0])
    if i == 0:
        return float(P[0]), float(W[0])
    c = np.polyfit([-1.0, 0.0, 1.0], P[i - 1 : i + 2], 2)
    s = -c[1] / (2 * c[0]) if c[0] < 0 else 0.0
    s = min(max(s, -1.0), 1.0)
    cw = np.polyfit([-1.0, 0.0, 1.0], W[i - 1 : i + 2], 2)
    return float(np.polyval(c, s)), float(np.polyval(cw, s))
