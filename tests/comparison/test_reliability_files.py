"""Reliability of the output files: no file of the user's replaced, a full disk ends in one
line naming the file, a path that can never work refused before any work.

* **Single files** (``pattern --out``, ``mesh --out``, ``sweep --plot``'s figures, ``arm
  --plot``, ``bend``/``snap --vtk`` and their step files): an existing file is replaced only
  if it carries kresling's mark (:mod:`meshes.files`) or with ``--force``; otherwise exit 2,
  one line naming the option, the file and ``--force``, nothing touched, no work done.
* **Output trees** (``run --out``, ``report --out``): the stamp lists every entry at any
  depth; a file the user added anywhere in the tree is refused.
* **A full disk**: exit 1, one line naming the file, no temporary, 0-byte or half-written
  file.  The disk is a real 2 MB tmpfs filled up to the room the test asks for where this
  process may mount one (root), else a file-size limit (``RLIMIT_FSIZE``, ``SIGXFSZ``
  ignored): the kernel then refuses every write past the room with ``EFBIG``, in Python and
  in C writers (VTK) alike, for any user (``KRESLING_FULL_DISK=limit`` chooses it as root).
* **Paths that can never work** (a name longer than ``NAME_MAX``, a path longer than
  ``PATH_MAX``, ``sweep --out X --plot X``): exit 2 before any work.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import resource
import shutil
import signal
import subprocess
import time
from argparse import Namespace
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

from comparison._io import REPORT_STAMP, RUN_STAMP, atomic_directory, atomic_write_text
from comparison.cli import main
from meshes.files import MARK, has_mark

from .test_cli_snap_fe import _stand_in
from .test_scene import GOOD as SCENE

DESIGN = ["--N", "8", "--lam", "0.8", "--L0", "30"]
MESH = ["mesh", *DESIGN, "--h", "30", "--strip-width", "3", "--min-across", "1"]
SWEEP = ["sweep", "--N", "4", "--lam", "0.8,0.9", "--L0", "15", "--workers", "1"]
SWEEP += ["--no-progress"]
FIGURES = ("sweep_stiffness_ratio.png", "sweep_snap_force.png", "sweep_facet_angle_ratio.png")
VTK_OUTPUTS = "\n[outputs]\nvtk = true\n"
USER = b"the user's own file\n"


def _one_line(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err
    return lines[0]


def _error_line(capsys) -> str:
    """The one error line of a run that failed during the work (after its progress lines)."""
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    lines = captured.err.strip().splitlines()
    assert [x.startswith("kresling:") for x in lines] == [False] * (len(lines) - 1) + [True]
    return lines[-1]


def _says(line: str, *words: str) -> None:
    """The error line names every one of ``words``."""
    missing = [w for w in words if w not in line]
    assert not missing, (missing, line)


def _tree(root: Path) -> dict[str, bytes | None]:
    """Every entry below ``root`` (hidden ones too) with its content (None: a directory)."""
    return {
        p.relative_to(root).as_posix(): None if p.is_dir() else p.read_bytes()
        for p in sorted(root.rglob("*"))
    }


def _never_called(*args, **kwargs):
    raise AssertionError("the work started before the output was checked")


# ----------------------------------------------------------------- a full disk
def _can_mount() -> bool:
    """Root with ``mount``, unless ``KRESLING_FULL_DISK=limit`` asks for the file-size limit."""
    if os.environ.get("KRESLING_FULL_DISK") == "limit":
        return False
    return os.geteuid() == 0 and shutil.which("mount") is not None


@contextlib.contextmanager
def _tmpfs(root: Path, room: int) -> Iterator[Path]:
    """A 2 MB tmpfs at ``root`` with ``room`` bytes free (rounded up to whole pages: at
    least one); yields an empty directory on it."""
    root.mkdir()
    subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(root)],
        check=True,
        capture_output=True,
    )
    try:
        stat = os.statvfs(root)
        page = stat.f_frsize
        with open(root / "filler", "wb") as fh, contextlib.suppress(OSError):
            fh.write(b"\0" * max(0, (stat.f_bavail * page - room) // page * page))
        (root / "d").mkdir()
        yield root / "d"
    finally:
        subprocess.run(["umount", "-l", str(root)], check=False, capture_output=True)


@contextlib.contextmanager
def _file_size_limit(root: Path, room: int) -> Iterator[Path]:
    """Every file written in the block fails past ``room`` bytes (``EFBIG``)."""
    root.mkdir()
    with contextlib.suppress(ImportError):  # its font cache is written on first import
        import matplotlib.font_manager  # noqa: F401
    handler = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (room, hard))
    try:
        yield root
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
        signal.signal(signal.SIGXFSZ, handler)


_MOUNT_WORKS: list[bool] = []


@pytest.fixture
def full_disk(tmp_path) -> Callable[[int], contextlib.AbstractContextManager[Path]]:
    """``full_disk(room)``: a context yielding a directory where a write fails once ``room``
    bytes are used (a tmpfs where it can be mounted, else a file-size limit)."""
    count = iter(range(100))

    def make(room: int) -> contextlib.AbstractContextManager[Path]:
        root = tmp_path / f"disk{next(count)}"
        if not _MOUNT_WORKS:
            probe = tmp_path / "probe"
            try:
                with _tmpfs(probe, 0) if _can_mount() else contextlib.nullcontext():
                    pass
                _MOUNT_WORKS.append(_can_mount())
            except (OSError, subprocess.CalledProcessError):
                _MOUNT_WORKS.append(False)
        return _tmpfs(root, room) if _MOUNT_WORKS[0] else _file_size_limit(root, room)

    return make


NO_ROOM = ("No space left on device", "File too large")
NO_ROOM_RE = "|".join(NO_ROOM)


def _names_no_room(line: str, path: Path | str) -> None:
    assert any(reason in line for reason in NO_ROOM), line
    assert str(path) in line, line


# ----------------------------------------------------------------- 1. data loss: single files
def test_pattern_does_not_replace_a_file_it_did_not_write(tmp_path, capsys, monkeypatch):
    import meshes.pattern

    monkeypatch.setattr(meshes.pattern, "crease_pattern", _never_called)
    keep = tmp_path / "keep.svg"
    keep.write_bytes(USER)
    assert main(["pattern", *DESIGN, "--out", str(keep)]) == 2
    line = _one_line(capsys)
    _says(line, "--out", "keep.svg", "--force")
    assert _tree(tmp_path) == {"keep.svg": USER}


def test_pattern_replaces_its_own_file_and_a_forced_one(tmp_path, capsys):
    out = tmp_path / "cell.svg"
    assert main(["pattern", *DESIGN, "--out", str(out)]) == 0
    assert has_mark(out)
    assert main(["pattern", *DESIGN, "--out", str(out), "--margin", "7"]) == 0
    out.write_bytes(USER)
    assert main(["pattern", *DESIGN, "--out", str(out), "--force"]) == 0
    assert out.read_text().splitlines()[1] == f"<!-- {MARK} -->"
    assert sorted(_tree(tmp_path)) == ["cell.svg"]
    capsys.readouterr()


MESH_FORMATS = (".vtu", ".vtk", ".xdmf", ".msh")


@pytest.mark.fe
@pytest.mark.parametrize("ext", MESH_FORMATS)
def test_mesh_does_not_replace_a_file_it_did_not_write(ext, tmp_path, capsys, monkeypatch):
    import meshes.surface

    monkeypatch.setattr(meshes.surface, "mesh_assembly", _never_called)
    keep = tmp_path / f"keep{ext}"
    keep.write_bytes(USER)
    assert main([*MESH, "--out", str(keep)]) == 2
    line = _one_line(capsys)
    _says(line, "--out", keep.name, "--force")
    assert _tree(tmp_path) == {keep.name: USER}


@pytest.mark.fe
@pytest.mark.parametrize("ext", MESH_FORMATS)
def test_mesh_replaces_its_own_file_and_a_forced_one(ext, tmp_path, capsys):
    import meshio

    out = tmp_path / f"m{ext}"
    out.write_bytes(USER)
    assert main([*MESH, "--out", str(out), "--force"]) == 0
    assert has_mark(out)
    assert main([*MESH, "--out", str(out), "--states", "10"]) == 0  # its own file now
    assert has_mark(out)
    if ext != ".vtk":  # meshio cannot read VTK 4.2 binary; pyvista can
        assert len(meshio.read(out).points) > 0
    else:
        import pyvista as pv

        assert pv.read(out).n_cells > 0
    assert sorted(_tree(tmp_path)) == [out.name]
    capsys.readouterr()


def test_sweep_plot_does_not_replace_the_users_figure(tmp_path, capsys):
    figs = tmp_path / "figs"
    figs.mkdir()
    (figs / FIGURES[0]).write_bytes(USER)
    (figs / "notes.txt").write_bytes(USER)
    before = _tree(tmp_path)
    assert main([*SWEEP, "--out", str(tmp_path / "s.csv"), "--plot", str(figs)]) == 2
    line = _one_line(capsys)
    _says(line, "--plot", FIGURES[0], "--force")
    assert _tree(tmp_path) == before  # no CSV: refused before any design was computed


@pytest.mark.fe  # matplotlib
def test_sweep_plot_replaces_its_own_figures_and_forced_ones(tmp_path, capsys):
    figs = tmp_path / "figs"
    figs.mkdir()
    (figs / "notes.txt").write_bytes(USER)
    argv = [*SWEEP, "--out", str(tmp_path / "s.csv"), "--plot", str(figs)]
    assert main(argv) == 0
    assert all(has_mark(figs / name) for name in FIGURES)
    assert main(argv) == 0
    (figs / FIGURES[1]).write_bytes(USER)
    assert main([*argv, "--force"]) == 0
    assert all(has_mark(figs / name) for name in FIGURES)
    assert (figs / "notes.txt").read_bytes() == USER
    assert sorted(p.name for p in figs.iterdir()) == sorted([*FIGURES, "notes.txt"])
    capsys.readouterr()


@pytest.mark.fe  # matplotlib
def test_arm_plot_does_not_replace_a_file_it_did_not_write(tmp_path, capsys):
    keep = tmp_path / "arm.png"
    keep.write_bytes(USER)
    argv = ["arm", "--config", "101", "--dl", "8", "--plot", str(keep)]
    assert main(argv) == 2
    line = _one_line(capsys)
    _says(line, "--plot", "arm.png", "--force")
    assert _tree(tmp_path) == {"arm.png": USER}
    assert main([*argv, "--force"]) == 0
    assert has_mark(keep)
    assert main(argv) == 0  # its own file now
    capsys.readouterr()


def test_sweep_plot_never_opens_a_pipe_of_a_figures_name(tmp_path, capsys):
    figs = tmp_path / "figs"
    figs.mkdir()
    os.mkfifo(figs / FIGURES[1])
    assert main([*SWEEP, "--out", str(tmp_path / "s.csv"), "--plot", str(figs)]) == 2
    _says(_one_line(capsys), "--plot", FIGURES[1], "--force")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs"]


@pytest.mark.fe  # matplotlib
@pytest.mark.parametrize("fmt", ["png", "pdf", "svg"])
def test_figures_carry_the_mark_in_their_metadata(fmt, tmp_path):
    from matplotlib.figure import Figure

    from meshes.files import figure_metadata

    fig = Figure()
    fig.subplots().plot(np.arange(2000.0))
    fig.savefig(tmp_path / f"f.{fmt}", format=fmt, metadata=figure_metadata(fmt))
    assert has_mark(tmp_path / f"f.{fmt}")
    Figure().savefig(tmp_path / f"g.{fmt}", format=fmt)
    assert not has_mark(tmp_path / f"g.{fmt}")


@pytest.mark.parametrize("command", ["bend", "snap"])
@pytest.mark.parametrize("user_file", ["out.pvd", "out_steps/out_001.vtu"])
def test_fe_vtk_does_not_replace_the_users_time_series(command, user_file, tmp_path, capsys):
    (tmp_path / "out_steps").mkdir()
    (tmp_path / user_file).write_bytes(USER)
    before = _tree(tmp_path)
    state = ["--state", "1"] if command == "bend" else []
    argv = [command, "--model", "shell-fe", *DESIGN, *state, "--vtk", str(tmp_path / "out.pvd")]
    assert main(argv) == 2
    line = _one_line(capsys)
    _says(line, "--vtk", Path(user_file).name, "--force")
    assert _tree(tmp_path) == before


def test_fe_vtk_check_passes_own_files_other_names_and_force(tmp_path):
    from comparison.commands.bend import check_vtk

    steps = tmp_path / "out_steps"
    steps.mkdir()
    (steps / "notes.txt").write_bytes(USER)  # not a step file: never touched
    args = Namespace(model="shell-fe", linear=False, vtk=str(tmp_path / "out.pvd"), force=False)
    check_vtk(args)
    (steps / "out_000.vtu").write_text(f"<?xml version='1.0'?>\n<!-- {MARK} -->\n")
    check_vtk(args)
    (steps / "out_001.vtu").write_bytes(USER)
    with pytest.raises(ValueError, match="--force"):
        check_vtk(args)
    check_vtk(Namespace(**{**vars(args), "force": True}))


@pytest.mark.fe
def test_time_series_removes_only_its_own_stale_steps(tmp_path):
    import meshio

    from meshes.writers import write, write_time_series

    mesh = meshio.Mesh(np.eye(3), [("triangle", np.array([[0, 1, 2]]))])
    steps = tmp_path / "out_steps"
    steps.mkdir()
    write(steps / "out_005.vtu", mesh)  # an earlier, longer series of kresling
    (steps / "out_007.vtu").write_bytes(USER)  # the user's, of a step file's name
    write_time_series(tmp_path / "out.pvd", [mesh, mesh], [0.0, 1.0])
    assert sorted(p.name for p in steps.iterdir()) == ["out_000.vtu", "out_001.vtu", "out_007.vtu"]
    assert (steps / "out_007.vtu").read_bytes() == USER
    assert has_mark(tmp_path / "out.pvd")


def test_snap_checkpoint_of_the_user_is_refused_before_any_work(tmp_path, capsys):
    keep = tmp_path / "c.npz"
    keep.write_bytes(USER)
    argv = ["snap", "--model", "shell-fe", *DESIGN, "--checkpoint", str(keep)]
    assert main(argv) == 2
    assert "c.npz" in _one_line(capsys)
    assert _tree(tmp_path) == {"c.npz": USER}


# ----------------------------------------------------------------- 2. data loss: output trees
def _stamped(root: Path, stamp: str, files: dict[str, str], version: int = 2) -> Path:
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    listing = sorted({*files, *(str(Path(f).parent) for f in files if "/" in f)})
    if version == 1:
        listing = sorted({f.split("/")[0] for f in files})
    head = f"{stamp.lstrip('.')} output, stamp version {version}"
    (root / stamp).write_text("\n".join([head, *listing]) + "\n")
    return root


def _newer_than(path: Path, reference: Path) -> None:
    """Write ``path`` until its ctime is later than ``reference``'s (coarse clocks)."""
    for _ in range(200):
        path.write_bytes(USER)
        if path.lstat().st_ctime > reference.lstat().st_ctime:
            return
        time.sleep(0.01)
    raise AssertionError("the clock did not advance")


