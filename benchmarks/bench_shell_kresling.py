"""Shell-FE K_B of the four designs of the Table at both states (three meshes, Richardson).

Run: ``.venv/bin/python benchmarks/bench_shell_kresling.py`` (prints JSON lines and a table).
"""

from __future__ import annotations

import json
import math
import sys

import dolfinx_solver  # noqa: F401

from bar_hinge.design import KreslingDesign
from shell_fe.kresling_bend import kresling_bend_fe, richardson

DESIGNS = ((8, 0.8, 30), (8, 0.8, 15), (4, 0.7, 30), (10, 0.9, 15))


def converged(design, state, hs, **kw):
    runs = [kresling_bend_fe(design, state, h=h, **kw) for h in hs]
    rich = richardson([r.K_B_Nm_per_rad for r in runs], hs)
    return rich, runs


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    hs = [8e-3 / math.sqrt(2) ** i for i in range(3)]
    rows = []
    for N, lam, L0 in DESIGNS:
        d = KreslingDesign.from_mm(N, 30.0, L0, lam)
        for state in (0, 1):
            rich, runs = converged(d, state, hs, strip_width=1e-3, min_elements_across=1)
            row = dict(N=N, lam=lam, L0_mm=L0, state=state,
                       K_B_Nm_per_rad=[r.K_B_Nm_per_rad for r in runs],
                       h_mm=[r.h_mm for r in runs], n_dofs=[r.n_dofs for r in runs],
                       solve_time_s=[r.solve_time_s for r in runs],
                       K_B_extrapolated=rich.extrapolated, order=rich.order,
                       rel_error=rich.rel_error, energy_fraction=runs[-1].energy_fraction)
            rows.append(row)
            print(json.dumps(row), flush=True)
    # strip resolution and strip width sensitivity, (8, 0.8, 15)
    d = KreslingDesign.from_mm(8, 30.0, 15, 0.8)
    for state in (0, 1):
        for n_across in (1, 2):
            r = kresling_bend_fe(d, state, h=4e-3, strip_width=1e-3,
                                 min_elements_across=n_across)
            print(json.dumps(dict(study="n_across", state=state, n_across=n_across,
                                  K_B=r.K_B_Nm_per_rad, n_dofs=r.n_dofs,
                                  solve_time_s=r.solve_time_s)), flush=True)
        for w in (0.5e-3, 1e-3, 2e-3):
            r = kresling_bend_fe(d, state, h=4e-3, strip_width=w, min_elements_across=1)
            print(json.dumps(dict(study="strip_width", state=state, w_mm=w * 1e3,
                                  K_B=r.K_B_Nm_per_rad, n_dofs=r.n_dofs,
                                  solve_time_s=r.solve_time_s,
                                  energy_fraction=r.energy_fraction)), flush=True)


if __name__ == "__main__":
    main()
