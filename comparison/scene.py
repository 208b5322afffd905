"""Scenes: one comparison case per TOML file, and the runner that computes only what it names.

A scene file (lengths in mm, as on the command line)::

    name = "table-8-0.8-30"
    description = "Table 1, first design"

    [design]
    N = 8
    lam = 0.8
    L0_mm = 30
    R_mm = 30

    [[case]]                 # any number of cases
    test = "bend"            # "bend" (three-point bend) or "snap" (axial snap-through)
    states = [1, 1]          # one state per module; a bend needs an even number of equal states

    [[case]]
    test = "bend"
    states = [0, 0]

    [[case]]
    test = "snap"
    states = [1]

    [models.bar_hinge]       # present = run the bar-hinge model
    steps = 4
    support = "axis"         # "axis" or "ring"
    axial = "free"           # "free" or "fixed"
    y_max_mm = 5.0
    snap_steps = 40
    kf = 0.047               # stiffness overrides, see bar_hinge.kresling.KreslingStiffness
    mountain_factor = 0.0

    [models.shell_fe]        # present = run the shell FE reference (bend cases only)
    h_mm = 2.0
    strip_width_mm = 1.0

    [experiment]             # optional: the paper's measurements, for the report
    K_B1_Nm_per_rad = [3.50, 0.29]   # mean, standard deviation
    K_B0_Nm_per_rad = [0.80, 0.07]

    [outputs]
    json = true              # DIR/results.json
    csv = true               # DIR/cases.csv
    vtk = false              # DIR/vtk/*.vtu (needs the fe extra: meshio)

Errors in a scene file raise :class:`SceneError` naming the key and its line.
"""

from __future__ import annotations

import csv
import json
import math
import re
import time
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bar_hinge.design import DesignError, KreslingDesign
from bar_hinge.kresling import KreslingStiffness

from ._io import atomic_write_text

__all__ = [
    "BarHingeSettings",
    "Case",
    "Scene",
    "SceneError",
    "ShellFESettings",
    "default_scenes",
    "load_scene",
    "run_scene",
]

SCENE_DIR = Path(__file__).parent / "scenes"


class SceneError(ValueError):
    """An invalid scene file; the message names the file, the key and its line."""


@dataclass(frozen=True)
class Case:
    """One test of a scene: ``test`` in {"bend", "snap"} on modules in ``states``."""

    test: str
    states: tuple[int, ...]

    @property
    def label(self) -> str:
        return f"{self.test}-{''.join(map(str, self.states))}"


@dataclass(frozen=True)
class BarHingeSettings:
    """Settings of the bar-hinge runs (see :func:`bar_hinge.bend.three_point_bend`)."""

    steps: int = 4
    support: str = "axis"
    axial: str = "free"
    y_max_mm: float = 5.0
    snap_steps: int = 40
    stiffness: KreslingStiffness = field(default_factory=KreslingStiffness)


@dataclass(frozen=True)
class ShellFESettings:
    """Settings of the shell FE runs (passed to :func:`shell_fe.kresling_bend.kresling_bend_fe`)."""

    h_mm: float = 2.0
    strip_width_mm: float = 1.0
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Scene:
    name: str
    design: KreslingDesign
    cases: tuple[Case, ...]
    bar_hinge: BarHingeSettings | None = None
    shell_fe: ShellFESettings | None = None
    experiment: dict = field(default_factory=dict)
    outputs: dict = field(default_factory=lambda: {"json": True, "csv": True, "vtk": False})
    description: str = ""
    source: str = ""


# ------------------------------------------------------------------ parsing
_TOP_KEYS = {"name", "description", "design", "case", "models", "experiment", "outputs"}
_DESIGN_KEYS = {"N", "lam", "L0_mm", "R_mm"}
_CASE_KEYS = {"test", "states"}
_BH_KEYS = {"steps", "support", "axial", "y_max_mm", "snap_steps", "kf", "polygon_factor",
            "mountain_factor", "bar_factor", "mountain_bar_factor"}
_FE_KEYS = {"h_mm", "strip_width_mm"}
_OUTPUT_KEYS = {"json", "csv", "vtk"}


