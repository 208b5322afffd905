"""Run by test_parallel.py under mpiexec: prints a small shell solution on rank 0."""

from __future__ import annotations

import json

import dolfinx_solver  # noqa: F401

from shell_fe.verification.linear import pinched_cylinder, pinched_hemisphere, scordelis_lo


def main() -> None:
    from mpi4py import MPI

    from bar_hinge.design import KreslingDesign
    from shell_fe.kresling.bend import kresling_bend_fe

    a = scordelis_lo(6)
    b = pinched_cylinder(8)
    c = pinched_hemisphere(8, 0.01)  # PSRI membrane on a thin curved shell
    # the bar-consistent membrane (per-cell tensors built on rank 0) and the vertex gather
    k = kresling_bend_fe(
        KreslingDesign.from_mm(8, 30, 30, 0.8),
        1,
        h=12e-3,
        strip_width=3e-3,
        min_elements_across=1,
        strip_along=6e-3,
        return_displacement=True,
    )
    if MPI.COMM_WORLD.rank == 0:
        u = k.vertex_displacement
        print(
            json.dumps(
                {
                    "scordelis": a.value,
                    "pinched": b.value,
                    "hemisphere": c.value,
                    "dofs": a.n_dofs,
                    "kresling": k.K_B,
                    "kresling_u": float(abs(u).sum()),
                }
            )
        )


if __name__ == "__main__":
    main()
