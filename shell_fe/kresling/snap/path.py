"""The path of the FE snap: :func:`kresling_snap_fe`, the branch switch and the
displacement steps past the first loss of stability."""

from __future__ import annotations

import json
import time

import numpy as np

from ..scene import snap_scene
from .options import (
    CONTINUATIONS,
    JUMP_ITERATIONS,
    METHODS,
    REGIONS,
    SNAP_OPTIONS,
    STEP_ITERATIONS,
    TERMS,
    TURN_STEPS,
    default_arc_options,
)
from .records import (
    _check_resumed_force,
    _EnergyProbe,
    _record_descent,
    _record_landing,
    _switch_record,
)
from .result import FESnapResult, SnapEnergy, snap_summary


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
    from ...continuation.branch_switching import descend_to_stable, lowest_eigenpairs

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
        from ...continuation.branch_switching import descend_to_stable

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

    from ...continuation.arc_length import solve_arc_length
    from ...linalg.solve import SolverError
    from ...problem.nonlinear import NewtonOptions, NonlinearShell
    from ..bend import vertex_values

    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if continuation not in CONTINUATIONS:
        raise ValueError(f"continuation must be one of {CONTINUATIONS}, got {continuation!r}")
    if isinstance(vertex_size, str):
        if vertex_size != "auto":
            raise ValueError(f"vertex_size must be a size [m], 'auto' or None, got {vertex_size!r}")
        from ..scene import DEFAULT_VERTEX_SIZE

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
            from ...continuation import checkpoint as snap_checkpoint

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
        from ..bend_nl import _write_shapes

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
