"""Cross-validation: bar-hinge against the shell FE reference, the four Table designs.

Both models are linear here (bar-hinge tangent K_B at y -> 0, linear FE) and describe one
object: the FE sections derive from the bar-hinge categories (docs/shell_fe.md). The FE runs
on the coarsest mesh of MESH_LEVELS["full"] to stay fast; on the converged meshes the ratio
FE / bar-hinge is 0.60-0.75 (docs/shell_fe.md), on this mesh it is measured 0.60-0.76.
The FE is the softer model: a bar-hinge facet is a constant-strain triangle, which bounds
the continuum facet with the same membrane tensor from above.
"""

from __future__ import annotations

import pytest

from bar_hinge.bend import three_point_bend
from bar_hinge.design import TABLE_DESIGNS, KreslingDesign

pytestmark = pytest.mark.fe


@pytest.fixture(scope="module")
def both_models():
    from shell_fe.kresling.bend import MESH_LEVELS, kresling_bend_fe, mesh_level_kwargs

    level = mesh_level_kwargs(MESH_LEVELS["full"][0])
    out = {}
    for key in TABLE_DESIGNS:
        N, lam, L0 = key
        d = KreslingDesign.from_mm(N, 30.0, L0, lam)
        out[key] = {
            s: (
                three_point_bend(d, s).K_B_tangent,
                kresling_bend_fe(d, s, strip_width=1e-3, **level).K_B,
            )
            for s in (0, 1)
        }
    return out


def test_fe_over_bar_hinge_is_within_the_measured_band(both_models):
    """FE / bar-hinge in [0.55, 0.85] for all eight cases (measured 0.60-0.76 here)."""
    for key, per_state in both_models.items():
        for s, (bh, fe) in per_state.items():
            assert 0.55 < fe / bh < 0.85, (key, s, fe / bh)


def test_the_models_agree_on_the_stiffness_ratio(both_models):
    """The ratio K_B(1)/K_B(0) of the two models agrees within 25% (measured 0.5-17%):
    the FE/bar-hinge factor is nearly the same at both states."""
    for key, v in both_models.items():
        r_bh = v[1][0] / v[0][0]
        r_fe = v[1][1] / v[0][1]
        assert r_fe == pytest.approx(r_bh, rel=0.25), key


def test_the_models_order_the_designs_alike(both_models):
    ratio_fe = {k: v[1][1] / v[0][1] for k, v in both_models.items()}
    ratio_bh = {k: v[1][0] / v[0][0] for k, v in both_models.items()}
    assert sorted(ratio_fe, key=ratio_fe.get) == sorted(ratio_bh, key=ratio_bh.get)
