"""Optional native compilation of CasADi functions (C code generation + the system C compiler).

Never required: without a C compiler :func:`native` returns ``None`` and callers
keep CasADi's virtual machine. Compiled libraries are cached on disk by a hash
of the generated code, in ``$LIECONTROL_CACHE`` (default
``~/.cache/liecontrol``), so a model is compiled once per machine.
"""

from __future__ import annotations

import functools
import hashlib
import os
import platform
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import warnings
from collections.abc import Callable, Iterable
from pathlib import Path

import casadi as ca

from ._codegen import PARALLEL_CHUNK, SPLIT_LIMIT, split_sources, splittable, write_single

__all__ = [
    "native", "native_functions", "compiler", "cache_dir", "build_library", "casadi_sources", "flag_for", "jobs",
    "pieces", "host_cpu", "OPTIMISE_LIMIT", "SINGLE_LIMIT",
]


def compiler() -> str | None:
    """The C compiler used (``$CC``, else ``cc``/``gcc``/``clang`` on the PATH), or None."""
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def cache_dir() -> Path:
    """The directory of compiled libraries (``$LIECONTROL_CACHE``, default ``~/.cache/liecontrol``), created.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    OSError
        If it cannot be created.
    """
    root = os.environ.get("LIECONTROL_CACHE") or os.path.join(os.path.expanduser("~"), ".cache", "liecontrol")
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


@functools.cache
def host_cpu() -> str | None:
    """A digest of this machine's CPU (model and instruction-set flags) where code may be built for it, else None.

    On Linux on x86-64 the native stroke integrator is compiled with ``-march=native`` (GCC and Clang; a paper
    stroke of ``purcell-wall`` integrated 8% faster with AVX2 and FMA than for the baseline x86-64, 2026-12-25), and
    its library is cached under this digest, so a cache shared by different machines keeps one library per CPU.
    Elsewhere (another architecture or system, or no ``/proc/cpuinfo``) None: the portable flags only.

    Returns
    -------
    str or None
        16 hexadecimal digits.
    """
    if not (sys.platform.startswith("linux") and platform.machine() in ("x86_64", "AMD64")):
        return None
    try:
        text = Path("/proc/cpuinfo").read_text(errors="replace")
    except OSError:
        return None
    lines = [ln for ln in text.splitlines() if ln.startswith(("model name", "flags"))][:2]
    return hashlib.sha256("\n".join(lines).encode()).hexdigest()[:16] if len(lines) == 2 else None


OPTIMISE_LIMIT = 20_000
"""Functions of at most this many instructions are optimised (``-O2`` in one file, ``-O1`` when split into chunks,
:mod:`liecontrol._codegen`), larger ones compiled with ``-O0`` (in one file, or in :func:`pieces` that compile in
parallel where there are several cores). Measured on the depth-4 brackets of
``purcell-wall`` (75,000 instructions, GCC 12): one file 5 s at ``-O0`` (130 µs per point), about 200 s at ``-O1``
(48 µs); split into chunks of 1,000 statements 35 s of compiler time at ``-O1`` (shared by the cores), 8 s at
``-O0`` (no faster per point than one file: splitting pays only with optimisation). GCC's ``-O1`` costs about
0.5 ms per statement in chunks, so this limit keeps an optimised build near 10 s of compiler time."""


SINGLE_LIMIT = 10_000
"""Functions that cannot be split (MX functions, call nodes) are compiled with ``-O2`` up to this many instructions,
with ``-O0`` above."""


def _flag(fn: ca.Function) -> str:
    n = fn.n_instructions()
    if n > SPLIT_LIMIT and splittable(fn):
        return "-O1" if n <= OPTIMISE_LIMIT else "-O0"
    return "-O2" if n <= SINGLE_LIMIT else "-O0"


def flag_for(fn: ca.Function) -> str:
    """The optimisation flag of ``fn``'s C code by its size (see :data:`OPTIMISE_LIMIT`).

    A plain SX function (:func:`liecontrol._codegen.splittable`): ``-O2`` up to
    :data:`liecontrol._codegen.SPLIT_LIMIT` instructions (one file), ``-O1`` up to :data:`OPTIMISE_LIMIT` (chunks),
    ``-O0`` above (one file). Any other function: ``-O2`` up to :data:`SINGLE_LIMIT`, ``-O0`` above.

    Parameters
    ----------
    fn : casadi.Function

    Returns
    -------
    str
    """
    return _flag(fn)


_NO_CODEGEN = re.compile(rb"#error\s+(\S+) does not support code generation")


