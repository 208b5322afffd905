"""Run by test_parallel.py under mpiexec: prints a small shell solution on rank 0."""

from __future__ import annotations

import json

import dolfinx_solver  # noqa: F401

from shell_fe.benchmarks import pinched_cylinder, scordelis_lo


def main() -> None:
    from mpi4py import MPI

    a = scordelis_lo(6)
    b = pinched_cylinder(8)
    if MPI.COMM_WORLD.rank == 0:
        print(json.dumps({"scordelis": a.value, "pinched": b.value, "dofs": a.n_dofs}))


if __name__ == "__main__":
    main()
