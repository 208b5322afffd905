"""Which errors fail one item of a long job: the item is reported with its reason and the
job goes on (the report's sections, the Table's nonlinear FE bends).

An interruption (``KeyboardInterrupt``, :class:`comparison._signals.Terminated`: not
``Exception``) ends the job; so does an output file system that refuses writes (full,
over quota, read-only, a file-size limit), under which the rest of the job could not be
written either.
"""

from __future__ import annotations

import errno

__all__ = ["FATAL_ERRNOS", "is_item_failure", "reason"]

#: ``OSError`` numbers that end the whole job rather than one item.
FATAL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EFBIG})


def is_item_failure(exc: BaseException) -> bool:
    """Whether ``exc`` fails one item only (an ordinary error of its computation)."""
    if not isinstance(exc, Exception):
        return False
    return not (isinstance(exc, OSError) and exc.errno in FATAL_ERRNOS)


def reason(exc: BaseException) -> str:
    """``exc`` as one line, ``"TypeName: message"``."""
    text = " ".join(str(exc).split())
    name = type(exc).__name__
    return f"{name}: {text}" if text else name
