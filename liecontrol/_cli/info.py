"""Subcommands that test and describe a system at a point: ``rank`` and ``brackets`` (numbers or closed forms)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._bases import hall_basis
from .._errors import ConvergenceError, InvalidInputError
from .._rank import rank_test
from .._registry import load_system
from .common import (DEFAULT_TIMEOUT_TEXT, NOT_CONVERGED, UsageError, closed_form_options, common_options, emit,
                     jit_option, symbolic_assignments, system_and_point)

__all__ = ["register"]


def register(sub: Any) -> None:
    """Add ``rank`` and ``brackets`` to the subparsers ``sub``."""
    rank = sub.add_parser("rank", help="Chow–Rashevskii rank test of a system at a point")
    common_options(rank, formats=("text", "markdown", "html", "json"))
    jit_option(rank)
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
    closed_form_options(rank, expressions=False)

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
    common_options(br, formats=("text", "markdown", "json", "latex"))
    br.add_argument("--word", action="append", metavar="WORD", help="a bracket word (repeatable); default: Hall basis")
    br.add_argument("--depth", type=int, default=3, help="Hall basis up to this length (default 3)")
    br.add_argument("--closed-form", action="store_true",
                    help="exact closed forms instead of numbers (--format latex also possible)")
    closed_form_options(br, expressions=True)
    br.add_argument("--det", action="store_true",
                    help="with --closed-form: also the determinant of the words (as many words as states)")

    rank.set_defaults(run=_cmd_rank)
    br.set_defaults(run=_cmd_brackets)


def _cmd_rank(args: argparse.Namespace) -> int:
    _closed_form_flags(args, det=False)
    system, point = system_and_point(args)
    closed = None
    if args.closed_form:
        keep, named = _keep_items(args.keep, system, args.system, None, {})
        closed = {"keep": [*keep, named] if named else keep, "timeout": _timeout(args)}
    report = rank_test(system, point, depth=args.depth, max_depth=args.max_depth, tol=args.tol, exact=args.exact,
                       jit=args.jit)
    from ..report import closed_form_section, rank_report

    section = closed_form_section(system, report, closed)
    text = rank_report(system, report, fmt=args.format, closed_forms=section)
    if args.figures:
        from ..report import rank_figures

        folder = Path(args.figures)
        try:
            folder.mkdir(parents=True, exist_ok=True)
            for name, png in rank_figures(system, report).items():
                (folder / f"{name}.png").write_bytes(png)
        except OSError as exc:
            raise UsageError(f"--figures: cannot write to {args.figures!r}: {exc.strerror or exc}") from None
    emit(text, args.output)
    missed = []
    if args.exact and report.decision == "uncertified":
        missed.append(f"--exact: the rank could not be certified ({report.certificate})")
    if section is not None and section.status == "failed-check":
        missed.append(f"--closed-form: {section.message}")
    for line in missed:
        print(f"liecontrol: error: {line}", file=sys.stderr)
    return NOT_CONVERGED if missed else 0


def _closed_form_flags(args: argparse.Namespace, det: bool) -> None:
    """Options that need --closed-form."""
    if args.closed_form:
        return
    used = [opt for opt, on in (("--keep", args.keep), ("--timeout", args.timeout is not None),
                                ("--det", det and args.det), ("--format latex", args.format == "latex")) if on]
    if used:
        raise UsageError(f"{used[0]} needs --closed-form")


def _timeout(args: argparse.Namespace) -> float | None:
    """The time budget: None (no limit) for 0, the library's default when not given."""
    if args.timeout is None:
        return float(DEFAULT_TIMEOUT_TEXT)
    if not np.isfinite(args.timeout) or args.timeout < 0:
        raise UsageError(f"--timeout must be a number of seconds >= 0 (0: no limit), got {args.timeout:g}")
    return None if args.timeout == 0 else float(args.timeout)


