"""The sweep's rows do not change with the speed work (docs/performance.md): regression rows.

Computed with the code before the speed-up (main at e97b994), the sweep defaults
(:class:`SweepConfig`: 2 bend steps, 15 snap steps), four designs spread over the paper's grid.
Every numeric column must agree to 1e-9 relative, the others (status, flags, iteration counts)
exactly; ``runtime_s`` is not compared.  See tests/bar_hinge/test_results_unchanged.py for what
1e-9 means against the solver's tolerance.  Both element kernels are checked (the sweep uses
the compiled one where numba is installed).
"""

from __future__ import annotations

import pytest

from bar_hinge.structure import element_kernel
from comparison.studies.sweep import SweepConfig, evaluate_design
from comparison.studies.sweep.grid import DesignPoint

REL = 1e-9

ROWS = [
    {
        "N": 4,
        "lam": 0.7,
        "L0_mm": 60.0,
        "R_mm": 30.0,
        "status": "ok",
        "K_B1_Nm_per_rad": 2.4364183541483553,
        "K_B0_Nm_per_rad": 1.637980625886333,
        "stiffness_ratio": 1.487452486093953,
        "K_B1_tangent_Nm_per_rad": 2.4407115360009857,
        "K_B0_tangent_Nm_per_rad": 1.6362591727253954,
        "F_snap_N": 1.026437575811427,
        "u_snap_mm": 5.6190977769771715,
        "snap_limit_point": True,
        "bistable": False,
        "F_min_N": 0.9370943549755009,
        "facet_angle_ratio": 1.2649867815187763,
        "L_module0_mm": 120.0,
        "L_module1_mm": 132.46326047637328,
        "iterations": 88,
        "error": "",
    },
    {
        "N": 6,
        "lam": 0.8,
        "L0_mm": 37.0,
        "R_mm": 30.0,
        "status": "ok",
        "K_B1_Nm_per_rad": 2.9718806056462643,
        "K_B0_Nm_per_rad": 0.7612472915165982,
        "stiffness_ratio": 3.903962140509587,
        "K_B1_tangent_Nm_per_rad": 2.983193330959388,
        "K_B0_tangent_Nm_per_rad": 0.7593823716102742,
        "F_snap_N": 3.8440835924238503,
        "u_snap_mm": 10.570156026081078,
        "snap_limit_point": True,
        "bistable": True,
        "F_min_N": -0.6862862509019798,
        "facet_angle_ratio": 2.0245387026363,
        "L_module0_mm": 74.0,
        "L_module1_mm": 113.16418263105086,
        "iterations": 93,
        "error": "",
    },
    {
        "N": 10,
        "lam": 0.9,
        "L0_mm": 15.0,
        "R_mm": 30.0,
        "status": "ok",
        "K_B1_Nm_per_rad": 3.248854455077004,
        "K_B0_Nm_per_rad": 0.15611514283051123,
        "stiffness_ratio": 20.81062987338885,
        "K_B1_tangent_Nm_per_rad": 3.2595476627455393,
        "K_B0_tangent_Nm_per_rad": 0.1369927093834207,
        "F_snap_N": 9.058919999798704,
        "u_snap_mm": 13.980481379240683,
        "snap_limit_point": True,
        "bistable": True,
        "F_min_N": -2.007624407055405,
        "facet_angle_ratio": 5.57232771141015,
        "L_module0_mm": 30.0,
        "L_module1_mm": 111.63893355956384,
        "iterations": 102,
        "error": "",
    },
    {
        "N": 8,
        "lam": 0.75,
        "L0_mm": 20.0,
        "R_mm": 30.0,
        "status": "ok",
        "K_B1_Nm_per_rad": 2.6234061131942803,
        "K_B0_Nm_per_rad": 0.3256556988606827,
        "stiffness_ratio": 8.0557660202857,
        "K_B1_tangent_Nm_per_rad": 2.6424176751025517,
        "K_B0_tangent_Nm_per_rad": 0.3140088533957316,
        "F_snap_N": 3.2888339454219233,
        "u_snap_mm": 12.270325999692863,
        "snap_limit_point": True,
        "bistable": False,
        "F_min_N": 0.4723737512102397,
        "facet_angle_ratio": 3.169420771154324,
        "L_module0_mm": 40.0,
        "L_module1_mm": 94.82210463333138,
        "iterations": 107,
        "error": "",
    },
]


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
@pytest.mark.parametrize("expected", ROWS, ids=lambda r: f"{r['N']}-{r['lam']}-{r['L0_mm']}")
def test_sweep_row_unchanged(expected, kernel):
    with element_kernel(kernel):
        row = evaluate_design(
            DesignPoint(expected["N"], expected["lam"], expected["L0_mm"]), SweepConfig()
        )
    assert row.pop("runtime_s") > 0
    assert set(row) == set(expected)
    for key, value in expected.items():
        if isinstance(value, float):
            assert row[key] == pytest.approx(value, rel=REL, abs=0.0), key
        else:
            assert row[key] == value, key
