"""SIGTERM and SIGHUP handling of the command line (comparison._signals)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from comparison import _signals
from comparison._io import atomic_directory


class _Exited(BaseException):
    """Stands in for ``os._exit`` of the executable."""


def _exit_now():
    raise _Exited()


@pytest.fixture
def handler():
    previous = _signals.install(_exit_now, exit_when=lambda: True)
    yield
    _signals.restore(previous)


def _sigterm():
    os.kill(os.getpid(), signal.SIGTERM)


def test_without_exit_now_sigterm_raises_terminated():
    previous = _signals.install()
    try:
        with pytest.raises(_signals.Terminated):
            _sigterm()
    finally:
        _signals.restore(previous)


def test_exit_now_runs_the_cleanups_newest_first(handler):
    ran = []
    with (
        pytest.raises(_Exited),
        _signals.on_terminate(lambda: ran.append("outer")),
        _signals.on_terminate(lambda: ran.append("inner")),
    ):
        _sigterm()
    assert ran == ["inner", "outer"]


def test_exit_when_false_unwinds_instead():
    previous = _signals.install(_exit_now, exit_when=lambda: False)
    try:
        with pytest.raises(_signals.Terminated):
            _sigterm()
    finally:
        _signals.restore(previous)


def test_deferred_holds_the_signal_until_the_block_ends(handler):
    steps = []

    def block():
        with _signals.deferred():
            _sigterm()
            steps.append("after the signal, inside the block")

    with pytest.raises(_Exited):
        block()
    assert steps == ["after the signal, inside the block"]


def test_sigterm_in_an_atomic_directory_removes_it_and_keeps_the_old_one(handler, tmp_path):
    out = tmp_path / "rep"
    with atomic_directory(out) as tmp:
        (tmp / "index.html").write_text("old report")

    def new_report():
        with atomic_directory(out) as tmp:
            (tmp / "index.html").write_text("new")
            _sigterm()

    with pytest.raises(_Exited):
        new_report()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]
    assert (out / "index.html").read_text() == "old report"


# ------------------------------------------- the executable's watcher thread (subprocesses)
ROOT = Path(__file__).resolve().parents[2]

_PRELUDE = """
import ctypes, os, signal, sys
from comparison import _signals

def exit_now():
    os.write(2, b"exit_now\\n")
    os._exit(143)

def block_in_a_read():  # a blocking call of the main thread, as a read from a worker
    r, _w = os.pipe()
    os.read(r, 1)
    os.write(2, b"the read returned\\n")
