"""Silencing the C-level standard error of CasADi while a failure is handled by the caller."""

from __future__ import annotations

import contextlib
import io
import os
import sys
from collections.abc import Iterator

__all__ = ["quiet_native_stderr"]

_DEVNULL: list[int] = []


def _devnull() -> int:
    """A file descriptor open on the null device (opened once per process)."""
    if not _DEVNULL:
        _DEVNULL.append(os.open(os.devnull, os.O_WRONLY))
    return _DEVNULL[0]


@contextlib.contextmanager
def quiet_native_stderr() -> Iterator[None]:
    """Send the C-level standard error to /dev/null for the duration.

    CasADi prints the inputs of every function of the call stack to the C
    ``stderr`` when an integrator fails (a swimmer hitting the wall), and
    IPOPT's evaluation warnings when a trial point leaves a model's domain;
    the callers report failures themselves (an exception, ``converged=False``).
    CasADi's own warnings go through Python's ``sys.stderr``, which is replaced
    by a sink meanwhile too (so they stay quiet under pytest or in notebooks,
    where ``sys.stderr`` is not the C stream).
    """
    with contextlib.redirect_stderr(io.StringIO()):
        try:
            fd = sys.__stderr__.fileno()
        except (AttributeError, OSError, ValueError):  # no real file descriptor (notebooks, captured streams)
            yield
            return
        sys.__stderr__.flush()
        saved = os.dup(fd)
        try:
            os.dup2(_devnull(), fd)
            yield
        finally:
            os.dup2(saved, fd)
            os.close(saved)
