"""``kresling select``: the design with the largest stiffness ratio under constraints.

``--csv FILE`` reads a consistent snapshot of a sweep file, also while a sweep writes it
(:func:`comparison.studies.sweep.storage.read_snapshot`): the selection is over the
complete rows present, with one ``kresling: warning:`` line saying that the sweep is still
running (``K of M designs so far``) or that the file holds fewer designs than its sweep
was to write (an interrupted sweep), and ``"complete": false`` in the JSON.  Rows that
cannot be trusted (NaN, unknown status, a derived column contradicting its inputs, ...)
are skipped with one warning line naming the file, the line of the first one and their
count.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

from ._common import print_json
from ._grid_args import add_config_args, add_grid_args, add_run_args

NAME = "select"
HELP = (
    "pick the design maximizing K_B(1)/K_B(0) under constraints from a sweep CSV "
    "(or run the sweep) and explain the choice"
)


def _range(text: str | None, name: str, unit: str = ""):
    if text is None:
        return None
    parts = text.split(":")
    try:
        low, high = (float(s) for s in parts)
    except ValueError:
        raise ValueError(f"{name} must be low:high{unit}, got {text!r}") from None
    if not (math.isfinite(low) and math.isfinite(high) and low <= high):
        raise ValueError(f"{name} must be low:high with finite low <= high, got {text!r}")
    return (low, high)


def add_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--csv",
        default=None,
        help="sweep CSV to select from (default: run the grid given by --N --lam --L0 --R)",
    )
    g = p.add_argument_group("constraints")
    g.add_argument(
        "--min-L0",
        type=float,
        default=None,
        help="smallest contracted length L_(0) [mm] (bending freedom)",
    )
    g.add_argument(
        "--min-F-snap",
        type=float,
        default=None,
        help="smallest axial snap-through force [N] (robustness to payloads)",
    )
    g.add_argument("--N-range", default=None, help="allowed N as low:high")
    g.add_argument("--lam-range", default=None, help="allowed lam as low:high")
    g.add_argument("--L0-range", default=None, help="allowed L_(0) as low:high [mm]")
    g.add_argument(
        "--bistable",
        action="store_true",
        help="only designs that stay contracted after the snap-through",
    )
    s = p.add_argument_group("sweep to run without --csv (defaults: the paper's grid)")
    add_grid_args(s)
    s.add_argument("--out", default=None, help="also keep the sweep in this CSV (resumable)")
    add_config_args(p)
    add_run_args(p)
    p.add_argument("--json", action="store_true", help="print JSON")


def constraints_from_args(args: argparse.Namespace):
    from comparison.studies.select import Constraints

    if args.min_L0 is not None and not math.isfinite(args.min_L0):
        raise ValueError(f"--min-L0 must be a finite length in mm, got {args.min_L0}")
    if args.min_F_snap is not None and not math.isfinite(args.min_F_snap):
        raise ValueError(f"--min-F-snap must be a finite force in N, got {args.min_F_snap}")
    return Constraints(
        min_L0_mm=args.min_L0,
        min_F_snap_N=args.min_F_snap,
        N_range=_range(args.N_range, "--N-range"),
        lam_range=_range(args.lam_range, "--lam-range"),
        L0_range_mm=_range(args.L0_range, "--L0-range", " [mm]"),
        bistable_only=args.bistable,
    )


#: Largest sweep CSV that select reads: LIMITS["sweep_designs"] rows of about 400 bytes are
#: 80 MB; 1 GiB leaves room and still refuses a wrong file (a disk image, a log).
MAX_CSV_BYTES = 1 << 30


def check_input_file(path: str, option: str) -> Path:
    """A readable regular file at ``path`` (checked before any work), else one-line ValueError."""
    text = str(path)
    if not text.strip():
        raise ValueError(f"{option} must be a file path, got an empty string")
    p = Path(text)
    if not p.exists():
        raise ValueError(f"{option}: cannot read {text!r} (no such file)")
    if p.is_dir():
        raise ValueError(f"{option}: {text!r} is a directory; give a sweep CSV file")
    if not p.is_file():
        raise ValueError(f"{option}: {text!r} is not a regular file")
    if not os.access(p, os.R_OK):
        raise ValueError(f"{option}: cannot read {text!r} (permission denied)")
    size = p.stat().st_size
    if size > MAX_CSV_BYTES:
        raise ValueError(
            f"{option}: {text!r} has {size} bytes, more than a sweep of the "
            f"largest grid ({MAX_CSV_BYTES} bytes); not a sweep file?"
        )
    return p


def _warn(message: str) -> None:
    print(f"kresling: warning: {message}", file=sys.stderr)


def read_csv(text: str):
    """The :class:`~comparison.studies.sweep.storage.SweepSnapshot` of ``--csv text``
    (checked first: :func:`check_input_file`)."""
    from comparison.studies.sweep.storage import read_snapshot

    path = check_input_file(text, "--csv")
    try:
        return read_snapshot(path)
    except OSError as exc:
        raise ValueError(f"--csv: cannot read {text!r} ({exc.strerror})") from None


def incomplete_note(text: str, snapshot) -> str | None:
    """Why the rows of ``snapshot`` (of the file ``text``) are not the whole sweep, or
    None: a sweep still running, or fewer designs than the header records."""
    have, expected = len(snapshot.rows), snapshot.expected
    if snapshot.running:
        so_far = f"{have} of {expected}" if expected is not None else f"{have}"
        return f"{text} is being written by a running sweep ({so_far} designs so far)"
    if expected is not None and have < expected:
        return (
            f"{text} holds {have} of the {expected} designs of its sweep (an interrupted "
            "sweep: run it again to finish)"
        )
    return None


def run(args: argparse.Namespace) -> int:
    from comparison.studies.select import explain, select_design, selection_payload

    constraints = constraints_from_args(args)
    note = None
    if args.csv is not None:
        if args.out is not None:
            raise ValueError("--out keeps a sweep that select runs; with --csv there is none")
        snapshot = read_csv(args.csv)
        rows, expected = snapshot.rows, snapshot.expected
        note = incomplete_note(args.csv, snapshot)
    else:
        from comparison.studies.sweep import WorkerDied

        from ._sweep_run import execute, report_run_failure

        try:
            result = execute(args, args.out)
        except (WorkerDied, OSError) as exc:
            return report_run_failure(exc)
        if result is None:  # MPI worker rank
            return 0
        rows, expected = result.rows, len(result.rows)
    try:
        selection = select_design(rows, constraints)
    except ValueError as exc:
        if note is None:
            raise
        raise ValueError(f"{exc} ({note})") from None
    if note is not None:
        _warn(f"{note}; the selection is over those")
    if selection.first_untrusted is not None and args.csv is not None:
        index, problem = selection.first_untrusted
        _warn(
            f"{args.csv}: skipped {selection.untrusted} untrusted "
            f"row{'s' if selection.untrusted > 1 else ''} (first: line "
            f"{snapshot.line_numbers[index]}: {problem})"
        )
    if args.json:
        payload = selection_payload(selection)
        payload.update(complete=note is None, designs_expected=expected)
        if expected is None:
            payload["designs_expected_null_reason"] = "the sweep file does not record it"
        print_json(payload)
    else:
        print(explain(selection))
    return 0