@pytest.mark.fe  # the scene's vtk/ output needs meshio
def test_run_rerun_keeps_a_users_file_in_a_subdirectory(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE + VTK_OUTPUTS)
    out = tmp_path / "rr"
    assert main(["run", str(scene), "--out", str(out)]) == 0
    listed = (out / RUN_STAMP).read_text().splitlines()
    assert listed[0].endswith("stamp version 2")
    assert "vtk" in listed
    assert any(e.startswith("vtk/") for e in listed)
    (out / "vtk" / "my_notes.txt").write_bytes(USER)
    before = _tree(tmp_path)
    capsys.readouterr()
    assert main(["run", str(scene), "--out", str(out)]) == 2
    line = _one_line(capsys)
    _says(line, "--out", "vtk/my_notes.txt")
    assert _tree(tmp_path) == before
    (out / "vtk" / "my_notes.txt").unlink()
    assert main(["run", str(scene), "--out", str(out)]) == 0
    capsys.readouterr()


def test_report_rerun_keeps_a_users_file_in_a_subdirectory(tmp_path, capsys):
    out = _stamped(
        tmp_path / "rn",
        REPORT_STAMP,
        {"index.html": "old", "figures/moment_angle.png": "png", "vtk/a.vtu": "vtu"},
    )
    (out / "figures" / "my_annotations.txt").write_bytes(USER)
    (out / "vtk" / "mine").mkdir()  # a directory of the user's counts too
    before = _tree(tmp_path)
    argv = ["report", "--quick", "--no-fe", "--no-progress", "--no-cache", "--out", str(out)]
    assert main(argv) == 2
    line = _one_line(capsys)
    _says(line, "figures/my_annotations.txt", "vtk/mine")
    assert _tree(tmp_path) == before


