"""Shell sections of the physical specimen of the paper's bending study.

The bar-consistent sections (:mod:`shell_fe.kresling.sections`) inherit the bar-hinge
model's assumed stiffnesses (bars ``1e5 k_c``, mountain bars ``1e3 k_c``, facets
``100 k_c a``), so the FE built on them cannot test those assumptions.  This module
builds the sections from the specimen instead (paper Section 3.2 and Appendix 2): one
sheet of 150 gsm cartridge paper (Daler-Rowney Canford), facets reinforced by an attached
panel, perforated valley and facet-polygon creases whose measured rotational stiffness per
unit length is ``k_c = 0.047 +- 0.011 N/rad``, mountain creases cut open (the mesh's slits)
and end polygons of the sheet.

Every parameter, its default, its range and its source or reason is in
:data:`SPECIMEN_PARAMETERS` (and ``docs/specimen.md``).  Regions (mesh groups of
:mod:`meshes.regions`) and their sections, ``t`` the paper thickness
``grammage / density``, ``E`` its modulus, ``w`` the FE strip width:

* ``facet`` (facet interiors): paper and panel, two bonded layers, membrane
  ``E t + E_p t_p`` and bending rigidity of the laminate (:func:`laminate_rigidity`);
* ``crease_valley``, ``crease_facet_polygon`` (perforated creases): bending ``D = k_c w``
  (a strip of width ``w`` bent uniformly has ``D / w = k_c`` per unit length), membrane
  ``f E t`` with ``f`` the perforation factor;
* ``crease_mountain`` (the half strips beside the open slits): the bare sheet, ``E t``
  and ``E t^3 / (12 (1 - nu^2))`` (a cut, not a perforation: the banks are intact paper);
* ``end_polygon_*``, ``middle_polygon_*``: the bare sheet (``polygon_layers`` layers).

The membrane is isotropic per region (paper is orthotropic, machine/cross direction; the
modulus range covers both).  Numbers: SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from ..element.material import ShellMaterial
from .sections import KreslingSections

__all__ = [
    "SPECIMEN_PARAMETERS",
    "SpecimenSections",
    "laminate_rigidity",
    "specimen_sections",
]

#: name -> (unit, low, high, source or reason).  The defaults are the dataclass defaults.
SPECIMEN_PARAMETERS: dict[str, tuple[str, float, float, str]] = {
    "grammage": (
        "kg/m^2",
        0.150,
        0.150,
        "Daler-Rowney Canford 150 gsm (paper Section 3.2); fixed",
    ),
    "density": (
        "kg/m^3",
        600.0,
        800.0,
        "assumed: apparent density of uncoated drawing/printing papers (printing paper "
        "of about 80 gsm is about 110 um thick, 730 kg/m^3); gives the thickness",
    ),
    "E": (
        "Pa",
        2.0e9,
        4.0e9,
        "Young's modulus of paper: printing 2.9 GPa, kraft 2.4, coated 2.2, weighing 3.7 "
        "(Sci. Rep. 4, 6275 (2014), Table 2); the range also covers machine and cross "
        "direction",
    ),
    "nu": ("-", 0.2, 0.4, "assumed in-plane Poisson's ratio of paper; small effect"),
    "panel_thickness_factor": (
        "-",
        0.5,
        2.0,
        "assumed: the paper does not state the panel material; default a second layer "
        "of the same paper (thickness over the sheet's)",
    ),
    "panel_modulus_factor": (
        "-",
        1.0,
        1.0,
        "assumed: the panel's modulus over E (the same paper); fixed",
    ),
    "crease_stiffness": (
        "N/rad",
        0.036,
        0.058,
        "measured k_c = 0.047 +- 0.011 N/rad per unit length (paper Appendix 2); range mean -+ sd",
    ),
    "perforation_factor": (
        "-",
        0.25,
        1.0,
        "assumed: the membrane of a perforated crease strip over the sheet's, over the "
        "strip width w; default 0.5 (a cut-to-tie ratio of about 1:1), 1 = not weakened",
    ),
    "polygon_layers": (
        "-",
        1.0,
        2.0,
        "assumed: the end polygons are the sheet's joined tips, one layer (two where "
        "the tips overlap); bending and membrane scale with the layer count",
    ),
    "membrane_scale": (
        "-",
        1.0,
        1.0,
        "not a physical parameter: the one scalar of the global calibration "
        "(docs/specimen.md), multiplies the membrane E t of every region; 1 = as built",
    ),
}


@dataclass(frozen=True)
class SpecimenSections:
    """The physical parameters of the bending specimen (SI; ranges and sources in
    :data:`SPECIMEN_PARAMETERS`, ``docs/specimen.md``).

    Attributes
    ----------
    grammage : float
        Areal mass of the sheet [kg/m^2] (150 gsm).
    density : float
        Apparent density of the sheet [kg/m^3]; thickness ``grammage / density``.
    E : float
        Young's modulus of the sheet [Pa].
    nu : float
        Poisson's ratio of every region [-].
    panel_thickness_factor : float
        Thickness of the facet panel over the sheet's [-].
    panel_modulus_factor : float
        Young's modulus of the panel over ``E`` [-].
    crease_stiffness : float
        ``k_c``: rotational stiffness per unit length of a perforated crease [N/rad].
    perforation_factor : float
        Membrane stiffness of a perforated crease strip over the sheet's [-], in (0, 1].
    polygon_layers : float
        Sheet layers of the polygon plates [-] (>= 1).
    membrane_scale : float
        Factor on the membrane ``E t`` of every region, bending rigidities unchanged [-]
        (1: the specimen as built; the calibration scalar of ``docs/specimen.md``).
    bending : {"specimen", "bar"}
        ``"bar"``: keep the bending rigidities of the bar-consistent sections
        (:func:`shell_fe.kresling.sections.kresling_sections`) and take only the
        membrane from the specimen (a step of the gap ledger, ``docs/specimen.md``).
    """

    grammage: float = 0.150
    density: float = 700.0
    E: float = 3.0e9
    nu: float = 0.3
    panel_thickness_factor: float = 1.0
    panel_modulus_factor: float = 1.0
    crease_stiffness: float = 0.047
    perforation_factor: float = 0.5
    polygon_layers: float = 1.0
    membrane_scale: float = 1.0
    bending: str = "specimen"

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name == "bending":
                continue
            value = getattr(self, f.name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                unit = SPECIMEN_PARAMETERS[f.name][0]
                raise ValueError(f"specimen {f.name} must be > 0 {unit}, got {value!r}")
        if not -1.0 < self.nu < 0.5:
            raise ValueError(f"specimen nu must be in (-1, 0.5), got {self.nu}")
        if self.perforation_factor > 1.0:
            raise ValueError(
                f"specimen perforation_factor must be in (0, 1], got {self.perforation_factor}"
            )
        if self.polygon_layers < 1.0:
            raise ValueError(f"specimen polygon_layers must be >= 1, got {self.polygon_layers}")
        if self.bending not in ("specimen", "bar"):
            raise ValueError(f"specimen bending must be 'specimen' or 'bar', got {self.bending!r}")

    @property
    def thickness(self) -> float:
        """Sheet thickness ``grammage / density`` [m]."""
        return self.grammage / self.density

    @property
    def sheet_bending_rigidity(self) -> float:
        """``D`` of the bare sheet [N m]."""
        return self.E * self.thickness**3 / (12.0 * (1.0 - self.nu**2))

    @property
    def facet_bending_rigidity(self) -> float:
        """``D`` of the reinforced facet (sheet and panel bonded) [N m]."""
        t = self.thickness
        layers = (
            (self.E, t),
            (self.panel_modulus_factor * self.E, self.panel_thickness_factor * t),
        )
        return laminate_rigidity(layers, self.nu)

    @property
    def facet_membrane_rigidity(self) -> float:
        """``E t`` of the reinforced facet, ``E t + E_p t_p`` [N/m]."""
        return (
            self.E
            * self.thickness
            * (1.0 + self.panel_modulus_factor * self.panel_thickness_factor)
        )

    def extremes(self, names=("crease_stiffness", "E", "density", "perforation_factor")):
        """One-at-a-time variants: ``[(name, "low"|"high", SpecimenSections), ...]`` with
        one parameter at an end of its :data:`SPECIMEN_PARAMETERS` range."""
        out = []
        for name in names:
            _, lo, hi, _ = SPECIMEN_PARAMETERS[name]
            out += [
                (name, "low", replace(self, **{name: lo})),
                (name, "high", replace(self, **{name: hi})),
            ]
        return out


def laminate_rigidity(layers, nu: float) -> float:
    """Bending rigidity of bonded isotropic layers about their neutral plane [N m].

    Parameters
    ----------
    layers : sequence of (E [Pa], t [m])
        Bottom to top.
    nu : float
        Poisson's ratio of every layer.

    ``D = sum_i E_i (t_i^3 / 12 + t_i (z_i - z_n)^2) / (1 - nu^2)`` with ``z_i`` the
    layer mid-planes and ``z_n = sum E_i t_i z_i / sum E_i t_i``.
    """
    z, mids = 0.0, []
    for _, t in layers:
        mids.append(z + 0.5 * t)
        z += t
    Et = sum(E * t for E, t in layers)
    zn = sum(E * t * m for (E, t), m in zip(layers, mids, strict=True)) / Et
    s = sum(E * (t**3 / 12.0 + t * (m - zn) ** 2) for (E, t), m in zip(layers, mids, strict=True))
    return s / (1.0 - nu**2)


def specimen_sections(
    design,
    specimen: SpecimenSections | None = None,
    strip_width: float = 1e-3,
    stiffness=None,
    facet_bending_factor: float = 100.0,
) -> KreslingSections:
    """The per-region shell sections of the specimen (a :class:`KreslingSections`).

    Parameters
    ----------
    design : bar_hinge.design.KreslingDesign
    specimen : SpecimenSections, optional
        Default :class:`SpecimenSections()`.
    strip_width : float
        Crease strip width ``w`` [m] (> 0); the crease bending rigidity is ``k_c w``.
    stiffness, facet_bending_factor
        The bar-hinge parameters, used only with ``specimen.bending = "bar"`` (the
        bending rigidities of :func:`shell_fe.kresling.sections.kresling_sections`).

    The membrane of every region is the specimen's (isotropic ``E t`` per region, times
    ``membrane_scale``); ``membrane_rigidity`` of the result is the facet's.
    """
    from .sections import kresling_sections

    sp = specimen or SpecimenSections()
    if not (math.isfinite(strip_width) and strip_width > 0):
        raise ValueError(f"strip_width must be > 0 m, got {strip_width}")
    Et_sheet = sp.E * sp.thickness
    Et = {
        "facet": sp.facet_membrane_rigidity,
        "crease": sp.perforation_factor * Et_sheet,
        "mountain": Et_sheet,
        "polygon": sp.polygon_layers * Et_sheet,
    }
    if sp.bending == "bar":
        bar = kresling_sections(design, stiffness, strip_width, facet_bending_factor, sp.nu)
        D = {k: getattr(bar, k).bending_rigidity for k in Et}
    else:
        D = {
            "facet": sp.facet_bending_rigidity,
            "crease": sp.crease_stiffness * strip_width,
            "mountain": sp.sheet_bending_rigidity,
            "polygon": sp.polygon_layers**3 * sp.sheet_bending_rigidity,
        }
    Et = {k: sp.membrane_scale * v for k, v in Et.items()}
    mats = {k: ShellMaterial.from_rigidities(Et[k], D[k], sp.nu) for k in Et}
    P, V, M = design.P, design.V, design.M
    s = 0.5 * (P + V + M)
    a = math.sqrt(4.0 * math.sqrt(max(s * (s - P) * (s - V) * (s - M), 0.0)) / math.sqrt(3.0))
    return KreslingSections(
        facet=mats["facet"],
        crease=mats["crease"],
        polygon=mats["polygon"],
        mountain=mats["mountain"],
        membrane_rigidity=Et["facet"],
        facet_size=a,
        strip_width=strip_width,
    )
