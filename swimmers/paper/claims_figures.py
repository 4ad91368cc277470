"""The claims of the section "Numerical simulations" (Figs. 2–4), from the figure data of the run
(:meth:`.context.Context.figures`). :data:`CLAIMS` lists them in the paper's order."""

from __future__ import annotations

import numpy as np

from liecontrol import Claim

from . import figures as pf
from ._format import fmt_err, fmt_num, fmt_set, fmt_vec
from .context import Context
from .printed import LIN

__all__ = ["CLAIMS"]

def _claim_fig2(ctx: Context) -> Claim:
    n2 = pf.key_numbers(ctx.figures())["fig2"]
    d0, h3 = n2["delta_at_xi_min"], n2["h3"]
    agrees = n2["rel_error_x_at_xi_min"] < 1e-3 and 0.85 < n2["order"] < 1.15 and n2["max_shape_return"] < 1e-8
    c, obs = n2["first_order_coefficient"], n2["observed_first_order_at_xi_min"]
    d2 = ctx.figures()["fig2"]
    evidence = (
        f"Exact law (the law of the numerics), start (0, 2, 0, 0, 0), L = λ = 1, r = 0.01; the paper's "
        f"4-periodic control (commutator stroke of [h_m,h_p], segments of time 1) simulated with CVODES at "
        f"rtol 1e-13 for {d2['xi'].size} amplitudes ξ ∈ [{fmt_num(d2['xi'].min())}, {fmt_num(d2['xi'].max())}] (one "
        f"batched simulation). Δ = (x₄ − x₀)/ξ²: at ξ = {fmt_num(n2['xi_min'])}, Δ = {fmt_vec(d0, 8)} against h3 = "
        f"{fmt_vec(h3, 8)} (relative error in x {fmt_err(n2['rel_error_x_at_xi_min'])}); fitted order of |Δ − h3| on "
        f"ξ ∈ [2e-3, 5e-2]: {n2['order']:.2f}; the shape angles return to {fmt_err(n2['max_shape_return'])}. "
        f"Independent check of the O(ξ) term: (Δ − h3)/ξ → (h4 + h5)/2 = {fmt_vec(c, 4)} from the model's "
        f"depth-3 brackets; observed {fmt_vec(obs, 4)} at the smallest ξ (only Δy is first order).")
    return Claim("fig2", "Fig. 2: the normalised displacement Δ converges to h3 as ξ → 0",
                 "Δ = h3 + (O(ξ), O(ξ), O(ξ), 0, 0)",
                 f"Δ(ξ = 1e-3) = {fmt_vec(d0, 4)}, h3 = {fmt_vec(h3, 4)}", bool(agrees), evidence)


def _claim_fig2_drift(ctx: Context) -> Claim:
    n2 = pf.key_numbers(ctx.figures())["fig2"]
    dy, dth = n2["delta_at_xi_moderate"][1], n2["delta_at_xi_moderate"][2]
    lin = pf.normalised_displacement(0.1, pf.start(0.0), pf.paper_params(), LIN)
    c = n2["first_order_coefficient"]
    agrees = dy > 0 and dth < 0
    evidence = (
        f"Exact law (the law of the numerics), start (0, 2, 0, 0, 0), ξ = {fmt_num(n2['xi_moderate'])}: Δy = "
        f"{fmt_num(dy, 4)} > 0 (away from the wall) and Δθ = {fmt_num(dth, 4)} < 0 (turning towards it). Independent "
        f"check: Δy ≈ ξ·(h4 + h5)_y/2 = {fmt_num(0.1 * c[1], 4)} from the model's depth-3 brackets (the drift is the "
        f"O(ξ) term; h4 and h5 have opposite x and θ components, so Δθ is O(ξ²)). Linearised law, same run: Δy = "
        f"{fmt_num(lin[1], 4)}, Δθ = {fmt_num(lin[2], 4)} — the same signs.")
    return Claim("fig2_drift", "Fig. 2: at ξ ≈ 0.1 the swimmer parallel to the wall drifts away from it (Δy > 0) and "
                 "rotates towards it (Δθ < 0)", "Δy > 0, Δθ < 0 at ξ ≈ 0.1",
                 f"Δy = {fmt_num(dy, 4)}, Δθ = {fmt_num(dth, 4)} at ξ = 0.1", bool(agrees), evidence)


def _claim_fig3(ctx: Context) -> Claim:
    n3 = pf.key_numbers(ctx.figures())["fig3"]
    tn, dn = np.array(n3["near_tilts"]), np.array(n3["dtheta_near"])
    wrong = tn[((tn > 0) & (dn <= 0)) | ((tn < 0) & (dn >= 0))]
    cross = n3["dtheta_zero_crossing"]
    lin = pf.tilt_sweep(n3["xi_large"], tn, LIN)[:, 2]
    cross_lin = pf.zero_crossing(tn, lin)
    signs = ", ".join(f"{fmt_num(t, 2)}: {'+' if v > 0 else '−'}" for t, v in zip(tn, dn))
    agrees = wrong.size == 0
    evidence = (
        f"Exact law, ξ = {fmt_num(n3['xi_large'])}, starts (0, 2, θ0, 0, 0), one batched simulation over θ0 ∈ "
        f"{fmt_set(tn, 2)}; sign of Δθ per tilt: {signs}. Δθ(θ0 = 0) = {fmt_num(n3['dtheta_at_zero'], 3)} < 0 — the "
        f"Fig. 2 claim, which the model confirms — so the zero of Δθ(θ0) is shifted to θ0 ≈ {fmt_num(cross, 3)} "
        f"(linear interpolation), not at 0: on 0 < θ0 < {fmt_num(cross, 2)} (the tilts closest to parallel) Δθ < 0, "
        + (f"e.g. θ0 = {', '.join(fmt_num(t, 2) for t in wrong)}; " if wrong.size else "")
        + f"for θ0 < 0 and θ0 ≳ {fmt_num(cross, 2)} the paper's reading holds. Linearised law, same ξ: zero at θ0 ≈ "
        f"{fmt_num(cross_lin, 3)}. The statement holds only away from a thin band, and the band is implied by the "
        f"paper's own Fig. 2 claim (Δθ(0) < 0 and continuity).")
    return Claim("fig3", "Fig. 3: near parallel, at ξ = 0.1, Δθ > 0 for θ0 > 0 and Δθ < 0 for θ0 < 0",
                 "Δθ > 0 for θ0 > 0, Δθ < 0 for θ0 < 0 (nearly parallel)",
                 f"Δθ < 0 for 0 < θ0 < {fmt_num(cross, 2)}; zero of Δθ(θ0) at θ0 ≈ {fmt_num(cross, 3)}", bool(agrees), evidence)


