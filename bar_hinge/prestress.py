"""Prestressed modules: crease rest angles away from the tested state (opt-in physics).

The default bar-hinge model (:mod:`bar_hinge.bend`, :mod:`bar_hinge.snap`) builds every
state stress-free: the bend at state (0) starts from a stress-free state (0), the bend at
state (1) and the snap-through from a stress-free state (1).  The physical module is folded
from one flat sheet; its creases are at rest somewhere along the fold, not at both states.
This module puts the rest configuration of the hinges at a chosen point of the fold and
holds the module at the tested length before it is bent or compressed.

Rest configuration
    ``rest_fold = s`` in [0, 1] sets the rest angle of every hinge to
    ``theta_r = theta_(1) + s (theta_(0) - theta_(1))``, with ``theta_(0)``, ``theta_(1)`` the
    dihedral angles of the same hinge in the geometry of state (0) and state (1) (the hinge
    numbering is the same in both; the change is unwrapped to the nearest value, less than
    2.7 rad for the Table designs, and checked to stay below pi along every path).
    ``s = 0``: the creases are at rest at state (1) (fully folded to state (0), the state
    is prestressed); ``s = 1``: at rest at state (0) (today's model at state (0)).
    Rest *lengths* of the bars: the bar lengths of the two stable states are equal (the
    design condition ``m(alpha) = M`` with inextensible valley creases and rigid polygons;
    equal to round-off, 3e-17 m, for the Table designs), so there is no choice to make; the
    rest length of every bar is its length in either state.  Only hinge rest angles carry
    prestress.  No energy term is added: the hinge energy ``0.5 k L (theta - theta_r)**2``
    of :mod:`bar_hinge.elements` is used with other ``theta_r``.

Holding (the fixture)
    The paper's specimens are compressed slightly "so that their initial length equals the
    theoretically predicted resting length" and fixed in the testing machine.  Here the
    module is *held at its tested length*: the bend supports of :mod:`bar_hinge.bend` with
    ``axial="fixed"`` (both end polygon centres held axially, at the distance ``n L``; the
    centres held in ``x, y``; one vertex of the first end polygon held in ``y``; the
    mid-span polygon at ``u_y = 0``).  Everything else is free and relaxes.  The held state
    is found by a homotopy on the rest angles: from the stress-free geometry of the tested
    state, the rest angles are moved to their target in increments, each solved by
    :func:`bar_hinge.solvers.solve_displacement_control` (a Newton solve with zero
    prescribed increments from the previous state); an increment that fails is halved.
    For ``s = 0`` at state (0) the held state is the same equilibrium as the end of a
    compression from the stress-free state (1) under prescribed end displacement
    (``tests/bar_hinge/test_prestress.py`` checks it against that path).

The bend then proceeds as :func:`bar_hinge.bend.three_point_bend` from the held state.
The snap-through (:func:`prestressed_snap`) first relaxes the module at state (1) under
the snap supports at zero load (its own free length), then follows the path with the
arc-length solver.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from .bend import (
    Axial,
    BendResult,
    Support,
    _first_unstable_state,
    bend_boundary_conditions,
    check_bend_input,
    moment_angle_slope,
    stable_bend_path,
)
from .design import DesignError, KreslingDesign
from .kresling import KreslingAssembly, KreslingStiffness, build_assembly
from .snap import SnapResult, _follow_stroke
from .solvers import BoundaryConditions, ConvergenceError, solve_displacement_control

__all__ = [
    "HeldState",
    "fold_rest_angles",
    "held_state",
    "prestressed_assembly",
    "prestressed_bend",
    "prestressed_snap",
]

#: Largest |theta - theta_r| accepted on a path [rad]: the hinge angle is unwrapped around
#: its rest angle, so beyond pi the energy would wrap; keep a margin.
MAX_HINGE_ROTATION = math.pi - 0.2


def _check_fold(rest_fold: float) -> float:
    if isinstance(rest_fold, bool) or not (
        isinstance(rest_fold, int | float) and math.isfinite(rest_fold) and 0 <= rest_fold <= 1
    ):
        raise DesignError(f"rest_fold must be in [0, 1], got {rest_fold!r}")
    return float(rest_fold)


def fold_rest_angles(
    design: KreslingDesign,
    n_modules: int,
    rest_fold: float,
    stiffness: KreslingStiffness | None = None,
) -> np.ndarray:
    """Rest angles [rad] of the hinges of ``n_modules`` modules at the fold point ``rest_fold``.

    ``theta_(1) + s (theta_(0) - theta_(1))`` for every hinge of :func:`build_assembly`
    (the same hinges, in the same order, for either state).
    """
    s = _check_fold(rest_fold)
    st0 = build_assembly(design, [0] * n_modules, stiffness).structure
    st1 = build_assembly(design, [1] * n_modules, stiffness).structure
    if not np.array_equal(st0.hinges, st1.hinges):  # pragma: no cover - topology is fixed
        raise DesignError("the hinges of state (0) and state (1) differ")
    theta0 = st0.rest_angle
    # the angle of each hinge at state (1), unwrapped to the nearest value around state (0)
    theta1 = st0.fold_angles(st1.nodes.ravel() - st0.nodes.ravel())
    return theta1 + s * (theta0 - theta1)


def prestressed_assembly(
    design: KreslingDesign,
    state: int,
    rest_fold: float,
    *,
    n_modules: int = 2,
    stiffness: KreslingStiffness | None = None,
) -> KreslingAssembly:
    """``n_modules`` modules in the geometry of ``state`` with the rest angles of ``rest_fold``.

    The nodes (the reference for displacements) are the geometry of ``state``; that
    geometry is an equilibrium only if ``rest_fold`` is ``1 - state``.
    """
    assembly = build_assembly(design, [state] * n_modules, stiffness)
    rest = fold_rest_angles(design, n_modules, rest_fold, stiffness)
    return replace(assembly, structure=replace(assembly.structure, rest_angle=rest))


@dataclass(frozen=True)
class HeldState:
    """An equilibrium of a prestressed structure under fixed supports.

    Attributes
    ----------
    assembly : KreslingAssembly
        The prestressed assembly (nodes in the geometry of the tested state).
    u : (n_dofs,) array
        Displacement from that geometry [m].
    residual : float
        Norm of the out-of-balance force on the free DOFs [N].
    reactions : (n_dofs,) array
        Internal force [N] (the support reactions on the constrained DOFs).
    increments : int
        Homotopy increments used.
    stable : bool
        Whether the tangent on the free DOFs is positive definite.
    max_rotation : float
        Largest ``|theta - theta_r|`` [rad].
    """

    assembly: KreslingAssembly
    u: np.ndarray
    residual: float
    reactions: np.ndarray
    increments: int
    stable: bool
    max_rotation: float


def held_state(
    assembly: KreslingAssembly,
    bc: BoundaryConditions,
    *,
    u0: np.ndarray | None = None,
    n_increments: int = 4,
    min_increment: float = 1.0 / 256.0,
    rtol: float = 1e-10,
) -> HeldState:
    """Equilibrium of ``assembly`` under ``bc`` (prescribed DOFs held at their value in ``u0``).

    Homotopy on the rest angles from the angles of the geometry ``X + u0`` (where that
    state is stress-free in the hinges) to the assembly's rest angles, in ``n_increments``
    equal increments at first; a failed increment is halved down to ``min_increment``.
    Raises :class:`ConvergenceError` if it fails or ends on an unstable state.
    """
    structure = assembly.structure
    n = structure.n_dofs
    u = np.zeros(n) if u0 is None else np.array(u0, dtype=float)
    start = structure.fold_angles(u)
    target = structure.rest_angle
    hold = replace(bc, prescribed_values=np.zeros(len(bc.prescribed)), load=None)
    t, dt, count = 0.0, 1.0 / n_increments, 0
    path = None
    while t < 1.0 - 1e-14:
        trial = min(1.0, t + dt)
        st = replace(structure, rest_angle=start + trial * (target - start))
        try:
            path = solve_displacement_control(st, hold, 1, rtol=rtol, u0=u, adaptive=False)
        except ConvergenceError:
            if dt <= min_increment:
                raise
            dt *= 0.5
            continue
        u, t, count = path.displacements[-1], trial, count + 1
        dt = min(2.0 * dt, 1.0 / n_increments)
    f = structure.internal_force(u)
    free = hold.free(n)
    residual = float(np.linalg.norm(f[free]))
    stable = _first_unstable_state(assembly, hold, path) is None if path is not None else True
    rotation = float(np.abs(structure.fold_angles(u) - target).max())
    if not stable:
        raise ConvergenceError(
            "the held prestressed state is not a stable equilibrium (tangent not positive "
            "definite on the free DOFs)",
            step=count,
            iteration=0,
            residual=residual,
            load_factor=0.0,
        )
    if rotation > MAX_HINGE_ROTATION:
        raise ConvergenceError(
            f"a hinge turns {rotation:.3f} rad from its rest angle (> {MAX_HINGE_ROTATION:.3f}):"
            " beyond the unwrapping range of the hinge angle",
            step=count,
            iteration=0,
            residual=residual,
            load_factor=0.0,
        )
    return HeldState(assembly, u, residual, f, count, stable, rotation)


def prestressed_bend(
    design: KreslingDesign,
    state: int,
    rest_fold: float,
    *,
    n_modules: int = 2,
    stiffness: KreslingStiffness | None = None,
    y_max: float = 5e-3,
    n_steps: int = 4,
    axial: Axial = "fixed",
    support: Support = "axis",
    rtol: float = 1e-9,
    max_refinements: int = 2,
) -> tuple[BendResult, HeldState]:
    """Three-point bend of a prestressed assembly held at its tested length.

    As :func:`bar_hinge.bend.three_point_bend` (same supports, load, ``K_B`` definitions),
    but the hinges are at rest at ``rest_fold`` (see the module docstring) and the bend
    starts from the held equilibrium (:func:`held_state` under the bend supports with the
    mid-span polygon at ``u_y = 0``).  ``axial="fixed"`` (default) holds the length as the
    fixture does; with ``axial="free"`` the roller end slides, and the module relaxes to
    its own free length first.  ``K_B_tangent`` is the tangent of the held state.

    Returns the bend result (its ``path`` starts at the held state) and the held state.
    """
    L = check_bend_input(design, state, n_modules, y_max)
    t0 = time.perf_counter()
    assembly = prestressed_assembly(
        design, state, rest_fold, n_modules=n_modules, stiffness=stiffness
    )
    bc, pushed = bend_boundary_conditions(assembly, y_max, axial, support)
    held = held_state(assembly, bc)
    path, steps = stable_bend_path(
        assembly,
        bc,
        n_steps,
        y_max=y_max,
        rtol=rtol,
        max_refinements=max_refinements,
        u0=held.u,
        what="prestressed bend",
    )
    structure = assembly.structure
    rotation = max(
        float(np.abs(structure.fold_angles(u) - structure.rest_angle).max())
        for u in path.displacements
    )
    if rotation > MAX_HINGE_ROTATION:
        raise ConvergenceError(
            f"a hinge turns {rotation:.3f} rad from its rest angle on the bend path",
            step=steps,
            iteration=0,
            residual=0.0,
            load_factor=1.0,
        )
    y = path.load_factor * y_max
    # the force of the bend: the change of the pushed polygon's reaction from the held state
    force = -(path.reactions[:, pushed] - path.reactions[0, pushed]).sum(axis=1)
    moment = force * L
    angle = np.arctan(y / L)
    K_tan = L * L * _held_slope(assembly, bc, pushed, y_max, held.u)
    result = BendResult(
        state=int(state),
        y=y,
        force=force,
        moment=moment,
        angle=angle,
        module_length=L,
        K_B_tangent=K_tan,
        K_B_secant=float(moment[-1] / angle[-1]),
        K_B_fit=moment_angle_slope(angle, moment),
        iterations=path.total_iterations,
        runtime=time.perf_counter() - t0,
        path=path,
        assembly=assembly,
        axial=axial,
        support=support,
    )
    return result, held


def _held_slope(
    assembly: KreslingAssembly,
    bc: BoundaryConditions,
    pushed: np.ndarray,
    y_max: float,
    u: np.ndarray,
) -> float:
    """dF/dy at the held state from its tangent stiffness (static condensation) [N/m]."""
    structure = assembly.structure
    _, K = structure.force_and_stiffness(u)
    K = K.toarray()
    free = bc.free(structure.n_dofs)
    u_p = bc.prescribed_values / y_max
    u_f = -np.linalg.solve(K[np.ix_(free, free)], K[np.ix_(free, pushed)] @ u_p)
    reaction = K[np.ix_(pushed, free)] @ u_f + K[np.ix_(pushed, pushed)] @ u_p
    return float(-reaction.sum())


def prestressed_snap(
    design: KreslingDesign,
    rest_fold: float,
    *,
    stiffness: KreslingStiffness | None = None,
    stroke_fraction: float = 1.0,
    n_target_steps: int = 40,
    rtol: float = 1e-9,
    max_steps: int = 2000,
) -> SnapResult:
    """Axial snap-through of one module whose hinges are at rest at ``rest_fold``.

    The supports and load of :func:`bar_hinge.snap.axial_snap_through`.  The module is
    first relaxed at state (1) at zero load (its top polygon free axially; for
    ``rest_fold = 0`` this is the stress-free state (1) itself), then compressed along the
    arc-length path.  ``u`` is the shortening from the geometry of state (1), so the path
    starts at the relaxed state's shortening; the force is the applied compressive force.
    Raises :class:`ConvergenceError` when there is no stable state near (1): the relaxed
    state is unstable, or the unloaded module relaxes by more than half the stroke.
    """
    if not (0.0 < stroke_fraction <= 1.0):
        raise ValueError(f"stroke_fraction must be in (0, 1], got {stroke_fraction}")
    if n_target_steps < 4:
        raise ValueError(f"n_target_steps must be >= 4, got {n_target_steps}")
    t0 = time.perf_counter()
    assembly = prestressed_assembly(design, 1, rest_fold, n_modules=1, stiffness=stiffness)
    structure = assembly.structure
    top = assembly.n_rings - 1
    fixed = np.concatenate([assembly.ring_dofs(0), assembly.ring_dofs(top, (0, 1))])
    top_z = assembly.ring_dofs(top, (2,))
    load = np.zeros(structure.n_dofs)
    load[top_z] = -1.0 / len(top_z)
    bc = BoundaryConditions(fixed=fixed, load=load)
    stroke = design.module_length(1) - design.module_length(0)
    target = stroke_fraction * stroke
    relaxed = held_state(assembly, BoundaryConditions(fixed=fixed)).u

    def shortening(u: np.ndarray) -> float:
        return float(-u[top_z].mean())

    if shortening(relaxed) > 0.5 * stroke:
        raise ConvergenceError(
            f"no stable state near (1): the unloaded module relaxes to a shortening of "
            f"{shortening(relaxed) * 1e3:.2f} mm, more than half the stroke "
            f"({stroke * 1e3:.2f} mm); it is not bistable",
            step=0,
            iteration=0,
            residual=0.0,
            load_factor=0.0,
        )

    free = bc.free(structure.n_dofs)
    _, K = structure.force_and_stiffness(relaxed)
    u_unit = np.linalg.solve(K.toarray()[np.ix_(free, free)], load[free])
    compliance = -u_unit[np.searchsorted(free, top_z)].mean()
    if not (math.isfinite(compliance) and compliance > 0):
        raise ConvergenceError(
            "the relaxed module has no positive axial stiffness at state (1)",
            step=0,
            iteration=0,
            residual=0.0,
            load_factor=0.0,
        )
    dlam0 = (target - shortening(relaxed)) / n_target_steps / compliance
    return _follow_stroke(
        structure, bc, top_z, stroke, target, dlam0, max_steps, rtol, t0, assembly, u0=relaxed
    )