def _unsupported(sources: Iterable[Path]) -> list[str]:
    """Plugins that left an ``#error ... does not support code generation`` in the generated C code."""
    found: list[str] = []
    for src in sources:
        for match in _NO_CODEGEN.finditer(src.read_bytes()):
            plugin = match.group(1).decode(errors="replace")
            if plugin not in found:
                found.append(plugin)
    return found


def native(fn: ca.Function, *, jacobian: bool = True, flag: str | None = None) -> ca.Function | None:
    """``fn`` compiled to native code, optionally with its Jacobian (compiled without optimisation, for CasADi's AD).

    Parameters
    ----------
    fn : casadi.Function
        An SX function.
    jacobian : bool, default True
        Also compile ``fn.jacobian()`` into the library (integrators and
        derivatives of the external function need it; plain evaluation does not).
    flag : str, optional
        The optimisation flag of ``fn`` itself (default :func:`flag_for`; a large SX function compiled with
        optimisation is split into chunks that compile in parallel, :func:`casadi_sources`).

    Returns
    -------
    casadi.Function or None
        An external function with the same inputs and outputs, or None when no
        C compiler is available or compilation fails (a warning says why).
    """
    parts = [(fn, flag or _flag(fn))] + ([(fn.jacobian(), "-O0")] if jacobian else [])
    out = native_functions(parts)
    return None if out is None else out[0]


def _split(fn: ca.Function, opt: str) -> bool:
    """Whether ``fn`` compiled with ``opt`` is written in chunks (:func:`casadi_sources`): optimised, large, SX."""
    return opt != "-O0" and fn.n_instructions() > SPLIT_LIMIT and splittable(fn)


