"""Native code by default: the ``jit`` policy and shared libraries built in the background.

Every computing function takes ``jit``:

- ``True``: native code now (compile and wait on the first call; CasADi's virtual machine, with a warning, when
  there is no C compiler);
- ``False``: CasADi's virtual machine;
- ``None`` (the default): automatic. A library already in the disk cache is used at once. Otherwise the call runs on
  the virtual machine; once a function has done enough work there to be worth compiling (:data:`HOT_FRACTION` of
  its estimated compile time), a child process compiles it in the background and later calls switch to it. The first
  call never waits for a compiler.

``$LIECONTROL_JIT`` sets the automatic mode: ``auto`` (the default), ``0`` (also ``off``, ``false``, ``no``: never
compile unless ``jit=True``), ``eager`` (start the background compile on first use, with no work threshold).
Without a C compiler, or where processes cannot be forked (Windows), automatic mode uses cached libraries only.

Libraries are cached on disk (``$LIECONTROL_CACHE``, :mod:`liecontrol._compile`) under a key that the caller derives
from what determines the code (for bracket functions: the model's serialised structure and the words), hashed with
the versions of CasADi and liecontrol and the compiler's path, so a warm cache is found without generating code.
"""

from __future__ import annotations

import hashlib
import os
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from ._errors import InvalidInputError

__all__ = [
    "ENV", "HOT_FRACTION", "BUILD_TIMEOUT", "Writer", "check_jit", "mode", "automatic", "library", "pending",
    "wait", "cancel", "Heat", "Slot", "compile_estimate", "key_digest", "cached", "CHECK_INTERVAL",
]

ENV = "LIECONTROL_JIT"
"""Environment variable of the automatic mode: ``auto`` (default), ``0``/``off``/``false``/``no``, ``eager``."""

HOT_FRACTION = 0.1
"""Automatic mode compiles a function once the virtual machine has spent this fraction of the function's estimated
compile time on it (a break-even rule: the compile runs in the background, on another core where there is one)."""

BUILD_TIMEOUT = 900.0
"""Seconds after which a background build still running is killed (its function stays on the virtual machine)."""

VM_SECONDS_PER_INSTRUCTION = 8e-9
"""CasADi's virtual machine per instruction and point (measured on the depth-4 brackets of ``purcell-wall``:
600 µs for 75,000 instructions on one core)."""

COMPILE_SECONDS_PER_INSTRUCTION = 1e-4
"""The C compiler per instruction of a generated function at ``-O0`` (the depth-4 brackets of ``purcell-wall``,
75,000 instructions: 5-8 s)."""

OPTIMISED_SECONDS_PER_INSTRUCTION = 5e-4
"""The same at ``-O1``/``-O2`` (functions compiled in chunks: about 0.5 ms per statement)."""

COMPILE_OVERHEAD = 0.05
"""Seconds of a compiler run whatever the size (starting the compiler, linking)."""


def compile_estimate(instructions: int, flag: str) -> float:
    """Estimated seconds to compile a function of ``instructions`` at ``flag``.

    Parameters
    ----------
    instructions : int
        Its instruction count.
    flag : str
        Its optimisation flag (``-O0``, ``-O1``, ``-O2``).

    Returns
    -------
    float
    """
    rate = COMPILE_SECONDS_PER_INSTRUCTION if flag == "-O0" else OPTIMISED_SECONDS_PER_INSTRUCTION
    return COMPILE_OVERHEAD + instructions * rate


Writer = Callable[[Path], list[tuple[Path, str]]]
"""``write(directory) -> [(source path, optimisation flag), ...]``: writes the C sources of a library."""

_OFF = {"0", "off", "false", "no"}
_LOCK = threading.Lock()


def check_jit(value: Any, name: str = "jit") -> bool | None:
    """A checked ``jit`` argument: ``True``, ``False`` or ``None`` (automatic).

    Parameters
    ----------
    value : object
        The argument.
    name : str, default "jit"
        Its name in the message.

    Returns
    -------
    bool or None

    Raises
    ------
    InvalidInputError
        If ``value`` is anything else.
    """
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise InvalidInputError(
        f"`{name}` must be True (native code now), False (CasADi's virtual machine) or None (automatic, the "
        f"default), got {value!r}"
    )


def mode() -> str:
    """The automatic mode from ``$LIECONTROL_JIT``: ``"auto"``, ``"off"`` or ``"eager"``.

    Returns
    -------
    str

    Raises
    ------
    InvalidInputError
        If the variable holds anything else.
    """
    raw = os.environ.get(ENV)
    if not raw:
        return "auto"
    raw = raw.strip().lower()
    if raw in ("", "1", "auto", "on", "true", "yes"):
        return "auto"
    if raw in _OFF:
        return "off"
    if raw == "eager":
        return "eager"
    raise InvalidInputError(f"${ENV} must be auto, 0 (off) or eager, got {os.environ[ENV]!r}")


_COMPILER: dict[tuple[Any, ...], bool] = {}


