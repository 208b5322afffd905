"""One design of a sweep: the bar-hinge quantities as a row, and whether a row can be trusted.

:func:`evaluate_design` computes ``K_B`` at both stable states (three-point bend of two
modules: the moment-angle slope of :func:`bar_hinge.bend.three_point_bend` and its tangent
at ``y -> 0``), their ratio, the axial snap-through force of one module
(:func:`bar_hinge.snap.axial_snap_through`, see :func:`snap_force`) and the facet angle ratio
(closed form).  A row is a dict keyed by :data:`COLUMNS`; units are in the column names.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ...scene.checks import is_number
from .config import SweepConfig
from .grid import DesignPoint, clean

#: CSV columns, in order (units in the names).
COLUMNS = (
    "N",
    "lam",
    "L0_mm",
    "R_mm",
    "status",
    "K_B1_Nm_per_rad",
    "K_B0_Nm_per_rad",
    "stiffness_ratio",
    "K_B1_tangent_Nm_per_rad",
    "K_B0_tangent_Nm_per_rad",
    "F_snap_N",
    "u_snap_mm",
    "snap_limit_point",
    "bistable",
    "F_min_N",
    "facet_angle_ratio",
    "L_module0_mm",
    "L_module1_mm",
    "iterations",
    "runtime_s",
    "error",
)


#: The per-design function of a sweep: ``evaluate(point, config) -> row``.  The process
#: pool sends it to its workers, so it must be picklable (a module-level function).
Evaluate = Callable[[DesignPoint, SweepConfig], dict[str, Any]]


def snap_force(result) -> tuple[float, float, bool]:
    """The snap-through force of a :class:`bar_hinge.snap.SnapResult` for the sweep.

    Returns ``(F_snap [N], u_snap [m], limit_point)``.  With a limit point on the path it is
    the bar-hinge ``F_snap`` (the first peak).  Without one (the force keeps rising up to the
    contracted geometry, the design is not bistable in this model) the force needed to push
    the module to state (0) is the force at the full stroke; the path overshoots it by up to
    a step, so the force is interpolated at ``u = stroke`` (parabola through the last three
    points) instead of being read at the last point, which would depend on the step size.
    """
    if result.has_limit_point:
        return float(result.F_snap), float(result.u_snap), True
    u, force, stroke = result.u, result.force, result.stroke
    if len(u) >= 3 and u[-1] > stroke:
        coeffs = np.polyfit(u[-3:], force[-3:], 2)
        return float(np.polyval(coeffs, stroke)), float(stroke), False
    return float(force[-1]), float(u[-1]), False


def blank_row(point: DesignPoint, config: SweepConfig) -> dict[str, Any]:
    """A row of ``point`` with only the design filled in (status ``ok``, no error)."""
    row: dict[str, Any] = dict.fromkeys(COLUMNS)
    row.update(
        N=int(point.N),
        lam=clean(point.lam),
        L0_mm=clean(point.L0_mm),
        R_mm=clean(config.R * 1e3),
        status="ok",
        error="",
    )
    return row


def evaluate_design(
    point: DesignPoint, config: SweepConfig, *, snap_through: Callable[..., Any] | None = None
) -> dict[str, Any]:
    """All sweep quantities of one design as a CSV row; never raises for a bad design.

    An exception in any stage (invalid design, solver failure, non-finite result) gives
    ``status = "error"`` and ``error = "<stage>: <ExceptionType>: <message>"``; the quantities
    computed before the failure are kept.

    Parameters
    ----------
    point : DesignPoint
    config : SweepConfig
    snap_through : callable, optional
        ``snap_through(design, stiffness=..., n_target_steps=...) -> SnapResult`` (default
        :func:`bar_hinge.snap.axial_snap_through`).
    """
    from bar_hinge.bend import three_point_bend
    from bar_hinge.design import KreslingDesign

    if snap_through is None:
        from bar_hinge.snap import axial_snap_through as snap_through

    t0 = time.perf_counter()
    row = blank_row(point, config)
    stage = "design"
    try:
        design = KreslingDesign.from_mm(int(point.N), config.R * 1e3, point.L0_mm, point.lam)
        row["facet_angle_ratio"] = design.facet_angle_ratio
        row["L_module0_mm"] = design.module_length(0) * 1e3
        row["L_module1_mm"] = design.module_length(1) * 1e3
        iterations = 0
        for state in (1, 0):
            stage = f"bend state {state}"
            bend = three_point_bend(
                design,
                state,
                n_modules=config.n_modules,
                stiffness=config.stiffness,
                y_max=config.y_max,
                n_steps=config.bend_steps,
                axial=config.axial,
                support=config.support,
            )
            row[f"K_B{state}_Nm_per_rad"] = bend.K_B
            row[f"K_B{state}_tangent_Nm_per_rad"] = bend.K_B_tangent
            iterations += bend.iterations
        row["stiffness_ratio"] = row["K_B1_Nm_per_rad"] / row["K_B0_Nm_per_rad"]
        stage = "snap"
        snap = snap_through(design, stiffness=config.stiffness, n_target_steps=config.snap_steps)
        F_snap, u_snap, limit = snap_force(snap)
        row.update(
            F_snap_N=F_snap,
            u_snap_mm=u_snap * 1e3,
            snap_limit_point=limit,
            bistable=snap.bistable,
            F_min_N=snap.F_min,
        )
        iterations += snap.iterations
        row["iterations"] = iterations
        stage = "result"
        bad = [k for k in COLUMNS if isinstance(row[k], float) and not math.isfinite(row[k])]
        if bad:
            raise FloatingPointError(f"non-finite {', '.join(bad)}")
    except Exception as exc:  # a failing design is recorded, not fatal
        message = f"{stage}: {type(exc).__name__}: {exc}"
        row["status"] = "error"
        row["error"] = " ".join(message.split())
    row["runtime_s"] = time.perf_counter() - t0
    return row


def evaluate_chunk(
    points: Sequence[DesignPoint], config: SweepConfig, evaluate: Evaluate | None = None
) -> list[dict[str, Any]]:
    """The rows of ``points`` by ``evaluate`` (default :func:`evaluate_design`), in order.

    Evaluated with the compiled element kernel where numba is installed
    (``element_kernel("auto")``, :mod:`bar_hinge.structure`), else with numpy's: the two
    agree to round-off (1e-12 relative on K_B).

    An exception that ``evaluate`` lets through becomes an error row of its design.
    """
    from bar_hinge.structure import element_kernel

    evaluate = evaluate or evaluate_design
    rows = []
    # a sweep solves thousands of designs: the compiled element kernel if numba is installed
    # (its import, 0.3-0.5 s per process, pays off after a few designs; docs/performance.md)
    with element_kernel("auto"):
        for point in points:
            try:
                rows.append(evaluate(point, config))
            except Exception as exc:  # a safety net: evaluate_design records its own errors
                row = blank_row(point, config)
                row.update(status="error", error=" ".join(f"{type(exc).__name__}: {exc}".split()))
                rows.append(row)
    return rows


#: Columns that a row of status ``ok`` must hold as finite numbers.
OK_NUMBERS = (
    "lam",
    "L0_mm",
    "R_mm",
    "K_B1_Nm_per_rad",
    "K_B0_Nm_per_rad",
    "stiffness_ratio",
    "F_snap_N",
    "facet_angle_ratio",
)
STATUSES = ("ok", "error")


def row_problem(row: dict[str, Any]) -> str | None:
    """Why a sweep row cannot be trusted, or None if it can.

    A row is untrusted if its status is neither ``ok`` nor ``error``, if its design values
    are missing, non-finite or impossible (``N < 3``, ``lam`` outside (0, 1), ``L0 < 0``,
    ``R <= 0``), if a column computed from others contradicts them
    (:func:`row_inconsistency`), or if it says ``ok`` but one of the results (``K_B1``,
    ``K_B0``, their ratio, ``F_snap``, the facet angle ratio) is missing, not finite, or (for
    the stiffnesses and the ratio) not positive, or ``bistable`` is not a boolean.  The sweep
    itself never writes such rows (it records non-finite results as ``status=error``); they
    come from edited, concatenated or damaged files.
    """
    status = row.get("status")
    if status not in STATUSES:
        return f"unknown status {status!r}"
    for column in ("lam", "L0_mm", "R_mm"):
        value = row.get(column)
        if not isinstance(value, float | int) or not math.isfinite(value):
            return f"{column} is {value!r}"
    if not isinstance(row.get("N"), int):
        return f"N is {row.get('N')!r}"
    # what no Kresling design can be (KreslingDesign's own checks); the command line's
    # narrower LIMITS are not applied, so rows of API sweeps beyond them stay trusted
    if not (row["N"] >= 3 and 0 < row["lam"] < 1 and row["L0_mm"] >= 0 and row["R_mm"] > 0):
        return (
            f"design N={row['N']}, lam={row['lam']!r}, L0_mm={row['L0_mm']!r}, "
            f"R_mm={row['R_mm']!r} is not a Kresling design"
        )
    inconsistent = row_inconsistency(row)
    if inconsistent is not None:
        return inconsistent
    if status != "ok":
        return None
    for column in OK_NUMBERS:
        value = row.get(column)
        if (
            isinstance(value, bool)
            or not isinstance(value, float | int)
            or not math.isfinite(value)
        ):
            return f"status ok but {column} is {value!r}"
    for column in ("K_B1_Nm_per_rad", "K_B0_Nm_per_rad", "stiffness_ratio"):
        if not row[column] > 0:
            return f"status ok but {column} = {row[column]!r} is not > 0"
    if not _is_bool(row.get("bistable")):
        return f"status ok but bistable is {row.get('bistable')!r}"
    return None


#: Relative tolerance of ``stiffness_ratio`` against ``K_B1 / K_B0`` of the same row (the
#: file holds ``repr`` floats: the quotient is reproduced to the last bit).
RATIO_RTOL = 1e-9
#: Relative tolerance of the closed-form geometry (``facet_angle_ratio``, ``L_module0_mm``,
#: ``L_module1_mm``, the stroke) recomputed from the row's design, whose ``R_mm`` is
#: rounded to 10 significant digits (``grid.clean``; up to 1e-10 seen).
GEOMETRY_RTOL = 1e-8


def _number(row: dict[str, Any], column: str) -> float | None:
    """The finite number in ``column``, or None (missing, not a number, or non-finite)."""
    value = row.get(column)
    return float(value) if is_number(value) else None


def _close(a: float, b: float, rtol: float, atol: float = 0.0) -> bool:
    return abs(a - b) <= rtol * max(abs(a), abs(b)) + atol


def row_inconsistency(row: dict[str, Any]) -> str | None:
    """Which column of ``row`` contradicts the columns it is computed from, or None.

    Checked where the columns are present and finite (an error row holds those computed
    before its failure):

    * ``stiffness_ratio == K_B1_Nm_per_rad / K_B0_Nm_per_rad`` (:data:`RATIO_RTOL`);
    * ``facet_angle_ratio``, ``L_module0_mm``, ``L_module1_mm``: the closed forms of
      :class:`bar_hinge.design.KreslingDesign` of the row's ``N``, ``R_mm``, ``L0_mm``,
      ``lam`` (:data:`GEOMETRY_RTOL`);
    * ``bistable == (F_min_N < 0)`` (both from the force after the first peak);
    * without a limit point (``snap_limit_point`` false), ``u_snap_mm`` is the stroke
      ``L_module1_mm - L_module0_mm`` (:func:`snap_force`).

    The row's design values must have been checked already (:func:`row_problem`).
    """
    for check in (_ratio_problem, _geometry_problem, _snap_problem):
        problem = check(row)
        if problem is not None:
            return problem
    return None


def _ratio_problem(row: dict[str, Any]) -> str | None:
    k1, k0 = _number(row, "K_B1_Nm_per_rad"), _number(row, "K_B0_Nm_per_rad")
    ratio = _number(row, "stiffness_ratio")
    if None in (k1, k0, ratio) or k0 == 0.0:
        return None
    if not _close(ratio, k1 / k0, RATIO_RTOL):
        return f"stiffness_ratio = {ratio!r} contradicts K_B1/K_B0 = {k1!r}/{k0!r} = {k1 / k0!r}"
    return None


def _geometry_problem(row: dict[str, Any]) -> str | None:
    columns = ("facet_angle_ratio", "L_module0_mm", "L_module1_mm")
    given = {c: _number(row, c) for c in columns}
    if all(v is None for v in given.values()):
        return None
    from bar_hinge.design import DesignError, KreslingDesign

    try:
        design = KreslingDesign.from_mm(row["N"], row["R_mm"], row["L0_mm"], row["lam"])
    except DesignError as exc:
        present = ", ".join(c for c, v in given.items() if v is not None)
        return f"{present} given for a design that has none ({exc})"
    expected = {
        "facet_angle_ratio": design.facet_angle_ratio,
        "L_module0_mm": design.module_length(0) * 1e3,
        "L_module1_mm": design.module_length(1) * 1e3,
    }
    for column, value in given.items():
        if value is not None and not _close(value, expected[column], GEOMETRY_RTOL, 1e-12):
            return (
                f"{column} = {value!r} contradicts the design's {expected[column]!r} "
                f"(N={row['N']}, R_mm={row['R_mm']!r}, L0_mm={row['L0_mm']!r}, "
                f"lam={row['lam']!r})"
            )
    return None


def _snap_problem(row: dict[str, Any]) -> str | None:
    F_min, bistable = _number(row, "F_min_N"), row.get("bistable")
    if _is_bool(bistable) and F_min is not None and bool(bistable) != (F_min < 0):
        return f"bistable = {bool(bistable)} contradicts F_min_N = {F_min!r}"
    limit = row.get("snap_limit_point")
    u_snap = _number(row, "u_snap_mm")
    L1, L0 = _number(row, "L_module1_mm"), _number(row, "L_module0_mm")
    if _is_bool(limit) and not limit and None not in (u_snap, L1, L0):
        stroke = L1 - L0
        if not abs(u_snap - stroke) <= GEOMETRY_RTOL * abs(L1) + 1e-12:
            return (
                f"u_snap_mm = {u_snap!r} without a limit point contradicts the stroke "
                f"L_module1_mm - L_module0_mm = {stroke!r}"
            )
    return None


def _is_bool(value: Any) -> bool:
    return isinstance(value, bool | np.bool_)
