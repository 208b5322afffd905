"""The stored study data the report reads: package data of ``comparison`` (an installed,
non-editable package carries it), each file checked against its schema when it is read
(:mod:`comparison.data.schema`).

* :data:`SNAP_PATHS_DIR` (``kresling_snap/``): the whole FE snap-through paths, one JSON
  file per design and mesh, written by ``benchmarks/bench_shell_snap.py snap ... --store``
  and read by :mod:`comparison.studies.fe_snap_paths`;
* :data:`NL_STUDY_DIR` (``kresling_nl_study/``): the mesh study of the nonlinear FE bend,
  one JSON line per case and run, written by ``benchmarks/bench_shell_kresling_nl.py study
  --store NAME`` and read by :mod:`comparison.studies.nl_mesh_study`.

The benchmark scripts write here through these constants; nothing in the library reads
``benchmarks/``.
"""

from __future__ import annotations

import pathlib

__all__ = ["DATA_DIR", "NL_STUDY_DIR", "SNAP_PATHS_DIR"]

#: This package's directory: the stored data files live in its subdirectories.
DATA_DIR = pathlib.Path(__file__).resolve().parent
#: The JSON files of the stored whole FE snap paths (``docs/shell_fe_snap.md``).
SNAP_PATHS_DIR = DATA_DIR / "kresling_snap"
#: The JSON-lines files of the nonlinear FE bend's mesh study (``docs/shell_fe.md``).
NL_STUDY_DIR = DATA_DIR / "kresling_nl_study"
