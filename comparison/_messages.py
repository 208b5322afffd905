"""One ``kresling:`` line on stderr that leaves a progress bar intact."""

from __future__ import annotations

import contextlib
import sys

__all__ = ["say"]


def say(text: str) -> None:
    """Print ``kresling: text`` on stderr, through tqdm when it is loaded (a progress bar
    stays intact); never imports tqdm, never raises (stderr gone: nothing left to tell)."""
    line = f"kresling: {text}"
    tqdm = getattr(sys.modules.get("tqdm"), "tqdm", None)
    with contextlib.suppress(OSError, ValueError, AttributeError):
        if tqdm is not None:
            tqdm.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr, flush=True)
