"""Shell sections of a Kresling module from the bar-hinge stiffness parameters.

One object, two models: the sections are derived from the same
:class:`bar_hinge.kresling.KreslingStiffness` (``k_c``, ``k_e``, bar rigidities)
and the crease strip width ``w`` (``docs/shell_fe.md``, "Kresling sections").

* Membrane rigidity (every region): a triangle of bars of rigidity ``EA`` is
  equivalent, as a triangular lattice of spacing ``a``, to an isotropic sheet
  with ``E t = 2 EA / (sqrt(3) a)`` and ``nu = 1/3``; ``a`` is the side of the
  equilateral triangle with the area of a side facet.
* Crease strip (valley, facet-polygon; a perforated crease): a strip of width
  ``w`` bent uniformly has rotational stiffness per unit length ``D / w``, so
  ``D_c = k_c w``.
* Polygon plates: ``D_e = k_e P`` (the hinge stiffness per unit length times
  the spacing ``P`` of the bar-hinge polygon hinges at the rim).
* Facet interiors (reinforced, near rigid in bending): ``D_f = beta k_c a`` with
  ``beta = 100`` by default (a facet bent across its size ``a`` is ``beta``
  times stiffer than a crease).
* Mountain creases are open slits (the mesh cuts them); the half strips along
  the slit edges carry the crease section (bare, unreinforced sheet).

A section with membrane rigidity ``E t`` and bending rigidity ``D`` has
``t = sqrt(12 (1 - nu^2) D / (E t))`` and ``E = (E t) / t``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .material import ShellMaterial

__all__ = ["KreslingSections", "kresling_sections"]


@dataclass(frozen=True)
class KreslingSections:
    """Shell sections of the Kresling regions (SI units).

    Attributes
    ----------
    facet, crease, polygon, mountain : ShellMaterial
    membrane_rigidity : float
        ``E t`` of every region [N/m].
    facet_size : float
        ``a`` [m].
    strip_width : float
        ``w`` [m].
    """

    facet: ShellMaterial
    crease: ShellMaterial
    polygon: ShellMaterial
    mountain: ShellMaterial
    membrane_rigidity: float
    facet_size: float
    strip_width: float

    def by_group(self, group_names) -> dict[str, ShellMaterial]:
        """Material of each physical group name of a :class:`meshes.surface.KreslingMesh`."""
        out = {}
        for name in group_names:
            if name == "facet":
                out[name] = self.facet
            elif name in ("crease_valley", "crease_facet_polygon"):
                out[name] = self.crease
            elif name == "crease_mountain":
                out[name] = self.mountain
            elif name.startswith(("end_polygon", "middle_polygon")):
                out[name] = self.polygon
            else:
                raise ValueError(f"no section for mesh group {name!r}")
        return out


def kresling_sections(design, stiffness=None, strip_width: float = 1e-3,
                      facet_bending_factor: float = 100.0, nu: float = 1.0 / 3.0
                      ) -> KreslingSections:
    """Sections from a :class:`bar_hinge.design.KreslingDesign` and ``KreslingStiffness``.

    Parameters
    ----------
    design : KreslingDesign
    stiffness : KreslingStiffness, optional
        Paper defaults (``k_c = 0.047 N/rad``, ``k_e = 10 k_c``, ``EA = 1e5 k_c``).
    strip_width : float
        Crease strip width ``w`` [m] (> 0).
    facet_bending_factor : float
        ``beta`` of ``D_f = beta k_c a`` (> 0).
    nu : float
        Poisson's ratio of every region (1/3: the triangular-lattice value).
    """
    from bar_hinge.kresling import KreslingStiffness

    stiffness = stiffness or KreslingStiffness()
    if not (math.isfinite(strip_width) and strip_width > 0):
        raise ValueError(f"strip_width must be > 0 m, got {strip_width}")
    if not facet_bending_factor > 0:
        raise ValueError(f"facet_bending_factor must be > 0, got {facet_bending_factor}")
    P, V, M = design.P, design.V, design.M
    s = 0.5 * (P + V + M)
    area = math.sqrt(max(s * (s - P) * (s - V) * (s - M), 0.0))
    a = math.sqrt(4.0 * area / math.sqrt(3.0))
    Et = 2.0 * stiffness.bar / (math.sqrt(3.0) * a)
    kc, ke = stiffness.crease, stiffness.polygon
    crease = ShellMaterial.from_rigidities(Et, kc * strip_width, nu)
    return KreslingSections(
        facet=ShellMaterial.from_rigidities(Et, facet_bending_factor * kc * a, nu),
        crease=crease,
        polygon=ShellMaterial.from_rigidities(Et, ke * P, nu),
        mountain=crease,
        membrane_rigidity=Et,
        facet_size=a,
        strip_width=strip_width,
    )
