"""Exact comparisons in SymPy: the model's closed forms (computed from the models by
``liecontrol.closed_form``, memoised per process) against the printed formulas (:func:`.printed.printed_sympy`).

Each ``sym_*`` function takes the run's :class:`~.context.Context` (for its closed forms) and returns the
verdict (``True``, ``False``, or ``None`` when a closed form could not be computed) and the text for the
evidence.
"""

from __future__ import annotations

import re
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import casadi as ca

import liecontrol as lc

from ..chain import LinkChain
from ._format import fmt_num
from .model import system
from .printed import EXACT, LIN, WORDS, p_coeff_A, p_coeff_B, p_coeff_C, printed_sympy, real_symbols

if TYPE_CHECKING:
    from .context import Context

__all__ = ["SYMBOLIC_TIMEOUT", "FORMS", "SYMBOLIC_METHOD", "LAW_NAMES", "memoised_form", "symbolic_timings",
           "sym_field", "sym_h45", "sym_detM", "sym_D", "sym_p", "sym_exact_det", "sym_h3_unequal",
           "sym_lambda_star"]

SYMBOLIC_TIMEOUT = 60.0
"""Time budget in seconds of each closed form of the model (``liecontrol.closed_form``)."""

_AT0 = {"theta": 0, "alpha_m": 0, "alpha_p": 0}  # the aligned configuration s⁰ (x, y kept)
_PAPER_LENGTHS = {"L_m": "L", "L_0": "lam*L", "L_p": "L"}  # the paper's parametrisation
_KEEP_ELL = {"ell": "log(2*y/r)"}  # ℓ, kept as a symbol (r = 1/100, its default)
_UNEQUAL = ["L_m", "L_0", "L_p"]

FORMS: dict[str, str] = {
    "lin": "h1 … h5 and det[h1 … h5], linearised law",
    "exact": "h1 … h5 and det[h1 … h5], exact law",
    "free": "h1 … h5 and det[h1 … h5], no wall",
    "detM:lin": "det M for symbolic L₋₁, L₀, L₁, μ, linearised law",
    "detM:exact": "det M for symbolic L₋₁, L₀, L₁, μ, exact law",
    "h3u:lin": "h3 for symbolic L₋₁, L₀, L₁, linearised law",
    "h3u:exact": "h3 for symbolic L₋₁, L₀, L₁, exact law",
    "h3u:free": "h3 for symbolic L₋₁, L₀, L₁, no wall",
    "locus": "zeros in y ∈ [0.05, 5] of the linearised det[h1 … h5] at λ = L = 1 (closed_form_locus)",
}
"""The closed forms of the model the claims compare with (all at θ = α = 0; ``L₋₁ = L₁ = L``, ``L₀ = λL``
unless the lengths are symbolic; ``ℓ = log(2y/r)`` a symbol)."""

SYMBOLIC_METHOD = "the model's closed form from liecontrol.closed_form, see the method note"

_FORM_MEMO: dict[tuple[str, float], tuple[Any, str | None, float]] = {}
LAW_NAMES = {"lin": "linearised law", "exact": "exact law", "free": "free law"}


