"""Subcommands of the ``kresling`` command line (see :mod:`comparison.cli`)."""
