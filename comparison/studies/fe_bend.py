"""The shell-FE bend as a cached study entry: one cache key format for every study.

An entry is :func:`comparison.payloads.fe_bend_payload` of
:func:`shell_fe.kresling.bend.kresling_bend_fe` (with the meshing time), so a run shared
by two studies (the Table and the spot checks, say) is computed once.
"""

from __future__ import annotations

from bar_hinge.design import KreslingDesign

from .._cache import ResultCache

__all__ = [
    "NL_STEPS",
    "fe_bend_cached",
    "fe_bend_entry",
    "fe_bend_key",
    "fe_bend_nl_cached",
    "fe_bend_nl_entry",
    "fe_bend_nl_key",
    "level_size",
]

#: Push steps of the nonlinear FE bend to 5 mm (the bar-hinge default).
NL_STEPS = 4


def level_size(level: dict) -> float:
    """The mesh size of a level that the Richardson extrapolation uses: the along-strip
    element length ``level["strip_along"]`` [m]."""
    return float(level["strip_along"])


def fe_bend_entry(design: KreslingDesign, state: int, level: dict, w_mm: float, **kwargs) -> dict:
    """One linear FE bend as its JSON payload (units in the keys).

    Parameters
    ----------
    design : KreslingDesign
    state : {0, 1}
    level : dict
        Mesh keyword arguments of ``kresling_bend_fe`` (SI, :func:`mesh_level_kwargs`).
    w_mm : float
        Crease strip width [mm].
    **kwargs
        Further keyword arguments of ``kresling_bend_fe`` (stiffness, facet_bending_factor).
    """
    from shell_fe.kresling.bend import kresling_bend_fe

    from ..payloads import fe_bend_payload

    r = kresling_bend_fe(design, state, strip_width=w_mm * 1e-3, **level, **kwargs)
    return fe_bend_payload(r, mesh_time=True)


def fe_bend_key(design: KreslingDesign, state: int, level: dict, w_mm: float, **kwargs) -> dict:
    """The cache key of :func:`fe_bend_entry` (design lengths rounded in mm)."""
    return {
        "what": "fe_bend",
        "design": [design.N, design.lam, round(design.L0 * 1e3, 9), round(design.R * 1e3, 9)],
        "state": state,
        "level": level,
        "w_mm": w_mm,
        "kwargs": sorted((k, repr(v)) for k, v in kwargs.items()),
    }


def fe_bend_cached(
    cache: ResultCache, design: KreslingDesign, state: int, level: dict, w_mm: float, **kwargs
) -> dict:
    """:func:`fe_bend_entry` through ``cache`` (computed once per key)."""
    key = fe_bend_key(design, state, level, w_mm, **kwargs)
    return cache.get(key, lambda: fe_bend_entry(design, state, level, w_mm, **kwargs))


def fe_bend_nl_entry(
    design: KreslingDesign, state: int, level: dict, w_mm: float, n_steps: int = NL_STEPS
) -> dict:
    """One geometrically nonlinear FE bend to 5 mm as its JSON payload
    (:func:`comparison.payloads.fe_nonlinear_bend_payload`, plus ``timings_s``: the wall
    time split of :attr:`shell_fe.kresling.bend_nl.FENonlinearBendResult.timings`)."""
    from shell_fe.kresling.bend_nl import kresling_bend_fe_nonlinear

    from ..payloads import fe_nonlinear_bend_payload

    r = kresling_bend_fe_nonlinear(design, state, n_steps=n_steps, strip_width=w_mm * 1e-3, **level)
    vertex = level.get("vertex_size", "auto")
    if vertex == "auto":
        from shell_fe.kresling.bend import DEFAULT_VERTEX_SIZE

        vertex = DEFAULT_VERTEX_SIZE
    payload = fe_nonlinear_bend_payload(r, strip_along=level.get("strip_along"), vertex_size=vertex)
    payload["timings_s"] = {k: float(v) for k, v in r.timings.items()}
    return payload


def fe_bend_nl_key(
    design: KreslingDesign, state: int, level: dict, w_mm: float, n_steps: int = NL_STEPS
) -> dict:
    """The cache key of :func:`fe_bend_nl_entry`."""
    return {**fe_bend_key(design, state, level, w_mm), "what": "fe_bend_nl", "n_steps": n_steps}


def fe_bend_nl_cached(
    cache: ResultCache,
    design: KreslingDesign,
    state: int,
    level: dict,
    w_mm: float,
    n_steps: int = NL_STEPS,
) -> dict:
    """:func:`fe_bend_nl_entry` through ``cache`` (computed once per key)."""
    key = fe_bend_nl_key(design, state, level, w_mm, n_steps)
    return cache.get(key, lambda: fe_bend_nl_entry(design, state, level, w_mm, n_steps))
