"""Helpers of the tests that run a case script under ``mpiexec -n 2`` and compare it with
the serial run of the same script."""

from __future__ import annotations

import importlib.util
import json
import os
import pathlib
import shutil
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent


def load_case(name: str):
    """The case script ``tests/shell_fe/<name>.py`` as a module (for its serial run)."""
    spec = importlib.util.spec_from_file_location(name, HERE / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_two_ranks(name: str, timeout: float = 600, args: tuple[str, ...] = ()) -> dict:
    """Run ``tests/shell_fe/<name>.py`` (with the command-line ``args``) under
    ``mpiexec -n 2`` and return the one JSON line that its rank 0 prints (asserting that
    the run succeeded and only rank 0 printed)."""
    case = HERE / f"{name}.py"
    mpiexec = pathlib.Path(sys.executable).with_name("mpiexec")
    mpiexec = str(mpiexec) if mpiexec.exists() else shutil.which("mpiexec")
    assert mpiexec, "mpiexec not found next to the interpreter or on PATH"
    out = subprocess.run(
        [mpiexec, "-n", "2", sys.executable, str(case), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=HERE.parents[1],
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )
    assert out.returncode == 0, out.stderr
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
    assert len(lines) == 1, out.stdout  # only rank 0 prints
    return json.loads(lines[0])
