"""Running a sweep from the command line (shared by ``kresling sweep`` and ``kresling
select``): the output paths checked before any work, then :func:`run_sweep`."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ._grid_args import check_run_args, config_from_args, points_from_args


def check_output_args(args: argparse.Namespace, out) -> None:
    """``--out`` (and, for a symbolic link, its target) and ``--plot``, before any work.

    :func:`comparison._io.check_output_file` / ``check_output_dir`` probe the directory
    (a file created and removed); a link's target is checked as well, and an existing
    ``--out`` is opened for appending, so that a path that only looks writable fails here,
    not after the designs have been computed.  ``--out`` is a resumable file (its header
    is checked by the sweep); the figures of ``--plot`` replace only files kresling wrote,
    unless ``--force`` (:func:`check_plot_dir`).
    """
    from comparison._io import check_output_file
    from comparison.studies.sweep import real_path

    plot = getattr(args, "plot", None)
    if out is not None and plot is not None:
        check_distinct(out, plot)
    if out is not None:
        check_output_file(out, "--out", resumable=True)
        try:
            Path(out).stat()
        except FileNotFoundError:
            pass
        except OSError as exc:  # a loop of links, a name too long, ...
            raise ValueError(f"--out {str(out)!r} cannot be written: {exc.strerror}") from None
        target = real_path(out)
        if str(target) != str(Path(out).absolute()):  # a link: the target gets written
            check_output_file(target, "--out (link target)", resumable=True)
        if target.exists():
            try:
                open(target, "a").close()
            except OSError as exc:
                raise ValueError(f"--out {str(out)!r} cannot be written: {exc.strerror}") from None
    if plot is not None:
        check_plot_dir(plot, getattr(args, "force", False))


def check_distinct(out, plot) -> None:
    """Refuse ``--out`` that is the ``--plot`` directory or one of its figures."""
    from comparison.sweep_figures import FIGURE_NAMES

    target = os.path.abspath(out)
    taken = [os.path.abspath(plot)] + [
        os.path.abspath(Path(plot, n)) for n in FIGURE_NAMES.values()
    ]
    if target in taken or os.path.realpath(out) in map(os.path.realpath, taken):
        raise ValueError(
            f"--out {str(out)!r} and --plot {str(plot)!r} name the same path (the CSV and the "
            f"directory of the figures, or one of the figures); give two different paths"
        )


def check_plot_dir(plot, force: bool = False) -> None:
    """``--plot``: a directory that can be written, none of whose figure files is a file
    kresling did not write (unless ``force``)."""
    from comparison._io import check_output_dir, check_replaceable_files
    from comparison.sweep_figures import FIGURE_NAMES

    check_output_dir(plot, "--plot")
    check_replaceable_files([Path(plot, n) for n in FIGURE_NAMES.values()], "--plot", force)


def execute(args: argparse.Namespace, out, evaluate=None):
    """Run the sweep of the arguments; None on MPI worker ranks.

    Every argument is checked, and the grid sized, before the first design is computed.
    ``evaluate`` is the per-design function of :func:`run_sweep` (default
    ``evaluate_design``).
    """
    from comparison.studies.sweep import evaluate_design, run_sweep

    check_run_args(args)
    config = config_from_args(args)
    points = points_from_args(args)
    check_output_args(args, out)
    return run_sweep(
        points,
        out,
        config,
        workers=args.workers,
        mpi=args.mpi,
        progress=not args.no_progress,
        evaluate=evaluate or evaluate_design,
    )


def report_run_failure(exc: BaseException) -> int:
    """One line for a sweep that broke while running (a worker killed, the disk full);
    exit status 1.  The finished rows are in the file: the same command resumes."""
    from comparison.cli import report_error

    if isinstance(exc, BrokenPipeError):  # the reader of stdout left: the CLI's exit 141
        raise exc
    if isinstance(exc, OSError):
        report_error(f"kresling: error: {exc.filename or 'output'}: {exc.strerror or exc}")
    else:
        report_error(f"kresling: error: {exc}")
    return 1