def test_stamp_lists_every_entry_of_the_tree(tmp_path):
    with atomic_directory(tmp_path / "r") as tmp:
        (tmp / "a" / "b").mkdir(parents=True)
        (tmp / "a" / "b" / "c.txt").write_text("1")
        (tmp / "x").write_text("2")
    listed = (tmp_path / "r" / REPORT_STAMP).read_text().splitlines()
    assert listed == ["kresling-report output, stamp version 2", "a", "a/b", "a/b/c.txt", "x"]
    (tmp_path / "r" / "a" / "b" / "d.txt").write_text("mine")
    with pytest.raises(ValueError, match=r"a/b/d\.txt"), atomic_directory(tmp_path / "r"):
        pass
    assert (tmp_path / "r" / "a" / "b" / "d.txt").read_text() == "mine"


def test_version_1_stamp_accepts_nested_entries_older_than_the_stamp(tmp_path):
    out = _stamped(tmp_path / "r", RUN_STAMP, {"results.json": "{}", "vtk/a.vtu": "x"}, 1)
    with atomic_directory(out, RUN_STAMP) as tmp:  # older kresling's own tree: replaced
        (tmp / "results.json").write_text("{}")
    assert sorted(_tree(out)) == [RUN_STAMP, "results.json"]


def test_version_1_stamp_refuses_nested_entries_newer_than_the_stamp(tmp_path):
    out = _stamped(tmp_path / "r", RUN_STAMP, {"results.json": "{}", "vtk/a.vtu": "x"}, 1)
    _newer_than(out / "vtk" / "my_notes.txt", out / RUN_STAMP)
    before = _tree(out)
    with pytest.raises(ValueError, match=r"vtk/my_notes\.txt"), atomic_directory(out, RUN_STAMP):
        pass
    assert _tree(out) == before


