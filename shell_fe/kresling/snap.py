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
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

import numpy as np

from ..problem.linear import ShellOptions

__all__ = ["FESnapResult", "SnapEnergy", "kresling_snap_fe"]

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
#: (8, 0.8, 30): mesh study and error estimate"); other designs and strip widths were not studied on it.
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
    from ..continuation.arc_length import ArcLengthOptions

    return ArcLengthOptions(
        1.0,
        max_steps=400,
        desired_iterations=6,
        max_iterations=15,
        max_attempts=3,
        max_arc_factor=1.0,
    )


@dataclass(frozen=True)
class SnapEnergy:
    """Strain energy along the path by region and term.

    Attributes
    ----------
    regions : tuple of str
        ``facet``, ``crease_valley``, ``crease_facet_polygon``, ``crease_mountain``
        (the half strips along the mountain slits), ``polygon`` (end and middle plates).
    terms : tuple of str
        ``membrane``, ``bending``, ``shear``, ``drilling``.
    values : (n_states, n_regions, n_terms) array
        Strain energy [J].
    """

    regions: tuple
    terms: tuple
    values: np.ndarray

    def total(self) -> np.ndarray:
        """Total strain energy per state [J]."""
        return self.values.sum(axis=(1, 2))

    def by_region(self, k: int) -> dict[str, float]:
        """Energy per region at state ``k`` [J]."""
        return {r: float(self.values[k, i].sum()) for i, r in enumerate(self.regions)}

    def by_term(self, k: int) -> dict[str, float]:
        """Energy per term at state ``k`` [J]."""
        return {t: float(self.values[k, :, j].sum()) for j, t in enumerate(self.terms)}


@dataclass(frozen=True)
class FESnapResult:
    """The FE axial snap-through path of one module (SI units).

    Attributes
    ----------
    complete : bool
        Whether the path reached ``stroke_factor`` times the stroke (False only with
        ``allow_partial``).
    ending : str
        ``"complete"``, or why the path ended (turned back, step limit, the arc-length
        failure message).
    u : (n + 1,) array
        Shortening of the module (top plate displacement toward the base) [m], 0 first.
    force : (n + 1,) array
        Compressive force on the top plate [N].
    F_snap : float
        Force at the first limit point (the first local maximum; the refined parabola
        vertex through the three states around it) [N]; the largest force if the path
        has no limit point.
    u_snap : float
        Shortening at ``F_snap`` [m].
    F_min : float
        Least force after the limit point [N] (negative: bistable).
    bistable : bool
        Whether the force is negative after the limit point.
    u_state0 : float or None
        Shortening at which the force, negative after the limit point, returns to zero
        (linear interpolation between states; the FE's stable state (0)) [m]; None if it
        does not within the stroke followed.
    stroke : float
        ``L_(1) - L_(0)`` of the design [m].
    energy : SnapEnergy
        Strain energy by region and term at every state.
    negative_pivots : (n + 1,) int array
        Negative pivots of the displacement-controlled tangent at every state.
    n_dofs, steps, newton_iterations, cutbacks : int
    method : str
        ``"displacement control"`` or the arc length (with ``+ branch switching`` when a
        switch was made).
    h, strip_width : float
        Mesh size and crease strip width [m].
    runtime : float
        Wall time, meshing included [s].
    vertex_size : float or None
        Element length at the ring vertices [m] (None: not graded).
    options : ShellOptions or None
        The shell options of the run (its drilling penalty, ``drilling_factor`` and
        ``drilling_length``, is part of the model: ``docs/shell_fe_snap.md``).
    switches : tuple of dict
        The branch switches (:func:`_switch_branch`): where the followed branch lost
        stability, the shortening, the forces before and after, the eigenvalues (where
        they were computed: after a loss of stability, or where the unperturbed descent
        of a failed step found no stable state), the pivot counts and the energies.
    """

    complete: bool
    ending: str
    u: np.ndarray
    force: np.ndarray
    F_snap: float
    u_snap: float
    F_min: float
    bistable: bool
    u_state0: float | None
    stroke: float
    energy: SnapEnergy
    negative_pivots: np.ndarray
    n_dofs: int
    steps: int
    newton_iterations: int
    cutbacks: int
    method: str
    h: float
    strip_width: float
    runtime: float
    vertex_size: float | None = None
    switches: tuple = ()
    options: object = None


def _switch_record(u: float, force: float, neg: int, amplitude: float, failure) -> dict:
    """The start of a switch record: the state before it (shortening ``u`` [m], force
    [N], negative pivots), the perturbation amplitude [m] and the failure it follows."""
    return {
        "u_mm": 1e3 * u,
        "F_before_N": force,
        "negative_pivots_before": int(neg),
        "amplitude_mm": 1e3 * amplitude,
        "after_failure": failure,
    }


def _record_descent(record, res, **more) -> dict:
    """``record`` with the outcome of the switch's descent ``res`` and ``more`` keys."""
    record.update(
        converged=res.converged,
        iterations=res.iterations,
        sign=res.sign,
        energy_before_J=res.energy_start,
        energy_after_J=res.energy_end,
        **more,
    )
    return record


def _record_landing(record, res, problem, shortening, force_of) -> dict:
    """``record`` completed by the converged descent ``res`` that ended the switch at the
    state of ``problem`` (its negative pivots those of the descent's last, unshifted
    factorization there: 0, the condition of its convergence)."""
    return _record_descent(
        record,
        res,
        reason="",
        negative_pivots=int(res.negative_pivots),
        F_after_N=force_of(problem),
        u_after_mm=1e3 * shortening(problem),
    )


