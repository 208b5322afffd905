"""The stored study data (:mod:`comparison.data`): every shipped file passes its schema
(:mod:`comparison.data.schema`), is package data of an installed ``comparison``, and a
damaged copy (a missing key, a wrong type, a NaN, arrays of unequal length) is refused by
the readers with a one-line ``ValueError`` naming the file; the report then fails that item
alone and lists it."""

from __future__ import annotations

import ast
import fnmatch
import json
import math
import re
import tomllib
from pathlib import Path

import pytest

from comparison.data import DATA_DIR, NL_STUDY_DIR, SNAP_PATHS_DIR
from comparison.data.schema import (
    check_snap_path,
    check_study_record,
    load_snap_path,
    load_study_records,
)
from comparison.studies import fe_snap_paths, nl_mesh_study

ROOT = Path(__file__).resolve().parents[2]
SNAP_FILES = sorted(SNAP_PATHS_DIR.glob("*.json"))
STUDY_FILES = sorted(NL_STUDY_DIR.glob("*.jsonl"))
#: The shipped files the damages below start from.
SNAP_FILE = SNAP_PATHS_DIR / "N8_lam0.8_L0_30mm_h48g.json"
STUDY_FILE = NL_STUDY_DIR / "15_rerun_d0.jsonl"  # two lines: sequences with sizes, nl1


def test_the_readers_read_the_data_package():
    assert fe_snap_paths.STORE_DIR == SNAP_PATHS_DIR == DATA_DIR / "kresling_snap"
    assert nl_mesh_study.STUDY_DIR == NL_STUDY_DIR == DATA_DIR / "kresling_nl_study"
    assert DATA_DIR == ROOT / "comparison" / "data"
    assert len(SNAP_FILES) == 7
    assert len(STUDY_FILES) == 21


def _benchmark_references(source: str, name: str = "<test>") -> list[str]:
    """Where the test source ``source`` imports a benchmark script, names a script file
    (``bench_*.py``), or builds a path into ``benchmarks/`` (the directory as an operand of
    ``/`` or an argument of a call): how a test would load a script."""
    tree = ast.parse(source, name)
    into = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
            into |= {id(node.left), id(node.right)}
        elif isinstance(node, ast.Call):
            into |= {id(a) for a in node.args}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] + [getattr(node, "module", None) or ""]
            found += [f"{node.lineno}: import {n}" for n in names if n.startswith("bench")]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            script = re.fullmatch(r"(.*/)?bench_\w+\.py", node.value)
            folder = id(node) in into and re.match(r"(\./)?benchmarks(/|$)", node.value)
            if script or folder:
                found.append(f"{node.lineno}: {node.value!r}")
    return found


def test_no_test_loads_a_benchmark_script():
    """Tests import library code, never benchmark scripts (what a test needs of a script
    lives in the library: ``comparison.extrapolation``, ``comparison.studies``)."""
    found = {
        str(p.relative_to(ROOT)): refs
        for p in sorted((ROOT / "tests").rglob("*.py"))
        if (refs := _benchmark_references(p.read_text(), str(p)))
    }
    assert found == {}
    # the checker finds the loader this replaced, and imports of a script
    loader = (
        '"""Loads benchmarks/bench_shell_snap.py."""\n'  # a docstring: not a reference
        'BENCH = pathlib.Path(__file__).parents[2] / "benchmarks" / "bench_nl.py"\n'
        'spec = spec_from_file_location("b", Path("benchmarks/x.py"))\n'
        "import bench_shell_snap\n"
        "from bench_shell_kresling_nl import estimate\n"
        'LINTED = ("benchmarks", "tests")\n'  # a name in a list: not a reference
    )
    assert len(_benchmark_references(loader)) == 5