def _claim_fig3_norm(ctx: Context) -> Claim:
    n3 = pf.key_numbers(ctx.figures())["fig3"]
    d2 = ctx.figures()["fig2"]
    i_small, i_large = int(np.argmin(d2["xi"])), int(np.argmin(np.abs(d2["xi"] - 0.1)))
    norm_small = float(np.hypot(*d2["delta"][i_small, :2]))
    norm_large = float(np.hypot(*d2["delta"][i_large, :2]))
    agrees = (n3["min_norm_deficit_large"] > 0 and n3["max_abs_dtheta_large"] > n3["max_abs_dtheta_small"]
              and norm_large < norm_small)
    evidence = (
        f"Exact law, starts (0, 2, θ0, 0, 0) on {n3['n_tilts']} tilts θ0 ∈ [{fmt_num(n3['theta_range'][0], 3)}, "
        f"{fmt_num(n3['theta_range'][1], 3)}] (those clear of the wall): ‖Δx‖ at ξ = {fmt_num(n3['xi_large'])} is smaller "
        f"than at ξ = {fmt_num(n3['xi_small'])} on every tilt, by {fmt_num(n3['min_norm_deficit_large'], 2)} to "
        f"{fmt_num(n3['max_norm_deficit_large'], 2)}; max |Δθ| is {fmt_num(n3['max_abs_dtheta_large'], 2)} against "
        f"{fmt_num(n3['max_abs_dtheta_small'], 2)}. Independent check: at the small ξ, ‖Δx‖ follows ‖h3‖ of the "
        f"exact model to {fmt_err(n3['max_norm_error_exact_small'])} and, on the linearised law, the linearised "
        f"model's ‖h3‖ to {fmt_err(n3['max_norm_error_lin_small'])}.")
    return Claim("fig3_norm", "Fig. 3: the larger ξ = 0.1 gives smaller ‖Δx‖ and larger deviations of Δθ from 0",
                 "‖Δx‖(ξ = 0.1) < ‖Δx‖(ξ → 0); |Δθ| larger at ξ = 0.1",
                 f"‖Δx‖ = {fmt_num(norm_large, 6)} at ξ = 0.1 against {fmt_num(norm_small, 6)} at ξ = 1e-3 (θ0 = 0)",
                 bool(agrees), evidence)


def _claim_fig4(ctx: Context) -> Claim:
    n4 = pf.key_numbers(ctx.figures())["fig4"]
    fine = pf.fig4(np.linspace(0.9, 1.3, 9))
    lam_max = float(fine["lam_max"])
    star = (np.sqrt(97.0) - 1.0) / 8.0
    scale = float(np.max(ctx.figures()["fig4"]["h3_paper"]))
    agrees = n4["max_dx_error"] < 1e-3 * scale and abs(lam_max - star) < 5e-3
    evidence = (
        f"Exact law, start (0, 2, 0, 0, 0), ξ = {fmt_num(n4['xi'])}, {n4['n_lambda']} values λ ∈ "
        f"[{fmt_num(n4['lambda_range'][0])}, {fmt_num(n4['lambda_range'][1])}] (one batched simulation): max |Δx − "
        f"Lλ(2λ+3)/(λ+2)⁴| = {fmt_err(n4['max_dx_error'])} (relative to the peak {fmt_err(n4['max_dx_error'] / scale)}); "
        f"max |Δy| = {fmt_num(n4['max_abs_dy'], 2)} (the O(ξ) drift), max |Δθ| = {fmt_num(n4['max_abs_dtheta'], 2)}. The "
        f"model's h3ₓ equals the printed closed form to {fmt_err(n4['max_model_h3_vs_closed_form'])} (the exact and "
        f"linearised laws have the same h3 at this configuration). Maximiser of the simulated Δx: "
        f"{fmt_num(n4['lambda_max'], 6)} from the figure grid (largest sample {fmt_num(n4['lambda_max_grid'], 4)}), "
        f"{fmt_num(lam_max, 6)} from 9 simulations on [0.9, 1.3] (local polynomial fit); λ* = {fmt_num(star, 6)}.")
    return Claim("fig4", "Fig. 4: the simulated Δx(λ) agrees closely with h3ₓ(λ) = Lλ(2λ+3)/(λ+2)⁴, maximal at λ*",
                 "Δx ≈ Lλ(2λ+3)/(λ+2)⁴, maximum at λ* ≈ 1.10611",
                 f"maximiser of simulated Δx: {lam_max:.4f}", bool(agrees), evidence)


CLAIMS = [
    ("fig2", _claim_fig2),
    ("fig2_drift", _claim_fig2_drift),
    ("fig3", _claim_fig3),
    ("fig3_norm", _claim_fig3_norm),
    ("fig4", _claim_fig4),
]
"""``(id, builder)`` of the section's claims, in the paper's order."""
