"""The ``kresling`` command line: ``main(argv=None) -> int`` with one subcommand per module.

Each subcommand lives in :mod:`comparison.commands` as a module with ``NAME``,
``HELP``, ``add_args(parser)`` and ``run(args) -> int``.  The modules import heavy
packages (gmsh, dolfinx) only inside ``run``, so ``kresling design`` or a
bar-hinge ``kresling bend`` never loads them.

Errors in the user's input (:class:`UsageError`, :class:`bar_hinge.design.DesignError`
and other ``ValueError``) print one line on stderr and return 2.
"""

from __future__ import annotations

import os

# The bar-hinge systems are small (10^2 - 10^3 DOFs): a multithreaded BLAS only adds
# overhead there, so the command line runs it single-threaded unless the user says otherwise.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import importlib  # noqa: E402
import sys  # noqa: E402
from collections.abc import Sequence  # noqa: E402

__all__ = ["COMMANDS", "UsageError", "main"]

#: Subcommand modules under comparison.commands, in the order shown by --help.
COMMANDS = ("design", "bend", "snap", "mesh", "pattern", "arm", "sweep", "select", "run",
            "report")


class UsageError(ValueError):
    """Bad command-line input; reported as one line with exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, no usage dump
        raise UsageError(f"{self.prog}: {message}")


def _available_commands():
    for name in COMMANDS:
        try:
            yield importlib.import_module(f"comparison.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"comparison.commands.{name}":
                raise


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="kresling", description="Kresling origami module models.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module in _available_commands():
        p = sub.add_parser(module.NAME, help=module.HELP, description=module.HELP)
        module.add_args(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    try:
        args = build_parser().parse_args(list(argv) if argv is not None else None)
        return int(args._run(args) or 0)
    except UsageError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    except ValueError as exc:  # DesignError and friends: bad input, no traceback
        print(f"kresling: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("kresling: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
