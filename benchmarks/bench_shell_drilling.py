"""The drilling penalty's settings on the published nonlinear shell benchmarks.

Run (serial; ``OMP_NUM_THREADS=1``):
``PYTHONPATH=. python benchmarks/bench_shell_drilling.py [LENGTH:FACTOR ...]``
(default ``diameter:1 diameter:100 height:1``: ``ShellOptions.drilling_length`` and
``drilling_factor``).  For each setting: the roll-up of Sze, Liu & Lo (2004) on 16x1 and
32x2 quads (largest error relative to ``L``, closed form), the end shear on 16x1 (largest
error against their Table 2a) and the hinged roof on 16x16 for both thicknesses (the first
limit load and its error, the shortening's error at it); one Markdown row per setting.
``docs/shell_fe_snap.md``, "The drilling length of the snap" (its table).
"""

from __future__ import annotations

import sys
import time

import dolfinx_solver  # noqa: F401


def main(argv=None) -> int:
    from dataclasses import replace

    from shell_fe import ShellOptions
    from shell_fe.continuation.arc_length import ArcLengthOptions
    from shell_fe.verification.nonlinear import cantilever_end_shear, cantilever_rollup
    from shell_fe.verification.snap import hinged_roof

    settings = (sys.argv[1:] if argv is None else argv) or [
        "diameter:1",
        "diameter:100",
        "height:1",
    ]
    print(
        "| drilling length | factor | roll-up 16x1 | roll-up 32x2 | end shear 16x1 "
        "| roof t 12.7: P_lim (P err %, W err %) | roof t 6.35: P_lim (P err %, W err %) "
        "| time [s] |"
    )
    print("|---" * 8 + "|")
    for setting in settings:
        length, factor = setting.split(":")
        options = replace(ShellOptions(), drilling_length=length, drilling_factor=float(factor))
        t0 = time.perf_counter()
        cells = [
            f"{cantilever_rollup(nx, ny, options=options).max_rel_error():.3e}"
            for nx, ny in ((16, 1), (32, 2))
        ]
        cells.append(f"{cantilever_end_shear(16, 1, options=options).max_rel_error():.3e}")
        for t in (12.7, 6.35):
            r = hinged_roof(16, 16, t, w_max=30.0, arc_length=0.25,
                            arc=ArcLengthOptions(1.0, max_arc_factor=2.0),
                            options=options)  # fmt: skip
            cells.append(f"{r.P_limit:.2f} ({100 * r.P_error:.2f}, {100 * r.W_error:.2f})")
        row = " | ".join(cells)
        print(f"| {length} | {factor} | {row} | {time.perf_counter() - t0:.0f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
