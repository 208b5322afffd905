"""The bar-hinge assembly as one compiled call (numba): the internal force and the tangent's
entries, summed into their slots.

:func:`assemble` computes the same force and stiffness as the numpy kernels of
:mod:`bar_hinge.elements` (``_bar_force_stiffness``, ``_hinge_force_stiffness``), element by
element (the bars, :func:`~bar_hinge._compiled.bars.add_bars`, then the hinges,
:func:`~bar_hinge._compiled.hinges.add_hinges`), and adds every entry straight into its slot
of the output (the scatter indices of :class:`bar_hinge.structure._AssemblyPattern`), so no
element array is ever formed.  The arithmetic differs from the numpy kernels only in the order
of the floating-point operations: the results agree to round-off
(tests/bar_hinge/test_compiled_kernel.py).
"""

from __future__ import annotations

import numpy as np

from .bars import add_bars
from .hinges import add_hinges
from .jit import jit


@jit
def assemble(
    x,
    bars,
    rest_length,
    axial_rigidity,
    hinges,
    rest_angle,
    hinge_rotational_stiffness,
    force_index,
    index,
    n_dofs,
    size,
):  # pragma: no cover - compiled
    """Internal force (n_dofs,) [N] and the stiffness entries summed into ``size`` slots [N/m].

    Parameters
    ----------
    x : (n_nodes, 3) float array
        Current node positions [m].
    bars, rest_length, axial_rigidity
        The bars (n_b, 2), their reference lengths [m] and ``EA`` [N].
    hinges, rest_angle, hinge_rotational_stiffness
        The hinges (n_h, 4), their rest angles [rad] and ``k L`` [N m/rad].
    force_index : (6 n_b + 12 n_h,) int array
        The global DOF of every element force entry.
    index : (36 n_b + 144 n_h,) int array
        The output slot of every element stiffness entry, ordered as
        ``_AssemblyPattern.dense_index`` (each bar's 6 x 6 matrix row by row, then each
        hinge's 12 x 12 matrix): the dense index, the block index or the CSR slot.
    n_dofs, size : int
        Lengths of the force vector and of the output.
    """
    force = np.zeros(n_dofs)
    out = np.zeros(size)
    nb = bars.shape[0]
    add_bars(x, bars, rest_length, axial_rigidity, force_index, index, force, out)
    add_hinges(
        x,
        hinges,
        rest_angle,
        hinge_rotational_stiffness,
        force_index,
        index,
        6 * nb,
        36 * nb,
        force,
        out,
    )
    return force, out