def _switch_branch(
    problem, lam, lam_to, neg, amplitude, shortening, force_of, failure=None, verbose=False
) -> dict:
    """From the state of ``problem`` at ``lam`` (``neg`` negative pivots; or 0 where the
    arc length failed, ``failure`` its message) to a stable state at the prescribed
    shortening ``lam_to`` (``lam`` after a loss of stability, a little more after a
    failure): the ``neg + 2`` eigenpairs of the tangent nearest 0 at ``lam``, the state
    perturbed along the lowest eigenvector (largest nodal translation ``amplitude`` [m],
    the sign of lower energy) with the prescribed values at ``lam_to``, the energy
    minimized there (:func:`shell_fe.continuation.branch_switching.descend_to_stable`); with
    ``neg = 0`` first the unperturbed descent from the tangent predictor, the eigenpairs
    and the perturbed one only if it finds no stable state.  Returns a record (keys named
    with their units); on failure the state is left at ``lam``."""
    from ..continuation.branch_switching import descend_to_stable, lowest_eigenpairs

    record = _switch_record(shortening(problem), force_of(problem), neg, amplitude, failure)

    def eigenpairs():
        # the eigenpairs at lam (the state of the call), nearest 0; None (the record says
        # why) if the eigen solve fails
        try:
            return _eigenpairs()
        except RuntimeError as exc:
            record.update(converged=False, reason=str(exc), negative_pivots=neg)
            return None

    def _eigenpairs():
        n_pairs = int(neg) + 2
        eig = lowest_eigenpairs(problem, n_pairs)
        # the pairs nearest 0 may all be positive when a negative eigenvalue is larger in
        # size than the soft positive ones: more pairs until the negative one is among them
        while neg > 0 and not np.any(eig.values < 0) and n_pairs < int(neg) + 26:
            n_pairs += 8
            eig = lowest_eigenpairs(problem, n_pairs)
        record["eigenvalues"] = [float(v) for v in eig.values]
        return eig

    saved = problem.w.x.array.copy()
    eig = None
    if neg > 0:
        eig = eigenpairs()
        if eig is None:
            record["iterations"] = 0
            return record
    if lam_to != lam:
        # the tangent predictor to lam_to (the prescribed increment lifted), from which the
        # descent starts (a bare move of the prescribed dofs is a large local strain)
        problem._factor(problem.tangent())
        problem._tangent_predictor(lam, lam_to)
    start = problem.w.x.array.copy()
    res = None
    if neg == 0:
        # after a failed arc-length step from a stable state: first the globalized Newton
        # of the descent without a perturbation (a displacement step the arc length could
        # not make); the eigenpairs at lam and the perturbation along the lowest one only
        # if that finds no stable state (they are computed then: an eigen solve costs
        # several factorizations, and most of these descents need none)
        res = descend_to_stable(problem, lam_to, np.zeros_like(start), 0.0, mu_start=0.0,
                                verbose=verbose)  # fmt: skip
        record["unperturbed"] = res.converged
        if not res.converged:
            problem.w.x.array[:] = saved
            problem.w.x.scatter_forward()
            eig = eigenpairs()
            if eig is None:
                record["iterations"] = res.iterations
                return record
            problem.w.x.array[:] = start
            problem.w.x.scatter_forward()
    if res is None or not res.converged:
        res = descend_to_stable(
            problem,
            lam_to,
            eig.vectors[0],
            amplitude,
            eigenvalue=float(eig.values[0]),
            verbose=verbose,
        )
    if not res.converged:
        problem.w.x.array[:] = saved
        problem.w.x.scatter_forward()
        reason = "the energy descent did not converge"
        return _record_descent(record, res, reason=reason, negative_pivots=neg)
    return _record_landing(record, res, problem, shortening, force_of)


class _DisplacementSteps:
    """The continuation past the first loss of stability: displacement steps of the
    shortening, each solved by the globalized Newton of
    :func:`shell_fe.continuation.branch_switching.descend_to_stable` (no shift to start with, the
    energy line search) from the secant predictor (the last step's increment, scaled),
    the tangent predictor after a jump; a stable state ends a step.  The step size grows
    (x 1.5, up to ``du_max``, half the target step ``stroke / n_steps``) after a step of
    at most 8 iterations and halves after one of more than 20; a step longer than
    ``du_min`` that does not reach a stable state in :data:`STEP_ITERATIONS` iterations is
    refused and the next one is ``du_min``, not half as long: where a stable state is
    near, Newton finds it in 2-7 iterations, so a refused step has mostly stepped over a
    fold of the followed branch, and halving it would step over the fold again
    (``docs/shell_fe_snap.md``, "Run time").  A step of
    ``du_min`` is the jump where it needs more: its descent goes on to a stable state
    (``allow_jump``; the outcome carries the descent, and the caller records the jump);
    if it finds none, the step is refused and the caller makes the jump from there
    (:func:`_switch_branch`: the tangent predictor, then the eigenvector perturbation)."""

    def __init__(self, problem, lam, previous, *, u_first, u_max, du_max, du_min, du,
                 verbose=False):  # fmt: skip
        self.problem = problem
        self.lam = float(lam)
        self._prev = previous
        self.u_first, self.u_max = u_first, u_max
        self.du_max, self.du_min = du_max, du_min
        self.du = float(du)
        self.verbose = verbose

    def previous(self):
        """``(dw, dlam)`` of the last step (``(None, 0.0)`` after a jump)."""
        return (None, 0.0) if self._prev is None else self._prev

    def jumped(self, lam_to: float) -> None:
        """The caller's jump reached a stable state at ``lam_to``."""
        self.lam = lam_to
        self._prev = None

    @property
    def at_smallest(self) -> bool:
        """Whether the next step is one of ``du_min``."""
        return self.du <= self.du_min * (1 + 1e-9)

    def step(self, allow_jump: bool = False) -> dict:
        """One step: ``{"kind": "state" | "refused", "iterations", "jump", "lam_to", "why"}``;
        on ``"state"`` the problem holds the new stable state; with ``"jump": True`` there
        (a step of ``du_min`` with ``allow_jump`` whose descent needed more than
        :data:`STEP_ITERATIONS` iterations) also ``"descent"``, its
        :class:`shell_fe.continuation.branch_switching.DescentResult`."""
        from ..continuation.branch_switching import descend_to_stable

        prob = self.problem
        w = prob.w
        at_min = self.at_smallest
        lam_to = min(self.lam + self.du / self.u_first, self.u_max / self.u_first)
        saved = w.x.array.copy()
        if self._prev is not None:
            dw, dlam = self._prev
            w.x.array[:] = saved + ((lam_to - self.lam) / dlam) * dw
            w.x.scatter_forward()
        else:
            prob._factor(prob.tangent())
            prob._tangent_predictor(self.lam, lam_to)
        res = descend_to_stable(
            prob,
            lam_to,
            np.zeros_like(saved),
            0.0,
            mu_start=0.0,
            max_iterations=JUMP_ITERATIONS if at_min and allow_jump else STEP_ITERATIONS,
            verbose=self.verbose,
        )
        jump = res.converged and res.iterations > STEP_ITERATIONS
        if self.verbose and prob.shell_mesh.mesh.comm.rank == 0:
            print(
                f"displacement step {self.du * 1e3:.4g} mm to u = "
                f"{lam_to * self.u_first * 1e3:.4f} mm: "
                f"{'jump' if jump else 'stable state' if res.converged else 'refused'} "
                f"after {res.iterations} iterations ({res.chord_iterations} with an earlier "
                "factorization)",
                flush=True,
            )
        why = (
            f"a displacement step of {self.du * 1e3:.3g} mm found no stable state in "
            f"{STEP_ITERATIONS} iterations"
        )
        if jump:
            self._prev = None  # after a jump: the tangent predictor, the step kept
            self.lam = lam_to
            return {"kind": "state", "iterations": res.iterations, "jump": True,
                    "lam_to": lam_to, "why": why, "descent": res}  # fmt: skip
        if res.converged:
            self._prev = (w.x.array - saved, lam_to - self.lam)
            self.lam = lam_to
            if res.iterations <= 8:
                self.du = min(self.du_max, 1.5 * self.du)
            elif res.iterations > 20:
                self.du = max(self.du_min, 0.5 * self.du)
            return {"kind": "state", "iterations": res.iterations, "jump": False}
        w.x.array[:] = saved
        w.x.scatter_forward()
        self.du = self.du_min
        return {
            "kind": "refused",
            "iterations": res.iterations,
            "jump": at_min,
            "lam_to": lam_to,
            "why": why,
        }


