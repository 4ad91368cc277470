"""C code of large CasADi functions split into pieces that compile in parallel, each at the level its size allows.

CasADi writes an SX function as one C function: a straight line of assignments to local variables
(``a0042=(a0007*a0013);``). The C compiler's time grows much faster than linearly with the size of one function
(the depth-4 brackets of ``purcell-wall``, 75,000 instructions, in one function: 5 s at ``-O0``, over 3 minutes at
``-O1``), so :func:`split_sources` cuts that straight line into *chunks* of at most :data:`CHUNK` statements, each a
function in its own translation unit:

- a variable read in a chunk before it is written there is loaded from the work vector ``w`` on entry, and a
  variable written in a chunk and read by a later chunk before being written again is stored to ``w`` on exit
  (backward liveness over the chunks); every other variable is a local of its chunk, free for the optimiser;
- the chunks compile in parallel, each at ``-O1`` (:data:`CHUNK_FLAG`): small functions optimise in time linear in
  their size (about 0.5 ms per statement with GCC 12, against over 2.5 ms in one function of 75,000); a function
  too large to optimise is cut at ``-O0`` into one piece per core (:func:`liecontrol._compile.pieces`), since at
  ``-O0`` the compiler's time is linear in the statements and the pieces share the cores;
- the rest of CasADi's file (the external-function interface: sparsity patterns, names, work sizes) is kept, with
  the body replaced by calls of the chunks and the work size raised to the variables kept in ``w``, so
  ``casadi.external(name, library)`` loads it with the same inputs and outputs.

The statements are CasADi's own C for every operation, so the values are those of CasADi's generated code.
A function whose body is not a plain straight line (one that calls other functions, e.g. a linear solve, or has
loops) is not split: :func:`split_sources` returns None and the caller keeps CasADi's single file.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import casadi as ca

__all__ = ["split_sources", "splittable", "write_single", "CHUNK", "CHUNK_FLAG", "PARALLEL_CHUNK", "SPLIT_LIMIT"]

CHUNK = 1000
"""Largest number of statements of one chunk (GCC's ``-O1`` per statement: 0.4 ms in chunks of 500, 0.5 ms of
1,000, 0.7 ms of 2,000, 1 ms of 4,000; smaller chunks add a compiler start each)."""

CHUNK_FLAG = "-O1"
"""Optimisation flag of every chunk."""

SPLIT_LIMIT = 5_000
"""Functions of more than this many instructions are split when optimised (smaller ones compile quickly in one
piece). At ``-O0`` chunks of :data:`CHUNK` would cost more compiler time than one file (a compiler start and the
preamble per chunk); there the cut is into a few large pieces, one per core (:func:`liecontrol._compile.pieces`).

