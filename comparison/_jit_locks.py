"""The form compiler's JIT locks: wait for a compile that is alive, recover from one that
died.

FFCx (the form compiler of DOLFINx) takes the compile of a form by creating its C file
``<cache>/<module>.c`` exclusively (``open(path, "x")``); another process that needs the
same form polls for ``<module>.c.cached`` for the ``timeout`` of the JIT options (10 s by
default) and then raises ``TimeoutError: JIT compilation timed out``.  That fails twice:

* a compile slower than the timeout (108 s seen on a 2-core machine under load 8-12) makes
  every process that waits for it fail, though the compile is alive;
* a compile that died (SIGKILL, a crash, one MPI rank killed, ``os._exit``) leaves the C
  file without its ``.c.cached``, and every later run that needs that form fails after the
  timeout until the file is removed by hand.

:func:`watch` replaces FFCx's ``get_cached_module``, ``compile_forms`` and
``compile_expressions`` (when ``ffcx.codegeneration.jit`` is imported, or at once if it
is; DOLFINx calls them through the module) so that:

* the process that compiles holds an exclusive ``flock`` on the sidecar
  ``<module>.c.lock`` (:mod:`comparison._flock`; the kernel drops it when the process
  dies, also on SIGKILL) from before it creates the C file until its compile has ended,
  with its PID written in it; it then removes the sidecar;
* a process that finds the C file without ``.c.cached`` waits as long as the lock is held
  (a live compile, however long it takes), and says so once on stderr when the wait is
  longer than the timeout (``waiting for the form compile of PID ...``);
* if the lock is free and the sidecar names a PID, that compile died: the C file is
  removed and this process compiles the form (one line on stderr);
* a C file without a PID in its sidecar was created by a process that does not take the
  lock (another program using the same cache, or a kresling without this module): it is
  waited for until it is :data:`FOREIGN_STALE_S` old (its modification time: FFCx creates
  it, CFFI rewrites it when the C compiler starts), then taken as stale like a dead one.

A process that is interrupted in a compile (Ctrl-C, :class:`comparison._signals.Terminated`)
removes its C file when the compile unwinds.  When the executable ends with ``os._exit``
(SIGTERM once PETSc is loaded) nothing unwinds: :func:`release`, one of the clean-ups of
:func:`comparison._signals.on_terminate`, removes the C files this process created
exclusively (an audit hook on ``open`` records them) whose ``.c.cached`` is missing, so
that other programs on the same cache do not stall on them either.
"""

from __future__ import annotations

import contextlib
import functools
import os
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

from ._flock import Lock, holder_pid, try_lock
from ._messages import say

__all__ = [
    "FOREIGN_STALE_S",
    "POLL_S",
    "FormFiles",
    "acquire",
    "patch",
    "release",
    "watch",
]

#: A C file whose creator takes no lock is taken as stale once it is this old [s].
FOREIGN_STALE_S = 600.0
#: The interval at which a waiting process looks for the compiled form again [s].
POLL_S = 0.25

FFCX_JIT = "ffcx.codegeneration.jit"

_created: set[str] = set()
_watching = False
_held = threading.local()  # .locks: the compiles this thread holds, innermost last
_announced: set[int | None] = set()  # the holders this process has said it waits for


class FormFiles:
    """The files of one form module in the JIT cache.

    Parameters
    ----------
    cache_dir : path
    module_name : str
        ``libffcx_forms_<signature>`` or ``libffcx_expressions_<signature>``.
    """

    def __init__(self, cache_dir: str | Path, module_name: str) -> None:
        self.cache_dir = Path(cache_dir)
        self.name = module_name
        self.c = self.cache_dir / f"{module_name}.c"
        self.cached = self.cache_dir / f"{module_name}.c.cached"
        self.lock = self.cache_dir / f"{module_name}.c.lock"

    def ready(self) -> bool:
        """Whether the compile finished (``.c.cached`` exists)."""
        return self.cached.exists()

    def c_age(self) -> float | None:
        """Seconds since the C file was last written, ``None`` if there is none."""
        try:
            return time.time() - self.c.stat().st_mtime
        except FileNotFoundError:
            return None


