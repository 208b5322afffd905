"""Where the time of a bar-hinge bend goes, per Newton iteration (docs/performance.md).

For the design (10, 0.9, 15) at state (0) (the Table's largest system: 165 DOFs, 148 free,
180 bars, 170 hinges), at a converged state of its bend path, best CPU time of ``--repeats`` calls:

* ``assembly (dense)``: ``force_and_stiffness(u, dense=True)``, the element kernels and the
  scatter into the full ``(n, n)`` matrix (the first version's solver path, plus the
  ``K_ff`` slice it took);
* ``assembly (blocks)``: the scatter straight into ``K_ff`` and ``K_fp`` (this version's);
* ``bar / hinge kernels``: the element force and stiffness alone (public functions, and the
  private fast kernels where they exist);
* ``Cholesky``, ``solve``: scipy ``potrf`` and ``potrs``, numpy ``cholesky`` and ``solve`` on
  ``K_ff``;
* ``per iteration (bend)``: the wall time of the whole bend over its Newton iterations, and
  the rest (Python overhead: predictor, residual norms, checks, path bookkeeping, the
  assembly build and K_B) as the difference.

* ``... (numba)``: the same with the compiled element kernel (``element_kernel("numba")``)
  where the tree has it;
* ``envelope Cholesky``, ``envelope substitution``: the compiled factorization and solve
  within the envelope of ``K_ff`` (``bar_hinge._compiled``), where the tree has them;
* the breakdown of one bend inside the solver, per kernel: the CPU time of every call of
  ``_System.assemble`` (assembly), of ``_System.solve`` and ``_System.positive_definite``
  (factorization and solves, the stability record included), of
  ``_System.newton_iterations`` where the tree has it (the compiled corrector: assembly,
  factorization and solves of a step's iterations in one call) and the rest (predictor,
  residuals, checks, bookkeeping, building the module, K_B), best of ``--repeats // 10``
  bends, and the calls of each.

``--cprofile`` also prints the 15 most expensive functions of 20 bends.  Uses the public
API (and the private kernels when present), so any version can be profiled by setting
``PYTHONPATH`` to its tree.

    python benchmarks/profile_bar_hinge.py [--repeats 200] [--cprofile]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import time

import numpy as np
from bench_bar_hinge import _kernels  # this folder is the script's sys.path[0]


def _best(fn, repeats: int) -> float:
    """Best CPU time of ``fn`` [s] (``time.process_time``: steadier than the wall time on
    the shared machine; the same on a quiet one)."""
    fn()
    best = float("inf")
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def _kernel(name: str):
    from contextlib import nullcontext

    if _kernels() == ["numpy"]:
        return nullcontext()
    from bar_hinge.structure import element_kernel

    return element_kernel(name)


def _breakdown(bend, repeats: int) -> dict:
    """CPU time of one bend by part [s], the best bend of ``repeats`` (see the docstring)."""
    from bar_hinge import solvers

    parts = ["assembly", "factorization and solves"]
    if hasattr(solvers._System, "newton_iterations"):
        parts.append("compiled corrector")
    spent = dict.fromkeys(parts, 0.0)
    counts = dict.fromkeys(parts, 0)
    originals = {}

    def timed(name, part):
        if part not in spent:
            return
        original = getattr(solvers._System, name)
        originals[name] = original

        def wrapper(self, *args, **kwargs):
            t0 = time.process_time()
            try:
                return original(self, *args, **kwargs)
            finally:
                spent[part] += time.process_time() - t0
                counts[part] += 1

        setattr(solvers._System, name, wrapper)

    timed("assemble", "assembly")
    timed("solve", "factorization and solves")
    timed("positive_definite", "factorization and solves")
    timed("newton_iterations", "compiled corrector")
    best = None
    try:
        bend()
        for _ in range(repeats):
            for k in spent:
                spent[k] = 0.0
                counts[k] = 0
            t0 = time.process_time()
            bend()
            total = time.process_time() - t0
            if best is None or total < best["total"]:
                best = {"total": total, **dict(spent), "counts": dict(counts)}
    finally:
        for name, original in originals.items():
            setattr(solvers._System, name, original)
    best["rest"] = best["total"] - sum(best[part] for part in parts)
    best["parts"] = [*parts, "rest"]
    return best


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--repeats", type=int, default=200)
    p.add_argument("--cprofile", action="store_true")
    args = p.parse_args()
    import scipy.linalg as sla

    from bar_hinge import elements
    from bar_hinge.bend import bend_boundary_conditions, three_point_bend
    from bar_hinge.design import KreslingDesign

    d = KreslingDesign.from_mm(10, 30.0, 15.0, 0.9)
    result = three_point_bend(d, 0)
    a = result.assembly
    s = a.structure
    bc, _ = bend_boundary_conditions(a, 5e-3)
    free = bc.free(s.n_dofs)
    u = result.path.displacements[2]
    x = s.positions(u)
    kl = s.hinge_stiffness * s.hinge_length
    R = args.repeats
    rows = []

    def dense():
        _, Kd = s.force_and_stiffness(u, dense=True)
        return Kd[np.ix_(free, free)]

    rows.append(("assembly (dense) + K_ff slice", _best(dense, R)))
    if hasattr(s, "_force_and_blocks"):
        blocks = s._blocks(free, bc.prescribed)
        rows.append(("assembly (blocks)", _best(lambda: s._force_and_blocks(u, blocks), R)))
    rows.append(
        (
            "  bar kernel (public)",
            _best(
                lambda: elements.bar_energy_force_stiffness(
                    x, s.bars, s.rest_length, s.axial_rigidity
                ),
                R,
            ),
        )
    )
    rows.append(
        (
            "  hinge kernel (public)",
            _best(
                lambda: elements.hinge_energy_force_stiffness(x, s.hinges, s.rest_angle, kl),
                R,
            ),
        )
    )
    if hasattr(elements, "_hinge_force_stiffness"):
        rows.append(
            (
                "  bar kernel (fast)",
                _best(
                    lambda: elements._bar_force_stiffness(
                        x, s.bars, s.rest_length, s.axial_rigidity
                    ),
                    R,
                ),
            )
        )
        rows.append(
            (
                "  hinge kernel (fast)",
                _best(lambda: elements._hinge_force_stiffness(x, s.hinges, s.rest_angle, kl), R),
            )
        )
    if "numba" in _kernels():
        with _kernel("numba"):
            rows.append(
                (
                    "assembly (blocks, numba)",
                    _best(lambda: s._force_and_blocks(u, blocks), R),
                )
            )
    Kff = dense()
    b = np.ones(len(free))
    potrf, potrs = sla.lapack.get_lapack_funcs(("potrf", "potrs"), (Kff,))
    chol = potrf(Kff, lower=1, clean=0, overwrite_a=0)[0]
    rows.append(
        ("scipy potrf (Cholesky)", _best(lambda: potrf(Kff, lower=1, clean=0, overwrite_a=0), R))
    )
    rows.append(("scipy potrs (solve)", _best(lambda: potrs(chol, b, lower=1), R)))
    rows.append(("numpy cholesky", _best(lambda: np.linalg.cholesky(Kff), R)))
    rows.append(("numpy solve (LU + solve)", _best(lambda: np.linalg.solve(Kff, b), R)))
    if "numba" in _kernels():
        with _kernel("numba"):  # loads the compiled kernels
            pass
        from bar_hinge import _compiled

        b2 = b.reshape(-1, 1)
        if hasattr(_compiled, "envelope_cholesky"):
            first = blocks.first
            Kc = np.ascontiguousarray(Kff)
            Le, _ = _compiled.envelope_cholesky(Kc, first)
            rows.append(
                (
                    "envelope Cholesky (compiled)",
                    _best(lambda: _compiled.envelope_cholesky(Kc, first), R),
                )
            )
            rows.append(
                (
                    "envelope substitution (compiled)",
                    _best(lambda: _compiled.envelope_solve(Le, first, b2), R),
                )
            )
    n_bend = max(5, R // 20)
    its = result.iterations
    bends = {}
    for kernel in _kernels():
        with _kernel(kernel):
            bends[kernel] = (
                _best(lambda: three_point_bend(d, 0), n_bend),
                _breakdown(lambda: three_point_bend(d, 0), max(5, R // 10)),
            )
    print(
        f"design (10, 0.9, 15) state 0: {s.n_dofs} DOFs, {len(free)} free, {len(s.bars)} bars, "
        f"{len(s.hinges)} hinges; load average {os.getloadavg()[0]:.2f}"
    )
    for name, t in rows:
        print(f"  {name:32s} {1e3 * t:8.3f} ms")
    for kernel, (t_bend, parts) in bends.items():
        print(
            f"  {'bend (4 steps, ' + str(its) + ' iterations), ' + kernel:32s} "
            f"{1e3 * t_bend:8.3f} ms, {1e3 * t_bend / its:.3f} ms per iteration"
        )
        print(
            f"    inside the solver ({kernel}), best of {max(5, R // 10)} bends, CPU: total "
            f"{1e3 * parts['total']:.2f} ms"
        )
        for part in parts["parts"]:
            n = parts["counts"].get(part)
            if n == 0:
                continue  # a path that does not use it (the compiled corrector, numpy kernel)
            calls = f", {n} calls, {1e3 * parts[part] / n:.3f} ms each" if n else ""
            print(
                f"      {part:26s} {1e3 * parts[part]:7.2f} ms "
                f"({100 * parts[part] / parts['total']:4.1f} %){calls}; "
                f"{1e3 * parts[part] / its:.3f} ms per iteration"
            )
    if args.cprofile:
        import cProfile
        import pstats

        pr = cProfile.Profile()
        pr.enable()
        for _ in range(20):
            three_point_bend(d, 0)
        pr.disable()
        pstats.Stats(pr).sort_stats("tottime").print_stats(15)


if __name__ == "__main__":
    main()
