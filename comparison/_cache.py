"""A small on-disk cache of JSON results, written as each result is computed.

A long run that is interrupted keeps every finished item; the next run with the same
inputs picks them up instead of computing them again.  Keys are JSON-serializable
dicts; a hash of the source code of the model packages is part of every key, so that
results of other code are never reused.

No entry is taken on trust.  Each file holds the inputs that produced it (``key``), the
SHA-256 of their canonical JSON (``key_sha256``, with the cache version and the code
hash), the value and the SHA-256 of its canonical JSON (``value_sha256``).  An entry that
cannot be read (not UTF-8, not JSON, not an object, a missing field), that was written for
other inputs, or whose value does not match its hash (edited by hand, damaged) is
recomputed and replaced, and said once: one warning line naming the file (``warn``), and
:attr:`ResultCache.recomputed` counts it.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ._io import atomic_write_text
from ._messages import say

#: Layout of the cache entries.  4: the entry carries the hashes of its inputs and value.
CACHE_VERSION = "4"

#: The fields of an entry file.
ENTRY_FIELDS = ("cache_version", "code", "key", "key_sha256", "value", "value_sha256")


def _code_hash() -> str:
    """Hash of the Python sources of the packages whose code produces the cached values."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for package in ("bar_hinge", "meshes", "shell_fe", "comparison"):
        for path in sorted((root / package).rglob("*.py")):
            h.update(path.relative_to(root).as_posix().encode())
            h.update(path.read_bytes())
    return h.hexdigest()[:16]


CODE_HASH = _code_hash()


def canonical_json(value: Any) -> str:
    """The canonical JSON text of ``value``: sorted keys, no spaces, ``NaN``/``Infinity``
    kept (the cache gives back exactly the computed value), numpy through
    :func:`json_default`."""
    return json.dumps(
        value, sort_keys=True, separators=(",", ":"), default=json_default, allow_nan=True
    )


def sha256_of(value: Any) -> str:
    """SHA-256 (hex) of :func:`canonical_json` of ``value``."""
    return hashlib.sha256(canonical_json(value).encode()).hexdigest()


def as_stored(value: Any) -> Any:
    """``value`` as it reads back from its JSON (tuples as lists, numpy as Python,
    dictionary keys as strings): what the hashes of an entry are taken of."""
    return json.loads(canonical_json(value))


def warn_stderr(message: str) -> None:
    """One ``kresling: warning:`` line on stderr (a progress bar stays intact)."""
    say(f"warning: {message}")


class ResultCache:
    """JSON results keyed by their inputs; ``directory=None`` disables caching.

    Parameters
    ----------
    directory : path or None
    warn : callable, optional
        ``warn(message)`` once for each entry that is recomputed because it could not be
        trusted (default :func:`warn_stderr`).

    Attributes
    ----------
    hits, misses : int
        Entries read back, and values computed.
    recomputed : int
        Of the misses, entries that existed but were corrupt or did not match their hashes.
    """

    def __init__(
        self, directory: str | Path | None, warn: Callable[[str], None] | None = None
    ) -> None:
        self.directory = None if directory is None else Path(directory)
        self.warn = warn or warn_stderr
        self.hits = 0
        self.misses = 0
        self.recomputed = 0

    def _inputs(self, key: dict) -> dict:
        return {"cache_version": CACHE_VERSION, "code": CODE_HASH, "key": as_stored(key)}

    def _path(self, key: dict) -> Path:
        blob = json.dumps(
            {"v": CACHE_VERSION, "code": CODE_HASH, **key}, sort_keys=True, default=str
        )
        digest = hashlib.sha256(blob.encode()).hexdigest()[:24]
        return self.directory / f"{digest}.json"

    def has(self, key: dict) -> bool:
        """Whether a trusted entry of ``key`` is stored (always ``False`` without a
        directory); an entry that cannot be trusted is not reported here but by
        :meth:`get`."""
        if self.directory is None:
            return False
        path = self._path(key)
        return path.exists() and _check(path, self._inputs(key))[1] is None

    def get(self, key: dict, compute: Callable[[], Any]) -> Any:
        """The stored value of ``key`` if its entry can be trusted, else ``compute()``,
        stored with its hashes."""
        if self.directory is None:
            self.misses += 1
            return compute()
        path = self._path(key)
        inputs = self._inputs(key)
        if path.exists():
            doc, problem = _check(path, inputs)
            if problem is None:
                self.hits += 1
                return doc["value"]
            self.recomputed += 1
            self.warn(f"cache entry {path} {problem}; recomputed and replaced")
        value = compute()
        self.misses += 1
        atomic_write_text(path, _entry_text(inputs, value))
        return value


def _entry_text(inputs: dict, value: Any) -> str:
    """The file text of an entry of ``value`` for ``inputs`` (see :meth:`ResultCache._inputs`)."""
    stored = as_stored(value)
    entry = {
        **inputs,
        "key_sha256": sha256_of(inputs),
        "value": stored,
        "value_sha256": sha256_of(stored),
    }
    return canonical_json(entry)


class _Unreadable(str):
    """Why an entry file could not be parsed (a :func:`_read` result)."""


def _read(path: Path) -> Any:
    """The parsed JSON of an entry file, or :class:`_Unreadable` saying why not."""
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as exc:
        return _Unreadable(f"cannot be read ({exc.strerror or exc})")
    except UnicodeDecodeError as exc:
        return _Unreadable(f"is not UTF-8 text (byte {exc.start})")
    try:
        return json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        return _Unreadable(f"is not JSON ({str(exc)[:80]})")


def _check(path: Path, inputs: dict) -> tuple[Any, str | None]:
    """The parsed entry at ``path`` and why it cannot be trusted for ``inputs`` (None: it
    can)."""
    doc = _read(path)
    try:
        return doc, _problem(doc, inputs)
    except RecursionError:
        return doc, "is nested too deeply"


def _problem(doc: Any, inputs: dict) -> str | None:
    """Why the parsed entry ``doc`` cannot be trusted for ``inputs``, or None."""
    if isinstance(doc, _Unreadable):
        return str(doc)
    if not isinstance(doc, dict):
        return f"is not a JSON object (a {type(doc).__name__})"
    missing = [k for k in ENTRY_FIELDS if k not in doc]
    if missing:
        return f"has no {', '.join(missing)} (not an entry of cache version {CACHE_VERSION})"
    if doc["cache_version"] != CACHE_VERSION or doc["code"] != CODE_HASH:
        return "was written by another version of the cache or of the code"
    if canonical_json(doc["key"]) != canonical_json(inputs["key"]):
        return "holds the result of other inputs"
    if doc["key_sha256"] != sha256_of(inputs):
        return "does not match the hash of its inputs"
    if doc["value_sha256"] != sha256_of(doc["value"]):
        return "does not match the hash of its value (edited or damaged)"
    return None


def json_default(x):
    """``json.dumps(default=...)`` for numpy scalars and arrays."""
    import numpy as np

    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(f"not JSON serializable: {type(x)}")
