"""The specimen sections: a uniformly bent crease strip gives k_c, a reinforced facet its D."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401

from bar_hinge.design import KreslingDesign
from shell_fe import Fix, at_point, on_marker, solve_shell
from shell_fe.kresling.specimen import (
    SPECIMEN_PARAMETERS,
    SpecimenSections,
    laminate_rigidity,
    specimen_sections,
)
from shell_fe.verification.linear import rectangle_mesh

DESIGN = KreslingDesign.from_mm(8, 30, 30, 0.8)


def _cylindrical_bend_energy(material, width: float, length: float, theta: float) -> float:
    """FE strain energy [J] of a flat strip ``width x length`` whose two long edges
    (``x = 0``, ``x = width``) are turned by ``+-theta/2`` about the fold (y) axis: a
    uniform curvature ``theta / width`` across the strip, the anticlastic curvature held
    (``theta_x = 0``), as in a crease between two facets."""
    sm = rectangle_mesh(width, length, 4, 6)
    every = on_marker(lambda x: np.ones(x.shape[1], bool), dim=2)
    fixes = [
        Fix(at_point((0, 0, 0))),
        Fix(at_point((width, 0, 0)), "u", (1, 2)),
        Fix(at_point((0, length, 0)), "u", (0, 2)),
        Fix(every, "theta", (0,)),
        Fix(on_marker(lambda x: np.isclose(x[0], 0.0)), "theta", (1,), 0.5 * theta),
        Fix(on_marker(lambda x: np.isclose(x[0], width)), "theta", (1,), -0.5 * theta),
    ]
    return solve_shell(sm, material, fixes).strain_energy


@pytest.mark.parametrize("w", [0.5e-3, 1e-3, 2e-3])
def test_specimen_crease_strip_bent_uniformly_gives_k_c(w):
    """Moment per unit rotation of a crease strip = k_c * length, to 1e-6 (a uniform
    curvature is exact for the element; the bound covers the solver)."""
    sp = SpecimenSections(crease_stiffness=0.036)
    crease = specimen_sections(DESIGN, sp, strip_width=w).crease
    length, theta = 20e-3, 0.02
    U = _cylindrical_bend_energy(crease, w, length, theta)
    moment = 2.0 * U / theta  # M = dU/dtheta for U = M theta / 2
    assert moment / theta == pytest.approx(sp.crease_stiffness * length, rel=1e-6)
    assert crease.E * crease.thickness == pytest.approx(
        sp.perforation_factor * sp.E * sp.thickness, rel=1e-12
    )


def test_reinforced_facet_gives_the_laminate_D():
    """Sheet + panel (two bonded layers): D = E (t1 + t2)^3 / (12 (1 - nu^2)) for equal
    moduli; the FE facet section bent uniformly stores D kappa^2 / 2 per unit area."""
    sp = SpecimenSections(panel_thickness_factor=1.5)
    t = sp.thickness
    D = sp.E * (2.5 * t) ** 3 / (12 * (1 - sp.nu**2))
    assert sp.facet_bending_rigidity == pytest.approx(D, rel=1e-12)
    facet = specimen_sections(DESIGN, sp).facet
    assert facet.bending_rigidity == pytest.approx(D, rel=1e-12)
    assert facet.E * facet.thickness == pytest.approx(2.5 * sp.E * t, rel=1e-12)
    width, length, theta = 10e-3, 30e-3, 0.01
    energy = _cylindrical_bend_energy(facet, width, length, theta)
    assert energy == pytest.approx(0.5 * D * (theta / width) ** 2 * width * length, rel=1e-6)


def test_laminate_of_unequal_layers_about_its_neutral_plane():
    # a stiff thin layer on a soft thick one: the parallel-axis sum about z_n, by hand
    E1, t1, E2, t2, nu = 1e9, 2e-4, 4e9, 1e-4, 0.3
    zn = (E1 * t1 * t1 / 2 + E2 * t2 * (t1 + t2 / 2)) / (E1 * t1 + E2 * t2)
    ref = (
        E1 * (t1**3 / 12 + t1 * (t1 / 2 - zn) ** 2)
        + E2 * (t2**3 / 12 + t2 * (t1 + t2 / 2 - zn) ** 2)
    ) / (1 - nu**2)
    assert laminate_rigidity([(E1, t1), (E2, t2)], nu) == pytest.approx(ref, rel=1e-12)


def test_specimen_regions_and_ranges():
    sp = SpecimenSections()
    assert sp.thickness == pytest.approx(0.150 / 700.0)
    s = specimen_sections(DESIGN, sp)
    # mountain banks: the bare sheet; polygons: one layer of it
    for m in (s.mountain, s.polygon):
        assert m.bending_rigidity == pytest.approx(sp.sheet_bending_rigidity, rel=1e-12)
        assert m.E * m.thickness == pytest.approx(sp.E * sp.thickness, rel=1e-12)
    for name, (unit, lo, hi, source) in SPECIMEN_PARAMETERS.items():
        default = getattr(sp, name)
        assert lo <= default <= hi, name
        assert unit
        assert source
    names = [(n, e) for n, e, _ in sp.extremes()]
    assert len(names) == 8
    assert {getattr(v, n) for n, _, v in sp.extremes() if n == "E"} == {2e9, 4e9}
    with pytest.raises(ValueError, match="perforation_factor"):
        SpecimenSections(perforation_factor=1.5)
    with pytest.raises(ValueError, match="density"):
        SpecimenSections(density=-1.0)
    with pytest.raises(ValueError, match="bending"):
        SpecimenSections(bending="nope")
    assert math.isfinite(s.facet.thickness)


def test_bar_bending_variant_keeps_the_bar_rigidities():
    from shell_fe.kresling.sections import kresling_sections

    sp = SpecimenSections(bending="bar")
    s = specimen_sections(DESIGN, sp)
    bar = kresling_sections(DESIGN, nu=sp.nu)
    for region in ("facet", "crease", "mountain", "polygon"):
        assert getattr(s, region).bending_rigidity == pytest.approx(
            getattr(bar, region).bending_rigidity, rel=1e-12
        )


def test_bend_refuses_bad_sections_before_meshing():
    from shell_fe.kresling.bend import kresling_bend_fe

    with pytest.raises(ValueError, match="sections must be"):
        kresling_bend_fe(DESIGN, 1, sections="paper")
    with pytest.raises(ValueError, match="membrane applies to sections='bar' only"):
        kresling_bend_fe(DESIGN, 1, sections="specimen", membrane="isotropic")
