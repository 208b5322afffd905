"""Convergence of the shell benchmarks (fine levels): error against mesh size and run time.

Run: ``.venv/bin/python benchmarks/bench_shell_benchmarks.py`` (prints Markdown tables).
"""

from __future__ import annotations

import math

import dolfinx_solver  # noqa: F401

from shell_fe import ShellOptions
from shell_fe.verification.linear import pinched_cylinder, scordelis_lo


def table(title, runs):
    print(f"\n### {title}\n")
    print("| n | h | DOFs | value | value/ref | rel. error | rate vs h | runtime [s] |")
    print("|---|---|---|---|---|---|---|---|")
    prev = None
    for r in runs:
        rate = ""
        if prev is not None and prev.rel_error > 0 and r.rel_error > 0:
            rate = f"{math.log(prev.rel_error / r.rel_error) / math.log(prev.h / r.h):.2f}"
        print(
            f"| {r.n} | {r.h:.4g} | {r.n_dofs} | {r.value:.6g} | {r.value / r.reference:.4f} "
            f"| {r.rel_error:.2e} | {rate} | {r.runtime_s:.2f} |"
        )
        prev = r


def main() -> None:
    table("Scordelis-Lo roof (reference 0.3024)", [scordelis_lo(n) for n in (4, 8, 16, 32, 64)])
    table(
        "Pinched cylinder (reference 1.8248e-5)",
        [pinched_cylinder(n) for n in (8, 16, 32, 64, 128)],
    )
    kirchhoff = ShellOptions(shear_correction=100 * 5 / 6)
    table(
        "Pinched cylinder, Kirchhoff limit (shear stiffness x100)",
        [pinched_cylinder(n, kirchhoff) for n in (8, 16, 32, 64, 128)],
    )


if __name__ == "__main__":
    main()
