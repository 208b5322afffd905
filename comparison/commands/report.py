"""``kresling report``: the model-versus-FE-versus-experiment comparison report.

``--out DIR`` is checked before any work starts: a new path, an empty directory or a
directory an earlier ``kresling report`` wrote (stamp file ``.kresling-report``); any
other path is refused with one line and exit status 2 (see
:func:`comparison._io.atomic_directory`), and so is a ``DIR`` that another report is
writing (the lock ``.DIR.lock`` beside it, :func:`comparison._flock.output_lock`).

An item that fails (a section, or one of the Table's nonlinear FE bends) does not end the
report: the report is written with the failed items listed at the top of the page and in
``results.json["meta"]["failed"]``, one ``kresling: warning:`` line per failed item, and
exit status 0 (as ``kresling sweep`` writes a failed design as a row with its reason).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

NAME = "report"
HELP = "write the comparison report (index.html, results.json, CSV, figures, vtk/)"


def add_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out",
        default="report",
        help="output directory (default report): new, empty, or an earlier report; "
        "never a directory with other files",
    )
    p.add_argument("--quick", action="store_true", help="coarse settings (tests; under a minute)")
    p.add_argument("--no-fe", action="store_true", help="skip the shell FE reference")
    p.add_argument(
        "--no-cache",
        action="store_true",
        help="recompute everything (default: reuse results of an interrupted run)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--with",
        dest="extended",
        default="",
        metavar="STUDIES",
        help="extended studies, comma-separated: specimen (specimen FE, calibration, gap "
        "ledger; about 160 FE bends), fe-snap (FE snap-through paths); full report with FE",
    )


def run(args: argparse.Namespace) -> int:
    from .._io import (
        REPORT_STAMP,
        check_output_dir,
        check_replaceable_dir,
        no_petsc_signal_handlers,
    )
    from ..report.config import EXTENDED_STUDIES

    extended = tuple(dict.fromkeys(x.strip() for x in args.extended.split(",") if x.strip()))
    unknown = [x for x in extended if x not in EXTENDED_STUDIES]
    if unknown:
        raise ValueError(
            f"--with {','.join(unknown)}: unknown; choose from {','.join(EXTENDED_STUDIES)}"
        )
    if extended and (args.quick or args.no_fe):
        raise ValueError("--with needs the full report with the FE (not --quick or --no-fe)")
    no_petsc_signal_handlers()
    check_output_dir(args.out, "--out")
    check_replaceable_dir(args.out, "--out", REPORT_STAMP)

    from ..report import ReportConfig, build_report

    cfg = ReportConfig(quick=args.quick, fe=False if args.no_fe else None, extended=extended)
    doc = build_report(
        Path(args.out),
        cfg,
        progress=not args.no_progress,
        cache_dir=None if args.no_cache else True,
    )
    meta = doc["meta"]
    for f in meta["failed"]:
        print(
            f"kresling: warning: report section {f['section']!r}: {f['item']} failed: "
            f"{f['reason']}",
            file=sys.stderr,
        )
    failed = f", {len(meta['failed'])} failed items" if meta["failed"] else ""
    print(
        f"wrote {Path(args.out) / 'index.html'} in {meta['runtime_s']:.1f} s "
        f"(shell FE {'on' if meta['shell_fe'] else 'off'}, cache hits {meta['cache_hits']}"
        f"{failed})",
        file=sys.stderr,
    )
    return 0
