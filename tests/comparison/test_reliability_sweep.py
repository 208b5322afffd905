"""Reliability of ``kresling sweep`` / ``kresling select`` against hostile input.

A table of bad invocations, each calling ``comparison.cli.main`` in this process: every one
must end with the expected exit status, exactly one line on stderr naming the parameter, no
traceback, and no output file.  Then the trust-no-row rules of select and of a resumed sweep,
the lock and writes through symbolic links, strict JSON, and (in subprocesses) the worker
processes when the sweep's main process is terminated, killed or interrupted.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from comparison.cli import main
from comparison.studies.select import select_design
from comparison.studies.sweep import (
    COLUMNS,
    SweepCellError,
    SweepConfigError,
    evaluate_design,
    grid_points,
    parse_values,
    read_sweep,
    row_problem,
    run_sweep,
)
from comparison.studies.sweep.storage import parse_value

GRID = ["--N", "4", "--lam", "0.8", "--L0", "30"]
SMALL = [(4, 0.8, 30.0), (6, 0.8, 30.0)]


def _strip(rows):
    return [{k: v for k, v in r.items() if k != "runtime_s"} for r in rows]


@pytest.fixture(scope="module")
def small_csv(tmp_path_factory):
    """A finished two-design sweep file (N = 4, 6 at lam = 0.8, L0 = 30 mm)."""
    path = tmp_path_factory.mktemp("small") / "small.csv"
    result = run_sweep(SMALL, path, workers=1, progress=False)
    assert [r["status"] for r in result.rows] == ["ok", "ok"]
    return path


def _one_line(capsys, status: int, argv: list[str], words: tuple[str, ...]) -> str:
    assert main(argv) == status, argv
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


# --------------------------------------------------------- class 1: bounded work, grid values
BIG_LIST = ",".join(["30"] * 10_001)
BAD_GRID = [
    # sizes, checked before any allocation
    (["--lam", "0.7:0.9:100000000"], ("--lam", "10000")),
    (["--L0", "15:60:10001"], ("--L0", "10000")),
    (["--L0", BIG_LIST], ("--L0", "10000")),
    (["--L0", "15:60:6000,15:60:6000"], ("--L0", "10000")),
    (["--N", "3:64:62", "--lam", "0.6:0.9:100", "--L0", "15:60:100"], ("designs", "200000")),
    (["--bend-steps", "10001"], ("--bend-steps", "10000")),
    (["--snap-steps", "1000000"], ("--snap-steps", "10000")),
    (["--bend-steps", "1"], ("--bend-steps",)),
    (["--snap-steps", "3"], ("--snap-steps",)),
    (["--workers", "0"], ("--workers",)),
    (["--workers", "-1"], ("--workers",)),
    (["--workers", "100000"], ("--workers", "128")),
    (["--workers", "x"], ("--workers",)),
    (["--bend-steps", "2.5"], ("--bend-steps",)),
    # N
    (["--N", "2"], ("--N", "[3, 64]")),
    (["--N", "65"], ("--N", "[3, 64]")),
    (["--N", "1e30"], ("--N", "[3, 64]")),
    (["--N", "4.5"], ("--N", "integers")),
    (["--N", "abc"], ("--N",)),
    (["--N", "nan"], ("--N", "finite")),
    # lam
    (["--lam", "1.5"], ("--lam", "(0, 1)")),
    (["--lam", "1"], ("--lam", "(0, 1)")),
    (["--lam", "0"], ("--lam", "(0, 1)")),
    (["--lam", "-0.7"], ("--lam", "(0, 1)")),
    (["--lam", "nan"], ("--lam", "finite")),
    (["--lam", "inf"], ("--lam", "finite")),
    (["--lam", "x"], ("--lam",)),
    # L0
    (["--L0", "1e300"], ("--L0", "10000")),
    (["--L0", "-5"], ("--L0", "[0, 10000]")),
    (["--L0", "nan"], ("--L0", "finite")),
    (["--L0=-inf"], ("--L0", "finite")),
    (["--L0=-1e308:1e308:3"], ("--L0", "finite")),  # linspace overflows
    # R and the bend deflection
    (["--R", "1e300"], ("--R", "[0.1, 10000]")),
    (["--R", "1e-300"], ("--R", "[0.1, 10000]")),
    (["--R", "nan"], ("--R",)),
    (["--R", "inf"], ("--R",)),
    (["--R", "-3"], ("--R",)),
    (["--R", "0"], ("--R",)),
    (["--R", "x"], ("--R",)),
    (["--y-max", "1e300"], ("--y-max",)),
    (["--y-max", "nan"], ("--y-max",)),
    (["--y-max", "0"], ("--y-max",)),
    (["--kf", "nan"], ("--kf", "N/rad")),
    (["--kf", "-1"], ("--kf", "N/rad")),
    # empty lists, reversed ranges, counts
    (["--N", ""], ("--N", "empty")),
    (["--lam", ","], ("--lam", "empty")),
    (["--L0", "15,,30"], ("--L0", "empty")),
    (["--L0", " "], ("--L0", "empty")),
    (["--lam", "0.9:0.7:3"], ("--lam", "downwards")),
    (["--L0", "60:15:4"], ("--L0", "downwards")),
    (["--lam", "0.7:0.9:0"], ("--lam", "count")),
    (["--lam", "0.7:0.9:-3"], ("--lam", "count")),
    (["--lam", "0.7:0.9:2.5"], ("--lam", "count")),
    (["--lam", "0.7:0.9:1e3"], ("--lam", "count")),
    (["--lam", "0.7:0.9"], ("--lam",)),
    (["--lam", "0.7:0.8:0.9:3"], ("--lam",)),
]


@pytest.mark.parametrize(("args", "words"), BAD_GRID, ids=[str(i) for i in range(len(BAD_GRID))])
def test_bad_grid_is_one_line_exit_2(tmp_path, capsys, args, words):
    out = tmp_path / "x.csv"
    argv = ["sweep", *GRID, "--out", str(out), "--workers", "1", "--no-progress", *args]
    _one_line(capsys, 2, argv, words)
    assert not out.exists()
    assert not list(tmp_path.iterdir())


def test_huge_axis_fails_before_allocating():
    # the count is refused on its own: nothing of size 10^12 is built (it would not fit)
    with pytest.raises(ValueError, match="at most 10000 per axis"):
        parse_values("0.7:0.9:1000000000000", "--lam")
    with pytest.raises(ValueError, match="sweep_designs"):
        grid_points(range(100), [0.8] * 100, [30.0] * 100)
    assert parse_values("15:60:10000", "--L0")[-1] == 60.0  # the limit itself is accepted


def test_select_checks_the_grid_too(capsys):
    _one_line(
        capsys,
        2,
        [
            "select",
            "--N",
            "4",
            "--lam",
            "0.7:0.9:100000000",
            "--L0",
            "30",
            "--workers",
            "1",
            "--no-progress",
        ],
        ("--lam",),
    )
    _one_line(capsys, 2, ["select", *GRID, "--workers", "100000", "--no-progress"], ("--workers",))


# --------------------------------------------------------------- class 2: output paths
def _output_cases(tmp: Path) -> list[tuple[list[str], tuple[str, ...]]]:
    (tmp / "afile").write_text("x")
    (tmp / "adir").mkdir()
    (tmp / "dangling.csv").symlink_to(tmp / "nowhere" / "target.csv")
    (tmp / "linkdir.csv").symlink_to(tmp / "adir")
    (tmp / "loop_a.csv").symlink_to(tmp / "loop_b.csv")
    (tmp / "loop_b.csv").symlink_to(tmp / "loop_a.csv")
    os.mkfifo(tmp / "fifo.csv")  # opening it for writing would block for ever
    cases = [
        (["--out", str(tmp / "fifo.csv")], ("--out", "not a regular file")),
        (["--out", str(tmp / "loop_a.csv")], ("--out", "symbolic links")),
        (["--out", "/proc/kresling-test.csv"], ("--out", "/proc")),
        (["--out", str(tmp / "afile" / "x.csv")], ("--out", "is a file")),
        (["--out", str(tmp / "nope" / "x.csv")], ("--out", "does not exist")),
        (["--out", str(tmp / "adir")], ("--out", "directory")),
        (["--out", str(tmp / "linkdir.csv")], ("--out", "directory")),
        (["--out", ""], ("--out", "empty")),
        (["--out", str(tmp / "dangling.csv")], ("--out (link target)", "does not exist")),
        (["--out", str(tmp / "ok.csv"), "--plot", str(tmp / "afile")], ("--plot", "file")),
        (
            ["--out", str(tmp / "ok.csv"), "--plot", str(tmp / "nope" / "figs")],
            ("--plot", "does not exist"),
        ),
        (
            ["--out", str(tmp / "ok.csv"), "--plot", str(tmp / "afile" / "figs")],
            ("--plot", "is a file"),
        ),
        (["--out", str(tmp / "ok.csv"), "--plot", "/proc/kresling-figs"], ("--plot", "/proc")),
        (["--out", str(tmp / "ok.csv"), "--plot", ""], ("--plot", "empty")),
    ]
    if os.geteuid() != 0:  # permission bits stop only non-root users
        ro = tmp / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        cases.append((["--out", str(ro / "x.csv")], ("--out", "not writable")))
    return cases


def test_bad_output_paths_are_refused_before_any_work(tmp_path, capsys):
    from comparison.cli import build_parser
    from comparison.commands._sweep_run import execute

    calls = []

    def counting(point, config):
        calls.append(point)
        return evaluate_design(point, config)

    cases = _output_cases(tmp_path)
    for args, words in cases:
        argv = ["sweep", *GRID, "--workers", "1", "--no-progress", *args]
        _one_line(capsys, 2, argv, words)
        parsed = build_parser().parse_args(argv)
        with pytest.raises(ValueError, match=words[-1]):
            execute(parsed, parsed.out, evaluate=counting)
    assert calls == []
    assert not (tmp_path / "ok.csv").exists()
    good = build_parser().parse_args(
        ["sweep", *GRID, "--workers", "1", "--no-progress", "--out", str(tmp_path / "good.csv")]
    )
    assert execute(good, good.out, evaluate=counting).computed == 1
    assert len(calls) == 1
    assert not (tmp_path / "nowhere").exists()
    assert len(cases) >= 14


def test_select_bad_csv_and_out(tmp_path, capsys, small_csv):
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "empty.csv").write_text("")
    (tmp_path / "binary.csv").write_bytes(b"\xff\xfe\x00garbage")
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    cases = [
        (["--csv", str(tmp_path / "missing.csv")], ("--csv", "no such file")),
        (["--csv", str(tmp_path)], ("--csv", "directory")),
        (["--csv", str(tmp_path / "fifo")], ("--csv", "not a regular file")),
        (["--csv", "/dev/null"], ("--csv", "not a regular file")),
        (["--csv", ""], ("--csv", "empty")),
        (["--csv", str(tmp_path / "empty.csv")], ("not a kresling sweep file",)),
        (["--csv", str(tmp_path / "binary.csv")], ("not a text file",)),
        (["--csv", str(tmp_path / "other.csv")], ("not a kresling sweep file",)),
        (["--csv", str(small_csv), "--out", str(tmp_path / "x.csv")], ("--out", "--csv")),
        ([*GRID, "--out", str(tmp_path)], ("--out", "directory")),
        ([*GRID, "--out", str(tmp_path / "nope" / "x.csv")], ("--out", "does not exist")),
        ([*GRID, "--out", "/proc/kresling.csv"], ("--out", "/proc")),
    ]
    if os.geteuid() != 0:
        unreadable = tmp_path / "unreadable.csv"
        unreadable.write_text(small_csv.read_text())
        unreadable.chmod(0)
        cases.append((["--csv", str(unreadable)], ("--csv", "permission denied")))
    for args, words in cases:
        _one_line(capsys, 2, ["select", "--workers", "1", "--no-progress", *args], words)


# ---------------------------------------------------------------- class 3: symbolic links
def test_symlinked_csv_stays_a_link_and_is_written_through(tmp_path, small_csv):
    target_dir = tmp_path / "data"
    target_dir.mkdir()
    target = target_dir / "real.csv"
    target.write_text(small_csv.read_text())
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    result = run_sweep([*SMALL, (8, 0.8, 30.0)], link, workers=1, progress=False)
    assert (result.computed, result.skipped) == (1, 2)
    assert link.is_symlink()
    assert os.readlink(link) == str(target)
    rows = read_sweep(target)[1]
    assert [r["N"] for r in rows] == [4, 6, 8]
    assert not (target_dir / "real.csv.lock").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data", "link.csv"]
    assert (
        main(
            [
                "sweep",
                "--N",
                "4,6,8,10",
                "--lam",
                "0.8",
                "--L0",
                "30",
                "--out",
                str(link),
                "--workers",
                "1",
                "--no-progress",
            ]
        )
        == 0
    )
    assert link.is_symlink()
    assert len(read_sweep(target)[1]) == 4


def test_lock_holds_through_symlinks(tmp_path, capsys):
    import fcntl

    target = tmp_path / "real.csv"
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    chain = tmp_path / "chain.csv"
    chain.symlink_to(link)
    with open(tmp_path / "real.csv.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # a sweep writing the target
        for out in (link, chain):
            with pytest.raises(SweepConfigError, match="being written by another sweep"):
                run_sweep(SMALL[:1], out, workers=1, progress=False)
            _one_line(
                capsys,
                2,
                ["sweep", *GRID, "--out", str(out), "--workers", "1", "--no-progress"],
                ("being written by another sweep",),
            )
    assert not target.exists()
    assert link.is_symlink()


# -------------------------------------------------------------- class 4: all designs invalid
@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--N", "4", "--lam", "0.5", "--L0", "30"], ("1 of 1", "lam = 0.5")),
        (["--N", "4,6", "--lam", "0.3:0.5:3", "--L0", "15,30"], ("12 of 12", "DesignError")),
    ],
)
def test_sweep_of_only_invalid_designs_exits_2(tmp_path, capsys, args, words):
    out = tmp_path / "bad.csv"
    line = _one_line(
        capsys,
        2,
        ["sweep", *args, "--out", str(out), "--workers", "1", "--no-progress"],
        ("every design of the sweep failed", *words),
    )
    assert "first error at N=4" in line
    assert all(r["status"] == "error" for r in read_sweep(out)[1])  # kept: errors are results


def test_sweep_with_some_invalid_designs_still_succeeds(tmp_path, capsys):
    argv = [
        "sweep",
        "--N",
        "4",
        "--lam",
        "0.5,0.8",
        "--L0",
        "30",
        "--out",
        str(tmp_path / "s.csv"),
        "--workers",
        "1",
        "--no-progress",
    ]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert "1 ok, 1 errors" in captured.out
    assert len(captured.err.strip().splitlines()) == 1


# ----------------------------------------------------------------- class 6: trust no row
def _rewrite(path: Path, edit) -> None:
    """Apply ``edit(cells) -> cells`` to every data row of a sweep file."""
    lines = path.read_text().splitlines()
    out = lines[:2]
    for line in lines[2:]:
        cells = dict(zip(COLUMNS, line.split(","), strict=True))
        out.append(",".join(edit(cells)[c] for c in COLUMNS))
    path.write_text("\n".join(out) + "\n")


def _edited(tmp_path, small_csv, name, **cells_for_N6):
    path = tmp_path / name
    path.write_text(small_csv.read_text())

    def edit(cells):
        return {**cells, **cells_for_N6} if cells["N"] == "6" else cells

    _rewrite(path, edit)
    return path


@pytest.mark.parametrize(
    "cells",
    [
        {"stiffness_ratio": "nan"},
        {"stiffness_ratio": "inf"},
        {"stiffness_ratio": "-inf"},
        {"stiffness_ratio": ""},
        {"K_B0_Nm_per_rad": "nan"},
        {"F_snap_N": "inf"},
        {"stiffness_ratio": "-3.0"},
        {"status": "maybe"},
        {"status": "OK"},
        {"lam": "nan"},
        {"stiffness_ratio": "1e400"},
        {"status": "error"},
        {"lam": "5.0"},
        {"N": "2"},
        {"R_mm": "0.0"},
        {"L0_mm": "-1.0"},
        {"bistable": ""},
    ],
)
def test_select_skips_untrusted_rows(tmp_path, capsys, small_csv, cells):
    # the N = 6 row has the larger ratio; damaged, it must never be the choice
    assert select_design(read_sweep(small_csv)[1]).best["N"] == 6
    path = _edited(tmp_path, small_csv, "edited.csv", **cells)
    assert main(["select", "--csv", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["best"]["N"] == 4
    assert math.isfinite(out["best"]["stiffness_ratio"])
    assert out["valid_rows"] == 1
    assert out["untrusted_rows"] == (0 if cells == {"status": "error"} else 1)


def test_select_never_picks_nan_when_every_row_is_damaged(tmp_path, capsys, small_csv):
    path = tmp_path / "all_nan.csv"
    path.write_text(small_csv.read_text())
    _rewrite(path, lambda c: {**c, "stiffness_ratio": "nan"})
    _one_line(
        capsys,
        2,
        ["select", "--csv", str(path)],
        ("no successful design", "2 untrusted", "stiffness_ratio"),
    )


def test_select_refuses_duplicated_designs(tmp_path, capsys, small_csv):
    path = tmp_path / "dup.csv"
    lines = small_csv.read_text().splitlines(keepends=True)
    path.write_text("".join([*lines, lines[2]]))
    _one_line(
        capsys,
        2,
        ["select", "--csv", str(path)],
        ("N=4, lam=0.8, L0=30 mm appears twice", "rows 1 and 3"),
    )


@pytest.mark.parametrize(
    ("column", "cell", "kind"),
    [
        ("K_B1_Nm_per_rad", "abc", "a number"),
        ("bistable", "yes", "true or false"),
        ("N", "4.5", "an integer"),
        ("iterations", "many", "an integer"),
        ("snap_limit_point", "1", "true or false"),
    ],
)
def test_corrupt_cell_names_file_line_and_column(tmp_path, capsys, small_csv, column, cell, kind):
    path = _edited(tmp_path, small_csv, "corrupt.csv", **{column: cell})
    with pytest.raises(SweepCellError, match=f"line 4, column {column}: cannot read"):
        read_sweep(path)
    line = _one_line(
        capsys, 2, ["select", "--csv", str(path)], (str(path), "line 4", f"column {column}", kind)
    )
    assert line.startswith("kresling: error: ")


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("NUL\x00byte", ("line 5", "1 cells, expected 21")),
        ("4,0.8,30.0", ("line 5", "3 cells, expected 21")),
        ("x" * 200_000, ("line 5", "unreadable CSV", "field limit")),
    ],
)
def test_unreadable_csv_line_is_one_line(tmp_path, capsys, small_csv, text, words):
    path = tmp_path / "bad.csv"
    path.write_text(small_csv.read_text() + text + "\n")
    _one_line(capsys, 2, ["select", "--csv", str(path)], (str(path), *words))


@pytest.mark.parametrize(
    ("header", "words"),
    [
        ("# kresling-sweep [1, 2]", ("line 1", "not a JSON object")),
        ("# kresling-sweep {", ("unreadable sweep header",)),
        ('# kresling-sweep {"format": "kresling-sweep/999"}', ("sweep format",)),
    ],
)
def test_bad_header_is_one_line(tmp_path, capsys, small_csv, header, words):
    path = tmp_path / "hdr.csv"
    path.write_text(header + "\n" + small_csv.read_text().split("\n", 1)[1])
    _one_line(capsys, 2, ["select", "--csv", str(path)], words)
    _one_line(
        capsys, 2, ["sweep", *GRID, "--out", str(path), "--workers", "1", "--no-progress"], words
    )


@pytest.mark.parametrize(
    "cells",
    [
        {"stiffness_ratio": "nan"},
        {"status": "unknown"},
        {"bistable": "maybe"},
        {"K_B1_Nm_per_rad": "abc"},
        {"F_snap_N": "inf"},
        {"R_mm": "31.0"},
        {"status": "OK"},
    ],
)
def test_resume_recomputes_untrusted_rows(tmp_path, small_csv, cells):
    reference = read_sweep(small_csv)[1]
    path = _edited(tmp_path, small_csv, "resume.csv", **cells)
    result = run_sweep(SMALL, path, workers=1, progress=False)
    assert (result.computed, result.skipped) == (1, 1)
    assert _strip(result.rows) == _strip(reference)
    assert _strip(read_sweep(path)[1]) == _strip(reference)
    assert all(row_problem(r) is None for r in read_sweep(path)[1])


def test_row_problem():
    from bar_hinge.design import KreslingDesign

    good = dict.fromkeys(COLUMNS)
    good.update(
        N=4,
        lam=0.8,
        L0_mm=30.0,
        R_mm=30.0,
        status="ok",
        K_B1_Nm_per_rad=2.0,
        K_B0_Nm_per_rad=1.0,
        stiffness_ratio=2.0,
        F_snap_N=3.0,
        facet_angle_ratio=KreslingDesign.from_mm(4, 30.0, 30.0, 0.8).facet_angle_ratio,
        bistable=True,
    )
    assert row_problem(good) is None
    assert "bistable" in row_problem({**good, "bistable": None})
    assert "status" in row_problem({**good, "status": None})
    assert "N" in row_problem({**good, "N": 4.0})
    assert row_problem({**good, "status": "error", "stiffness_ratio": None}) is None


# ------------------------------------------------------------------- class 7: strict JSON
def test_json_is_strict(tmp_path, capsys, small_csv):
    path = _edited(tmp_path, small_csv, "j.csv", stiffness_ratio="nan")
    assert main(["select", "--csv", str(path), "--json"]) == 0
    text = capsys.readouterr().out
    # a NaN or Infinity token would reach parse_constant (the explanation text may say "NaN")
    payload = json.loads(text, parse_constant=lambda c: pytest.fail(f"token {c}"))
    assert payload["untrusted_rows"] == 1
    assert payload["constraints"]["min_L0_mm"] is None
    assert "constraints_null_reason" in payload
    out = tmp_path / "s.csv"
    argv = [
        "sweep",
        "--N",
        "4",
        "--lam",
        "0.5,0.8",
        "--L0",
        "30",
        "--out",
        str(out),
        "--workers",
        "1",
        "--no-progress",
        "--json",
    ]
    assert main(argv) == 0
    text = capsys.readouterr().out
    payload = json.loads(text, parse_constant=lambda c: pytest.fail(f"token {c}"))
    assert (payload["designs"], payload["ok"], payload["errors"]) == (2, 1, 1)
    assert payload["first_error"]["lam"] == 0.5
    assert "DesignError" in payload["first_error"]["error"]


def test_summary_nulls_carry_a_reason():
    from comparison.studies.select import _summary

    row = {
        "N": 4,
        "lam": 0.8,
        "L0_mm": 30.0,
        "R_mm": 30.0,
        "stiffness_ratio": float("nan"),
        "K_B1_Nm_per_rad": None,
        "K_B0_Nm_per_rad": 1.0,
        "F_snap_N": 2.0,
        "bistable": True,
        "facet_angle_ratio": 1.0,
    }
    out = _summary(row)
    assert out["stiffness_ratio"] is None
    assert "finite" in out["stiffness_ratio_null_reason"]
    assert out["K_B1_Nm_per_rad"] is None
    assert out["K_B1_Nm_per_rad_null_reason"] == "not computed"
    json.dumps(out, allow_nan=False)


# ------------------------------------------------------ class 5: workers and signals (subprocess)
KRESLING = Path(sys.executable).with_name("kresling")


def _children(pid: int) -> list[int]:
    kids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
            kids.append(int(entry))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def _as_from_a_terminal() -> None:
    """SIGINT at its default and not blocked, as in a terminal's foreground job.

    A shell without job control (a CI script, ``cmd &``) starts its children with SIGINT
    ignored, and Python keeps an inherited ignored SIGINT ignored, so without this the
    sweep would rightly not react to the Ctrl-C of the test.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _start_sweep(out: Path) -> tuple[subprocess.Popen, list[int]]:
    """A two-worker sweep in a new session, once both workers run and rows are written."""
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]))
    cmd = [
        str(KRESLING),
        "sweep",
        "--N",
        "4,6,8,10",
        "--lam",
        "0.7:0.9:11",
        "--L0",
        "15:60:10",
        "--out",
        str(out),
        "--workers",
        "2",
        "--no-progress",
    ]
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
        env=env,
        preexec_fn=_as_from_a_terminal,
    )
    deadline = time.monotonic() + 120
    workers: list[int] = []
    while time.monotonic() < deadline and proc.poll() is None:
        workers = [
            k
            for k in _children(proc.pid)
            if "resource_tracker" not in Path(f"/proc/{k}/cmdline").read_text()
        ]
        if len(workers) >= 2 and out.exists() and out.read_text().count("\n") >= 4:
            return proc, workers
        time.sleep(0.05)
    proc.kill()
    raise AssertionError(f"the sweep did not start two workers: {proc.communicate()}")


