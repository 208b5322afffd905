"""``kresling run SCENE.toml --out DIR``: run one scene (only the models it names).

``DIR`` follows the rules of :func:`comparison._io.atomic_directory`: it is written at
once, and only replaces a directory that ``kresling run`` wrote itself (stamp file
``.kresling-run``) or an empty one.  The scene file and ``DIR`` are checked before any
case runs; a ``DIR`` that another run is writing is refused at once (the lock
``.DIR.lock`` beside it, :func:`comparison._flock.output_lock`).  ``--json`` prints
strict JSON (non-finite numbers as ``null`` with a ``<key>_note``).  A solver that does
not converge ends with exit status 3.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Mapping
from typing import Any

NAME = "run"
HELP = "run one scene file (TOML) and write its outputs"


def add_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", help="scene file (.toml); see comparison/scenes/ for examples")
    p.add_argument(
        "--out",
        required=True,
        help="output directory (new, empty, or written by an earlier kresling run)",
    )
    p.add_argument(
        "--only",
        choices=("bar_hinge", "shell_fe"),
        default=None,
        help="run only this model of the scene",
    )
    p.add_argument("--json", action="store_true", help="print the results as JSON")


def run(
    args: argparse.Namespace,
    *,
    runners: Mapping[str, Callable[..., dict[str, Any] | None]] | None = None,
) -> int:
    """Run ``kresling run``; returns the exit status.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (:func:`add_args`).
    runners : mapping, optional
        The case runner of each model, passed to :func:`comparison.scene.run_scene`
        (``None``: its default, :data:`comparison.scene.run.RUNNERS`).

    Returns
    -------
    int
        0 on success.

    Raises
    ------
    ValueError
        If the scene file or ``--out`` is bad (before any case runs).
    """
    import dataclasses

    from .._flock import output_lock
    from .._io import RUN_STAMP, check_output_dir, check_replaceable_dir, no_petsc_signal_handlers
    from ..payloads import dumps_strict
    from ..scene import load_scene, public, run_scene

    no_petsc_signal_handlers()
    check_output_dir(args.out, "--out")
    check_replaceable_dir(args.out, "--out", RUN_STAMP)
    scene = load_scene(args.scene)
    if args.only == "bar_hinge":
        if scene.bar_hinge is None:
            raise ValueError(f"{args.scene}: the scene has no [models.bar_hinge]")
        scene = dataclasses.replace(scene, shell_fe=None)
    elif args.only == "shell_fe":
        if scene.shell_fe is None:
            raise ValueError(f"{args.scene}: the scene has no [models.shell_fe]")
        scene = dataclasses.replace(scene, bar_hinge=None)
    if scene.bar_hinge is None and not any(c.test == "bend" for c in scene.cases):
        raise ValueError(
            f"{args.scene}: nothing to run: the shell FE model runs bend cases "
            f"only and the scene has none; add a bend [[case]] or "
            f"[models.bar_hinge]"
        )
    if scene.shell_fe is not None:
        from shell_fe.availability import require_fe

        require_fe()
    if scene.outputs.get("vtk", False):
        from shell_fe.availability import fe_available

        if not fe_available(("meshio",)):
            raise ValueError(
                f"{args.scene}: [outputs] vtk = true needs meshio, of the fe extra "
                "(pip install -e '.[fe]'); or set vtk = false"
            )

    def progress(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    options = {} if runners is None else {"runners": runners}
    with output_lock(args.out, "--out"):
        result = run_scene(scene, args.out, progress=None if args.json else progress, **options)
    if args.json:
        sys.stdout.write(dumps_strict(public(result), indent=2) + "\n")
        return 0
    for e in result["cases"]:
        if e["test"] == "bend":
            print(
                f"{e['case']:>8} {e['model']:>9}: K_B = {e['K_B_Nm_per_rad']:.4g} N m/rad "
                f"({e['runtime_s']:.2f} s)"
            )
        else:
            print(
                f"{e['case']:>8} {e['model']:>9}: F_snap = {e['F_snap_N']:.4g} N "
                f"({e['runtime_s']:.2f} s)"
            )
    print(f"wrote {args.out}")
    return 0