def _check_resumed_force(force: float, stored, path) -> None:
    """The force of the resumed state must be the checkpoint's last one (a state that was
    put back wrongly is caught here, not as a path that goes on from elsewhere)."""
    stored = np.asarray(stored, dtype=float)
    scale = max(float(np.max(np.abs(stored), initial=0.0)), 1e-12)
    if not abs(force - float(stored[-1])) <= 1e-9 * scale:
        raise ValueError(
            f"checkpoint {path}: the resumed state has the force {force:.12g} N, the file "
            f"{float(stored[-1]):.12g} N; it does not describe this scene"
        )


def snap_scene(
    design,
    u_max: float,
    *,
    h: float,
    strip_width: float,
    stiffness=None,
    facet_bending_factor: float = 100.0,
    min_elements_across: int = 1,
    strip_along: float | None = None,
    vertex_size: float | None = None,
    grading: float = 0.5,
    membrane: str = "bar",
    strip_end: float | None = None,
    strip_end_size: float | None = None,
    comm=None,
):
    """Mesh, sections, membrane and supports of the snap of one module at state (1).

    Returns ``(shell_mesh, materials, membrane, fixes, load, top_centre, kresling_mesh,
    n_vertices, tags)``: the last fix prescribes ``u_z = -u_max`` on the top plate (for
    displacement control); without it the top plate is free in ``z`` and ``load``, a
    uniform surface load of 1 N in total on it toward the base (the bar-hinge scene's
    equal axial node forces), drives it.  ``top_centre`` is the centre vertex of the top
    plate [m].
    """
    from mpi4py import MPI

    from ..problem.mesh import mesh_from_arrays
    from ..problem.spec import Fix, SurfaceLoad, on_regions
    from .scene import _EMPTY_MEMBRANE
    from .sections import kresling_sections

    comm = MPI.COMM_WORLD if comm is None else comm
    if membrane not in ("bar", "isotropic"):
        raise ValueError(f"membrane must be 'bar' or 'isotropic', got {membrane!r}")
    payload = None
    km = None
    bar_membrane = _EMPTY_MEMBRANE() if membrane == "bar" else None
    if comm.rank == 0:
        from bar_hinge.kresling import KreslingStiffness
        from meshes.surface import MeshOptions, mesh_modules

        from .sections import kresling_bar_membrane

        km = mesh_modules(
            design,
            [1],
            MeshOptions(
                strip_width=strip_width,
                h=h,
                min_elements_across=min_elements_across,
                strip_along=strip_along,
                vertex_size=vertex_size,
                grading=grading,
                strip_end=strip_end,
                strip_end_size=strip_end_size,
            ),
        )
        if membrane == "bar":
            bar_membrane = kresling_bar_membrane(km, stiffness or KreslingStiffness())
        payload = dict(points=km.points, triangles=km.triangles, group=km.group)
        tags = km.group_tags
        asm = km.assembly
        top_ring = asm.n_rings - 1
        centre = km.points[km.node_vertex][asm.ring_centres[top_ring]]
        area = float(km.areas()[km.group == tags[f"end_polygon_{top_ring}"]].sum())
        meta = (tags, centre, area)
    else:
        meta = None
    tags, centre, area = comm.bcast(meta, root=0)
    for name in ("end_polygon_0", "end_polygon_2"):
        if name not in tags:
            raise RuntimeError(f"mesh has no plate {name!r}")
    sm = mesh_from_arrays(
        payload["points"] if payload else None,
        payload["triangles"] if payload else None,
        payload["group"] if payload else None,
        region_names=tags,
        comm=comm,
    )
    sections = kresling_sections(design, stiffness, strip_width, facet_bending_factor)
    bottom, top = on_regions("end_polygon_0"), on_regions("end_polygon_2")
    fixes = [Fix(bottom, "u", (0, 1, 2)), Fix(top, "u", (0, 1))]
    load = SurfaceLoad((0.0, 0.0, -1.0 / area), top)
    fixes.append(Fix(top, "u", (2,), -u_max))
    n_vertices = len(payload["points"]) if payload else 0
    materials = sections.by_group(tags)
    return sm, materials, bar_membrane, tuple(fixes), load, tuple(centre), km, n_vertices, tags


