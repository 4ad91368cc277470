"""The claims of the section "Swimmer tilted with respect to the wall": the norm v and its expansion, its
maximum at θ0 = 0, no rotation, controllability at small tilts. :data:`CLAIMS` lists them in the paper's
order."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

import liecontrol as lc
from liecontrol import Claim

from . import figures as pf
from ._format import fmt_err, fmt_num, fmt_set, rel_dev, relwise_dev
from .context import Context
from .model import aligned_states, evaluate_words, length_params, system
from .printed import EXACT, LIN, R, corrected_v, ell_of, printed_v, printed_v_expansion
from .reference import ref_bracket

__all__ = ["CLAIMS", "h3x0"]

def _claim_v(ctx: Context) -> Claim:
    cases, h = ctx.tilted(LIN)
    lam, y, th = cases.T
    v_model = np.hypot(h[:, 0], h[:, 1])
    vp, vc = printed_v(lam, y, th), corrected_v(lam, y, th)
    ratio = vp / v_model
    e_corr = relwise_dev(v_model, vc)
    at0 = printed_v(np.array(ctx.g["tilt_lams"]), 2.0, 0.0)
    e_at0 = relwise_dev(at0, np.array(ctx.g["tilt_lams"]) * (2 * np.array(ctx.g["tilt_lams"]) + 3))
    e_exp = float(np.max(np.abs(vp - printed_v_expansion(lam, y, th)) / v_model))
    _, he = ctx.tilted(EXACT)
    v_exact = np.hypot(he[:, 0], he[:, 1])
    d_exact = relwise_dev(v_exact, v_model)
    sub = [c for c in cases if c[0] == 1.0][:3]
    e_ref = max(abs(np.hypot(*ref_bracket(LIN, np.array([0, c[1], c[2], 0, 0]), (1.0, c[0], 1.0))[:2])
                    / corrected_v(*c) - 1) for c in sub)
    k = _find(cases, (1.0, 2.0, 0.1))
    agrees = relwise_dev(v_model, vp) <= 1e-6
    evidence = (
        f"The norm of the model's first bracket `[h_m,h_p]` at the tilted straight states (0, y, θ0, 0, 0), "
        f"linearised law (the law of the section), for λ ∈ {fmt_set(ctx.g['tilt_lams'])}, y ∈ "
        f"{fmt_set(ctx.g['tilt_ys'])}, θ0 ∈ {fmt_set(ctx.g['tilts'])} ({len(cases)} states clear of the wall). The "
        f"printed v is off by a large factor: printed/model ∈ [{fmt_num(ratio.min(), 4)}, {fmt_num(ratio.max(), 4)}]. "
        f"Moving the factor (λ+2)⁴ to multiply the whole denominator, v = Lλ(L²(3λ+4)(2λ²+5λ+4)sin²θ0 − "
        f"12(2λ+3)ℓ²y²)/((λ+2)⁴(L²(λ+2)²sin²θ0 − 12ℓ²y²)), matches the model to {fmt_err(e_corr)}. Independent "
        f"checks: at θ0 = 0 the printed v is λ(2λ+3) (to {fmt_err(e_at0)}), contradicting the paper's own eq. "
        f"net_displ_x, Lλ(2λ+3)/(λ+2)⁴; the printed expansion (which agrees with the model, `v_tilted_expansion`) "
        f"is not an expansion of the printed v (they differ by up to {fmt_num(e_exp, 3)} times v); the norm of the "
        f"complex-step bracket of the NumPy reference fields equals the corrected v to {fmt_err(e_ref)}. Exact law: "
        f"its ‖h3‖ differs from the linearised law's by up to {fmt_err(d_exact)} relative at these tilts (the printed "
        f"v is neither).")
    return Claim("v_tilted", "the exact norm v of the displacement of a tilted straight swimmer after a small "
                 "stroke (section \"Swimmer tilted\")",
                 "v = Lλ(L²(3λ+4)(2λ²+5λ+4)sin²θ0 − 12(2λ+3)ℓ0²y0²)/(L²(λ+2)⁴sin²θ0(λ+2)² − 12ℓ0²y0²)",
                 f"{fmt_num(v_model[k], 5)} at λ = 1, y = 2, θ0 = 0.1 (printed v: {fmt_num(vp[k], 4)})"
                 if k is not None else fmt_num(v_model[0], 5), bool(agrees), evidence)


def _find(cases: np.ndarray, c: tuple) -> int | None:
    idx = np.flatnonzero(np.all(np.isclose(cases, np.array(c)), axis=1))
    return int(idx[0]) if idx.size else None


def _claim_v_expansion(ctx: Context) -> Claim:
    rs = np.array([1e-2, 1e-4, 1e-6, 1e-9, 1e-12])  # r → 0 at fixed y: ℓ = log(2y/r) → ∞, 1/ℓ² → 0
    slopes, slopes_exact, slopes_closed, ratios, at_ref = [], [], [], [], None
    lin, exact = system(LIN), system(EXACT)
    n = 0
    for lam in ctx.g["tilt_lams"]:
        for y in ctx.g["tilt_ys"]:
            for th in (0.1, 0.4):
                if y - (lam / 2 + 1) * abs(np.sin(th)) <= 5 * R:
                    continue
                pts = aligned_states(np.full(rs.size, y))
                pts[:, 2] = th
                prm = {**length_params(np.full(rs.size, lam)), "r": rs}
                v = np.linalg.norm(evaluate_words(lin, ["[h_m,h_p]"], pts, prm)[0][:, :2], axis=1)
                ve = np.linalg.norm(evaluate_words(exact, ["[h_m,h_p]"], pts, prm)[0][:, :2], axis=1)
                ell = ell_of(y, rs)
                expansion = printed_v_expansion(lam, y, th, r=rs)
                rest = np.abs(v - expansion)
                slopes.append(pf.fitted_order(ell, rest))
                slopes_closed.append(pf.fitted_order(ell, np.abs(corrected_v(lam, y, th, r=rs) - expansion)))
                slopes_exact.append(pf.fitted_order(ell, np.abs(ve - expansion)))
                # the rest against the 1/ℓ² term the expansion keeps
                ratios.append(float(np.max(rest / np.abs(expansion - h3x0(lam)))))
                n += 1
                if lam == 1.0 and y == 2.0 and th == 0.4:
                    at_ref = slopes[-1]
    worst = max(slopes)
    agrees = worst < -3.5
    evidence = (
        f"The rest v_model − v_expansion, v_model the norm of the model's `[h_m,h_p]` at (0, y, θ0, 0, 0) on the "
        f"linearised law (the law of the section), with 1/ℓ² → 0 by letting the thickness r → 0 at fixed y "
        f"(r ∈ {fmt_set(rs, 1)}), for λ ∈ {fmt_set(ctx.g['tilt_lams'])}, y ∈ {fmt_set(ctx.g['tilt_ys'])}, θ0 ∈ "
        f"{{0.1, 0.4}} ({n} curves): fitted order of |rest| in ℓ between {fmt_num(min(slopes), 3)} and {fmt_num(worst, 3)}, "
        f"i.e. O(ℓ⁻⁴) = o(1/ℓ²) as printed; the rest is at most {fmt_num(max(ratios), 2)} of the 1/ℓ² term the "
        f"expansion keeps. Independent check: the printed expansion is the paper's own derivation, and the "
        f"corrected closed form of v (`v_tilted`) minus the expansion has the same order "
        f"({fmt_num(min(slopes_closed), 3)} to {fmt_num(max(slopes_closed), 3)}). Exact law: fitted "
        f"orders {fmt_num(min(slopes_exact), 3)} to {fmt_num(max(slopes_exact), 3)} — on the exact law the 1/ℓ² "
        f"coefficient is different, the expansion belongs to the linearised law.")
    return Claim("v_tilted_expansion", "v = λ(3L(2λ+3)y0² − L³sin²θ0(λ+1)³/ℓ0²)/(3(λ+2)⁴y0²) + o(1/ℓ0²) "
                 "(section \"Swimmer tilted\")", "v = λ(3L(2λ+3)y0² − L³sin²θ0(λ+1)³/ℓ0²)/(3(λ+2)⁴y0²) + o(1/ℓ0²)",
                 f"rest O(ℓ⁻⁴): fitted order {fmt_num(at_ref, 3)} at λ = 1, y = 2, θ0 = 0.4", bool(agrees),
                 evidence)


def h3x0(lam, L: float = 1.0):
    """The printed h3ₓ at θ0 = 0 (eq. net_displ_x), ``Lλ(2λ+3)/(λ+2)⁴``.

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.
    L : float, optional
        The outer link length.

    Returns
    -------
    float or numpy.ndarray
    """
    return pf.h3_closed_form(lam, L)


def _norm_h3(law: str, lam: float, y: float, ths: np.ndarray) -> np.ndarray:
    pts = aligned_states(np.full(ths.size, y))
    pts[:, 2] = ths
    return np.linalg.norm(evaluate_words(system(law), ["[h_m,h_p]"], pts, length_params(np.full(ths.size, lam)))[0][:, :2],
                          axis=1)


def _claim_v_max(ctx: Context) -> Claim:
    ths = np.linspace(-0.5, 0.5, 41)
    gaps: dict[str, list[tuple[float, float, float]]] = {LIN: [], EXACT: []}
    for law in (LIN, EXACT):
        for lam in ctx.g["tilt_lams"]:
            for y in ctx.g["tilt_ys"]:
                ok = y - (lam / 2 + 1) * np.abs(np.sin(ths)) > 5 * R
                v = _norm_h3(law, lam, y, ths[ok])
                i0 = int(np.argmin(np.abs(ths[ok])))
                gaps[law].append((lam, y, float(v[i0] - np.delete(v, i0).max())))
    lin_ok = all(gap > 0 for *_, gap in gaps[LIN])
    exact_bad = sorted({lam for lam, _, gap in gaps[EXACT] if gap <= 0})
    # exact law: the λ above which ‖h3‖ grows with a small tilt (curvature at θ0 = 0 changes sign), at y = 2
    curv = lambda lam, y=2.0: float(np.diff(_norm_h3(EXACT, lam, y, np.array([0.0, 0.05])))[0])  # noqa: E731
    threshold = {y: brentq(curv, 0.3, 3.0, args=(y,), xtol=1e-6) if curv(0.3, y) * curv(3.0, y) < 0 else None
                 for y in ctx.g["tilt_ys"]}
    rb = [np.hypot(*ref_bracket(EXACT, np.array([0, 2.0, th, 0, 0]), (1.0, 2.0, 1.0))[:2]) for th in (0.0, 0.3)]
    agrees = lin_ok
    thr = ", ".join(f"{fmt_num(t, 4)} (y = {fmt_num(y)})" for y, t in threshold.items() if t is not None)
    evidence = (
        f"‖[h_m,h_p]‖ at (0, y, θ0, 0, 0) on 41 tilts θ0 ∈ [−0.5, 0.5] (those clear of the wall), λ ∈ "
        f"{fmt_set(ctx.g['tilt_lams'])}, y ∈ {fmt_set(ctx.g['tilt_ys'])}. Linearised law (the law of the section and "
        f"of its expansion): the maximum is at θ0 = 0 on "
        f"{'every' if lin_ok else 'not every'} curve (smallest margin {fmt_num(min(g for *_, g in gaps[LIN]), 2)}), as "
        f"the printed expansion says (its θ0 term −L³sin²θ0(λ+1)³/ℓ² is ≤ 0). Exact law: "
        + (f"not so — for λ ∈ {fmt_set(exact_bad)} the norm grows with |θ0| (maximum at the largest tilt); its "
           f"curvature at θ0 = 0 changes sign at λ ≈ {thr} (root finding on the model). Independent check: the "
           f"NumPy reference on the exact law gives ‖h3‖ = {fmt_num(rb[0], 7)} at θ0 = 0 and {fmt_num(rb[1], 7)} at "
           f"θ0 = 0.3 for λ = 2, y = 2. The claim holds for the linearised theory it is derived from; on the "
           f"exact law it holds only for λ below that threshold." if exact_bad else
           "the maximum is at θ0 = 0 on every curve too."))
    model = ("maximum at θ0 = 0 on the linearised law; on the exact law only for λ ≲ "
             f"{fmt_num(threshold.get(2.0) or np.nan, 3)} (y = 2)" if exact_bad else "maximum at θ0 = 0 on both laws")
    return Claim("v_max_parallel", "at leading order the norm of the displacement is maximal when the swimmer is "
                 "parallel to the wall (section \"Swimmer tilted\")", "maximum at θ0 = 0 (at leading order)",
                 model, bool(agrees), evidence)


def _claim_no_rotation(ctx: Context) -> Claim:
    res = {}
    for law in (LIN, EXACT):
        cases, h = ctx.tilted(law)
        th = cases[:, 2]
        v = np.hypot(h[:, 0], h[:, 1])
        target = v[:, None] * np.column_stack([np.cos(th), np.sin(th), 0 * th, 0 * th, 0 * th])
        res[law] = float(np.max(np.abs(h - target).max(axis=1) / v))
    cases, h = ctx.tilted(LIN)
    sub = [i for i, c in enumerate(cases) if c[0] == 1.0][:3]
    e_ref = 0.0
    for law in (LIN, EXACT):
        cases_l, h_l = ctx.tilted(law)
        for i in sub:
            lam, y, th = cases_l[i]
            rb = ref_bracket(law, np.array([0, y, th, 0, 0]), (1.0, lam, 1.0))
            e_ref = max(e_ref, rel_dev(h_l[i], rb))
    n3 = pf.key_numbers(ctx.figures())["fig3"]
    agrees = max(res.values()) <= 1e-12
    evidence = (
        f"The model's `[h_m,h_p]` at the tilted straight states (0, y, θ0, 0, 0) for λ ∈ {fmt_set(ctx.g['tilt_lams'])}, "
        f"y ∈ {fmt_set(ctx.g['tilt_ys'])}, θ0 ∈ {fmt_set(ctx.g['tilts'])} ({len(cases)} states): max |h3 − v(cos θ0, "
        f"sin θ0, 0, 0, 0)|/v: {fmt_err(res[LIN])} on the linearised law (the law of the section) and "
        f"{fmt_err(res[EXACT])} on the exact law — a translation along the swimmer's axis e⁽⁰⁾, no rotation, on both. "
        f"Independent check: the complex-step bracket of the NumPy reference fields agrees to {fmt_err(e_ref)} on "
        f"{len(sub)} states per law. Numerics (exact law, Fig. 3 data): at ξ = {fmt_num(n3['xi_small'])}, |Δθ| ≤ "
        f"{fmt_num(n3['max_abs_dtheta_small'], 2)} on all tilts against {fmt_num(n3['max_abs_dtheta_large'], 2)} at ξ = "
        f"{fmt_num(n3['xi_large'])}: the rotation is a finite-ξ effect.")
    return Claim("no_rotation_tilted", "a tilted straight swimmer translates along its axis and does not rotate "
                 "(section \"Swimmer tilted\")", "h̄ = [h⁽⁻¹⁾, h⁽¹⁾](s^θ0) = (v cos θ0, v sin θ0, 0, 0, 0)",
                 "h3 = v(cos θ0, sin θ0, 0, 0, 0) to rounding on both laws", bool(agrees), evidence)


def _claim_tilted_controllable(ctx: Context) -> Claim:
    counts = {}
    for law in (LIN, EXACT):
        n, bad, steps = 0, 0, set()
        for lam, y, th in ctx.tilt_cases():
            if abs(th) > 0.3:
                continue
            rep = lc.rank_test(system(law), [0.0, y, th, 0.0, 0.0],
                               params={k: float(v[0]) for k, v in length_params(lam).items()}, max_depth=4)
            n += 1
            bad += not rep.bracket_generating
            steps.add(rep.step)
        counts[law] = (n, bad, steps)
    n, bad, steps = counts[LIN]
    ne, bade, stepse = counts[EXACT]
    evidence = (
        f"Rank test (depth raised up to 4) at the tilted straight states (0, y, θ0, 0, 0) with |θ0| ≤ 0.3, λ ∈ "
        f"{fmt_set(ctx.g['tilt_lams'])}, y ∈ {fmt_set(ctx.g['tilt_ys'])} ({n} states). Linearised law (the law of the "
        f"remark): {n - bad} bracket-generating, degree of nonholonomy "
        f"{', '.join(str(s) for s in sorted(steps, key=str))}. Exact law: {ne - bade} of {ne}, degree "
        f"{', '.join(str(s) for s in sorted(stepse, key=str))}. (The remark's continuity argument needs D ≠ 0 at "
        f"θ0 = 0, which fails at the two roots of p per λ; there the depth-4 brackets take over, see `theorem`.)")
    return Claim("tilted_controllable", "for small |θ0| the system stays controllable at the tilted configuration "
                 "(Remark after the tilted section)", "locally controllable for |θ0| small",
                 "bracket-generating at every tested tilt" if bad == 0 else
                 f"{bad} tested tilts not bracket-generating", bool(bad == 0 and n > 0), evidence)


CLAIMS = [
    ("v_tilted", _claim_v),
    ("v_tilted_expansion", _claim_v_expansion),
    ("v_max_parallel", _claim_v_max),
    ("no_rotation_tilted", _claim_no_rotation),
    ("tilted_controllable", _claim_tilted_controllable),
]
"""``(id, builder)`` of the section's claims, in the paper's order."""
