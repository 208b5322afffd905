"""Compiler options of the nonlinear shell's forms.

The tangent of the nonlinear shell (``docs/shell_fe.md``) is the hot kernel of every
nonlinear path: its generated C code evaluates about 17000 intermediate values per
quadrature point of the bending term (the second variation of the rotated director), and
its assembly was about 45 % of an iteration of the FE snap.  Compiled with
:data:`NONLINEAR_JIT_OPTIONS` instead of DOLFINx's default ``-O2`` it assembles in about
two thirds of the time (``docs/shell_fe.md``, "Compiler flags of the nonlinear forms").

* ``-O3 -march=native``: loop vectorization with the machine's vector instructions (AVX2
  and FMA here).  The forms are compiled on the machine that runs them; a JIT cache
  directory shared by machines with different processors must not be used (the cache key
  holds the flags, not the processor).
* ``-fassociative-math`` with ``-fno-signed-zeros -fno-trapping-math`` (which it needs):
  the compiler may reorder the sums of the element tensor, which is what lets it
  vectorize them.  The results differ from ``-O2`` by round-off only.
* Not ``-ffast-math``: its ``-ffinite-math-only`` would let the compiler assume that no
  value is NaN or infinite, and a non-finite energy or residual must reach the solvers'
  checks.
"""

from __future__ import annotations

__all__ = ["NONLINEAR_JIT_OPTIONS", "nonlinear_jit_options"]

#: DOLFINx JIT options of the nonlinear shell's residual, tangent and energy forms.
NONLINEAR_JIT_OPTIONS: dict = {
    "cffi_extra_compile_args": [
        "-O3",
        "-march=native",
        "-fassociative-math",
        "-fno-signed-zeros",
        "-fno-trapping-math",
        "-g0",
    ],
}


def nonlinear_jit_options() -> dict:
    """A copy of :data:`NONLINEAR_JIT_OPTIONS` for ``dolfinx.fem.form(jit_options=...)``."""
    return {key: list(value) for key, value in NONLINEAR_JIT_OPTIONS.items()}
