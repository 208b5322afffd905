"""Nonlinear shell benchmarks of Sze, Liu & Lo (2004): mesh study, error and run time.

Run: ``PYTHONPATH=. python benchmarks/bench_shell_nonlinear.py [--quick]`` (prints tables).
Errors: relative to the reference (end shear: Table 2a, slit plate: Table 4a), for the
roll-up relative to ``L`` (closed form).  Run times: the path only (forms compiled once
before, on the first mesh).
"""

from __future__ import annotations

import argparse

import dolfinx_solver  # noqa: F401


def _table(title, runs) -> None:
    print(f"\n{title}")
    for mesh, r in runs:
        print(
            f"  mesh {mesh:>8s}: {r.n_dofs:6d} dofs, {r.newton_iterations:4d} Newton it, "
            f"{r.cutbacks:2d} cut-backs, {r.runtime:7.2f} s, max error {r.max_rel_error():.2e}"
        )
        for q in r.values:
            cells = "  ".join(
                f"{lv:g}: {v:.4f}/{ref:.4f}"
                for lv, v, ref in zip(r.levels, r.values[q], r.reference[q], strict=True)
            )
            print(f"      {q:>4s} (value/reference)  {cells}")


def main() -> None:
    from shell_fe import SolverError
    from shell_fe.problem.nonlinear import NewtonOptions
    from shell_fe.verification.nonlinear import (
        cantilever_end_shear,
        cantilever_rollup,
        slit_annular_plate,
    )

    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true", help="two coarse meshes per benchmark")
    args = p.parse_args()
    # strips of n x n/16 quads (2 triangles each, aspect <= 1.5): elongated 64x1 triangles
    # (aspect 5) lock in the roll-up (error 10 % of L at 0.85 M_max, against 0.07 % on 64x4)
    n_beam = ((8, 1), (16, 1)) if args.quick else ((8, 1), (16, 1), (32, 2), (64, 4))
    n_ring = (2, 4) if args.quick else (2, 4, 6, 10)
    _table(
        "Sze 3.1 cantilever under end shear, P/P_max: -U_tip, W_tip vs Table 2a (16x1 S4R)",
        [(f"{n}x{m}", cantilever_end_shear(n, m, n_steps=20)) for n, m in n_beam],
    )
    _table(
        "Sze 3.2 roll-up by an end moment, M/M_max: -U_tip, W_tip vs closed form (error / L)",
        [(f"{n}x{m}", cantilever_rollup(n, m)) for n, m in n_beam],
    )
    runs = []
    for n, m in n_beam:
        try:
            runs.append(
                (
                    f"{n}x{m}",
                    cantilever_rollup(
                        n,
                        m,
                        m_max=1.0,
                        n_steps=20,
                        levels=(0.5, 0.9, 1.0),
                        newton=NewtonOptions(require_stable=False),
                    ),
                )
            )
        except SolverError as exc:
            print(f"  roll-up to M_max, mesh {n}x{m}: {exc}")
    _table(
        "Sze 3.2 roll-up to M_max with the stability check off (negative pivots from "
        "about 0.9 M_max)",
        runs,
    )
    _table(
        "Sze 3.3 slit annular plate, q/q_max: W_A, W_B vs Table 4a (10x80 S4R)",
        [(f"{n}x{8 * n}", slit_annular_plate(n, 8 * n, n_steps=40)) for n in n_ring],
    )


if __name__ == "__main__":
    main()
