"""Shared coarse meshes of the mesh tests (built once per session)."""

from __future__ import annotations

import pytest

from bar_hinge.design import KreslingDesign
from meshes.surface import MeshOptions, mesh_modules

#: A coarse mesh setting: 2 mm strips, one element across each half strip, h = 6 mm.
COARSE = MeshOptions(strip_width=2e-3, h=6e-3, min_elements_across=2, grading=0.5)


@pytest.fixture(scope="session")
def design() -> KreslingDesign:
    return KreslingDesign.from_mm(8, 30.0, 30.0, 0.8)


@pytest.fixture(scope="session")
def slit_mesh(design):
    """Two modules, states (1, 0), mountain creases as open slits."""
    return mesh_modules(design, [1, 0], COARSE)


@pytest.fixture(scope="session")
def strip_mesh(design):
    """Two modules, states (0, 1), mountain creases as conforming strips."""
    from dataclasses import replace

    return mesh_modules(design, [0, 1], replace(COARSE, mountain="strip"))
