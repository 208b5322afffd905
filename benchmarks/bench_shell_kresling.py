"""Shell-FE K_B of the four Table designs at both states against the bar-hinge tangent K_B.

Three meshes per K_B (Richardson over ``MESH_LEVELS``, graded to the ring vertices with
``DEFAULT_VERTEX_SIZE``), the bar-consistent membrane (default) and, with
``--isotropic``, the isotropic membrane; ``--quick`` uses the quick levels;
``--strip-width`` adds the strip-width study at fixed k_c; ``--energy`` prints the
energy by category in both models; ``--psri`` uses the PSRI membrane of the general shell
element instead of the exactly integrated one of ``KRESLING_OPTIONS`` (for comparison).

Run: ``.venv/bin/python benchmarks/bench_shell_kresling.py [--quick] [--strip-width]
[--energy] [--isotropic] [--psri] [--designs 0,1]`` (JSON lines, then a Markdown table).
"""

from __future__ import annotations

import argparse
import json
import time

import dolfinx_solver  # noqa: F401
import numpy as np

from bar_hinge.bend import bend_boundary_conditions, three_point_bend
from bar_hinge.design import KreslingDesign
from bar_hinge.kresling import build_assembly
from shell_fe import ShellOptions
from shell_fe.kresling.bend import KRESLING_OPTIONS, MESH_LEVELS, kresling_bend_levels

DESIGNS = ((8, 0.8, 30), (8, 0.8, 15), (4, 0.7, 30), (10, 0.9, 15))


def bar_hinge_energy_fractions(design, state: int) -> dict[str, float]:
    """Share of the linear bend energy per bar and hinge category of the bar-hinge model."""
    asm = build_assembly(design, [state] * 2)
    st = asm.structure
    bc, pushed = bend_boundary_conditions(asm, 1.0)
    _, K = st.force_and_stiffness(np.zeros(st.n_dofs))
    K = K.toarray()
    free = bc.free(st.n_dofs)
    u = np.zeros(st.n_dofs)
    u[pushed] = bc.prescribed_values
    u[free] = -np.linalg.solve(K[np.ix_(free, free)], K[np.ix_(free, pushed)] @ u[pushed])
    scale = 1e-8  # linear regime of the nonlinear element energies
    eb = 0.5 * st.axial_rigidity * st.rest_length * st.bar_strains(scale * u) ** 2
    eh = (
        0.5
        * st.hinge_stiffness
        * st.hinge_length
        * (st.fold_angles(scale * u) - st.rest_angle) ** 2
    )
    total = 0.5 * scale**2 * u @ K @ u
    out = {}
    for code, name in st.category_names["bar"].items():
        out[f"bar_{name}"] = float(eb[st.bar_category == code].sum() / total)
    for code, name in st.category_names["hinge"].items():
        out[f"hinge_{name}"] = float(eh[st.hinge_category == code].sum() / total)
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true")
    p.add_argument("--isotropic", action="store_true")
    p.add_argument("--strip-width", action="store_true")
    p.add_argument("--energy", action="store_true")
    p.add_argument("--psri", action="store_true")
    p.add_argument("--designs", default="0,1,2,3")
    args = p.parse_args(argv)
    level = "quick" if args.quick else "full"
    membrane = "isotropic" if args.isotropic else "bar"
    options = ShellOptions(membrane_integration="psri") if args.psri else KRESLING_OPTIONS
    rows = []
    t_all = time.perf_counter()
    for i in (int(s) for s in args.designs.split(",")):
        N, lam, L0 = DESIGNS[i]
        d = KreslingDesign.from_mm(N, 30.0, L0, lam)
        for state in (1, 0):
            bh = three_point_bend(d, state)
            rich, runs = kresling_bend_levels(
                d, state, level=level, membrane=membrane, options=options
            )
            row = dict(
                N=N,
                lam=lam,
                L0_mm=L0,
                state=state,
                level=level,
                membrane=membrane,
                membrane_integration=options.membrane_integration,
                K_B_Nm_per_rad=[r.K_B for r in runs],
                h_mm=[r.h * 1e3 for r in runs],
                n_dofs=[r.n_dofs for r in runs],
                solve_time_s=[r.solve_time for r in runs],
                runtime_s=[r.runtime for r in runs],
                K_B_extrapolated=rich.extrapolated,
                order=rich.order,
                rel_error=rich.rel_error,
                bar_hinge_tangent=bh.K_B_tangent,
                bar_hinge_secant=bh.K_B_secant,
                ratio_fe_bh=rich.extrapolated / bh.K_B_tangent,
                energy_fraction=runs[-1].energy_fraction,
                energy_fraction_by_term=runs[-1].energy_fraction_by_term,
            )
            if args.energy:
                row["bar_hinge_energy_fraction"] = bar_hinge_energy_fractions(d, state)
            rows.append(row)
            print(json.dumps(row), flush=True)
    total = time.perf_counter() - t_all
    print(f"\ntotal {total:.1f} s for {len(rows)} K_B x 3 meshes ({level}, {membrane})\n")
    print(
        "| design | state | FE K_B on the 3 meshes | extrapolated | order | est. error | "
        "DOFs (finest) | runtime 3 meshes [s] | bar-hinge tangent | FE / bar-hinge |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        ks = " / ".join(f"{k:.4f}" for k in r["K_B_Nm_per_rad"])
        print(
            f"| ({r['N']}, {r['lam']}, {r['L0_mm']}) | {r['state']} | {ks} | "
            f"{r['K_B_extrapolated']:.4f} | {r['order']:.2f} | {100 * r['rel_error']:.2f} % | "
            f"{r['n_dofs'][-1]} | {sum(r['runtime_s']):.1f} | {r['bar_hinge_tangent']:.4f} | "
            f"{r['ratio_fe_bh']:.3f} |"
        )
    if args.strip_width:
        print()
        for i in (int(s) for s in args.designs.split(",")):
            N, lam, L0 = DESIGNS[i]
            d = KreslingDesign.from_mm(N, 30.0, L0, lam)
            for state in (1, 0):
                for w in (0.5e-3, 1e-3, 2e-3):
                    rich, runs = kresling_bend_levels(
                        d, state, level=level, membrane=membrane, strip_width=w
                    )
                    print(
                        json.dumps(
                            dict(
                                study="strip_width",
                                N=N,
                                lam=lam,
                                L0_mm=L0,
                                state=state,
                                w_mm=w * 1e3,
                                K_B=[r.K_B for r in runs],
                                K_B_extrapolated=rich.extrapolated,
                                rel_error=rich.rel_error,
                                n_dofs=[r.n_dofs for r in runs],
                            )
                        ),
                        flush=True,
                    )
    print("levels:", json.dumps(MESH_LEVELS))


if __name__ == "__main__":
    main()