class _EnergyProbe:
    """Strain energy by region and term of a :class:`NonlinearShell` state (compiled once)."""

    def __init__(self, problem, tags: dict) -> None:
        import dolfinx_solver  # noqa: F401
        import ufl
        from dolfinx import fem

        from ..element.kinematics import nonlinear_energy
        from ..jit import nonlinear_jit_options

        msh = problem.shell_mesh.mesh
        Q = fem.functionspace(msh, ("DG", 0))
        q = ufl.TestFunction(Q)
        energy = nonlinear_energy(problem.w, msh, problem.fields, problem.options)
        self.forms = {}
        for term in TERMS:
            integrand = 0
            for itg in energy[term].integrals():
                integrand = integrand + itg.integrand() * q * ufl.dx(
                    domain=msh, metadata=itg.metadata()
                )
            self.forms[term] = fem.form(integrand, jit_options=nonlinear_jit_options())
        n_local = msh.topology.index_map(2).size_local
        mt = problem.shell_mesh.cell_tags
        cell_tag = np.zeros(n_local, dtype=np.int64)
        sel = mt.indices < n_local
        cell_tag[mt.indices[sel]] = mt.values[sel]
        self.n_local = n_local
        self.regions = (
            "facet",
            "crease_valley",
            "crease_facet_polygon",
            "crease_mountain",
            "polygon",
        )
        region_of = {}
        for name, tag in tags.items():
            region_of[tag] = (
                "polygon" if name.startswith(("end_polygon", "middle_polygon")) else name
            )
        self.masks = [
            np.isin(cell_tag, [t for t, r in region_of.items() if r == region])
            for region in self.regions
        ]
        self.comm = msh.comm

    def __call__(self) -> np.ndarray:
        from dolfinx.fem import assemble_vector

        out = np.zeros((len(self.regions), len(TERMS)))
        for j, term in enumerate(TERMS):
            vec = assemble_vector(self.forms[term])
            e = vec.array[: self.n_local]
            for i, m in enumerate(self.masks):
                out[i, j] = float(e[m].sum())
        return self.comm.allreduce(out)


