"""A failed item does not throw the report away, and is named for what it is.

* A section whose build raises is shown as failed with its reason; the other sections are
  built, the report is written with the failed items at the top of the page and in
  ``results.json["meta"]["failed"]``, one ``warning:`` line each, exit status 0; the items
  that finished are cached, so a rerun computes only what failed.
* The Table's nonlinear FE bends fail one by one (the row shows the reason), and a worker
  whose error is not a solver's (the ``TimeoutError`` of a JIT compile) is not reported as
  "did not converge".
* Two reports into the same ``--out``: the second is refused at once (exit status 2).
"""

from __future__ import annotations

import errno
import functools
import io
import json
import os
import subprocess
import sys
import time
import types
from pathlib import Path

import pytest

import comparison.report
from comparison import _flock
from comparison.cli import EXIT_USAGE, main
from comparison.report import ReportConfig, build_report
from comparison.report.context import Section
from comparison.studies import table

ROOT = Path(__file__).resolve().parents[2]
TIMEOUT = (
    "JIT compilation timed out, probably due to a failed previous compile. Try cleaning "
    "cache (e.g. remove /c/libffcx_forms_1.c) or increase timeout option."
)


def _module(key: str, build) -> types.SimpleNamespace:
    return types.SimpleNamespace(
        KEY=key, TITLE=f"Section {key}", n_steps=lambda cfg: 1, build=build
    )


def _good(key: str, computed: list):
    def build(ctx):
        value = ctx.cache.get({"what": key}, lambda: computed.append(key) or 1.5)
        ctx.step(key)
        sec = Section(key, f"Section {key}", html=[f"<p>{key} fine</p>"], data={"v": value})
        sec.tables[key] = [{"v": value}]
        return sec

    return _module(key, build)


def _bad(computed: list):
    """A section that caches its first item and then fails (as on a JIT timeout)."""

    def build(ctx):
        ctx.cache.get({"what": "bad part 1"}, lambda: computed.append("bad part 1") or 2.0)
        computed.append("bad part 2")
        raise TimeoutError(TIMEOUT)

    return _module("bad", build)


def _dependent():
    return _module(
        "dependent", lambda ctx: Section("dependent", "d", data=ctx.sections["bad"].data)
    )


def _partial():
    def build(ctx):
        return Section(
            "partial",
            "Section partial",
            html=["<p>partial</p>"],
            failures=[{"item": "FE nonlinear x (1)", "reason": "SolverError: step 3"}],
        )

    return _module("partial", build)


def _sections(computed: list) -> list:
    return [
        _good("first", computed),
        _bad(computed),
        _dependent(),
        _partial(),
        _good("last", computed),
    ]


def _report(tmp_path: Path, monkeypatch, capsys, computed: list):
    real = build_report
    monkeypatch.setattr(
        comparison.report, "build_report", functools.partial(real, sections=_sections(computed))
    )
    out = tmp_path / "rep"
    status = main(["report", "--quick", "--no-fe", "--no-progress", "--out", str(out)])
    return status, out, capsys.readouterr().err.splitlines()


def test_a_failed_section_is_listed_and_the_rest_is_written(tmp_path, monkeypatch, capsys):
    computed: list = []
    status, out, err = _report(tmp_path, monkeypatch, capsys, computed)
    assert status == 0
    assert err[:3] == [
        f"kresling: warning: report section 'bad': the section failed: TimeoutError: {TIMEOUT}",
        "kresling: warning: report section 'dependent': the section failed: needs the section "
        "'bad', which failed",
        "kresling: warning: report section 'partial': FE nonlinear x (1) failed: SolverError: "
        "step 3",
    ]
    assert err[3].startswith(f"wrote {out / 'index.html'} in ")
    assert err[3].endswith(", 3 failed items)")
    assert len(err) == 4
    assert not any("did not converge" in line for line in err)
    doc = json.loads((out / "results.json").read_text())
    assert [(f["section"], f["item"]) for f in doc["meta"]["failed"]] == [
        ("bad", "the section"),
        ("dependent", "the section"),
        ("partial", "FE nonlinear x (1)"),
    ]
    assert doc["meta"]["failed"][0]["reason"] == f"TimeoutError: {TIMEOUT}"
    assert list(doc["sections"]) == ["first", "bad", "dependent", "partial", "last"]
    assert doc["sections"]["bad"] == {"failed": f"TimeoutError: {TIMEOUT}"}
    assert doc["sections"]["last"] == {"v": 1.5}
    assert (out / "first.csv").exists()
    assert (out / "last.csv").exists()
    page = (out / "index.html").read_text()
    assert page.index("Failed items") < page.index("first fine") < page.index("last fine")
    assert "Not computed: TimeoutError: JIT compilation timed out" in page
    assert computed == ["first", "bad part 1", "bad part 2", "last"]

    computed.clear()  # the rerun computes only what failed
    status, out, err = _report(tmp_path, monkeypatch, capsys, computed)
    assert status == 0
    assert computed == ["bad part 2"]


