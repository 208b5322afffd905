"""JSON payloads of the bar-hinge results: one contract for the commands, scenes and report."""

from __future__ import annotations


def bend_payload(result) -> dict:
    """The JSON contract of ``kresling bend --model bar-hinge``."""
    return {
        "model": "bar-hinge",
        "state": result.state,
        "K_B_Nm_per_rad": result.K_B,
        "K_B_tangent_Nm_per_rad": result.K_B_tangent,
        "K_B_secant_Nm_per_rad": result.K_B_secant,
        "K_B_definition": "least-squares slope through the origin of M = F L against "
                          "phi = atan(y/L) over the whole curve",
        "L_mm": result.module_length * 1e3,
        "y_mm": (result.y * 1e3).tolist(),
        "F_N": result.force.tolist(),
        "M_Nm": result.moment.tolist(),
        "angle_rad": result.angle.tolist(),
        "iterations": result.iterations,
        "runtime_s": result.runtime,
    }


def snap_payload(result) -> dict:
    """The JSON contract of ``kresling snap``."""
    return {
        "model": "bar-hinge",
        "state": 1,
        "F_snap_N": result.F_snap,
        "u_snap_mm": result.u_snap * 1e3,
        "stroke_mm": result.stroke * 1e3,
        "F_min_N": result.F_min,
        "bistable": result.bistable,
        "u_mm": (result.u * 1e3).tolist(),
        "F_N": result.force.tolist(),
        "steps": result.steps,
        "iterations": result.iterations,
        "runtime_s": result.runtime,
    }
