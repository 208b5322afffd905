"""The schemas of the stored study files (:mod:`comparison.data`), checked when a file is
read: a file that does not follow its schema is refused with a one-line ``ValueError``
naming the file (and, in a JSON-lines file, the line) and what is wrong, e.g.
``.../N8_lam0.8_L0_30mm_h48g.json: u_mm[3] must be a finite number, got nan``.

The rules, for both kinds of file:

* the file is JSON (a JSON-lines file: every line that starts with ``{``; other lines are
  not records, as before the schema);
* every required key is present (keys carry their unit in the name, ``u_mm``, ``F_N``,
  ``runtime_s``, as the writers name them; a key the schema does not know is allowed);
* every value has its type: an integer is not a bool or a float, a number is an integer or
  a float and never a bool, ``null`` only where the schema allows it;
* every number is finite (no NaN, no infinity), and positive where the readers divide by
  it or it is a size;
* arrays that belong together have equal lengths (a path's ``u_mm``, ``F_N`` and
  ``negative_pivots``; a mesh sequence and its sizes).

:func:`load_snap_path` (one file of ``kresling_snap/``) and :func:`load_study_records`
(one file of ``kresling_nl_study/``) read and check; :func:`check_snap_path` and
:func:`check_study_record` check a payload (the writers check what they store).
"""

from __future__ import annotations

import json
import math
import pathlib
from collections.abc import Callable, Mapping, Sequence
from typing import Any

__all__ = [
    "LEGACY_ACROSS_COUNTS",
    "check_snap_path",
    "check_study_record",
    "load_snap_path",
    "load_study_records",
    "snap_path_prefix",
]

#: Elements per half strip of a study line's across sequence where the line records no
#: ``across_counts`` (the lines written before the option existed; ``nl_mesh_study.estimate``
#: reads them so).
LEGACY_ACROSS_COUNTS = (1, 2, 4, 8)


class _Invalid(Exception):
    """What is wrong with a value, raised inside the checks and turned into the one-line
    ``ValueError`` that names the file."""


#: A check of one value: ``check(value, where)`` raises :class:`_Invalid` (``where``: the
#: value's place in the file, ``u_mm[3]``, ``design.N``).
Check = Callable[[Any, str], None]


def _got(value: Any) -> str:
    text = repr(value)
    text = text if len(text) <= 40 else text[:37] + "..."
    return f"{text} ({type(value).__name__})"


def _fail(where: str, what: str, value: Any) -> None:
    raise _Invalid(f"{where} must be {what}, got {_got(value)}")


def integer(minimum: int | None = None) -> Check:
    """An integer (not a bool), at least ``minimum``."""

    def check(value, where):
        if isinstance(value, bool) or not isinstance(value, int):
            _fail(where, "an integer", value)
        if minimum is not None and value < minimum:
            _fail(where, f"an integer >= {minimum}", value)

    return check


def number(positive: bool = False, nonnegative: bool = False) -> Check:
    """A finite number (an integer or a float, not a bool); > 0 with ``positive``, >= 0
    with ``nonnegative``."""

    def check(value, where):
        if isinstance(value, bool) or not isinstance(value, int | float):
            _fail(where, "a number", value)
        if not math.isfinite(value):
            _fail(where, "a finite number", value)
        if positive and not value > 0:
            _fail(where, "a positive number", value)
        if nonnegative and not value >= 0:
            _fail(where, "a number >= 0", value)

    return check


def boolean(value, where) -> None:
    """``true`` or ``false``."""
    if not isinstance(value, bool):
        _fail(where, "true or false", value)


def string(value, where) -> None:
    """A string."""
    if not isinstance(value, str):
        _fail(where, "a string", value)


def one_of(*allowed) -> Check:
    """One of ``allowed`` (of the same type: ``1`` is not ``true``)."""

    def check(value, where):
        if not any(type(value) is type(a) and value == a for a in allowed):
            _fail(where, "one of " + ", ".join(json.dumps(a) for a in allowed), value)

    return check