def _compute_form(name: str, ctx: Context, timeout: float) -> Any:
    """Compute the closed form ``name`` of :data:`FORMS` from the models (may raise ``SymbolicError`` or
    ``SimplificationTimeout``)."""
    if name == "locus":
        lin, why = ctx.form("lin")
        if lin is None:
            raise lc.SymbolicError(f"no closed form of the linearised law ({why})")
        return lc.closed_form_locus(lin, "y", (0.05, 5.0), values={"lam": 1, "L": 1}, solve_for="ell**2*y**2")
    kind, _, law = name.partition(":")
    if kind in ("lin", "exact", "free"):
        sysm = {"lin": system(LIN), "exact": system(EXACT), "free": system("free")}[kind]
        keep = ["y"] if kind == "free" else _KEEP_ELL
        return lc.closed_form(sysm, list(WORDS), at=_AT0, params=_PAPER_LENGTHS, keep=keep, det=True,
                           timeout=timeout)
    if kind == "detM":
        chain = LinkChain(3, {"lin": LIN, "exact": EXACT}[law], length_names=_UNEQUAL,
                          angle_names=["alpha_m", "alpha_p"], field_names=["h_m", "h_p"])
        return lc.closed_form(chain.system(), ca.det(chain.grand_resistance), at=_AT0,
                           keep=["mu", *_UNEQUAL, _KEEP_ELL], timeout=timeout)
    if kind == "h3u":
        sysm = {"lin": system(LIN), "exact": system(EXACT), "free": system("free")}[law]
        keep = [*_UNEQUAL, "y" if law == "free" else _KEEP_ELL]
        return lc.closed_form(sysm, "[h_m,h_p]", at=_AT0, keep=keep, timeout=timeout)
    raise KeyError(name)


def memoised_form(name: str, ctx: Context) -> tuple[Any, str | None, float]:
    """The closed form ``name`` of :data:`FORMS`, memoised per name and time budget (a failure too: trying
    again in the same process would spend the budget again).

    Parameters
    ----------
    name : str
        A key of :data:`FORMS`.
    ctx : Context
        The run asking (``"locus"`` takes the linearised law's form from it).

    Returns
    -------
    tuple
        ``(value, None, seconds)``, or ``(None, reason, seconds)`` when it could not be computed within
        :data:`SYMBOLIC_TIMEOUT` seconds or symbolically at all.
    """
    key = (name, float(SYMBOLIC_TIMEOUT))
    if key not in _FORM_MEMO:
        t0 = time.perf_counter()
        try:
            value, why = _compute_form(name, ctx, float(SYMBOLIC_TIMEOUT)), None
        except (lc.SymbolicError, lc.SimplificationTimeout) as exc:  # the claim says it was not decided
            value, why = None, str(exc)
        _FORM_MEMO[key] = (value, why, time.perf_counter() - t0)
    return _FORM_MEMO[key]


def symbolic_timings() -> dict[str, float]:
    """Seconds spent on each closed form computed in this process (at the current :data:`SYMBOLIC_TIMEOUT`).

    Returns
    -------
    dict of str to float
    """
    return {name: v[2] for (name, budget), v in _FORM_MEMO.items() if budget == float(SYMBOLIC_TIMEOUT)}


def _zero(expr: Any) -> bool:
    """A rational function (every entry of a matrix) cancels to 0 (``sympy.cancel``)."""
    import sympy as sp

    if isinstance(expr, sp.MatrixBase):
        return all(_zero(e) for e in expr)
    return sp.cancel(sp.together(expr)) == 0


def _same_sign(expr: Any, gens: Sequence[Any]) -> bool:
    """Every coefficient of numerator and denominator (polynomials in ``gens``) has one sign per part: the
    expression is nonzero with a fixed sign wherever every generator is positive."""
    import sympy as sp

    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    if num == 0:
        return False
    for part in (num, den):
        if not part.free_symbols <= set(gens):
            return False
        if len({bool(c > 0) for c in sp.Poly(part, *gens).coeffs()}) != 1:
            return False
    return True


def _undecided(ctx: Context, *names: str) -> str | None:
    """Why the exact comparison could not be made (a closed form failed), or None."""
    for n in names:
        value, why = ctx.form(n)
        if value is None:
            return f"Exact comparison not decided symbolically: the closed form ({FORMS[n]}) failed: {why}."
    return None