# ----------------------------------------------------------------- 3. a full disk
# The directory of ``full_disk`` is checked inside its block: a tmpfs is gone after it.
def test_pattern_full_disk_one_line_and_nothing_left(full_disk, capsys):
    with full_disk(4096) as d:
        out = d / "p.svg"
        assert main(["pattern", *DESIGN, "--out", str(out)]) == 1
        assert _tree(d) == {}
    _names_no_room(_one_line(capsys), out)


def test_pattern_full_disk_keeps_the_previous_file(full_disk, capsys):
    old = f"<?xml version='1.0'?>\n<!-- {MARK} -->\n<svg/>\n".encode()
    with full_disk(4096) as d:
        out = d / "p.svg"
        out.write_bytes(old)
        assert main(["pattern", *DESIGN, "--out", str(out)]) == 1
        assert _tree(d) == {"p.svg": old}
    _names_no_room(_one_line(capsys), out)


@pytest.mark.fe
@pytest.mark.parametrize("ext", MESH_FORMATS)
def test_mesh_full_disk_one_line_and_nothing_left(ext, full_disk, capsys):
    import meshes.surface  # noqa: F401 (gmsh loaded before the disk fills)

    with full_disk(4096) as d:
        out = d / f"m{ext}"
        assert main([*MESH, "--out", str(out)]) == 1
        assert _tree(d) == {}
    _names_no_room(_one_line(capsys), out)