@pytest.mark.parametrize(
    "exc",
    [KeyboardInterrupt(), OSError(errno.ENOSPC, "No space left on device", "/x/fig.png")],
    ids=["interrupt", "disk-full"],
)
def test_an_interruption_or_a_full_disk_still_ends_the_report(exc, tmp_path):
    def build(ctx):
        raise exc

    with pytest.raises(type(exc)):
        build_report(
            tmp_path / "rep",
            ReportConfig(quick=True, fe=False),
            progress=False,
            cache_dir=None,
            sections=[_module("x", build)],
        )
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no output, no lock file


# ------------------------------------------------------------ the Table's nonlinear FE bends
class _Proc:
    """A finished worker process: its output lines, then end of file."""

    def __init__(self, lines: list[dict]) -> None:
        self.stdout = io.StringIO("".join(json.dumps(m) + "\n" for m in lines))

    def wait(self) -> int:
        return 1

    def kill(self) -> None:
        pass


def _nl_run(k: float) -> dict:
    return {
        "K_B_Nm_per_rad": k,
        "K_B_tangent_Nm_per_rad": 1.1 * k,
        "K_B_secant_Nm_per_rad": 0.9 * k,
        "M_Nm": [0.0, 0.01],
        "angle_rad": [0.0, 0.01],
        "n_dofs": 100,
        "runtime_s": 10.0,
    }


def _fake_workers(errors: dict):
    """A stand-in of the worker pool whose one process answers every job in order, with
    the error line ``errors[job]`` where given."""

    class Workers(table._NonlinearWorkers):
        def __init__(self, cache, designs, levels, w_mm) -> None:
            jobs = [(d, s) for d in designs for s in (1, 0)]
            self.index = {self._key(d, s): i for i, (d, s) in enumerate(jobs)}
            self.results = {}
            lines = [
                {"index": i, **errors[i]} if i in errors else {"index": i, "value": _nl_run(2.0)}
                for i in range(len(jobs))
            ]
            self.procs = [_Proc(lines)]

    return Workers


def _fe_entry(*args, **kwargs) -> dict:
    runs = [{"K_B_Nm_per_rad": 2.0, "runtime_s": 1.0, "n_dofs": 10, "h_mm": 1.0}] * 3
    return {
        "runs": runs,
        "K_B_Nm_per_rad": 2.0,
        "K_B_finest_Nm_per_rad": 2.0,
        "extrapolated_Nm_per_rad": 1.9,
        "order": 2.0,
        "rel_error": 0.01,
    }


def _bar_hinge(scene, test, state):
    if test == "snap":
        return {"F_snap_N": 1.0, "bistable": True, "u_mm": [0.0], "F_N": [0.0]}
    return {
        "K_B_Nm_per_rad": 2.0,
        "K_B_tangent_Nm_per_rad": 2.2,
        "K_B_secant_Nm_per_rad": 1.8,
        "angle_rad": [0.0],
        "M_Nm": [0.0],
    }


def _table_with_worker_errors(monkeypatch, errors: dict):
    return _table_with(monkeypatch, _fake_workers(errors))


def _table_with(monkeypatch, workers):
    """The Table with FE levels, its nonlinear bends from ``workers``, the rest stand-ins."""
    from comparison._cache import ResultCache

    monkeypatch.setattr(table, "_NonlinearWorkers", workers)
    monkeypatch.setattr(table, "fe_sequence", _fe_entry)
    monkeypatch.setattr(table, "_bar_hinge_entry", _bar_hinge)
    levels = [{"strip_along": s} for s in (4e-3, 2e-3, 1e-3)]
    return table.table_study(ResultCache(None), levels, 1.0, lambda label: None)


def test_a_worker_timeout_fails_its_item_alone_and_is_not_a_convergence_failure(monkeypatch):
    error = {"error": TIMEOUT, "type": "TimeoutError", "solver": False}
    study = _table_with_worker_errors(monkeypatch, {0: error})
    label = table.design_label(*table.TABLE_DESIGNS[0])
    why = f"TimeoutError: nonlinear FE bend (worker): {TIMEOUT}"
    assert study.failures == [{"item": f"FE nonlinear {label} (1)", "reason": why}]
    first, *others = study.rows
    assert first["fe_nl_K_B1_error"] == why
    assert first["fe_nl_K_B1_Nm_per_rad"] is None
    assert first["fe_nl_ratio"] is None
    assert first["fe_nl_K_B0_Nm_per_rad"] == pytest.approx(2.0 * 1.9 / 2.0)
    assert first["fe_nl_K_B0_error"] is None
    assert all(r["fe_nl_K_B1_Nm_per_rad"] is not None for r in others)
    assert study.curves[0]["states"][1]["fe_nl_moment"] is None
    assert "converge" not in why


