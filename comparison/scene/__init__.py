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
    h_mm = 2.0               # global mesh size, in [0.5, 100] mm (H_RANGE_MM)
    strip_width_mm = 1.0     # in [0.05 mm, the design's max_strip_width]
    facet_bending_factor = 100.0   # optional, see shell_fe.kresling.bend.kresling_bend_fe
    min_elements_across = 2        # optional, in [1, 16]
    membrane = "bar"               # optional: "bar" or "isotropic" (bar sections only)
    sections = "bar"               # optional: "bar" (from the bar-hinge parameters) or
                                   # "specimen" (the paper specimen, docs/specimen.md)

    [experiment]             # optional: the paper's measurements, for the report
    K_B1_Nm_per_rad = [3.50, 0.29]   # mean, standard deviation
    K_B0_Nm_per_rad = [0.80, 0.07]

    [outputs]
    json = true              # DIR/results.json
    csv = true               # DIR/cases.csv
    vtk = false              # DIR/vtk/*.vtu (needs the fe extra: meshio)

Errors in a scene file raise :class:`SceneError` (a ``ValueError``: one line, exit 2 on
the command line) naming the file, the key and its line.  Every value is checked when
the file is read, before any model runs: unknown keys in any table, wrong types (a
string or a boolean where a number is expected), ``nan``/``inf``, the design ranges and
count limits of :mod:`comparison.limits` (``steps``, ``snap_steps`` <=
``LIMITS["steps"]``, at most ``LIMITS["modules"]`` modules per case), the mesh size and
strip width limits above, and a bend at state (0) with ``L0_mm = 0`` (a flat module).

``run_scene(scene, out_dir)`` writes ``out_dir`` like the report writes its directory
(:func:`comparison._io.atomic_directory`, stamp ``.kresling-run``): only a directory
that ``kresling run`` wrote itself, an empty directory or a new path is accepted, and
the check happens before any case runs.
"""

from __future__ import annotations

from .model import BarHingeSettings, Case, Scene, SceneError, ShellFESettings
from .parse import SCENE_DIR, default_scenes, load_scene, parse_scene
from .run import public, run_bar_hinge_case, run_scene, run_shell_fe_case, write_scene_outputs

__all__ = [
    "SCENE_DIR",
    "BarHingeSettings",
    "Case",
    "Scene",
    "SceneError",
    "ShellFESettings",
    "default_scenes",
    "load_scene",
    "parse_scene",
    "public",
    "run_bar_hinge_case",
    "run_scene",
    "run_shell_fe_case",
    "write_scene_outputs",
]
