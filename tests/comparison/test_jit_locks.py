"""The JIT locks of the form compiler (:mod:`comparison._jit_locks`): an interrupted
compile leaves no lock behind (the C files this process created exclusively and whose
compile did not finish are removed on Ctrl-C and SIGTERM, others stay); a compile slower
than FFCx's timeout is waited for; a killed compile is taken over at once; a C file of a
process that takes no lock is waited for until it is old."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
import types
from pathlib import Path

import pytest

from comparison import _jit_locks
from comparison.cli import EXIT_INTERRUPTED, EXIT_TERMINATED, main

ROOT = Path(__file__).resolve().parents[2]


def _take_lock(path: Path) -> None:
    with open(path, "x"):  # as FFCx takes the compile of a form
        pass


def test_release_removes_only_unfinished_exclusive_c_files(tmp_path):
    _jit_locks.watch()
    unfinished, finished, plain, other = (tmp_path / n for n in ("a.c", "b.c", "c.c", "d.txt"))
    _take_lock(unfinished)
    _take_lock(finished)
    (tmp_path / "b.c.cached").write_text("")
    plain.write_text("int x;")  # not created exclusively: not a lock
    _take_lock(other)
    assert _jit_locks.release() == [str(unfinished)]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.c", "b.c.cached", "c.c", "d.txt"]
    assert _jit_locks.release() == []  # each lock once


def _interrupted_by(exc_or_signal, tmp_path):
    lock = tmp_path / "form.c"

    def run(args):
        _take_lock(lock)
        if exc_or_signal is KeyboardInterrupt:
            raise KeyboardInterrupt
        os.kill(os.getpid(), signal.SIGTERM)  # main's handler raises Terminated
        raise AssertionError("not reached")

    return main(["arm", "--dl", "10"], commands={"arm": run}), lock


def test_ctrl_c_during_a_compile_removes_its_lock(tmp_path):
    status, lock = _interrupted_by(KeyboardInterrupt, tmp_path)
    assert status == EXIT_INTERRUPTED
    assert not lock.exists()


def test_sigterm_during_a_compile_removes_its_lock(tmp_path):
    status, lock = _interrupted_by(signal.SIGTERM, tmp_path)
    assert status == EXIT_TERMINATED
    assert not lock.exists()


def test_sigterm_of_the_executable_after_the_fe_stack_loaded_removes_the_lock(tmp_path):
    # the executable ends with os._exit once the FE stack is loaded (no unwinding): the
    # lock goes with the on_terminate clean-ups; a stand-in mpi4py marks the stack loaded
    (tmp_path / "mpi4py").mkdir()
    (tmp_path / "mpi4py" / "__init__.py").write_text("")
    lock = tmp_path / "form.c"
    script = f"""
import os, signal, sys
from comparison import cli

def run(args):
    import mpi4py
    with open({str(lock)!r}, "x"):
        pass
    os.kill(os.getpid(), signal.SIGTERM)
    os.read(os.pipe()[0], 1)  # blocked, as in a compile

cli._AS_EXECUTABLE = True
status = cli.main(["arm", "--dl", "10"], commands={{"arm": run}})
os.write(2, b"returned %d" % status)
"""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])}
    proc = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 143, proc.stderr
    assert proc.stderr.strip() == "kresling: terminated"
    assert not lock.exists()


# ------------------------------------------------ the lock protocol (no FE: a stand-in compile)
_HOLDER = """
import os, sys, time
from comparison import _jit_locks
files = _jit_locks.FormFiles(sys.argv[1], "libffcx_forms_t")
lock = _jit_locks.acquire(files)
assert lock is not None
print("compiling", flush=True)
time.sleep(float(sys.argv[2]))
files.cached.write_text("")  # as FFCx marks a finished compile
_jit_locks._finish(files, lock)
"""


def _holder(cache: Path, seconds: float) -> subprocess.Popen:
    """A process that takes the compile of the form ``libffcx_forms_t`` and holds it."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [sys.executable, "-c", _HOLDER, str(cache), str(seconds)],
        env=env,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout.readline().strip() == "compiling"
    return proc


def _acquire(files, timeout: float, within: float = 60.0):
    """:func:`_jit_locks.acquire` (polling every 0.05 s) that fails the test instead of
    hanging when it does not return ``within`` seconds."""
    result = []
    thread = threading.Thread(
        target=lambda: result.append(_jit_locks.acquire(files, timeout=timeout, poll=0.05)),
        daemon=True,
    )
    thread.start()
    thread.join(within)
    assert result, f"acquire did not return in {within} s"
    return result[0]


def test_a_compile_slower_than_the_timeout_is_waited_for(tmp_path, capsys):
    proc = _holder(tmp_path, 3.0)
    files = _jit_locks.FormFiles(tmp_path, "libffcx_forms_t")
    t0 = time.monotonic()
    assert _acquire(files, timeout=1.0) is None  # compiled by the other
    assert time.monotonic() - t0 > 1.5
    assert proc.wait(timeout=30) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1, err
    assert re.fullmatch(
        rf"kresling: waiting for the form compile of PID {proc.pid} "
        r"\(libffcx_forms_t, \d+ s so far\)",
        err[0],
    ), err
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "libffcx_forms_t.c",
        "libffcx_forms_t.c.cached",
    ]