def _remove(path: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(path)


def _take_stale(files: FormFiles, lock: Lock) -> bool:
    """With the lock held and the C file there without ``.c.cached``: whether that compile
    is stale (then its C file is removed)."""
    dead = lock.recorded_pid()
    age = files.c_age()
    if dead is None and age is not None and age < FOREIGN_STALE_S:
        return False  # a process that takes no lock may still be compiling it
    _remove(files.c)
    who = f"of PID {dead}" if dead is not None else f"without a lock, {age or 0:.0f} s old"
    say(f"a form compile {who} did not finish ({files.c}); compiling it again")
    return True


def _try_begin(files: FormFiles) -> Lock | bool:
    """One attempt: the held lock if this process is to compile the form, ``True`` if the
    form is compiled, ``False`` if a compile is under way (wait)."""
    lock = try_lock(files.lock)
    if lock is None:
        return False
    if files.ready():
        lock.release()
        return True
    if files.c.exists() and not _take_stale(files, lock):
        lock.release()
        return False
    lock.record_pid()
    try:
        with open(files.c, "x"):
            pass
    except FileExistsError:  # created meanwhile by a process that takes no lock
        lock.release()
        return False
    except BaseException:
        lock.release()
        raise
    _created.add(str(files.c.absolute()))
    return lock


def _announce(files: FormFiles, waited: float) -> None:
    pid = holder_pid(files.lock)
    if pid in _announced:
        return
    _announced.add(pid)
    who = f"PID {pid}" if pid is not None else "a process that takes no lock"
    say(f"waiting for the form compile of {who} ({files.name}, {waited:.0f} s so far)")


def acquire(files: FormFiles, timeout: float = 10.0, poll: float | None = None) -> Lock | None:
    """Wait until the form is compiled (``None``) or this process is to compile it (the
    held lock, to release when the compile has ended).

    Parameters
    ----------
    files : FormFiles
    timeout : float
        After this wait [s], say once on stderr whose compile is waited for; the wait
        goes on as long as that compile is alive.
    poll : float, optional
        The polling interval [s] (default :data:`POLL_S`).
    """
    files.cache_dir.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    while True:
        if files.ready():
            return None
        got = _try_begin(files)
        if isinstance(got, Lock):
            return got
        if got:
            return None
        waited = time.monotonic() - start
        if waited >= timeout:
            _announce(files, waited)
        time.sleep(POLL_S if poll is None else poll)


def _finish(files: FormFiles, lock: Lock) -> None:
    """The compile ended (finished, failed or interrupted): no C file without its
    ``.c.cached`` is left, the lock is let go."""
    if not files.ready():
        _remove(files.c)
    _created.discard(str(files.c.absolute()))
    lock.release()


def _held_locks() -> list[tuple[FormFiles, Lock]]:
    if not hasattr(_held, "locks"):
        _held.locks = []
    return _held.locks


def _get_cached_module(jit: ModuleType, original: Callable):
    @functools.wraps(original)
    def get_cached_module(module_name, object_names, cache_dir, timeout):
        files = FormFiles(cache_dir, module_name)
        try:
            lock = acquire(files, timeout)
        except OSError:  # no flock on this file system: FFCx's own protocol
            return original(module_name, object_names, cache_dir, timeout)
        if lock is not None:
            _held_locks().append((files, lock))
            return None, None
        return jit._load_objects(files.cache_dir, module_name, object_names)

    return get_cached_module


def _compile(original: Callable):
    @functools.wraps(original)
    def compile_(*args, **kwargs):
        held = _held_locks()
        depth = len(held)
        try:
            return original(*args, **kwargs)
        finally:
            while len(held) > depth:
                _finish(*held.pop())

    return compile_


def patch(jit: ModuleType) -> None:
    """Put the lock protocol into the FFCx JIT module ``jit`` (idempotent)."""
    if getattr(jit, "_kresling_jit_locks", False):
        return
    jit.get_cached_module = _get_cached_module(jit, jit.get_cached_module)
    jit.compile_forms = _compile(jit.compile_forms)
    jit.compile_expressions = _compile(jit.compile_expressions)
    jit._kresling_jit_locks = True


class _PatchingLoader:
    """The loader of ``ffcx.codegeneration.jit``, patching the module once it has run."""

    def __init__(self, loader) -> None:
        self._loader = loader

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module) -> None:
        self._loader.exec_module(module)
        patch(module)

    def __getattr__(self, name: str):
        return getattr(self._loader, name)


class _PatchOnImport:
    """Finds nothing itself: wraps the loader of ``ffcx.codegeneration.jit``."""

    def find_spec(self, name, path=None, target=None):
        if name != FFCX_JIT:
            return None
        for finder in sys.meta_path:
            find = getattr(finder, "find_spec", None)
            if finder is self or find is None:
                continue
            spec = find(name, path, target)
            if spec is not None:
                if spec.loader is not None:
                    spec.loader = _PatchingLoader(spec.loader)
                return spec
        return None


_finder = _PatchOnImport()


def _audit(event: str, args: tuple) -> None:
    if event != "open" or len(args) < 2:
        return
    path, mode = args[0], args[1]
    if isinstance(mode, str) and "x" in mode and isinstance(path, (str, os.PathLike)):
        path = os.fspath(path)
        if isinstance(path, str) and path.endswith(".c"):
            _created.add(os.path.abspath(path))


def watch() -> None:
    """Install the lock protocol (at once if FFCx's JIT module is loaded, else when it is
    imported) and record from now on the C files that this process creates exclusively
    (idempotent; never imports FFCx)."""
    global _watching
    if not _watching:
        sys.addaudithook(_audit)
        _watching = True
    jit = sys.modules.get(FFCX_JIT)
    if jit is not None:
        patch(jit)
    elif _finder not in sys.meta_path:
        sys.meta_path.insert(0, _finder)


def release() -> list[str]:
    """Remove the recorded C files whose compile has not finished (no ``.c.cached``) and
    let go of this thread's compile locks; returns the removed C files.  Never raises."""
    held = _held_locks()
    while held:
        held.pop()[1].release()
    removed = []
    for path in sorted(_created):
        if not os.path.exists(path + ".cached"):
            with contextlib.suppress(OSError):
                os.unlink(path)
                removed.append(path)
        _created.discard(path)
    return removed