Measured on ``purcell-wall`` (2026-12-25): its stroke library (right-hand side 2,197 instructions, validity
2,260, turning 4,651) compiled at ``-O2`` in one file makes a stroke 0.23 ms against 0.29 ms in ``-O1`` chunks
(the chunks pass their intermediates through memory); ``-O2`` in one file takes 1.2 s for the turning function
against 0.8 s in chunks, and 2.5 s against 1.2 s at 6,851 instructions, where the chunks win."""

PARALLEL_CHUNK = 10_000
"""Smallest piece of a function compiled at ``-O0`` in parallel (:func:`liecontrol._compile.pieces`): GCC 12 takes
about 40 µs per statement at ``-O0``, so a piece of 10,000 costs 0.4 s against about 0.05 s for starting one more
compiler and compiling the interface file."""

_BODY = "static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {"
_STATEMENT = re.compile(r"  (?:(a\d+)=([^;]*)|if \(res\[\d+\]!=0\) res\[\d+\]\[\d+\]=(a\d+));")
_VAR = re.compile(r"\ba\d+\b")
_PREFIX = re.compile(r"^(  #define CASADI_PREFIX\(ID\) )(\w+)_ ## ID$", re.M)
_WORK = re.compile(r"(_work(?:_bytes)?\(casadi_int \*sz_arg, casadi_int\* sz_res, casadi_int \*sz_iw, casadi_int "
                   r"\*sz_w\) \{(?:\n[^\n}]*)*?\n  if \(sz_w\) \*sz_w = )0")


def splittable(fn: ca.Function) -> bool:
    """Whether ``fn`` is an SX function without calls of other functions (the kind :func:`split_sources` splits).

    Parameters
    ----------
    fn : casadi.Function

    Returns
    -------
    bool
    """
    return fn.is_a("SXFunction") and not fn.get_function()


Statement = tuple[str, str | None, list[str]]
"""A line of the body, the variable it assigns (None for an output) and the variables it reads."""


def _body(text: str) -> tuple[int, int, list[Statement]] | None:
    """The extent of ``casadi_f0`` in ``text`` and its statements, or None if it is not a plain straight line."""
    start = text.find(_BODY)
    if start < 0 or text.find("casadi_f1(") >= 0:
        return None
    lines = text[start:].split("\n")
    k = 1
    while k < len(lines) and lines[k].startswith("  casadi_real "):
        k += 1
    body: list[Statement] = []
    match, find = _STATEMENT.fullmatch, _VAR.findall
    for j in range(k, len(lines)):
        line = lines[j]
        m = match(line)
        if m is None:
            if line == "  return 0;" and j + 1 < len(lines) and lines[j + 1] == "}":
                return start, start + len("\n".join(lines[: j + 2])), body
            return None
        target, expr, out = m.groups()
        body.append((line, target, find(expr) if out is None else [out]))
    return None


def _chunks(body: list[Statement], size: int) -> list[tuple[list[Statement], list[str], list[str]]]:
    """``(statements, loaded, stored)`` per chunk: the variables read from and written to the work vector."""
    pieces = [body[i : i + size] for i in range(0, len(body), size)]
    info = []
    for piece in pieces:
        exposed: dict[str, None] = {}  # read before written in the chunk, in order
        defs: set[str] = set()
        for _, target, reads in piece:
            for v in reads:
                if v not in defs:
                    exposed.setdefault(v)
            if target is not None:
                defs.add(target)
        info.append((list(exposed), defs))
    out = []
    live: set[str] = set()  # live after the current chunk
    for piece, (exposed, defs) in reversed(list(zip(pieces, info))):
        stored = sorted(defs & live)
        live = (live - defs) | set(exposed)
        out.append((piece, exposed, stored))
    out.reverse()
    return out


def split_sources(fn: ca.Function, directory: Path, stem: str, *, chunk: int = CHUNK,
                  flag: str = CHUNK_FLAG, count: int | None = None) -> list[tuple[Path, str]] | None:
    """Write ``fn``'s C code as an interface file and chunk files (module notes); None if it cannot be split.

    Parameters
    ----------
    fn : casadi.Function
        An SX function (:func:`splittable`).
    directory : pathlib.Path
        Where the sources go.
    stem : str
        A C identifier, unique in the library: the files are ``<stem>.c`` and ``<stem>_c<k>.c``.
    chunk : int, default CHUNK
        Largest number of statements of one chunk.
    flag : str, default CHUNK_FLAG
        The chunks' optimisation flag.
    count : int, optional
        Cut into this many chunks of equal size instead (``chunk`` is then ignored).

    Returns
    -------
    list of (pathlib.Path, str) or None
        The sources and their flags (the interface file at ``-O0``), or None when ``fn`` is not a plain straight
        line of scalar operations (nothing is left in ``directory`` then).
    """
    if not splittable(fn):
        return None
    gen = ca.CodeGenerator(stem, {"with_header": False})
    gen.add(fn)
    text = gen.dump()
    found = _body(text)
    prefix = _PREFIX.search(text)
    if found is None or prefix is None or len(_WORK.findall(text)) != 2:
        return None
    start, end, body = found
    if count is not None:
        chunk = -(-len(body) // max(1, count))
    parts = _chunks(body, max(1, chunk))
    names = sorted({v for _, loaded, stored in parts for v in (*loaded, *stored)}, key=lambda v: int(v[1:]))
    slot = {v: k for k, v in enumerate(names)}
    preamble = text[: text.index("/* Configuration this file was compiled with */")]
    sig = "(const casadi_real** arg, casadi_real** res, casadi_real* w)"
    sources: list[tuple[Path, str]] = []
    calls = []
    for k, (piece, loaded, stored) in enumerate(parts):
        func = f"{stem}_chunk{k}"
        calls.append(func)
        local = sorted({t for _, t, _ in piece if t is not None} - set(loaded), key=lambda v: int(v[1:]))
        head = _PREFIX.sub(lambda m: f"{m.group(1)}{stem}_c{k}_ ## ID", preamble, count=1)
        lines = [head, f"void {func}{sig} {{"]
        lines += [f"  casadi_real {v}=w[{slot[v]}];" for v in loaded]
        lines += [f"  casadi_real {', '.join(local[i : i + 12])};" for i in range(0, len(local), 12)]
        lines += [line for line, _, _ in piece]
        lines += [f"  w[{slot[v]}]={v};" for v in stored]
        lines += ["}", "#ifdef __cplusplus", "} /* extern \"C\" */", "#endif", ""]
        path = Path(directory, f"{stem}_c{k}.c")
        path.write_text("\n".join(lines))
        sources.append((path, flag))
    decls = "".join(f"void {c}{sig};\n" for c in calls)
    new_body = decls + _BODY + "\n" + "".join(f"  {c}(arg, res, w);\n" for c in calls) + "  return 0;\n}"
    text = text[:start] + new_body + text[end:]
    text = _WORK.sub(lambda m: m.group(1) + str(len(names)), text)
    main = Path(directory, f"{stem}.c")
    main.write_text(text)
    return [(main, "-O0"), *sources]


def write_single(fn: ca.Function, directory: Path, stem: str, flag: str) -> list[tuple[Path, str]]:
    """CasADi's own C code of ``fn`` in one file ``<stem>.c`` (for functions that are not split).

    Parameters
    ----------
    fn : casadi.Function
    directory : pathlib.Path
    stem : str
        The file's name and the prefix of its internal symbols.
    flag : str
        Its optimisation flag.

    Returns
    -------
    list of (pathlib.Path, str)
    """
    gen = ca.CodeGenerator(stem, {"with_header": False})
    gen.add(fn)
    gen.generate(str(directory) + os.sep)
    return [(Path(directory, f"{stem}.c"), flag)]