def nullable(inner: Check) -> Check:
    """``null`` or a value of ``inner``."""

    def check(value, where):
        if value is not None:
            inner(value, where)

    return check


def array(item: Check, min_len: int = 0, max_len: int | None = None) -> Check:
    """A JSON array of ``min_len`` to ``max_len`` values of ``item``."""

    def check(value, where):
        if not isinstance(value, list):
            _fail(where, "an array", value)
        if len(value) < min_len or (max_len is not None and len(value) > max_len):
            if max_len is None:
                size = f"at least {min_len}"
            else:
                size = f"{min_len}" if max_len == min_len else f"{min_len} to {max_len}"
            raise _Invalid(f"{where} must have {size} entries, has {len(value)}")
        for i, v in enumerate(value):
            item(v, f"{where}[{i}]")

    return check


def row(*items: Check, min_len: int | None = None) -> Check:
    """A JSON array whose ``i``-th value is of ``items[i]``: all of them, or the first
    ``min_len`` at least."""
    least = len(items) if min_len is None else min_len

    def check(value, where):
        array(lambda v, w: None, least, len(items))(value, where)
        for i, v in enumerate(value):
            items[i](v, f"{where}[{i}]")

    return check


def record(
    required: Mapping[str, Check],
    optional: Mapping[str, Check] | None = None,
    equal_lengths: Sequence[Sequence[str]] = (),
) -> Check:
    """A JSON object with the keys of ``required`` (and, where present, those of
    ``optional``) of their checks; each group of ``equal_lengths`` names arrays of the
    same length (present ones only)."""
    optional = optional or {}

    def check(value, where):
        prefix = f"{where}." if where else ""
        if not isinstance(value, dict):
            _fail(where or "the file", "an object", value)
        for key in required:
            if key not in value:
                raise _Invalid(f"missing key {prefix}{key}")
        for key, inner in {**required, **optional}.items():
            if key in value:
                inner(value[key], prefix + key)
        for group in equal_lengths:
            lengths = {k: len(value[k]) for k in group if k in value}
            if len(set(lengths.values())) > 1:
                text = ", ".join(f"{prefix}{k} {n}" for k, n in lengths.items())
                raise _Invalid(f"arrays of unequal length: {text} entries")

    return check


def _raise_for(source: str, check: Check, value: Any) -> None:
    try:
        check(value, "")
    except _Invalid as exc:
        raise ValueError(f"{source}: {exc}") from None


