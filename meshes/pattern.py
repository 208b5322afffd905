"""Flat crease pattern of one Kresling cell for fabrication, as a true-scale SVG (mm).

Layout (paper Fig. 1a): a strip of ``N`` parallelogram panels.  With the bottom
vertices ``b_k = (k P, 0)`` and the top vertices ``t_k = b_{k-1} + V (cos theta,
sin theta)``, panel ``k`` is split by the valley ``b_k - t_{k+1}`` (length ``V``)
into the triangles ``(b_k, b_{k+1}, t_{k+1})`` and ``(b_k, t_{k+1}, t_k)`` with the
sides ``P``, ``V`` and ``M``; the mountain lines ``b_k - t_k`` have length ``M``.
On every polygon side (bottom ``b_k - b_{k+1}``, top ``t_k - t_{k+1}``) sits a
triangular tip with sides ``R, R, P``; folded in, the ``N`` tips of one end meet at
the centre and are joined to form the end polygon.  A separate regular ``N``-gon
of radius ``R`` per end (the end-polygon piece) is glued onto the joined tips.

Layers (SVG ``<g id=...>``, also Inkscape layers):

* ``cut`` with ``cut_outline`` (outer boundary: tip sides and the two end
  mountain lines) and ``cut_mountain_slits`` (the interior mountain lines -- open
  slits, paper Section 2),
* ``perforate`` with ``perforate_valley`` and ``perforate_polygon`` (the polygon
  sides, where the tips fold),
* ``end_polygon_piece`` (the outline of the separate polygon pieces, cut).

Every line is an SVG ``<line>`` with a ``class`` attribute naming its kind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from bar_hinge.design import KreslingDesign

__all__ = ["LAYERS", "CreasePattern", "crease_pattern", "pattern_svg", "write_pattern_svg"]

#: Layer ids -> (parent layer id, stroke colour, dash pattern in mm or None).
LAYERS: dict[str, tuple[str, str, str | None]] = {
    "cut_outline": ("cut", "#ff0000", None),
    "cut_mountain_slits": ("cut", "#ff00ff", None),
    "perforate_valley": ("perforate", "#0000ff", "1,1"),
    "perforate_polygon": ("perforate", "#00a000", "1,1"),
    "end_polygon_piece": ("", "#000000", None),
}


@dataclass(frozen=True)
class CreasePattern:
    """Line segments of the flat pattern, in mm, grouped by layer.

    Attributes
    ----------
    lines : dict str -> (k, 2, 2) array
        Layer id -> segments ``[[x0, y0], [x1, y1]]`` [mm] (y down, as in SVG).
    width_mm, height_mm : float
        Size of the drawing including the margin [mm].
    """

    lines: dict[str, np.ndarray]
    width_mm: float
    height_mm: float


def crease_pattern(
    design: KreslingDesign, margin_mm: float = 5.0, polygon_pieces: int = 2, chirality: int = 1
) -> CreasePattern:
    """The flat pattern of one cell with ``polygon_pieces`` separate end-polygon pieces.

    The drawing shows the outer side of a cell of chirality ``+1`` (the valleys rise
    to the right, as the facets ``(B_k, B_{k+1}, T_{k+1})`` of
    :mod:`bar_hinge.kresling` seen from outside); ``chirality=-1`` mirrors it.
    """
    if chirality not in (1, -1):
        raise ValueError(f"chirality must be +1 or -1, got {chirality!r}")
    if not (math.isfinite(margin_mm) and margin_mm >= 0):
        raise ValueError(f"margin_mm must be >= 0, got {margin_mm}")
    if polygon_pieces not in (0, 1, 2):
        raise ValueError(f"polygon_pieces must be 0, 1 or 2, got {polygon_pieces}")
    N = design.N
    P, V, R = design.P * 1e3, design.V * 1e3, design.R * 1e3
    theta = design.theta
    apothem = R * math.cos(design.phi)
    k = np.arange(N + 1)
    bottom = np.stack([k * P, np.zeros(N + 1)], axis=1)
    top = np.stack([(k - 1) * P + V * math.cos(theta), np.full(N + 1, V * math.sin(theta))], 1)

    def segs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.stack([a, b], axis=1)

    valley = segs(bottom[:-1], top[1:])
    mountain = segs(bottom, top)
    polygon = np.concatenate([segs(bottom[:-1], bottom[1:]), segs(top[:-1], top[1:])])
    tip_bottom = 0.5 * (bottom[:-1] + bottom[1:]) - np.array([0.0, apothem])
    tip_top = 0.5 * (top[:-1] + top[1:]) + np.array([0.0, apothem])
    outline = np.concatenate(
        [
            segs(bottom[:-1], tip_bottom),
            segs(tip_bottom, bottom[1:]),
            segs(top[:-1], tip_top),
            segs(tip_top, top[1:]),
            mountain[[0, -1]],
        ]
    )
    lines = {
        "cut_outline": outline,
        "cut_mountain_slits": mountain[1:-1],
        "perforate_valley": valley,
        "perforate_polygon": polygon,
    }
    # polygon pieces below the strip, side by side
    y_low = -apothem - margin_mm - R
    a = design.phi + 2.0 * np.pi * np.arange(N + 1) / N + 0.5 * np.pi
    ring = np.stack([R * np.cos(a), R * np.sin(a)], axis=1)
    pieces = [
        segs(ring[:-1], ring[1:]) + np.array([(2 * j + 1) * R + j * margin_mm, y_low])
        for j in range(polygon_pieces)
    ]
    lines["end_polygon_piece"] = np.concatenate(pieces) if pieces else np.zeros((0, 2, 2))

    allpts = np.concatenate([v.reshape(-1, 2) for v in lines.values() if v.size])
    lo = allpts.min(axis=0) - margin_mm
    hi = allpts.max(axis=0) + margin_mm
    # shift into the positive quadrant and flip y (SVG y points down)
    out = {}
    for key, seg in lines.items():
        s = seg.copy()
        s[..., 0] = s[..., 0] - lo[0] if chirality == 1 else hi[0] - s[..., 0]
        s[..., 1] = hi[1] - s[..., 1]
        out[key] = s
    size = hi - lo
    return CreasePattern(out, float(size[0]), float(size[1]))


def pattern_svg(pattern: CreasePattern, stroke_mm: float = 0.2) -> str:
    """SVG text of a pattern: ``width``/``height`` in mm and a viewBox in mm (true scale)."""
    w, h = pattern.width_mm, pattern.height_mm
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<svg xmlns="http://www.w3.org/2000/svg" '
        'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
        f'width="{w:.6f}mm" height="{h:.6f}mm" viewBox="0 0 {w:.6f} {h:.6f}">',
    ]
    parents: dict[str, list[str]] = {}
    for layer, (parent, _, _) in LAYERS.items():
        parents.setdefault(parent, []).append(layer)

    def layer_lines(layer: str) -> list[str]:
        _, colour, dash = LAYERS[layer]
        style = f"fill:none;stroke:{colour};stroke-width:{stroke_mm}"
        if dash:
            style += f";stroke-dasharray:{dash}"
        rows = [
            f'<g id={quoteattr(layer)} inkscape:groupmode="layer" '
            f"inkscape:label={quoteattr(layer)} style={quoteattr(style)}>"
        ]
        for (x0, y0), (x1, y1) in pattern.lines[layer]:
            rows.append(
                f'  <line class={quoteattr(layer)} x1="{x0:.9f}" y1="{y0:.9f}" '
                f'x2="{x1:.9f}" y2="{y1:.9f}"/>'
            )
        rows.append("</g>")
        return rows

    for parent, layers in parents.items():
        if parent:
            out.append(
                f'<g id={quoteattr(parent)} inkscape:groupmode="layer" '
                f"inkscape:label={quoteattr(parent)}>"
            )
        for layer in layers:
            out += layer_lines(layer)
        if parent:
            out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def write_pattern_svg(design: KreslingDesign, path: str | Path, **kwargs) -> CreasePattern:
    """Write the flat pattern of one cell to an ``.svg`` file; returns the pattern.

    Written atomically and marked (:func:`meshes.files.write_bytes`): a failed write leaves
    ``path`` as it was and raises an ``OSError`` naming it.
    """
    from .files import write_bytes

    path = Path(path)
    if path.suffix.lower() != ".svg":
        raise ValueError(f"out must end in .svg, got {str(path)!r}")
    pattern = crease_pattern(design, **kwargs)
    write_bytes(path, pattern_svg(pattern).encode("utf-8"), mark=True)
    return pattern