def pieces(fn: ca.Function, opt: str) -> int:
    """Into how many pieces ``fn``'s C code at ``-O0`` is cut so that :func:`jobs` compilers share it.

    At ``-O0`` the compiler's time is linear in the statements, so a large straight-line SX function
    (:func:`liecontrol._codegen.splittable`) is cut into at most :func:`jobs` pieces of at least
    :data:`liecontrol._codegen.PARALLEL_CHUNK` statements each, compiled at once: the depth-4 brackets of
    ``purcell-wall`` (74,784 instructions) took 2.97 s in one file and 1.60 s in two pieces on two cores (four
    pieces on two cores: 1.78 s; GCC 12, 2026-12-25). The values are the same to the last bit (the same statements).

    Parameters
    ----------
    fn : casadi.Function
    opt : str
        Its optimisation flag; only ``-O0`` is cut this way (optimised functions are chunked, :func:`flag_for`).

    Returns
    -------
    int
        1 for one file.
    """
    if opt != "-O0" or not splittable(fn):
        return 1
    return max(1, min(jobs(), fn.n_instructions() // PARALLEL_CHUNK))


def jobs() -> int:
    """How many compilers run at once: ``$LIECONTROL_JOBS``, else the cores this process may use.

    Returns
    -------
    int
        At least 1.
    """
    raw = os.environ.get("LIECONTROL_JOBS", "").strip()
    if raw.isdigit() and int(raw) > 0:
        return int(raw)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _compile_all(cc: str, sources: list[tuple[Path, str]]) -> None:
    """Compile ``sources`` to object files next to them, :func:`jobs` at a time, largest first.

    Raises
    ------
    subprocess.CalledProcessError
        The first compiler that failed (the others are waited for).
    """
    queue = sorted(sources, key=lambda item: -item[0].stat().st_size)
    running: list[subprocess.Popen[bytes]] = []
    failed = None
    limit = jobs()
    while queue or running:
        while queue and len(running) < limit and failed is None:
            src, opt = queue.pop(0)
            command = [cc, *opt.split(), "-fPIC", "-c", str(src), "-o", str(src.with_suffix(".o"))]
            running.append(subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE))
        if failed is not None:
            queue.clear()
        if not running:
            break
        job = running.pop(0)
        _, err = job.communicate()
        if job.returncode and failed is None:
            failed = subprocess.CalledProcessError(job.returncode, job.args, stderr=err)
    if failed is not None:
        raise failed


def casadi_sources(parts: list[tuple[ca.Function, str]]) -> Callable[[Path], list[tuple[Path, str]]]:
    """A writer of the C code of CasADi functions, one source file per function, large SX functions in chunks.

    A function of more than :data:`liecontrol._codegen.SPLIT_LIMIT` instructions compiled with optimisation (a flag
    other than ``-O0``) that is a plain straight line (:func:`liecontrol._codegen.splittable`) is written as chunks
    of :data:`liecontrol._codegen.CHUNK` statements, each at its flag (:func:`liecontrol._codegen.split_sources`);
    a large one at ``-O0`` in :func:`pieces` of equal size, one per compiler; every other function is CasADi's one
    file. All the files compile in parallel.

    Parameters
    ----------
    parts : list of (casadi.Function, str)
        The functions and their optimisation flags.

    Returns
    -------
    callable
        ``write(directory) -> [(source, flag), ...]`` (:data:`liecontrol._jit.Writer`).
    """

    def write(directory: Path) -> list[tuple[Path, str]]:
        sources: list[tuple[Path, str]] = []
        for k, (item, opt) in enumerate(parts):
            cut = pieces(item, opt)
            if _split(item, opt):
                split = split_sources(item, directory, f"part{k}", flag=opt)
            elif cut > 1:
                split = split_sources(item, directory, f"part{k}", flag=opt, count=cut)
            else:
                split = None
            sources += split if split is not None else write_single(item, directory, f"part{k}", opt)
        return sources

    return write


def build_library(name: str, target: Path, write: Callable[[Path], list[tuple[Path, str]]]) -> Path | None:
    """Write C sources, compile them in parallel (each with its flag), link them into ``target`` atomically.

    Parameters
    ----------
    name : str
        The library's name in messages.
    target : pathlib.Path
        Where the shared library goes (in :func:`cache_dir`).
    write : callable
        ``write(directory) -> [(source, flag), ...]``.

    Returns
    -------
    pathlib.Path or None
        ``target``, or None when there is no compiler, the code calls a plugin without code generation, or the
        compilation fails (a warning says why).
    """
    cc = compiler()
    if cc is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        sources = write(Path(tmp))
        unsupported = _unsupported(src for src, _ in sources)
        if unsupported:
            warnings.warn(
                f"native compilation of {name!r} skipped: it calls CasADi plugin(s) without code generation "
                f"({', '.join(unsupported)}, e.g. a LAPACK linear solver inside a called function); using CasADi's "
                "virtual machine (a code-generating solver such as 'qr' compiles)",
                RuntimeWarning,
                stacklevel=3,
            )
            return None
        try:
            _compile_all(cc, sources)
            part = Path(tmp, "lib.so")
            subprocess.run(
                [cc, "-shared", *(str(src.with_suffix(".o")) for src, _ in sources), "-o", str(part), "-lm"],
                check=True,
                capture_output=True,
            )
            # host and process in the name: caches shared between machines (a cluster's file system)
            staged = target.with_name(f"{target.name}.{socket.gethostname()}.{os.getpid()}.tmp")
            shutil.copy(part, staged)
            os.replace(staged, target)
        except (OSError, subprocess.CalledProcessError) as exc:
            detail = getattr(exc, "stderr", b"") or b""
            warnings.warn(
                f"native compilation of {name!r} failed ({exc}; {detail.decode(errors='replace')[:200]}); "
                "using CasADi's virtual machine",
                RuntimeWarning,
                stacklevel=3,
            )
            return None
    return target


def native_functions(parts: list[tuple[ca.Function, str]]) -> list[ca.Function] | None:
    """Several functions compiled into one library, each with its own optimisation flag, in parallel.

    The library is cached by a hash of the generated code.

    Parameters
    ----------
    parts : list of (casadi.Function, str)
        The functions and their flags (e.g. ``"-O1"``). A function named ``jac_<name>`` next to ``<name>`` is
        the Jacobian CasADi's AD uses for the external ``<name>``.

    Returns
    -------
    list of casadi.Function or None
        The external functions, in the order of ``parts``, or None when no C compiler is available or
        compilation fails (a warning says why).
    """
    if compiler() is None:
        return None
    name = parts[0][0].name()
    write = casadi_sources(parts)
    with tempfile.TemporaryDirectory() as tmp:
        sources = write(Path(tmp))
        digest = hashlib.sha256(b"".join(src.read_bytes() + opt.encode() for src, opt in sources)).hexdigest()[:24]
    try:
        lib = cache_dir() / f"{name}_{digest}.so"
    except OSError as exc:
        warnings.warn(f"no cache directory for native code ({exc}; set LIECONTROL_CACHE to a writable "
                      "directory); using CasADi's virtual machine", RuntimeWarning, stacklevel=2)
        return None
    if not lib.exists() and build_library(name, lib, write) is None:
        return None
    return [ca.external(item.name(), str(lib)) for item, _ in parts]