"""


def _run_script(script: str, tmp_path: Path, *, fake_stack: bool = True):
    """Run ``script`` after the prelude; a stand-in ``mpi4py`` (an FE-stack name) on the path."""
    path = [str(ROOT)]
    if fake_stack:
        (tmp_path / "mpi4py").mkdir()
        (tmp_path / "mpi4py" / "__init__.py").write_text("")
        path.insert(0, str(tmp_path))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(path)}
    proc = subprocess.run(
        [sys.executable, "-c", _PRELUDE + textwrap.dedent(script)],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    return proc.returncode, proc.stderr.splitlines()


def test_watcher_takes_sigterm_that_a_library_handler_would_have_taken(tmp_path):
    # METIS (inside MUMPS) replaces the SIGTERM handler while it orders: with the signal
    # blocked and taken by the watcher thread, the replaced handler never runs
    status, err = _run_script(
        """
        _signals.install(exit_now, watcher=True)
        assert signal.SIGTERM not in signal.pthread_sigmask(signal.SIG_BLOCK, [])
        import mpi4py  # the first module of the FE stack
        assert signal.SIGTERM in signal.pthread_sigmask(signal.SIG_BLOCK, [])
        libc = ctypes.CDLL(None)
        libc.signal.argtypes = [ctypes.c_int, ctypes.c_void_p]
        libc.signal(signal.SIGTERM, None)  # SIG_DFL: without the watcher, killed by SIGTERM
        with _signals.on_terminate(lambda: os.write(2, b"clean-up\\n")):
            os.kill(os.getpid(), signal.SIGTERM)
            block_in_a_read()
        """,
        tmp_path,
    )
    assert (status, err) == (143, ["clean-up", "exit_now"])


def test_without_the_fe_stack_the_signal_is_not_blocked_and_unwinds(tmp_path):
    status, err = _run_script(
        """
        _signals.install(exit_now, watcher=True)
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            block_in_a_read()
        except _signals.Terminated:
            blocked = signal.SIGTERM in signal.pthread_sigmask(signal.SIG_BLOCK, [])
            os.write(2, b"unwound, blocked=%d\\n" % blocked)
        """,
        tmp_path,
    )
    assert (status, err) == (0, ["unwound, blocked=0"])


def test_the_fe_stack_counts_as_loaded_from_its_first_import(tmp_path):
    # a SIGTERM while the stack is half-imported (libpetsc mapped, petsc4py.PETSc not yet
    # in sys.modules) ends the process without unwinding, like one after the import
    status, err = _run_script(
        """
        _signals.install(exit_now)
        assert not _signals.petsc_loaded()
        import mpi4py
        assert _signals.petsc_loaded() and "petsc4py.PETSc" not in sys.modules
        try:
            os.kill(os.getpid(), signal.SIGTERM)
        except _signals.Terminated:
            os.write(2, b"unwound\\n")
        """,
        tmp_path,
    )
    assert (status, err) == (143, ["exit_now"])


def test_deferred_holds_the_signal_with_the_watcher(tmp_path):
    status, err = _run_script(
        """
        import time
        _signals.install(exit_now, watcher=True)
        import mpi4py
        with _signals.deferred():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.5)  # the watcher hands the signal on meanwhile
            os.write(2, b"block finished\\n")
        os.write(2, b"after the block\\n")
        """,
        tmp_path,
    )
    assert (status, err) == (143, ["block finished", "exit_now"])


@pytest.mark.fe
def test_sigterm_while_metis_has_its_handler_in_place(tmp_path):
    # METIS_NodeND calls gk_sigtrap(), which makes gk_sigthrow (a longjmp out of the
    # ordering) the SIGTERM handler until gk_siguntrap(): a SIGTERM in that window used to
    # abort MUMPS (exit status 157) or crash the report
    status, err = _run_script(
        """
        from pathlib import Path
        _signals.no_petsc_signal_handlers()  # as the command line does
        _signals.install(exit_now, watcher=True)  # before the stack starts its threads
        import dolfinx_solver
        from mpi4py import MPI
        from petsc4py import PETSc
        lib = Path(dolfinx_solver.__file__).parent / "lib" / "libmetis.so"
        metis = ctypes.CDLL(str(lib))
        metis.gk_sigtrap()
        os.kill(os.getpid(), signal.SIGTERM)
        block_in_a_read()
        """,
        tmp_path,
        fake_stack=False,
    )
    assert (status, err) == (143, ["exit_now"])


# ------------------------------------------------------------------------- SIGHUP
def test_sighup_raises_terminated_with_its_number():
    previous = _signals.install()
    try:
        with pytest.raises(_signals.Terminated) as info:
            os.kill(os.getpid(), signal.SIGHUP)
        assert info.value.signum == signal.SIGHUP
    finally:
        _signals.restore(previous)
    assert signal.getsignal(signal.SIGHUP) is not _signals._handler


def test_sighup_ends_the_command_line_with_129(capsys):
    from comparison.cli import EXIT_HUNG_UP, main

    def run(args):
        os.kill(os.getpid(), signal.SIGHUP)
        raise AssertionError("not reached")

    assert main(["arm", "--dl", "10"], commands={"arm": run}) == EXIT_HUNG_UP == 129
    assert capsys.readouterr().err.splitlines() == ["kresling: hung up (SIGHUP)"]


def test_sighup_of_the_executable_after_the_fe_stack_loaded(tmp_path):
    # the watcher thread takes SIGHUP like SIGTERM; the executable ends with os._exit(129)
    status, err = _run_script(
        """
        from comparison import cli

        def run(args):
            import mpi4py
            with _signals.on_terminate(lambda: os.write(2, b"clean-up\\n")):
                assert signal.SIGHUP in signal.pthread_sigmask(signal.SIG_BLOCK, [])
                os.kill(os.getpid(), signal.SIGHUP)
                block_in_a_read()

        cli._AS_EXECUTABLE = True
        cli.main(["arm", "--dl", "10"], commands={"arm": run})
        os.write(2, b"returned\\n")
        """,
        tmp_path,
    )
    assert (status, err) == (129, ["clean-up", "kresling: hung up (SIGHUP)"])


@pytest.mark.fe
def test_sighup_is_not_taken_by_the_debug_handler_of_ucx(tmp_path):
    # MPICH loads UCX, whose libucs makes SIGHUP its debug signal (UCX_DEBUG_SIGNO): without
    # the watcher the signal was swallowed there and the run went on
    status, err = _run_script(
        """
        _signals.no_petsc_signal_handlers()
        _signals.install(exit_now, watcher=True)
        import dolfinx_solver
        from mpi4py import MPI
        from petsc4py import PETSc
        os.kill(os.getpid(), signal.SIGHUP)
        block_in_a_read()
        """,
        tmp_path,
        fake_stack=False,
    )
    assert (status, err) == (143, ["exit_now"])


def test_an_ignored_sighup_stays_ignored(tmp_path):
    # nohup kresling ...: the user asked the run to survive the terminal
    status, err = _run_script(
        """
        import time
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
        previous = _signals.install(exit_now, watcher=True)
        os.kill(os.getpid(), signal.SIGHUP)
        import mpi4py
        os.kill(os.getpid(), signal.SIGHUP)
        time.sleep(0.3)
        _signals.restore(previous)
        assert signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
        os.write(2, b"survived\\n")
        """,
        tmp_path,
    )
    assert (status, err) == (0, ["survived"])


@pytest.mark.slow
def test_sighup_ends_a_report_with_one_line_and_nothing_left(tmp_path):
    out = tmp_path / "rep"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [
            str(Path(sys.executable).parent / "kresling"),
            "report",
            "--quick",
            "--no-fe",
            "--no-progress",
            "--no-cache",
            "--out",
            str(out),
        ],
        cwd=tmp_path,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    lock = tmp_path / ".rep.lock"
    deadline = time.monotonic() + 60
    while not lock.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)  # inside the report's work
    proc.send_signal(signal.SIGHUP)
    _, err = proc.communicate(timeout=120)
    assert (proc.returncode, err.splitlines()) == (129, ["kresling: hung up (SIGHUP)"])
    assert sorted(p.name for p in tmp_path.iterdir()) == []


# ------------------------------------------------------------- one rank of an MPI run killed
_RANK = """
import os, sys, time
from pathlib import Path
from comparison import cli

