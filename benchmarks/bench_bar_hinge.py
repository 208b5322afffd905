"""Bar-hinge timings: both K_B of a design, the snap path, a fresh ``kresling bend`` process.

Aims (docs/performance.md, the table of aims): both K_B of one design (default steps) <= 10 ms
in-process, the snap path <= 25 ms, ``kresling bend ... --json`` in a fresh process <= 0.3 s
wall.  Prints the best wall time over repeats (the least disturbed by other load on the
shared machine) and the ratio to each aim; never asserts.  The in-process figures are given
for each element kernel of the tree (``numpy``, and ``numba`` where the tree has the compiled
kernel and numba is installed: ``bar_hinge.structure.element_kernel``); the fresh process
uses the command line's default (numpy's kernel).

    python benchmarks/bench_bar_hinge.py [--repeats 7]
    python benchmarks/bench_bar_hinge.py --against OTHER_TREE [--rounds 3]

``--against`` times another checkout of the project (e.g. a worktree at an older commit) and
this one alternately, ``--rounds`` times each, in fresh processes with ``PYTHONPATH`` set to
each tree, and prints both with the ratio new / old: on a shared machine only a comparison
measured in one run, interleaved, means anything.  The measurement uses the public API only
(``three_point_bend``, ``axial_snap_through``, the ``kresling`` command), so that any version
can be timed.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

AIM_BEND_S = 0.010
AIM_SNAP_S = 0.025
AIM_CLI_S = 0.3
TABLE = ((8, 0.8, 30.0), (8, 0.8, 15.0), (4, 0.7, 30.0), (10, 0.9, 15.0))
CLI_BEND = ["bend", "--N", "8", "--lam", "0.8", "--L0", "30", "--state", "1", "--json"]
THIS_TREE = Path(__file__).resolve().parents[1]


def _best_time(fn, repeats: int) -> tuple[float, float]:
    """Best wall time and best CPU time of this process over ``repeats`` calls [s].

    On a loaded machine the CPU time (``time.process_time``) is the steadier figure of a
    single-threaded computation; on a quiet one the two agree.
    """
    fn()  # warm-up
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return min(wall), min(cpu)  # the least disturbed run (the machine is shared)


def _process_time(argv: list[str], repeats: int) -> tuple[float, float]:
    """Best wall time and best CPU time (user + system) of a fresh
    ``python -m comparison.cli argv`` [s]."""
    import resource

    import comparison

    # ``python -m`` puts the working directory first on sys.path: run in the tree being
    # timed, so that another checkout in the working directory cannot shadow it
    tree = Path(comparison.__file__).resolve().parents[1]
    wall, cpu = [], []
    for _ in range(repeats):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "comparison.cli", *argv],
            check=True,
            stdout=subprocess.DEVNULL,
            env=dict(os.environ),
            cwd=tree,
        )
        wall.append(time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
    return min(wall), min(cpu)


def _kernels() -> list[str]:
    """The element kernels this tree has (``numpy`` only before the compiled kernel)."""
    try:
        from bar_hinge.structure import element_kernel
    except ImportError:
        return ["numpy"]
    from importlib.util import find_spec

    del element_kernel
    return ["numpy", "numba"] if find_spec("numba") is not None else ["numpy"]


def _designs(repeats: int, kernel: str) -> dict:
    """Both K_B and the snap path of the Table designs with one element kernel [s]."""
    from contextlib import nullcontext

    from bar_hinge.bend import three_point_bend
    from bar_hinge.design import KreslingDesign
    from bar_hinge.snap import axial_snap_through

    if kernel == "numpy" and _kernels() == ["numpy"]:
        context = nullcontext()  # a tree without the switch: its only kernel
    else:
        from bar_hinge.structure import element_kernel

        context = element_kernel(kernel)  # loads (or compiles) the kernel before the clock
    out: dict = {}
    with context:
        for N, lam, L0 in TABLE:
            d = KreslingDesign.from_mm(N, 30.0, L0, lam)
            t_bend, c_bend = _best_time(
                lambda d=d: (three_point_bend(d, 0), three_point_bend(d, 1)), repeats
            )
            iterations = three_point_bend(d, 0).iterations + three_point_bend(d, 1).iterations
            snap = axial_snap_through(d)
            t_snap, c_snap = _best_time(lambda d=d: axial_snap_through(d), repeats)
            out[f"({N}, {lam}, {L0:g})"] = {
                "bend_s": t_bend,
                "bend_cpu_s": c_bend,
                "bend_iterations": iterations,
                "snap_s": t_snap,
                "snap_cpu_s": c_snap,
                "snap_steps": snap.steps,
                "snap_iterations": snap.iterations,
            }
    return out


def measure(repeats: int) -> dict:
    """Every figure of this benchmark in this process and its children [s].

    ``designs``: the default kernel (numpy's); ``kernels``: every kernel of the tree.
    """
    kernels = {k: _designs(repeats, k) for k in _kernels()}
    out: dict = {"designs": kernels["numpy"], "kernels": kernels}
    out["cli_bend_s"], out["cli_bend_cpu_s"] = _process_time(CLI_BEND, repeats)
    out["cli_help_s"], out["cli_help_cpu_s"] = _process_time(["--help"], repeats)
    return out


def _print_one(m: dict) -> None:
    for kernel, designs in m.get("kernels", {"numpy": m["designs"]}).items():
        print(
            f"{kernel + ' kernel':>16} {'both K_B [ms]':>14} {'CPU [ms]':>9} {'/ 10 ms':>8} "
            f"{'its':>4} {'ms/it':>6} {'snap [ms]':>10} {'CPU [ms]':>9} {'/ 25 ms':>8} "
            f"{'steps':>6} {'its':>4} {'ms/it':>6}"
        )
        for label, r in designs.items():
            print(
                f"{label:>16} {1e3 * r['bend_s']:14.1f} {1e3 * r['bend_cpu_s']:9.1f} "
                f"{r['bend_s'] / AIM_BEND_S:8.2f} "
                f"{r['bend_iterations']:4d} {1e3 * r['bend_s'] / r['bend_iterations']:6.2f} "
                f"{1e3 * r['snap_s']:10.1f} {1e3 * r['snap_cpu_s']:9.1f} "
                f"{r['snap_s'] / AIM_SNAP_S:8.2f} {r['snap_steps']:6d} "
                f"{r['snap_iterations']:4d} {1e3 * r['snap_s'] / r['snap_iterations']:6.2f}"
            )
    print(
        f"fresh process: kresling {' '.join(CLI_BEND)}: {m['cli_bend_s']:.3f} s wall, "
        f"{m['cli_bend_cpu_s']:.3f} s CPU (wall / {AIM_CLI_S} s aim: "
        f"{m['cli_bend_s'] / AIM_CLI_S:.2f}); kresling --help: {m['cli_help_s']:.3f} s wall, "
        f"{m['cli_help_cpu_s']:.3f} s CPU"
    )


_TIMES = ("bend_s", "bend_cpu_s", "snap_s", "snap_cpu_s")


def _best_of(ms: list[dict]) -> dict:
    """The best figure of each item over the rounds ``ms``, by kernel."""
    kernels = ms[0].get("kernels", {"numpy": ms[0]["designs"]})
    b: dict = {"kernels": {}}
    for kernel, designs in kernels.items():
        b["kernels"][kernel] = {}
        for label, first in designs.items():
            rows = [m.get("kernels", {"numpy": m["designs"]})[kernel][label] for m in ms]
            b["kernels"][kernel][label] = {
                **first,
                **{k: min(r[k] for r in rows) for k in _TIMES},
            }
    for k in ("cli_bend_s", "cli_bend_cpu_s", "cli_help_s", "cli_help_cpu_s"):
        b[k] = min(m[k] for m in ms)
    return b


def _against(other: Path, rounds: int, repeats: int) -> None:
    """Time ``other`` and this tree alternately in fresh processes; print old, new, ratio.

    "new" is this tree with each of its kernels, "old" the other tree with the same kernel
    where it has it, else with its only one (numpy's); the header names both.
    """
    runs: dict[str, list[dict]] = {"old": [], "new": []}
    for _ in range(rounds):
        for key, tree in (("old", other), ("new", THIS_TREE)):
            env = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS="1")
            proc = subprocess.run(
                [sys.executable, __file__, "--json", "--repeats", str(repeats)],
                check=True,
                capture_output=True,
                text=True,
                env=env,
                cwd=tree,
            )
            runs[key].append(json.loads(proc.stdout))
    best = {key: _best_of(ms) for key, ms in runs.items()}
    print(f"old = {other}, new = {THIS_TREE}; best of {rounds} rounds x {repeats} repeats")
    print(f"load average after the runs: {os.getloadavg()[0]:.2f}")
    for kernel, designs in best["new"]["kernels"].items():
        old_kernel = kernel if kernel in best["old"]["kernels"] else "numpy"
        old = best["old"]["kernels"][old_kernel]
        for clock, suffix in (("wall", "_s"), ("CPU", "_cpu_s")):
            print(
                f"{clock + ' [ms], old ' + old_kernel + ', new ' + kernel:>32} "
                f"{'both K_B old':>12} {'new':>7} "
                f"{'new/old':>8} {'new/aim':>8} {'snap old':>9} {'new':>7} {'new/old':>8} "
                f"{'new/aim':>8} {'its old/new':>12}"
            )
            for label, o in old.items():
                n = designs[label]
                ob, nb = o["bend" + suffix], n["bend" + suffix]
                os_, ns = o["snap" + suffix], n["snap" + suffix]
                print(
                    f"{label:>32} {1e3 * ob:12.1f} {1e3 * nb:7.1f} {nb / ob:8.2f} "
                    f"{nb / AIM_BEND_S:8.2f} {1e3 * os_:9.1f} {1e3 * ns:7.1f} {ns / os_:8.2f} "
                    f"{ns / AIM_SNAP_S:8.2f} {o['bend_iterations'] + o['snap_iterations']:7d}/"
                    f"{n['bend_iterations'] + n['snap_iterations']:d}"
                )
    for key, label in (
        ("cli_bend_s", "fresh kresling bend --json, wall"),
        ("cli_bend_cpu_s", "CPU"),
        ("cli_help_s", "kresling --help, wall"),
        ("cli_help_cpu_s", "CPU"),
    ):
        o, n = best["old"][key], best["new"][key]
        aim = f", new/aim {n / AIM_CLI_S:.2f}" if key.startswith("cli_bend") else ""
        print(f"{label:>33}: old {o:.3f} s, new {n:.3f} s, new/old {n / o:.2f}{aim}")


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.add_argument("--against", type=Path, default=None, help="another tree to compare with")
    p.add_argument("--rounds", type=int, default=3, help="alternations with --against")
    args = p.parse_args()
    if args.against is not None:
        _against(args.against.resolve(), args.rounds, args.repeats)
        return
    m = measure(args.repeats)
    if args.json:
        print(json.dumps(m))
        return
    print(f"load average: {os.getloadavg()[0]:.2f}")
    _print_one(m)


if __name__ == "__main__":
    main()