def automatic() -> bool:
    """Whether automatic native code is on (``$LIECONTROL_JIT`` not off and a C compiler on the PATH).

    The compiler's presence is looked up once per value of ``$CC`` and ``$PATH`` (and per lookup function, which
    tests replace).

    Returns
    -------
    bool
    """
    if mode() == "off":
        return False
    from . import _compile

    env = (os.environ.get("CC"), os.environ.get("PATH"), _compile.compiler)
    found = _COMPILER.get(env)
    if found is None:
        found = _COMPILER[env] = _compile.compiler() is not None
    return found


def key_digest(key: str) -> str:
    """The cache digest of a caller's key: hashed with the CasADi and liecontrol versions and the compiler.

    Parameters
    ----------
    key : str
        What determines the generated code (e.g. the model's structure digest and the words).

    Returns
    -------
    str
        24 hexadecimal digits.
    """
    from ._compile import compiler
    from ._version import __version__

    text = "\n".join([key, ca.__version__, __version__, str(compiler()), "format 1"])
    return hashlib.sha256(text.encode()).hexdigest()[:24]


@dataclass
class _Build:
    pid: int
    target: Path
    started: float
    name: str


_BUILDS: dict[Path, _Build] = {}
_FAILED: set[Path] = set()


def _target(name: str, key: str) -> Path | None:
    from ._compile import cache_dir

    try:
        return cache_dir() / f"{name}_{key_digest(key)}.so"
    except OSError:
        return None


def cached(name: str, key: str) -> Path | None:
    """The library of ``key`` if it is in the disk cache (never builds).

    Parameters
    ----------
    name : str
        The library's name.
    key : str
        What determines the code.

    Returns
    -------
    pathlib.Path or None
    """
    target = _target(name, key)
    return target if target is not None and target not in _FAILED and target.exists() else None


def library(name: str, key: str, write: Writer, *, wait: bool) -> Path | None:
    """The shared library of ``key``: from the disk cache, built now (``wait``) or in the background.

    Parameters
    ----------
    name : str
        A C identifier-like name for the file (e.g. the function's name).
    key : str
        What determines the code (see :func:`key_digest`).
    write : callable
        :data:`Writer`: writes the C sources into a directory. In the background it runs in a forked child process.
    wait : bool
        Build now and return the path (None if the build failed, with a warning), or start a background build
        and return None until it has finished.

    Returns
    -------
    pathlib.Path or None
    """
    target = _target(name, key)
    if target is None or target in _FAILED:
        return None
    if target.exists():
        _BUILDS.pop(target, None)
        return target
    with _LOCK:
        _reap(target)
        build = _BUILDS.get(target)
        if build is not None:
            if _finished(build):
                _BUILDS.pop(target, None)
                if target.exists():
                    return target
                _failed(build)
                return None
            if not wait:
                return None
        elif not wait:
            if hasattr(os, "fork"):
                _start(name, target, write)
            return None
    if build is not None:  # wait for the background build that is under way
        while not _finished(build):
            time.sleep(0.02)
        _BUILDS.pop(target, None)
        if target.exists():
            return target
        _failed(build)
        return None
    from ._compile import build_library

    return build_library(name, target, write)


