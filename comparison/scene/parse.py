"""Reading and validating scene files (every value checked before any model runs)."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from bar_hinge.design import DesignError, KreslingDesign
from bar_hinge.kresling import KreslingStiffness

from .checks import Where, count, is_number, number
from .model import BarHingeSettings, Case, Scene, SceneError, ShellFESettings

__all__ = ["H_RANGE_MM", "SCENE_DIR", "default_scenes", "load_scene", "parse_scene"]

#: The scenes shipped with the package (the four designs of the Table).
SCENE_DIR = Path(__file__).resolve().parent.parent / "scenes"

_TOP_KEYS = {"name", "description", "design", "case", "models", "experiment", "outputs"}
_DESIGN_KEYS = {"N", "lam", "L0_mm", "R_mm"}
_CASE_KEYS = {"test", "states"}
_BH_KEYS = {
    "steps",
    "support",
    "axial",
    "y_max_mm",
    "snap_steps",
    "kf",
    "polygon_factor",
    "mountain_factor",
    "bar_factor",
    "mountain_bar_factor",
}
_FE_KEYS = {
    "h_mm",
    "strip_width_mm",
    "facet_bending_factor",
    "min_elements_across",
    "membrane",
    "sections",
}
_EXPERIMENT_KEYS = {"K_B1_Nm_per_rad", "K_B0_Nm_per_rad", "ratio"}
_OUTPUT_KEYS = {"json", "csv", "vtk"}

#: Accepted global FE mesh sizes [mm]: below 0.5 mm a module has millions of elements
#: (the finest recommended level, :data:`shell_fe.kresling.bend.MESH_LEVELS`, is 4 mm).
H_RANGE_MM = (0.5, 100.0)
#: Largest number of triangles a global mesh size may ask for (surface area over the
#: area of one equilateral triangle of side ``h_mm``): bounds ``h_mm`` from below for
#: large designs.
MAX_FE_TRIANGLES = 1_000_000
#: Smallest accepted crease strip width [mm]; the largest is the design's
#: :func:`meshes.layout.max_strip_width` (90 % of the smallest facet incircle diameter).
STRIP_WIDTH_MIN_MM = 0.05
#: Accepted deflection of a bar-hinge bend [mm] and stiffness factors (dimensionless).
Y_MAX_RANGE_MM = (1e-6, 1_000.0)
FACTOR_MAX = 1e12
#: Largest scene file read [bytes] (a scene is a few hundred bytes).
MAX_SCENE_BYTES = 1_000_000
#: Deepest nesting of tables and arrays in a scene file (a scene needs 3).
MAX_SCENE_DEPTH = 8
#: Elements across a crease strip (shell FE mesh option).
ELEMENTS_ACROSS_RANGE = (1, 16)


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file."""
    path = Path(path)
    if path.is_dir():
        raise SceneError(f"{path}: is a directory, not a scene file (.toml)")
    try:
        if path.is_char_device() or path.is_block_device():
            raise SceneError(f"{path}: is a device, not a scene file (.toml)")
        with open(path, "rb") as fh:  # pipes (bash <(...)) are fine; endless input is not
            raw = fh.read(MAX_SCENE_BYTES + 1)
    except OSError as exc:
        raise SceneError(f"{path}: cannot read the scene file ({exc.strerror or exc})") from None
    if len(raw) > MAX_SCENE_BYTES:
        raise SceneError(
            f"{path}: larger than {MAX_SCENE_BYTES // 1000} kB; a scene file is a short TOML text"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(
            f"{path}: not a TOML scene file (not UTF-8 text at byte {exc.start})"
        ) from None
    return parse_scene(text, str(path))


def _nesting_depth(value: Any) -> int:
    """The depth of nested tables and arrays in ``value`` (a scalar is 0), without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        item, depth = stack.pop()
        children = item.values() if isinstance(item, dict) else item
        for child in children:
            if isinstance(child, dict | list):
                stack.append((child, depth + 1))
        deepest = max(deepest, depth)
    return deepest


def _load_toml(text: str, source: str) -> dict:
    """The TOML document of a scene; nesting deeper than :data:`MAX_SCENE_DEPTH` is refused."""
    too_deep = SceneError(
        f"{source}: tables and arrays nested deeper than {MAX_SCENE_DEPTH} levels; "
        "a scene file nests at most 3 (e.g. [models.shell_fe] and an array)"
    )
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{source}: invalid TOML: {exc}") from None
    except RecursionError:
        raise too_deep from None
    if _nesting_depth(data) > MAX_SCENE_DEPTH:
        raise too_deep
    return data


def parse_scene(text: str, source: str = "<scene>") -> Scene:
    """Parse and validate the text of a scene file; ``SceneError`` names key and line.

    Every value is checked here, before any model runs: types (a string or a boolean
    where a number is expected is refused), finiteness, the design ranges of
    :func:`comparison.limits.check_design_mm`, the counts of
    :data:`comparison.limits.LIMITS` (steps, modules), the FE mesh size
    :data:`H_RANGE_MM` and the strip width (at most the design's
    :func:`meshes.layout.max_strip_width`).
    """
    where = Where(text, source)
    data = _load_toml(text, source)
    where.unknown(data, _TOP_KEYS, None)
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str) or not name.strip() or len(name) > 200:
        raise where.error(
            f"must be a non-empty string of at most 200 characters, got {name!r}", "name"
        )
    description = data.get("description", "")
    if not isinstance(description, str):
        raise where.error(f"must be a string, got {description!r}", "description")

    if "design" not in data:
        raise SceneError(f"{source}: missing table [design] with N, lam, L0_mm, R_mm")
    d = where.table(data, "design")
    where.unknown(d, _DESIGN_KEYS, "design")
    for key in ("N", "lam", "L0_mm"):
        if key not in d:
            raise SceneError(f"{source}: [design] needs the key '{key}'")
    design = _parse_design(d, where)

    cases = _parse_cases(data, where)
    for i, case in enumerate(cases):
        if case.test == "bend" and case.states[0] == 0 and design.L0 == 0:
            raise where.error(
                "the module length at state (0) is 0 (L0_mm = 0): a bend needs "
                "L > 0; use L0_mm > 0 or states = [1, 1]",
                "states",
                "case",
                i,
            )

    if "models" not in data:
        raise SceneError(f"{source}: [models.bar_hinge] and/or [models.shell_fe] must be given")
    models = where.table(data, "models")
    if not models:
        raise SceneError(f"{source}: [models.bar_hinge] and/or [models.shell_fe] must be given")
    where.unknown(models, {"bar_hinge", "shell_fe"}, "models")
    bh = (
        _parse_bar_hinge(where.table(models, "bar_hinge", "models"), where)
        if "bar_hinge" in models
        else None
    )
    fe = (
        _parse_fe(where.table(models, "shell_fe", "models"), where, design, cases)
        if "shell_fe" in models
        else None
    )

    experiment = where.table(data, "experiment", default={})
    where.unknown(experiment, _EXPERIMENT_KEYS, "experiment")
    for key, value in experiment.items():
        if not (
            isinstance(value, list)
            and 1 <= len(value) <= 2
            and all(is_number(v) for v in value)
            and value[0] > 0
            and (len(value) == 1 or value[1] >= 0)
        ):
            raise where.error(
                f"must be [mean] or [mean, standard deviation] with a finite "
                f"mean > 0 and deviation >= 0, got {value!r}",
                key,
                "experiment",
            )
    outputs = {"json": True, "csv": True, "vtk": False}
    table = where.table(data, "outputs", default={})
    where.unknown(table, _OUTPUT_KEYS, "outputs")
    for key, value in table.items():
        if not isinstance(value, bool):
            raise where.error(f"must be true or false, got {value!r}", key, "outputs")
        outputs[key] = value
    return Scene(
        name=name,
        design=design,
        cases=cases,
        bar_hinge=bh,
        shell_fe=fe,
        experiment=experiment,
        outputs=outputs,
        description=description,
        source=source,
    )


def _parse_design(d: dict, where: Where) -> KreslingDesign:
    from ..limits import check_design_mm

    N, lam, L0, R = d["N"], d["lam"], d["L0_mm"], d.get("R_mm", 30.0)
    for key, value in (("N", N), ("lam", lam), ("L0_mm", L0), ("R_mm", R)):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise where.error(f"must be a number, got {value!r}", key, "design")
    try:
        check_design_mm(N, R, L0, lam, prefix="")
    except ValueError as exc:
        text = str(exc)
        bad = next(
            k
            for k, p in (("N", "N "), ("lam", "lam "), ("L0_mm", "L0 "), ("R_mm", "R "))
            if text.startswith(p)
        )
        raise where.error(text, bad, "design") from None
    try:
        return KreslingDesign.from_mm(N, R, L0, lam)
    except (DesignError, TypeError) as exc:
        bad = next((k for k in ("N", "lam", "L0_mm", "R_mm") if k.split("_")[0] in str(exc)), "N")
        raise where.error(str(exc), bad, "design") from None


def _parse_cases(data: dict, where: Where) -> tuple[Case, ...]:
    from ..limits import LIMITS

    raw_cases = data.get("case", [])
    if (
        not isinstance(raw_cases, list)
        or not raw_cases
        or not all(isinstance(c, dict) for c in raw_cases)
    ):
        if isinstance(raw_cases, list) and not raw_cases:
            raise SceneError(f"{where.path}: a scene needs at least one [[case]]")
        raise where.error("must be tables [[case]] with test and states", "case")
    max_modules = LIMITS["modules"][1]
    cases = []
    for i, c in enumerate(raw_cases):
        where.unknown(c, _CASE_KEYS, "case", i)
        test = c.get("test")
        if test not in ("bend", "snap"):
            raise where.error(f"must be 'bend' or 'snap', got {test!r}", "test", "case", i)
        states = c.get("states")
        if (
            not isinstance(states, list)
            or not states
            or any(isinstance(s, bool) or not isinstance(s, int) or s not in (0, 1) for s in states)
        ):
            raise where.error(
                f"must be a non-empty list of the integers 0 and 1, got {states!r}",
                "states",
                "case",
                i,
            )
        if len(states) > max_modules:
            raise where.error(
                f"at most {max_modules} modules, got {len(states)}", "states", "case", i
            )
        if test == "bend" and (len(states) % 2 or len(set(states)) != 1):
            raise where.error(
                "a bend needs an even number of modules, all in one state, e.g. "
                f"[1, 1]; got {states}",
                "states",
                "case",
                i,
            )
        if test == "snap" and len(states) != 1:
            raise where.error(
                f"a snap-through case is one module: states = [1]; got {states}",
                "states",
                "case",
                i,
            )
        cases.append(Case(test, tuple(int(s) for s in states)))
    return tuple(cases)


def _parse_bar_hinge(table: dict, where: Where) -> BarHingeSettings:
    t = "models.bar_hinge"
    where.unknown(table, _BH_KEYS, t)
    support = table.get("support", "axis")
    if support not in ("axis", "ring"):
        raise where.error(f"must be 'axis' or 'ring', got {support!r}", "support", t)
    axial = table.get("axial", "free")
    if axial not in ("free", "fixed"):
        raise where.error(f"must be 'free' or 'fixed', got {axial!r}", "axial", t)

    def factor(key: str, default: float, positive: bool) -> float:
        return number(where, table, key, default, 0.0, FACTOR_MAX, t, lo_open=positive)

    crease = number(where, table, "kf", 0.047, 0.0, 1e6, t, " N/rad", lo_open=True)
    stiffness = KreslingStiffness(
        crease=crease,
        polygon_factor=factor("polygon_factor", 10.0, False),
        mountain_factor=factor("mountain_factor", 0.0, False),
        bar_factor=factor("bar_factor", 1e5, True),
        mountain_bar_factor=factor("mountain_bar_factor", 1e3, True),
    )
    return BarHingeSettings(
        steps=count(where, table, "steps", 4, "steps", t),
        support=support,
        axial=axial,
        y_max=number(where, table, "y_max_mm", 5.0, *Y_MAX_RANGE_MM, t, " mm") * 1e-3,
        snap_steps=count(where, table, "snap_steps", 40, "steps", t, low=4),
        stiffness=stiffness,
    )


def _parse_fe(
    table: dict, where: Where, design: KreslingDesign, cases: tuple[Case, ...]
) -> ShellFESettings:
    t = "models.shell_fe"
    where.unknown(table, _FE_KEYS, t)
    w_max, area = _fe_geometry_mm(design, cases)
    # Equilateral triangles of side h: area sqrt(3)/4 h^2 each.
    h_min = math.sqrt(4.0 * area / (math.sqrt(3.0) * MAX_FE_TRIANGLES))
    h_lo = max(H_RANGE_MM[0], float(f"{h_min:.2g}") if h_min > H_RANGE_MM[0] else 0.0)
    h = number(
        where,
        table,
        "h_mm",
        2.0,
        h_lo,
        H_RANGE_MM[1],
        t,
        f" mm (for this design; at most {MAX_FE_TRIANGLES:.0e} triangles of size h_mm)"
        if h_lo > H_RANGE_MM[0]
        else " mm",
    )
    if w_max < STRIP_WIDTH_MIN_MM:
        raise where.error(
            f"the facets of this design are too small for crease strips "
            f"(largest strip width {w_max:.3g} mm < {STRIP_WIDTH_MIN_MM:g} mm)",
            "strip_width_mm",
            t,
        )
    w = number(
        where,
        table,
        "strip_width_mm",
        min(1.0, w_max),
        STRIP_WIDTH_MIN_MM,
        float(f"{w_max:.4g}"),
        t,
        " mm (at most 90 % of the smallest facet incircle diameter of this design)",
    )
    extra: dict[str, Any] = {}
    if "facet_bending_factor" in table:
        extra["facet_bending_factor"] = number(
            where, table, "facet_bending_factor", 100.0, 0.0, FACTOR_MAX, t, lo_open=True
        )
    if "min_elements_across" in table:
        v = table["min_elements_across"]
        lo, hi = ELEMENTS_ACROSS_RANGE
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise where.error(
                f"must be an integer in [{lo}, {hi}], got {v!r}", "min_elements_across", t
            )
        extra["min_elements_across"] = v
    if "membrane" in table:
        if table["membrane"] not in ("bar", "isotropic"):
            raise where.error(
                f"must be 'bar' or 'isotropic', got {table['membrane']!r}", "membrane", t
            )
        extra["membrane"] = table["membrane"]
    if "sections" in table:
        if table["sections"] not in ("bar", "specimen"):
            raise where.error(
                f"must be 'bar' or 'specimen', got {table['sections']!r}", "sections", t
            )
        if table["sections"] == "specimen" and "membrane" in table:
            raise where.error(
                "applies to sections = 'bar' only (the specimen sections have their own "
                "membrane, docs/specimen.md)",
                "membrane",
                t,
            )
        extra["sections"] = table["sections"]
    return ShellFESettings(h=h * 1e-3, strip_width=w * 1e-3, extra=extra)


def _fe_geometry_mm(design: KreslingDesign, cases: tuple[Case, ...]) -> tuple[float, float]:
    """``(largest strip width [mm], largest surface area [mm^2])`` over the FE bends.

    The strip width bound is :func:`meshes.layout.max_strip_width` of the assembly the FE
    bend builds (two modules in the case's state; the bound does not depend on the
    count); the area is that of all its facets.  Scenes without bend cases are bounded
    by both states.
    """
    import numpy as np

    from bar_hinge.kresling import build_assembly
    from meshes.layout import max_strip_width

    states = {c.states[0] for c in cases if c.test == "bend"} or {0, 1}
    widths, areas = [], []
    for s in sorted(states):
        assembly = build_assembly(design, [s, s])
        widths.append(max_strip_width(assembly))
        x = assembly.structure.nodes
        t = assembly.triangles
        areas.append(
            0.5
            * float(
                np.linalg.norm(
                    np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]), axis=1
                ).sum()
            )
        )
    return min(widths) * 1e3, max(areas) * 1e6


def default_scenes() -> list[Scene]:
    """The scenes shipped in ``comparison/scenes`` (the four designs of the Table)."""
    return [load_scene(p) for p in sorted(SCENE_DIR.glob("*.toml"))]
