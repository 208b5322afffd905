"""Nonlinear shell-FE three-point bend of the Table designs: profile, table and mesh study.

Run (serial, ``OMP_NUM_THREADS=1``): ``PYTHONPATH=. python
benchmarks/bench_shell_kresling_nl.py MODE [--designs 0,1] [--states 1,0] [--steps 4]``

``table`` (default)
    One row per design and state on the coarse level of ``MESH_LEVELS["full"]`` (h = 16 mm,
    strip_along = 8 mm, one element across each half strip, graded to the ring vertices),
    w = 1 mm, y_max = 5 mm in ``--steps`` steps (4, the bar-hinge default): bar-hinge,
    linear FE and nonlinear FE K_B (K_B in N m/rad, run times in s).
``profile``
    The nonlinear bend of each case with the previous first step (``predictor="secant"``)
    and the default (``"tangent"``), then the default with 2 steps and on the ungraded mesh
    (``vertex_size=None``): the time split (mesh, setup, linear, matrix assembly,
    factorization, solve, rest), the counts, K_B against the first run, and the ratios to
    the aims (120 s, 8 GB peak resident memory of the process, ``resource.getrusage``).
``summary [FILE ...]``
    The convergence table of ``docs/shell_fe.md`` from ``study`` output (:func:`estimate`;
    default: the stored study, every file of ``nl_mesh_study.STUDY_DIR``).
``study``
    The mesh study of the nonlinear K_B (``docs/shell_fe.md``): linear FE along the strips
    (one element per half strip; the three ``MESH_LEVELS["full"]`` meshes or ``--along
    16:8,8:4,4:2,2:1``, h:strip_along in mm) and across (the coarse level with 1 and
    ``--across`` elements per half strip, default 2,4,8; ``--factorization cholesky`` for
    the largest), the nonlinear FE on the coarse level and, with ``--rho2``, on the second
    level (``--linear-only``, ``--nl-only``: a part); prints one JSON line per case;
    ``--store NAME`` appends each line, checked against the schema the report reads it with
    (:func:`comparison.data.schema.check_study_record`), to ``NAME.jsonl`` of the stored
    study, ``comparison.studies.nl_mesh_study.STUDY_DIR``
    (``comparison/data/kresling_nl_study/``).  The lines behind the table of
    ``docs/shell_fe.md`` are there (``summary`` of all of them).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import resource
import sys
import time

import dolfinx_solver  # noqa: F401

from comparison.studies.nl_mesh_study import STUDY_DIR, estimate, read_study

#: Radius of every design [mm] (the ``kresling`` default).
R_MM = 30.0

DESIGNS = ((8, 0.8, 30.0), (8, 0.8, 15.0), (4, 0.7, 30.0), (10, 0.9, 15.0))

#: The aims of the nonlinear bend (docs/shell_fe.md, "Performance (aim: ...)"): nonlinear
#: K_B at one state within these [s], [GB].
TIME_AIM_S, MEMORY_AIM_GB = 120.0, 8.0


def peak_rss_gb() -> float:
    """Peak resident memory of this process so far [GB] (Linux: ru_maxrss in kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6


def cpu_s() -> float:
    """CPU time of this process so far [s] (user + system).  On a shared, oversubscribed
    machine the wall time of a run grows with the load; its CPU time much less."""
    ru = resource.getrusage(resource.RUSAGE_SELF)
    return ru.ru_utime + ru.ru_stime


def _cases(args) -> list[tuple[int, float, float, int]]:
    designs = [DESIGNS[int(i)] for i in args.designs.split(",")]
    states = [int(s) for s in args.states.split(",")]
    return [(*d, s) for d in designs for s in states]


def _design(N, lam, L0):
    from bar_hinge.design import KreslingDesign

    return KreslingDesign.from_mm(N, R_MM, L0, lam)


def table(args) -> None:
    from bar_hinge.bend import three_point_bend
    from shell_fe import SolverError
    from shell_fe.kresling.bend import MESH_LEVELS, kresling_bend_fe, mesh_level_kwargs
    from shell_fe.kresling.bend_nl import kresling_bend_fe_nonlinear

    mesh = mesh_level_kwargs(MESH_LEVELS["full"][0])
    print(
        "| design (N, lam, L0 mm) | state | bar-hinge K_B / tangent / secant | linear FE K_B "
        "| nonlinear FE K_B / tangent / secant | DOFs | Newton it | cut-backs | stable "
        "| runtime bar-hinge / linear FE / nonlinear FE [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for N, lam, L0, state in _cases(args):
        design = _design(N, lam, L0)
        t0 = time.perf_counter()
        bh = three_point_bend(design, state, y_max=5e-3, n_steps=4)
        t_bh = time.perf_counter() - t0
        lin = kresling_bend_fe(design, state, strip_width=1e-3, **mesh)
        try:
            nl = kresling_bend_fe_nonlinear(
                design, state, y_max=5e-3, n_steps=args.steps, strip_width=1e-3, **mesh
            )
            cells = (
                f"{nl.K_B:.4f} / {nl.K_B_tangent:.4f} / {nl.K_B_secant:.4f} | {nl.n_dofs} "
                f"| {nl.newton_iterations} | {nl.cutbacks} | "
                f"{'yes' if (nl.negative_pivots == 0).all() else 'NO'} | "
                f"{t_bh:.1f} / {lin.runtime:.1f} / {nl.runtime:.1f}"
            )
        except SolverError as exc:
            cells = f"failed: {exc} | {lin.n_dofs} | - | - | - | {t_bh:.1f} / {lin.runtime:.1f} / -"
        print(
            f"| ({N}, {lam}, {L0:g}) | {state} | {bh.K_B_fit:.4f} / {bh.K_B_tangent:.4f} / "
            f"{bh.K_B_secant:.4f} | {lin.K_B:.4f} | {cells} |",
            flush=True,
        )


def _split(r) -> dict[str, float]:
    """Wall time split of one nonlinear bend [s]."""
    t = r.timings
    parts = {
        "mesh": t["mesh"],
        "setup": t["setup"],
        "linear": t["linear"],
        "matrix": t.get("matrix_assembly", 0.0),
        "factor": t.get("factorization", 0.0),
        "solve": t.get("solve", 0.0),
        "vector": t.get("vector_assembly", 0.0),
    }
    parts["rest"] = r.runtime - sum(parts.values())
    return parts


def profile(args) -> None:
    from shell_fe.kresling.bend import MESH_LEVELS, mesh_level_kwargs
    from shell_fe.kresling.bend_nl import kresling_bend_fe_nonlinear
    from shell_fe.problem.nonlinear import NewtonOptions

    mesh = mesh_level_kwargs(MESH_LEVELS["full"][0])
    variants = (
        ("before: secant first step", {"newton": NewtonOptions(predictor="secant")}),
        ("tangent predictor", {}),
        ("tangent, 2 steps", {"n_steps": 2}),
        ("tangent, ungraded", {"vertex_size": None}),
    )
    variants = [variants[int(i)] for i in args.variants.split(",")]
    print(
        "| case | variant | K_B [N m/rad] | vs first | rho = K_B / tangent | DOFs "
        "| Newton it (failed) | cut-backs "
        "| factorizations | mesh / setup / linear / matrix / factor / solve / vector / rest [s] "
        "| total [s] | CPU [s] | / 120 s (wall; CPU) | peak RSS [GB] | / 8 GB |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for N, lam, L0, state in _cases(args):
        design = _design(N, lam, L0)
        ref = None
        for name, kw in variants:
            kw = {"n_steps": args.steps, **mesh, "strip_width": 1e-3, **kw}
            c0 = cpu_s()
            r = kresling_bend_fe_nonlinear(design, state, **kw)
            cpu = cpu_s() - c0
            ref = r.K_B if ref is None else ref
            sp = _split(r)
            rss = peak_rss_gb()
            print(
                f"| ({N}, {lam}, {L0:g}) s{state} | {name} | {r.K_B:.6f} | "
                f"{r.K_B / ref - 1:+.1e} | {r.K_B / r.K_B_tangent:.5f} | {r.n_dofs} | "
                f"{r.newton_iterations} "
                f"({r.timings.get('failed_iterations', 0)}) | {r.cutbacks} | "
                f"{r.timings.get('factorizations', 0)} | "
                + " / ".join(f"{v:.1f}" for v in sp.values())
                + f" | {r.runtime:.1f} | {cpu:.1f} | {r.runtime / TIME_AIM_S:.2f}; "
                f"{cpu / TIME_AIM_S:.2f} | {rss:.2f} | "
                f"{rss / MEMORY_AIM_GB:.2f} |",
                flush=True,
            )


def _linear_run(design, state: int, level, factorization: str = "lu") -> list:
    """``[K_B, DOFs, wall time, CPU time, peak RSS of the process so far [GB]]`` of the
    linear FE bend on one mesh level."""
    from dataclasses import replace

    from shell_fe.kresling.bend import KRESLING_OPTIONS, kresling_bend_fe, mesh_level_kwargs

    c0 = cpu_s()
    options = replace(KRESLING_OPTIONS, factorization=factorization)
    r = kresling_bend_fe(design, state, options=options, **mesh_level_kwargs(level))
    return [r.K_B, r.n_dofs, r.runtime, cpu_s() - c0, peak_rss_gb()]


def _levels(text: str) -> list[tuple[float, float]]:
    """``"16:8,8:4"`` -> ``[(16.0, 8.0), (8.0, 4.0)]`` (h, strip_along in mm)."""
    return [tuple(float(x) for x in item.split(":")) for item in text.split(",")]


def study(args) -> None:
    from shell_fe.kresling.bend import MESH_LEVELS, mesh_level_kwargs
    from shell_fe.kresling.bend_nl import kresling_bend_fe_nonlinear

    levels = MESH_LEVELS["full"]
    along = _levels(args.along) if args.along else [(h, s) for h, s, _ in levels]
    counts = [int(n) for n in args.across.split(",")]
    for N, lam, L0, state in _cases(args):
        design = _design(N, lam, L0)
        out: dict = {"design": [N, lam, L0], "state": state}
        if not args.nl_only:
            h, s, _ = levels[0]
            out["along_levels"] = [list(lv) for lv in along]
            out["across_counts"] = [1, *counts]
            fac = args.factorization
            out["factorization"] = fac
            out["along"] = [_linear_run(design, state, (*lv, 1), fac) for lv in along]
            first = out["along"][0] if tuple(along[0]) == (h, s) else None
            out["across"] = [first or _linear_run(design, state, (h, s, 1), fac)] + [
                _linear_run(design, state, (h, s, n), fac) for n in counts
            ]
        runs = (("nl1", levels[0]), ("nl2", levels[1]))
        stop = 0 if args.linear_only else (2 if args.rho2 else 1)
        for key, lv in runs[int(args.nl_only) : stop]:
            c0 = cpu_s()
            r = kresling_bend_fe_nonlinear(
                design, state, n_steps=args.steps, **mesh_level_kwargs(lv)
            )
            out[key] = {
                "cpu_s": cpu_s() - c0,
                "timings": r.timings,
                "K_B": r.K_B,
                "K_B_tangent": r.K_B_tangent,
                "K_B_secant": r.K_B_secant,
                "n_dofs": r.n_dofs,
                "runtime": r.runtime,
                "newton_iterations": r.newton_iterations,
                "cutbacks": r.cutbacks,
                "stable": bool((r.negative_pivots == 0).all()),
                "moment_Nm": r.moment.tolist(),
                "angle_rad": r.angle.tolist(),
            }
        out["peak_rss_GB"] = peak_rss_gb()
        print(json.dumps(out), flush=True)
        _store_line(args.store, out)


def _store_line(name: str, out: dict) -> None:
    """Append ``out`` as one JSON line to ``STUDY_DIR/<name>.jsonl`` (the stored study the
    report reads), checked first against the schema it is read with (a line the report
    would refuse is not stored; it is printed all the same); nothing without ``name``."""
    if not name:
        return
    from comparison.data.schema import check_study_record

    path = STUDY_DIR / f"{name}.jsonl"
    line = json.dumps(out)
    check_study_record(json.loads(line), f"{path} (new line)")
    STUDY_DIR.mkdir(parents=True, exist_ok=True)
    with path.open("a") as f:
        f.write(line + "\n")


def summary(args) -> None:
    """The convergence table of docs/shell_fe.md from ``study`` output files (default:
    the stored study's)."""
    from bar_hinge.bend import moment_angle_slope, three_point_bend

    cases = read_study(args.files or sorted(STUDY_DIR.glob("*.jsonl")))
    print(
        "| design (N, lam, L0 mm) | state | bar-hinge K_B | linear FE K_B: coarse / along "
        "extrap. / + across | across correction (order; counts) | rho = K_NL/K_lin coarse "
        "(level 2) | nonlinear FE K_B / tangent / secant | K_B 2 steps vs 4 | est. error "
        "along + across + rho = total | DOFs nl / along finest / across finest "
        "| run time nl / total [s] | CPU nl / total [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    checks = []
    for key, c in sorted(cases.items(), key=lambda kv: (DESIGNS.index(kv[0][0]), -kv[0][1])):
        if "lin" not in c or "nl1" not in c:
            continue
        e = estimate(c["lin"], c["nl1"], c.get("nl2"))
        N, lam, L0 = key[0]
        bh = three_point_bend(_design(N, lam, L0), key[1], y_max=5e-3, n_steps=4)
        n = c["nl1"]
        k2 = moment_angle_slope(n["angle_rad"][::2], n["moment_Nm"][::2])
        rho2 = f" ({e['rho2']:.5f})" if "rho2" in e else ""
        e_rho = f"{100 * e['e_rho']:.2f} %" if e["e_rho"] is not None else "not run"
        cnt = ",".join(str(k) for k in e["across_counts"][-3:])
        fin = ",".join(f"{x:g}" for x in e["along_finest"])
        cpu_nl = f"{e['cpu_nl_s']:.0f}" if e["cpu_nl_s"] is not None else "-"
        print(
            f"| ({N}, {lam}, {L0:g}) | {key[1]} | {bh.K_B_fit:.4f} | {e['K_lin_coarse']:.4f} / "
            f"{e['K_along']:.4f} / {e['K_lin']:.4f} | {100 * e['across_total']:+.2f} % "
            f"({e['order_across']:.2f}; {cnt}) | {e['rho']:.5f}{rho2} | {e['K_NL']:.4f} / "
            f"{e['K_NL_tangent']:.4f} / {e['K_NL_secant']:.4f} | {k2 / n['K_B'] - 1:+.1e} | "
            f"{100 * e['e_along']:.2f} ({fin}) + {100 * e['e_across']:.2f} + {e_rho} = "
            f"{100 * e['e_total']:.2f} % | {e['dofs'][0]} / {e['dofs'][1]} / {e['dofs'][2]} | "
            f"{e['time_nl_s']:.0f} / {e['time_s']:.0f} | {cpu_nl} / {e['cpu_s']:.0f} |",
            flush=True,
        )
        checks += [(key, name, e, k) for name, k in e["checks"].items()]
    if checks:
        print()
        print(
            "| design (N, lam, L0 mm) | state | sequence | extrapolation from the three "
            "coarser meshes (order) | its error estimate | predicted finest | finest | "
            "prediction error | that extrapolation vs the new one | true error of the "
            "mesh the estimate was taken from |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|")
        for (d, st), name, _, k in checks:
            pred = k["predicted_last"]
            pred_s = (
                f"{pred:.5f} | {k['last']:.5f} | {100 * (pred / k['last'] - 1):+.2f} %"
                if pred is not None
                else f"- | {k['last']:.5f} | -"
            )
            print(
                f"| ({d[0]}, {d[1]}, {d[2]:g}) | {st} | {name} | {k['value_prev']:.5f} "
                f"({k['order_prev']:.2f}) | {100 * k['e_prev']:.2f} % | {pred_s} | "
                f"{100 * (k['value_prev'] / k['value_new'] - 1):+.2f} % | "
                f"{100 * k['true_e_prev_finest']:.2f} % |",
                flush=True,
            )


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "mode", nargs="?", default="table", choices=("table", "profile", "study", "summary")
    )
    p.add_argument(
        "files", nargs="*", help="summary: output files of study (default: the stored study)"
    )
    p.add_argument("--designs", default="0,1,2,3", help="indices into DESIGNS")
    p.add_argument("--states", default="1,0")
    p.add_argument("--steps", type=int, default=4, help="push steps to 5 mm")
    p.add_argument("--rho2", action="store_true", help="study: nonlinear on level 2 too")
    p.add_argument(
        "--store",
        default="",
        metavar="NAME",
        help="study: append the lines to NAME.jsonl of the stored study (comparison/data)",
    )
    p.add_argument("--variants", default="0,1,2,3", help="profile: indices of the variants")
    p.add_argument(
        "--nl-only", action="store_true", help="study: only the nonlinear run on level 2"
    )
    p.add_argument(
        "--linear-only", action="store_true", help="study: only the linear mesh sequences"
    )
    p.add_argument(
        "--along",
        default="",
        help="study: along-strip levels h:strip_along [mm], coarse first "
        "(default: MESH_LEVELS['full'])",
    )
    p.add_argument(
        "--factorization",
        default="lu",
        choices=("lu", "cholesky"),
        help="study: of the linear runs (cholesky: MUMPS LDL^T, about half the memory)",
    )
    p.add_argument(
        "--across", default="2,4,8", help="study: elements per half strip beyond 1 (coarse level)"
    )
    args = p.parse_args(argv)
    if args.store and pathlib.Path(args.store).name != args.store:
        p.error(f"--store takes a file name without a directory, got {args.store!r}")
    {"table": table, "profile": profile, "study": study, "summary": summary}[args.mode](args)


if __name__ == "__main__":
    main(sys.argv[1:])
