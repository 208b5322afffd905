"""Arc-length path following (shell_fe.continuation.arc_length) on the hinged roof, and the FE snap.

The roof of Sze, Liu & Lo (2004, section 3.6) on the coarse 8x8 full-panel mesh: the first
limit point against the published one (measured: t = 6.35 within 0.03 % / 0.35 % in
P / W, t = 12.7 within 1.5 % / 4.4 %, the coarse-mesh error; docs/shell_fe_snap.md).
About 25 s on the shared 2-core machine (both roofs).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from shell_fe.continuation.arc_length import ArcLengthOptions
from shell_fe.kresling.snap import kresling_snap_fe, snap_summary
from shell_fe.verification.snap import hinged_roof


@functools.cache
def _thin_roof():
    """The thin roof on 8x8 with the default options (computed once, read by three tests)."""
    return hinged_roof(
        8, 8, 6.35, w_max=30.0, arc_length=0.25, arc=ArcLengthOptions(1.0, max_arc_factor=2.0)
    )


def test_roof_thin_limit_point_and_snap_back():
    r = _thin_roof()
    assert r.P_error < 5e-3  # observed 4e-4
    # W at the (flat) maximum is located to the step resolution only: 0.35 % here, 3.3 %
    # on 16x16 (docs/shell_fe_snap.md)
    assert r.W_error < 5e-2
    assert r.snap_back  # the deflection turns back after the limit point
    assert r.P.min() < 0  # the path passes through negative loads
    # the inertia: 0 negative pivots at the start, some on the unstable branch, 0 at the end
    assert r.negative_pivots[0] == 0
    assert r.negative_pivots.max() >= 1
    assert r.negative_pivots[-1] == 0
    assert r.W[-1] >= 30.0


def test_roof_thin_limit_point_with_the_snaps_drilling_length():
    """The snap's drilling penalty (``SNAP_OPTIONS``: the smallest height as its length)
    on the thin roof: the limit point against the published one as with the default
    (the cell diameter; this mesh's elements have an aspect ratio of 1.2, so the two
    lengths differ by a factor of about 2).  Measured: P_lim 585.82 against 585.72 (error
    0.013 % against 0.030 %)."""
    from dataclasses import replace

    from shell_fe import ShellOptions
    from shell_fe.kresling.snap import SNAP_OPTIONS

    options = replace(ShellOptions(), drilling_length=SNAP_OPTIONS.drilling_length)
    r = hinged_roof(8, 8, 6.35, w_max=30.0, arc_length=0.25,
                    arc=ArcLengthOptions(1.0, max_arc_factor=2.0), options=options)  # fmt: skip
    assert r.P_error < 5e-3
    assert r.P_limit == pytest.approx(_thin_roof().P_limit, rel=2e-3)
    assert r.snap_back


def _thick_roof(control="load"):
    return hinged_roof(
        8,
        8,
        12.7,
        w_max=20.0,
        arc_length=0.25,
        arc=ArcLengthOptions(1.0, max_arc_factor=2.0),
        control=control,
    )


def test_roof_thick_limit_point():
    r = _thick_roof()
    assert r.P_error < 3e-2  # observed 1.5 % (coarse mesh)
    assert r.W_error < 8e-2  # observed 4.4 %
    i = int(np.argmax(r.P))
    assert r.negative_pivots[: i + 1].max() <= 1
    assert np.all(np.diff(r.P[i:]) < 0) or r.P[-1] < r.P[i]  # the force falls after it


def test_roof_thick_displacement_control_equals_load_control():
    """The arc length with lambda scaling the prescribed central deflection (the control of
    the Kresling snap; K_fc g by a forward difference) follows the same path: the reaction
    has the same limit point (observed 1e-15 relative), and under displacement control the
    tangent stays positive definite through it (the load limit is no limit of ``W``; later
    the displacement-controlled path has one negative pivot on two states, a bifurcation)."""
    ld, dc = _thick_roof("load"), _thick_roof("displacement")
    assert dc.P_limit == pytest.approx(ld.P_limit, rel=1e-8)
    assert dc.W_limit == pytest.approx(ld.W_limit, rel=1e-8)
    i = int(np.argmax(ld.P))
    assert ld.negative_pivots[i + 1] == 1  # load control: one negative pivot past the limit
    assert dc.negative_pivots[: i + 2].max() == 0  # displacement control: none there


def test_arc_length_options_refused():
    with pytest.raises(ValueError, match="arc_length"):
        ArcLengthOptions(0.0)
    with pytest.raises(ValueError, match="predictor"):
        ArcLengthOptions(1.0, predictor="linear")
    with pytest.raises(ValueError, match="desired_iterations"):
        ArcLengthOptions(1.0, desired_iterations=30, max_iterations=20)


def test_snap_summary_cubic():
    # F = u (u - 1) (u - 2): peak at u = 1 - 1/sqrt(3), F = 2 / (3 sqrt(3)); zero at u = 1, 2
    u = np.linspace(0.0, 2.2, 221)
    F = u * (u - 1) * (u - 2)
    F_snap, u_snap, F_min, bistable, u0 = snap_summary(u, F)
    assert F_snap == pytest.approx(2 / (3 * np.sqrt(3)), rel=1e-6)
    assert u_snap == pytest.approx(1 - 1 / np.sqrt(3), abs=1e-4)  # parabola on a cubic
    assert F_min == pytest.approx(-2 / (3 * np.sqrt(3)), rel=1e-3)
    assert bistable
    assert u0 == pytest.approx(2.0, abs=1e-9)  # the stable zero (F back from < 0 to >= 0)
    _, _, _, bi, u0 = snap_summary(u[:80], F[:80] + 1.0)
    assert not bi
    assert u0 is None


def test_snap_summary_skips_a_switch_drop_the_force_climbs_back_from():
    """A branch switch just before the peak (the force drops at one shortening, then rises
    above its value before the drop): F_snap is the peak after it, as on the eight-across
    level of the mesh study (two switches before the peak: docs/shell_fe_snap.md, "F_snap of
    (8, 0.8, 30): mesh study and error estimate"); a switch drop the force does not recover
    from is the limit point."""
    u = np.linspace(0.0, 2.0, 41)
    F = 1.0 - (u - 1.0) ** 2  # peak 1 at u = 1
    k = 16  # u = 0.8, F = 0.96
    u_sw = np.insert(u, k + 1, u[k])
    F_sw = np.insert(F, k + 1, F[k] - 0.02)  # the switch lands 0.02 N lower
    F_snap, u_snap, *_ = snap_summary(u_sw, F_sw)
    assert F_snap == pytest.approx(1.0, rel=1e-12)  # the parabola on a parabola: exact
    assert u_snap == pytest.approx(1.0, rel=1e-12)
    F_drop = F_sw.copy()
    F_drop[k + 1 :] -= 0.1  # the force never climbs back above F[k]
    F_snap, u_snap, *_ = snap_summary(u_sw, F_drop)
    assert F_snap == F[k]
    assert u_snap == u[k]


def test_snap_arguments_refused():
    from bar_hinge.design import KreslingDesign

    d = KreslingDesign.from_mm(8, 50.0, 30.0, 0.8)
    with pytest.raises(ValueError, match="method"):
        kresling_snap_fe(d, method="riks")
    with pytest.raises(ValueError, match="stroke_factor"):
        kresling_snap_fe(d, stroke_factor=2.5)
    with pytest.raises(ValueError, match="n_steps"):
        kresling_snap_fe(d, n_steps=2)
    with pytest.raises(ValueError, match="switch_fraction"):
        kresling_snap_fe(d, switch_fraction=1.5)


def test_snap_scene_meshes_the_strip_ends_it_is_given():
    """``strip_end`` reaches the mesh of the snap scene (and is refused without
    ``strip_along``, naming the parameter)."""
    from bar_hinge.design import KreslingDesign
    from shell_fe.kresling.snap import snap_scene

    d = KreslingDesign.from_mm(8, 30.0, 30.0, 0.8)
    kw = dict(h=48e-3, strip_width=1e-3, strip_along=24e-3, vertex_size=62.5e-6)
    plain = snap_scene(d, 1e-3, **kw)[6]
    ended = snap_scene(d, 1e-3, strip_end=5e-4, **kw)[6]
    assert plain.layout.strip_end is None
    assert ended.layout.strip_end == 5e-4
    assert not any(p.strip_end for p in plain.layout.patches)
    assert sum(p.strip_end for p in ended.layout.patches) > 0
    assert ended.n_triangles > plain.n_triangles
    with pytest.raises(ValueError, match="strip_end"):
        kresling_snap_fe(d, strip_along=None, strip_end=5e-4)


@pytest.mark.slow
def test_kresling_fe_snap_passes_the_limit_point():
    """(8, 0.8, 30), R = 30 mm, h = 48 mm ungraded (7497 DOFs), displacement control to 0.4 of the
    stroke in 6 steps: the force rises to a limit point and falls after it.  F_snap on this
    mesh with 16 steps: 4.8367 N at 13.12 mm (the 6-step parabola: 4.8340 N; with the
    drilling length of the cell diameter instead of the snap's smallest height, 4.7815 N:
    docs/shell_fe_snap.md, "The drilling length of the snap"); the mesh study
    (docs/shell_fe_snap.md, "F_snap of (8, 0.8, 30): mesh study and error estimate") puts
    the fine-mesh value lower."""
    from bar_hinge.design import KreslingDesign

    d = KreslingDesign.from_mm(8, 30.0, 30.0, 0.8)
    r = kresling_snap_fe(
        d,
        method="displacement",
        stroke_factor=0.4,
        n_steps=6,
        h=48e-3,
        strip_along=24e-3,
        vertex_size=None,
    )
    i = int(np.argmax(r.force))
    assert 0 < i < len(r.force) - 1  # an interior maximum: the limit point
    assert np.all(np.diff(r.force[: i + 1]) > 0)
    assert np.all(np.diff(r.force[i:]) < 0)  # the force decreases after it
    assert r.F_snap == pytest.approx(4.8367, rel=3e-2)
    assert 8e-3 < r.u_snap < 18e-3
    assert r.energy.total()[i] > 0
    assert np.all(r.negative_pivots == 0)  # stable under displacement control up to here
    assert r.complete


@pytest.mark.slow
def test_roof_two_ranks_match_serial():
    """The arc-length path under mpiexec -n 2 equals the serial one (observed 2e-15)."""
    from ._mpi import run_two_ranks

    par = run_two_ranks("_parallel_case_snap", timeout=300)
    ser = _thin_roof()
    assert par["P_limit"] == pytest.approx(ser.P_limit, rel=1e-8)
    assert par["W_limit"] == pytest.approx(ser.W_limit, rel=1e-8)
    np.testing.assert_allclose(par["P"], ser.P, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(par["W"], ser.W, rtol=1e-8, atol=1e-10)
    assert par["negative_pivots"] == [int(n) for n in ser.negative_pivots]


@pytest.mark.slow
def test_kresling_fe_snap_resumes_from_checkpoint(tmp_path):
    """An FE snap interrupted by its step limit and resumed from its checkpoint follows the
    path of the uninterrupted run (u, F to 1e-10; the same pivot counts, switches and
    iteration totals): once in the arc-length phase (after 1 step) and once in the
    displacement steps after the branch switch; a checkpoint of other options is refused."""
    from dataclasses import replace

    from bar_hinge.design import KreslingDesign
    from shell_fe.kresling.snap import default_arc_options

    d = KreslingDesign.from_mm(8, 30.0, 30.0, 0.8)
    kw = dict(
        stroke_factor=0.62,
        n_steps=20,
        h=48e-3,
        strip_along=24e-3,
        vertex_size=None,
        allow_partial=True,
    )
    arc = default_arc_options()
    ref = kresling_snap_fe(d, **kw)
    assert ref.complete
    assert len(ref.switches) == 1
    assert "displacement steps" in ref.method
    # the second limit: the arc-length steps to the switch and two displacement steps
    # after it (derived from the path, whose step count round-off may change: 15 and 16
    # arc-length steps were seen on two machines)
    at_switch = int(np.argmin(np.abs(ref.u - 1e-3 * ref.switches[0]["u_mm"])))
    arc_steps = at_switch - 2  # the displacement phase: states 0-2 (2 steps)
    for limit, ck in ((1, tmp_path / "arc.npz"), (arc_steps + 2, tmp_path / "disp.npz")):
        part = kresling_snap_fe(d, arc=replace(arc, max_steps=limit), checkpoint=ck, **kw)
        assert ck.exists()
        assert not part.complete
        assert len(part.u) < len(ref.u)
        res = kresling_snap_fe(d, checkpoint=ck, **kw)
        assert len(res.u) == len(ref.u)
        np.testing.assert_allclose(res.u, ref.u, rtol=0, atol=1e-10 * ref.u.max())
        np.testing.assert_allclose(res.force, ref.force, rtol=0, atol=1e-10 * ref.force.max())
        assert list(res.negative_pivots) == list(ref.negative_pivots)
        assert res.newton_iterations == ref.newton_iterations
        assert len(res.switches) == len(ref.switches)
        assert res.energy.values.shape == ref.energy.values.shape
    assert len(part.switches) == 1  # the second one stopped after the switch
    with pytest.raises(ValueError, match="fingerprint"):
        kresling_snap_fe(d, checkpoint=ck, **{**kw, "stroke_factor": 0.5})


@pytest.mark.slow
def test_kresling_fe_snap_whole_path_with_branch_switching():
    """(8, 0.8, 30), h = 48 mm ungraded (7497 DOFs), the default method: the whole stroke
    (1.1 x L_(1) - L_(0)) through the limit point, a loss of stability of the followed
    branch bridged by a branch switch (a jump of the force at nearly fixed shortening) and
    the stiffening at the end of the stroke; every state stable except isolated ones each
    followed by the stable state at their shortening.  Measured (40 target steps,
    ``SNAP_OPTIONS``: docs/shell_fe_snap.md, "The Kresling snap scene"): F_snap 4.8337 N at
    13.30 mm (the displacement-control study of 16 steps: 4.8367 N), one switch at 29.23 mm
    (3.373 -> 1.666 N), then displacement steps; F_min 0.4075 N (this coarse ungraded mesh
    is not bistable, the graded meshes are: docs/shell_fe_snap.md), 58 states, 305
    iterations, about 10-15 s.  With the cell diameter as the drilling length and 20 steps:
    F_snap 4.7820 N, F_min 0.1047 N, one switch at 23.71 mm."""
    from bar_hinge.design import KreslingDesign

    d = KreslingDesign.from_mm(8, 30.0, 30.0, 0.8)
    r = kresling_snap_fe(
        d, h=48e-3, strip_along=24e-3, n_steps=40, vertex_size=None, allow_partial=True
    )
    assert r.complete
    assert r.u[-1] >= 1.1 * r.stroke * (1 - 1e-9)
    assert r.F_snap == pytest.approx(4.8367, rel=2e-3)
    assert 11e-3 < r.u_snap < 14e-3
    assert len(r.switches) >= 1
    assert all(sw["converged"] for sw in r.switches)
    drops = [sw["F_before_N"] - sw["F_after_N"] for sw in r.switches]
    assert max(drops) > 1.0  # a real jump, not a displacement step
    for sw in r.switches:  # eigenpairs only where the perturbation needed them
        needed = sw["negative_pivots_before"] > 0 or not sw.get("unperturbed", True)
        assert ("eigenvalues" in sw) == needed
    neg = r.negative_pivots
    for i in np.flatnonzero(neg > 0):
        assert neg[i + 1] == 0
        assert r.u[i + 1] == pytest.approx(r.u[i])
    assert r.F_min == pytest.approx(0.4075, rel=0.2)
    assert r.force[-1] > r.F_min + 5.0  # the end of the stroke: the module stiffens
    assert r.energy.values.shape[0] == len(r.u)


@pytest.mark.slow
def test_kresling_fe_snap_two_ranks_match_serial():
    """The first states of the Kresling FE snap under mpiexec -n 2 against the serial ones:
    the displacement phase (4 steps) and three arc-length steps, every state equal (1e-8).
    No step of this prefix has a failing attempt.  Where one has, how many iterations a
    failing attempt takes before it is given up depends on round-off (and enters the step
    control), so the later parallel states may be other points of the same path
    (docs/shell_fe_snap.md, "MPI"; measured on this case with the cell diameter as the
    drilling length and 10 target steps, whose second arc-length step failed twice: on the
    cubic through the serial states within 4e-6 and 2.4e-5 of the force)."""
    from ._mpi import load_case, run_two_ranks

    par = run_two_ranks("_parallel_case_kresling_snap")
    ser = load_case("_parallel_case_kresling_snap").prefix()
    assert par["n_dofs"] == ser["n_dofs"]
    assert len(par["u"]) == len(ser["u"]) == 8  # 4 displacement and 3 arc-length steps
    np.testing.assert_allclose(par["u"], ser["u"], rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(par["F"], ser["F"], rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(par["energy"], ser["energy"], rtol=1e-8, atol=1e-14)
    assert par["negative_pivots"] == ser["negative_pivots"]