def main():
    rank = os.environ["PMI_RANK"]
    Path(sys.argv[1], f"rank{rank}").write_text(str(os.getpid()))
    time.sleep(float(sys.argv[2]))
    return 0

cli.main = main
cli.console()
"""


def _mpi_run(tmp_path: Path, seconds: float, kill: signal.Signals | None):
    """Two ranks of the executable (its ``main`` a sleep); ``kill`` sent to rank 1."""
    mpiexec = Path(sys.executable).parent / "mpiexec"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(
        [str(mpiexec), "-n", "2", sys.executable, "-c", _RANK, str(tmp_path), str(seconds)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    rank1 = tmp_path / "rank1"
    deadline = time.monotonic() + 60
    while not (rank1.exists() and (tmp_path / "rank0").exists()) and time.monotonic() < deadline:
        time.sleep(0.05)
    if kill is not None:
        time.sleep(0.3)
        os.kill(int(rank1.read_text()), kill)
    out, err = proc.communicate(timeout=120)
    return proc.returncode, out, err.splitlines()


@pytest.mark.fe
@pytest.mark.parametrize(
    ("kill", "status"), [(signal.SIGKILL, 9), (signal.SIGTERM, 15)], ids=["KILL", "TERM"]
)
def test_a_killed_rank_gives_one_line(kill, status, tmp_path):
    # rank 0 is killed by the launcher; mpiexec's status is rank 1's (the stand-in main has
    # no SIGTERM handler: the signal's number, not the 143 of the executable's handler)
    from comparison._mpi_watch import LINE

    code, _, err = _mpi_run(tmp_path, 60.0, kill)
    assert (code, err) == (status, [LINE])


@pytest.mark.fe
def test_an_mpi_run_that_ends_by_itself_says_nothing_more(tmp_path):
    assert _mpi_run(tmp_path, 0.5, None) == (0, "", [])
