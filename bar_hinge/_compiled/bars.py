"""The bars of the compiled assembly (numba): the Appendix-1 bar force and matrix of
:func:`bar_hinge.elements._bar_force_stiffness`, summed straight into their slots."""

from __future__ import annotations

import numpy as np

from .jit import jit
from .vector3 import dot


@jit
def add_bars(
    x, bars, rest_length, axial_rigidity, force_index, index, force, out
):  # pragma: no cover - compiled
    """Add the internal force [N] and the stiffness entries [N/m] of every bar to ``force``
    and ``out``.

    Parameters
    ----------
    x : (n_nodes, 3) float array
        Current node positions [m].
    bars, rest_length, axial_rigidity
        The bars (n_b, 2), their reference lengths [m] and ``EA`` [N].
    force_index : int array
        The global DOF of every element force entry (the bars' are the first ``6 n_b``).
    index : int array
        The output slot of every element stiffness entry (each bar's 6 x 6 matrix row by row
        in the first ``36 n_b``), see :func:`bar_hinge._compiled.assembly.assemble`.
    force, out : float arrays
        The internal force (n_dofs,) and the output slots, added to in place.
    """
    nb = bars.shape[0]
    d = np.empty(3)
    blk = np.empty((3, 3))
    for e in range(nb):
        a = bars[e, 0]
        b = bars[e, 1]
        for c in range(3):
            d[c] = x[b, c] - x[a, c]
        L = rest_length[e]
        L2 = L * L
        eps = 0.5 * (dot(d, d) / L2 - 1.0)
        ea_l = axial_rigidity[e] * L
        s = ea_l * eps
        for r in range(3):
            g = d[r] / L2
            fb = 6 * e
            force[force_index[fb + r]] -= s * g
            force[force_index[fb + 3 + r]] += s * g
            for c in range(3):
                blk[r, c] = ea_l * g * (d[c] / L2)
            blk[r, r] += s / L2
        base = 36 * e
        for r in range(3):
            for c in range(3):
                v = blk[r, c]
                out[index[base + 6 * r + c]] += v
                out[index[base + 6 * r + 3 + c]] -= v
                out[index[base + 6 * (3 + r) + c]] -= v
                out[index[base + 6 * (3 + r) + 3 + c]] += v