def sym_field(ctx: Context, k: int) -> tuple[bool | None, str]:
    """h1, h2, h3 (k = 0, 1, 2) on both laws: printed − model cancels to 0; no y, no ℓ.

    Parameters
    ----------
    ctx : Context
        The run (its closed forms).
    k : int
        Index of the word in h1 … h5 (0-based).

    Returns
    -------
    tuple
        ``(verdict, text)``: ``True``, ``False`` or ``None`` (not decided), and the evidence.
    """
    why = _undecided(ctx, "lin", "exact")
    if why:
        return None, why
    printed = printed_sympy()["h"][k]
    y, ell = real_symbols("y", "ell")
    out = {}
    for name in ("lin", "exact"):
        col = ctx.form(name)[0].column(k)
        out[name] = (_zero(col - printed), not (col.free_symbols & {y, ell}), col)
    ok = out["lin"][0] and out["exact"][0]
    word = WORDS[k]
    if ok:
        text = (f"Exact (SymPy; {SYMBOLIC_METHOD}): printed − model cancels to 0 in every component, on the "
                f"linearised and on the exact law")
        if all(v[1] for v in out.values()):
            text += "; it contains neither y nor ℓ (no wall effect at s⁰)"
        return True, text + "."
    bad = [name for name in ("lin", "exact") if not out[name][0]]
    return False, (f"Exact (SymPy; {SYMBOLIC_METHOD}): printed − model does NOT cancel on the "
                   f"{' and '.join(LAW_NAMES[b] for b in bad)}: the model's `{word}` is "
                   + "; ".join(f"{LAW_NAMES[b]} {_sx(list(out[b][2]))}" for b in bad) + ".")


_SUPERSCRIPT = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")
_NAMES = (("sqrt(97)", "√97"), ("theta", "θ"), ("lam", "λ"), ("ell", "ℓ"), ("mu", "μ"), ("pi", "π"),
          ("L_m", "L₋₁"), ("L_0", "L₀"), ("L_p", "L₁"))


def _sx(expr: Any) -> str:
    """A SymPy expression as text in the page's notation (``2*lam**3`` → ``2λ³``); for values the model
    computed (its closed forms, roots), not for typed-in formulas."""
    import sympy as sp

    text = sp.sstr(expr)
    text = re.sub(r"\*\*(\d+)", lambda m: m.group(1).translate(_SUPERSCRIPT), text)
    for a, b in _NAMES:
        text = text.replace(a, b)
    return text.replace("*", "").replace("-", "−")


def sym_h45(ctx: Context, k: int) -> tuple[bool | None, str]:
    """h4, h5: linearised law printed − model cancels to 0; exact law: x as printed, y and θ those of the free
    law.

    Parameters
    ----------
    ctx : Context
        The run (its closed forms).
    k : int
        Index of the word in h1 … h5 (0-based).

    Returns
    -------
    tuple
        ``(verdict, text)``: ``True``, ``False`` or ``None`` (not decided), and the evidence.
    """
    why = _undecided(ctx, "lin")
    if why:
        return None, why
    printed = printed_sympy()["h"][k]
    lin = ctx.form("lin")[0].column(k)
    ok = _zero(lin - printed)
    if ok:
        text = f"Exact (SymPy; {SYMBOLIC_METHOD}): printed − model cancels to 0 in every component (linearised law)."
    else:
        text = (f"Exact (SymPy; {SYMBOLIC_METHOD}): printed − model does NOT cancel on the linearised law: the "
                f"model's `{WORDS[k]}` is {_sx(list(lin))}.")
    why = _undecided(ctx, "exact", "free")
    if why:
        return ok, text + " Exact law: " + why
    ex, fr = ctx.form("exact")[0].column(k), ctx.form("free")[0].column(k)
    differ = [c for i, c in enumerate(("x", "y", "θ")) if not _zero(ex[i] - printed[i])]
    as_free = [c for i, c in enumerate(("x", "y", "θ")) if _zero(ex[i] - fr[i])]
    text += (f" Exact law, symbolically: the components {', '.join(differ) or 'none'} differ from the printed ones "
             f"(the difference does not cancel)"
             + (f"; its {', '.join(as_free)} components equal those of the free-space law (no y, no ℓ)"
                if as_free else "") + ".")
    return ok, text


