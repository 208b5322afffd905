"""No FE snap checkpoint is taken on trust (:mod:`shell_fe.continuation.checkpoint`).

A file cut short, one without an expected array, one of another format, and one whose
arrays have another shape or type or hold a NaN or an infinity (the displacement history
above all) is refused by :func:`load` and :func:`read` with a :class:`CheckpointError`
naming the file and what is wrong, and by ``kresling snap --model shell-fe --checkpoint``
with that one line and exit status 2 before any work.  Unit tests of the loader on
checkpoints laid out as ``kresling_snap_fe`` writes them: no FE run is needed.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from comparison.cli import EXIT_USAGE, main
from shell_fe.continuation.checkpoint import ARRAYS, CheckpointError, check_file, load, read, write

FINGERPRINT = "ab" * 32
DESIGN = ["--N", "8", "--lam", "0.8", "--L0", "30"]


class SerialComm:
    """The part of an MPI communicator the checkpoint files use, on one rank."""

    rank = 0
    size = 1

    @staticmethod
    def bcast(value, root=0):
        return value


def _arrays(**changes) -> dict:
    """The arrays of a checkpoint in the arc-length phase, as ``kresling_snap_fe`` saves
    them (a 6-cell table of width 27; three states), with ``changes``."""
    rng = np.random.default_rng(1)
    w = rng.normal(size=(6, 27))
    arrays = dict(
        fingerprint=FINGERPRINT,
        w=w,
        lam=0.4,
        dw=1e-3 * w,
        dlam=0.01,
        dl=2.5e-3,
        r_ref=1.0,
        u=np.array([0.0, 1e-3, 2e-3]),
        F=np.array([0.0, 0.8, 1.4]),
        negative_pivots=np.array([0, 0, 1]).astype(int),
        energies=rng.uniform(size=(3, 4, 2)),
        switches=json.dumps([{"u_mm": 2.0, "converged": True}]),
        iterations=17,
        cutbacks=1,
        arc_steps=2,
        track=json.dumps({"best": 2e-3, "back": 0, "end": False}),
        dl_good=2.5e-3,
    )
    arrays.update(changes)
    return {k: v for k, v in arrays.items() if v is not None}


def _write(path: Path, **changes) -> Path:
    write(SerialComm(), path, **_arrays(**changes))
    return path


def _refused(path: Path, *words: str) -> str:
    with pytest.raises(CheckpointError) as info:
        load(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"checkpoint {path}: ")
    assert message.endswith("remove it or choose another --checkpoint path")
    for word in words:
        assert word in message, (word, message)
    with pytest.raises(CheckpointError, match="remove it or choose another --checkpoint"):
        read(SerialComm(), path, FINGERPRINT)
    with pytest.raises(CheckpointError):
        check_file(path)
    return message


def test_a_sound_checkpoint_is_read_back(tmp_path):
    path = _write(tmp_path / "c.npz")
    ck = read(SerialComm(), path, FINGERPRINT)
    assert set(ck) == set(ARRAYS)
    np.testing.assert_array_equal(ck["u"], _arrays()["u"])
    check_file(path)
    assert read(SerialComm(), tmp_path / "none.npz", FINGERPRINT) is None
    check_file(tmp_path / "none.npz")  # a new checkpoint


DISPLACEMENT_PHASE = {"best": 0.0, "back": 0, "end": False, "mode": "displacement", "du": 1e-4}


@pytest.mark.parametrize(
    "changes",
    [
        {"dw": np.zeros(0)},  # no increment to resume (after a branch switch)
        {"dl": math.nan, "r_ref": math.nan},  # no arc length to resume (the first save)
        {"dl": math.nan, "r_ref": 0.0},
        {"energies": np.zeros(0)},
        {"switches": "[]"},
        {"track": json.dumps({**DISPLACEMENT_PHASE, "disp_steps": 2})},
    ],
)
def test_the_states_the_snap_writes_are_accepted(tmp_path, changes):
    assert set(load(_write(tmp_path / "c.npz", **changes))) == set(ARRAYS)


def test_another_fingerprint_is_refused(tmp_path):
    path = _write(tmp_path / "c.npz")
    with pytest.raises(CheckpointError, match="fingerprint differs") as info:
        read(SerialComm(), path, "cd" * 32)
    assert str(path) in str(info.value)


@pytest.mark.parametrize("keep", [0.5, 0.9, 0.1])
def test_a_file_cut_short_is_refused(tmp_path, keep):
    path = _write(tmp_path / "c.npz")
    data = path.read_bytes()
    path.write_bytes(data[: int(keep * len(data))])
    _refused(path, "cannot be read")


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (b"", ("cannot be read",)),
        (b"not a checkpoint\n", ("cannot be read",)),
        (b"\x93NUMPY", ("cannot be read",)),
    ],
)
def test_a_file_of_another_format_is_refused(tmp_path, content, words):
    path = tmp_path / "c.npz"
    path.write_bytes(content)
    _refused(path, *words)


def test_a_single_array_file_is_refused(tmp_path):
    path = tmp_path / "c.npz"
    with open(path, "wb") as f:
        np.save(f, np.zeros(3))
    _refused(path, "not a .npz archive")


def test_a_pickled_array_is_refused(tmp_path):
    path = tmp_path / "c.npz"
    with open(path, "wb") as f:
        np.savez(f, **{**_arrays(), "track": np.array([{"best": 0.0}], dtype=object)})
    _refused(path, "cannot be read")


@pytest.mark.parametrize("name", ARRAYS)
def test_a_missing_array_is_refused(tmp_path, name):
    path = tmp_path / "c.npz"
    with open(path, "wb") as f:
        np.savez(f, **{k: v for k, v in _arrays().items() if k != name})
    _refused(path, f"has no array {name!r}")


def _nan_at(name: str, index=0):
    a = np.array(_arrays()[name], dtype=float)
    a.flat[index] = math.nan
    return a


BAD = [
    # the histories: NaN or infinity, another length, another type
    ({"u": _nan_at("u")}, ("u (displacements) holds 1 NaN or infinite value of 3",)),
    ({"u": np.full(3, math.nan)}, ("u (displacements) holds 3 NaN or infinite values",)),
    ({"u": np.array([0.0, math.inf, 1.0])}, ("u (displacements)",)),
    ({"F": _nan_at("F", 2)}, ("F (forces) holds 1 NaN",)),
    ({"F": np.zeros(2)}, ("F is not a history of forces of the length of u",)),
    ({"u": np.zeros(0), "F": np.zeros(0), "negative_pivots": np.zeros(0, int)}, ("u is not",)),
    ({"u": np.array(["a", "b", "c"])}, ("u is not a history of displacements",)),
    ({"negative_pivots": np.array([0.0, 0.0, 1.0])}, ("negative_pivots is not",)),
    ({"negative_pivots": np.array([0, -1, 0])}, ("negative_pivots is not",)),
    ({"negative_pivots": np.array([0, 0])}, ("negative_pivots is not",)),
    ({"energies": _nan_at("energies", 5)}, ("energies holds 1 NaN",)),
    ({"energies": 3.0}, ("energies is not an array",)),
    # the states
    ({"w": _nan_at("w", 7)}, ("w holds 1 NaN or infinite value of 162",)),
    ({"w": np.zeros(5)}, ("w is not a table of floats",)),
    ({"w": np.zeros((6, 27), dtype=int)}, ("w is not a table of floats",)),
    ({"dw": _nan_at("dw")}, ("dw holds 1 NaN",)),
    ({"dw": np.zeros((5, 27))}, ("dw is not empty or a table of the shape of w (6, 27)",)),
    # the scalars and counts
    ({"lam": math.nan}, ("lam is nan, not a finite number",)),
    ({"dlam": math.inf}, ("dlam is inf",)),
    ({"dl_good": math.nan}, ("dl_good is nan",)),
    ({"dl": math.inf}, ("dl is inf", "NaN expected")),
    ({"r_ref": math.nan}, ("r_ref is nan",)),  # with a finite dl
    ({"lam": np.zeros(2)}, ("lam is not a number",)),
    ({"lam": "0.4"}, ("lam is not a number",)),
    ({"iterations": -3}, ("iterations is not a count",)),
    ({"cutbacks": 1.5}, ("cutbacks is not a count",)),
    ({"arc_steps": np.array([1, 2])}, ("arc_steps is not a count",)),
    # the texts
    ({"fingerprint": 7}, ("fingerprint is not a text",)),
    ({"switches": "[{"}, ("switches is not JSON",)),
    ({"switches": "{}"}, ("switches is not a JSON list",)),
    ({"track": "[]"}, ("track is not a JSON object",)),
    ({"track": np.array([1.0])}, ("track is not a text",)),
    ({"track": json.dumps({"best": math.nan, "back": 0})}, ("track holds a NaN or infinite best",)),
]


@pytest.mark.parametrize(("changes", "words"), BAD, ids=[str(i) for i in range(len(BAD))])
def test_an_array_of_another_shape_type_or_with_nan_is_refused(tmp_path, changes, words):
    _refused(_write(tmp_path / "c.npz", **changes), *words)


def test_a_nan_history_is_never_carried_forward(tmp_path):
    """The case of the report: the displacement history NaN, the rest sound."""
    path = _write(tmp_path / "c.npz", u=np.full(3, math.nan))
    with pytest.raises(ValueError, match="u \\(displacements\\) holds 3 NaN"):
        read(SerialComm(), path, FINGERPRINT)


def test_every_rank_raises_what_rank_0_found(tmp_path):
    path = tmp_path / "c.npz"
    path.write_bytes(b"PK\x03\x04 cut")
    with pytest.raises(CheckpointError) as on_rank_0:
        read(SerialComm(), path, FINGERPRINT)
    sent = []

    class Rank1:
        rank = 1
        size = 2

        @staticmethod
        def bcast(value, root=0):
            sent.append(value)
            return str(on_rank_0.value)

    with pytest.raises(CheckpointError) as on_rank_1:
        read(Rank1(), path, FINGERPRINT)
    assert str(on_rank_1.value) == str(on_rank_0.value)
    assert sent == [None]  # rank 1 does not read the file


# -------------------------------------------------------------------- the command line
class WorkStarted(Exception):
    """Raised where the FE snap would start (after every check of the command)."""


def _no_work(monkeypatch):
    import shell_fe.availability

    def require_fe():
        raise WorkStarted

    monkeypatch.setattr(shell_fe.availability, "require_fe", require_fe)


CLI_CASES = {
    "cut short": lambda p: p.write_bytes(_write(p).read_bytes()[:300]),
    "no array u": lambda p: np.savez(p, **{k: v for k, v in _arrays().items() if k != "u"}),
    "NaN displacements": lambda p: _write(p, u=np.full(3, math.nan)),
    "empty": lambda p: p.write_bytes(b""),
}


@pytest.mark.parametrize("name", list(CLI_CASES))
def test_snap_refuses_a_bad_checkpoint_before_any_work(tmp_path, capsys, monkeypatch, name):
    path = tmp_path / "c.npz"
    CLI_CASES[name](path)
    before = path.read_bytes()
    _no_work(monkeypatch)
    argv = ["snap", "--model", "shell-fe", *DESIGN, "--checkpoint", str(path)]
    assert main(argv) == EXIT_USAGE
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert lines[0].startswith(f"kresling: error: checkpoint {path}: ")
    assert lines[0].endswith("remove it or choose another --checkpoint path")
    assert path.read_bytes() == before  # the user's file untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.npz"]


def test_snap_goes_on_with_a_sound_or_new_checkpoint(tmp_path, monkeypatch):
    _no_work(monkeypatch)
    for path in (_write(tmp_path / "c.npz"), tmp_path / "new.npz"):
        with pytest.raises(WorkStarted):
            main(["snap", "--model", "shell-fe", *DESIGN, "--checkpoint", str(path)])


# ------------------------------------------------------- a checkpoint the FE snap wrote
SNAP = dict(stroke_factor=0.62, n_steps=20, h=48e-3, strip_along=24e-3, vertex_size=None)


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """(design, checkpoint path) of an FE snap stopped after one arc-length step."""
    from dataclasses import replace

    import dolfinx_solver  # noqa: F401

    from bar_hinge.design import KreslingDesign
    from shell_fe.kresling.snap import default_arc_options, kresling_snap_fe

    design = KreslingDesign.from_mm(8, 30.0, 30.0, 0.8)
    path = tmp_path_factory.mktemp("ck") / "snap.npz"
    arc = replace(default_arc_options(), max_steps=1)
    kresling_snap_fe(design, **SNAP, arc=arc, checkpoint=path, allow_partial=True)
    return design, path


def test_the_snap_resumes_only_from_a_sound_checkpoint(written, tmp_path):
    from shell_fe.kresling.snap import kresling_snap_fe

    design, path = written
    ck = load(path)  # what the snap writes passes every check
    assert set(ck) == set(ARRAYS)
    nan = tmp_path / "nan.npz"
    with open(nan, "wb") as f:
        np.savez(f, **{**ck, "u": np.full_like(ck["u"], math.nan)})
    cut = tmp_path / "cut.npz"
    cut.write_bytes(path.read_bytes()[:2000])
    for bad, words in ((nan, r"u \(displacements\) holds"), (cut, "cannot be read")):
        before = bad.read_bytes()
        with pytest.raises(CheckpointError, match=words):
            kresling_snap_fe(design, **SNAP, checkpoint=bad, allow_partial=True)
        assert bad.read_bytes() == before  # never carried forward, never replaced
