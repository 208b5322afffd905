"""The documentation runs: the README's Python examples and every code block in ``docs/``.

A fenced block tagged ``python`` is executed in a fresh namespace, ``sh`` runs under
``bash -euo pipefail`` with this interpreter's ``bin/`` first on the PATH; both in a
temporary directory.  Output, file formats and usage synopses are tagged ``text`` (or
``toml``, ``csv``) and are not run; an untagged block is an error, so that nothing can
slip through.  Blocks that need the FE stack are marked ``fe``.

The README's ``sh`` blocks are checked line by line: every command line is either run, with
its output checked (:data:`README_RUN`: the JSON keys and values the README and the docs
state, or the library's value for the same design), or listed with the reason it is not run
(:data:`README_NOT_RUN`: installs, ``make``, MPI, FE runs of minutes, synopses with ``...``).
A README line in neither table, or a table entry that is no README line, fails the test, so
that a new README command cannot slip through.  ``kresling`` is the executable next to
``sys.executable``; each line runs in a temporary directory.
"""

from __future__ import annotations

import json
import math
import os
import re
import shlex
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RUN = ("python", "sh")
NOT_RUN = ("text", "toml", "csv", "json")
_FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```\s*$", re.S | re.M)
_NEEDS_FE = re.compile(
    r"dolfinx|shell_fe|\bmeshes\b|gmsh|kresling (mesh|run|report)|--plot|"
    r"mpiexec|--model shell-fe|sweep_figures|write_mesh"
)


def _blocks(path: Path, languages: tuple[str, ...]) -> list:
    params = []
    text = path.read_text()
    for match in _FENCE.finditer(text):
        language, code = match.group(1), match.group(2)
        line = text[: match.start()].count("\n") + 1
        if language not in languages:
            continue
        marks = [pytest.mark.fe] if _NEEDS_FE.search(code) else []
        params.append(
            pytest.param(language, code, marks=marks, id=f"{path.relative_to(ROOT)}:{line}")
        )
    return params


def _all_blocks() -> list:
    params = _blocks(ROOT / "README.md", ("python",))
    for path in sorted((ROOT / "docs").glob("*.md")):
        params += _blocks(path, RUN)
    return params


def test_every_docs_block_is_tagged():
    for path in sorted((ROOT / "docs").glob("*.md")):
        text = path.read_text()
        for match in _FENCE.finditer(text):
            line = text[: match.start()].count("\n") + 1
            assert match.group(1) in RUN + NOT_RUN, f"{path.name}:{line}: untagged code block"


def test_the_docs_have_runnable_examples():
    ids = [p.id for p in _all_blocks()]
    assert any(i.startswith("README.md") for i in ids)
    assert sum(i.startswith("docs/") for i in ids) >= 4


@pytest.mark.parametrize(("language", "code"), _all_blocks())
def test_docs_block_runs(language, code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if language == "python":
        exec(compile(code, "<docs>", "exec"), {"__name__": "__docs__"})
        return
    env = {
        **os.environ,
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
        "OMP_NUM_THREADS": "1",
        "OPENBLAS_NUM_THREADS": "1",
    }
    result = subprocess.run(
        ["bash", "-euo", "pipefail", "-c", code],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode == 0, f"{code}\n--- stderr:\n{result.stderr}"


# ----------------------------------------------------------------- README sh blocks

_COMMENT = re.compile(r"(^|\s)#.*$")

#: README ``sh`` lines that are not run, with the reason.
README_NOT_RUN: dict[str, str] = {
    "make report": "the whole report, minutes; its sections have tests/comparison/test_report*.py",
    "make test": "the test suite itself",
    "python3.12 -m venv .venv": "an install: changes the environment",
    ".venv/bin/pip install -e .": "an install: changes the environment",
    ".venv/bin/pip install -e '.[fe,dev]'": "an install: changes the environment",
    ".venv/bin/pip install -e '.[fast]'": "an install: changes the environment",
    "kresling bend --model shell-fe --N 8 --lam 0.8 --L0 30 --state 1 --json": (
        "the nonlinear FE bend path, minutes"
    ),
    "mpiexec -n 2 .venv/bin/kresling bend --model shell-fe ...": "a synopsis (...); MPI",
    "kresling bend --model shell-fe ... --vtk path.pvd": (
        "a synopsis (...) of the nonlinear FE bend, minutes"
    ),
    "kresling bend --model shell-fe ... --sections specimen": (
        "a synopsis (...) of the nonlinear FE bend, minutes"
    ),
    "kresling snap --model shell-fe --N 8 --lam 0.8 --L0 30 --h 48 --json": (
        'the whole FE snap path, minutes (docs/shell_fe_snap.md, "Run time")'
    ),
    "mpiexec -n 2 .venv/bin/kresling snap --model shell-fe --N 8 --lam 0.8 --L0 30 "
    "--checkpoint run.npz --json": "MPI; the whole FE snap path, minutes",
    "mpiexec -n 2 .venv/bin/kresling snap --model shell-fe --N 8 --lam 0.8 --L0 30 --fine --json": (
        "MPI; about 10 minutes on two ranks"
    ),
    "kresling sweep --N 4,6,8,10 --lam 0.7:0.9:21 --L0 15:60:46 --R 30 --out sweep.csv "
    "[--workers 2]": (
        "3864 designs, minutes, and a synopsis ([...]); the select line runs on an 8-design "
        "sweep of the same command, and docs/sweep.md runs sweeps"
    ),
    "kresling run comparison/scenes/table_N8_lam0.8_L0_30mm.toml --out out/": (
        "the scene includes the FE bend on h = 2 mm meshes, minutes"
    ),
    "kresling report --out report [--quick] [--no-fe]": "a synopsis ([...]); the report, minutes",
    "kresling report --out report --with specimen,fe-snap": "the extended FE studies, long",
}

#: README ``sh`` lines that are run: command -> (commands run before it, check of its output).
README_RUN: dict[str, tuple[tuple[str, ...], Callable[[str, Path], None]]] = {}


def _runs(command: str, before: tuple[str, ...] = ()):
    def register(check: Callable[[str, Path], None]) -> Callable[[str, Path], None]:
        README_RUN[command] = (before, check)
        return check

    return register


def _mm(metres: float) -> float:
    return metres * 1e3


@_runs("kresling design --N 10 --lam 0.9 --L0 15 --R 30 --json")
def _check_design(stdout: str, cwd: Path) -> None:
    from bar_hinge.design import KreslingDesign

    out = json.loads(stdout)
    d = KreslingDesign.from_mm(N=10, R_mm=30, L0_mm=15, lam=0.9)
    deg = math.degrees
    expected = {
        "P_mm": _mm(d.P),
        "V_mm": _mm(d.V),
        "M_mm": _mm(d.M),
        "theta_deg": deg(d.theta),
        "alpha0_deg": deg(d.alpha(0)),
        "alpha1_deg": deg(d.alpha(1)),
        "cell_L0_mm": _mm(d.cell_length(0)),
        "cell_L1_mm": _mm(d.cell_length(1)),
        "module_L0_mm": _mm(d.module_length(0)),
        "module_L1_mm": _mm(d.module_length(1)),
        "facet_angle0_deg": deg(d.facet_polygon_angle(0)),
        "facet_angle1_deg": deg(d.facet_polygon_angle(1)),
        "facet_angle_ratio": d.facet_angle_ratio,
    }
    for key, value in expected.items():
        assert out[key] == pytest.approx(value, rel=1e-12), key
    assert out["P_mm"] == pytest.approx(60 * math.sin(math.pi / 10), rel=1e-12)  # 2 R sin(pi/N)
    # every key says its unit; the dimensionless ones are N, lam and the ratio
    unitless = {"N", "lam", "facet_angle_ratio"}
    assert all(k.endswith(("_mm", "_deg")) for k in out.keys() - unitless), sorted(out)


@_runs("kresling bend --N 8 --lam 0.8 --L0 30 --state 1 --json")
def _check_bend(stdout: str, cwd: Path) -> None:
    from bar_hinge.bend import three_point_bend
    from bar_hinge.design import KreslingDesign

    out = json.loads(stdout)
    r = three_point_bend(KreslingDesign.from_mm(N=8, R_mm=30, L0_mm=30, lam=0.8), 1)
    assert (out["model"], out["state"], out["valid"]) == ("bar-hinge", 1, True)
    assert out["K_B_Nm_per_rad"] == pytest.approx(r.K_B, rel=1e-9)
    assert out["K_B_tangent_Nm_per_rad"] == pytest.approx(r.K_B_tangent, rel=1e-9)
    assert out["K_B_secant_Nm_per_rad"] == pytest.approx(r.K_B_secant, rel=1e-9)
    assert round(out["K_B_Nm_per_rad"], 3) == 2.724  # the Table of docs/bend.md
    assert out["y_mm"][-1] == 5.0
    assert len(out["F_N"]) == len(out["M_Nm"]) == len(out["y_mm"])


@_runs(
    "kresling bend --model shell-fe --linear --N 8 --lam 0.8 --L0 30 --state 1 --h 4 "
    "--strip-width 1 --json"
)
def _check_bend_fe_linear(stdout: str, cwd: Path) -> None:
    out = json.loads(stdout)
    assert (out["model"], out["state"], out["h_mm"], out["strip_width_mm"]) == (
        "shell-fe",
        1,
        4.0,
        1.0,
    )
    # docs/shell_fe.md, "Measured: FE against the bar-hinge tangent": the finest of the three
    # meshes (642888 DOFs) gives 2.0483 N m/rad
    assert out["n_dofs"] == 642888
    assert round(out["K_B_Nm_per_rad"], 4) == 2.0483
    assert out["K_B_secant_Nm_per_rad"] is None  # linear: the tangent only
    assert sum(out["energy_fraction"].values()) == pytest.approx(1.0, abs=1e-9)


@_runs("kresling snap --N 8 --lam 0.8 --L0 30 --json")
def _check_snap(stdout: str, cwd: Path) -> None:
    from bar_hinge.design import KreslingDesign
    from bar_hinge.snap import axial_snap_through

    out = json.loads(stdout)
    r = axial_snap_through(KreslingDesign.from_mm(N=8, R_mm=30, L0_mm=30, lam=0.8))
    assert out["F_snap_N"] == pytest.approx(r.F_snap, rel=1e-9)
    # the snap-through table of docs/bend.md
    assert (round(out["F_snap_N"], 3), round(out["u_snap_mm"], 2)) == (4.342, 11.95)
    assert (round(out["stroke_mm"], 2), round(out["F_min_N"], 3)) == (50.64, -0.106)
    assert (out["bistable"], out["steps"], out["iterations"]) == (True, 40, 168)
    assert len(out["u_mm"]) == len(out["F_N"])
    assert out["u_mm"][-1] == pytest.approx(out["stroke_mm"], abs=1e-9)


@_runs(
    "kresling mesh --N 8 --lam 0.8 --L0 30 --state 1 --modules 2 --strip-width 1 --h 4 "
    "--out m.vtu --json"
)
def _check_mesh(stdout: str, cwd: Path) -> None:
    from bar_hinge.design import KreslingDesign

    out = json.loads(stdout)
    # the keys of docs/meshes.md ("`mesh --json` prints ...")
    stated = {
        "n_vertices",
        "n_triangles",
        "regions",
        "region_kinds",
        "min_angle_deg",
        "mean_min_angle_deg",
        "max_aspect_ratio",
        "min_edge_mm",
        "max_edge_mm",
        "h_mm",
        "h_strip_mm",
        "strip_width_mm",
        "max_strip_width_mm",
        "n_slit_edges",
        "n_junction_edges",
        "length_mm",
        "runtime_s",
    }
    assert stated <= out.keys(), stated - out.keys()
    assert (out["states"], out["h_mm"], out["strip_width_mm"]) == ([1, 1], 4.0, 1.0)
    assert sum(out["regions"].values()) == sum(out["region_kinds"].values()) == out["n_triangles"]
    d = KreslingDesign.from_mm(N=8, R_mm=30, L0_mm=30, lam=0.8)
    assert out["length_mm"] == pytest.approx(2 * _mm(d.module_length(1)), rel=1e-9)
    vtu = (cwd / "m.vtu").read_text()
    assert "written by kresling" in vtu
    assert f'NumberOfPoints="{out["n_vertices"]}"' in vtu


@_runs("kresling pattern --N 8 --lam 0.8 --L0 30 --out cell.svg")
def _check_pattern(stdout: str, cwd: Path) -> None:
    from bar_hinge.design import KreslingDesign

    d = KreslingDesign.from_mm(N=8, R_mm=30, L0_mm=30, lam=0.8)
    assert stdout.startswith("wrote cell.svg")
    assert f"P = {_mm(d.P):.3f} mm, V = {_mm(d.V):.3f} mm, M = {_mm(d.M):.3f} mm" in stdout
    svg = (cwd / "cell.svg").read_text()
    assert "<svg" in svg
    assert "written by kresling" in svg


@_runs("kresling arm --config 101 --dl 8 --json")
def _check_arm(stdout: str, cwd: Path) -> None:
    out = json.loads(stdout)
    assert (out["configuration"], out["dl_mm"], out["n0"]) == ("101", 8.0, 1)
    assert list(out["markers_mm"]) == ["A", "B", "C", "D"]
    # docs/arm.md, "Measured figures": tip (31.44, 0, 249.55) mm, theta = 14.36 deg per joint
    assert [round(x, 2) for x in out["markers_mm"]["D"]] == [31.44, 0.0, 249.55]
    assert [round(t, 2) for t in out["theta_deg"]] == [14.36]


@_runs(
    "kresling select --csv sweep.csv --min-L0 15 --json",
    before=(
        "kresling sweep --N 4,8 --lam 0.7,0.9 --L0 15,60 --R 30 --out sweep.csv "
        "--workers 1 --no-progress",
    ),
)
def _check_select(stdout: str, cwd: Path) -> None:
    from comparison.studies.sweep import read_sweep

    out = json.loads(stdout)
    _, rows = read_sweep(cwd / "sweep.csv")
    largest = max((r for r in rows if r["L0_mm"] >= 15), key=lambda r: r["stiffness_ratio"])
    best = out["best"]
    assert (best["N"], best["lam"], best["L0_mm"]) == (
        largest["N"],
        largest["lam"],
        largest["L0_mm"],
    )
    assert best["stiffness_ratio"] == pytest.approx(largest["stiffness_ratio"], rel=1e-12)
    assert out["constraints"]["min_L0_mm"] == 15.0
    assert out["rows"] == 8


def _readme_sh_lines() -> list[tuple[int, str]]:
    """The command lines of the README's ``sh`` blocks: (line number, command), comments off."""
    text = (ROOT / "README.md").read_text()
    lines = []
    for match in _FENCE.finditer(text):
        if match.group(1) != "sh":
            continue
        first = text[: match.start(2)].count("\n") + 1
        pending, start = "", 0
        for i, raw in enumerate(match.group(2).splitlines()):
            command = _COMMENT.sub("", raw).strip()
            if not pending:
                start = first + i
            if command.endswith("\\"):
                pending += command[:-1].strip() + " "
                continue
            command, pending = (pending + command).strip(), ""
            if command:
                lines.append((start, command))
    return lines


def test_every_readme_sh_line_is_run_or_listed():
    commands = [command for _, command in _readme_sh_lines()]
    assert len(commands) >= 20
    neither = [c for c in commands if c not in README_RUN and c not in README_NOT_RUN]
    assert not neither, f"README sh lines neither run nor listed in README_NOT_RUN: {neither}"
    assert not README_RUN.keys() & README_NOT_RUN.keys()
    stale = (README_RUN.keys() | README_NOT_RUN.keys()) - set(commands)
    assert not stale, f"entries that are no README sh line: {sorted(stale)}"


def _readme_run_params() -> list:
    return [
        pytest.param(
            command,
            marks=[pytest.mark.fe] if _NEEDS_FE.search(command) else [],
            id=f"README.md:{line}:{' '.join(command.split()[:2])}",
        )
        for line, command in _readme_sh_lines()
        if command in README_RUN
    ]


def _run_command(command: str, cwd: Path) -> subprocess.CompletedProcess:
    argv = shlex.split(command)
    if argv[0] == "kresling":
        argv[0] = str(Path(sys.executable).parent / "kresling")
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    result = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"{command}\n--- stderr:\n{result.stderr}"
    return result


@pytest.mark.parametrize("command", _readme_run_params())
def test_readme_sh_line(command, tmp_path):
    before, check = README_RUN[command]
    for setup in before:
        _run_command(setup, tmp_path)
    check(_run_command(command, tmp_path).stdout, tmp_path)
