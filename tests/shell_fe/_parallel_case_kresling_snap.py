"""Run by test_path_following.py under mpiexec: the first states of the Kresling FE snap
(``prefix``), printed as JSON by rank 0."""

from __future__ import annotations

import json

import dolfinx_solver  # noqa: F401
from mpi4py import MPI


def prefix() -> dict:
    """(8, 0.8, 30), h = 48 mm ungraded, 40 target steps to 0.3 of the stroke: the
    displacement phase (4 steps) and 3 arc-length steps."""
    from dataclasses import replace

    from bar_hinge.design import KreslingDesign
    from shell_fe.kresling.snap import default_arc_options, kresling_snap_fe

    r = kresling_snap_fe(
        KreslingDesign.from_mm(8, 30.0, 30.0, 0.8),
        stroke_factor=0.3,
        n_steps=40,
        h=48e-3,
        strip_along=24e-3,
        vertex_size=None,
        arc=replace(default_arc_options(), max_steps=3),
        allow_partial=True,
    )
    return {
        "u": r.u.tolist(),
        "F": r.force.tolist(),
        "negative_pivots": [int(n) for n in r.negative_pivots],
        "energy": r.energy.total().tolist(),
        "n_dofs": r.n_dofs,
    }


if __name__ == "__main__":
    result = prefix()
    if MPI.COMM_WORLD.rank == 0:
        print(json.dumps(result))