def sym_detM(ctx: Context) -> tuple[bool | None, str]:
    """det M for symbolic lengths and μ: printed − model cancels to 0 on both laws?

    Parameters
    ----------
    ctx : Context
        The run (its closed forms).

    Returns
    -------
    tuple
        ``(verdict, text)``: ``True``, ``False`` or ``None`` (not decided), and the evidence.
    """
    why = _undecided(ctx, "detM:lin", "detM:exact")
    if why:
        return None, why
    printed = printed_sympy()["det_M"]
    res = {law: _zero(ctx.form(f"detM:{law}")[0].expr[0] - printed) for law in ("lin", "exact")}
    ok = all(res.values())
    if ok:
        return True, (f"Exact (SymPy; {SYMBOLIC_METHOD}): for symbolic link lengths L₋₁, L₀, L₁ and μ, printed − "
                      "model det M cancels to 0 on both laws.")
    bad = [law for law, v in res.items() if not v]
    return False, (f"Exact (SymPy; {SYMBOLIC_METHOD}): printed − model det M does NOT cancel on the "
                   + " and ".join(LAW_NAMES[b] for b in bad) + ": the model's det M is "
                   + "; ".join(_sx(ctx.form(f"detM:{b}")[0].expr[0]) for b in bad) + ".")


_DET_MEMO: dict[Any, Any] = {}


def _det_of_columns(columns: Sequence[Any]) -> Any:
    """det[c1 | … | c5] (Berkowitz), memoised on the columns (the printed vectors: one det per process)."""
    import sympy as sp

    key = tuple(sp.ImmutableMatrix(c) for c in columns)
    if key not in _DET_MEMO:
        _DET_MEMO[key] = sp.Matrix.hstack(*columns).det(method="berkowitz")
    return _DET_MEMO[key]


def sym_D(ctx: Context) -> tuple[bool | None, str]:
    """printed D against the model's exact det[h1 … h5]: equal? their ratio; the det of the printed vectors.

    Parameters
    ----------
    ctx : Context
        The run (its closed forms).

    Returns
    -------
    tuple
        ``(verdict, text)``: ``True``, ``False`` or ``None`` (not decided), and the evidence.
    """
    import sympy as sp

    why = _undecided(ctx, "lin")
    if why:
        return None, why
    P = printed_sympy()
    L, lam, y, ell = real_symbols("L", "lam", "y", "ell")
    det = ctx.form("lin")[0].det
    equal = _zero(P["D"] - det)
    ratio = sp.factor(sp.cancel(sp.together(P["D"] / det)))
    minus8 = _zero(ratio + (lam + 2) ** 8)
    vectors = _zero(_det_of_columns(P["h"]) - det)
    minus_p = _zero(det + P["p"] / (6 * (lam + 2) ** 18 * ell**4 * y**4))
    if equal:
        text = f"Exact (SymPy; {SYMBOLIC_METHOD}): printed D − model det cancels to 0."
    elif minus8:
        text = (f"Exact (SymPy; {SYMBOLIC_METHOD}): printed D / model det cancels to −(λ+2)⁸ exactly, for every "
                f"λ, y, L")
    else:
        text = f"Exact (SymPy; {SYMBOLIC_METHOD}): printed D / model det = {_sx(ratio)}"
    if not equal:
        text += ("; the model's det is −p/(6(λ+2)¹⁸ℓ⁴y⁴) exactly with the printed p" if minus_p else
                 "; the model's det is not −p/(6(λ+2)¹⁸ℓ⁴y⁴) with the printed p") + "."
    text += (" The determinant of the paper's own printed vectors (Berkowitz) equals the model's exactly."
             if vectors else " The determinant of the printed vectors differs from the model's (exactly).")
    return equal, text


