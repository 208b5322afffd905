"""Reliability of the report's result cache (:mod:`comparison._cache`): no entry is taken
on trust.

An entry that cannot be read (a list, a string, a missing field, binary bytes, cut short),
that holds the result of other inputs, or whose value does not match its hash (edited by
hand) is recomputed and replaced, with one warning line naming the file; the next run reads
the replaced entry without a word.  Through ``build_report`` and ``kresling report``: the
published numbers are the computed ones, the exit status 0, and ``results.json`` counts the
recomputed entries (``meta.cache_recomputed``).
"""

from __future__ import annotations

import functools
import json
import math
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from comparison._cache import CACHE_VERSION, ResultCache, sha256_of
from comparison.cli import main

KEY = {"what": "demo", "design": [8, 0.8, 30.0], "state": 1}
VALUE = {"K_B_Nm_per_rad": 2.5, "curve": [0.0, 1.5e-3], "status": "converged"}


class Compute:
    """A ``compute`` for :meth:`ResultCache.get` that counts its calls."""

    def __init__(self, value) -> None:
        self.value = value
        self.calls = 0

    def __call__(self):
        self.calls += 1
        return self.value


def _entry(directory: Path) -> Path:
    (path,) = directory.glob("*.json")
    return path


def _edit(edit: Callable[[dict], object]) -> Callable[[Path], None]:
    """A corruption that rewrites the parsed entry (``edit(doc)`` returns the new JSON)."""

    def apply(path: Path) -> None:
        path.write_text(json.dumps(edit(json.loads(path.read_text()))))

    return apply


def _without(name: str) -> Callable[[dict], dict]:
    return lambda doc: {k: v for k, v in doc.items() if k != name}


def _with_value(**changes) -> Callable[[dict], dict]:
    return lambda doc: {**doc, "value": {**doc["value"], **changes}}


def _value_without(name: str) -> Callable[[dict], dict]:
    return lambda doc: {**doc, "value": {k: v for k, v in doc["value"].items() if k != name}}


CORRUPTIONS = {
    "a list": (lambda p: p.write_text("[1, 2, 3]"), "is not a JSON object (a list)"),
    "a string": (lambda p: p.write_text('"K_B"'), "is not a JSON object (a str)"),
    "a number": (lambda p: p.write_text("3.5"), "is not a JSON object"),
    "binary": (lambda p: p.write_bytes(b"\x89\xfd\x00\xff" * 64), "is not UTF-8 text"),
    "cut short": (lambda p: p.write_text(p.read_text()[:40]), "is not JSON"),
    "empty": (lambda p: p.write_text(""), "is not JSON"),
    "nested deeply": (lambda p: p.write_text("[" * 200_000 + "]" * 200_000), "is not JSON"),
    "no value field": (_edit(_without("value")), "has no value"),
    "no hash field": (_edit(_without("value_sha256")), "has no value_sha256"),
    "the old layout": (
        _edit(lambda doc: {"key": doc["key"], "value": doc["value"]}),
        "has no cache_version",
    ),
    "edited by hand": (_edit(_with_value(K_B_Nm_per_rad=99.0)), "hash of its value"),
    "a string for the value": (_edit(lambda doc: {**doc, "value": "2.5"}), "hash of its value"),
    "a string for a number": (_edit(_with_value(K_B_Nm_per_rad="2.5")), "hash of its value"),
    "a field missing": (_edit(_value_without("K_B_Nm_per_rad")), "hash of its value"),
    "other inputs": (_edit(lambda doc: {**doc, "key": {**doc["key"], "state": 0}}), "other inputs"),
    "another version": (_edit(lambda doc: {**doc, "cache_version": "3"}), "another version"),
    "the input hash": (_edit(lambda doc: {**doc, "key_sha256": "0" * 64}), "hash of its inputs"),
}


@pytest.mark.parametrize("name", list(CORRUPTIONS))
def test_a_corrupt_entry_is_recomputed_replaced_and_said_once(tmp_path, name):
    corrupt, reason = CORRUPTIONS[name]
    directory = tmp_path / "cache"
    ResultCache(directory).get(KEY, Compute(VALUE))
    path = _entry(directory)
    corrupt(path)

    warnings: list[str] = []
    cache = ResultCache(directory, warn=warnings.append)
    assert not cache.has(KEY)  # silent: get() says it
    compute = Compute(VALUE)
    assert cache.get(KEY, compute) == VALUE
    assert compute.calls == 1
    assert (cache.hits, cache.misses, cache.recomputed) == (0, 1, 1)
    assert len(warnings) == 1
    assert str(path) in warnings[0]
    assert reason in warnings[0]
    assert "recomputed" in warnings[0]

    again: list[str] = []
    rerun = ResultCache(directory, warn=again.append)
    assert rerun.has(KEY)
    assert rerun.get(KEY, Compute(None)) == VALUE  # the replaced entry, read back
    assert (rerun.hits, rerun.recomputed, again) == (1, 0, [])


def test_the_default_warning_is_one_stderr_line_naming_the_file(tmp_path, capsys):
    directory = tmp_path / "cache"
    ResultCache(directory).get(KEY, Compute(VALUE))
    path = _entry(directory)
    path.write_bytes(b"\xfd" * 10)
    assert ResultCache(directory).get(KEY, Compute(VALUE)) == VALUE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith(f"kresling: warning: cache entry {path} is not UTF-8 text")


