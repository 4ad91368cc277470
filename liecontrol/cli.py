"""The ``liecontrol`` command.

Subcommands: ``systems``, ``rank``, ``brackets``, ``stroke``, ``synthesize``,
``steer``, ``sweep``, ``singular-locus``, ``optimize``, ``paper``. An
``optimize`` result that did not converge is printed and exits with status 1. Bad input (unknown names,
malformed words or values, states outside a model's validity, files that cannot
be written) prints one line to stderr and exits with status 2; an internal
error exits with status 1 and a short message (the traceback only with
``--debug``). Closed forms (``brackets --closed-form``) that run out of
``--timeout`` or fail symbolically are reported the same way (status 2).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._bases import hall_basis
from ._errors import InvalidInputError, LieControlError, OptionalDependencyError
from ._rank import rank_test
from ._registry import available_systems, load_system
from ._stroke import Stroke, commutator_stroke

__all__ = ["main", "PAPER_GROUP"]

PAPER_GROUP = "liecontrol.papers"
"""Entry-point group of paper reproductions (``liecontrol paper``)."""


_DEFAULT_TIMEOUT_TEXT = "60"
"""liecontrol.symbolic.DEFAULT_TIMEOUT, written out so that the help needs no SymPy (a test checks it)."""


class _UsageError(Exception):
    """Bad command-line input (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2, no usage dump
        sub = self.prog.removeprefix("liecontrol").strip()
        raise _UsageError(f"{sub}: {message}" if sub else message)


# ----------------------------------------------------------------------------- parsing helpers


def _number(text: str, what: str) -> int | float:
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        raise _UsageError(f"{what}: {text!r} is not a number") from None
    if not np.isfinite(value):
        raise _UsageError(f"{what}: {text!r} is not a finite number")
    return value


def _assignments(items: Sequence[str] | None, option: str) -> dict[str, int | float]:
    """Parse ``["a=1,b=2", "c=3"]`` into ``{"a": 1, "b": 2, "c": 3}``."""
    out: dict[str, int | float] = {}
    for item in items or []:
        for part in item.split(","):
            part = part.strip()
            if not part:
                continue
            key, sep, value = part.partition("=")
            key = key.strip()
            if not sep or not key or not value.strip():
                raise _UsageError(f"{option}: expected NAME=VALUE, got {part!r}")
            if key in out:
                raise _UsageError(f"{option}: {key!r} is given twice")
            out[key] = _number(value.strip(), f"{option} {key}")
    return out


def _symbolic_assignments(items: Sequence[str] | None, option: str) -> dict[str, int | float | str]:
    """Like :func:`_assignments`, but a value that is not a number stays an expression (a string).

    Parts are split at the commas outside parentheses (``liecontrol.symbolic.split_top``).
    """
    from .symbolic import split_top

    out: dict[str, int | float | str] = {}
    for item in items or []:
        for part in split_top(item):
            key, sep, value = part.partition("=")
            key, value = key.strip(), value.strip()
            if not sep or not key or not value:
                raise _UsageError(f"{option}: expected NAME=VALUE, got {part!r}")
            if key in out:
                raise _UsageError(f"{option}: {key!r} is given twice")
            try:
                float(value)
            except ValueError:
                out[key] = value
            else:
                out[key] = _number(value, f"{option} {key}")
    return out


def _vector(text: str, what: str) -> np.ndarray:
    return np.array([_number(v.strip(), what) for v in text.split(",") if v.strip()], dtype=float)


def _vary(items: Sequence[str] | None) -> dict[str, np.ndarray]:
    """Parse ``NAME=START:STOP[:N]`` (N points, default 21, linearly spaced)."""
    out: dict[str, np.ndarray] = {}
    for item in items or []:
        key, sep, spec = item.partition("=")
        key = key.strip()
        parts = spec.split(":")
        if not sep or not key or len(parts) not in (2, 3):
            raise _UsageError(f"--vary: expected NAME=START:STOP[:N], got {item!r}")
        start, stop = (float(_number(p, f"--vary {key}")) for p in parts[:2])
        count = int(_number(parts[2], f"--vary {key}")) if len(parts) == 3 else 21
        if count < 1:
            raise _UsageError(f"--vary {key}: the number of points must be >= 1, got {count}")
        if key in out:
            raise _UsageError(f"--vary: {key!r} is given twice")
        out[key] = np.linspace(start, stop, count)
    return out


def _emit(text: str, output: str | None) -> None:
    text = text if text.endswith("\n") else text + "\n"
    if output is None:
        sys.stdout.write(text)
        return
    try:
        Path(output).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise _UsageError(f"cannot write {output!r}: {exc.strerror or exc}") from None


def _writable(path: str, what: str) -> Path:
    p = Path(path)
    parent = p.parent if p.parent != Path("") else Path(".")
    if not parent.is_dir():
        raise _UsageError(f"{what}: cannot write {path!r}: the directory {str(parent)!r} does not exist")
    return p


def _split_system_args(params: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Everything goes to the builder (options and parameter defaults)."""
    return params, {}


# ----------------------------------------------------------------------------- parser


def _common(p: argparse.ArgumentParser, *, formats: Sequence[str] = ("text", "markdown", "json")) -> None:
    p.add_argument("system", metavar="NAME", help="a name listed by 'liecontrol systems'")
    p.add_argument("--at", action="append", metavar="x=0,y=0.1", help="coordinates of the point (others: default)")
    p.add_argument("--param", action="append", metavar="k=v", help="parameter values or builder options")
    p.add_argument("--format", choices=list(formats), default="text")
    p.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    _flags(p)


def _closed_form_options(p: argparse.ArgumentParser, *, expressions: bool) -> None:
    if expressions:
        keep = ("with --closed-form: state variables and parameters kept symbolic, new symbols of --param/--at "
                "expressions (kept anyway), and named sub-expressions NAME=EXPR (repeatable)")
    else:
        keep = ("with --closed-form: state variables and parameters kept symbolic (the others take the point's "
                "values), and named sub-expressions NAME=EXPR (repeatable)")
    p.add_argument("--keep", action="append", metavar="y,ell=log(2*y/r)" if not expressions else "y,lam,ell=log(2*y/r)",
                   help=keep)
    p.add_argument("--timeout", type=float, metavar="SECONDS",
                   help=f"with --closed-form: time budget (default {_DEFAULT_TIMEOUT_TEXT} s, the library's "
                        "DEFAULT_TIMEOUT; 0: no limit)")


def _jit(p: argparse.ArgumentParser) -> None:
    p.add_argument("--jit", action="store_true",
                   help="natively compiled code (C compiler; compiled once per model and machine, cached)")


def _flags(p: argparse.ArgumentParser) -> None:
    """``--quiet`` and ``--debug`` also after the subcommand."""
    p.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS, help="no progress bars")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="tracebacks of internal errors")


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="liecontrol", description="Geometric control of driftless systems.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of internal errors")
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    _flags(sub.add_parser("systems", help="list the registered systems"))

    rank = sub.add_parser("rank", help="Chow–Rashevskii rank test of a system at a point")
    _common(rank, formats=("text", "markdown", "html", "json"))
    _jit(rank)
    rank.add_argument("--depth", type=int, help="evaluate exactly the brackets up to this length")
    rank.add_argument("--max-depth", type=int, default=6, help="largest length tried without --depth (default 6)")
    rank.add_argument("--tol", type=float, help="relative rank tolerance (default 1e-8)")
    rank.add_argument("--figures", metavar="DIR", help="also save the report's figures as PNG files in DIR")
    rank.add_argument("--exact", action="store_true",
                      help="decide the rank exactly (rational arithmetic) or prove it by interval arithmetic; the "
                           "report says which (decision: exact, certified, uncertified)")
    rank.add_argument("--closed-form", action="store_true",
                      help="add the spanning brackets in closed form at the point (SymPy; can take seconds; a "
                           "timeout is reported in that section)")
    _closed_form_options(rank, expressions=False)

    br = sub.add_parser(
        "brackets",
        help="values of bracket words at a point, or their closed forms",
        description="Values of bracket words at a point; with --closed-form, exact closed forms (liecontrol."
                    "closed_form) in the kept symbols. With --closed-form, --at and --param also take expressions "
                    "in new symbols, which are kept (--param L_0=lam*L keeps lam and L), numbers are read as their "
                    "shortest decimal (0.01 -> 1/100), and a state variable neither given in --at, nor kept, nor "
                    "mentioned in an expression takes the value of the system's default point (the Python API "
                    "asks for every state variable the brackets depend on). A system may declare a "
                    "parametrisation (the Purcell swimmers: L_m = L_p = L, L_0 = lam*L): keeping one of its "
                    "symbols applies it, e.g. liecontrol brackets purcell-wall-linearized --closed-form --keep "
                    "lam,y --format latex (L = 1; keep lam,L,y for both).",
    )
    _common(br, formats=("text", "markdown", "json", "latex"))
    br.add_argument("--word", action="append", metavar="WORD", help="a bracket word (repeatable); default: Hall basis")
    br.add_argument("--depth", type=int, default=3, help="Hall basis up to this length (default 3)")
    br.add_argument("--closed-form", action="store_true",
                    help="exact closed forms instead of numbers (--format latex also possible)")
    _closed_form_options(br, expressions=True)
    br.add_argument("--det", action="store_true",
                    help="with --closed-form: also the determinant of the words (as many words as states)")

    st = sub.add_parser("stroke", help="build, simulate and predict a stroke")
    _common(st, formats=("text", "markdown", "html", "json"))
    group = st.add_mutually_exclusive_group(required=True)
    group.add_argument("--word", metavar="WORD", help="the commutator stroke of this bracket word")
    group.add_argument("--stroke", metavar="FILE", help="a stroke as JSON {inputs, durations, controls}")
    st.add_argument("--amplitude", type=float, default=0.1, help="commutator amplitude (default 0.1)")
    st.add_argument("--order", type=int, default=3, help="highest prediction order (default 3)")

    sy = sub.add_parser("synthesize", help="a closed stroke moving the state in a direction")
    _common(sy)
    _jit(sy)
    sy.add_argument("--direction", required=True, metavar="v1,v2,...", help="tangent vector (n numbers)")
    sy.add_argument("--size", type=float, default=1e-3, help="displacement size (default 1e-3)")
    sy.add_argument("--no-refine", action="store_true", help="skip the Newton refinement")

    se = sub.add_parser("steer", help="reach a target state by repeated synthesis")
    _common(se)
    _jit(se)
    se.add_argument("--to", action="append", required=True, metavar="y=2.5", help="target coordinates (others: start)")
    se.add_argument("--max-step", type=float, default=0.05, help="largest step (default 0.05)")

    sw = sub.add_parser("sweep", help="rank-test map or stroke displacements over a grid")
    _common(sw, formats=("text", "json", "csv"))
    _jit(sw)
    sw.add_argument("--vary", action="append", required=True, metavar="NAME=START:STOP[:N]", help="an axis (repeatable)")
    sw.add_argument("--depth", type=int, help="bracket depth (default: raise until full rank)")
    sw.add_argument("--word", metavar="WORD", help="sweep the displacement of this commutator stroke instead")
    sw.add_argument("--amplitude", type=float, default=0.1, help="commutator amplitude (default 0.1)")
    sw.add_argument("--plot", metavar="FILE.png", help="also save a plot")
    sw.add_argument("--workers", type=int, default=None,
                    help="worker processes (default 0: in this process, batches on one CasADi thread per CPU)")

    lo = sub.add_parser("singular-locus", help="where the rank at a depth drops, on a 1-D or 2-D slice")
    _common(lo, formats=("text", "json"))
    lo.add_argument("--vary", action="append", required=True, metavar="NAME=START:STOP[:N]", help="an axis")
    lo.add_argument("--depth", type=int, required=True, help="the depth whose rank drop is located")

    op = sub.add_parser(
        "optimize",
        help="an optimal stroke to a target or in a direction (IPOPT)",
        description="The optimal piecewise-constant stroke from --at to a target (liecontrol.optimal_stroke): "
                    "--to fixes the coordinates it names and leaves the others free; --direction and --size fix "
                    "the end state x0 + size*direction. The report says whether it converged; a result that did "
                    "not converge is printed and the command exits with status 1.",
    )
    _common(op, formats=("text", "markdown", "json", "html"))
    _jit(op)
    goal = op.add_mutually_exclusive_group(required=True)
    goal.add_argument("--to", action="append", metavar="y=2.5", help="target coordinates (the others free)")
    goal.add_argument("--direction", metavar="v1,v2,...", help="tangent vector (n numbers); needs --size")
    op.add_argument("--size", type=float, help="with --direction: displacement size")
    op.add_argument("--segments", type=int, default=12, help="number of segments (default 12)")
    op.add_argument("--cost", choices=["length", "effort", "time", "metric"], default="length",
                    help="what is minimised (default length; time needs --input-bound; metric the system's input "
                         "metric, for swimmers the dissipated energy)")
    op.add_argument("--closed", action="store_true", help="the net input vanishes (the shape returns)")
    op.add_argument("--bound", action="append", metavar="alpha_m=-0.3:0.3",
                    help="state bound NAME=LOWER:UPPER along the whole path (repeatable)")
    op.add_argument("--input-bound", type=float, metavar="B", help="|u_i| <= B for every input")
    op.add_argument("--margin", type=float, metavar="M", help="every validity condition stays >= M on the path")
    op.add_argument("--durations", choices=["equal", "free"], default="equal", help="segment durations (default equal)")
    op.add_argument("--total-time", type=float, metavar="T", help="total time (default: one unit per segment)")
    op.add_argument("--starts", type=int, default=1, help="number of starts; the best is kept (default 1)")
    op.add_argument("--substeps", type=int, default=4, help="Runge-Kutta steps per segment in the program (default 4)")
    op.add_argument("--figures", metavar="DIR", help="also save the report's figures as PNG files in DIR")

    pa = sub.add_parser("paper", help="reproduce a paper's figures and claims table")
    pa.add_argument("name", nargs="?", metavar="NAME", help="a registered paper (default: the only one)")
    pa.add_argument("-o", "--output", required=True, metavar="DIR", help="output directory")
    pa.add_argument("--quick", action="store_true", help="coarse grids")
    _flags(pa)
    return parser


# ----------------------------------------------------------------------------- commands


def _system_and_point(args: argparse.Namespace) -> tuple[Any, np.ndarray]:
    system = load_system(args.system, **_assignments(args.param, "--param"))
    return system, system.point(_assignments(args.at, "--at"))


def _cmd_systems(args: argparse.Namespace) -> None:
    systems = available_systems()
    width = max((len(n) for n in systems), default=0)
    _emit("\n".join(f"{name.ljust(width)}  {desc}" for name, desc in systems.items()), None)


def _cmd_rank(args: argparse.Namespace) -> None:
    _closed_form_flags(args, det=False)
    system, point = _system_and_point(args)
    closed = None
    if args.closed_form:
        keep, named = _keep_items(args.keep, system, args.system, None, {})
        closed = {"keep": [*keep, named] if named else keep, "timeout": _timeout(args)}
    report = rank_test(system, point, depth=args.depth, max_depth=args.max_depth, tol=args.tol, exact=args.exact,
                       jit=args.jit)
    try:
        from .report import rank_report
    except ImportError:  # the plain formats need no report package
        if args.format == "html" or closed is not None:
            raise
        text = {"text": str, "markdown": lambda r: r.to_markdown(), "json": lambda r: r.to_json()}[args.format](report)
    else:
        text = rank_report(system, report, fmt=args.format, closed_forms=closed)
    if args.figures:
        from .report import rank_figures

        folder = Path(args.figures)
        try:
            folder.mkdir(parents=True, exist_ok=True)
            for name, png in rank_figures(system, report).items():
                (folder / f"{name}.png").write_bytes(png)
        except OSError as exc:
            raise _UsageError(f"--figures: cannot write to {args.figures!r}: {exc.strerror or exc}") from None
    _emit(text, args.output)


def _closed_form_flags(args: argparse.Namespace, det: bool) -> None:
    """Options that need --closed-form."""
    if args.closed_form:
        return
    used = [opt for opt, on in (("--keep", args.keep), ("--timeout", args.timeout is not None),
                                ("--det", det and args.det), ("--format latex", args.format == "latex")) if on]
    if used:
        raise _UsageError(f"{used[0]} needs --closed-form")


def _timeout(args: argparse.Namespace) -> float | None:
    """The time budget: None (no limit) for 0, the library's default when not given."""
    if args.timeout is None:
        return float(_DEFAULT_TIMEOUT_TEXT)
    if not np.isfinite(args.timeout) or args.timeout < 0:
        raise _UsageError(f"--timeout must be a number of seconds >= 0 (0: no limit), got {args.timeout:g}")
    return None if args.timeout == 0 else float(args.timeout)


def _builder_option_hint(system_name: str, name: str, numeric: dict[str, Any]) -> str:
    """What a builder option ``name`` does to the parameters (for an error message), or ''."""
    from ._registry import system_plugin

    try:
        if name not in system_plugin(system_name).options():
            return ""
        base = load_system(system_name, **numeric)
        value = numeric.get(name)
        probe = 2.0 * value if isinstance(value, (int, float)) and value else 2.0
        other = load_system(system_name, **{**numeric, name: probe})
    except Exception:  # noqa: BLE001 - only a hint
        return ""
    changed = [k for k in base.param_names if base.param_defaults[k] != other.param_defaults.get(k)]
    if not changed:
        return f" ({name!r} is an option of the system's builder, a number: --param {name}=VALUE)"
    return (
        f" ({name!r} is an option of the system's builder, a number: --param {name}=VALUE sets the default of "
        f"{', '.join(changed)}; to keep it symbolic, write {'that parameter' if len(changed) == 1 else 'those parameters'} "
        f"in it, e.g. --param {changed[0]}={name})"
    )


def _keep_spec(items: Sequence[str] | None) -> list[Any]:
    """``--keep`` read by the library's keep-spec reader (one ``KeepItem`` per part), errors as usage errors."""
    from .symbolic import SymbolicError, normalise_keep

    try:
        return normalise_keep(items, text=True)
    except SymbolicError as exc:
        raise _UsageError(f"--keep: {exc}") from None


def _keep_items(
    items: Sequence[str] | None,
    system: Any,
    registry_name: str,
    new_symbols: set[str] | None,
    numeric: dict[str, Any],
) -> tuple[list[str], dict[str, str]]:
    """``--keep`` as (kept names, named sub-expressions); names of new symbols are dropped (they are kept anyway).

    ``new_symbols`` is None where --param/--at take numbers only (``rank``); ``registry_name`` and ``numeric``
    (the numeric ``--param`` values) serve the hint of an error message.
    """
    expressions = new_symbols is not None
    new_symbols = new_symbols or set()
    known = (*system.state_names, *system.param_names)
    names: list[str] = []
    named: dict[str, str] = {}
    for item in _keep_spec(items):
        name = item.name
        if item.expression is not None:
            if name in known or name in new_symbols:
                raise _UsageError(
                    f"--keep {item.text}: the name {name!r} of a sub-expression must be new, but it is already a "
                    f"{'state variable or parameter' if name in known else 'symbol of a --param/--at expression'}"
                )
            named[name] = item.expression
        elif name in known:
            names.append(name)
        elif name not in new_symbols:
            # a builder option cannot be kept where values are numbers (rank)
            hint = _builder_option_hint(registry_name, name, numeric) if expressions else ""
            news = f"; new symbols of --param/--at expressions: {', '.join(sorted(new_symbols))}" if new_symbols else ""
            nor = ", nor a new symbol of a --param or --at expression" if expressions else ""
            raise _UsageError(
                f"--keep: {name!r} is neither a state variable nor a parameter of {system.name!r}{nor}{hint}; "
                f"the state variables are {', '.join(system.state_names)}, the parameters "
                f"{', '.join(system.param_names) or '(none)'}{news}"
            )
    return names, named


def _closed_form_brackets(args: argparse.Namespace) -> None:
    from .report import CLOSED_FORMS_SCHEMA, compute_section, mentioned_names
    from .symbolic import SimplificationTimeout, SymbolicError, apply_parametrisation

    given = _symbolic_assignments(args.param, "--param")
    numeric = {k: v for k, v in given.items() if not isinstance(v, str)}
    exprs = {k: v for k, v in given.items() if isinstance(v, str)}
    system = load_system(args.system, **numeric)
    state_names, param_names = tuple(system.state_names), tuple(system.param_names)
    for k in exprs:
        if k not in param_names:
            from ._registry import system_plugin

            if k in system_plugin(args.system).options():
                raise _UsageError(f"--param {k}: {k!r} is an option of the system's builder and takes a number, "
                                  f"got {exprs[k]!r}")
            raise _UsageError(
                f"--param {k}: unknown parameter {k!r} of {system.name!r}; the parameters are "
                f"{', '.join(param_names) or '(none)'}"
            )
    at = _symbolic_assignments(args.at, "--at")
    for k in at:
        if k not in state_names:
            raise _UsageError(
                f"--at names unknown state variable {k!r}; the state variables are: {', '.join(state_names)}"
            )
    keep_spec = _keep_spec(args.keep)
    # a system's declared parametrisation (metadata["parametrisation"]) when --keep names one of its symbols
    exprs = apply_parametrisation(system, keep_spec, exprs)
    known = (*state_names, *param_names)
    try:
        in_values = mentioned_names([*exprs.values(), *at.values()], known)
    except InvalidInputError as exc:
        raise _UsageError(f"--param/--at: {exc}") from None
    new_symbols = in_values - set(known)
    keep, named = _keep_items(args.keep, system, args.system, new_symbols, numeric)
    for nm in keep:
        if nm in at or nm in given:
            raise _UsageError(
                f"--keep {nm}: {nm!r} is also given a value with {'--at' if nm in at else '--param'}; keep it "
                "symbolic or give it a value, not both"
            )
    try:
        in_named = mentioned_names(named.values(), known)
    except InvalidInputError as exc:
        raise _UsageError(f"--keep: {exc}") from None
    mentioned = in_values | in_named
    defaults = [nm for nm in state_names if nm not in at and nm not in keep and nm not in mentioned]
    at.update({nm: float(system.default_point[state_names.index(nm)]) for nm in defaults})
    words = list(args.word or hall_basis(list(system.field_names), args.depth))
    if args.det and len(words) != len(state_names):
        raise _UsageError(
            f"--det needs as many words as state variables ({len(state_names)}), got {len(words)}; choose them with "
            "--word or --depth"
        )
    timeout = _timeout(args)
    keep_arg: list[Any] = [*keep, named] if named else list(keep)
    keep_text = [item.text for item in keep_spec]
    try:
        section = compute_section(system, words, at=at, params=exprs, keep=keep_arg, keep_text=keep_text,
                                  det=args.det, timeout=timeout, defaults=defaults, tolerate=False)
    except SimplificationTimeout:
        raise _UsageError(
            f"--closed-form: the closed forms of {len(words)} word(s) were not done within {timeout:g} s; raise "
            "--timeout (0: no limit), or ask for fewer words (--word) or fewer kept symbols"
        ) from None
    except SymbolicError as exc:
        raise _UsageError(f"--closed-form: {exc}") from None
    if args.format == "json":
        from .report import dumps

        _emit(dumps({"schema": CLOSED_FORMS_SCHEMA, "system": system.name, **section.to_dict()}), args.output)
    elif args.format == "latex":
        _emit(section.latex_document(), args.output)
    elif args.format == "markdown":
        _emit("\n".join(section.markdown_lines(level=2, title=f"Closed forms of brackets of {system.name}")),
              args.output)
    else:
        _emit("\n".join([f"closed forms of brackets of {system.name!r}", *section.text_lines()]), args.output)


def _cmd_brackets(args: argparse.Namespace) -> None:
    _closed_form_flags(args, det=True)
    if args.closed_form:
        _closed_form_brackets(args)
        return
    system, point = _system_and_point(args)
    words = args.word or hall_basis(list(system.field_names), args.depth)
    values = np.atleast_2d(system.evaluate(list(words), point))
    from .report import brackets_text

    _emit(brackets_text(system, list(words), values, point, fmt=args.format), args.output)


def _load_stroke(path: str, system: Any) -> Stroke:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise _UsageError(f"--stroke: cannot read {path!r}: {exc.strerror or exc}") from None
    except json.JSONDecodeError as exc:
        raise _UsageError(f"--stroke: {path!r} is not JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(data, dict) or not {"durations", "controls"} <= set(data):
        raise _UsageError("--stroke: the JSON must be an object with 'durations' and 'controls' (and 'inputs')")
    return Stroke(data["durations"], data["controls"], tuple(data.get("inputs") or system.field_names))


def _cmd_stroke(args: argparse.Namespace) -> None:
    system, point = _system_and_point(args)
    if args.word:
        stroke = commutator_stroke(system, args.word, args.amplitude)
    else:
        stroke = _load_stroke(args.stroke, system)
    if args.order < 1:
        raise _UsageError(f"--order must be >= 1, got {args.order}")
    from .report import stroke_report

    text = stroke_report(system, stroke, point, orders=tuple(range(1, args.order + 1)), fmt=args.format)
    _emit(text, args.output)


def _cmd_synthesize(args: argparse.Namespace) -> None:
    from ._synthesis import synthesize

    system, point = _system_and_point(args)
    direction = _vector(args.direction, "--direction")
    res = synthesize(system, point, direction, args.size, refine=not args.no_refine, jit=args.jit)
    if args.format == "json":
        _emit(json.dumps({"system": system.name, **res.to_dict()}, indent=2), args.output)
        return
    from .report import synthesis_text

    _emit(synthesis_text(system, res, args.size, direction, fmt=args.format), args.output)


def _cmd_steer(args: argparse.Namespace) -> None:
    from ._synthesis import steer

    system, start = _system_and_point(args)
    goal = system.point(_assignments(args.to, "--to"), what="--to", base=start)
    res = steer(system, start, goal, max_step=args.max_step, progress=not args.quiet, jit=args.jit)
    if args.format == "json":
        _emit(json.dumps({"system": system.name, **res.to_dict()}, indent=2), args.output)
        return
    from .report import steer_text

    _emit(steer_text(system, res), args.output)


def _cmd_sweep(args: argparse.Namespace) -> None:
    over = _vary(args.vary)
    system = load_system(args.system, **_assignments(args.param, "--param"))
    at = _assignments(args.at, "--at")
    from ._sweep import sweep

    stroke = None
    if args.word:
        word, amp = args.word, args.amplitude
        if "amplitude" in over:
            stroke = lambda amplitude: commutator_stroke(system, word, amplitude)  # noqa: E731
        else:
            stroke = commutator_stroke(system, word, amp)
    if args.plot:
        _writable(args.plot, "--plot")
    executor: Any = "auto" if args.workers is None else None
    if args.workers is not None and args.workers < 0:
        raise _UsageError(f"--workers must be >= 0, got {args.workers}")
    if args.workers:
        from concurrent.futures import ProcessPoolExecutor

        executor = ProcessPoolExecutor(args.workers)
    try:
        result = sweep(system, over, at=at, stroke=stroke, depth=args.depth, executor=executor, jit=args.jit,
                       progress=False if args.quiet else None)
    finally:
        if executor not in (None, "auto"):
            executor.shutdown()
    if args.plot:
        result.plot(args.plot)
    if args.format == "csv":
        if args.output:
            result.to_csv(_writable(args.output, "-o"))
        else:
            import io

            buf = io.StringIO()
            result.to_csv(buf)
            _emit(buf.getvalue(), None)
        return
    if args.format == "json":
        _emit(json.dumps(result.to_dict(), indent=2), args.output)
        return
    _emit(repr(result), args.output)


def _cmd_locus(args: argparse.Namespace) -> None:
    over = _vary(args.vary)
    system = load_system(args.system, **_assignments(args.param, "--param"))
    at = _assignments(args.at, "--at")
    from ._loci import singular_locus

    result = singular_locus(system, over, at=at, depth=args.depth)
    if args.format == "json":
        _emit(json.dumps(result.to_dict(), indent=2), args.output)
        return
    _emit(str(result), args.output)


def _bounds(items: Sequence[str] | None, system: Any) -> dict[str, tuple[float, float]] | None:
    """Parse ``["alpha_m=-0.3:0.3", ...]`` into ``{"alpha_m": (-0.3, 0.3)}``."""
    if not items:
        return None
    out: dict[str, tuple[float, float]] = {}
    for item in items:
        key, sep, spec = item.partition("=")
        key = key.strip()
        parts = spec.split(":")
        if not sep or not key or len(parts) != 2 or not all(p.strip() for p in parts):
            raise _UsageError(f"--bound: expected NAME=LOWER:UPPER, got {item!r}")
        if key not in system.state_names:
            raise _UsageError(
                f"--bound names unknown state variable {key!r}; the state variables are: {', '.join(system.state_names)}"
            )
        lo, hi = (float(_number(p.strip(), f"--bound {key}")) for p in parts)
        if not lo < hi:
            raise _UsageError(f"--bound {key}: the lower bound must be below the upper one, got {item!r}")
        if key in out:
            raise _UsageError(f"--bound: {key!r} is given twice")
        out[key] = (lo, hi)
    return out


def _cmd_optimize(args: argparse.Namespace) -> int:
    import warnings

    from ._optimal import optimal_stroke

    system, start = _system_and_point(args)
    target, direction = None, None
    if args.to:
        if args.size is not None:
            raise _UsageError("--size goes with --direction, not with --to")
        target = _assignments(args.to, "--to")
        unknown = [k for k in target if k not in system.state_names]
        if unknown:
            raise _UsageError(
                f"--to names unknown state variable {unknown[0]!r}; the state variables are: "
                f"{', '.join(system.state_names)}"
            )
    else:
        if args.size is None:
            raise _UsageError("--direction needs --size")
        direction = _vector(args.direction, "--direction")
    if args.cost == "time" and args.input_bound is None:
        raise _UsageError("--cost time needs --input-bound (without bounds on the inputs no time is minimal)")
    bounds = _bounds(args.bound, system)
    if args.figures:
        folder = Path(args.figures)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _UsageError(f"--figures: cannot create {args.figures!r}: {exc.strerror or exc}") from None
    if args.format == "html" or args.figures:  # fail before the optimisation
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            raise OptionalDependencyError("--format html and --figures draw figures with matplotlib, which is not "
                                          "installed", extra="plots") from None
    if args.output:
        _writable(args.output, "-o")
    with warnings.catch_warnings():  # a result that did not converge is reported below, not warned about
        warnings.simplefilter("ignore")
        result = optimal_stroke(
            system, start, target, direction=direction, size=args.size, segments=args.segments, cost=args.cost,
            closed=True if args.closed else None, bounds=bounds, input_bounds=args.input_bound, margin=args.margin,
            durations=args.durations, total_time=args.total_time, starts=args.starts, substeps=args.substeps,
            jit=args.jit,
        )
        from .report import optimal_figures, optimal_report

        text = optimal_report(system, result, fmt=args.format)
        if args.figures:
            try:
                for name, png in optimal_figures(system, result).items():
                    (folder / f"{name}.png").write_bytes(png)
            except OSError as exc:
                raise _UsageError(f"--figures: cannot write to {args.figures!r}: {exc.strerror or exc}") from None
    _emit(text, args.output)
    if not result.converged:
        print(f"liecontrol: error: the optimal stroke did not converge: {result.message}", file=sys.stderr)
        return 1
    return 0


def _cmd_paper(args: argparse.Namespace) -> None:
    from ._papers import PaperResult, load_paper

    paper = load_paper(args.name)  # UnknownPaperError (exit 2) names the registered papers
    out = Path(args.output)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _UsageError(f"cannot create {args.output!r}: {exc.strerror or exc}") from None
    result = paper.reproduce(out, grid="quick" if args.quick else "default")
    if not isinstance(result, PaperResult):
        raise TypeError(f"{type(paper).__name__}.reproduce must return a liecontrol.PaperResult, "
                        f"got {type(result).__name__}")
    files = [str(f) for f in result.files]
    wrote = (", ".join(files[:-1]) + " and " + files[-1]) if len(files) > 1 else (files[0] if files else "no files")
    _emit(f"{paper.title}: {result.agreeing} of {len(result.claims)} claims agree with the model; wrote {wrote}", None)


_COMMANDS = {
    "systems": _cmd_systems,
    "rank": _cmd_rank,
    "brackets": _cmd_brackets,
    "stroke": _cmd_stroke,
    "synthesize": _cmd_synthesize,
    "steer": _cmd_steer,
    "sweep": _cmd_sweep,
    "singular-locus": _cmd_locus,
    "optimize": _cmd_optimize,
    "paper": _cmd_paper,
}


def _negative_values(argv: Sequence[str]) -> list[str]:
    """``--size -1e-3`` read as ``--size=-1e-3`` (argparse takes a token that starts with '-' for an option,
    except plain negative numbers: ``-1,0,0`` and ``-1e-3`` were refused with "expected one argument")."""
    out: list[str] = []
    for tok in argv:
        prev = out[-1] if out else ""
        if prev.startswith("--") and "=" not in prev and len(prev) > 2 and re.match(r"-(\d|\.\d)", tok):
            out[-1] = f"{prev}={tok}"
        else:
            out.append(tok)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = _build_parser()
    argv = _negative_values(sys.argv[1:] if argv is None else list(argv))
    debug = "--debug" in argv
    try:
        args = parser.parse_args(argv)
        status = _COMMANDS[args.command](args)  # None, or a status (optimize: 1 when not converged)
        return int(status or 0)
    except (_UsageError, InvalidInputError) as exc:
        if debug:
            raise
        print(f"liecontrol: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("liecontrol: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # internal error
        if debug:
            raise
        kind = "error" if isinstance(exc, LieControlError) else "internal error"
        print(f"liecontrol: {kind}: {type(exc).__name__}: {exc} (rerun with --debug for details)", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