def _builder_option_hint(system_name: str, name: str, numeric: dict[str, Any]) -> str:
    """What a builder option ``name`` does to the parameters (for an error message), or ''."""
    from .._registry import system_plugin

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
    from ..symbolic import SymbolicError, normalise_keep

    try:
        return normalise_keep(items, text=True)
    except SymbolicError as exc:
        raise UsageError(f"--keep: {exc}") from None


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
                raise UsageError(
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
            raise UsageError(
                f"--keep: {name!r} is neither a state variable nor a parameter of {system.name!r}{nor}{hint}; "
                f"the state variables are {', '.join(system.state_names)}, the parameters "
                f"{', '.join(system.param_names) or '(none)'}{news}"
            )
    return names, named


def _closed_form_brackets(args: argparse.Namespace) -> int:
    from ..report import CLOSED_FORMS_SCHEMA, compute_section, mentioned_names
    from ..symbolic import SimplificationTimeout, SymbolicError, apply_parametrisation

    given = symbolic_assignments(args.param, "--param")
    numeric = {k: v for k, v in given.items() if not isinstance(v, str)}
    exprs = {k: v for k, v in given.items() if isinstance(v, str)}
    system = load_system(args.system, **numeric)
    state_names, param_names = tuple(system.state_names), tuple(system.param_names)
    for k in exprs:
        if k not in param_names:
            from .._registry import system_plugin

            if k in system_plugin(args.system).options():
                raise UsageError(f"--param {k}: {k!r} is an option of the system's builder and takes a number, "
                                  f"got {exprs[k]!r}")
            raise UsageError(
                f"--param {k}: unknown parameter {k!r} of {system.name!r}; the parameters are "
                f"{', '.join(param_names) or '(none)'}"
            )
    at = symbolic_assignments(args.at, "--at")
    for k in at:
        if k not in state_names:
            raise UsageError(
                f"--at names unknown state variable {k!r}; the state variables are: {', '.join(state_names)}"
            )
    keep_spec = _keep_spec(args.keep)
    # a system's declared parametrisation (metadata["parametrisation"]) when --keep names one of its symbols
    exprs = apply_parametrisation(system, keep_spec, exprs)
    known = (*state_names, *param_names)
    try:
        in_values = mentioned_names([*exprs.values(), *at.values()], known)
    except InvalidInputError as exc:
        raise UsageError(f"--param/--at: {exc}") from None
    new_symbols = in_values - set(known)
    keep, named = _keep_items(args.keep, system, args.system, new_symbols, numeric)
    for nm in keep:
        if nm in at or nm in given:
            raise UsageError(
                f"--keep {nm}: {nm!r} is also given a value with {'--at' if nm in at else '--param'}; keep it "
                "symbolic or give it a value, not both"
            )
    try:
        in_named = mentioned_names(named.values(), known)
    except InvalidInputError as exc:
        raise UsageError(f"--keep: {exc}") from None
    mentioned = in_values | in_named
    defaults = [nm for nm in state_names if nm not in at and nm not in keep and nm not in mentioned]
    at.update({nm: float(system.default_point[state_names.index(nm)]) for nm in defaults})
    words = list(args.word or hall_basis(list(system.field_names), args.depth))
    if args.det and len(words) != len(state_names):
        raise UsageError(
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
        raise UsageError(
            f"--closed-form: the closed forms of {len(words)} word(s) were not done within {timeout:g} s; raise "
            "--timeout (0: no limit), or ask for fewer words (--word) or fewer kept symbols"
        ) from None
    except SymbolicError as exc:
        raise UsageError(f"--closed-form: {exc}") from None
    except ConvergenceError as exc:  # printed as a section that says so, then exit status 3
        from ..report import ClosedFormSection

        section = ClosedFormSection(system.name, state_names, tuple(words), tuple(keep_text), None, "failed-check",
                                    str(exc), tuple(defaults))
    if args.format == "json":
        from ..report import dumps

        emit(dumps({"schema": CLOSED_FORMS_SCHEMA, "system": system.name, **section.to_dict()}), args.output)
    elif args.format == "latex":
        emit(section.latex_document(), args.output)
    elif args.format == "markdown":
        emit("\n".join(section.markdown_lines(level=2, title=f"Closed forms of brackets of {system.name}")),
              args.output)
    else:
        emit("\n".join([f"closed forms of brackets of {system.name!r}", *section.text_lines()]), args.output)
    if section.status == "failed-check":
        print(f"liecontrol: error: --closed-form: {section.message}", file=sys.stderr)
        return NOT_CONVERGED
    return 0


def _cmd_brackets(args: argparse.Namespace) -> int | None:
    _closed_form_flags(args, det=True)
    if args.closed_form:
        return _closed_form_brackets(args)
    system, point = system_and_point(args)
    words = args.word or hall_basis(list(system.field_names), args.depth)
    values = np.atleast_2d(system.evaluate(list(words), point))
    from ..report import brackets_text

    emit(brackets_text(system, list(words), values, point, fmt=args.format), args.output)

