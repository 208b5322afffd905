"""The sections of the report, in the order they are built.

Each is a module with ``KEY``, ``TITLE``, ``n_steps(cfg) -> int`` (its progress items)
and ``build(ctx) -> Section | None`` (``None``: left out).  A section may read the
sections built before it (``ctx.sections``).  Adding a section: one module, one entry
in :data:`SECTIONS`.
"""

from __future__ import annotations

from . import (
    accuracy,
    arm,
    bistability,
    calibration,
    pictures,
    snap,
    specimen,
    stability,
    summary,
    sweep,
    table,
)

SECTIONS = (
    table,
    specimen,
    summary,
    accuracy,
    stability,
    calibration,
    pictures,
    sweep,
    arm,
    bistability,
    snap,
)

__all__ = ["SECTIONS"]
