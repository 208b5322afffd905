"""Run by test_path_following.py under mpiexec: the 8x8 thin hinged roof (arc length)."""

from __future__ import annotations

import json

import dolfinx_solver  # noqa: F401
from mpi4py import MPI

from shell_fe.continuation.arc_length import ArcLengthOptions
from shell_fe.verification.snap import hinged_roof

r = hinged_roof(
    8, 8, 6.35, w_max=30.0, arc_length=0.25, arc=ArcLengthOptions(1.0, max_arc_factor=2.0)
)
if MPI.COMM_WORLD.rank == 0:
    print(
        json.dumps(
            {
                "P_limit": r.P_limit,
                "W_limit": r.W_limit,
                "P": r.P.tolist(),
                "W": r.W.tolist(),
                "negative_pivots": [int(n) for n in r.negative_pivots],
            }
        )
    )