def kresling_snap_fe(
    design,
    *,
    method: str = "arc-length",
    stroke_factor: float = 1.1,
    n_steps: int = 40,
    h: float = 24e-3,
    strip_width: float = 1e-3,
    stiffness=None,
    facet_bending_factor: float = 100.0,
    min_elements_across: int = 1,
    strip_along: float | None = 12e-3,
    vertex_size: float | str | None = "auto",
    grading: float = 0.5,
    membrane: str = "bar",
    strip_end: float | None = None,
    strip_end_size: float | None = None,
    options=None,
    newton=None,
    arc=None,
    switch_fraction: float = 0.1,
    branch_switching: bool = True,
    max_switches: int = 40,
    switch_amplitude: float = 0.5e-3,
    switch_step: float = 0.005,
    continuation: str = "displacement",
    checkpoint=None,
    allow_partial: bool = False,
    vtk_path=None,
    comm=None,
) -> FESnapResult:
    """FE axial snap-through of one module from state (1) to ``stroke_factor`` times
    ``L_(1) - L_(0)`` of shortening.

    Parameters
    ----------
    method : {"arc-length", "displacement"}
        ``"arc-length"`` (default): displacement control up to ``switch_fraction`` of the
        stroke (in ``round(switch_fraction n_steps)`` steps, at least 2; if a step fails
        there, the arc length starts from the last converged one; the first steps need the
        cut-backs of Newton, the tangent at state (1) having the soft near-mechanism of
        the bend, and the arc length's corrector does not recover from it), then
        :func:`shell_fe.continuation.arc_length.solve_arc_length` with ``control="displacement"``
        (``lambda`` scales the prescribed shortening of the top plate, which may then
        decrease: snap-back in ``u``) from the last converged state (secant predictor
        from the last displacement step, arc length ``stroke / n_steps``; ``arc`` gives
        the other :class:`ArcLengthOptions`).  Under load control (a uniform axial load
        on the top plate, as the bar-hinge equal node forces) the plate tilts: the path
        bifurcates at about 0.45 of the stroke of (8, 0.8, 30) (a second negative pivot)
        and the arc length stalls there (``docs/shell_fe_snap.md``).
        ``"displacement"``: ``u_z`` of the top plate prescribed in ``n_steps`` uniform
        steps (:meth:`NonlinearShell.solve_path`, ``newton``); it fails where the path
        snaps back in ``u`` (every Table design: ``docs/shell_fe_snap.md``).
    stroke_factor : float
        In (0, 2].
    n_steps : int
        In [4, 1000].
    h, strip_width, strip_along, vertex_size, min_elements_across, grading : mesh (m, as
        the bend; ``vertex_size="auto"``: graded to ``DEFAULT_VERTEX_SIZE`` at the ring
        vertices when ``strip_along`` is given, as the FE bend; ``grading`` [-] the growth
        of the plate element size per unit distance, :class:`meshes.surface.MeshOptions`).
    strip_end : float, optional
        Unstructured, isotropically graded ends of the half strips at the ring vertices
        (:class:`meshes.surface.MeshOptions` ``strip_end`` [m]; needs ``strip_along``).
        ``None`` (default): whole structured half strips, the meshes of the stored paths.
    strip_end_size : float, optional
        Largest element size in those ends [m] (``MeshOptions.strip_end_size``; needs
        ``strip_end``); ``None``: the bands' size across.
    options : ShellOptions, optional
        Default :data:`SNAP_OPTIONS`.
    branch_switching : bool
        Where the followed branch loses stability (a negative pivot) or the arc length
        fails at its smallest arc length, go on from the stable state at the same
        shortening (``switch_step`` times the stroke further after a failure) that
        :func:`shell_fe.continuation.branch_switching.descend_to_stable` finds from the state
        perturbed
        along the lowest eigenvector (largest nodal translation ``switch_amplitude`` [m]);
        at most ``max_switches`` times.  The records are ``FESnapResult.switches``.
    checkpoint : path, optional
        A ``.npz`` file: written atomically by rank 0 at the start of the arc-length
        phase, after every converged arc-length state and displacement step and after
        every branch switch (the state vector and last increment as tables over the input
        cells, :mod:`shell_fe.continuation.checkpoint`, so that a file written on any number of
        ranks resumes on any other; load factor, next arc length, residual scale, the path
        so far with its energies and switches, and a fingerprint of the mesh, design and
        options).  If it exists when the call starts, the path resumes from it (a
        checkpoint of another mesh, design or options, or whose state does not give its
        last force back to 1e-9: ``ValueError``); the
        limits ``arc.max_steps`` and ``max_switches`` are no part of the fingerprint, so a
        run stopped by one goes on with a larger one.  An interruption in the first
        (displacement-control) phase restarts that phase; a resumed ``vtk_path`` holds
        the states after the resume.
    allow_partial : bool
        Return the path followed so far when the arc length ends before the stroke
        (``arc.max_steps`` steps, or the shortening decreasing for :data:`TURN_STEPS`
        steps: the path turning back, which every design run here does at a bifurcation
        of the symmetric path; ``complete`` False; ``F_min``, ``bistable`` and
        ``u_state0`` then describe the followed part only).  Default: raise
        ``SolverError`` (the CLI: exit 3).
    vtk_path : path, optional
        A ``.pvd``: the deformed shapes at every converged state (ParaView time series,
        time = shortening in mm).

    Raises
    ------
    ValueError
        On a bad argument (named with its valid range).
    shell_fe.SolverError
        If a step cannot be followed (step, load factor, iteration, residual).
    OSError
        Naming the file, if ``checkpoint`` cannot be written (the previous checkpoint is
        kept); :class:`meshes.files.OutputNotWritten` on rank 0 if ``vtk_path`` cannot be
        written (its ``result`` holds the computed path).
    """
    from dataclasses import replace

    from ..continuation.arc_length import solve_arc_length
    from ..linalg.solve import SolverError
    from ..problem.nonlinear import NewtonOptions, NonlinearShell
    from .bend import vertex_values

    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if continuation not in CONTINUATIONS:
        raise ValueError(f"continuation must be one of {CONTINUATIONS}, got {continuation!r}")
    if isinstance(vertex_size, str):
        if vertex_size != "auto":
            raise ValueError(f"vertex_size must be a size [m], 'auto' or None, got {vertex_size!r}")
        from .scene import DEFAULT_VERTEX_SIZE

        vertex_size = DEFAULT_VERTEX_SIZE if strip_along is not None else None
    if not (0.0 < switch_fraction < stroke_factor):
        raise ValueError(
            f"switch_fraction must be in (0, stroke_factor = {stroke_factor}), got "
            f"{switch_fraction}"
        )
    if not (0.0 < stroke_factor <= 2.0):
        raise ValueError(f"stroke_factor must be in (0, 2], got {stroke_factor}")
    if isinstance(n_steps, bool) or not (isinstance(n_steps, int) and 4 <= n_steps <= 1000):
        raise ValueError(f"n_steps must be an integer in [4, 1000], got {n_steps!r}")
    if vtk_path is not None:
        from meshes.writers import check_time_series_path

        vtk_path = check_time_series_path(vtk_path, "vtk_path")
    t0 = time.perf_counter()
    track_mode = None
    stroke = design.module_length(1) - design.module_length(0)
    u_max = stroke_factor * stroke
    displacement = method == "displacement"
    u_first = u_max if displacement else switch_fraction * stroke
    n_first = n_steps if displacement else max(2, round(switch_fraction * n_steps))
    scene_settings = {
        "h": h,
        "strip_width": strip_width,
        "stiffness": stiffness,
        "facet_bending_factor": facet_bending_factor,
        "min_elements_across": min_elements_across,
        "strip_along": strip_along,
        "vertex_size": vertex_size,
        "grading": grading,
        "membrane": membrane,
    }
    if strip_end is not None:  # absent otherwise: the checkpoints of earlier runs stay valid
        scene_settings["strip_end"] = strip_end
    if strip_end_size is not None:
        scene_settings["strip_end_size"] = strip_end_size
    sm, materials, bar_membrane, fixes, _load, centre, km, n_vertices, tags = snap_scene(
        design, u_first, **scene_settings, comm=comm
    )
    options = options or SNAP_OPTIONS
    energies: list[np.ndarray] = []
    switches: list[dict] = []
    frames: list[tuple[float, np.ndarray]] = []

    def shortening(prob) -> float:
        return float(-prob.displacement_at(centre, 1e-7)[2])

    def recorder(probe):
        def on_step(k: int, lam: float, prob) -> None:
            energies.append(probe())
            if vtk_path is not None:
                uv = vertex_values(prob.w.sub(0).collapse(), n_vertices)
                if uv is not None:
                    frames.append((shortening(prob), uv))

        return on_step

    # phase 1: displacement control (the whole path with method="displacement")
    problem = NonlinearShell.create(sm, materials, fixes, (), options, membrane=bar_membrane)
    states: list[np.ndarray] = []
    first: dict[str, list] = {"lam": [], "F": [], "neg": []}

    def force_of(prob) -> float:
        return float(-prob.reactions()[-1]) + 0.0

    def keep(k: int, lam: float, prob) -> None:
        rec(k, lam, prob)
        states.append(prob.w.x.array.copy())
        del states[:-2]
        first["lam"].append(lam)
        first["F"].append(force_of(prob))
        first["neg"].append(prob.negative_pivots())

    try:
        rec = recorder(_EnergyProbe(problem, tags))
        newton = replace(
            newton or NewtonOptions(),
            n_steps=int(n_first),
            require_stable=False,
            check_stability=False,  # counted in keep()
        )
        n_dofs = problem.n_dofs
        iterations = cutbacks = 0
        ending = "complete"
        ck = None
        if checkpoint is not None:
            from ..continuation import checkpoint as snap_checkpoint

            table = snap_checkpoint.CellTable(problem.w.function_space)

            def resumed_increment() -> np.ndarray | None:
                if not len(ck["dw"]):
                    return None
                dw = np.zeros_like(problem.w.x.array)
                table.scatter(ck["dw"], dw)
                return dw

            fingerprint = snap_checkpoint.fingerprint(
                sm.mesh.comm,
                None if km is None else km.points,
                None if km is None else km.triangles,
                problem.n_dofs,
                design=design,
                method=method,
                stroke_factor=stroke_factor,
                n_steps=n_steps,
                **scene_settings,
                options=options,
                newton=newton,
                arc=replace(arc or default_arc_options(), max_steps=1, verbose=False),
                switch_fraction=switch_fraction,
                branch_switching=branch_switching,
                switch_amplitude=switch_amplitude,
                switch_step=switch_step,
                continuation=continuation,
            )
            ck = snap_checkpoint.read(sm.mesh.comm, checkpoint, fingerprint)
        if ck is not None:
            table.scatter(ck["w"], problem.w.x.array)
            problem.w.x.scatter_forward()
            _check_resumed_force(force_of(problem), ck["F"], checkpoint)
            energies.extend(list(ck["energies"]))
            switches.extend(json.loads(str(ck["switches"])))
            iterations, cutbacks = int(ck["iterations"]), int(ck["cutbacks"])
            lam_1 = float(ck["lam"])
            u, force = np.array(ck["u"], dtype=float), np.array(ck["F"], dtype=float)
            negs = np.array(ck["negative_pivots"], dtype=int)
        try:
            if ck is None:
                path = problem.solve_path(newton, on_step=keep)
                iterations, cutbacks = int(path.iterations.sum()), path.cutbacks
        except SolverError:
            # a displacement step that cannot be followed (the path turns back in u):
            # the arc length goes on from the last converged state
            if displacement or len(states) < 2:
                raise
            problem.w.x.array[:] = states[-1]
            problem.w.x.scatter_forward()
        if ck is None:
            lam_1 = first["lam"][-1]
            u = np.array(first["lam"]) * u_first
            force = np.array(first["F"])
            negs = np.array(first["neg"], dtype=int)
        if not displacement:
            # phase 2: arc length with lambda scaling the prescribed shortening, from the
            # last converged state (the top plate stays flat and level: no tilt); where the
            # followed branch loses stability, the stable state at the same shortening
            # (branch switching, :mod:`shell_fe.continuation.branch_switching`), then on
            arc = replace(arc or default_arc_options(), arc_length=stroke / n_steps)
            track = {"best": 0.0, "back": 0, "end": False}

            def stop(prob, lam) -> bool:
                # the end of the stroke, or the path turning back in u for 3 steps
                uu = lam * u_first
                track["back"] = track["back"] + 1 if uu < track["best"] else 0
                track["best"] = max(track["best"], uu)
                track["end"] = uu >= u_max or track["back"] >= TURN_STEPS
                return track["end"]

            seg_u, seg_F, seg_neg = [], [], []
            cur: list[tuple] = []
            if ck is None:
                start = (lam_1, states[-1] - states[-2], lam_1 - first["lam"][-2])
                resume = None
                arc_steps = 0
                dl_good = arc.arc_length
            else:
                start = (lam_1, resumed_increment(), float(ck["dlam"]))
                resume = (
                    None if not np.isfinite(ck["dl"]) else (float(ck["dl"]), float(ck["r_ref"]))
                )
                dl_good = float(ck["dl_good"])
                arc_steps = int(ck["arc_steps"])
                track.update(json.loads(str(ck["track"])))
            base = {"iterations": iterations, "cutbacks": cutbacks, "arc_steps": arc_steps}

            def save(lam, dw, dlam, dl, r_ref, it_sum, cb_sum, steps) -> None:
                if checkpoint is None:
                    return
                w_table = table.gather(problem.w.x.array)
                dw_table = None if dw is None else table.gather(dw)
                snap_checkpoint.write(
                    sm.mesh.comm,
                    checkpoint,
                    fingerprint=fingerprint,
                    w=w_table,
                    lam=lam,
                    dw=np.zeros(0) if dw_table is None else dw_table,
                    dlam=dlam,
                    dl=dl,
                    r_ref=r_ref,
                    u=np.concatenate([u, seg_u, [c[0] for c in cur]]),
                    F=np.concatenate([force, seg_F, [c[1] for c in cur]]),
                    negative_pivots=np.concatenate([negs, seg_neg, [c[2] for c in cur]]).astype(
                        int
                    ),
                    energies=np.array(energies),
                    switches=json.dumps(switches),
                    iterations=it_sum,
                    cutbacks=cb_sum,
                    arc_steps=steps,
                    track=json.dumps(track),
                    dl_good=dl_good,
                )

            def on_state(st: dict) -> None:
                cur.append((st["lam"] * u_first, force_of(problem), st["negative_pivots"]))
                base["iterations"] += st["iterations"]
                save(
                    st["lam"],
                    st["dw"],
                    st["dlam"],
                    st["dl"],
                    st["r_ref"],
                    base["iterations"],
                    base["cutbacks"] + st["cutbacks"],
                    base["arc_steps"] + len(cur),
                )

            if ck is None:
                save(start[0], start[1], start[2], float("nan"), float("nan"), iterations,
                     cutbacks, arc_steps)  # fmt: skip
            last = None
            ending = "complete"
            while track.get("mode") != "displacement":
                cur.clear()
                base.update(iterations=iterations, cutbacks=cutbacks, arc_steps=arc_steps)
                try:
                    apath = solve_arc_length(
                        problem,
                        replace(arc, max_steps=max(1, arc.max_steps - arc_steps)),
                        {"u": shortening, "F": force_of},
                        stop=stop,
                        on_step=lambda k, lam, prob: rec(k, lam, prob) if k else None,
                        start=start,
                        control="displacement",
                        stop_unstable=branch_switching,
                        on_state=on_state,
                        resume=resume,
                    )
                    failure = None
                except SolverError as exc:
                    apath, failure = exc.partial, exc
                resume = None
                cur.clear()
                last = apath
                if len(apath.arc_lengths) > 1:
                    dl_good = float(apath.arc_lengths[-1])  # the last arc length that converged
                seg_u.extend(apath.load_factor[1:] * u_first)
                seg_F.extend(apath.probes["F"][1:])
                seg_neg.extend(apath.negative_pivots[1:])
                iterations += int(apath.iterations.sum())
                cutbacks += apath.cutbacks
                arc_steps += len(apath.load_factor) - 1
                lam_c = float(apath.load_factor[-1])
                neg_c = int(apath.negative_pivots[-1])
                lam_to = lam_c
                turned = (
                    failure is None
                    and branch_switching
                    and neg_c == 0
                    and track["back"] >= TURN_STEPS
                    and track["best"] < u_max
                    and len(switches) < max_switches
                )
                if turned:
                    # stable states with a falling shortening: the stable branch ended at
                    # the largest shortening reached; the stable state a little beyond it
                    failure = f"the path turned back in u at {track['best'] * 1e3:.3f} mm"
                    lam_to = track["best"] / u_first + switch_step * stroke / u_first
                elif failure is not None:
                    if not branch_switching or len(switches) >= max_switches:
                        if not allow_partial:
                            raise failure
                        ending = f"stopped: {failure}"
                        break
                    # the arc length cannot go on from a stable state: a fold in u or a
                    # bifurcation it does not pass; the stable state a little further on
                    lam_to = lam_c + switch_step * stroke / u_first
                elif track["end"] or arc_steps >= arc.max_steps or neg_c == 0:
                    break
                # the branch lost stability at lam_c: the stable state at this shortening
                if len(switches) >= max_switches:
                    ending = f"unstable after {max_switches} branch switches"
                    break
                neg_now = neg_c
                first_switch = True
                while (neg_now > 0 or first_switch) and len(switches) < max_switches:
                    record = _switch_branch(
                        problem,
                        lam_c,
                        lam_to,
                        neg_now,
                        switch_amplitude,
                        shortening,
                        force_of,
                        failure=None if failure is None else str(failure),
                        verbose=arc.verbose,
                    )
                    first_switch = False
                    switches.append(record)
                    iterations += record["iterations"]
                    if not record["converged"]:
                        break
                    lam_c = lam_to
                    neg_now = record["negative_pivots"]
                    rec(-1, lam_c, problem)
                    seg_u.append(lam_c * u_first)
                    seg_F.append(record["F_after_N"])
                    seg_neg.append(neg_now)
                if neg_now != 0 or not switches[-1]["converged"]:
                    ending = (
                        f"branch switching failed at u = {lam_c * u_first * 1e3:.3f} mm "
                        f"({switches[-1]['reason']})"
                    )
                    if not allow_partial:
                        raise SolverError(
                            f"FE snap: {ending}; F = {force_of(problem):.4g} N, "
                            f"{neg_c} negative pivots on the followed branch"
                        )
                    break
                track["back"] = 0
                if continuation == "displacement":
                    # past the first loss of stability: displacement steps (below)
                    track["mode"] = "displacement"
                    track["du"] = switch_step * stroke
                    save(lam_c, None, 0.0, float("nan"), 0.0, iterations, cutbacks,
                         arc_steps)  # fmt: skip
                    break
                # the tangent predictor from the stable state, with the last arc length
                # that converged (not the first one: after a switch the path is seldom
                # smoother than before it)
                start = (lam_c, None, 0.0)
                resume = (dl_good, 0.0)
                save(lam_c, None, 0.0, dl_good, 0.0, iterations, cutbacks,
                     arc_steps)  # fmt: skip
            if track.get("mode") == "displacement" and ending == "complete":
                if last is None:  # resumed in this phase: its state from the checkpoint
                    lam_c = lam_1
                    dw = resumed_increment()
                    prev = None if dw is None else (dw, float(ck["dlam"]))
                else:
                    prev = None
                state = _DisplacementSteps(
                    problem,
                    lam_c,
                    prev,
                    u_first=u_first,
                    u_max=u_max,
                    du_max=0.5 * stroke / n_steps,
                    du_min=switch_step * stroke / 8,
                    du=track["du"],
                    verbose=arc.verbose,
                )
                while state.lam * u_first < u_max * (1 - 1e-9):
                    if arc_steps + track.get("disp_steps", 0) >= arc.max_steps:
                        ending = f"ended after {arc.max_steps} steps"
                        break
                    allow_jump = len(switches) < max_switches
                    if allow_jump and state.at_smallest:
                        before = (shortening(problem), force_of(problem))
                    outcome = state.step(allow_jump)
                    iterations += outcome["iterations"]
                    if outcome["jump"] and outcome["kind"] == "state":
                        # the smallest step's own descent went on to a distant stable
                        # state: the jump, recorded as _switch_branch records one
                        record = _switch_record(*before, 0, 0.0, outcome["why"])
                        record["unperturbed"] = True
                        res = outcome["descent"]
                        switches.append(_record_landing(record, res, problem, shortening, force_of))
                    elif outcome["kind"] == "refused":
                        cutbacks += 1
                        if not outcome["jump"]:
                            continue
                        if len(switches) >= max_switches:
                            ending = f"stopped after {max_switches} branch switches"
                            break
                        record = _switch_branch(
                            problem,
                            state.lam,
                            outcome["lam_to"],
                            0,
                            switch_amplitude,
                            shortening,
                            force_of,
                            failure=outcome["why"],
                            verbose=arc.verbose,
                        )
                        switches.append(record)
                        iterations += record["iterations"]
                        if not record["converged"] or record["negative_pivots"] != 0:
                            ending = (
                                f"branch switching failed at u = {state.lam * u_first * 1e3:.3f}"
                                f" mm ({record['reason']})"
                            )
                            if not allow_partial:
                                raise SolverError(
                                    f"FE snap: {ending}; F = {force_of(problem):.4g} N"
                                )
                            break
                        state.jumped(outcome["lam_to"])
                    rec(-1, state.lam, problem)
                    seg_u.append(state.lam * u_first)
                    seg_F.append(force_of(problem))
                    seg_neg.append(0)
                    track["disp_steps"] = track.get("disp_steps", 0) + 1
                    track["du"] = state.du
                    dw, dlam = state.previous()
                    save(state.lam, dw, dlam, float("nan"), 0.0, iterations, cutbacks,
                         arc_steps)  # fmt: skip
            u_end = seg_u[-1] if seg_u else lam_1 * u_first
            F_end = seg_F[-1] if seg_F else force[-1]
            if ending == "complete" and u_end < u_max * (1 - 1e-9):
                ending = (
                    f"turned back in u at {track['best'] * 1e3:.3f} mm"
                    if track["back"] >= TURN_STEPS
                    else f"ended after {arc.max_steps} arc-length steps"
                )
            if u_end < u_max and not allow_partial:
                why = (
                    f"the path turns back in u at {track['best'] * 1e3:.3f} mm "
                    "(a limit point in u or a bifurcation of the symmetric path)"
                    if track["back"] >= TURN_STEPS and track.get("mode") != "displacement"
                    else ending
                )
                arc_info = (
                    ""
                    if last is None
                    else f", last arc length {last.arc_lengths[-1]:.3g} m, residual "
                    f"{last.residuals[-1]:.3e}"
                )
                raise SolverError(
                    f"FE snap: {why}; last state u = {u_end * 1e3:.3f} mm of "
                    f"{u_max * 1e3:.3f} mm, F = {F_end:.4g} N, "
                    f"{int(seg_neg[-1]) if seg_neg else 0} negative pivots, "
                    f"{arc_steps} arc-length steps, {track.get('disp_steps', 0)} "
                    f"displacement steps{arc_info}"
                )
            u = np.concatenate([u, np.array(seg_u, dtype=float)])
            force = np.concatenate([force, np.array(seg_F, dtype=float)])
            negs = np.concatenate([negs, np.array(seg_neg, dtype=int)])
            track_mode = track.get("mode")
    finally:
        problem.destroy()
    not_written = None
    if frames:
        from .bend_nl import _write_shapes

        try:
            _write_shapes(km, frames, vtk_path)
        except OSError as exc:
            not_written = exc
    F_snap, u_snap, F_min, bistable, u0 = snap_summary(u, force)
    result = FESnapResult(
        complete=bool(u[-1] >= u_max * (1 - 1e-9)),
        ending=ending,
        u=u,
        force=force,
        F_snap=F_snap,
        u_snap=u_snap,
        F_min=F_min,
        bistable=bistable,
        u_state0=u0,
        stroke=stroke,
        energy=SnapEnergy(REGIONS, TERMS, np.array(energies)),
        negative_pivots=negs,
        n_dofs=n_dofs,
        steps=len(u) - 1,
        newton_iterations=iterations,
        cutbacks=cutbacks,
        method=(
            "arc length (cylindrical, Crisfield)"
            + (" + branch switching" if switches else "")
            + (" + displacement steps" if track_mode == "displacement" else "")
        )
        if not displacement
        else "displacement control",
        h=h,
        strip_width=strip_width,
        runtime=time.perf_counter() - t0,
        vertex_size=vertex_size,
        switches=tuple(switches),
        options=options,
    )
    if not_written is not None:
        from meshes.files import OutputNotWritten

        raise OutputNotWritten(not_written, result) from not_written
    return result