class _Where:
    """Finds the line of a key in the raw TOML text (tomllib keeps no positions)."""

    def __init__(self, text: str, path: str) -> None:
        self.lines = text.splitlines()
        self.path = path

    def line(self, key: str, table: str | None = None) -> int | None:
        current = None
        pattern = re.compile(rf"^\s*{re.escape(key)}\s*=")
        header = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?")
        for i, raw in enumerate(self.lines, 1):
            m = header.match(raw)
            if m:
                current = m.group(1)
                if table is not None and key == current.split(".")[-1] and current == table:
                    return i
                continue
            if pattern.match(raw) and (table is None or current == table):
                return i
        return None

    def error(self, message: str, key: str, table: str | None = None) -> SceneError:
        line = self.line(key, table)
        where = f"{self.path}:{line}" if line else self.path
        full = f"{table}.{key}" if table else key
        return SceneError(f"{where}: key '{full}': {message}")


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SceneError(f"{path}: cannot read the scene file ({exc.strerror})") from None
    return parse_scene(text, str(path))


def parse_scene(text: str, source: str = "<scene>") -> Scene:
    where = _Where(text, source)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{source}: invalid TOML: {exc}") from None
    for key in data:
        if key not in _TOP_KEYS:
            raise where.error(f"unknown key (valid: {', '.join(sorted(_TOP_KEYS))})", key)
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise where.error("must be a non-empty string", "name")

    d = data.get("design")
    if not isinstance(d, dict):
        raise SceneError(f"{source}: missing table [design] with N, lam, L0_mm, R_mm")
    for key in d:
        if key not in _DESIGN_KEYS:
            raise where.error(f"unknown key (valid: {', '.join(sorted(_DESIGN_KEYS))})", key,
                              "design")
    for key in ("N", "lam", "L0_mm"):
        if key not in d:
            raise SceneError(f"{source}: [design] needs the key '{key}'")
    try:
        design = KreslingDesign.from_mm(d["N"], d.get("R_mm", 30.0), d["L0_mm"], d["lam"])
    except (DesignError, TypeError) as exc:
        bad = next((k for k in ("N", "lam", "L0_mm", "R_mm") if k.split("_")[0] in str(exc)),
                   "N")
        raise where.error(str(exc), bad, "design") from None

    raw_cases = data.get("case", [])
    if not isinstance(raw_cases, list) or not raw_cases:
        raise SceneError(f"{source}: a scene needs at least one [[case]]")
    cases = []
    for c in raw_cases:
        for key in c:
            if key not in _CASE_KEYS:
                raise where.error(f"unknown key (valid: {', '.join(sorted(_CASE_KEYS))})", key,
                                  "case")
        test = c.get("test")
        if test not in ("bend", "snap"):
            raise where.error(f"must be 'bend' or 'snap', got {test!r}", "test", "case")
        states = c.get("states")
        if (not isinstance(states, list) or not states
                or any(s not in (0, 1) or isinstance(s, bool) for s in states)):
            raise where.error(f"must be a non-empty list of 0/1, got {states!r}", "states",
                              "case")
        if test == "bend" and (len(states) % 2 or len(set(states)) != 1):
            raise where.error("a bend needs an even number of modules, all in one state, e.g. "
                              f"[1, 1]; got {states}", "states", "case")
        if test == "snap" and len(states) != 1:
            raise where.error(f"a snap-through case is one module: states = [1]; got {states}",
                              "states", "case")
        cases.append(Case(test, tuple(int(s) for s in states)))

    models = data.get("models", {})
    if not isinstance(models, dict) or not models:
        raise SceneError(f"{source}: [models.bar_hinge] and/or [models.shell_fe] must be given")
    for key in models:
        if key not in ("bar_hinge", "shell_fe"):
            raise where.error("unknown model (valid: bar_hinge, shell_fe)", key, "models")
    bh = _parse_bar_hinge(models["bar_hinge"], where) if "bar_hinge" in models else None
    fe = _parse_fe(models["shell_fe"], where) if "shell_fe" in models else None

    experiment = data.get("experiment", {})
    for key, value in experiment.items():
        if key not in ("K_B1_Nm_per_rad", "K_B0_Nm_per_rad", "ratio"):
            raise where.error("unknown key (valid: K_B1_Nm_per_rad, K_B0_Nm_per_rad, ratio)",
                              key, "experiment")
        if not (isinstance(value, list) and 1 <= len(value) <= 2
                and all(isinstance(v, int | float) for v in value)):
            raise where.error("must be [mean] or [mean, standard deviation]", key, "experiment")
    outputs = {"json": True, "csv": True, "vtk": False}
    for key, value in data.get("outputs", {}).items():
        if key not in _OUTPUT_KEYS:
            raise where.error(f"unknown key (valid: {', '.join(sorted(_OUTPUT_KEYS))})", key,
                              "outputs")
        if not isinstance(value, bool):
            raise where.error("must be true or false", key, "outputs")
        outputs[key] = value
    return Scene(name=name, design=design, cases=tuple(cases), bar_hinge=bh, shell_fe=fe,
                 experiment=experiment, outputs=outputs,
                 description=str(data.get("description", "")), source=source)


