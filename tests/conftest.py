"""Test configuration: single-threaded BLAS, the ``fe`` and ``slow`` markers, no silent skips.

* Tests under ``tests/meshes/`` and ``tests/shell_fe/`` are marked ``fe`` by directory; FE
  tests elsewhere carry ``@pytest.mark.fe`` (or a module ``pytestmark``).
* Without the optional FE stack (``pip install -e '.[fe]'``), ``fe`` tests are skipped with
  that reason instead of erroring.  The core-only run deselects them: ``pytest -m "not fe"``.
* End-to-end tests that take more than a few seconds are marked ``slow``: the files of
  :data:`SLOW_FILES` by name, single tests elsewhere by ``@pytest.mark.slow``.  A quick
  loop while developing: ``pytest -m "not slow"``.
* With ``KRESLING_REQUIRE_ALL_TESTS=1`` (set by ``make test`` for the full install) any
  skipped test fails the run: with the full install every test must run.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import pytest

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

# h5py (meshio's XDMF reader, used by tests to read files back) cannot initialise in a
# process that has imported dolfinx.fem.petsc while numba is installed (ffcx imports numba;
# h5py then fails with "ValueError: Not a datatype"); loaded first, it works
# (docs/meshes.md).  The FE tests run in this process before the mesh tests.
if importlib.util.find_spec("h5py") is not None:
    import h5py  # noqa: F401

#: Packages of the ``fe`` extra that the FE tests need.
FE_PACKAGES = ("dolfinx_solver", "gmsh", "meshio", "pyvista", "matplotlib", "mpi4py")
#: Test directories whose every test needs the FE stack.
FE_DIRECTORIES = ("meshes", "shell_fe")

#: Test files whose every test is an end-to-end run of several seconds.
SLOW_FILES = (
    "comparison/test_cross_validation_fe.py",
    "comparison/test_report.py",
    "shell_fe/test_parallel.py",
    "test_docs.py",
)

_TESTS = Path(__file__).resolve().parent


def fe_missing() -> list[str]:
    """The FE packages that cannot be imported here."""
    return [name for name in FE_PACKAGES if importlib.util.find_spec(name) is None]


def pytest_collection_modifyitems(config, items):
    missing = fe_missing()
    skip = pytest.mark.skip(
        reason=f"needs the fe extra (missing: {', '.join(missing)}): pip install -e '.[fe]'"
    )
    for item in items:
        parts = Path(str(item.fspath)).resolve().relative_to(_TESTS).parts
        if parts and parts[0] in FE_DIRECTORIES:
            item.add_marker(pytest.mark.fe)
        if "/".join(parts) in SLOW_FILES:
            item.add_marker(pytest.mark.slow)
        if missing and item.get_closest_marker("fe") is not None:
            item.add_marker(skip)


def pytest_sessionfinish(session, exitstatus):
    if os.environ.get("KRESLING_REQUIRE_ALL_TESTS") != "1":
        return
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    skipped = len(reporter.stats.get("skipped", [])) if reporter is not None else 0
    if skipped:
        if reporter is not None:
            reporter.write_line(
                f"KRESLING_REQUIRE_ALL_TESTS=1: {skipped} test(s) skipped; "
                "with the full install every test must run",
                red=True,
            )
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
