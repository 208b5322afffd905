"""Axial snap-through of one Kresling module in the geometrically nonlinear shell model.

The scene of :func:`bar_hinge.snap.axial_snap_through` in FE: one module (two cells of
opposite chirality, rings 0, 1, 2), built stress-free at state (1), the sections, the
bar-consistent membrane and the mesh rule of the FE bend (:mod:`shell_fe.kresling.scene`).

Supports (as the bar-hinge scene):

* bottom end polygon ``end_polygon_0``: every displacement of its plate fixed (the bar-hinge
  scene clamps every bottom node); rotations free;
* top end polygon ``end_polygon_2``: ``u_x = u_y = 0`` on its plate (the bar-hinge scene holds
  the top nodes in ``x`` and ``y``: the end polygons do not turn relative to each other), and
  ``u_z = -u`` prescribed, ``u`` the shortening (the bar-hinge scene loads the top nodes by
  equal axial forces; by the ``N``-fold symmetry of the module they move equally, so the two
  controls describe the same path); rotations free.

Path (:func:`kresling_snap_fe`): displacement control of ``u``
(:meth:`shell_fe.problem.nonlinear.NonlinearShell.solve_path`, ``require_stable=False``) to
``switch_fraction`` of ``L_(1) - L_(0)``, then
:func:`shell_fe.continuation.arc_length.solve_arc_length` with ``lambda`` scaling the
prescribed ``u`` (``control="displacement"``), which follows the path where it turns back
in ``u``, to ``stroke_factor`` times the stroke.  The compressive force ``F`` is minus the
reaction of the ``u_z`` support of the top plate.  Under
displacement control the force limit point (``F_snap``) is no limit point of the path: the
negative pivots of the tangent recorded at every state mean bifurcations or turns in
``u``, not the force maximum.  The symmetric path of every design run loses stability
well before state (0) (several negative pivots at once, or a failure of the arc length
next to a singular tangent): there the module moves, at the fixed shortening (or a
``switch_step`` further), to the stable state the energy descent of
:mod:`shell_fe.continuation.branch_switching` finds from the state perturbed along the lowest
eigenvector of the tangent, and the arc length goes on from it (``docs/shell_fe_snap.md``,
"Branch switching").  With ``checkpoint`` the path state is written after every converged
state and a later call resumes from it, on any number of ranks
(:mod:`shell_fe.continuation.checkpoint`).

Contact between facets is not modelled (``docs/shell_fe_snap.md``).

One module in files (a split module: its files share their private names):
:mod:`~shell_fe.kresling.snap.options` (the constants and options of the snap),
:mod:`~shell_fe.kresling.snap.result` (:class:`FESnapResult`, :class:`SnapEnergy`,
:func:`snap_summary`), :mod:`~shell_fe.kresling.snap.records` (the switch records, the energy
probe) and :mod:`~shell_fe.kresling.snap.path` (:func:`kresling_snap_fe`, the branch switch,
the displacement steps); the scene is
:func:`shell_fe.kresling.scene.snap_scene`.  Every name is imported from here.
"""

from __future__ import annotations

from ..scene import snap_scene
from .options import (
    CONTINUATIONS,
    FINE_MESH,
    JUMP_ITERATIONS,
    METHODS,
    REGIONS,
    SNAP_OPTIONS,
    STEP_ITERATIONS,
    TERMS,
    TURN_STEPS,
    default_arc_options,
)
from .path import _DisplacementSteps as _DisplacementSteps
from .path import _switch_branch as _switch_branch
from .path import kresling_snap_fe
from .records import _check_resumed_force as _check_resumed_force
from .records import _EnergyProbe as _EnergyProbe
from .records import _record_descent as _record_descent
from .records import _record_landing as _record_landing
from .records import _switch_record as _switch_record
from .result import FESnapResult, SnapEnergy, snap_summary

__all__ = [
    "CONTINUATIONS",
    "FINE_MESH",
    "JUMP_ITERATIONS",
    "METHODS",
    "REGIONS",
    "SNAP_OPTIONS",
    "STEP_ITERATIONS",
    "TERMS",
    "TURN_STEPS",
    "FESnapResult",
    "SnapEnergy",
    "default_arc_options",
    "kresling_snap_fe",
    "snap_scene",
    "snap_summary",
]
