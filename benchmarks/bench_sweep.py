"""Wall and CPU time of the parametric sweep with one and two workers.

The full grid of the paper (N in {4, 6, 8, 10}, lam 0.7:0.9:21, L0 15:60:46 mm, R = 30 mm:
3864 designs, each with K_B at both states and the snap-through force) at the sweep's default
step counts.  Aim (docs/performance.md): under 60 s with two workers on the 2-core machine.
Prints, for each worker count, the wall time, the wall time per design, the time per design
busy in the workers (the rows' ``runtime_s``) and the CPU time per design (this process and
its workers, imports and start-up included: the figure that a loaded machine disturbs least),
the speed-up and the ratio to the aim; never asserts.

    python benchmarks/bench_sweep.py [--quick | --every K] [--workers 1,2] [--keep DIR]
    python benchmarks/bench_sweep.py --against OTHER_TREE [--rounds 2] [--every K]

``--quick`` runs a 60-design subset (N in {4, 10}, lam 0.7:0.9:5, L0 15:60:6) instead;
``--every K`` every K-th design of the full grid (a sample of all N, lam and L0).
``--keep DIR`` keeps the CSV files (``sweep_<K>workers.csv``); otherwise they go to a
temporary directory.  Every run starts from an empty file (no resume).  ``--against`` runs
this benchmark on another checkout (``PYTHONPATH`` set to it) and on this one alternately,
``--rounds`` times, each worker count in a fresh process, and prints both with the ratio
new / old (best of the rounds).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

AIM_S = 60.0
THIS_TREE = Path(__file__).resolve().parents[1]


def _points(quick: bool, every: int):
    from comparison.studies.sweep import PAPER_GRID, grid_points, parse_values

    if quick:
        grid = ("4,10", "0.7:0.9:5", "15:60:6")
    else:
        grid = (PAPER_GRID["N"], PAPER_GRID["lam"], PAPER_GRID["L0"])
    points = grid_points(
        parse_values(grid[0], "N", integer=True),
        parse_values(grid[1], "lam"),
        parse_values(grid[2], "L0"),
    )
    return grid, list(points)[::every]


def _cpu() -> float:
    """CPU time of this process and its reaped children (the pool's workers) [s]."""
    s = resource.getrusage(resource.RUSAGE_SELF)
    c = resource.getrusage(resource.RUSAGE_CHILDREN)
    return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime


def measure(points, workers: list[int], keep: str | None, progress: bool) -> dict:
    """``{k: {wall_s, cpu_s, busy_s, errors, n}}`` for each worker count ``k``."""
    from comparison.studies.sweep import SweepConfig, run_sweep

    config = SweepConfig()
    out_runs = {}
    with tempfile.TemporaryDirectory() as tmp:
        out_dir = Path(keep or tmp)
        out_dir.mkdir(parents=True, exist_ok=True)
        for k in workers:
            out = out_dir / f"sweep_{k}workers.csv"
            out.unlink(missing_ok=True)
            c0, t0 = _cpu(), time.perf_counter()
            result = run_sweep(points, out, config, workers=k, progress=progress)
            wall = time.perf_counter() - t0
            out_runs[k] = {
                "wall_s": wall,
                "sweep_wall_s": result.wall_time,
                "cpu_s": _cpu() - c0,
                "busy_s": sum(r["runtime_s"] for r in result.rows),
                "errors": result.errors,
                "n": len(points),
                "load": os.getloadavg()[0],
            }
    return out_runs


def _print(runs: dict, n: int, full: bool) -> None:
    for k, r in runs.items():
        print(
            f"  {k} worker(s): {r['wall_s']:8.1f} s wall, "
            f"{1e3 * r['wall_s'] / n:6.1f} ms/design wall, "
            f"{1e3 * r['busy_s'] / n:6.1f} ms/design in the workers, "
            f"{1e3 * r['cpu_s'] / n:6.1f} ms/design CPU, "
            f"{r['errors']} errors (load average {r['load']:.2f} after the run)"
        )
    ks = sorted(runs)
    for k in ks[1:]:
        print(f"  speed-up {ks[0]} -> {k} workers: {runs[ks[0]]['wall_s'] / runs[k]['wall_s']:.2f}")
    if full:
        for k in ks:
            print(f"  {k} worker(s) / aim {AIM_S:.0f} s: {runs[k]['wall_s'] / AIM_S:.2f}")


def _against(other: Path, args) -> None:
    """This benchmark on ``other`` and on this tree alternately, each worker count in a
    fresh process; prints old, new and new / old (best of the rounds)."""
    workers = [int(w) for w in args.workers.split(",")]
    runs: dict[str, dict[int, list[dict]]] = {"old": {}, "new": {}}
    for _ in range(args.rounds):
        for k in workers:
            for key, tree in (("old", other), ("new", THIS_TREE)):
                env = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS="1")
                cmd = [sys.executable, __file__, "--json", "--workers", str(k)]
                cmd += ["--quick"] if args.quick else ["--every", str(args.every)]
                proc = subprocess.run(
                    cmd, check=True, capture_output=True, text=True, env=env, cwd=tree
                )
                runs[key].setdefault(k, []).append(json.loads(proc.stdout)[str(k)])
    n = runs["new"][workers[0]][0]["n"]
    print(
        f"old = {other}, new = {THIS_TREE}; {n} designs, best of {args.rounds} rounds "
        f"(old and new alternately, each worker count in a fresh process); load average "
        f"after the runs {os.getloadavg()[0]:.2f}"
    )
    print(
        f"{'workers':>8} {'item':>26} {'old':>9} {'new':>9} {'new/old':>8} {'new x 3864 [s]':>15}"
    )
    for k in workers:
        for item, label in (
            ("wall_s", "wall per design [ms]"),
            ("busy_s", "in the workers [ms/design]"),
            ("cpu_s", "CPU per design [ms]"),
        ):
            o = min(r[item] for r in runs["old"][k]) / n
            w = min(r[item] for r in runs["new"][k]) / n
            full = f"{3864 * w:15.1f}" if item == "wall_s" else ""
            print(f"{k:8d} {label:>26} {1e3 * o:9.2f} {1e3 * w:9.2f} {w / o:8.2f} {full}")
    print(
        "(new x 3864: the wall time per design times the full grid, an estimate of the full "
        f"sweep; aim {AIM_S:.0f} s with two workers)"
    )


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--quick", action="store_true", help="60-design subset")
    p.add_argument("--every", type=int, default=1, help="every K-th design of the grid")
    p.add_argument("--workers", default="1,2", help="worker counts to time (default 1,2)")
    p.add_argument("--keep", default=None, help="directory for the CSV files")
    p.add_argument("--progress", action="store_true", help="show the progress bar")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.add_argument("--against", type=Path, default=None, help="another tree to compare with")
    p.add_argument("--rounds", type=int, default=2, help="alternations with --against")
    args = p.parse_args()
    if args.every < 1:
        p.error(f"--every must be >= 1, got {args.every}")
    if args.against is not None:
        _against(args.against.resolve(), args)
        return
    grid, points = _points(args.quick, args.every)
    workers = [int(w) for w in args.workers.split(",")]
    if not args.json:
        from comparison.studies.sweep import SweepConfig

        config = SweepConfig()
        print(f"load average before: {os.getloadavg()[0]:.2f}")
        print(
            f"grid N={grid[0]} lam={grid[1]} L0={grid[2]} mm, every {args.every}: "
            f"{len(points)} designs; bend steps {config.bend_steps}, snap steps "
            f"{config.snap_steps}, {os.cpu_count()} CPUs"
        )
    runs = measure(points, workers, args.keep, args.progress and not args.json)
    if args.json:
        print(json.dumps(runs))
        return
    _print(runs, len(points), full=not args.quick and args.every == 1)


if __name__ == "__main__":
    main()