def _p_factors() -> tuple[Any, Any, Any, Any]:
    """The stated factors of p: f1 = 3(λ+2)³z − L²(λ+1)³w, f2 = 6(3λ³+20λ²+38λ+22)z − L²(2λ+3)(λ+2)²w in
    the symbols z (for ℓ²y²) and w (for 2+ℓ)."""
    L, lam, z, w = real_symbols("L", "lam", "z", "w")
    f1 = 3 * (lam + 2) ** 3 * z - L**2 * (lam + 1) ** 3 * w
    f2 = 6 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22) * z - L**2 * (2 * lam + 3) * (lam + 2) ** 2 * w
    return f1, f2, z, w


def sym_p(ctx: Context) -> dict[str, Any]:
    """Exact facts about the printed p and the model's det[h1 … h5] (linearised law): the factorisation, one
    root in z = ℓ²y² per factor for every λ, where the two merge, the certified heights at λ = L = 1.

    Keys: ``text``; ``zeros_every_lam`` (True: p vanishes at some height for every λ > 0, proved; None:
    undecided); ``heights`` (the certified zeros at λ = L = 1, floats).

    Parameters
    ----------
    ctx : Context
        The run (its closed forms).

    Returns
    -------
    dict
        ``text``, ``zeros_every_lam``, ``heights``.
    """
    import sympy as sp

    why = _undecided(ctx, "lin")
    if why:
        return {"text": why, "zeros_every_lam": None, "heights": []}
    P = printed_sympy()
    L, lam, y, ell = real_symbols("L", "lam", "y", "ell")
    f1, f2, z, w = _p_factors()
    zw = {z: ell**2 * y**2, w: 2 + ell}
    factored = sp.expand(P["p"] - L**2 * lam**4 * (2 * lam + 3) * (f1 * f2).xreplace(zw)) == 0
    h4 = ctx.form("lin")[0].column(3)
    from_model = (_zero(h4[2] - lam * f1.xreplace(zw) / (ell**2 * y**2 * (lam + 2) ** 7))
                  and _zero(h4[1] - L * lam**2 * f2.xreplace(zw) / (12 * ell**2 * y**2 * (lam + 2) ** 7)))
    parts = [("Exact (SymPy): the printed p factors as p = L²λ⁴(2λ+3)·f₁·f₂, f₁ = 3(λ+2)³z − L²(λ+1)³(2+ℓ), "
              "f₂ = 6(3λ³+20λ²+38λ+22)z − L²(2λ+3)(λ+2)²(2+ℓ), z = ℓ²y² (p − L²λ⁴(2λ+3)f₁f₂ expands to 0)")
             if factored else
             ("Exact (SymPy): the printed p is NOT L²λ⁴(2λ+3)·(3(λ+2)³z − L²(λ+1)³(2+ℓ))·(6(3λ³+20λ²+38λ+22)z − "
              "L²(2λ+3)(λ+2)²(2+ℓ)), z = ℓ²y²")]
    parts.append(f"f₁ and f₂ are the numerators of the θ and y components of the model's h4 ({SYMBOLIC_METHOD}; "
                 "h4θ − λf₁/(ℓ²y²(λ+2)⁷) and h4y − Lλ²f₂/(12ℓ²y²(λ+2)⁷) cancel to 0), so det[h1 … h5] vanishes "
                 "exactly where h4θ or h4y does" if from_model else
                 "f₁, f₂ are NOT (both) the numerators of the θ and y components of the model's h4")
    # each factor is a·z − b·w with one root z/w = b/a = L²c(λ)
    cs = []
    for f in (f1, f2):
        root = sp.solve(f, z)
        cs.append(sp.cancel(root[0] / (L**2 * w)) if len(root) == 1 else None)
    positive = all(c is not None and c.free_symbols <= {lam} and _same_sign(c, [lam]) and c.subs(lam, 1) > 0
                   for c in cs)
    # z/(2+ℓ) as a function of y (dℓ/dy = 1/y): its derivative, > 0 for y, ℓ > 0
    g = ell**2 * y**2 / (2 + ell)
    growth = sp.factor(sp.diff(g, y) + sp.diff(g, ell) / y)
    increasing = _same_sign(growth, [y, ell]) and growth.subs({y: 1, ell: 1}) > 0
    zeros_every_lam = bool(factored and positive and increasing)
    if zeros_every_lam:
        parts.append(f"each factor has a single root, z/(2+ℓ) = L²c(λ) with c₁ = {_sx(sp.factor(cs[0]))}, c₂ = "
                     f"{_sx(sp.factor(cs[1]))}, "
                     "both > 0 for every λ > 0 (coefficients of one sign), and z/(2+ℓ) = ℓ²y²/(2+ℓ) increases "
                     f"strictly with y (derivative {_sx(growth)} for dℓ/dy = 1/y) from 0 at y = r/2 to ∞: for "
                     "EVERY λ > 0 and L > 0 the printed p, hence D, vanishes at one height per factor, so p > 0 "
                     "fails for every λ")
        diff_num = sp.fraction(sp.cancel(cs[0] - cs[1]))[0]
        merge = [r for r in sp.real_roots(sp.Poly(diff_num, lam)) if r > 0]
        if len(merge) == 1:
            parts.append(f"the two heights coincide only at λ ≈ {fmt_num(float(merge[0]), 6)} (the positive root of "
                         f"c₁ − c₂), where p ≥ 0 with a double zero")
        _, disc = sp.factor_list(sp.expand(p_coeff_B(lam) ** 2 - 8 * p_coeff_A(lam) * p_coeff_C(lam)))
        if len(disc) == 1 and disc[0][1] == 2 and (_zero(disc[0][0] - diff_num) or _zero(disc[0][0] + diff_num)):
            parts.append(f"B² − 8AC = ({_sx(disc[0][0])})² exactly: a perfect square, ≥ 0 for every λ, 0 for λ > 0 "
                         "only there")
    elif factored:
        parts.append("the sign of the roots of f₁, f₂ is not decided")
    locus, why = ctx.form("locus")
    heights: list[float] = []
    if locus is None:
        parts.append(f"the singular heights at λ = L = 1 were not computed ({why})")
    else:
        heights = locus.values
        sols = [sp.factor(s_) for s_ in locus.solutions]
        named = []  # the locus' solutions, each labelled by the factor whose root it is
        for s_ in sorted(sols, key=sp.default_sort_key):
            which = [f"f{'₁₂'[i]}" for i, c in enumerate(cs)
                     if c is not None and sp.expand(s_ - c.subs({lam: 1, L: 1}) * (2 + ell)) == 0]
            named.append(f"{_sx(s_)} ({which[0] if which else 'NOT a root of f₁, f₂'})")
        width = max((float(r.bracket[1] - r.bracket[0]) for r in locus.roots), default=0.0)
        parts.append("at λ = L = 1 (r = 0.01) closed_form_locus solves det[h1 … h5] = 0 for ℓ²y² symbolically: "
                     "ℓ²y² = " + " or ".join(named)
                     + f"; {len(heights)} root(s) in y ∈ [0.05, 5]: " + ", ".join(fmt_num(v, 8) for v in heights)
                     + (f", each certified by interval arithmetic (a strict sign change of the factor over an "
                        f"interval of width ≤ {width:.0e})".replace("-", "−") if locus.certified
                        else ", NOT all certified"))
    return {"text": "; ".join(parts) + ".", "zeros_every_lam": zeros_every_lam if factored else None,
            "heights": heights}


