"""The command line imports only what a subcommand needs (docs/performance.md).

Checked in fresh processes: ``kresling --help`` imports neither numpy nor the bar-hinge model,
``kresling bend`` (bar-hinge) and ``kresling snap`` no scipy and no numba (the compiled kernel
costs 0.3-0.5 s of import per process: a single solve keeps numpy's kernel).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

PROBE = """
import contextlib, io, json, sys
from comparison.cli import main
out = io.StringIO()
with contextlib.redirect_stdout(out):
    try:
        status = main(sys.argv[1:])
    except SystemExit as exc:  # --help
        status = exc.code
prefixes = ("numpy", "scipy", "numba", "bar_hinge", "comparison.studies")
loaded = sorted({m.split(".")[0] if not m.startswith("comparison") else m
                 for m in sys.modules if m.startswith(prefixes)})
print(json.dumps({"status": status, "loaded": loaded}))
"""


def _loaded(*argv: str) -> tuple[int, list[str]]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run(
        [sys.executable, "-c", PROBE, *argv],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        check=True,
    )
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    return result["status"], result["loaded"]


def test_help_imports_no_numpy_and_no_model():
    status, loaded = _loaded("--help")
    assert status == 0
    assert "numpy" not in loaded
    assert "bar_hinge" not in loaded
    assert "numba" not in loaded
    assert not [m for m in loaded if m.startswith("comparison.studies")]


@pytest.mark.parametrize(
    "argv",
    [
        ("bend", "--N", "6", "--lam", "0.8", "--L0", "30", "--state", "1", "--json"),
        ("snap", "--N", "6", "--lam", "0.8", "--L0", "30", "--steps", "10", "--json"),
    ],
)
def test_bar_hinge_commands_import_no_scipy(argv):
    status, loaded = _loaded(*argv)
    assert status == 0
    assert "numpy" in loaded
    assert "scipy" not in loaded
    assert "numba" not in loaded