def test_run_full_disk_one_line_and_nothing_left(full_disk, tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    with full_disk(1024) as d:
        out = d / "rr"
        assert main(["run", str(scene), "--out", str(out)]) == 1
        assert _tree(d) == {}
    _names_no_room(_error_line(capsys), f"{out}/")


REPORT = ["report", "--quick", "--no-fe", "--no-progress"]


@pytest.mark.fe  # matplotlib
def test_report_full_disk_in_the_cache(full_disk, tmp_path, capsys):
    out = tmp_path / "rn"
    with full_disk(1024) as d:
        (tmp_path / ".rn-cache").symlink_to(d)  # the cache beside --out, on the full disk
        assert main([*REPORT, "--out", str(out)]) == 1
        entries = [p for p in d.rglob("*") if p.is_file()]
        assert not [p for p in entries if p.name.startswith(".")]  # no temporary file
        for entry in entries:  # each one whole
            assert "value" in json.loads(entry.read_text())
    _names_no_room(_error_line(capsys), f"{os.path.realpath(tmp_path)}/.rn-cache/")
    assert not out.exists()
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".rn.")]


@pytest.mark.fe  # matplotlib
def test_report_full_disk_in_the_pictures(full_disk, capsys):
    with full_disk(20_000) as d:
        out = d / "rn"
        assert main([*REPORT, "--no-cache", "--out", str(out)]) == 1
        assert _tree(d) == {}
    _names_no_room(_error_line(capsys), f"{os.path.realpath(out)}/")


