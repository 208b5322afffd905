"""The allowed import directions of ``docs/STANDARDS.md``, checked on the source with ``ast``.

Every ``import`` statement of the four packages is read, at any depth (imports inside
functions count too), and resolved to an absolute module name.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("bar_hinge", "meshes", "shell_fe", "comparison")

#: Third-party packages each package may import (the standard library is always allowed).
THIRD_PARTY = {
    "bar_hinge": {"numpy", "scipy"},
    "meshes": {"numpy", "scipy", "gmsh", "meshio", "pyvista", "vtk", "vtkmodules"},
    "shell_fe": {
        "numpy",
        "scipy",
        "dolfinx_solver",
        "dolfinx",
        "petsc4py",
        "slepc4py",  # eigenpairs of the tangent (branch_switching), with the PETSc stack
        "mpi4py",
        "ufl",
        "basix",
        "ffcx",
        "meshio",
    },
    "comparison": None,  # anything of the environment
}
#: Optional third-party packages that one module alone may import (inside the package's
#: allowance above): numba only in the compiler of the compiled kernels
#: (``bar_hinge._compiled.jit``), imported only when the compiled kernel is chosen.
OPTIONAL = {"bar_hinge._compiled.jit": {"numba"}}
#: Project packages each package may import.
PROJECT = {
    "bar_hinge": {"bar_hinge"},
    "meshes": {"bar_hinge", "meshes"},
    "shell_fe": {"bar_hinge", "meshes", "shell_fe"},
    "comparison": {"bar_hinge", "meshes", "shell_fe", "comparison"},
}
#: Inside ``comparison``: only the command line and the commands import the commands, and a
#: command never imports another command module (shared helpers live in the helper modules,
#: ``COMMAND_HELPERS``).
COMMANDS = "comparison.commands"
COMMAND_HELPERS = {
    "comparison.commands._common",
    "comparison.commands._bend_fe",
    "comparison.commands._grid_args",
    "comparison.commands._sweep_run",
}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path, source: str | None = None) -> list[tuple[int, str]]:
    """(line, absolute module) of every import in ``path`` (its text ``source``, default
    the file's)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    text = path.read_text() if source is None else source
    found = []
    for node in ast.walk(ast.parse(text, str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join([*base, node.module] if node.module else base)
            else:
                target = node.module or ""
            if node.module is None or node.level:
                found += [(node.lineno, f"{target}.{alias.name}") for alias in node.names]
            else:
                found.append((node.lineno, target))
    return found


def _sources() -> list[Path]:
    return sorted(p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py"))


def _violations(path: Path, source: str | None = None) -> list[str]:
    """The import-direction violations of ``path`` (its text ``source``, default the
    file's)."""
    module = _module_name(path)
    owner = module.split(".")[0]
    out = []
    for line, target in _imports(path, source):
        top = target.split(".")[0]
        where = f"{path.relative_to(ROOT)}:{line} imports {target}"
        if top in PACKAGES:
            if top not in PROJECT[owner]:
                out.append(f"{where}: {owner} may not import {top}")
            if (
                owner == "shell_fe"
                and top == "bar_hinge"
                and not target.startswith(
                    ("bar_hinge.design", "bar_hinge.kresling", "bar_hinge.bend")
                )
            ):
                out.append(
                    f"{where}: shell_fe may use only bar_hinge.design, .kresling and "
                    ".bend (moment_angle_slope)"
                )
            if (
                target.startswith(COMMANDS + ".")
                and not module.startswith(COMMANDS)
                and module != "comparison.cli"
            ):
                out.append(f"{where}: only comparison.cli and the commands import commands")
            if (
                module.startswith(COMMANDS + ".")
                and target.startswith(COMMANDS + ".")
                and not any(target.startswith(h) for h in COMMAND_HELPERS)
            ):
                out.append(f"{where}: a command may not import another command")
        elif (
            top not in sys.stdlib_module_names
            and THIRD_PARTY[owner] is not None
            and top not in THIRD_PARTY[owner]
            and top not in OPTIONAL.get(module, ())
        ):
            out.append(f"{where}: {owner} may not import the third-party package {top}")
    return out


def test_the_checker_resolves_relative_imports():
    imports = dict((t, n) for n, t in _imports(ROOT / "comparison" / "commands" / "bend.py"))
    assert "comparison.payloads.bend_payload" in imports
    assert "comparison.commands._common.add_design_args" in imports


def test_numba_only_in_the_compiled_kernel():
    assert _violations(ROOT / "bar_hinge" / "_compiled" / "jit.py", "import numba\n") == []
    for other in ("structure.py", "_compiled/assembly.py"):
        found = _violations(ROOT / "bar_hinge" / other, "import numba\n")
        assert len(found) == 1
        assert "numba" in found[0]


def test_the_checker_finds_a_violation():
    fake = ROOT / "bar_hinge" / "_fake_violation.py"  # never read: the source is given
    found = _violations(fake, "import gmsh\nfrom comparison.cli import main\n")
    assert len(found) == 2
    assert "gmsh" in found[0]
    assert "comparison" in found[1]


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(ROOT)))
def test_imports_point_one_way(path):
    assert _violations(path) == []