def _parse_bar_hinge(table: dict, where: _Where) -> BarHingeSettings:
    t = "models.bar_hinge"
    for key in table:
        if key not in _BH_KEYS:
            raise where.error(f"unknown key (valid: {', '.join(sorted(_BH_KEYS))})", key, t)

    def integer(key, default, low):
        v = table.get(key, default)
        if not isinstance(v, int) or isinstance(v, bool) or v < low:
            raise where.error(f"must be an integer >= {low}, got {v!r}", key, t)
        return v

    def number(key, default, positive=True):
        v = table.get(key, default)
        if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v) or (
                v <= 0 if positive else v < 0):
            raise where.error(f"must be a number {'> 0' if positive else '>= 0'}, got {v!r}",
                              key, t)
        return float(v)

    support = table.get("support", "axis")
    if support not in ("axis", "ring"):
        raise where.error(f"must be 'axis' or 'ring', got {support!r}", "support", t)
    axial = table.get("axial", "free")
    if axial not in ("free", "fixed"):
        raise where.error(f"must be 'free' or 'fixed', got {axial!r}", "axial", t)
    stiffness = KreslingStiffness(
        crease=number("kf", 0.047), polygon_factor=number("polygon_factor", 10.0, False),
        mountain_factor=number("mountain_factor", 0.0, False),
        bar_factor=number("bar_factor", 1e5), mountain_bar_factor=number("mountain_bar_factor",
                                                                          1e3),
    )
    return BarHingeSettings(steps=integer("steps", 4, 1), support=support, axial=axial,
                            y_max_mm=number("y_max_mm", 5.0), snap_steps=integer("snap_steps",
                                                                                 40, 4),
                            stiffness=stiffness)


def _parse_fe(table: dict, where: _Where) -> ShellFESettings:
    t = "models.shell_fe"
    values = {"h_mm": 2.0, "strip_width_mm": 1.0}
    extra = {}
    for key, v in table.items():
        if key in _FE_KEYS:
            if not isinstance(v, int | float) or isinstance(v, bool) or not v > 0:
                raise where.error(f"must be a number > 0 [mm], got {v!r}", key, t)
            values[key] = float(v)
        else:
            extra[key] = v
    return ShellFESettings(h_mm=values["h_mm"], strip_width_mm=values["strip_width_mm"],
                           extra=extra)


def default_scenes() -> list[Scene]:
    """The scenes shipped in ``comparison/scenes`` (the four designs of the Table)."""
    return [load_scene(p) for p in sorted(SCENE_DIR.glob("*.toml"))]