@pytest.mark.fe  # matplotlib
def test_sweep_plot_full_disk_one_line_and_nothing_left(full_disk, tmp_path, capsys):
    csv = tmp_path / "s.csv"
    with full_disk(4096) as d:
        figs = d / "figs"
        assert main([*SWEEP, "--out", str(csv), "--plot", str(figs)]) == 1
        assert _tree(d) == {"figs": None}
    captured = capsys.readouterr()
    assert "2 designs" in captured.out  # the sweep is done and kept
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    _names_no_room(lines[0], figs / FIGURES[0])
    from comparison.studies.sweep import read_sweep

    assert len(read_sweep(csv)[1]) == 2


def test_atomic_write_text_full_disk_names_the_file(full_disk):
    with full_disk(1024) as d:
        with pytest.raises(OSError, match=NO_ROOM_RE) as info:
            atomic_write_text(d / "results.json", "x" * 100_000)
        assert _tree(d) == {}
    assert info.value.errno in (errno.ENOSPC, errno.EFBIG)
    assert info.value.filename == str(d / "results.json")


def _filling_writer(path: Path, mesh) -> None:
    """A ``.vtu`` writer whose disk fills after 1000 bytes, as a real write fails (no name)."""
    with open(path, "wb") as fh:
        fh.write(b"<?xml" + b"\0" * 995)
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.fe
def test_fe_bend_vtk_full_disk_prints_K_B_then_fails_on_the_file(tmp_path, capsys):
    from meshes.writers import registered_writer

    out = tmp_path / "lin.vtu"
    argv = ["bend", "--model", "shell-fe", "--linear", *DESIGN, "--state", "1"]
    argv += ["--h", "48", "--strip-width", "3", "--vtk", str(out)]
    with registered_writer(".vtu", _filling_writer):
        assert main(argv) == 1
    captured = capsys.readouterr()
    assert "K_B = " in captured.out
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    _names_no_room(lines[0], out)
    assert _tree(tmp_path) == {}


