"""Classic shell benchmarks on coarse meshes: error bounds and convergence trend.

Fine levels: ``benchmarks/bench_shell_benchmarks.py`` and ``benchmarks/bench_shell_thin.py``
(tables in docs/shell_fe.md).
"""

from __future__ import annotations

import pytest

pytest.importorskip("dolfinx_solver")

import dolfinx_solver  # noqa: F401

from shell_fe import ShellOptions
from shell_fe.verification.linear import pinched_cylinder, scordelis_lo

EXACT = ShellOptions(membrane_integration="full")
#: Converged pinched-cylinder value of the Reissner-Mindlin model (n = 128, both treatments
#: agree to 1e-4; the Kirchhoff series value is 1.8248e-5).
PINCHED_CYLINDER_CONVERGED = 1.8656e-5


def test_scordelis_lo_converges_to_reference():
    """PSRI (default): 1.030, 1.0036, 0.9981 of 0.3024 at n = 8, 16, 32 (n = 4: 1.18)."""
    errors = [scordelis_lo(n).rel_error for n in (8, 16, 32)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] < 0.035
    assert errors[1] < 0.006
    assert errors[2] < 0.003


def test_scordelis_lo_exact_membrane_unchanged():
    """The exactly integrated membrane (membrane_integration="full"): 0.9690, 0.9888, 0.9943."""
    values = [scordelis_lo(n, EXACT).value / 0.3024 for n in (4, 8, 16)]
    assert values == pytest.approx([0.9690, 0.9888, 0.9943], abs=2e-4)


def test_pinched_cylinder_within_bound():
    r16, r32 = pinched_cylinder(16), pinched_cylinder(32)
    assert abs(r16.value / PINCHED_CYLINDER_CONVERGED - 1) < 0.025
    assert abs(r32.value / PINCHED_CYLINDER_CONVERGED - 1) < 0.01
    assert r32.rel_error < 0.03  # against the Kirchhoff value 1.8248e-5
    assert r32.n_dofs > 3.5 * r16.n_dofs


def test_pinched_cylinder_kirchhoff_limit_converges_from_below():
    """With the shear stiffness x100 (the Kirchhoff limit) no locking: monotone from below."""
    options = ShellOptions(shear_correction=100 * 5 / 6)
    values = [pinched_cylinder(n, options).value / 1.8248e-5 for n in (8, 16, 32)]
    assert values[0] < values[1] < values[2] < 1.0
    assert values[2] > 0.95


def test_p2_rotations_converge_on_warped_meshes():
    """P2 rotations integrated exactly converge (with the CR degrees: 1.0010, 1.0093, 1.0158)."""
    options = ShellOptions(rotation_element="P2", membrane_integration="full")
    values = [scordelis_lo(n, options).value / 0.3024 for n in (8, 16, 32)]
    assert values[0] < values[1] < values[2] < 0.998
    assert values[2] > 0.995
