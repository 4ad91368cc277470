"""The claims of the section "Controllability": h1 … h5, det M, δₜ, D, p > 0, Theorem 1, h3 for unequal
links, λ*. Each builder takes the run's :class:`~.context.Context` and returns a :class:`liecontrol.Claim`;
:data:`CLAIMS` lists them in the paper's order."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq, minimize_scalar

import liecontrol as lc
from liecontrol import Claim

from . import figures as pf
from ._format import fmt_err, fmt_num, fmt_set, fmt_vec, rel_dev, relwise_dev
from .context import SCAN_HEIGHTS, Context
from .exact import sym_D, sym_detM, sym_exact_det, sym_field, sym_h3_unequal, sym_h45, sym_lambda_star, sym_p
from .model import aligned_states, evaluate_words, length_params, model_M, system
from .printed import (EXACT, LIN, R, REF, WORDS, corrected_D, p_coeff_A, p_coeff_B, p_coeff_C, printed_D,
                      printed_delta, printed_det_M, printed_h3_unequal)
from .reference import ref_bracket, ref_resistance

__all__ = ["TOL", "CLAIMS"]

TOL = 1e-9  # relative agreement required of a closed form


def _claim_h12(ctx: Context, k: int) -> Claim:
    name = f"h{k + 1}"
    model_lin = ctx.aligned_words(LIN)[k]
    model_exact = ctx.aligned_words(EXACT)[k]
    printed = ctx.printed_aligned()[k]
    e_lin = rel_dev(model_lin, printed)
    e_exact = rel_dev(model_exact, printed)
    ref, sub = ctx.reference_aligned(LIN)
    e_ref = rel_dev(model_lin[:, :][_index(ctx, sub)], ref[k])
    ref_e, _ = ctx.reference_aligned(EXACT)
    e_ref_exact = rel_dev(model_exact[_index(ctx, sub)], ref_e[k])
    y_dep = max(rel_dev(model_lin[i], model_lin[j]) for i, j in _same_lam_pairs(ctx))
    at_ref = model_lin[_ref_index(ctx)]
    exact_ok, exact_text = sym_field(ctx, k)
    agrees = max(e_lin, e_exact) <= TOL and exact_ok is not False
    field_name = ("h_m", "h_p")[k]
    paper = ("h1 = h⁽⁻¹⁾(s⁰) = (0, L/(2λ+4), −(3λ+4)/(λ+2)³, 1, 0)" if k == 0
             else "h2 = h⁽¹⁾(s⁰) = (0, −L/(2λ+4), −(3λ+4)/(λ+2)³, 0, 1)")
    evidence = (
        f"The model's field `{field_name}` evaluated at the aligned configuration s⁰ = (x, y, 0, 0, 0) on "
        f"{ctx.describe_aligned()}. Linearised law (eq. 136, the law of the theorem): max relative deviation from "
        f"the printed vector {fmt_err(e_lin)}. Exact law: {fmt_err(e_exact)} (at s⁰ every point is at distance y, so "
        f"both laws give the same fields). The vector does not depend on y: max relative change between heights "
        f"at equal λ, L is {fmt_err(y_dep)}. Independent check: the printed force and torque densities integrated "
        f"in NumPy (48-node Gauss–Legendre, no CasADi/AD) give the same field to {fmt_err(e_ref)} (linearised law) "
        f"and {fmt_err(e_ref_exact)} (exact law) on {len(sub)} of the states. {exact_text}")
    return Claim(name, f"the control field {name} at the aligned configuration (proof of Theorem 1)", paper,
                 f"{fmt_vec(at_ref)} at λ = 1, y = 2, L = 1", agrees, evidence)


def _index(ctx: Context, sub: np.ndarray) -> np.ndarray:
    return np.array([int(np.flatnonzero(np.all(np.isclose(ctx.cases, c), axis=1))[0]) for c in sub])


def _ref_index(ctx: Context) -> int:
    c = np.array([REF["L"], REF["lam"], REF["y"]])
    return int(np.flatnonzero(np.all(np.isclose(ctx.cases, c), axis=1))[0])


def _same_lam_pairs(ctx: Context) -> list[tuple[int, int]]:
    pairs = []
    for i, a in enumerate(ctx.cases):
        for j, b in enumerate(ctx.cases):
            if j > i and a[0] == b[0] and a[1] == b[1]:
                pairs.append((i, j))
    return pairs


def _claim_h3(ctx: Context) -> Claim:
    model_lin, model_exact = ctx.aligned_words(LIN)[2], ctx.aligned_words(EXACT)[2]
    printed = ctx.printed_aligned()[2]
    e_lin, e_exact = rel_dev(model_lin, printed), rel_dev(model_exact, printed)
    other = max(float(np.abs(model_lin[:, 1:]).max() / np.abs(model_lin[:, 0]).max()),
                float(np.abs(model_exact[:, 1:]).max() / np.abs(model_exact[:, 0]).max()))
    y_dep = max(rel_dev(model_lin[i], model_lin[j]) for i, j in _same_lam_pairs(ctx))
    ref, sub = ctx.reference_aligned(LIN)
    e_ref = rel_dev(model_lin[_index(ctx, sub)], ref[2])
    ref_e, _ = ctx.reference_aligned(EXACT)
    e_ref_e = rel_dev(model_exact[_index(ctx, sub)], ref_e[2])
    exact_ok, exact_text = sym_field(ctx, 2)
    agrees = max(e_lin, e_exact) <= TOL and other <= 1e-12 and exact_ok is not False
    evidence = (
        f"The model's bracket `[h_m,h_p]` (automatic differentiation) at s⁰ on {ctx.describe_aligned()}. "
        f"Linearised law: max relative deviation from the printed vector {fmt_err(e_lin)}; exact law {fmt_err(e_exact)}. "
        f"The y and θ components relative to the x component: {fmt_err(other)} (a displacement parallel to the "
        f"wall); max relative change with the height at equal λ, L: {fmt_err(y_dep)} (independent of the distance "
        f"from the wall, as Remark 1 says). Independent check: the bracket of the NumPy reference fields by "
        f"complex-step differentiation agrees to {fmt_err(e_ref)} (linearised) and {fmt_err(e_ref_e)} (exact) on "
        f"{len(sub)} states. {exact_text}")
    at_ref = model_lin[_ref_index(ctx)]
    return Claim("h3", "h3 = [h⁽⁻¹⁾, h⁽¹⁾](s⁰) is a displacement parallel to the wall, independent of y (eq. "
                 "net_displ_x)", "h3 = (Lλ(2λ+3)/(λ+2)⁴, 0, 0, 0, 0)", f"{fmt_vec(at_ref, 6)} at λ = 1, y = 2, L = 1 "
                 f"(5/81 = {fmt_num(5 / 81, 6)})", agrees, evidence)


def _claim_h45(ctx: Context, k: int) -> Claim:
    name = f"h{k + 1}"
    model_lin, model_exact = ctx.aligned_words(LIN)[k], ctx.aligned_words(EXACT)[k]
    printed = ctx.printed_aligned()[k]
    e_lin = rel_dev(model_lin, printed)
    e_exact = max(rel_dev(model_exact[i], printed[i]) for i in range(len(ctx.cases)))
    e_exact_min = min(rel_dev(model_exact[i], printed[i]) for i in range(len(ctx.cases)))
    ref, sub = ctx.reference_aligned(LIN)
    e_ref = rel_dev(model_lin[_index(ctx, sub)], ref[k])
    ref_e, _ = ctx.reference_aligned(EXACT)
    e_ref_e = rel_dev(model_exact[_index(ctx, sub)], ref_e[k])
    exact_ok, exact_text = sym_h45(ctx, k)
    agrees = e_lin <= TOL and exact_ok is not False
    word = WORDS[k]
    paper = ("h4 = [h⁽¹⁾,[h⁽⁻¹⁾,h⁽¹⁾]](s⁰) = (−L²λ(4λ⁴+7λ³−18λ²−52λ−34)/(6(λ+2)⁷ℓy), "
             "Lλ²(ℓ²y²(18λ³+120λ²+228λ+132) − L²(2λ+3)(λ+2)²(2+ℓ))/(12ℓ²y²(λ+2)⁷), "
             "λ(3ℓ²y²(λ+2)³ − L²(λ+1)³(2+ℓ))/(ℓ²y²(λ+2)⁷), 0, 0)" if k == 3 else
             "h5 = [h⁽⁻¹⁾,[h⁽⁻¹⁾,h⁽¹⁾]](s⁰) = h4 with its x and θ components negated")
    evidence = (
        f"The model's depth-3 bracket `{word}` at s⁰ on {ctx.describe_aligned()}, linearised law (the law the "
        f"proof uses): max relative deviation from the printed vector {fmt_err(e_lin)}. Independent check: the "
        f"bracket of the NumPy reference fields (complex-step Jacobians, then a fourth-order central difference "
        f"of step 1e-3) agrees to {fmt_err(e_ref)} on {len(sub)} states. On the exact law the depth-3 brackets "
        f"differ from the printed (linearised) ones — the linearisation drops the C'' terms — by "
        f"{fmt_err(e_exact_min)} to {fmt_err(e_exact)} relative (the exact law's reference bracket agrees with the "
        f"exact model to {fmt_err(e_ref_e)}); the printed formula is a statement about the linearised law only. "
        f"{exact_text}")
    at_ref = model_lin[_ref_index(ctx)]
    return Claim(name, f"the depth-3 bracket {name} at the aligned configuration (proof of Theorem 1)", paper,
                 f"{fmt_vec(at_ref)} at λ = 1, y = 2, L = 1 (ℓ = log 400)", agrees, evidence)


def _claim_detM(ctx: Context) -> Claim:
    g = ctx.g
    errs_lin, errs_exact, errs_ref = [], [], []
    length_sets = [(L, lam * L, L) for L in g["Ls"] for lam in g["lams"]] + list(g["lengths"])
    for lengths in length_sets:
        for y in g["ys"]:
            for mu in g["mus"]:
                q = [0.0, y, 0.0, 0.0, 0.0]
                printed = printed_det_M(lengths, y, mu=mu)
                errs_lin.append(abs(np.linalg.det(model_M(LIN, q, lengths, mu=mu)) / printed - 1))
                errs_exact.append(abs(np.linalg.det(model_M(EXACT, q, lengths, mu=mu)) / printed - 1))
    for lengths in length_sets[:4]:
        q = np.array([0.0, 2.0, 0.0, 0.0, 0.0])
        errs_ref.append(abs(np.linalg.det(ref_resistance(LIN, q, lengths)[:, :3])
                            / np.linalg.det(model_M(LIN, q, lengths)) - 1))
    n = len(errs_lin)
    e_lin, e_exact, e_ref = max(errs_lin), max(errs_exact), max(errs_ref)
    at_ref = np.linalg.det(model_M(LIN, [0, REF["y"], 0, 0, 0], (1.0, 1.0, 1.0)))
    exact_ok, exact_text = sym_detM(ctx)
    evidence = (
        f"det of the model's grand resistance matrix M (the 3×3 block of the integrated densities) at "
        f"(x, y, 0, 0, 0) for {n} cases: lengths (L, λL, L) with λ ∈ {fmt_set(g['lams'])}, L ∈ {fmt_set(g['Ls'])} "
        f"and the unequal triples {', '.join(fmt_vec(t, 3) for t in g['lengths'])}; y ∈ {fmt_set(g['ys'])}; "
        f"μ ∈ {fmt_set(g['mus'])}. Linearised law: max relative deviation from the printed value {fmt_err(e_lin)}; "
        f"exact law {fmt_err(e_exact)} (the same M at this configuration). Independent check: M from the NumPy "
        f"reference quadrature of the printed densities, det agrees with the model's to {fmt_err(e_ref)}. "
        f"{exact_text}")
    return Claim("detM", "det M at the flat horizontal configuration (after eq. motion_GRM)",
                 "det M = 8π³μ³(L₋₁+L₀+L₁)⁵/(3ℓ³)",
                 f"{fmt_num(at_ref, 6)} at L = λ = 1, y = 2, μ = 1 (printed formula: "
                 f"{fmt_num(printed_det_M((1, 1, 1), REF['y']), 6)})",
                 bool(max(e_lin, e_exact) <= TOL and exact_ok is not False), evidence)


def _claim_D(ctx: Context) -> Claim:
    H = ctx.aligned_words(LIN)  # (5, N, 5)
    det_model = np.linalg.det(np.moveaxis(H, 0, 1))
    det_printed_vectors = np.linalg.det(np.moveaxis(ctx.printed_aligned(), 0, 1))
    L, lam, y = ctx.cases.T
    D_printed = printed_D(lam, y, L)
    D_corr = corrected_D(lam, y, L)
    ratio = D_printed / det_model
    e_ratio = relwise_dev(ratio, -((lam + 2) ** 8))
    e_vectors = relwise_dev(det_model, det_printed_vectors)
    e_corr = relwise_dev(det_model, D_corr)
    e_printed = relwise_dev(det_model, D_printed)
    det_exact = np.linalg.det(np.moveaxis(ctx.aligned_words(EXACT), 0, 1))
    i = _ref_index(ctx)
    exact_ok, exact_text = sym_D(ctx)
    agrees = e_printed <= 1e-6 and exact_ok is not False
    evidence = (
        f"det[h1 | h2 | h3 | h4 | h5] of the model's brackets at s⁰, linearised law, on {ctx.describe_aligned()}. "
        f"The printed D(λ) differs from it: printed/model = −(λ+2)⁸ to {fmt_err(e_ratio)} relative on every state "
        f"(−6561 at λ = 1), and model = −p/(6(λ+2)¹⁸ℓ⁴y⁴) to {fmt_err(e_corr)}. Independent check: the "
        f"determinant of the paper's own printed vectors h1 … h5 equals the model's to {fmt_err(e_vectors)}, so the "
        f"printed vectors are right and the printed D does not follow from them; the polynomial p itself is "
        f"consistent (it is the numerator of the correct determinant). The sign is wrong as well: for p > 0 the "
        f"determinant is negative. Exact law: det[h1 … h5] = {fmt_num(det_exact[i], 5)} at λ = 1, y = 2 (its depth-3 "
        f"brackets differ), relative spread over the heights at λ = 1: "
        f"{fmt_err(_spread(det_exact, ctx, 1.0))} — essentially independent of y (exactly so: see `theorem`). "
        f"{exact_text}")
    return Claim("D", "the determinant of h1 … h5 at the aligned configuration (proof of Theorem 1)",
                 "D(λ) = p(λ, y)/(6(λ+2)¹⁰ℓ⁴y⁴) with the printed p(λ, y)",
                 f"det = −p/(6(λ+2)¹⁸ℓ⁴y⁴): {fmt_num(det_model[i], 5)} at λ = 1, y = 2, L = 1 (printed D: "
                 f"{fmt_num(D_printed[i], 5)})", bool(agrees), evidence)


def _spread(values: np.ndarray, ctx: Context, lam: float) -> float:
    sel = (ctx.cases[:, 1] == lam) & (ctx.cases[:, 0] == 1.0)
    v = values[sel]
    return float((v.max() - v.min()) / np.abs(v).max())


def _det_roots(lam: float, L: float = 1.0) -> list[float]:
    """Heights where det[h1 … h5] of the linearised model at s⁰ changes sign (scan + root finding)."""
    lin = system(LIN)
    scan = SCAN_HEIGHTS
    det = np.linalg.det(np.moveaxis(evaluate_words(lin, WORDS, aligned_states(scan), length_params(np.full(scan.size, lam), L)), 0, 1))
    p1 = {k: float(v[0]) for k, v in length_params(lam, L).items()}

    def f(y):
        return float(np.linalg.det(lin.evaluate(list(WORDS), [0.0, y, 0.0, 0.0, 0.0], p1)))

    idx = np.flatnonzero(np.sign(det[:-1]) * np.sign(det[1:]) < 0)
    return [brentq(f, scan[i], scan[i + 1], xtol=1e-15, rtol=1e-15, maxiter=200) for i in idx]


def _claim_p_positive(ctx: Context) -> Claim:
    band = ctx.band()
    dense = np.linspace(0.01, 100.0, 100000)
    disc = p_coeff_B(dense) ** 2 - 8 * p_coeff_A(dense) * p_coeff_C(dense)
    rows, root_err = [], 0.0
    all_two = True
    for lam, b in band.items():
        if len(b["roots"]) != 2:
            all_two = False
            rows.append(f"λ = {fmt_num(lam, 3)}: {len(b['roots'])} sign changes")
            continue
        y1, y2 = b["roots"]
        rows.append(f"λ = {fmt_num(lam, 3)}: y ∈ ({fmt_num(y1, 5)}, {fmt_num(y2, 5)}) (y/r ∈ ({fmt_num(y1 / R, 4)}, {fmt_num(y2 / R, 4)}))")
        if len(b["printed_roots"]) == 2:
            root_err = max(root_err, max(abs(a - c) for a, c in zip(b["roots"], b["printed_roots"])))
        else:
            root_err = np.inf
    b1 = band.get(1.0)
    model_text = (f"p < 0 for {fmt_num(b1['roots'][0], 5)} < y < {fmt_num(b1['roots'][1], 5)} at λ = 1 (y/r ≈ "
                  f"{fmt_num(b1['roots'][0] / R, 3)}–{fmt_num(b1['roots'][1] / R, 3)}); "
                  + ("such a band for every λ tested" if all_two else "not for every λ tested")
                  if b1 and len(b1["roots"]) == 2 else "no band at λ = 1")
    exact = sym_p(ctx)  # exact: p has a zero for every λ > 0 (or undecided)
    agrees = not any(len(b["roots"]) for b in band.values()) and disc.min() < 0 and exact["zeros_every_lam"] is not True
    lo = min(min(b["roots"]) for b in band.values() if b["roots"]) if any(b["roots"] for b in band.values()) else np.nan
    hi = max(max(b["roots"]) for b in band.values() if b["roots"]) if any(b["roots"] for b in band.values()) else np.nan
    roots_L2 = _det_roots(1.0, L=2.0)
    n_exact = sum(b["exact_sign_changes"] for b in band.values())
    spread = max(b["exact_det_spread"] for b in band.values())
    exact_text = (
        "Exact law, every fourth height of the same scan: the determinant "
        + ("has no sign change" if n_exact == 0 else f"changes sign {n_exact} times")
        + f" (its relative spread over all heights is ≤ {fmt_err(spread)} per λ)"
        + (", so the band is an artefact of the linearisation (eq. 136)." if n_exact == 0 else "."))
    band_L2 = (f"L = 2, λ = 1: y/r ∈ ({fmt_num(roots_L2[0] / R, 4)}, {fmt_num(roots_L2[1] / R, 4)})" if len(roots_L2) == 2
               else f"L = 2, λ = 1: {len(roots_L2)} sign changes")
    evidence = (
        "p is quadratic in z = ℓ²y²: p ∝ 18C z² − 3B L²(2+ℓ) z + A L⁴(2+ℓ)² with the printed polynomials A, B, C "
        "in λ, so it has two positive roots in z/(2+ℓ) whenever B² > 8AC; "
        + (f"B² − 8AC > 0 at every λ of a dense grid on [0.01, 100] (min {fmt_num(disc.min(), 3)}; "
           f"{fmt_num(p_coeff_B(1.0) ** 2, 7)} against {fmt_num(8 * p_coeff_A(1.0) * p_coeff_C(1.0), 7)} at λ = 1), and z/(2+ℓ) grows with y "
           f"from 0 (y → r/2) to ∞, so p changes sign twice in y for every such λ. "
           if disc.min() > 0 else f"B² − 8AC ≤ 0 somewhere on [0.01, 100] (min {fmt_num(disc.min(), 3)}). ")
        + f"On the model (linearised law, L = 1, r = {fmt_num(R)}), det[h1 … h5] at s⁰ was scanned on "
        f"{b1['scan'][2] if b1 else 0} log-spaced heights in [{fmt_num(b1['scan'][0] if b1 else 0, 3)}, "
        f"{fmt_num(b1['scan'][1] if b1 else 0, 3)}] and its sign changes refined by root finding: " + "; ".join(rows) + ". "
        f"Independent check: these roots of the model's determinant equal the roots of the printed p to "
        f"{fmt_err(root_err)} (absolute, in y). Between the roots p < 0; at the roots the depth-3 brackets do not "
        f"span (see `theorem`). The paper's reason — y ≫ r makes ℓ > 0 and the quartic term dominates — does not "
        f"hold: ℓ > 0 only needs y > r/2, and the band lies at y/r ∈ [{fmt_num(lo / R, 3)}, {fmt_num(hi / R, 3)}] over the λ "
        f"tested for L = 1 and moves with L ({band_L2}), inside the regime where the log law is used. " + exact_text
        + " " + exact["text"] + _heights_vs_scan(exact["heights"], b1))
    return Claim("p_positive", "p(λ, y) > 0 for y ≫ r, since it is dominated by the term quartic in ℓ (proof of "
                 "Theorem 1)", "p(λ, y) > 0 (hence D ≠ 0 and h1 … h5 span)", model_text, bool(agrees), evidence)


def _heights_vs_scan(heights: list[float], b1: dict | None) -> str:
    """The certified zeros (closed form) against those found numerically on the model, λ = 1."""
    if not heights or not b1 or len(b1["roots"]) != len(heights):
        return ""
    return (f" They equal the zeros found by the numeric scan of the model above to "
            f"{fmt_err(max(abs(a - c) for a, c in zip(heights, b1['roots'])))} (absolute, in y).")


def _claim_theorem(ctx: Context) -> Claim:
    g = ctx.g
    lin, exact = system(LIN), system(EXACT)
    n_points, failures, steps = 0, [], {}
    near, exact_grid, skipped = [], [], 0
    for lam in g["lams"]:
        p1 = {k: float(v[0]) for k, v in length_params(lam).items()}
        for y in g["ys"]:
            for q in ([0.0, y, 0.0, 0.0, 0.0], [0.0, y, 0.05, 0.04, -0.03]):
                try:
                    rep = lc.rank_test(lin, q, params=p1, max_depth=4)
                except lc.ValidityError:  # a long swimmer tilted this close to the wall reaches through it
                    skipped += 1
                    continue
                n_points += 1
                steps[rep.step] = steps.get(rep.step, 0) + 1
                if not rep.bracket_generating:
                    failures.append((lam, y, q[2]))
                if q[2] != 0:
                    near.append(rep.bracket_generating)
                exact_grid.append(lc.rank_test(exact, q, params=p1, max_depth=4).step)
    band = ctx.band()
    root_reports, exact_reports, mid_reports = [], [], []
    for lam, b in band.items():
        for r3, ra, r3e in zip(b["rank3"], b["rank"], b["rank3_exact"]):
            root_reports.append((lam, r3.growth_vector, ra.growth_vector, ra.step, ra.bracket_generating))
            exact_reports.append(r3e.growth_vector)
            n_points += 1
            if not ra.bracket_generating:
                failures.append((lam, None, 0.0))
        mid_reports.extend(r.growth_vector for r in b["rank_mid"])
    n_roots = len(root_reports)
    depth3_drop = all(gv3 == (2, 3, 4) for _, gv3, *_ in root_reports)
    restored = all(ok and step == 4 for *_, step, ok in root_reports)
    agrees = not failures
    ex_ok = all(gv == (2, 3, 5) for gv in exact_reports)
    gv1 = next(((gv3, gva) for lam, gv3, gva, *_ in root_reports if lam == 1.0), None)
    evidence = (
        f"Chow–Rashevskii rank test (liecontrol.rank_test, Hall basis, relative tolerance 1e-8, depth raised up to "
        f"4) of the linearised model (the law of the theorem) at the aligned states (x, y, 0, 0, 0) and at nearby "
        f"states (x, y, 0.05, 0.04, −0.03) for λ ∈ {fmt_set(g['lams'])}, y ∈ {fmt_set(g['ys'])} (L = 1), plus the "
        f"{n_roots} heights where the depth-3 determinant vanishes (roots of p, see `p_positive`): "
        f"{n_points} points, {'all' if agrees else f'{n_points - len(failures)} of them'} bracket-generating "
        f"({sum(near)} of the {len(near)} nearby states"
        + (f"; {skipped} nearby states outside the model's validity skipped" if skipped else "") + ") "
        "(degree of nonholonomy " + ", ".join(f"{k} at {v}" for k, v in sorted(steps.items(), key=str)) +
        f" grid points, {', '.join(str(k) for k in sorted({r[3] for r in root_reports}, key=str))} at the roots). "
        f"So the theorem's statement holds on the model for every λ tested. "
        f"Its proof does not cover every height: at the roots of p the growth vector at depth 3 is "
        f"{'(2, 3, 4)' if depth3_drop else 'not always (2, 3, 4)'} (h1 … h5 do not span) and "
        f"{'depth 4 restores rank 5' if restored else 'depth 4 does not always restore rank 5'}"
        + (f" (λ = 1: {gv1[0]} → {gv1[1]})" if gv1 else "") +
        f"; inside the band p < 0 the depth-3 brackets still span (growth "
        f"{', '.join(map(str, sorted(set(mid_reports))))} midway), only the sign argument fails there. Exact law at "
        f"the same heights: growth {'(2, 3, 5) at depth 3 everywhere' if ex_ok else str(sorted(set(exact_reports)))}; "
        f"on the grid points the exact law is bracket-generating at "
        f"{sum(st is not None for st in exact_grid)} of {len(exact_grid)} (degree "
        f"{', '.join(str(k) for k in sorted(set(exact_grid), key=str))}). "
        f"The rank test is numerical (a finite grid, not every λ > 0); `agrees` judges the statement, the flaw "
        f"of the proof is reported under `p_positive` and `D`. " + sym_exact_det(ctx)[1])
    return Claim("theorem", "Theorem 1: for every λ > 0 the system (eq. control_sys) is locally controllable near "
                 "the aligned configuration parallel to the wall (θ, α⁽±¹⁾ ≈ 0)",
                 "locally controllable for every λ > 0; proof: h1 … h5 span since D ≠ 0 (p > 0)",
                 "locally controllable at every tested point (rank 5); depth 3 suffices except at the two roots of "
                 "p per λ, where depth 4 is needed", bool(agrees), evidence)


def _claim_h3_unequal(ctx: Context) -> Claim:
    g = ctx.g
    lin, exact, free = system(LIN), system(EXACT), system("free")
    errs = {LIN: 0.0, EXACT: 0.0, "free": 0.0}
    other = 0.0
    n = 0
    for lengths in g["lengths"]:
        printed = printed_h3_unequal(*lengths)
        prm = {"L_m": lengths[0], "L_0": lengths[1], "L_p": lengths[2]}
        for law, sysm in ((LIN, lin), (EXACT, exact), ("free", free)):
            for y in g["ys"]:
                h = sysm.evaluate("[h_m,h_p]", [0.0, y, 0.0, 0.0, 0.0], prm)
                errs[law] = max(errs[law], abs(h[0] / printed - 1))
                other = max(other, float(np.abs(h[1:]).max() / abs(h[0])))
                n += 1
    e_ref = max(abs(ref_bracket(LIN, np.array([0.0, 2.0, 0, 0, 0]), t)[0] / printed_h3_unequal(*t) - 1)
                for t in g["lengths"][:3])
    # the printed special case h3(L, λL, L) = h3(λ)
    e_special = max(abs(printed_h3_unequal(1.0, lam, 1.0) / pf.h3_closed_form(lam) - 1) for lam in g["lams"])
    t0 = (0.7, 1.3, 2.0)
    at_ref = lin.evaluate("[h_m,h_p]", [0.0, REF["y"], 0, 0, 0], {"L_m": t0[0], "L_0": t0[1], "L_p": t0[2]})
    exact_ok, exact_text = sym_h3_unequal(ctx)
    agrees = max(errs.values()) <= TOL and other <= 1e-12 and exact_ok is not False
    evidence = (
        f"The model's `[h_m,h_p]` at (x, y, 0, 0, 0) for link lengths (L₋₁, L₀, L₁) ∈ "
        f"{', '.join(fmt_vec(t, 3) for t in g['lengths'])} and y ∈ {fmt_set(g['ys'])} ({n} evaluations): max relative "
        f"deviation of the x component from the printed formula {fmt_err(errs[LIN])} (linearised law), "
        f"{fmt_err(errs[EXACT])} (exact law), {fmt_err(errs['free'])} (no wall); other components {fmt_err(other)} "
        f"of the x component — parallel to the wall, independent of y and of the lengths' symmetry. Independent "
        f"check: the complex-step bracket of the NumPy reference fields agrees to {fmt_err(e_ref)}; the printed "
        f"formula reduces to eq. net_displ_x for (L, λL, L) to {fmt_err(e_special)}. {exact_text}")
    return Claim("h3_unequal", "for unequal links, h3 at the aligned configuration is parallel to the wall, "
                 "independent of y (Remark 1)",
                 "h3 = (L₀L₁L₋₁(L₁(L₀+L₁) + (L₀+L₁)L₋₁ + L₋₁²)/(L₀+L₁+L₋₁)⁴, 0, 0, 0, 0)",
                 f"{fmt_vec(at_ref, 6)} for lengths (0.7, 1.3, 2), y = 2 (printed: {fmt_num(printed_h3_unequal(*t0), 6)})",
                 bool(agrees), evidence)


def _claim_lambda_star(ctx: Context) -> Claim:
    star = (np.sqrt(97.0) - 1.0) / 8.0
    found = {}
    for law in (LIN, EXACT):
        sysm = system(law)
        for y in (0.5, 2.0, 10.0):
            res = minimize_scalar(
                lambda lam, s=sysm, y=y: -s.evaluate("[h_m,h_p]", [0, y, 0, 0, 0], {**pf.paper_params(lam)})[0],
                bounds=(0.5, 2.0), method="bounded", options={"xatol": 1e-10})
            found[(law, y)] = float(res.x)
    err = max(abs(v - star) for v in found.values())
    # the printed closed form: d/dλ [λ(2λ+3)/(λ+2)⁴] ∝ −(4λ² + λ − 6), root (√97 − 1)/8
    closed = minimize_scalar(lambda lam: -pf.h3_closed_form(lam), bounds=(0.5, 2.0), method="bounded",
                             options={"xatol": 1e-10}).x
    lam_lin = found[(LIN, 2.0)]
    exact_ok, exact_text = sym_lambda_star(ctx)
    evidence = (
        f"The maximiser of the model's h3ₓ(λ) = [h_m,h_p]ₓ at (0, y, 0, 0, 0) (bounded scalar minimisation, "
        f"x-tolerance 1e-10, λ ∈ [0.5, 2]) for y ∈ {{0.5, 2, 10}} on the linearised and the exact law: max "
        f"|λ_max − (√97 − 1)/8| = {fmt_err(err)}. Independent check: the maximiser of the printed closed form "
        f"Lλ(2λ+3)/(λ+2)⁴ is {fmt_num(closed, 8)} (its derivative vanishes where 4λ² + λ − 6 = 0). The simulated "
        f"maximiser (Fig. 4 data) is under `fig4`. {exact_text}")
    return Claim("lambda_star", "the x displacement h3ₓ(λ) is maximal at λ* = (√97 − 1)/8 ≈ 1.10611",
                 "λ* = (√97 − 1)/8 ≈ 1.10611", f"{lam_lin:.6f} (linearised law, y = 2)",
                 bool(err <= 1e-6 and exact_ok is not False), evidence)


def _claim_delta(ctx: Context) -> Claim:
    straight = [([0, 2.0, 0, 0, 0], (1.0, 1.0, 1.0)), ([0, 0.8, 0, 0, 0], (0.9, 1.3, 1.1)),
                ([0, 5.0, 0.3, 0, 0], (1.0, 2.0, 1.0))]
    bent = [([0, 1.5, 0.25, 0.5, -0.7], (0.9, 1.3, 1.1)), ([0, 0.9, -0.2, 1.0, 0.4], (0.9, 1.3, 1.1)),
            ([0, 2.0, 0.0, 0.3, 0.3], (1.0, 1.0, 1.0)), ([0, 3.0, 0.1, -0.6, 0.2], (1.0, 0.5, 1.0))]
    e_straight, e_bent, e_corr, e_ref = 0.0, np.inf, 0.0, 0.0
    for q, lengths in straight + bent:
        m33 = model_M(LIN, q, lengths)[2, 2]
        ref33 = ref_resistance(LIN, np.array(q, float), lengths)[2, 2]
        printed = printed_delta(q, lengths)
        e_corr = max(e_corr, abs(printed_delta(q, lengths, corrected=True) / m33 - 1))
        e_ref = max(e_ref, abs(ref33 / m33 - 1))
        if (q, lengths) in straight:
            e_straight = max(e_straight, abs(printed / m33 - 1))
        else:
            e_bent = min(e_bent, abs(printed / m33 - 1))
    q0, l0 = bent[0]
    m0, p0 = model_M(LIN, q0, l0)[2, 2], printed_delta(q0, l0)
    agrees = e_bent <= 1e-6
    evidence = (
        f"The model's M₃₃ (torque per unit θ̇, linearised law) against the printed δₜ with G, K of eq. 136, at "
        f"{len(straight)} straight and {len(bent)} bent states with equal and unequal links. Straight (α = 0): "
        f"agreement to {fmt_err(e_straight)}. Bent: the printed δₜ is off by at least {fmt_num(e_bent, 2)} relative "
        f"(e.g. {fmt_num(p0, 4)} against {fmt_num(m0, 4)} at q = (0, 1.5, 0.25, 0.5, −0.7), lengths (0.9, 1.3, 1.1)). "
        f"Integrating the printed torque density gives the factor n⁽ⁱ⁾·(I − ½E⁽ⁱ⁾)n⁽⁰⁾ + n⁽⁰⁾·n⁽ⁱ⁾ = 2n⁽⁰⁾·n⁽ⁱ⁾ "
        f"where δₜ prints n⁽⁰⁾·(2I − ½E⁽ⁱ⁾)n⁽⁰⁾; the two agree only for α = 0. With 2n⁽⁰⁾·n⁽ⁱ⁾ the formula "
        f"matches the model to {fmt_err(e_corr)}. Independent check: M₃₃ of the NumPy quadrature of the printed "
        f"densities equals the model's to {fmt_err(e_ref)}. Nothing at the aligned configuration depends on this "
        f"(the models integrate the densities, not the assembled matrices).")
    return Claim("delta_t", "the entry δₜ = M₃₃ of the grand resistance matrix (after eq. total_force_torque)",
                 "δₜ = Σᵢ[(L₀²/4)(GᵢLᵢ + KᵢLᵢ²/2) n⁽⁰⁾·(I − ½E⁽ⁱ⁾)n⁽⁰⁾ + (L₀/2)σ*⁽ⁱ⁾(GᵢLᵢ²/2 + KᵢLᵢ³/3) "
                 "n⁽⁰⁾·(2I − ½E⁽ⁱ⁾)n⁽⁰⁾ + GᵢLᵢ³/3 + KᵢLᵢ⁴/4]",
                 f"M₃₃ = {fmt_num(m0, 4)} at q = (0, 1.5, 0.25, 0.5, −0.7), lengths (0.9, 1.3, 1.1) (printed δₜ: "
                 f"{fmt_num(p0, 4)}); equal for straight shapes", bool(agrees), evidence)


CLAIMS = [
    ("h1", lambda c: _claim_h12(c, 0)),
    ("h2", lambda c: _claim_h12(c, 1)),
    ("h3", _claim_h3),
    ("h4", lambda c: _claim_h45(c, 3)),
    ("h5", lambda c: _claim_h45(c, 4)),
    ("detM", _claim_detM),
    ("delta_t", _claim_delta),
    ("D", _claim_D),
    ("p_positive", _claim_p_positive),
    ("theorem", _claim_theorem),
    ("h3_unequal", _claim_h3_unequal),
    ("lambda_star", _claim_lambda_star),
]
"""``(id, builder)`` of the section's claims, in the paper's order."""