def test_a_killed_compile_is_taken_over_at_once(tmp_path, capsys):
    proc = _holder(tmp_path, 300.0)
    files = _jit_locks.FormFiles(tmp_path, "libffcx_forms_t")
    assert files.c.exists()
    assert files.lock.exists()
    proc.kill()  # SIGKILL: no clean-up runs, the kernel drops the flock
    proc.wait()
    t0 = time.monotonic()
    lock = _acquire(files, timeout=10.0)
    assert lock is not None  # this process compiles it now
    assert time.monotonic() - t0 < 1.0
    assert files.c.exists()
    assert not files.ready()
    assert _jit_locks.holder_pid(files.lock) == os.getpid()
    files.cached.write_text("")
    _jit_locks._finish(files, lock)
    assert not files.lock.exists()
    err = capsys.readouterr().err
    assert err == (
        f"kresling: a form compile of PID {proc.pid} did not finish ({files.c}); "
        "compiling it again\n"
    )


def test_a_c_file_without_a_lock_is_waited_for_until_it_is_old(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(_jit_locks, "_announced", set())  # say it in this test
    files = _jit_locks.FormFiles(tmp_path, "libffcx_forms_t")
    _take_lock(files.c)  # a program that takes no lock compiles it
    done = threading.Timer(1.0, lambda: files.cached.write_text(""))
    done.start()
    assert _acquire(files, timeout=0.5) is None  # waited for it
    done.join()
    assert "waiting for the form compile of a process that takes no lock" in (
        capsys.readouterr().err
    )
    files.cached.unlink()
    old = time.time() - _jit_locks.FOREIGN_STALE_S - 1
    os.utime(files.c, (old, old))  # left behind long ago
    lock = _acquire(files, timeout=10.0)
    assert lock is not None
    lock.release()
    assert "a form compile without a lock" in capsys.readouterr().err


def _fake_jit(behaviour):
    """A stand-in of ``ffcx.codegeneration.jit``: ``compile_forms`` takes the compile
    through the module's ``get_cached_module`` and then does ``behaviour(files)``."""
    jit = types.ModuleType("fake_jit")

    def get_cached_module(module_name, object_names, cache_dir, timeout):
        raise AssertionError("replaced by the patch")

    def compile_forms(cache_dir, name="libffcx_forms_t"):
        obj, _ = jit.get_cached_module(name, ["form_0"], cache_dir, 10)
        if obj is not None:
            return obj
        behaviour(_jit_locks.FormFiles(cache_dir, name))
        return "compiled"

    jit.get_cached_module = get_cached_module
    jit.compile_forms = compile_forms
    jit.compile_expressions = compile_forms
    jit._load_objects = lambda cache_dir, name, names: ("loaded", None)
    _jit_locks.patch(jit)
    return jit


def _finished(files):
    files.cached.write_text("")


def test_the_patched_compile_lets_go_of_its_lock_however_it_ends(tmp_path):
    jit = _fake_jit(_finished)
    assert jit.compile_forms(tmp_path) == "compiled"
    assert jit.compile_forms(tmp_path) == "loaded"
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "libffcx_forms_t.c",
        "libffcx_forms_t.c.cached",
    ]

    def interrupted(files):
        assert files.lock.exists()
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _fake_jit(interrupted).compile_forms(tmp_path / "i")
    assert list((tmp_path / "i").iterdir()) == []  # no C file, no lock file


# ------------------------------------------------ the real form compiler (DOLFINx, FFCx)
_FORM = """
import sys, time
from comparison import _jit_locks
_jit_locks.watch()
import dolfinx_solver
import ffcx.codegeneration.jit as jit
if len(sys.argv) > 2:  # a slow compile: sleep first
    real = jit._compile_objects
    def slow(*args, **kwargs):
        print("compiling", flush=True)
        time.sleep(float(sys.argv[2]))
        return real(*args, **kwargs)
    jit._compile_objects = slow
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI
m = mesh.create_unit_square(MPI.COMM_SELF, 2, 2)
u = fem.Function(fem.functionspace(m, ("Lagrange", 1)))
u.x.array[:] = 2.0
form = fem.form(u * ufl.dx, jit_options={"cache_dir": sys.argv[1], "timeout": 1})
print("value", fem.assemble_scalar(form), flush=True)
"""


def _form_process(cache: Path, sleep: float | None = None) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    args = [sys.executable, "-c", _FORM, str(cache)] + ([] if sleep is None else [str(sleep)])
    return subprocess.Popen(
        args, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


@pytest.mark.fe
def test_real_forms_a_slow_compile_is_waited_for_and_loaded(tmp_path):
    slow = _form_process(tmp_path, 4.0)
    assert slow.stdout.readline().strip() == "compiling"
    waiter = _form_process(tmp_path)
    out, err = waiter.communicate(timeout=120)
    assert waiter.returncode == 0, err
    assert out.strip() == "value 2.0"
    assert re.fullmatch(
        rf"kresling: waiting for the form compile of PID {slow.pid} "
        r"\(libffcx_forms_[0-9a-f]+, \d+ s so far\)",
        err.strip(),
    ), err
    rest, slow_err = slow.communicate(timeout=120)
    assert slow.returncode == 0, slow_err
    assert rest.strip() == "value 2.0"
    assert not list(tmp_path.glob("*.failed"))
    assert not list(tmp_path.glob("*.lock"))


@pytest.mark.fe
def test_real_forms_a_killed_compile_is_recovered_at_once(tmp_path):
    dead = _form_process(tmp_path, 300.0)
    assert dead.stdout.readline().strip() == "compiling"
    dead.kill()
    dead.communicate()
    (c_file,) = tmp_path.glob("*.c")
    assert not c_file.with_suffix(".c.cached").exists()  # the lock FFCx would wait 10 s on
    t0 = time.monotonic()
    proc = _form_process(tmp_path)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert out.strip() == "value 2.0"
    assert err.strip().splitlines() == [
        f"kresling: a form compile of PID {dead.pid} did not finish ({c_file}); compiling it again"
    ]
    assert time.monotonic() - t0 < 60
    assert c_file.with_suffix(".c.cached").exists()
    assert not list(tmp_path.glob("*.lock"))
