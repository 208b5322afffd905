"""Shared helpers of the characterisation tests (``test_characterisation_*.py``): the JSON
references under ``tests/shell_fe/data/``, their regeneration and the comparison at
:data:`RTOL`.

A reference file holds, per case, the exact settings of the run and its recorded result.
The default run only compares; with ``KRESLING_REGENERATE=1`` in the environment a test
first writes its case's result into the file (the other cases are kept), then compares
(trivially).  Regenerate only on purpose: the point of these tests is that the
references do not change.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import numpy as np

#: Relative tolerance of every real value.
RTOL = 1e-8
#: Where the reference value is exactly 0 (the unloaded state): absolute tolerance as a
#: fraction of the largest magnitude of the same quantity (no floor on nonzero values).
ZERO_FLOOR = 1e-12

DATA = Path(__file__).resolve().parent / "data"


def regenerating() -> bool:
    """Whether ``KRESLING_REGENERATE=1``: the tests write their references first."""
    return os.environ.get("KRESLING_REGENERATE") == "1"


def plain(value):
    """``value`` with numpy scalars and arrays as JSON types (lists, int, float, bool)."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def dumps(obj, indent: int = 0) -> str:
    """JSON with one key per line and every list of numbers on one line."""
    pad = " " * indent
    if isinstance(obj, dict) and obj:
        items = [f"{pad} {json.dumps(k)}: {dumps(v, indent + 1)}" for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list) and any(isinstance(v, dict) for v in obj):
        items = [f"{pad} {dumps(v, indent + 1)}" for v in obj]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return json.dumps(obj)


def machine() -> dict:
    """What the round-off of a run depends on besides the code: the CPU model and its
    vector extensions (they choose BLAS's kernels), the machine type, numpy's version."""
    import platform

    import numpy as np

    model, flags = "", set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name" and not model:
                model = value.strip()
            elif key.strip() == "flags" and not flags:
                flags = set(value.split())
    except OSError:
        pass
    vector = sorted(flags & {"sse4_2", "avx", "avx2", "fma", "avx512f", "avx512_vnni"})
    return {
        "cpu": model,
        "vector_extensions": vector,
        "machine": platform.machine(),
        "numpy": np.__version__,
    }


def load(name: str) -> dict:
    """The reference file ``data/<name>``."""
    return json.loads((DATA / name).read_text())


def store(name: str, header: dict, case: str, entry: dict) -> None:
    """Write ``entry`` as ``cases[case]`` of ``data/<name>`` (the other cases kept)."""
    path = DATA / name
    ref = json.loads(path.read_text()) if path.exists() else {}
    cases = ref.get("cases", {})
    cases[case] = plain(entry)
    ref = {**header, "cases": dict(sorted(cases.items()))}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps(ref) + "\n")


#: Numbers in a message that are not results: the residual of a Newton iteration that
#: was given up (a diverging iteration amplifies round-off; the converged states that
#: decide the path are compared at RTOL).
_DIVERGENT = re.compile(r"residual [^\s,;)]+")


def mask(text: str) -> str:
    """``text`` with the residuals of :data:`_DIVERGENT` replaced by ``#``."""
    return _DIVERGENT.sub("#", text)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _numeric(v) -> bool:
    """A number or a (nested) list of numbers."""
    if isinstance(v, list):
        return all(_numeric(x) for x in v)
    return _is_number(v)


def _all_int(v) -> bool:
    if isinstance(v, list):
        return all(_all_int(x) for x in v)
    return isinstance(v, int) and not isinstance(v, bool)


def assert_close(actual, expected, what: str) -> None:
    """Elementwise ``rtol = RTOL`` (``numpy.testing.assert_allclose``, no absolute floor);
    where the reference is exactly 0, ``|actual| <= ZERO_FLOOR * max |expected|``."""
    a = np.asarray(actual, dtype=float)
    e = np.asarray(expected, dtype=float)
    assert a.shape == e.shape, f"{what}: shape {a.shape}, reference {e.shape}"
    zero = e == 0.0
    np.testing.assert_allclose(a[~zero], e[~zero], rtol=RTOL, atol=0.0, err_msg=what)
    scale = float(np.nanmax(np.abs(e))) if e.size else 0.0
    floor = ZERO_FLOOR * scale if math.isfinite(scale) else 0.0
    np.testing.assert_allclose(
        a[zero], 0.0, rtol=0.0, atol=floor, err_msg=f"{what} (reference exactly 0)"
    )


def compare(actual, expected, what: str = "result") -> None:
    """``actual`` (a :func:`plain` record) against the reference ``expected``: the same
    keys, integers, booleans and None exactly, strings exactly after :func:`mask`, reals
    (and lists of them) by :func:`assert_close`."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict), f"{what}: {actual!r} is no dict"
        assert sorted(actual) == sorted(expected), (
            f"{what}: keys {sorted(actual)}, reference {sorted(expected)}"
        )
        for k in expected:
            compare(actual[k], expected[k], f"{what}.{k}")
    elif _numeric(expected) and _numeric(actual):
        if _all_int(expected):
            assert _all_int(actual), f"{what}: {actual!r} is not integer as the reference"
            assert actual == expected, f"{what}: {actual!r}, reference {expected!r}"
        else:
            assert_close(actual, expected, what)
    elif isinstance(expected, list):
        assert isinstance(actual, list), f"{what}: {actual!r} is no list"
        assert len(actual) == len(expected), (
            f"{what}: {len(actual)} items, reference {len(expected)}"
        )
        for i, (a, e) in enumerate(zip(actual, expected, strict=True)):
            compare(a, e, f"{what}[{i}]")
    elif isinstance(expected, str):
        assert isinstance(actual, str), f"{what}: {actual!r} is no string"
        assert mask(actual) == mask(expected), f"{what}: {actual!r}, reference {expected!r}"
    else:  # bool, None
        assert type(actual) is type(expected), f"{what}: {actual!r}, reference {expected!r}"
        assert actual == expected, f"{what}: {actual!r}, reference {expected!r}"