def _nonlinear_result():
    from shell_fe.kresling.bend_nl import FENonlinearBendResult

    y = np.array([0.0, 1e-3, 2e-3])
    L = 0.11
    return FENonlinearBendResult(
        state=1,
        K_B=2.0,
        K_B_tangent=2.0,
        K_B_secant=2.0,
        y=y,
        force=y * 2.0 / L**2,
        moment=y * 2.0 / L,
        angle=np.arctan(y / L),
        module_length=L,
        n_dofs=100,
        h=0.032,
        strip_width=0.003,
        newton_iterations=6,
        cutbacks=0,
        negative_pivots=np.zeros(3, dtype=int),
        runtime=1.0,
        timings={},
    )


@pytest.mark.fe
def test_fe_nonlinear_bend_vtk_not_written_prints_the_result_first(tmp_path, capsys, monkeypatch):
    import shell_fe.kresling.bend_nl as mod
    from meshes.files import OutputNotWritten

    out = tmp_path / "out.pvd"

    def written_to_a_full_disk(design, state, **kw):
        assert kw["vtk_path"] == str(out)
        error = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(out))
        raise OutputNotWritten(error, _nonlinear_result())

    monkeypatch.setattr(mod, "kresling_bend_fe_nonlinear", written_to_a_full_disk)
    argv = ["bend", "--model", "shell-fe", *DESIGN, "--state", "1", "--vtk", str(out), "--json"]
    assert main(argv) == 1
    captured = capsys.readouterr()
    payload = json.loads(captured.out)
    assert payload["K_B_Nm_per_rad"] == 2.0
    assert payload["vtk"] is None
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    _names_no_room(lines[0], out)


def _snap_result():
    """A stand-in FE snap result (the one of the FE snap command's tests)."""
    return _stand_in(h=0.032, strip_width=0.001)


@pytest.mark.fe
def test_fe_snap_vtk_not_written_prints_the_result_first(tmp_path, capsys, monkeypatch):
    import shell_fe.kresling.snap as mod
    from meshes.files import OutputNotWritten

    out = tmp_path / "snap.pvd"

    def written_to_a_full_disk(design, **kw):
        error = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(out))
        raise OutputNotWritten(error, _snap_result())

    monkeypatch.setattr(mod, "kresling_snap_fe", written_to_a_full_disk)
    assert main(["snap", "--model", "shell-fe", *DESIGN, "--vtk", str(out)]) == 1
    captured = capsys.readouterr()
    assert "F_snap = 2 N" in captured.out
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    _names_no_room(lines[0], out)


@pytest.mark.fe
def test_time_series_full_disk_leaves_nothing(full_disk):
    import meshio

    from meshes.writers import write_time_series

    small = meshio.Mesh(np.eye(3), [("triangle", np.array([[0, 1, 2]]))])
    points = np.random.default_rng(0).random((5000, 3))  # ~100 kB: does not compress
    big = meshio.Mesh(points, [("triangle", np.arange(15000).reshape(-1, 3) % 5000)])
    with full_disk(20_000) as d:
        with pytest.raises(OSError, match=NO_ROOM_RE) as info:
            write_time_series(d / "out.pvd", [small, small, big], [0.0, 1.0, 2.0])
        assert _tree(d) == {}  # the two steps written before are removed again
    assert info.value.filename == str(d / "out_steps" / "out_002.vtu")


