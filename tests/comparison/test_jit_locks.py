"""An interrupted form compile leaves no JIT lock behind (:mod:`comparison._jit_locks`):
the C files this process created exclusively and whose compile did not finish are removed
on Ctrl-C and SIGTERM, others stay."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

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