def test_worker_errors_keep_their_class():
    def error(kind: str, solver: bool = False) -> Exception:
        return table.worker_error({"error": "boom", "type": kind, "solver": solver})

    assert type(error("TimeoutError")) is TimeoutError
    assert type(error("MemoryError")) is MemoryError
    assert type(error("LinAlgError")) is table.WorkerError  # not a built-in class
    assert type(error("UnicodeDecodeError")) is table.WorkerError  # needs more than a message
    assert str(error("TimeoutError")) == "nonlinear FE bend (worker): boom"


@pytest.mark.fe
def test_a_solver_failure_of_a_worker_is_a_solver_error(monkeypatch):
    from shell_fe import SolverError

    exc = table.worker_error({"error": "no convergence", "type": "SolverError", "solver": True})
    assert isinstance(exc, SolverError)
    error = {"error": "step 3: residual 1e-2", "type": "SolverError", "solver": True}
    study = _table_with_worker_errors(monkeypatch, {1: error})
    assert study.failures[0]["reason"] == (
        "SolverError: nonlinear FE bend (worker): step 3: residual 1e-2"
    )
    assert study.rows[0]["fe_nl_K_B0_error"] == study.failures[0]["reason"]


def test_a_worker_that_ended_early_fails_its_items(monkeypatch):
    class Dead(_fake_workers({})):
        def __init__(self, *args) -> None:
            super().__init__(*args)
            self.procs = [_Proc([])]

    study = _table_with(monkeypatch, Dead)
    assert len(study.failures) == 2 * len(table.TABLE_DESIGNS)
    assert {f["reason"] for f in study.failures} == {
        "WorkerError: a nonlinear FE worker ended early (exit code 1)"
    }


# ------------------------------------------------------------ one report per output directory
_HOLD = """
import sys, time
from comparison._flock import output_lock
with output_lock(sys.argv[1], "--out"):
    print("held", flush=True)
    time.sleep(60)
"""


def _holder(out: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-c", _HOLD, str(out)], env=env, stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "held"
    return proc


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


@pytest.mark.parametrize("command", ["report", "run"])
def test_a_second_run_into_the_same_out_is_refused_at_once(command, tmp_path, capsys):
    out = tmp_path / "rep"
    holder = _holder(out)
    try:
        table_scene = ROOT / "comparison" / "scenes" / "table_N8_lam0.8_L0_30mm.toml"
        scene = tmp_path.parent / f"{tmp_path.name}-scene.toml"  # no VTK: no meshio needed
        scene.write_text(table_scene.read_text().replace("vtk = true", "vtk = false"))
        argv = (
            ["report", "--quick", "--no-fe", "--no-progress", "--out", str(out)]
            if command == "report"
            else ["run", str(scene), "--only", "bar_hinge", "--out", str(out)]
        )
        t0 = time.monotonic()
        assert main(argv) == EXIT_USAGE
        assert time.monotonic() - t0 < 30  # refused at once, not at the commit
        assert _one_line(capsys) == (
            f"kresling: error: --out {out}: another kresling process (PID {holder.pid}) is "
            "writing it now; wait for it to finish or choose another --out"
        )
        assert sorted(p.name for p in tmp_path.iterdir()) == [".rep.lock"]  # nothing begun
    finally:
        holder.kill()
        holder.wait()


def test_the_lock_of_a_killed_report_is_taken_over_and_removed(tmp_path):
    out = tmp_path / "rep"
    holder = _holder(out)
    holder.kill()
    holder.wait()
    assert (tmp_path / ".rep.lock").read_text().strip() == str(holder.pid)
    computed: list = []
    build_report(
        out,
        ReportConfig(quick=True, fe=False),
        progress=False,
        cache_dir=None,
        sections=[_good("only", computed)],
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_a_user_file_named_like_the_lock_is_not_touched(tmp_path, capsys):
    (tmp_path / ".rep.lock").write_text("my notes about the report\n")
    out = tmp_path / "rep"
    argv = ["report", "--quick", "--no-fe", "--no-progress", "--out", str(out)]
    assert main(argv) == EXIT_USAGE
    assert "is not a kresling lock file" in _one_line(capsys)
    assert (tmp_path / ".rep.lock").read_text() == "my notes about the report\n"


@pytest.mark.slow
def test_two_concurrent_report_commands(tmp_path, capsys):
    out = tmp_path / "rep"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    first = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "comparison.cli",
            "report",
            "--quick",
            "--no-fe",
            "--no-progress",
            "--no-cache",
            "--out",
            str(out),
        ],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    lock = tmp_path / ".rep.lock"
    deadline = time.monotonic() + 60
    while _flock.holder_pid(lock) != first.pid and time.monotonic() < deadline:
        time.sleep(0.05)
    assert first.poll() is None, "the first report ended before the second started"
    argv = ["report", "--quick", "--no-fe", "--no-progress", "--no-cache", "--out", str(out)]
    assert main(argv) == EXIT_USAGE
    assert f"another kresling process (PID {first.pid}) is writing it now" in _one_line(capsys)
    _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    assert (out / "index.html").exists()
    assert not lock.exists()
