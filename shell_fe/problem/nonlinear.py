"""The geometrically nonlinear faceted shell (total Lagrangian, finite rotations, small strains).

Kinematics (per flat reference triangle, frame ``e1, e2, e3`` of :mod:`shell_fe.element.frames`,
``P = [e1 e2]``; unknowns in the global frame, the same spaces as the linear model:
displacement ``u`` (P2) and rotation vector ``theta`` (CR, or P2)):

* rotation ``R(theta) = I + a [theta]x + b [theta]x^2`` (Rodrigues), ``a = sin t / t``,
  ``b = (1 - cos t) / t^2``, ``t = |theta|``; for ``t^2 < ROTATION_SERIES_TOL`` the
  Taylor series ``a = 1 - t^2/6 + t^4/120``, ``b = 1/2 - t^2/24 + t^4/720`` (no ``0/0``
  and finite derivatives at ``theta = 0``);
* deformed tangent vectors ``F = (I + grad u) P`` (3x2), director ``d = R e3``, rotated
  in-plane axes ``t_a = R e_a``;
* Green-Lagrange membrane strain ``eps = (F^T F - I) / 2``;
* bending strain ``kappa = -sym(F^T grad(d) P)`` (reference facets are flat: ``kappa_0 = 0``);
* transverse shear ``gamma = F^T d``;
* drilling strain ``eps_d = (t2 . F e1 - t1 . F e2) / 2``.

All four vanish under every rigid motion (``u = (Q - I) X + c``, ``R = Q``) and their
linearizations at ``w = 0`` are exactly the strains of :func:`shell_fe.element.forms.strains`
(``delta d = theta x e3``), so the tangent at the reference state is the linear stiffness
matrix (test).  The energy densities and the sections are those of :mod:`shell_fe.element.forms`
(isotropic or bar-consistent Voigt membrane, per-region materials).

Limits of the rotation vector: the map is smooth everywhere but its differential is
singular at ``|theta| = 2 pi k`` (k >= 1); a path reaching a total rotation of ``2 pi``
(the closed roll-up of a cantilever) makes the tangent singular there and cannot be
followed to that point.  Kinks need no special treatment: ``theta`` is a global vector
shared by the triangles on either side of a fold.

Solution: Newton under load/prescribed-displacement control with a load factor ``lambda``
scaling every prescribed value and every load, uniform target steps ``k / n_steps`` that
are halved on failure (:class:`NewtonOptions`), MUMPS LDL^T (Cholesky, ``SYM = 2``)
factorizations, and a stability check of every converged state from the inertia of the
factorized tangent (MUMPS ``INFOG(12)``, the number of negative pivots, exact with
``ICNTL(13) = 1``; Dirichlet rows are unit diagonals and add none).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..element.forms import (
    ShellFields,
)
from ..element.kinematics import (
    ROTATION_SERIES_TOL,
    nonlinear_energy,
    nonlinear_strains,
    rotation_map,
)
from ..element.material import ShellMaterial
from ..element.membrane import BarMembrane
from ..jit import nonlinear_jit_options
from ..linalg.inertia import factor_with_inertia, ldlt_solver, round_off_floor
from .linear import (
    ShellOptions,
    SolverError,
    _add_point_loads,
    _entities,
    _global_count,
    function_space,
    shell_fields,
)
from .mesh import ShellMesh
from .nonlinear_spec import LineMoment, NewtonOptions, NonlinearPath
from .spec import Fix, LineLoad, PointLoad, SurfaceLoad

__all__ = [
    "ROTATION_SERIES_TOL",
    "LineMoment",
    "NewtonOptions",
    "NonlinearPath",
    "NonlinearShell",
    "nonlinear_energy",
    "nonlinear_strains",
    "rotation_map",
]


@dataclass
class _Prescribed:
    dofs: np.ndarray
    owned: np.ndarray
    value: float
    bc: object


@dataclass(eq=False)
class NonlinearShell:
    """A nonlinear shell problem: forms, supports, loads and the Newton path solver.

    Build with :meth:`create`; :meth:`solve_path` follows ``lambda`` from 0 to 1.
    """

    shell_mesh: ShellMesh
    options: ShellOptions
    V: object
    w: object
    fields: ShellFields
    residual_form: object
    jacobian_form: object
    prescribed: list
    f_ext: object
    n_dofs: int
    _ksp: object = field(default=None, repr=False)
    _shifted_ksp: object = field(default=None, repr=False)
    _A: object = field(default=None, repr=False)
    _lift: object = field(default=None, repr=False)
    _last_negative_pivots: int = field(default=-1, repr=False)
    _timings: dict = field(default_factory=dict, repr=False)

    def _tick(self, key: str, t0: float) -> None:
        self._timings[key] = self._timings.get(key, 0.0) + time.perf_counter() - t0

    @classmethod
    def create(
        cls,
        shell_mesh: ShellMesh,
        materials: ShellMaterial | Mapping[int | str, ShellMaterial],
        fixes: Iterable[Fix] = (),
        loads: Iterable[PointLoad | LineLoad | SurfaceLoad | LineMoment] = (),
        options: ShellOptions | None = None,
        membrane: BarMembrane | None = None,
    ) -> NonlinearShell:
        """Set up the problem (same arguments as :func:`shell_fe.solve_shell`, plus
        :class:`LineMoment` loads).  Prescribed values and loads are those at ``lambda = 1``."""
        import dolfinx_solver  # noqa: F401
        import ufl
        from dolfinx import fem
        from dolfinx.fem import petsc as fpetsc
        from petsc4py import PETSc

        options = options or ShellOptions()
        msh = shell_mesh.mesh
        tdim = msh.topology.dim
        for dim in (0, 1, 2):
            msh.topology.create_connectivity(dim, tdim)
        V = function_space(msh, options)
        fields = shell_fields(shell_mesh, materials, membrane)
        w = fem.Function(V)
        energy = sum(nonlinear_energy(w, msh, fields, options).values())
        v, dw = ufl.TestFunction(V), ufl.TrialFunction(V)
        residual = ufl.derivative(energy, w, v)
        jacobian = ufl.derivative(residual, w, dw)
        residual_form = fem.form(residual, jit_options=nonlinear_jit_options())
        jacobian_form = fem.form(jacobian, jit_options=nonlinear_jit_options())

        prescribed = []
        n_owned = V.dofmap.index_map.size_local * V.dofmap.index_map_bs
        for fix in fixes:
            ents = _entities(shell_mesh, fix.where)
            sub_field = 0 if fix.field == "u" else 1
            n_found = 0
            for c in fix.components:
                sub = V.sub(sub_field).sub(c)
                dofs = np.asarray(fem.locate_dofs_topological(sub, fix.where.dim, ents))
                n_found += len(dofs)
                bc = fem.dirichletbc(PETSc.ScalarType(0.0), dofs, sub)
                prescribed.append(
                    (
                        len(prescribed),
                        fix,
                        _Prescribed(dofs, dofs[dofs < n_owned], float(fix.value), bc),
                    )
                )
            if _global_count(msh.comm, n_found) == 0:
                raise ValueError(
                    f"Fix on {fix.field} {fix.components}: no degree of freedom "
                    f"found (locator {fix.where})"
                )
        f_ext = _external_vector(shell_mesh, V, tuple(loads))
        fpetsc.set_bc(f_ext, [p.bc for _, _, p in prescribed])
        n_dofs = V.dofmap.index_map.size_global * V.dofmap.index_map_bs
        return cls(
            shell_mesh,
            options,
            V,
            w,
            fields,
            residual_form,
            jacobian_form,
            prescribed,
            f_ext,
            int(n_dofs),
        )

    # -- assembly -----------------------------------------------------------------------
    @property
    def bcs(self) -> list:
        return [p.bc for _, _, p in self.prescribed]

    def _set_prescribed(self, lam: float) -> None:
        arr = self.w.x.array
        for _, _, p in self.prescribed:
            arr[p.dofs] = lam * p.value

    def internal_force(self):
        """``dU/dw`` at the current state (PETSc Vec, ghosts summed, no BC applied)."""
        from dolfinx.fem import petsc as fpetsc
        from petsc4py import PETSc

        t0 = time.perf_counter()
        b = fpetsc.assemble_vector(self.residual_form)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self._tick("vector_assembly", t0)
        return b

    def residual(self, lam: float):
        """Out-of-balance force ``dU/dw - lambda f_ext`` with zero Dirichlet rows (Vec)."""
        return self.residual_and_force_norm(lam)[0]

    def residual_and_force_norm(self, lam: float) -> tuple:
        """:meth:`residual` and ``|dU/dw|_2`` over all rows (the reactions included) [N],
        from one assembly of the internal force."""
        from dolfinx.fem import petsc as fpetsc

        b = self.internal_force()
        force_norm = float(b.norm())
        b.axpy(-lam, self.f_ext)
        fpetsc.set_bc(b, self.bcs)
        return b, force_norm

    def tangent(self):
        """The tangent stiffness at the current state (Dirichlet rows/columns: unit diagonal)."""
        from dolfinx.fem import petsc as fpetsc
        from petsc4py import PETSc

        if self._A is None:
            self._A = fpetsc.create_matrix(self.jacobian_form)
        A = self._A
        t0 = time.perf_counter()
        A.zeroEntries()
        fpetsc.assemble_matrix(A, self.jacobian_form, bcs=self.bcs)
        A.assemble()
        self._tick("matrix_assembly", t0)
        A.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        return A

    def reference_tangent(self):
        """The tangent at ``w = 0`` without boundary conditions (for the linearization test)."""
        from dolfinx.fem import petsc as fpetsc

        saved = self.w.x.array.copy()
        self.w.x.array[:] = 0.0
        A = fpetsc.assemble_matrix(self.jacobian_form)
        A.assemble()
        self.w.x.array[:] = saved
        return A

    def _factor(self, A) -> tuple[object, int]:
        """LDL^T of ``A`` (MUMPS); returns the KSP and the number of negative pivots."""
        if self._ksp is None:
            self._ksp = ldlt_solver(A.getComm().tompi4py())
        t0 = time.perf_counter()
        try:
            negative, why = factor_with_inertia(self._ksp, A)
        finally:
            if "factorizations" not in self._timings:
                self._timings["first_factorization"] = time.perf_counter() - t0
            self._tick("factorization", t0)
            self._timings["factorizations"] = self._timings.get("factorizations", 0) + 1
        if why is not None:
            raise _StepFailure(why)
        return self._ksp, negative

    def shifted_solver(self):
        """A second MUMPS LDL^T solver (:func:`ldlt_solver`), kept for the life of the
        problem, for matrices with the tangent's pattern whose factorization must not
        replace the one in the problem's own solver (the shifted tangents of
        :func:`shell_fe.continuation.branch_switching.descend_to_stable`).  Kept, it keeps MUMPS's
        symbolic analysis (the ordering of the pattern) from one factorization to the
        next; a new solver repeats it (graded h = 32 mm, 50835 DOFs, two ranks: 0.23-0.33 s
        for the first factorization of a new solver, 0.09-0.12 s for the next ones)."""
        if self._shifted_ksp is None:
            self._shifted_ksp = ldlt_solver(self.shell_mesh.mesh.comm)
        return self._shifted_ksp

    def negative_pivots(self) -> int:
        """Negative pivots of the tangent at the current state (0: stable)."""
        _, neg = self._factor(self.tangent())
        return neg

    # -- Newton ------------------------------------------------------------------------
    def _newton(self, lam: float, newton: NewtonOptions, r_ref: float) -> tuple[int, float, float]:
        """Newton at fixed ``lambda`` from the current state; returns (iterations, |R|, R_ref)."""
        from petsc4py import PETSc

        self._set_prescribed(lam)
        self.w.x.scatter_forward()
        b = self.residual(lam)
        rnorm = b.norm()
        r_ref = max(r_ref, rnorm, lam * self.f_ext.norm())
        dx = b.duplicate()
        inf = PETSc.NormType.NORM_INFINITY
        rprev = np.inf
        try:
            for it in range(1, newton.max_iterations + 1):
                if not np.isfinite(rnorm):
                    raise _StepFailure("non-finite residual", it, rnorm)
                A = self.tangent()
                a_norm = A.norm(inf)
                ksp, self._last_negative_pivots = self._factor(A)
                b.scale(-1.0)
                t0 = time.perf_counter()
                ksp.solve(b, dx)
                self._tick("solve", t0)
                if ksp.getConvergedReason() < 0:
                    raise _StepFailure("linear solve failed", it, rnorm)
                self.w.x.petsc_vec.axpy(1.0, dx)
                self.w.x.scatter_forward()
                b.destroy()
                b = self.residual(lam)
                rnorm = b.norm()
                dnorm = dx.norm(inf)
                wnorm = self.w.x.petsc_vec.norm(inf)
                if newton.verbose and self.shell_mesh.mesh.comm.rank == 0:
                    print(
                        f"  lambda {lam:.6g} it {it}: |R| {rnorm:.3e} (ref {r_ref:.3e}) "
                        f"|dw| {dnorm:.3e} |w| {wnorm:.3e}",
                        flush=True,
                    )
                if not (np.isfinite(rnorm) and np.isfinite(dnorm)):
                    raise _StepFailure("non-finite state", it, rnorm)
                if it >= 3 and rnorm > max(newton.divergence_factor * r_ref, rprev):
                    raise _StepFailure("divergence", it, rnorm)
                rprev = rnorm
                floor = round_off_floor(a_norm, wnorm)
                if rnorm <= max(
                    newton.residual_rtol * r_ref, floor
                ) and dnorm <= newton.increment_rtol * max(wnorm, 1e-300):
                    return it, rnorm, r_ref
            raise _StepFailure("no convergence", newton.max_iterations, rnorm)
        finally:
            b.destroy()
            dx.destroy()

    def _tangent_predictor(self, lam: float, lam_to: float) -> None:
        """``w += dw`` with ``K(w) dw = -R(w)`` on the free dofs and ``dw`` = the prescribed
        increment from ``lam`` to ``lam_to`` on the prescribed ones (its coupling
        ``K_fp dw_p`` lifted to the right-hand side).  ``self._ksp`` must hold the
        factorization of the tangent at the current state."""
        from dolfinx import fem
        from dolfinx.fem import petsc as fpetsc
        from petsc4py import PETSc

        if self._lift is None:
            self._lift = fem.Function(self.V)
        inc = self._lift.x.array
        inc[:] = 0.0
        for _, _, p in self.prescribed:
            inc[p.dofs] = (lam_to - lam) * p.value
        g = self._lift.x.petsc_vec
        t0 = time.perf_counter()
        b = fpetsc.assemble_vector(self.residual_form)
        fpetsc.apply_lifting(b, [self.jacobian_form], bcs=[self.bcs], x0=[g], alpha=1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        self._tick("vector_assembly", t0)
        b.axpy(-lam, self.f_ext)  # R(w) + K_fp dw_p on the free rows
        fpetsc.set_bc(b, self.bcs, g, 1.0)  # -dw_p on the prescribed rows
        b.scale(-1.0)
        dx = b.duplicate()
        try:
            t0 = time.perf_counter()
            self._ksp.solve(b, dx)
            self._tick("solve", t0)
            if self._ksp.getConvergedReason() < 0:
                raise _StepFailure("predictor solve failed")
            self.w.x.petsc_vec.axpy(1.0, dx)
            self.w.x.scatter_forward()
        finally:
            b.destroy()
            dx.destroy()

    def reactions(self) -> np.ndarray:
        """Sum of ``dU/dw`` over the owned dofs of every prescribed component, per Fix [N]."""
        from mpi4py import MPI

        b = self.internal_force()
        local = self._sum_per_fix(b.getArray(readonly=True))
        b.destroy()
        return self.shell_mesh.mesh.comm.allreduce(local, op=MPI.SUM)

    def _sum_per_fix(self, arr: np.ndarray) -> np.ndarray:
        fixes: list = []
        for _, fix, p in self.prescribed:
            if not fixes or fixes[-1][0] is not fix:
                fixes.append([fix, 0.0])
            fixes[-1][1] += float(arr[p.owned].sum())
        return np.array([s for _, s in fixes])

    def solve_path(
        self,
        newton: NewtonOptions | None = None,
        probes: Mapping[str, Callable[[NonlinearShell], float]] | None = None,
        *,
        on_step: Callable[[int, float, NonlinearShell], None] | None = None,
    ) -> NonlinearPath:
        """Follow ``lambda`` from 0 to 1 (target steps ``k / n_steps``, halved on failure).

        ``on_step(k, lam, self)``, if given, is called on every rank at the reference state
        (``k = 0``, ``lam = 0``) and at every converged step ``k`` (after its stability
        check), with the current state in ``self.w``; it must not change the state.

        Raises
        ------
        SolverError
            If a step still fails after ``max_cutbacks`` halvings (message: step, load
            factor, iteration, residual) or, with ``require_stable``, at the first converged
            state whose tangent has a negative pivot.
        """
        newton = newton or NewtonOptions()
        probes = dict(probes or {})
        t0 = time.perf_counter()
        self._timings = {}
        failed_iterations = 0
        self.w.x.array[:] = 0.0
        lams, reacts, its, res, negs = [0.0], [self.reactions()], [0], [0.0], []
        pr = {k: [f(self)] for k, f in probes.items()}
        negs.append(self.negative_pivots() if newton.check_stability else -1)
        factored = newton.check_stability  # self._ksp holds the tangent at the state
        if on_step is not None:
            on_step(0, 0.0, self)
        r_ref = 0.0
        cutbacks = 0
        min_dlam = 1.0 / newton.n_steps / 2**newton.max_cutbacks
        lam_prev, w_prev = None, None  # the previous converged state (secant predictor)
        for k in range(1, newton.n_steps + 1):
            target = k / newton.n_steps
            lam = (k - 1) / newton.n_steps
            dlam = target - lam
            spent = 0
            while lam < target - 1e-14:
                step_to = min(target, lam + dlam)
                saved = self.w.x.array.copy()
                tangent = newton.predictor == "tangent" and (factored or lam_prev is None)
                try:
                    if tangent:
                        if not factored:  # one factorization at the converged state
                            self._factor(self.tangent())
                        self._tangent_predictor(lam, step_to)
                    elif lam_prev is not None:
                        self.w.x.array[:] += (step_to - lam) / (lam - lam_prev) * (saved - w_prev)
                    factored = False
                    n_it, rnorm, r_ref = self._newton(step_to, newton, r_ref)
                    spent += n_it
                except _StepFailure as exc:
                    factored = False
                    spent += exc.iteration
                    failed_iterations += exc.iteration
                    self.w.x.array[:] = saved
                    cutbacks += 1
                    dlam *= 0.5
                    if dlam < min_dlam * (1 - 1e-12):
                        raise SolverError(
                            f"nonlinear shell: step {k}/{newton.n_steps} (load factor "
                            f"{step_to:.6g}) failed with the smallest step {2 * dlam:.3g} "
                            f"({newton.max_cutbacks} halvings): {exc.reason} at iteration "
                            f"{exc.iteration}, residual {exc.residual:.3e}"
                        ) from None
                    continue
                lam_prev, w_prev = lam, saved
                lam = step_to
                if n_it <= 4:  # easy sub-step: try a longer one
                    dlam = min(2.0 * dlam, 1.0 / newton.n_steps)
            neg = -1
            if newton.check_stability:
                # the factorization of the last Newton iteration: the tangent at the last
                # iterate before the final correction (|dw|_inf <= increment_rtol |w|_inf)
                neg = self._last_negative_pivots
                factored = True
                if neg and newton.require_stable:
                    raise SolverError(
                        f"nonlinear shell: the converged state of step {k}/{newton.n_steps} "
                        f"(load factor {target:.6g}) is unstable: {neg} negative pivots of "
                        f"the tangent (iteration {spent}, residual {rnorm:.3e})"
                    )
            if newton.verbose and self.shell_mesh.mesh.comm.rank == 0:
                print(
                    f"step {k}: lambda {target:.6g}, {spent} iterations, {neg} negative pivots",
                    flush=True,
                )
            lams.append(target)
            reacts.append(self.reactions())
            its.append(spent)
            res.append(rnorm)
            negs.append(neg)
            for key, f in probes.items():
                pr[key].append(f(self))
            if on_step is not None:
                on_step(k, target, self)
        return NonlinearPath(
            load_factor=np.array(lams),
            reactions=np.array(reacts),
            probes={k: np.array(v) for k, v in pr.items()},
            iterations=np.array(its, dtype=int),
            residuals=np.array(res),
            negative_pivots=np.array(negs, dtype=int),
            cutbacks=cutbacks,
            n_dofs=self.n_dofs,
            runtime=time.perf_counter() - t0,
            timings={**self._timings, "failed_iterations": failed_iterations},
        )

    def linear_reactions(self) -> np.ndarray:
        """Reactions per Fix [N] of the linear problem at ``lambda = 1`` solved with the
        tangent at ``w = 0`` (the first Newton iterate), ``K0 w1`` summed per Fix; the state
        is reset to 0 afterwards."""
        from dolfinx.fem import petsc as fpetsc
        from mpi4py import MPI

        self.w.x.array[:] = 0.0
        K0 = self.reference_tangent()
        ksp, _ = self._factor(self.tangent())
        self._set_prescribed(1.0)
        g = self.w.x.petsc_vec.copy()
        self.w.x.array[:] = 0.0
        b = g.duplicate()
        K0.mult(g, b)
        b.aypx(-1.0, self.f_ext)  # f_ext - K0 g
        fpetsc.set_bc(b, self.bcs)
        dx = b.duplicate()
        ksp.solve(b, dx)
        dx.axpy(1.0, g)  # w1 = g + dx
        r = b.duplicate()
        K0.mult(dx, r)
        local = self._sum_per_fix(r.getArray(readonly=True))
        for obj in (b, dx, g, r, K0):
            obj.destroy()
        return self.shell_mesh.mesh.comm.allreduce(local, op=MPI.SUM)

    def displacement_at(self, point, tol: float = 1e-6) -> np.ndarray:
        """Displacement [m] at the P2 node nearest ``point`` (current state)."""
        from .linear import _nodal_value

        return _nodal_value(self.w.sub(0).collapse(), point, tol)

    def rotation_at(self, point, tol: float = 1e-6) -> np.ndarray:
        """Rotation vector [rad] at the rotation node nearest ``point`` (current state)."""
        from .linear import _nodal_value

        return _nodal_value(self.w.sub(1).collapse(), point, tol)

    def destroy(self) -> None:
        """Free the PETSc objects."""
        for obj in (self._ksp, self._shifted_ksp, self._A, self.f_ext):
            if obj is not None:
                obj.destroy()
        self._ksp = self._shifted_ksp = self._A = self._lift = None


class _StepFailure(Exception):
    def __init__(self, reason: str, iteration: int = 0, residual: float = float("nan")):
        super().__init__(reason)
        self.reason, self.iteration, self.residual = reason, iteration, residual


def _external_vector(shell_mesh: ShellMesh, V, loads):
    """The load vector at ``lambda = 1`` (dead loads; ghosts summed)."""
    import dolfinx_solver  # noqa: F401
    import ufl
    from dolfinx import fem
    from dolfinx import mesh as dmesh
    from dolfinx.fem import petsc as fpetsc
    from petsc4py import PETSc

    msh = shell_mesh.mesh
    comm = msh.comm
    v = ufl.TestFunction(V)
    v_u, v_t = ufl.split(v)
    zero = fem.Constant(msh, PETSc.ScalarType((0.0, 0.0, 0.0)))
    L = ufl.dot(zero, v_u) * ufl.dx
    line_forms = []
    point_loads = []
    boundary = dmesh.exterior_facet_indices(msh.topology)
    for load in loads:
        if isinstance(load, SurfaceLoad):
            f = fem.Constant(msh, PETSc.ScalarType(tuple(load.force_per_area)))
            if load.where is None:
                L += ufl.dot(f, v_u) * ufl.dx
            else:
                cells = _entities(shell_mesh, load.where)
                Q0 = fem.functionspace(msh, ("DG", 0))
                chi = fem.Function(Q0)
                chi.x.array[Q0.dofmap.list[cells, 0]] = 1.0
                chi.x.scatter_forward()
                L += chi * ufl.dot(f, v_u) * ufl.dx
        elif isinstance(load, (LineLoad, LineMoment)):
            edges = _entities(shell_mesh, load.where)
            if _global_count(comm, len(np.setdiff1d(edges, boundary))):
                raise ValueError(f"{type(load).__name__}: only boundary edges are supported")
            if _global_count(comm, len(edges)) == 0:
                raise ValueError(f"{type(load).__name__}: its locator selects no edge")
            mt = dmesh.meshtags(
                msh, 1, np.sort(edges).astype(np.int32), np.ones(len(edges), dtype=np.int32)
            )
            ds = ufl.ds(domain=msh, subdomain_data=mt, subdomain_id=1)
            if isinstance(load, LineLoad):
                f = fem.Constant(msh, PETSc.ScalarType(tuple(load.force_per_length)))
                line_forms.append(ufl.dot(f, v_u) * ds)
            else:
                m = fem.Constant(msh, PETSc.ScalarType(tuple(load.moment_per_length)))
                line_forms.append(ufl.dot(m, v_t) * ds)
        elif isinstance(load, PointLoad):
            point_loads.append(load)
        else:
            raise TypeError(f"unknown load type {type(load).__name__}")
    b = fpetsc.assemble_vector(fem.form(L))
    for form in line_forms:
        bl = fpetsc.assemble_vector(fem.form(form))
        b.axpy(1.0, bl)
        bl.destroy()
    b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    if point_loads:
        _add_point_loads(V, b, point_loads)
    return b
