"""``kresling report``: the model-versus-FE-versus-experiment comparison report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

NAME = "report"
HELP = "write the comparison report (index.html, results.json, CSV, figures, vtk/)"


def add_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="report", help="output directory (default report)")
    p.add_argument("--quick", action="store_true",
                   help="coarse settings (tests; under a minute)")
    p.add_argument("--no-fe", action="store_true", help="skip the shell FE reference")
    p.add_argument("--no-cache", action="store_true",
                   help="recompute everything (default: reuse results of an interrupted run)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from ..report import ReportConfig, build_report

    cfg = ReportConfig(quick=args.quick, fe=False if args.no_fe else None)
    doc = build_report(Path(args.out), cfg, progress=not args.no_progress,
                       cache_dir=None if args.no_cache else True)
    meta = doc["meta"]
    print(f"wrote {Path(args.out) / 'index.html'} in {meta['runtime_s']:.1f} s "
          f"(shell FE {'on' if meta['shell_fe'] else 'off'}, cache hits {meta['cache_hits']})",
          file=sys.stderr)
    return 0