def _start(name: str, target: Path, write: Writer) -> None:
    from ._compile import build_library
    from ._threads import SYMBOLIC_LOCK

    lock = target.with_suffix(".lock")
    try:  # one background build per library on this machine (process pools, several sessions)
        os.close(os.open(str(lock), os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644))
    except FileExistsError:
        try:
            if time.time() - lock.stat().st_mtime < BUILD_TIMEOUT:
                return  # another process builds it; a later call finds the library
            lock.unlink()
        except OSError:
            return
        return
    except OSError:
        return
    with SYMBOLIC_LOCK, warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # fork in a process with threads (Python >= 3.12)
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the child: generate the code, compile, exit without running the parent's exit handlers
            code = 1
            try:
                try:
                    os.setpgid(0, 0)  # its own process group: a timeout kills the compilers with it
                except OSError:
                    pass
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, 1)
                err = os.open(str(target.with_suffix(".err")), os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
                os.dup2(err, 2)
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    ok = build_library(name, target, write) is not None
                for w in caught:
                    os.write(2, f"{w.message}\n".encode(errors="replace"))
                code = 0 if ok else 1
            except BaseException as exc:  # noqa: BLE001 - the child reports any failure through its exit code
                try:
                    os.write(2, f"{type(exc).__name__}: {exc}\n".encode(errors="replace"))
                except OSError:
                    pass
            finally:
                try:
                    lock.unlink()
                except OSError:
                    pass
                os._exit(code)
    _BUILDS[target] = _Build(pid, target, time.monotonic(), name)


def _finished(build: _Build) -> bool:
    try:
        pid, _ = os.waitpid(build.pid, os.WNOHANG)
    except ChildProcessError:
        return True
    if pid == 0 and time.monotonic() - build.started > BUILD_TIMEOUT:
        _kill(build, (".lock",))
        return True
    return pid != 0


def _kill(build: _Build, leftovers: tuple[str, ...]) -> None:
    """Kill a build with its compilers, collect it, remove its files of these suffixes."""
    try:
        os.killpg(build.pid, signal.SIGKILL)
    except OSError:
        pass
    try:
        os.waitpid(build.pid, 0)
    except ChildProcessError:
        pass
    for suffix in leftovers:
        try:
            build.target.with_suffix(suffix).unlink()
        except OSError:
            pass


def _reap(keep: Path | None) -> None:
    """Collect the finished background builds other than ``keep`` (no zombie processes; failures warned)."""
    for other, build in list(_BUILDS.items()):
        if other != keep and _finished(build):
            _BUILDS.pop(other, None)
            if not other.exists():
                _failed(build)


def _failed(build: _Build) -> None:
    _FAILED.add(build.target)
    err = build.target.with_suffix(".err")
    detail = ""
    try:
        detail = err.read_text(errors="replace").strip()[:300]
        err.unlink()
    except OSError:
        pass
    warnings.warn(
        f"background native compilation of {build.name!r} failed{': ' + detail if detail else ''}; "
        "it stays on CasADi's virtual machine",
        RuntimeWarning,
        stacklevel=3,
    )


def pending() -> list[str]:
    """Names of the libraries being built in the background by this process.

    Returns
    -------
    list of str
    """
    with _LOCK:
        _reap(None)
        return [b.name for b in _BUILDS.values()]


def cancel() -> None:
    """Stop this process's background builds (their functions stay on the virtual machine; for test teardown)."""
    with _LOCK:
        for target, build in list(_BUILDS.items()):
            _kill(build, (".lock", ".err"))
            _BUILDS.pop(target, None)


def wait(timeout: float | None = None) -> bool:
    """Wait for this process's background builds (for benchmarks and tests).

    Parameters
    ----------
    timeout : float, optional
        Seconds to wait at most.

    Returns
    -------
    bool
        True if none is left running.
    """
    end = None if timeout is None else time.monotonic() + timeout
    while pending():
        if end is not None and time.monotonic() > end:
            return False
        time.sleep(0.02)
    return True


@dataclass
class Heat:
    """The work a function has done on the virtual machine, against its estimated compile time.

    Parameters
    ----------
    instructions : int
        The function's instruction count.
    compile_seconds : float, optional
        Its estimated compile time (default: ``instructions`` × :data:`COMPILE_SECONDS_PER_INSTRUCTION`).
    spent : float
        Estimated virtual-machine seconds spent so far.

    Notes
    -----
    ``$LIECONTROL_JIT=eager`` is read when the value is made: then any work is enough.
    """

    instructions: int
    compile_seconds: float | None = None
    spent: float = field(default=0.0)

    def __post_init__(self) -> None:
        cost = self.compile_seconds
        if cost is None:
            cost = self.instructions * COMPILE_SECONDS_PER_INSTRUCTION
        self._threshold = 0.0 if mode() == "eager" else HOT_FRACTION * cost
        self._rate = self.instructions * VM_SECONDS_PER_INSTRUCTION

    def add(self, points: int) -> bool:
        """Record a call on ``points`` points; whether the function is now worth compiling.

        Parameters
        ----------
        points : int
            Points evaluated by the call.

        Returns
        -------
        bool
        """
        self.spent += points * self._rate
        return self.spent >= self._threshold


CHECK_INTERVAL = 0.5
"""Seconds between two looks at the disk cache and the background build of one :class:`Slot`."""


class Slot:
    """One function's way to native code in automatic mode: its work, its library's name and key, throttled looks.

    A call costs about a microsecond: the disk cache and the background build are looked at on the first call,
    when the work becomes enough, when this process's build has finished, and otherwise at most every
    :data:`CHECK_INTERVAL` seconds (:meth:`due`, then :meth:`ready`).

    Parameters
    ----------
    name : str
        The library's name.
    key : str
        What determines its code (:func:`key_digest`).
    heat : Heat
        The work rule of the function.
    """

    def __init__(self, name: str, key: str, heat: Heat) -> None:
        self.name, self.key, self.heat = name, key, heat
        self._next = 0.0
        self._hot = False
        self._building: Path | None = None

    def due(self, points: int) -> bool:
        """Record ``points`` of work; whether it is time to look at the cache again (no environment read).

        Parameters
        ----------
        points : int
            Points the caller is about to evaluate on the virtual machine.

        Returns
        -------
        bool
        """
        if not self._hot and self.heat.add(points):  # it has just become worth compiling: look now
            self._hot = True
            return True
        if self._building is not None and self._building not in _BUILDS:  # our build has been collected
            self._building = None
            return True
        return time.monotonic() >= self._next

    def ready(self, write: Callable[[], Writer]) -> Path | None:
        """The library's path if it is in the disk cache; else starts the background build once the work is done.

        Call it when :meth:`due` says so.

        Parameters
        ----------
        write : callable
            ``write() -> Writer``: the writer of the library's sources (built only when a build starts).

        Returns
        -------
        pathlib.Path or None
        """
        self._next = time.monotonic() + CHECK_INTERVAL
        path = cached(self.name, self.key)
        if path is None and self._hot:
            path = library(self.name, self.key, write(), wait=False)
            target = _target(self.name, self.key)
            self._building = target if path is None and target in _BUILDS else None
        return path