def _wait_gone(pids: list[int], seconds: float = 10.0) -> list[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and any(_alive(p) for p in pids):
        time.sleep(0.05)
    return [p for p in pids if _alive(p)]


@pytest.mark.parametrize(
    ("how", "status", "message"),
    [
        ("SIGTERM", 143, "kresling: terminated"),
        ("SIGKILL", -9, None),
        ("SIGINT-group", 130, "kresling: interrupted"),
        ("SIGTERM-group", 143, "kresling: terminated"),
    ],
)
@pytest.mark.slow
def test_workers_end_with_the_main_process(tmp_path, how, status, message):
    out = tmp_path / "sig.csv"
    proc, workers = _start_sweep(out)
    sig = getattr(signal, how.split("-")[0])
    if how.endswith("group"):  # Ctrl-C in a terminal signals the whole process group
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    _stdout, stderr = proc.communicate(timeout=30)  # returns only once every writer is gone
    assert proc.returncode == status
    assert _wait_gone(workers) == []
    text = stderr.decode()
    assert "Traceback" not in text
    if message is not None:
        assert text.strip().splitlines() == [message]
    rows = read_sweep(out)[1]  # the finished rows stay, and the same command resumes
    assert len(rows) >= 1
    assert all(row_problem(r) is None for r in rows)


@pytest.mark.slow
def test_pipe_reader_sees_eof_when_main_process_is_killed(tmp_path):
    out = tmp_path / "pipe.csv"
    proc, workers = _start_sweep(out)
    os.set_blocking(proc.stdout.fileno(), True)
    proc.kill()
    proc.stdout.read()  # EOF: no worker holds the write end of the pipe
    proc.stderr.read()
    proc.wait(timeout=30)
    assert _wait_gone(workers) == []


@pytest.mark.slow
def test_killed_worker_is_one_line_exit_1(tmp_path):
    out = tmp_path / "w.csv"
    proc, workers = _start_sweep(out)
    os.kill(workers[0], signal.SIGKILL)
    _, stderr = proc.communicate(timeout=60)
    text = stderr.decode()
    assert proc.returncode == 1, text
    lines = text.strip().splitlines()
    assert "Traceback" not in text
    assert len(lines) == 1
    assert "worker process ended abruptly" in lines[0]
    assert "resume" in lines[0]
    assert _wait_gone(workers) == []


def test_resume_recomputes_a_damaged_middle_line(tmp_path, small_csv):
    lines = small_csv.read_text().splitlines(keepends=True)
    path = tmp_path / "mid.csv"
    path.write_text("".join([*lines[:2], "4,0.8,30.0,30.0,ok\n", lines[3]]))  # N=4 line cut
    with pytest.raises(SweepCellError, match="line 3: 5 cells"):
        read_sweep(path)
    result = run_sweep(SMALL, path, workers=1, progress=False)
    assert (result.computed, result.skipped) == (1, 1)
    assert _strip(read_sweep(path)[1]) == _strip(read_sweep(small_csv)[1])


@pytest.mark.parametrize("platform", ["linux", "darwin"])
def test_worker_init_ends_the_worker_with_its_parent(tmp_path, platform):
    """``worker_init`` in a grandchild; its parent is SIGKILLed.  ``linux`` arms
    PR_SET_PDEATHSIG, ``darwin`` (sys.platform patched) the getppid watchdog thread."""
    ready = tmp_path / "ready"
    worker = (
        "import os, sys, time; "
        "from comparison.studies.sweep.workers import worker_init; "
        f"sys.platform = {platform!r}; worker_init(os.getppid()); "
        f"open({str(ready)!r}, 'w').write(str(os.getpid())); time.sleep(120)"
    )
    parent = (
        "import subprocess, sys, time; "
        f"subprocess.Popen([sys.executable, '-c', {worker!r}]); time.sleep(120)"
    )
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2]))
    proc = subprocess.Popen([sys.executable, "-c", parent], env=env, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (ready.exists() and ready.read_text()):
            assert proc.poll() is None
            time.sleep(0.05)
        grandchild = int(ready.read_text())
        assert _alive(grandchild)
    finally:
        proc.kill()
        proc.wait(timeout=30)
    assert _wait_gone([grandchild]) == []


# ----------------------------------------- class 8: select while a sweep writes the file
def _partial(tmp_path: Path, small_csv: Path, designs: int, rows: int) -> Path:
    """``small_csv`` as a sweep of ``designs`` designs has it after ``rows`` rows and half
    of the next line (the header records ``designs``)."""
    lines = small_csv.read_text().splitlines(keepends=True)
    header = json.loads(lines[0][len("# kresling-sweep ") :])
    assert header["designs"] == 2  # recorded by the sweep that wrote it
    header["designs"] = designs
    path = tmp_path / "running.csv"
    text = f"# kresling-sweep {json.dumps(header)}\n{lines[1]}" + "".join(lines[2 : 2 + rows])
    path.write_text(text + lines[2 + rows][:25])
    return path


def _select_json(capsys, path: Path) -> tuple[dict, list[str]]:
    assert main(["select", "--csv", str(path), "--json"]) == 0
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return json.loads(captured.out), captured.err.strip().splitlines()


def test_select_during_a_sweep_says_it_is_running(tmp_path, capsys, small_csv):
    from comparison.studies.sweep.storage import exclusive

    path = _partial(tmp_path, small_csv, designs=5, rows=1)
    with exclusive(path):  # held as a running sweep holds it
        out, err = _select_json(capsys, path)
        assert err == [
            f"kresling: warning: {path} is being written by a running sweep (1 of 5 designs "
            "so far); the selection is over those"
        ]
        assert (out["complete"], out["designs_expected"], out["rows"]) == (False, 5, 1)
        assert out["best"]["N"] == 4
        assert main(["select", "--csv", str(path)]) == 0
        captured = capsys.readouterr()
        assert captured.err.count("being written by a running sweep (1 of 5") == 1
        assert captured.out.startswith("selected N=4")
    assert not (tmp_path / "running.csv.lock").exists()


def test_select_over_an_empty_running_sweep_is_one_line(tmp_path, capsys, small_csv):
    from comparison.studies.sweep.storage import exclusive

    path = _partial(tmp_path, small_csv, designs=5, rows=0)
    with exclusive(path):
        _one_line(
            capsys,
            2,
            ["select", "--csv", str(path)],
            ("no successful design among the 0 sweep rows", "running sweep (0 of 5 designs"),
        )


def test_select_after_an_interrupted_sweep_says_so(tmp_path, capsys, small_csv):
    path = _partial(tmp_path, small_csv, designs=5, rows=1)  # no lock: the sweep is gone
    (tmp_path / "running.csv.lock").write_text("")  # left by a killed sweep, held by none
    out, err = _select_json(capsys, path)
    assert len(err) == 1
    assert err[0].startswith(f"kresling: warning: {path} holds 1 of the 5 designs")
    assert "interrupted" in err[0]
    assert (out["complete"], out["designs_expected"]) == (False, 5)


def test_select_of_a_finished_sweep_is_complete_without_a_word(tmp_path, capsys, small_csv):
    out, err = _select_json(capsys, small_csv)
    assert err == []
    assert (out["complete"], out["designs_expected"], out["rows"]) == (True, 2, 2)
    legacy = tmp_path / "legacy.csv"  # a header without "designs" (files of earlier versions)
    lines = small_csv.read_text().splitlines(keepends=True)
    header = json.loads(lines[0][len("# kresling-sweep ") :])
    del header["designs"]
    legacy.write_text(f"# kresling-sweep {json.dumps(header)}\n" + "".join(lines[1:]))
    out, err = _select_json(capsys, legacy)
    assert err == []
    assert (out["complete"], out["designs_expected"]) == (True, None)
    assert "designs_expected_null_reason" in out


def test_select_inside_a_real_sweep_sees_the_rows_so_far(tmp_path, capsys):
    """``kresling select`` called by the sweep itself while it computes its third design:
    the two rows written so far, the lock held, the header's count of designs."""
    path = tmp_path / "live.csv"
    seen = []
    points = [(4, 0.8, 30.0), (6, 0.8, 30.0), (5, 0.8, 30.0)]

    def evaluate(point, config):
        if len(seen) == 2:
            capsys.readouterr()
            status = main(["select", "--csv", str(path), "--json"])
            captured = capsys.readouterr()
            seen.append((status, json.loads(captured.out), captured.err))
        seen.append(point)
        return evaluate_design(point, config)

    run_sweep(points, path, workers=1, chunksize=1, progress=False, evaluate=evaluate)
    status, out, err = seen[2]
    assert status == 0
    assert (out["rows"], out["complete"], out["designs_expected"]) == (2, False, 3)
    assert "running sweep (2 of 3 designs so far)" in err
    assert read_sweep(path)[0]["designs"] == 3
    out, err = _select_json(capsys, path)
    assert (out["rows"], out["complete"], err) == (3, True, [])


def test_a_reader_probe_never_refuses_a_sweep(tmp_path):
    """The shared ``flock`` of :func:`sweep_running` is let go at once; a sweep starting
    meanwhile waits for it (up to SHARED_PROBE_WAIT_S) instead of reporting another sweep."""
    import fcntl
    import threading

    from comparison.studies.sweep import storage

    path = tmp_path / "s.csv"
    assert not storage.sweep_running(path)
    assert not storage.lock_path_of(path).exists()  # the probe creates no lock file
    with open(storage.lock_path_of(path), "w") as probe:
        fcntl.flock(probe, fcntl.LOCK_SH | fcntl.LOCK_NB)  # a reader, probing
        threading.Timer(0.1, probe.close).start()
        with storage.exclusive(path):
            assert storage.sweep_running(path)
    with open(storage.lock_path_of(path), "w") as reader:  # held too long: another sweep
        fcntl.flock(reader, fcntl.LOCK_SH | fcntl.LOCK_NB)
        with (
            pytest.raises(SweepConfigError, match="being written by another sweep"),
            storage.exclusive(path),
        ):
            pass


def test_the_header_records_the_designs_of_the_sweep(tmp_path):
    path = tmp_path / "h.csv"
    run_sweep(SMALL[:1], path, workers=1, progress=False)
    assert read_sweep(path)[0]["designs"] == 1
    run_sweep(SMALL, path, workers=1, progress=False)  # resumed with one more design
    assert read_sweep(path)[0]["designs"] == 2
    run_sweep(SMALL[1:], path, workers=1, progress=False)  # a subset: the file keeps both
    assert read_sweep(path)[0]["designs"] == 2


# ------------------------------------------------------- class 9: rows consistent in themselves
def _cells(small_csv: Path, N: int) -> dict[str, str]:
    for line in small_csv.read_text().splitlines()[2:]:
        cells = dict(zip(COLUMNS, line.split(","), strict=True))
        if cells["N"] == str(N):
            return cells
    raise AssertionError(N)


INCONSISTENT = [
    ({"K_B1_Nm_per_rad": "9.0"}, "stiffness_ratio"),
    ({"K_B0_Nm_per_rad": "0.125"}, "contradicts K_B1/K_B0"),
    ({"stiffness_ratio": "5.5"}, "contradicts K_B1/K_B0"),
    ({"facet_angle_ratio": "2.5"}, "facet_angle_ratio = 2.5 contradicts the design"),
    ({"L_module1_mm": "99.0"}, "L_module1_mm = 99.0 contradicts the design"),
    ({"L_module0_mm": "61.0"}, "L_module0_mm"),
    ({"bistable": "false"}, "bistable = False contradicts F_min_N"),
    ({"F_min_N": "0.5"}, "contradicts F_min_N = 0.5"),
    ({"snap_limit_point": "false"}, "u_snap_mm"),
]


@pytest.mark.parametrize(("cells", "words"), INCONSISTENT, ids=[str(i) for i in range(9)])
def test_an_inconsistent_row_is_untrusted(small_csv, cells, words):
    row = next(r for r in read_sweep(small_csv)[1] if r["N"] == 6)
    assert row_problem(row) is None
    parsed = {c: parse_value(c, v) for c, v in {**_cells(small_csv, 6), **cells}.items()}
    assert words in (row_problem(parsed) or "")


def test_error_rows_are_checked_on_what_they_hold(small_csv):
    row = next(r for r in read_sweep(small_csv)[1] if r["N"] == 6)
    failed = {**row, "status": "error", "F_snap_N": None, "error": "snap: SolverError: x"}
    assert row_problem(failed) is None
    assert "stiffness_ratio" in row_problem({**failed, "K_B1_Nm_per_rad": 9.0})
    assert row_problem({**failed, "stiffness_ratio": None, "K_B1_Nm_per_rad": 9.0}) is None


@pytest.mark.parametrize(("cells", "words"), INCONSISTENT[:5], ids=[str(i) for i in range(5)])
def test_resume_recomputes_an_inconsistent_row(tmp_path, small_csv, cells, words):
    reference = read_sweep(small_csv)[1]
    path = _edited(tmp_path, small_csv, "resume.csv", **cells)
    result = run_sweep(SMALL, path, workers=1, progress=False)
    assert (result.computed, result.skipped) == (1, 1)
    assert _strip(read_sweep(path)[1]) == _strip(reference)


def test_select_skips_an_inconsistent_row_with_one_warning(tmp_path, capsys, small_csv):
    # the N = 6 row, the best one, has a K_B1 that contradicts its own ratio
    path = _edited(tmp_path, small_csv, "k.csv", K_B1_Nm_per_rad="9.0")
    out, err = _select_json(capsys, path)
    assert out["best"]["N"] == 4
    assert out["untrusted_rows"] == 1
    assert len(err) == 1
    assert err[0].startswith(f"kresling: warning: {path}: skipped 1 untrusted row (first: line 4:")
    assert "stiffness_ratio" in err[0]