def sym_exact_det(ctx: Context) -> tuple[bool | None, str]:
    """The exact law's det[h1 … h5] at s⁰: the stated closed form, free of y and ℓ, nonzero for λ, L > 0.

    Parameters
    ----------
    ctx : Context
        The run (its closed forms).

    Returns
    -------
    tuple
        ``(verdict, text)``: ``True``, ``False`` or ``None`` (not decided), and the evidence.
    """
    why = _undecided(ctx, "exact")
    if why:
        return None, why
    L, lam, y, ell = real_symbols("L", "lam", "y", "ell")
    det = ctx.form("exact")[0].det
    stated = -3 * L**2 * lam**4 * (2 * lam + 3) * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22) / (lam + 2) ** 15
    is_stated = _zero(det - stated)
    no_y = not (det.free_symbols & {y, ell})
    nonzero = no_y and _same_sign(det, [L, lam])
    free, _ = ctx.form("free")
    as_free = free is not None and _zero(free.det - det)
    text = ("Exact law, symbolically (SymPy; " + SYMBOLIC_METHOD + "): det[h1 … h5] at (x, y, 0, 0, 0) = "
            + ("−3L²λ⁴(2λ+3)(3λ³+20λ²+38λ+22)/(λ+2)¹⁵" if is_stated else _sx(det))
            + (" for every height y (no y, no ℓ)" if no_y else " (it depends on the height)")
            + (", the same as without a wall" if as_free else "")
            + ("; its numerator and denominator have coefficients of one sign, so it is nonzero for every "
               "λ, L > 0: on the exact law h1 … h5 span at every aligned state, there are no singular heights"
               if nonzero else "; it is not shown to be nonzero for every λ, L > 0") + ".")
    return bool(nonzero), text


