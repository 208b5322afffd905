"""The measures of the acceptance tests shared by the solvers: the norm of an out-of-balance
force and its round-off level."""

from __future__ import annotations

import math

import numpy as np

from ..structure import BarHingeStructure


def _norm(x: np.ndarray) -> float:
    """Euclidean norm (``numpy.linalg.norm`` of a vector, without its argument handling)."""
    return math.sqrt(float(x @ x))


def _default_atol(structure: BarHingeStructure) -> float:
    """Round-off level of the internal forces [N]: ``1e-12 * max(EA)`` (``1e-12`` N without
    bars)."""
    ea = structure.axial_rigidity.max() if len(structure.axial_rigidity) else 1.0
    return 1e-12 * float(ea)