def _checkpoint_arrays(n: int) -> dict[str, np.ndarray]:
    return {"fingerprint": np.array("f"), "w": np.arange(float(n))}


@pytest.mark.fe
def test_snap_checkpoint_full_disk_keeps_the_previous_checkpoint(full_disk):
    from mpi4py import MPI

    from shell_fe.continuation import checkpoint as snap_checkpoint

    with full_disk(20_000) as d:
        path = d / "c.npz"
        snap_checkpoint.write(MPI.COMM_WORLD, path, **_checkpoint_arrays(100))
        before = path.read_bytes()
        with pytest.raises(OSError, match=NO_ROOM_RE) as info:
            snap_checkpoint.write(MPI.COMM_WORLD, path, **_checkpoint_arrays(100_000))
        assert _tree(d) == {"c.npz": before}
    assert info.value.filename == str(path)


@pytest.mark.fe
def test_fe_snap_checkpoint_full_disk_one_line(full_disk, capsys, monkeypatch):
    from mpi4py import MPI

    import shell_fe.kresling.snap as mod
    from shell_fe.continuation import checkpoint as snap_checkpoint

    def snap_writing_its_checkpoint(design, checkpoint, **kw):
        snap_checkpoint.write(MPI.COMM_WORLD, checkpoint, **_checkpoint_arrays(100_000))
        raise AssertionError("the checkpoint was written on a full disk")

    monkeypatch.setattr(mod, "kresling_snap_fe", snap_writing_its_checkpoint)
    with full_disk(4096) as d:
        ck = d / "c.npz"
        assert main(["snap", "--model", "shell-fe", *DESIGN, "--checkpoint", str(ck)]) == 1
        assert _tree(d) == {}
    _names_no_room(_one_line(capsys), ck)


# ----------------------------------------------------------------- 4. paths that never work
LONG_NAME = "a" * 300
LONG_PATH = "/".join(["b" * 200] * 25)


def _commands(out: str, scene: Path) -> dict[str, list[str]]:
    return {
        "pattern": ["pattern", *DESIGN, "--out", f"{out}.svg"],
        "mesh": ["mesh", *DESIGN, "--out", f"{out}.vtu"],
        "run": ["run", str(scene), "--out", out],
        "report": [*REPORT, "--no-cache", "--out", out],
        "sweep --out": [*SWEEP, "--out", f"{out}.csv"],
        "sweep --plot": [*SWEEP, "--out", "s.csv", "--plot", out],
        "arm --plot": ["arm", "--config", "101", "--dl", "8", "--plot", f"{out}.png"],
    }


@pytest.mark.parametrize("too_long", [LONG_NAME, LONG_PATH], ids=["NAME_MAX", "PATH_MAX"])
@pytest.mark.parametrize("command", list(_commands("x", Path("s.toml"))))
def test_a_path_that_can_never_work_is_bad_input(command, too_long, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scene = tmp_path / "s.toml"
    scene.write_text(SCENE)
    before = _tree(tmp_path)
    assert main(_commands(too_long, scene)[command]) == 2
    line = _one_line(capsys)
    assert "can never be written" in line, line
    assert ("--plot" if "--plot" in command else "--out") in line, line
    assert len(line) < 400
    assert _tree(tmp_path) == before


@pytest.mark.parametrize("plot", ["X", "X/.", "X/sweep_snap_force.png"])
def test_sweep_out_and_plot_the_same_path_is_refused(plot, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = plot if plot.endswith(".png") else "X"
    plot_dir = "X" if plot.endswith(".png") else plot
    assert main([*SWEEP, "--out", out, "--plot", plot_dir]) == 2
    line = _one_line(capsys)
    _says(line, "--out", "--plot", "same path")
    assert _tree(tmp_path) == {}