def sym_h3_unequal(ctx: Context) -> tuple[bool | None, str]:
    """h3 for symbolic lengths: printed − model cancels to 0 on the linearised, exact and free laws?

    Parameters
    ----------
    ctx : Context
        The run (its closed forms).

    Returns
    -------
    tuple
        ``(verdict, text)``: ``True``, ``False`` or ``None`` (not decided), and the evidence.
    """
    why = _undecided(ctx, "h3u:lin", "h3u:exact", "h3u:free")
    if why:
        return None, why
    printed = printed_sympy()["h3_unequal"]
    y, ell = real_symbols("y", "ell")
    res = {law: _zero(ctx.form(f"h3u:{law}")[0].column(0) - printed) for law in ("lin", "exact", "free")}
    no_y = all(not (ctx.form(f"h3u:{law}")[0].expr.free_symbols & {y, ell}) for law in res)
    if all(res.values()):
        return True, (f"Exact (SymPy; {SYMBOLIC_METHOD}): for symbolic L₋₁, L₀, L₁, printed − model cancels to 0 "
                      "in every component on the linearised, exact and free laws"
                      + ("; no y, no ℓ" if no_y else "") + ".")
    bad = [law for law, v in res.items() if not v]
    return False, (f"Exact (SymPy; {SYMBOLIC_METHOD}): printed − model does NOT cancel on the "
                   + ", ".join(LAW_NAMES[b] for b in bad) + ": the model's h3 is "
                   + "; ".join(_sx(list(ctx.form(f"h3u:{b}")[0].column(0))) for b in bad) + ".")


def sym_lambda_star(ctx: Context) -> tuple[bool | None, str]:
    """The positive critical points of the model's h3ₓ(λ): only the printed λ*?

    Parameters
    ----------
    ctx : Context
        The run (its closed forms).

    Returns
    -------
    tuple
        ``(verdict, text)``: ``True``, ``False`` or ``None`` (not decided), and the evidence.
    """
    import sympy as sp

    why = _undecided(ctx, "lin")
    if why:
        return None, why
    lam, = real_symbols("lam")
    h3x = ctx.form("lin")[0].expr[0, 2]
    num = sp.fraction(sp.factor(sp.diff(h3x, lam)))[0]
    crit = [r for r in sp.solve(num, lam) if r.is_real and r > 0]
    ok = len(crit) == 1 and sp.simplify(crit[0] - printed_sympy()["lambda_star"]) == 0
    return ok, (f"Exact (SymPy; {SYMBOLIC_METHOD}): the derivative of the model's h3ₓ(λ) has numerator "
                + _sx(num) + ", whose positive roots are " + (", ".join(_sx(c) for c in crit) or "none")
                + (" = the printed λ*" if ok else " (NOT only the printed λ*)") + ".")
