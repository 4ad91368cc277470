"""Threading policy of compiled evaluation, and the lock of symbolic CasADi work.

CasADi releases the GIL while a Function is evaluated, and its symbolic
machinery is not thread-safe. This module owns the rules that follow:

- :data:`SYMBOLIC_LOCK` serialises symbolic work (building expressions,
  building, serialising and rebuilding Functions) between threads;
- :func:`map_threads` / :func:`single_threaded` decide how many CasADi threads a
  batched (mapped) evaluation uses, and :func:`map_function` builds that map;
- :class:`BufferedCall` is the copy-free single-point caller of a Function,
  one per thread (it holds the function's evaluation memory);
- :func:`casadi_name` turns a system name into a valid CasADi function name.
"""

from __future__ import annotations

import contextlib
import os
import re
import threading
from collections.abc import Iterator
from typing import Any

import casadi as ca
import numpy as np

from ._errors import InvalidInputError

__all__ = ["SYMBOLIC_LOCK", "BufferedCall", "casadi_name", "map_function", "map_threads", "single_threaded"]


class _ForkSafeLock:
    """A re-entrant lock that a child process forked while another thread held it gets afresh (no deadlock)."""

    def __init__(self) -> None:
        self._lock = threading.RLock()
        if hasattr(os, "register_at_fork"):
            os.register_at_fork(after_in_child=self._renew)

    def _renew(self) -> None:
        self._lock = threading.RLock()

    def __enter__(self) -> bool:
        return self._lock.__enter__()

    def __exit__(self, *exc: Any) -> None:
        self._lock.__exit__(*exc)


SYMBOLIC_LOCK = _ForkSafeLock()
"""Serialises symbolic CasADi work (building, serialising, rebuilding functions) between threads.

Code that builds expressions or Functions from several threads (e.g. sweeps on
a thread pool) holds this lock meanwhile (``with SYMBOLIC_LOCK: ...``).
"""


_THREADS = threading.local()


def map_threads() -> int:
    """Threads a batched (mapped) evaluation runs on.

    ``$LIECONTROL_THREADS`` if set, else the CPUs this process may run on;
    1 inside :func:`single_threaded` (sweep chunks run by an executor, which
    parallelises already).
    """
    override = getattr(_THREADS, "count", None)
    if override is not None:
        return override
    env = os.environ.get("LIECONTROL_THREADS")
    if env:
        try:
            count = int(env)
        except ValueError:
            count = 0
        if count < 1:
            raise InvalidInputError(f"the environment variable LIECONTROL_THREADS must be an integer >= 1, got {env!r}")
        return count
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def single_threaded() -> Iterator[None]:
    """Within this block (on this thread) batched evaluations use one thread."""
    previous = getattr(_THREADS, "count", None)
    _THREADS.count = 1
    try:
        yield
    finally:
        _THREADS.count = previous


def map_function(fn: ca.Function, n: int) -> ca.Function:
    """``fn`` mapped over ``n`` columns, on :func:`map_threads` CasADi threads when there are enough columns.

    CasADi's thread map gives each thread its own evaluation memory; the
    results are identical to the serial map.
    """
    threads = min(map_threads(), n)
    return fn.map(n, "thread", threads) if threads > 1 else fn.map(n, "serial")


class BufferedCall:
    """Evaluate a CasADi Function with dense inputs through its low-overhead buffer interface.

    The inputs and outputs live in NumPy arrays owned by this object (CasADi
    reads and writes them in place), which saves the conversions of a
    ``Function.__call__``. One object serves one thread: it holds the
    function's evaluation memory.
    """

    def __init__(self, fn: ca.Function) -> None:
        self.function = fn
        self._buffer, self._eval = fn.buffer()
        self._ins = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self._outs = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        for i, arg in enumerate(self._ins):
            if fn.nnz_in(i) != fn.numel_in(i):
                raise ValueError(f"input {i} of {fn.name()!r} is sparse; buffered calls need dense inputs")
            self._buffer.set_arg(i, memoryview(arg))
        for i, out in enumerate(self._outs):
            self._buffer.set_res(i, memoryview(out))
        self._scatter = []
        for i in range(fn.n_out()):
            sp = fn.sparsity_out(i)
            if sp.nnz() < sp.numel():
                rows, cols = sp.get_triplet()
                self._scatter.append((sp.numel(), np.asarray(rows) + np.asarray(cols, dtype=np.int64) * sp.size1()))
            else:
                self._scatter.append(None)

    def __call__(self, *args: np.ndarray) -> tuple[np.ndarray, ...]:
        """Dense outputs, flattened column-major (copies), for inputs given as arrays (read column-major).

        Raises
        ------
        RuntimeError
            When the function reports a failed evaluation (as ``Function.__call__`` does).
        """
        for buf, arg in zip(self._ins, args):
            buf[:] = np.ravel(arg, order="F")
        self._eval()
        if self._buffer.ret():
            raise RuntimeError(f"evaluation of {self.function.name()!r} failed (return code {self._buffer.ret()})")
        result = []
        for out, scatter in zip(self._outs, self._scatter):
            if scatter is None:
                result.append(out.copy())
            else:
                dense = np.zeros(scatter[0])
                dense[scatter[1]] = out
                result.append(dense)
        return tuple(result)


def casadi_name(name: str) -> str:
    """A CasADi-valid function name derived from ``name`` (letters, digits, single inner underscores)."""
    out = re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_")
    return out if out and not out[0].isdigit() else f"s_{out}"
