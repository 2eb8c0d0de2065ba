"""Keep solver plugins off stdout.

Several CasADi plugins (feasiblesqpmethod, bonmin, uno, blocksqp's qpOASES banner) print from C/C++
regardless of their options.  Python's ``contextlib.redirect_stdout`` cannot see those writes, so this
redirects file descriptor 1 itself, and flushes the C stdio buffer before restoring it (otherwise text
buffered while redirected would reach the real stdout later).
"""
from __future__ import annotations

import ctypes
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager

try:
    _LIBC = ctypes.CDLL(None)
except OSError:  # pragma: no cover - platforms without a C library handle
    _LIBC = None

#: Where plugin chatter goes: ``"devnull"`` (default) or ``"stderr"`` (``OPTIGRIP_SOLVER_OUTPUT=stderr``).
TARGET_ENV = "OPTIGRIP_SOLVER_OUTPUT"


def _flush_all() -> None:
    try:
        sys.stdout.flush()
    except (AttributeError, ValueError):
        pass
    if _LIBC is not None:
        _LIBC.fflush(None)


@contextmanager
def solver_output(to: str | None = None, stderr: bool = False) -> Iterator[None]:
    """Send everything written to fd 1 inside the block to ``to`` ("devnull" | "stderr").

    ``stderr=True`` also silences fd 2 (CasADi's warnings), for worker processes whose only output
    is their return value.  Nesting is safe; without real descriptors the block runs unchanged.
    """
    to = to or os.environ.get(TARGET_ENV, "devnull")
    fds = (1, 2) if stderr and to != "stderr" else (1,)
    try:
        saved = [os.dup(fd) for fd in fds]
    except OSError:
        yield
        return
    _flush_all()
    target = os.dup(2) if to == "stderr" else os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            os.dup2(target, fd)
        yield
    finally:
        _flush_all()
        for fd, old in zip(fds, saved):
            os.dup2(old, fd)
            os.close(old)
        os.close(target)