def test_an_entry_holds_the_hashes_of_its_inputs_and_value(tmp_path):
    ResultCache(tmp_path).get(KEY, Compute(VALUE))
    doc = json.loads(_entry(tmp_path).read_text())
    assert doc["cache_version"] == CACHE_VERSION
    assert doc["key"] == KEY
    assert doc["value"] == VALUE
    assert doc["value_sha256"] == sha256_of(VALUE)
    inputs = {k: doc[k] for k in ("cache_version", "code", "key")}
    assert doc["key_sha256"] == sha256_of(inputs)


def test_non_finite_values_are_kept_and_verified(tmp_path):
    value = {"nan": math.nan, "inf": math.inf, "list": [-math.inf, 1.0]}
    ResultCache(tmp_path).get(KEY, Compute(value))
    text = _entry(tmp_path).read_text()
    assert "NaN" in text
    assert "Infinity" in text
    cache = ResultCache(tmp_path, warn=pytest.fail)
    back = cache.get(KEY, Compute(None))
    assert cache.hits == 1
    assert math.isnan(back["nan"])
    assert back["inf"] == math.inf
    assert back["list"][0] == -math.inf


def test_numpy_tuples_and_integer_keys_read_back_as_hits(tmp_path):
    key = {"what": "np", "design": (8, np.float64(0.8)), "n": np.int64(3)}
    value = {
        "a": np.arange(3.0),
        "b": (1, 2),
        "by_state": {1: 2.0, 0: 1.0, 10: 3.0},
        "x": np.float64(0.1),
    }
    ResultCache(tmp_path).get(key, Compute(value))
    cache = ResultCache(tmp_path, warn=pytest.fail)
    back = cache.get(key, Compute(None))
    assert cache.hits == 1
    assert back == {"a": [0.0, 1.0, 2.0], "b": [1, 2], "by_state": {"0": 1.0, "1": 2.0, "10": 3.0},
                    "x": 0.1}  # fmt: skip


def test_no_directory_caches_nothing():
    cache = ResultCache(None, warn=pytest.fail)
    compute = Compute(VALUE)
    assert cache.get(KEY, compute) == VALUE
    assert not cache.has(KEY)
    assert (compute.calls, cache.misses, cache.hits) == (1, 1, 0)


# ------------------------------------------------------- through the report and its CLI
def _table_only():
    from comparison.report import build_report
    from comparison.report.sections import table

    return functools.partial(build_report, sections=[table])


@pytest.fixture(scope="module")
def table_report(tmp_path_factory):
    """The Table section of the quick report without FE, written through ``kresling
    report`` (12 bar-hinge entries in ``.r-cache/quick``)."""
    root = tmp_path_factory.mktemp("cached")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("comparison.report.build_report", _table_only())
        assert (
            main(["report", "--quick", "--no-fe", "--no-progress", "--out", str(root / "r")]) == 0
        )
    doc = json.loads((root / "r" / "results.json").read_text())
    assert doc["meta"]["cache_misses"] == 12
    return root, doc


def _bend_entries(cache: Path) -> list[Path]:
    return sorted(p for p in cache.glob("*.json") if '"what":"bh_bend"' in p.read_text())


@pytest.mark.fe  # the report's figures need matplotlib
def test_the_report_recomputes_corrupt_entries_and_counts_them(
    tmp_path, capsys, monkeypatch, table_report
):
    root, first = table_report
    shutil.copytree(root / ".r-cache", tmp_path / ".r-cache")
    cache = tmp_path / ".r-cache" / "quick"
    edited, binary, listed = _bend_entries(cache)[:3]
    _edit(_with_value(K_B_Nm_per_rad=99.0))(edited)
    binary.write_bytes(b"\x00\xfd" * 100)
    listed.write_text("[1, 2, 3]")
    monkeypatch.setattr("comparison.report.build_report", _table_only())
    argv = ["report", "--quick", "--no-fe", "--no-progress", "--out", str(tmp_path / "r")]

    assert main(argv) == 0
    err = capsys.readouterr().err.strip().splitlines()
    warnings = [line for line in err if line.startswith("kresling: warning: ")]
    assert len(warnings) == 3, err
    assert "Traceback" not in "\n".join(err)
    for path, reason in (
        (edited, "hash of its value"),
        (binary, "not UTF-8"),
        (listed, "not a JSON object"),
    ):
        assert any(str(path) in w and reason in w for w in warnings), (path, warnings)
    doc = json.loads((tmp_path / "r" / "results.json").read_text())
    assert doc["meta"]["cache_recomputed"] == 3
    assert (doc["meta"]["cache_hits"], doc["meta"]["cache_misses"]) == (9, 3)
    assert doc["sections"]["table"]["rows"] == first["sections"]["table"]["rows"]
    assert all(r["bh_K_B1_Nm_per_rad"] != 99.0 for r in doc["sections"]["table"]["rows"])

    assert main(argv) == 0  # replaced: read back without a word
    err = capsys.readouterr().err
    assert "warning" not in err
    doc = json.loads((tmp_path / "r" / "results.json").read_text())
    assert (doc["meta"]["cache_hits"], doc["meta"]["cache_recomputed"]) == (12, 0)