def _read_json(text: str, source: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{source}: not JSON: {exc.msg} at column {exc.colno}") from None


# ---------------------------------------------------------------------------------------
# The stored whole FE snap paths (kresling_snap/*.json)

_DESIGN = record(
    {
        "N": integer(3),
        "lam": number(positive=True),
        "L0_mm": number(positive=True),
        "R_mm": number(positive=True),
    }
)

#: A stored FE snap path: the ``kresling snap --model shell-fe --json`` payload
#: (``comparison.payloads.fe_snap_payload``) plus what ``bench_shell_snap.py snap`` adds.
#: Required: what :mod:`comparison.studies.fe_snap_paths` and report section 9 read.
SNAP_PATH = record(
    {
        "design": _DESIGN,
        "u_mm": array(number(), min_len=1),
        "F_N": array(number(), min_len=1),
        "negative_pivots": array(integer(0), min_len=1),
        "F_snap_N": number(),
        "u_snap_mm": number(),
        "F_min_N": number(),
        "stroke_mm": number(positive=True),
        "bistable": nullable(boolean),
        "u_state0_mm": nullable(number()),
        "complete": boolean,
        "h_mm": number(positive=True),
        "strip_width_mm": number(positive=True),
        "vertex_size_mm": nullable(number(positive=True)),
        "n_steps": integer(1),
        "stroke_factor": number(positive=True),
        "n_dofs": integer(1),
        "steps": integer(0),
        "branch_switches": array(record({"u_mm": number()})),
        "runtime_s": number(nonnegative=True),
    },
    {
        # the run's limits and mesh keys (fe_snap_paths.whole_path_kwargs, MESH_KEYS)
        "max_switches": integer(0),
        "max_steps": integer(1),
        "drilling_factor": number(positive=True),
        "drilling_length": one_of("diameter", "height"),
        "strip_along_mm": number(positive=True),
        "min_elements_across": integer(1),
        "grading": number(positive=True),
        "strip_end_mm": nullable(number(positive=True)),
        "strip_end_size_mm": nullable(number(positive=True)),
        # descriptive: not read, but of their type where present
        "model": string,
        "state": one_of(1),
        "ending": string,
        "method": string,
        "iterations": integer(0),
        "cutbacks": integer(0),
        "ranks": integer(1),
        "wall_s": number(nonnegative=True),
        "peak_memory_GB": number(nonnegative=True),
        "load_average": number(nonnegative=True),
        "energy": record(
            {
                "regions": array(string, min_len=1),
                "terms": array(string, min_len=1),
                "values_J": array(array(array(number()))),
            }
        ),
    },
    equal_lengths=[("u_mm", "F_N", "negative_pivots")],
)


def snap_path_prefix(design: Mapping) -> str:
    """The file-name start of a stored path of ``design`` (``{"N", "lam", "L0_mm"}``),
    ``N8_lam0.8_L0_30mm_``; the mesh label follows (``bench_shell_snap.py snap``)."""
    return f"N{design['N']}_lam{design['lam']:g}_L0_{design['L0_mm']:g}mm_"


def _check_energy(payload: Mapping) -> None:
    energy = payload.get("energy")
    if energy is None:
        return
    values = energy["values_J"]
    if len(values) != len(payload["u_mm"]):
        raise _Invalid(
            f"arrays of unequal length: u_mm {len(payload['u_mm'])}, energy.values_J "
            f"{len(values)} entries"
        )
    shape = (len(energy["regions"]), len(energy["terms"]))
    for k, state in enumerate(values):
        if len(state) != shape[0] or any(len(r) != shape[1] for r in state):
            raise _Invalid(
                f"energy.values_J[{k}] must be {shape[0]} regions x {shape[1]} terms "
                "(energy.regions, energy.terms)"
            )


def check_snap_path(payload: Any, source: str | pathlib.Path) -> None:
    """Check a stored FE snap path (:data:`SNAP_PATH`; with ``source`` a path of a
    ``.json`` file, also its name: :func:`snap_path_prefix` of its design, then a mesh
    label).  Raises a one-line ``ValueError`` naming ``source``."""
    _raise_for(str(source), SNAP_PATH, payload)
    try:
        _check_energy(payload)
    except _Invalid as exc:
        raise ValueError(f"{source}: {exc}") from None
    if isinstance(source, pathlib.Path) and source.suffix == ".json":
        prefix = snap_path_prefix(payload["design"])
        if not source.stem.startswith(prefix) or len(source.stem) == len(prefix):
            raise ValueError(
                f"{source}: the file name must be {prefix}<mesh>.json (its design, then the "
                "mesh label)"
            )


def load_snap_path(path: pathlib.Path) -> dict:
    """The checked payload of the stored FE snap path in ``path``
    (:func:`check_snap_path`)."""
    path = pathlib.Path(path)
    payload = _read_json(path.read_text(), str(path))
    check_snap_path(payload, path)
    return payload


# ---------------------------------------------------------------------------------------
# The nonlinear FE bend's mesh study (kresling_nl_study/*.jsonl)

#: One linear FE run of a mesh sequence: ``[K_B, DOFs, wall time [s]]``, then CPU time [s]
#: and the peak resident memory [GB] where recorded (``bench_shell_kresling_nl._linear_run``).
_LINEAR_RUN = row(
    number(positive=True),
    integer(1),
    number(nonnegative=True),
    number(nonnegative=True),
    number(nonnegative=True),
    min_len=3,
)

#: A nonlinear FE bend of the study (``nl1``: coarse level, ``nl2``: second level).
_NONLINEAR_RUN = record(
    {
        "K_B": number(positive=True),
        "K_B_tangent": number(positive=True),
        "K_B_secant": number(positive=True),
        "n_dofs": integer(1),
        "runtime": number(nonnegative=True),
        "moment_Nm": array(number(), min_len=1),
        "angle_rad": array(number(), min_len=1),
    },
    {
        "cpu_s": number(nonnegative=True),
        "timings": record({}),
        "newton_iterations": integer(0),
        "cutbacks": integer(0),
        "stable": boolean,
    },
    equal_lengths=[("moment_Nm", "angle_rad")],
)

#: One line of the study (``bench_shell_kresling_nl.py study``): a case's mesh sequences
#: (``along`` and ``across``, each of three meshes at least) and/or its nonlinear runs.
STUDY_RECORD = record(
    {
        "design": row(integer(3), number(positive=True), number(positive=True)),
        "state": one_of(0, 1),
    },
    {
        "along_levels": array(row(number(positive=True), number(positive=True))),
        "across_counts": array(integer(1)),
        "factorization": one_of("lu", "cholesky"),
        "along": array(_LINEAR_RUN, min_len=3),
        "across": array(_LINEAR_RUN, min_len=3),
        "nl1": _NONLINEAR_RUN,
        "nl2": _NONLINEAR_RUN,
        "peak_rss_GB": number(nonnegative=True),
    },
    equal_lengths=[("along", "along_levels"), ("across", "across_counts")],
)


def _check_study_parts(d: Mapping) -> None:
    if not any(k in d for k in ("along", "across", "nl1", "nl2")):
        raise _Invalid("the line has no mesh sequence (along, across) and no nonlinear run")
    for a, b in (("along", "across"), ("across", "along")):
        if a in d and b not in d:
            raise _Invalid(f"missing key {b} (a line with {a} has both sequences)")
    for extra, seq in (("along_levels", "along"), ("across_counts", "across")):
        if extra in d and seq not in d:
            raise _Invalid(f"{extra} without {seq}")
    if "along" in d and "along_levels" not in d:
        from shell_fe.kresling.bend import MESH_LEVELS

        n = len(MESH_LEVELS["full"])
        if len(d["along"]) != n:
            raise _Invalid(
                f"along must have {n} entries (the MESH_LEVELS['full'] meshes of a line "
                f"without along_levels), has {len(d['along'])}"
            )
    if "across" in d and "across_counts" not in d:
        n = len(LEGACY_ACROSS_COUNTS)
        if len(d["across"]) != n:
            raise _Invalid(
                f"across must have {n} entries (the counts {list(LEGACY_ACROSS_COUNTS)} of "
                f"a line without across_counts), has {len(d['across'])}"
            )


def check_study_record(record_: Any, source: str) -> None:
    """Check one line of the study (:data:`STUDY_RECORD`, and that it carries sequences
    or nonlinear runs whose lengths match their sizes).  Raises a one-line ``ValueError``
    naming ``source`` (``file:line``)."""
    _raise_for(source, STUDY_RECORD, record_)
    try:
        _check_study_parts(record_)
    except _Invalid as exc:
        raise ValueError(f"{source}: {exc}") from None


def load_study_records(path: pathlib.Path) -> list[dict]:
    """The checked records of the study file ``path``, in order (:func:`check_study_record`;
    lines that do not start with ``{`` are not records)."""
    path = pathlib.Path(path)
    out = []
    for lineno, line in enumerate(path.read_text().splitlines(), 1):
        if not line.startswith("{"):
            continue
        source = f"{path}:{lineno}"
        d = _read_json(line, source)
        check_study_record(d, source)
        out.append(d)
    return out
