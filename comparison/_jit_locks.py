"""The JIT locks of an interrupted form compile, removed so that the next run does not
stall on them.

FFCx (the form compiler of DOLFINx) takes the compile of a form by creating its C file
exclusively (``open(path, "x")``) in its cache; another process that needs the same form
waits for ``<name>.c.cached`` and gives up after 10 s (``TimeoutError: JIT compilation
timed out``).  FFCx removes the C file when the compile raises an ``Exception``, but not on
``KeyboardInterrupt``, on :class:`comparison._signals.Terminated` or when the process ends
with ``os._exit`` (a SIGTERM once PETSc is loaded): the file then stays, and every later
run that needs that form fails after 10 s until the cache is cleaned by hand (seen: a
report interrupted during its first compiles, the next report failing so).

:func:`watch` records the files this process creates exclusively with a ``.c`` suffix (an
audit hook on ``open``; audit hooks stay for the life of the process, and this one only
looks at the mode and the suffix); :func:`release` removes those whose ``.c.cached``
marker is missing, i.e. whose compile had not finished.
"""

from __future__ import annotations

import contextlib
import os
import sys

__all__ = ["release", "watch"]

_created: set[str] = set()
_watching = False


def _audit(event: str, args: tuple) -> None:
    if event != "open" or len(args) < 2:
        return
    path, mode = args[0], args[1]
    if isinstance(mode, str) and "x" in mode and isinstance(path, (str, os.PathLike)):
        path = os.fspath(path)
        if isinstance(path, str) and path.endswith(".c"):
            _created.add(os.path.abspath(path))


def watch() -> None:
    """Record from now on the C files that this process creates exclusively (idempotent)."""
    global _watching
    if not _watching:
        sys.addaudithook(_audit)
        _watching = True


def release() -> list[str]:
    """Remove the recorded C files whose compile has not finished (no ``.c.cached``);
    returns the removed paths.  Never raises."""
    removed = []
    for path in sorted(_created):
        if not os.path.exists(path + ".cached"):
            with contextlib.suppress(OSError):
                os.unlink(path)
                removed.append(path)
        _created.discard(path)
    return removed
