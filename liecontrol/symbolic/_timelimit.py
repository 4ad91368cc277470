"""Running a computation under a time budget: a forked child process, stopped when the budget runs out.

:func:`run_limited` calls ``func(*args, deadline)`` in a forked process and
waits at most ``timeout`` seconds for its result (a result or an exception
comes back through a pipe); without ``fork`` (or with the environment
variable ``LIECONTROL_NO_FORK`` set) it runs in-process, ``func`` checking
``deadline`` itself between operations. Either way a budget that runs out
raises :class:`~liecontrol.SimplificationTimeout`.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from collections.abc import Callable
from typing import Any

from .._errors import SimplificationTimeout, SymbolicError

__all__ = ["run_limited"]


def _in_child(conn: Any, func: Callable[..., Any], args: tuple[Any, ...]) -> None:
    try:
        result = ("ok", func(*args))
    except BaseException as exc:  # noqa: BLE001 - every failure goes back to the parent
        result = ("error", exc)
    try:
        conn.send(result)
    except Exception as exc:  # noqa: BLE001 - e.g. an unpicklable exception
        conn.send(("error", SymbolicError(f"the closed-form worker failed: {exc}")))
    finally:
        conn.close()


def run_limited(func: Callable[..., Any], args: tuple[Any, ...], timeout: float | None, what: str) -> Any:
    """``func(*args, deadline)`` in a forked child process killed after ``timeout`` seconds (in-process without fork).

    Parameters
    ----------
    func : callable
        Called as ``func(*args, deadline)``, ``deadline`` a ``time.monotonic()``
        (None without a budget); it may raise
        :class:`~liecontrol.SimplificationTimeout` itself when it passes.
    args : tuple
        Its arguments (inherited by the child, not pickled; the result and
        exceptions are pickled back).
    timeout : float or None
        The budget in seconds; None: no limit, in-process.
    what : str
        What is computed, for the messages ("could not simplify {what} within ...").

    Returns
    -------
    object
        What ``func`` returns.

    Raises
    ------
    SimplificationTimeout
        The budget ran out.
    SymbolicError
        The child died without an answer; an exception of ``func`` is raised as it is.
    """
    if timeout is None:
        return func(*args, None)
    deadline = time.monotonic() + timeout
    if "fork" not in multiprocessing.get_all_start_methods() or os.environ.get("LIECONTROL_NO_FORK"):
        try:
            return func(*args, deadline)
        except SimplificationTimeout:
            raise SimplificationTimeout(f"could not simplify {what} within {timeout:g} s; raise `timeout`") from None
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_in_child, args=(child, func, (*args, deadline)), daemon=True)
    proc.start()
    child.close()
    try:
        if not parent.poll(timeout + 0.5):
            raise SimplificationTimeout(
                f"could not simplify {what} within {timeout:g} s; raise `timeout` (or pass timeout=None to wait)"
            )
        try:
            status, payload = parent.recv()
        except EOFError:
            raise SymbolicError(f"the worker computing {what} died (exit code {proc.exitcode})") from None
    finally:
        parent.close()
        if proc.is_alive():
            proc.terminate()
            proc.join(2)
            if proc.is_alive():
                proc.kill()
        proc.join()
    if status == "error":
        if isinstance(payload, SimplificationTimeout):
            raise SimplificationTimeout(f"could not simplify {what} within {timeout:g} s; raise `timeout`")
        raise payload
    return payload