# ------------------------------------------------------------------ running
def run_bar_hinge_case(scene: Scene, case: Case) -> dict[str, Any]:
    """One bar-hinge case as a JSON-ready dict (units in the keys)."""
    from .payloads import bend_payload, snap_payload

    s = scene.bar_hinge
    if case.test == "bend":
        from bar_hinge.bend import three_point_bend

        r = three_point_bend(scene.design, case.states[0], n_modules=len(case.states),
                             stiffness=s.stiffness, y_max=s.y_max_mm * 1e-3, n_steps=s.steps,
                             axial=s.axial, support=s.support)
        return {"test": "bend", **bend_payload(r), "_result": r}
    from bar_hinge.snap import axial_snap_through

    r = axial_snap_through(scene.design, stiffness=s.stiffness, n_target_steps=s.snap_steps)
    return {"test": "snap", **snap_payload(r), "_result": r}


def run_shell_fe_case(scene: Scene, case: Case) -> dict[str, Any] | None:
    """One shell-FE bend case (None for cases the FE model does not run)."""
    if case.test != "bend":
        return None
    from shell_fe.kresling_bend import kresling_bend_fe

    fe = scene.shell_fe
    stiffness = scene.bar_hinge.stiffness if scene.bar_hinge else KreslingStiffness()
    r = kresling_bend_fe(scene.design, case.states[0], h=fe.h_mm * 1e-3,
                         strip_width=fe.strip_width_mm * 1e-3, stiffness=stiffness, **fe.extra)
    return {
        "model": "shell-fe", "test": "bend", "state": case.states[0],
        "K_B_Nm_per_rad": r.K_B_Nm_per_rad, "n_dofs": r.n_dofs, "h_mm": r.h_mm,
        "strip_width_mm": r.strip_width_mm, "runtime_s": r.runtime_s, "_result": r,
    }


def run_scene(scene: Scene, out_dir: str | Path | None = None,
              progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run every case of a scene with the models it names; write its outputs to ``out_dir``.

    Returns ``{"scene": name, "design": {...}, "cases": [ {...}, ... ]}`` with one entry per
    case and model.  Only the named models are imported.
    """
    t0 = time.perf_counter()
    entries = []
    for case in scene.cases:
        if scene.bar_hinge is not None:
            if progress:
                progress(f"{scene.name}: bar-hinge {case.label}")
            entries.append({"case": case.label, **run_bar_hinge_case(scene, case)})
        if scene.shell_fe is not None and case.test == "bend":
            if progress:
                progress(f"{scene.name}: shell-fe {case.label}")
            entries.append({"case": case.label, **run_shell_fe_case(scene, case)})
    result = {
        "scene": scene.name,
        "description": scene.description,
        "design": scene.design.summary(),
        "experiment": scene.experiment,
        "cases": entries,
        "runtime_s": time.perf_counter() - t0,
    }
    if out_dir is not None:
        write_scene_outputs(scene, result, Path(out_dir))
    return result


def public(result: dict) -> dict:
    """Drop the in-memory result objects (keys starting with '_')."""
    if isinstance(result, dict):
        return {k: public(v) for k, v in result.items() if not k.startswith("_")}
    if isinstance(result, list):
        return [public(v) for v in result]
    return result


SUMMARY_COLUMNS = ("case", "model", "test", "state", "K_B_Nm_per_rad", "K_B_tangent_Nm_per_rad",
                   "K_B_secant_Nm_per_rad", "F_snap_N", "n_dofs", "iterations", "runtime_s")


def write_scene_outputs(scene: Scene, result: dict, out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    if scene.outputs.get("json", True):
        atomic_write_text(out_dir / "results.json", json.dumps(public(result), indent=2))
    if scene.outputs.get("csv", True):
        with open(out_dir / "cases.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=SUMMARY_COLUMNS, extrasaction="ignore")
            w.writeheader()
            for e in result["cases"]:
                w.writerow({k: e.get(k, "") for k in SUMMARY_COLUMNS})
    if scene.outputs.get("vtk", False):
        from meshes.export import write_bar_hinge

        vtk = out_dir / "vtk"
        vtk.mkdir(exist_ok=True)
        for e in result["cases"]:
            r = e.get("_result")
            if e["model"] == "bar-hinge" and r is not None:
                s = r.assembly.structure
                write_bar_hinge(s, vtk / f"bar_hinge_{e['case']}_reference.vtu")
                write_bar_hinge(s, vtk / f"bar_hinge_{e['case']}_deformed.vtu",
                                u=r.path.displacements[-1])
