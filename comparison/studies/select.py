"""Design selection from a sweep: the largest stiffness ratio under the user's constraints.

The paper (Section 3.2) picks ``N = 10, lam = 0.9, L0 = 15 mm`` from its grid because the
stiffness ratio grows with ``lam`` and ``N`` and falls with ``L0``, and because the designs
with a high ratio also need a large axial force to snap through (robust against payloads).
:func:`select_design` makes that choice explicit: among the rows of a sweep that satisfy
the constraints (minimum ``L0`` for bending freedom, minimum snap-through force, ranges of
``N``, ``lam``, ``L0`` for fabrication, optionally bistability) it returns the design with the
largest ``K_B(1) / K_B(0)`` and the numbers that explain it: the runners-up, the design's
neighbours on the grid along each parameter, and what each constraint excluded.

Trust no row: a row is a candidate only if :func:`comparison.studies.sweep.row_problem` finds
nothing wrong with it (status ``ok``, finite positive stiffnesses and ratio, finite snap force
and facet angle ratio, a boolean ``bistable``, derived columns that agree with the columns
they are computed from), so a NaN or infinite ratio, or a ratio that is not ``K_B1/K_B0``, is
never picked; the other rows are counted as ``untrusted`` (the first one is kept in the
selection, for the warning of ``kresling select``).  A design that appears in two rows is refused
(``ValueError`` naming it): the sweep never writes duplicates, so they come from a
concatenated or edited file whose two rows may disagree, and guessing which one is meant
would make the choice depend on the order of the lines.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any, NamedTuple

__all__ = ["Constraints", "Selection", "explain", "select_design", "selection_payload"]

Range = tuple[float, float]


@dataclass(frozen=True)
class Constraints:
    """Constraints of the selection (``None``: no constraint).

    Parameters
    ----------
    min_L0_mm : float, optional
        Smallest contracted length L_(0) [mm] (room for bending at state (0)).
    min_F_snap_N : float, optional
        Smallest axial snap-through force [N] (robustness against payloads).
    N_range, lam_range, L0_range_mm : (low, high), optional
        Closed ranges of the parameters (fabrication), L0 in mm.
    bistable_only : bool
        Keep only designs that stay contracted once snapped (bar-hinge ``bistable`` flag).
    """

    min_L0_mm: float | None = None
    min_F_snap_N: float | None = None
    N_range: Range | None = None
    lam_range: Range | None = None
    L0_range_mm: Range | None = None
    bistable_only: bool = False

    def __post_init__(self) -> None:
        for name in ("N_range", "lam_range", "L0_range_mm"):
            value = getattr(self, name)
            if value is not None and not (len(value) == 2 and value[0] <= value[1]):
                raise ValueError(f"{name} must be (low, high) with low <= high, got {value}")
        for name in ("min_L0_mm", "min_F_snap_N"):
            value = getattr(self, name)
            if value is not None and not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number, got {value}")

    def violations(self, row: dict[str, Any]) -> list[str]:
        """Names of the constraints that ``row`` violates."""
        out = []
        if self.min_L0_mm is not None and row["L0_mm"] < self.min_L0_mm - 1e-9:
            out.append("min_L0_mm")
        if self.min_F_snap_N is not None and not (row["F_snap_N"] >= self.min_F_snap_N):
            out.append("min_F_snap_N")
        for name, column in (("N_range", "N"), ("lam_range", "lam"), ("L0_range_mm", "L0_mm")):
            bounds = getattr(self, name)
            if bounds is not None and not (bounds[0] - 1e-9 <= row[column] <= bounds[1] + 1e-9):
                out.append(name)
        if self.bistable_only and not row["bistable"]:
            out.append("bistable_only")
        return out


class Selection(NamedTuple):
    """Result of :func:`select_design` (rows are sweep rows, units in the keys)."""

    best: dict[str, Any]
    constraints: Constraints
    total: int  #: rows in the sweep
    valid: int  #: rows with status "ok" that pass :func:`comparison.studies.sweep.row_problem`
    candidates: int  #: valid rows that satisfy every constraint
    excluded: dict[str, int]  #: valid rows violating each constraint
    runners_up: list[dict[str, Any]]  #: next best candidates, best first
    unconstrained_best: dict[str, Any]  #: the largest ratio over all valid rows
    neighbours: dict[str, dict[str, Any] | None]  #: grid neighbours of ``best``
    F_snap_rank: int  #: rank of the best design's F_snap among the candidates (1: largest)
    untrusted: int = 0  #: rows skipped by :func:`comparison.studies.sweep.row_problem`
    first_untrusted: tuple[int, str] | None = None  #: (row index, problem) of the first one


def _score(row: dict[str, Any]) -> tuple:
    # the largest ratio; ties by the larger snap force, then the smallest parameters
    return (row["stiffness_ratio"], row["F_snap_N"] or 0.0, -row["N"], -row["lam"], -row["L0_mm"])


def _neighbours(best: dict[str, Any], rows: Sequence[dict[str, Any]]) -> dict:
    """The adjacent grid values of each parameter with the other two held."""
    out: dict[str, dict[str, Any] | None] = {}
    for name in ("N", "lam", "L0_mm"):
        others = [k for k in ("N", "lam", "L0_mm") if k != name]
        line = sorted(
            (r for r in rows if all(r[k] == best[k] for k in others)), key=lambda r: r[name]
        )
        index = next(i for i, r in enumerate(line) if r is best)
        out[f"{name}_lower"] = line[index - 1] if index > 0 else None
        out[f"{name}_higher"] = line[index + 1] if index + 1 < len(line) else None
    return out


def select_design(
    rows: Sequence[dict[str, Any]], constraints: Constraints | None = None, *, n_runners_up: int = 3
) -> Selection:
    """The design with the largest stiffness ratio among the rows that meet ``constraints``.

    Rows that fail :func:`comparison.studies.sweep.row_problem` (NaN or infinite numbers, a status
    other than ``ok``/``error``, ...) are skipped, and ``status=error`` rows are not
    candidates.

    Raises
    ------
    ValueError
        If a design appears in two rows, if no row is a trusted ``ok`` row, or if none
        satisfies the constraints (the message says how many rows each constraint excluded).
    """
    from comparison.studies.sweep import point_key_of_row, row_problem

    constraints = constraints or Constraints()
    seen: dict[tuple, int] = {}
    for index, row in enumerate(rows):
        try:
            key = point_key_of_row(row)
        except (TypeError, ValueError, OverflowError):
            continue  # a row without a readable design is untrusted below
        if key in seen:
            raise ValueError(
                f"design N={key[0]}, lam={key[1]:g}, L0={key[2]:g} mm appears "
                f"twice (rows {seen[key] + 1} and {index + 1}); keep one row per "
                "design"
            )
        seen[key] = index
    problems = [row_problem(r) for r in rows]
    valid = [r for r, p in zip(rows, problems, strict=True) if p is None and r["status"] == "ok"]
    untrusted = sum(p is not None for p in problems)
    first_untrusted = next(((i, p) for i, p in enumerate(problems) if p is not None), None)
    if not valid:
        raise ValueError(
            f"no successful design among the {len(rows)} sweep rows"
            + (
                f" ({untrusted} untrusted rows skipped, first: {first_untrusted[1]})"
                if first_untrusted
                else ""
            )
        )
    excluded = {name: 0 for name, value in asdict(constraints).items() if value}
    candidates = []
    for row in valid:
        violated = constraints.violations(row)
        for name in violated:
            excluded[name] += 1
        if not violated:
            candidates.append(row)
    if not candidates:
        detail = ", ".join(f"{k} excludes {v}" for k, v in excluded.items())
        raise ValueError(f"no design of the {len(valid)} satisfies the constraints ({detail})")
    ranked = sorted(candidates, key=_score, reverse=True)
    best = ranked[0]
    above = sum(r["F_snap_N"] > best["F_snap_N"] for r in candidates)
    return Selection(
        best=best,
        constraints=constraints,
        total=len(rows),
        valid=len(valid),
        candidates=len(candidates),
        excluded=excluded,
        runners_up=ranked[1 : 1 + n_runners_up],
        unconstrained_best=max(valid, key=_score),
        neighbours=_neighbours(best, valid),
        F_snap_rank=1 + above,
        untrusted=untrusted,
        first_untrusted=first_untrusted,
    )


def _design(row: dict[str, Any]) -> str:
    return f"N={row['N']}, lam={row['lam']:g}, L0={row['L0_mm']:g} mm"


def _summary(row: dict[str, Any]) -> dict[str, Any]:
    """The numbers of one row for JSON; a missing or non-finite number becomes null and a
    neighbouring ``<key>_null_reason`` says why (never a NaN/Infinity token)."""
    keys = (
        "N",
        "lam",
        "L0_mm",
        "R_mm",
        "stiffness_ratio",
        "K_B1_Nm_per_rad",
        "K_B0_Nm_per_rad",
        "F_snap_N",
        "bistable",
        "facet_angle_ratio",
    )
    out: dict[str, Any] = {}
    for k in keys:
        value = row.get(k)
        if value is None or (isinstance(value, float) and not math.isfinite(value)):
            out[k] = None
            out[f"{k}_null_reason"] = (
                "not computed" if value is None else f"not a finite number ({value!r})"
            )
        else:
            out[k] = value
    return out


def selection_payload(selection: Selection) -> dict[str, Any]:
    """The JSON contract of ``kresling select --json``."""
    return {
        "best": _summary(selection.best),
        "constraints": asdict(selection.constraints),
        "constraints_null_reason": "null: the constraint is not set",
        "rows": selection.total,
        "valid_rows": selection.valid,
        "untrusted_rows": selection.untrusted,
        "candidates": selection.candidates,
        "excluded_by": selection.excluded,
        "runners_up": [_summary(r) for r in selection.runners_up],
        "unconstrained_best": _summary(selection.unconstrained_best),
        "neighbours": {
            k: None if v is None else _summary(v) for k, v in selection.neighbours.items()
        },
        "F_snap_rank_among_candidates": selection.F_snap_rank,
        "explanation": explain(selection),
    }


def explain(selection: Selection) -> str:
    """A few lines that justify the choice with the numbers."""
    b = selection.best
    lines = [
        f"selected {_design(b)} (R = {b['R_mm']:g} mm): stiffness ratio K_B(1)/K_B(0) = "
        f"{b['stiffness_ratio']:.3f} (K_B(1) = {b['K_B1_Nm_per_rad']:.4g}, K_B(0) = "
        f"{b['K_B0_Nm_per_rad']:.4g} N m/rad), F_snap = {b['F_snap_N']:.3f} N"
        f" ({'bistable' if b['bistable'] else 'not bistable'} in the bar-hinge model), "
        f"facet angle ratio {b['facet_angle_ratio']:.3f}",
        f"  best of {selection.candidates} candidates ({selection.valid} successful designs of "
        f"{selection.total}); its F_snap ranks {selection.F_snap_rank} of "
        f"{selection.candidates} (1 = largest)",
    ]
    if selection.untrusted:
        lines.append(
            f"  skipped {selection.untrusted} untrusted rows (NaN/inf numbers, unknown status, ...)"
        )
    if selection.excluded:
        lines.append(
            "  constraints: "
            + ", ".join(
                f"{k} = {getattr(selection.constraints, k)} excludes {v}"
                for k, v in selection.excluded.items()
            )
        )
    u = selection.unconstrained_best
    if u is not b:
        lines.append(
            f"  without the constraints: {_design(u)} with ratio "
            f"{u['stiffness_ratio']:.3f} (F_snap {u['F_snap_N']:.3f} N)"
        )
    for name, label in (("lam", "lam"), ("L0_mm", "L0"), ("N", "N")):
        parts = []
        for side in ("lower", "higher"):
            n = selection.neighbours[f"{name}_{side}"]
            if n is not None:
                parts.append(
                    f"{label}={n[name]:g}: ratio {n['stiffness_ratio']:.3f}, "
                    f"F_snap {n['F_snap_N']:.3f} N"
                )
        if parts:
            lines.append(f"  neighbours in {label}: " + "; ".join(parts))
    for r in selection.runners_up:
        lines.append(
            f"  runner-up {_design(r)}: ratio {r['stiffness_ratio']:.3f} "
            f"({100 * (r['stiffness_ratio'] / b['stiffness_ratio'] - 1):+.1f}%), "
            f"F_snap {r['F_snap_N']:.3f} N"
        )
    return "\n".join(lines)
