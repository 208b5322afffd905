"""The options and constants of the FE snap (:func:`shell_fe.kresling.snap.kresling_snap_fe`)."""

from __future__ import annotations

from ...element.options import ShellOptions

#: Energy terms of the shell (``shell_fe.element.kinematics.nonlinear_energy``).
TERMS = ("membrane", "bending", "shear", "drilling")
#: Regions of the energy split (the mesh groups, the plates merged into ``polygon``).
REGIONS = ("facet", "crease_valley", "crease_facet_polygon", "crease_mountain", "polygon")
#: The arc-length phase stops when the shortening has decreased for this many steps (the
#: symmetric path turning back at a bifurcation; ``docs/shell_fe_snap.md``).
TURN_STEPS = 3
#: Path-following methods of :func:`kresling_snap_fe`.
METHODS = ("arc-length", "displacement")

#: The shell options of the snap (``kresling_snap_fe(options=None)``):
#: ``shell_fe.kresling.bend.KRESLING_OPTIONS`` (exactly integrated membrane) with the drilling
#: length of the smallest height of each triangle instead of its diameter.  In the long,
#: narrow elements of the crease bands the diameter made the penalty too weak to hold the
#: drilling rotation, and F_snap fell with every refinement across the bands without
#: converging; with the height, 2 and 4 elements across each half strip give the same
#: F_snap to 0.001 % (``docs/shell_fe_snap.md``, "The drilling length of the snap").
SNAP_OPTIONS = ShellOptions(membrane_integration="full", drilling_length="height")

#: The mesh of the F_snap error estimate (``kresling_snap_fe`` keywords, m): crease bands
#: 16 mm along with two elements across each half strip, unstructured strip ends of
#: 0.5 mm with elements of 0.5 mm at the ring vertices, the plates graded from 62.5 um there
#: (``shell_fe.kresling.scene.DEFAULT_VERTEX_SIZE``; ``h`` is inert on these graded meshes).  For
#: (8, 0.8, 30) with w = 1 mm: 142509 DOFs, F_snap 3.650 N with a mesh error estimate of
#: 1.1 %, the whole path in 589 s on two ranks (``docs/shell_fe_snap.md``, "F_snap of
#: (8, 0.8, 30): mesh study and error estimate"); other designs and strip widths were not
#: studied on it.
FINE_MESH = {
    "h": 48e-3,
    "strip_along": 16e-3,
    "min_elements_across": 4,
    "strip_end": 0.5e-3,
    "strip_end_size": 0.5e-3,
}
#: How the arc-length method goes on after its first branch switch.
CONTINUATIONS = ("displacement", "arc-length")
#: Iterations of one displacement step of the continuation before it is refused (the
#: next step is of the smallest size); a step of the smallest size may take a whole
#: energy descent (a jump, :data:`JUMP_ITERATIONS`).
STEP_ITERATIONS = 30
#: Iterations of the descent of a step of the smallest size that goes on as the jump.
JUMP_ITERATIONS = 1000


def default_arc_options():
    """The :class:`shell_fe.continuation.arc_length.ArcLengthOptions` of the snap (its arc length
    is set to ``stroke / n_steps`` by :func:`kresling_snap_fe`): at most 400 steps, 6
    iterations aimed at, 15 at most, a step given up after 3 attempts (the branch
    switching goes on from there; ``docs/shell_fe_snap.md``, "Run time"), and the arc
    length never above its first value (``max_arc_factor`` 1), so that the states around
    the limit point stay as close as ``n_steps`` asks: where the Newton iterations are few
    the step control would otherwise grow it fourfold, and F_snap, the parabola vertex
    through the three states around the peak, would come from states 5-10 mm apart
    (1.5 % off on the coarse mesh of the tests)."""
    from ...continuation.arc_length import ArcLengthOptions

    return ArcLengthOptions(
        1.0,
        max_steps=400,
        desired_iterations=6,
        max_iterations=15,
        max_attempts=3,
        max_arc_factor=1.0,
    )