def test_every_stored_file_is_package_data():
    """An installed (non-editable) ``comparison`` carries every stored file: each matches
    a glob of ``[tool.setuptools.package-data] comparison``."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = config["tool"]["setuptools"]["package-data"]["comparison"]
    stored = [p for p in DATA_DIR.rglob("*") if p.is_file() and p.suffix in (".json", ".jsonl")]
    assert len(stored) == len(SNAP_FILES) + len(STUDY_FILES)
    for path in stored:
        name = path.relative_to(ROOT / "comparison").as_posix()
        assert any(fnmatch.fnmatchcase(name, g) for g in globs), name


@pytest.mark.parametrize("path", SNAP_FILES, ids=lambda p: p.name)
def test_every_shipped_snap_path_passes_the_schema(path):
    payload = load_snap_path(path)
    assert payload["design"]["N"] == int(path.name[1 : path.name.index("_")])


@pytest.mark.parametrize("path", STUDY_FILES, ids=lambda p: p.name)
def test_every_shipped_study_file_passes_the_schema(path):
    records = load_study_records(path)
    assert records
    assert len(records) == sum(1 for line in path.read_text().splitlines() if line)


def _set(d: dict, where: tuple, value) -> None:
    for key in where[:-1]:
        d = d[key]
    d[where[-1]] = value


def _snap_damage(kind: str) -> tuple[dict, str]:
    """A damaged copy of :data:`SNAP_FILE` and (a regular expression of) what the refusal
    says."""
    d = json.loads(SNAP_FILE.read_text())
    if kind == "missing key":
        del d["F_N"]
        return d, r"missing key F_N$"
    if kind == "missing nested key":
        del d["design"]["L0_mm"]
        return d, r"missing key design\.L0_mm$"
    if kind == "wrong type":
        d["n_dofs"] = str(d["n_dofs"])
        return d, r"n_dofs must be an integer, got '32361' \(str\)$"
    if kind == "bool for an integer":
        d["negative_pivots"][5] = True
        return d, r"negative_pivots\[5\] must be an integer, got True \(bool\)$"
    if kind == "float for an integer":
        d["design"]["N"] = 8.0
        return d, r"design\.N must be an integer, got 8\.0 \(float\)$"
    if kind == "NaN":
        d["u_mm"][3] = math.nan
        return d, r"u_mm\[3\] must be a finite number, got nan \(float\)$"
    if kind == "infinity":
        d["F_snap_N"] = math.inf
        return d, r"F_snap_N must be a finite number, got inf \(float\)$"
    if kind == "null where a value is needed":
        d["h_mm"] = None
        return d, r"h_mm must be a number, got None \(NoneType\)$"
    if kind == "unequal lengths":
        d["F_N"].pop()
        return d, r"arrays of unequal length: u_mm 93, F_N 92, negative_pivots 93 entries$"
    if kind == "energy states":
        d["energy"]["values_J"].pop()
        return d, r"arrays of unequal length: u_mm 93, energy\.values_J 92 entries$"
    if kind == "unknown drilling length":
        d["drilling_length"] = "width"
        return d, r'drilling_length must be one of "diameter", "height", got \'width\''
    if kind == "another design than the name":
        d["design"]["lam"] = 0.9
        return d, r"the file name must be N8_lam0\.9_L0_30mm_<mesh>\.json"
    raise AssertionError(kind)


SNAP_DAMAGES = [
    "missing key",
    "missing nested key",
    "wrong type",
    "bool for an integer",
    "float for an integer",
    "NaN",
    "infinity",
    "null where a value is needed",
    "unequal lengths",
    "energy states",
    "unknown drilling length",
    "another design than the name",
]


def _refused(read, source: str, what: str) -> None:
    """``read()`` refuses with one line: ``source`` (the file), then what is wrong."""
    with pytest.raises(ValueError, match=rf"^{re.escape(source)}: ") as excinfo:
        read()
    assert "\n" not in str(excinfo.value)
    assert excinfo.match(what)


@pytest.mark.parametrize("kind", SNAP_DAMAGES)
def test_a_damaged_snap_path_is_refused_naming_the_file(kind, tmp_path):
    damaged, what = _snap_damage(kind)
    path = tmp_path / SNAP_FILE.name
    path.write_text(json.dumps(damaged))  # NaN and inf as JSON's NaN, Infinity
    _refused(lambda: fe_snap_paths.stored_paths(tmp_path), str(path), what)


def test_a_snap_path_that_is_not_json_is_refused(tmp_path):
    path = tmp_path / SNAP_FILE.name
    path.write_text(SNAP_FILE.read_text()[:1000])  # cut short
    _refused(lambda: load_snap_path(path), str(path), r"not JSON: ")
    path.write_text("[1, 2]")
    _refused(lambda: load_snap_path(path), str(path), r"the file must be an object, got \[1, 2\]")


def _study_damage(kind: str) -> tuple[dict, str]:
    """A damaged copy of the second line of :data:`STUDY_FILE` and (a regular expression
    of) what the refusal says."""
    d = json.loads(STUDY_FILE.read_text().splitlines()[1])
    if kind == "missing key":
        del d["state"]
        return d, r"missing key state$"
    if kind == "missing nested key":
        del d["nl1"]["K_B_tangent"]
        return d, r"missing key nl1\.K_B_tangent$"
    if kind == "one sequence only":
        del d["across"], d["across_counts"]
        return d, r"missing key across \(a line with along has both sequences\)$"
    if kind == "nothing to read":
        for key in ("along", "across", "along_levels", "across_counts", "nl1"):
            del d[key]
        return d, r"the line has no mesh sequence \(along, across\) and no nonlinear run$"
    if kind == "wrong type":
        d["state"] = "0"
        return d, r"state must be one of 0, 1, got '0' \(str\)$"
    if kind == "float for an integer":
        d["along"][1][1] = 357174.0
        return d, r"along\[1\]\[1\] must be an integer, got 357174\.0 \(float\)$"
    if kind == "NaN":
        d["across"][2][0] = math.nan
        return d, r"across\[2\]\[0\] must be a finite number, got nan \(float\)$"
    if kind == "not positive":
        d["nl1"]["K_B"] = 0.0
        return d, r"nl1\.K_B must be a positive number, got 0\.0 \(float\)$"
    if kind == "unequal lengths":
        d["along_levels"].pop()
        return d, r"arrays of unequal length: along 3, along_levels 2 entries$"
    if kind == "unequal nested lengths":
        d["nl1"]["angle_rad"].pop()
        return d, r"arrays of unequal length: nl1\.moment_Nm 5, nl1\.angle_rad 4 entries$"
    if kind == "unequal default lengths":
        del d["across_counts"]
        d["across"].pop()
        return d, r"across must have 4 entries \(the counts \[1, 2, 4, 8\] of a line without"
    if kind == "too few meshes":
        d["along"] = d["along"][:2]
        d["along_levels"] = d["along_levels"][:2]
        return d, r"along must have at least 3 entries, has 2$"
    raise AssertionError(kind)


STUDY_DAMAGES = [
    "missing key",
    "missing nested key",
    "one sequence only",
    "nothing to read",
    "wrong type",
    "float for an integer",
    "NaN",
    "not positive",
    "unequal lengths",
    "unequal nested lengths",
    "unequal default lengths",
    "too few meshes",
]


@pytest.mark.parametrize("kind", STUDY_DAMAGES)
def test_a_damaged_study_line_is_refused_naming_the_file_and_line(kind, tmp_path):
    damaged, what = _study_damage(kind)
    lines = STUDY_FILE.read_text().splitlines()
    path = tmp_path / STUDY_FILE.name
    path.write_text("\n".join([lines[0], json.dumps(damaged)]) + "\n")
    _refused(lambda: nl_mesh_study.stored_study(tmp_path), f"{path}:2", what)
    _refused(lambda: nl_mesh_study.read_study([path]), f"{path}:2", what)


def test_a_study_line_that_is_not_json_is_refused(tmp_path):
    path = tmp_path / "bad.jsonl"
    path.write_text('not a record\n{"design": [8, 0.8, 30.0], "state": 1,\n')
    _refused(lambda: load_study_records(path), f"{path}:2", r"not JSON: ")


def test_the_checks_take_a_payload_too():
    """The writers check what they store (``bench_shell_snap.py``, ``bench_shell_kresling_nl
    .py --store``) with the same checks."""
    check_snap_path(json.loads(SNAP_FILE.read_text()), "new path")
    with pytest.raises(ValueError, match=r"^new path: missing key F_N$"):
        check_snap_path(_snap_damage("missing key")[0], "new path")
    check_study_record(json.loads(STUDY_FILE.read_text().splitlines()[0]), "new line")
    with pytest.raises(ValueError, match=r"^new line: missing key state$"):
        check_study_record(_study_damage("missing key")[0], "new line")


# ---------------------------------------------------------------------------------------
# The report fails the item that reads a damaged file, and only that


def _damaged_store(tmp_path: Path) -> Path:
    for src in SNAP_FILES:
        (tmp_path / src.name).write_text(src.read_text())
    bad = tmp_path / SNAP_FILE.name
    bad.write_text(json.dumps(_snap_damage("NaN")[0]))
    return bad


def test_the_snap_section_fails_the_stored_paths_item_alone(tmp_path, monkeypatch):
    from comparison import figures
    from comparison._cache import ResultCache
    from comparison.report import ReportConfig
    from comparison.report.build import failed_items
    from comparison.report.context import Context
    from comparison.report.sections import snap

    store = tmp_path / "store"
    store.mkdir()
    bad = _damaged_store(store)
    monkeypatch.setattr(fe_snap_paths, "STORE_DIR", store)
    bar_hinge = [
        {"N": N, "lam": lam, "L0_mm": L0, "stroke_mm": 20.0, "F_snap_N": 1.0, "u_snap_mm": 5.0,
         "F_min_N": -0.1, "bistable": True, "u_state0_mm": 18.0, "u_mm": [0.0, 20.0],
         "F_N": [0.0, 0.5], "runtime_s": 0.1}
        for N, lam, L0 in snap.DESIGNS
    ]  # fmt: skip
    monkeypatch.setattr(snap, "_bar_hinge", lambda: bar_hinge)
    monkeypatch.setattr(snap, "_fe_payload", lambda *a: pytest.fail("no FE run without a path"))
    monkeypatch.setattr(figures, "fe_snap_figure", lambda panels, path: "figure.png")
    ctx = Context(cfg=ReportConfig(fe=True), cache=ResultCache(None), step=lambda label: None,
                  out=tmp_path, cache_dir=None)  # fmt: skip
    sec = snap.build(ctx)
    assert len(sec.failures) == 1
    failure = sec.failures[0]
    assert failure["item"] == snap.STORED_ITEM
    assert failure["reason"].startswith(f"ValueError: {bad}: u_mm[3] must be a finite number")
    assert failed_items([sec]) == [{"section": snap.KEY, "title": snap.TITLE, **failure}]
    # the bar-hinge part is shown; no stored path is, and the check table says why
    models = [r["model"] for r in sec.tables["snap_summary"]]
    assert models == ["bar-hinge"] * len(snap.DESIGNS)
    assert {r["stored FE path"] for r in sec.tables["snap_fe_checks"]} == {
        "not read: a stored file failed its check"
    }


def test_the_table_fails_the_stored_study_item_alone(tmp_path, monkeypatch):
    from comparison.report.sections import table

    rows, html = table._converged({}, failures := [])
    assert failures == []
    assert len(rows) == 8  # the stored study is read; no coarse runs to check it against
    assert "not shown: no coarse-mesh run" in html
    lines = STUDY_FILE.read_text().splitlines()
    bad = tmp_path / STUDY_FILE.name
    bad.write_text("\n".join([lines[0], json.dumps(_study_damage("NaN")[0])]) + "\n")
    monkeypatch.setattr(nl_mesh_study, "STUDY_DIR", tmp_path)
    rows, html = table._converged({}, failures)
    assert rows == []
    assert len(failures) == 1
    assert failures[0]["item"] == table.STUDY_ITEM
    why = failures[0]["reason"]
    assert why.startswith(f"ValueError: {bad}:2: across[2][0] must be a finite number")
    assert "Not shown: ValueError: " in html
    assert "<table>" not in html