def snap_summary(u: np.ndarray, force: np.ndarray) -> tuple:
    """``(F_snap, u_snap, F_min, bistable, u_state0)`` of a force-shortening path.

    ``F_snap``: the first local maximum, refined by the parabola through the three states
    around it (the largest force if there is none); a drop of the force at a branch switch
    (two states at the same shortening) after which the force climbs above its value
    before the drop, before it falls again, is no maximum (the symmetric path losing
    stability just before its peak: ``docs/shell_fe_snap.md``, "Branch switching");
    ``F_min``: the least force after it; ``u_state0``: where the force, negative after the
    peak, returns to zero (the stable contracted state; linear interpolation), or None.
    """
    u, force = np.asarray(u, float), np.asarray(force, float)
    du = np.diff(u)
    at_switch = np.abs(du) <= 1e-12 * max(float(np.abs(u).max(initial=0.0)), 1e-300)
    falling = np.flatnonzero(np.diff(force) < 0)
    i = int(np.argmax(force))
    for k in falling:
        if at_switch[k]:
            j = k + 1
            while j < len(force) - 1 and (force[j + 1] >= force[j] or at_switch[j]):
                j += 1
            if force[k + 1 : j + 1].max() > force[k]:
                continue
        i = int(k)
        break
    F_snap, u_snap = float(force[i]), float(u[i])
    if 0 < i < len(force) - 1 and u[i - 1] < u[i] < u[i + 1]:
        c = np.polyfit(u[i - 1 : i + 2], force[i - 1 : i + 2], 2)
        if c[0] < 0:
            xv = -c[1] / (2 * c[0])
            if u[i - 1] <= xv <= u[i + 1]:
                F_snap, u_snap = float(max(np.polyval(c, xv), force[i])), float(xv)
    after = force[i:]
    F_min = float(after.min())
    bistable = bool(F_min < 0)
    u0 = None
    neg = np.flatnonzero(after < 0)
    if len(neg):
        back = np.flatnonzero(after[neg[0] :] >= 0)
        if len(back):
            j = i + int(neg[0]) + int(back[0])
            t = -force[j - 1] / (force[j] - force[j - 1])
            u0 = float(u[j - 1] + t * (u[j] - u[j - 1]))
    return F_snap, u_snap, F_min, bistable, u0
