"""Running a sweep: chunks of the grid as picklable tasks, on any executor, each on a per-thread system copy.

A :class:`SweepTask` is one chunk of a grid and the module-level function
that computes it (the rank test or the stroke displacements); it pickles
(the system travels as a serialised CasADi Function), so that
:func:`execute` runs the same tasks in this process, on a thread or process
pool or on a Dask cluster with identical results. Every task is computed on
:func:`local_copy` — this thread's own rebuilt copy of the system — so no
compiled CasADi Function is shared between threads. A tqdm progress bar
counts the finished chunks.
"""

from __future__ import annotations

import sys
import threading
from collections import OrderedDict
from collections.abc import Callable, Mapping
from concurrent.futures import Executor, Future, as_completed
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._errors import InvalidInputError
from ._system import DriftlessSystem, rebuild_system
from ._threads import single_threaded

__all__ = ["SweepTask", "chunks", "local_copy", "run_task", "execute", "check_progress", "check_executor"]

_LOCAL_COPIES = 4  # rebuilt systems kept per thread

_LOCAL = threading.local()  # .systems: OrderedDict structure digest -> this thread's copy


def chunks(npts: int, chunk_size: int) -> list[slice]:
    """Consecutive slices of at most ``chunk_size`` of ``range(npts)``.

    Parameters
    ----------
    npts : int
        Number of grid points.
    chunk_size : int
        Grid points per chunk (≥ 1).

    Returns
    -------
    list of slice
        The chunks, in order.
    """
    return [slice(i, min(i + chunk_size, npts)) for i in range(0, npts, chunk_size)]


@dataclass(frozen=True)
class SweepTask:
    """One chunk of a sweep: ``work(local_copy(system), points, pmat, **options)``; picklable.

    Parameters
    ----------
    work : callable
        A module-level function ``work(system, points, pmat, **options) ->
        dict of arrays`` (pickled by reference).
    system : DriftlessSystem
        The system (pickled as a serialised CasADi Function).
    points : numpy.ndarray, shape (N, n)
        The points of the chunk.
    pmat : numpy.ndarray, shape (p, N)
        The parameter values at each point.
    options : mapping of str to Any
        The other keyword arguments of ``work``.
    """

    work: Callable[..., dict[str, np.ndarray]]
    system: DriftlessSystem
    points: np.ndarray
    pmat: np.ndarray
    options: Mapping[str, Any] = field(default_factory=dict)


def local_copy(system: DriftlessSystem) -> DriftlessSystem:
    """This thread's own rebuilt copy of ``system`` (its own CasADi Functions), cached by structure.

    Every chunk of a sweep is computed on such a copy, whichever executor runs
    it, so that results do not depend on the executor and no compiled CasADi
    Function is ever shared between threads. A thread keeps the copies of its
    four most recently used systems.

    Parameters
    ----------
    system : DriftlessSystem
        The system.

    Returns
    -------
    DriftlessSystem
        A system of the same structure, rebuilt from its pickled form; the
        same object on every call from this thread.
    """
    _, digest = system.evaluator.structure()
    copies: OrderedDict[str, DriftlessSystem] | None = getattr(_LOCAL, "systems", None)
    if copies is None:
        copies = _LOCAL.systems = OrderedDict()
    if digest in copies:
        copies.move_to_end(digest)
        return copies[digest]
    copy = rebuild_system(system.__reduce__()[1][0])
    copies[digest] = copy
    if len(copies) > _LOCAL_COPIES:
        copies.popitem(last=False)
    return copy


def run_task(task: SweepTask) -> dict[str, np.ndarray]:
    """Compute one chunk on this thread's own copy of the system.

    Parameters
    ----------
    task : SweepTask
        The chunk.

    Returns
    -------
    dict of str to numpy.ndarray
        What ``task.work`` returns: arrays whose first axis runs over the chunk's points.
    """
    system = local_copy(task.system)
    return task.work(system, task.points, task.pmat, **task.options)


def _run_task_on_executor(task: SweepTask) -> dict[str, np.ndarray]:
    """:func:`run_task` for an executor: the executor parallelises, so the chunk's batch runs on one thread."""
    with single_threaded():
        return run_task(task)


def check_progress(progress: Any) -> bool | None:
    """tqdm's ``disable`` for a sweep's ``progress`` argument.

    Parameters
    ----------
    progress : bool or None
        True: show the bar; False: hide it; None: show it only on a terminal.

    Returns
    -------
    bool or None
        ``not progress``, or None (tqdm decides from the terminal).

    Raises
    ------
    InvalidInputError
        When ``progress`` is neither.
    """
    if progress is None:
        return None
    if isinstance(progress, (bool, np.bool_)):
        return not bool(progress)
    raise InvalidInputError(f"`progress` must be True, False or None (shown on a terminal), got {progress!r}")


def check_executor(executor: Any) -> Executor | None:
    """The executor that runs a sweep's chunks: None for this process.

    Parameters
    ----------
    executor : concurrent.futures.Executor, "auto" or None
        An object with ``submit``; ``"auto"`` and None both run the chunks in
        this process (``"auto"`` documents that the batches then run on
        CasADi threads, see :func:`liecontrol._threads.map_threads`).

    Returns
    -------
    concurrent.futures.Executor or None
        The executor, or None.

    Raises
    ------
    InvalidInputError
        For another string or an object without ``submit``.
    """
    if isinstance(executor, str):
        if executor != "auto":
            raise InvalidInputError(f"`executor` must be an Executor, 'auto' or None, got {executor!r}")
        return None
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise InvalidInputError(
            f"`executor` must be a concurrent.futures.Executor (with submit), got {type(executor).__name__}"
        )
    return executor


def execute(
    tasks: list[SweepTask], executor: Executor | None, progress: Any, desc: str
) -> list[dict[str, np.ndarray]]:
    """Run the tasks (in this process or on ``executor``); results in task order.

    Parameters
    ----------
    tasks : list of SweepTask
        The chunks.
    executor : concurrent.futures.Executor or None
        Where they run; None: in this process, one after the other (each
        batch on CasADi threads). On an executor each task runs on one
        CasADi thread. When one fails, the tasks not started are cancelled
        and the error is raised.
    progress : bool or None
        The progress bar (see :func:`check_progress`).
    desc : str
        The bar's label.

    Returns
    -------
    list of dict of str to numpy.ndarray
        ``run_task(task)`` for every task, in the order of ``tasks``.
    """
    from tqdm import tqdm

    disable = check_progress(progress)
    results: list[dict[str, np.ndarray] | None] = [None] * len(tasks)
    with tqdm(total=len(tasks), desc=desc, unit="chunk", disable=disable, file=sys.stderr) as bar:
        if executor is None:
            for i, task in enumerate(tasks):
                results[i] = run_task(task)
                bar.update(1)
        else:
            futures: dict[Future, int] = {}
            try:
                for i, task in enumerate(tasks):
                    futures[executor.submit(_run_task_on_executor, task)] = i
                for fut in as_completed(futures):
                    results[futures[fut]] = fut.result()
                    bar.update(1)
            except BaseException:
                for fut in futures:
                    fut.cancel()
                raise
    return results  # type: ignore[return-value]
