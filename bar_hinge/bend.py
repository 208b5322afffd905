"""The three-point bending scene of the paper (Section 3.1, Eq. 6).

An assembly of modules (two by default) lies along ``z``; the two end polygons
rest on supports and the polygon at mid-span is pushed down (``-y``) to ``y_max``
in displacement steps.  With ``F`` the total force on the pushed polygon and
``L`` the module length at the tested state, the paper's effective bending
stiffness is ``K_B = F L / atan(y / L)``.

Supports and load (the default, ``support="axis"``, ``axial="free"``)
    * the centre node of each end polygon is held in ``x`` and ``y``: the end
      polygons turn freely about the transverse axis through their centre, the
      "rotation axis of the Kresling module" from which Eq. 6 measures ``L``;
    * the first centre is also held in ``z`` (pin), the last one slides axially
      (roller); one vertex of the first end polygon is held in ``y`` to remove
      the rigid spin about the axis.  The end polygons are otherwise free to twist;
    * every node of the mid-span polygon (the polygon joining the two modules) is
      pushed by ``u_y = -y`` (a rigid indenter), free in ``x`` and ``z``.

    ``support="ring"`` instead holds every node of both end polygons in ``y``,
    which also clamps their twist about the assembly axis.  ``axial="fixed"``
    also holds the last centre in ``z`` (no sliding).  ``docs/bend.md`` compares the
    variants: the twist clamp, not the axial restraint, is what stiffens the
    state (0) response (K_B at 0.5 mm is 2.4 times the tangent for (8, 0.8, 15)).

K_B definitions reported
    * ``K_B_tangent`` - ``L**2 dF/dy`` at ``y = 0`` (the limit of Eq. 6 as y -> 0),
      from the linear stiffness of the stress-free state;
    * ``K_B_secant`` - Eq. 6 at ``y_max``;
    * ``K_B_fit`` - the slope of the moment-angle curve ``M = F L`` against
      ``phi = atan(y/L)``: the least-squares line through the origin over the
      whole curve, ``int M phi dphi / int phi**2 dphi`` by Simpson's rule along
      the path (error O(step^4)).  The paper compares models and experiments by "the slope
      of these moment-angle curves" (Table 1), so this is the reported ``K_B``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .design import KreslingDesign
from .kresling import KreslingAssembly, KreslingStiffness, build_assembly
from .solvers import (
    BoundaryConditions,
    ConvergenceError,
    PathResult,
    load_dense_lapack,
    solve_displacement_control,
)
from .structure import BarHingeStructure, _compiled_module, kernel_in_use

__all__ = ["BendResult", "bend_boundary_conditions", "moment_angle_slope", "three_point_bend"]

Axial = Literal["free", "fixed"]
Support = Literal["axis", "ring"]


@dataclass(frozen=True)
class BendResult:
    """Result of a three-point bend.

    Attributes
    ----------
    state : int
    y : (n,) array
        Imposed mid-span deflection [m], starting at 0.
    force : (n,) array
        Total force on the pushed polygon [N].
    moment : (n,) array
        ``F L`` [N m].
    angle : (n,) array
        ``atan(y / L)`` [rad].
    module_length : float
        ``L`` [m].
    K_B_tangent, K_B_secant, K_B_fit : float
        Bending stiffness [N m/rad] (see module docstring).
    iterations : int
        Total Newton iterations.
    runtime : float
        Wall time of the solve [s]: building the assembly, the path, the stability check
        and K_B (not the imports: the first call of a process loads LAPACK before the clock
        starts).
    path : PathResult
        The full equilibrium path (displacements of every node).
    """

    state: int
    y: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    angle: np.ndarray
    module_length: float
    K_B_tangent: float
    K_B_secant: float
    K_B_fit: float
    iterations: int
    runtime: float
    path: PathResult
    assembly: KreslingAssembly
    axial: str = "free"
    support: str = "axis"

    @property
    def K_B(self) -> float:
        """The reported K_B [N m/rad]: the slope of the moment-angle curve (``K_B_fit``)."""
        return self.K_B_fit

    def is_stable(self) -> bool:
        """Whether every converged state of the path is a stable equilibrium.

        Checks that the tangent stiffness on the free DOFs is positive definite at each
        state (a Cholesky factorization succeeds).  Computed on demand (one assembly and
        one factorization per state).
        """
        bc, _ = bend_boundary_conditions(self.assembly, 1.0, self.axial, self.support)
        return _first_unstable_state(self.assembly, bc, self.path) is None


def bend_boundary_conditions(
    assembly: KreslingAssembly, y: float, axial: Axial = "free", support: Support = "axis"
) -> tuple[BoundaryConditions, np.ndarray]:
    """Supports and the mid-span push of the three-point bend (see the module docstring).

    Returns the boundary conditions (prescribed ``u_y = -y`` on the pushed
    polygon) and the prescribed DOFs, whose reactions sum to ``-F``.
    """
    if axial not in ("free", "fixed"):
        raise ValueError(f"axial must be 'free' or 'fixed', got {axial!r}")
    if support not in ("axis", "ring"):
        raise ValueError(f"support must be 'axis' or 'ring', got {support!r}")
    n_rings = assembly.n_rings
    if n_rings % 2 == 0:
        raise ValueError(
            "the three-point bend needs a polygon at mid-span (an even number of cells)"
        )
    first, last, mid = 0, n_rings - 1, n_rings // 2
    c0, c1 = 3 * assembly.ring_centres[first], 3 * assembly.ring_centres[last]
    fixed = [np.array([c0 + 0, c0 + 1, c0 + 2, c1 + 0, c1 + 1])]
    if support == "axis":
        fixed.append(np.array([3 * assembly.ring_nodes[first][0] + 1]))
    else:
        fixed += [assembly.ring_dofs(first, (1,)), assembly.ring_dofs(last, (1,))]
    if axial == "fixed":
        fixed.append(np.array([c1 + 2]))
    pushed = assembly.ring_dofs(mid, (1,))
    bc = BoundaryConditions(
        fixed=np.concatenate(fixed),  # sorted and made unique by BoundaryConditions
        prescribed=pushed,
        prescribed_values=np.full(len(pushed), -y),
    )
    return bc, pushed


def check_bend_input(design: KreslingDesign, state: int, n_modules: int, y_max: float) -> float:
    """The module length at ``state`` [m]; ``ValueError`` naming the parameter for a bend
    that cannot be set up."""
    if n_modules < 2 or n_modules % 2:
        raise ValueError(f"n_modules must be an even number >= 2, got {n_modules}")
    if not (math.isfinite(y_max) and y_max > 0):
        raise ValueError(f"y_max must be > 0 m, got {y_max}")
    L = design.module_length(state)
    if L <= 0:
        raise ValueError(
            f"the module length at state ({state}) is 0 (L0 = 0): Eq. 6 needs "
            "L > 0; use L0 > 0 for a bend at state (0)"
        )
    return L


def three_point_bend(
    design: KreslingDesign,
    state: int,
    *,
    n_modules: int = 2,
    stiffness: KreslingStiffness | None = None,
    y_max: float = 5e-3,
    n_steps: int = 4,
    axial: Axial = "free",
    support: Support = "axis",
    rtol: float = 1e-9,
    check_stability: bool = True,
    max_refinements: int = 2,
) -> BendResult:
    """Three-point bend of ``n_modules`` modules at one state.

    Parameters
    ----------
    design : KreslingDesign
    state : {0, 1}
    n_modules : int
        Number of modules (even, so that a polygon sits at mid-span; default 2).
    stiffness : KreslingStiffness, optional
        Stiffness categories (paper defaults).
    y_max : float
        Final mid-span deflection [m] (5 mm in the paper), > 0.
    n_steps : int
        Displacement steps (>= 1); each is subdivided automatically if needed.
        The default 4 puts ``K_B`` within 1e-4 of its converged value for the
        Table designs (Simpson's rule, docs/bend.md).
    axial : {"free", "fixed"}
        Whether the roller end may slide along the axis (see the module docstring).
    support : {"axis", "ring"}
        Pins at the end polygon centres (default) or the whole end rings held in ``y``.
    check_stability : bool
        Check that every converged state is a stable equilibrium (positive definite
        tangent on the free DOFs).  A path through an unstable state has jumped
        between equilibrium branches: it is recomputed with twice the steps, up to
        ``max_refinements`` times, and then :class:`ConvergenceError` is raised.

    Notes
    -----
    Many bends in one process (a loop over designs): call this inside
    ``bar_hinge.structure.element_kernel("auto")``, which uses the compiled kernel and the
    compiled Newton corrector where numba is installed (both K_B of a Table design in
    2-6 ms instead of 17-40 ms, after 0.5-0.7 s to load the kernel once per process; the
    results agree with the default numpy kernel's to about 1e-11, docs/performance.md).
    """
    L = check_bend_input(design, state, n_modules, y_max)
    load_dense_lapack()  # runtime: the solve, not the first import of LAPACK
    t0 = time.perf_counter()
    assembly = build_assembly(design, [state] * n_modules, stiffness)
    bc, pushed = bend_boundary_conditions(assembly, y_max, axial, support)
    path, _ = stable_bend_path(
        assembly,
        bc,
        n_steps,
        y_max=y_max,
        rtol=rtol,
        max_refinements=max_refinements,
        check_stability=check_stability,
    )
    y = path.load_factor * y_max
    force = -path.reactions[:, pushed].sum(axis=1)
    moment = force * L
    angle = np.arctan(y / L)
    K_tan = L * L * _initial_slope(assembly, bc, pushed, y_max)
    K_sec = float(moment[-1] / angle[-1])
    K_fit = moment_angle_slope(angle, moment)
    return BendResult(
        state=int(state),
        y=y,
        force=force,
        moment=moment,
        angle=angle,
        module_length=L,
        K_B_tangent=K_tan,
        K_B_secant=K_sec,
        K_B_fit=K_fit,
        iterations=path.total_iterations,
        runtime=time.perf_counter() - t0,
        path=path,
        assembly=assembly,
        axial=axial,
        support=support,
    )


def stable_bend_path(
    assembly: KreslingAssembly,
    bc: BoundaryConditions,
    n_steps: int,
    *,
    y_max: float,
    rtol: float,
    max_refinements: int,
    check_stability: bool = True,
    u0: np.ndarray | None = None,
    what: str = "bend",
) -> tuple[PathResult, int]:
    """The displacement-controlled bend path from ``u0`` (default the reference state) and
    its step count, with every converged state stable.

    A path through an unstable state has jumped between equilibrium branches: it is
    recomputed with twice the steps, up to ``max_refinements`` times, then
    :class:`ConvergenceError` is raised (``what`` names the path in its message).
    ``y_max`` [m] only converts the load factor of the message into a deflection.
    """
    steps = n_steps
    for attempt in range(max_refinements + 1):
        path = solve_displacement_control(assembly.structure, bc, steps, rtol=rtol, u0=u0)
        unstable = _first_unstable_state(assembly, bc, path) if check_stability else None
        if unstable is None:
            return path, steps
        if attempt == max_refinements:
            raise ConvergenceError(
                f"the {what} path has an unstable equilibrium at y = "
                f"{path.load_factor[unstable] * y_max * 1e3:.3g} mm (tangent not positive "
                f"definite) with {steps} steps and after {max_refinements} refinements: the "
                "structure would snap; K_B is not defined",
                step=int(unstable),
                iteration=int(path.iterations[unstable]),
                residual=float(path.residuals[unstable]),
                load_factor=float(path.load_factor[unstable]),
            )
        steps *= 2
    raise AssertionError("unreachable")  # the loop returns or raises


def _first_unstable_state(
    assembly: KreslingAssembly, bc: BoundaryConditions, path: PathResult
) -> int | None:
    """Index of the first converged state whose free tangent is not positive definite."""
    pd = path.positive_definite
    if pd is not None and all(v is not None for v in pd):
        bad = [i for i, v in enumerate(pd) if i > 0 and not v]
        return bad[0] if bad else None
    import scipy.linalg as sla  # only here: the dense solver records the stability itself

    structure = assembly.structure
    free = bc.free(structure.n_dofs)
    for i, u in enumerate(path.displacements[1:], start=1):
        _, K = structure.force_and_stiffness(u)
        try:
            sla.cho_factor(K.toarray()[np.ix_(free, free)], check_finite=False)
        except np.linalg.LinAlgError:
            return i
    return None


def moment_angle_slope(angle: np.ndarray, moment: np.ndarray) -> float:
    """Least-squares slope through the origin of a moment-angle curve [N m/rad].

    ``int M phi dphi / int phi**2 dphi`` over the sampled curve (Simpson's rule, which
    falls back to the trapezoidal rule on two points).
    """
    angle = np.asarray(angle, dtype=float)
    moment = np.asarray(moment, dtype=float)
    from ._quadrature import simpson  # scipy.integrate.simpson without its import cost

    num = simpson(moment * angle, x=angle)
    den = simpson(angle * angle, x=angle)
    if not den > 0:
        raise ValueError("the moment-angle curve needs at least two distinct angles")
    return float(num / den)


def _initial_slope(
    assembly: KreslingAssembly, bc: BoundaryConditions, pushed: np.ndarray, y_max: float
) -> float:
    """dF/dy at y = 0 from the linear stiffness (static condensation) [N/m].

    With the compiled kernel the rows and columns of the free and the pushed DOFs come from
    one block assembly and ``K_ff`` is solved by the compiled envelope Cholesky (as the solver
    does); numpy's LU of the sliced dense tangent otherwise, or where ``K_ff`` is not
    positive definite.  The two agree to round-off (tests/bar_hinge/test_compiled_kernel.py).
    """
    structure = assembly.structure
    free = bc.free(structure.n_dofs)
    u_p = bc.prescribed_values / y_max  # unit deflection
    z = np.zeros(structure.n_dofs)
    if (
        kernel_in_use() == "numba"
        and type(structure).force_and_stiffness is BarHingeStructure.force_and_stiffness
    ):
        compiled = _compiled_module()
        nf = len(free)
        both = structure._blocks(np.concatenate([free, pushed]), np.zeros(0, dtype=np.int64))
        _, K, _ = structure._force_and_blocks(z, both)  # rows and columns: free, then pushed
        first = both.first[:nf]  # the envelope of K_ff (its columns come first)
        L, status = compiled.envelope_cholesky(np.ascontiguousarray(K[:nf, :nf]), first)
        if status == 0:
            u_f = -compiled.envelope_solve(L, first, (K[:nf, nf:] @ u_p)[:, None])[:, 0]
            return float(-(K[nf:, :nf] @ u_f + K[nf:, nf:] @ u_p).sum())
    _, K = structure.force_and_stiffness(z, dense=True)
    Kff = K[np.ix_(free, free)]
    Kfp = K[np.ix_(free, pushed)]
    u_f = -np.linalg.solve(Kff, Kfp @ u_p)
    reaction = K[np.ix_(pushed, free)] @ u_f + K[np.ix_(pushed, pushed)] @ u_p
    return float(-reaction.sum())
