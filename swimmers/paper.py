"""Claim-by-claim check of "Purcell swimmer near a wall" (Micalizio, Morandotti, Shum, Zoppello).

:func:`check_claims` evaluates every checkable claim of the paper on the ``swimmers`` models and
returns a list of :class:`Claim` records; :func:`reproduce` writes ``paper-check.md``,
``paper-check.json`` and the paper's Figs. 2–4 (PNG + CSV, :mod:`swimmers.paper_figures`) into a
directory. :data:`PAPER` describes the check for the entry-point group ``liecontrol.papers``.

How the claims are checked:

- The models are built from the paper's *model* (geometry, resistive-force densities, drag law eq.
  (coefficients) and its linearisation eq. (136)), never from its assembled closed forms. The printed
  closed forms are typed in below as the reference, and everything on the model side is computed at
  run time, over grids of ``λ``, ``y`` (and ``L``, ``θ0``, link lengths where the claim has them).
- The theory (section "Controllability", "Swimmer tilted") is stated for the linearised law (eq. 136),
  the numerics (section "Numerical simulations") for the exact law; each claim is checked on that law
  and, where the two differ, on the other one too.
- Independent check: the paper's printed force and torque densities (eqs. forcedensity,
  torquedensity) with either drag law, written out again here in NumPy and integrated by
  Gauss–Legendre quadrature (no CasADi, no automatic differentiation); brackets of those reference
  fields by complex-step differentiation (depth 2) and a fourth-order central difference of the
  complex-step bracket (depth 3). Where a printed formula disagrees with the model, the evidence
  also says what independent fact decides between them (e.g. the paper's own printed vectors).
- Exact check of the closed forms (h1 … h5, det M, D, p, h3 for unequal links, λ*, the exact law's
  determinant): the model's closed forms at θ = α = 0 from ``liecontrol._symbolic.closed_form`` (the CasADi
  algorithm of the model, AD brackets included, evaluated in exact rational arithmetic, ``ℓ = log(2y/r)``
  kept as a symbol; :data:`FORMS`), compared with the printed formulas in SymPy (:func:`printed_sympy`, the
  same expressions as the NumPy ``printed_*``) by cancelling the difference. Each closed form is computed
  once per process (memoised) within :data:`SYMBOLIC_TIMEOUT` seconds; one that fails is reported as not
  decided symbolically and the numeric verdict stands. The time of each is printed by ``main``
  (:func:`symbolic_timings`); it is not in the pages, which are reproducible.

Run ``python -m swimmers.paper -o DIR`` (files) or ``python -m swimmers.paper --docs FILE`` (the
Markdown page only); ``--grid quick|default|full``.
"""

from __future__ import annotations

import argparse
import json
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np
from scipy.optimize import brentq, minimize_scalar

import liecontrol as lc

from . import paper_figures as pf
from .chain import LinkChain

__all__ = ["Claim", "PaperCheck", "PAPER", "GRIDS", "check_claims", "reproduce", "render_markdown", "to_json",
           "main", "printed_sympy", "symbolic_timings"]

TITLE = "Purcell swimmer near a wall"
AUTHORS = "E. Micalizio, M. Morandotti, H. Shum, M. Zoppello"
PAPER_NAME = f"{TITLE} ({AUTHORS})"

WORDS = ("h_m", "h_p", "[h_m,h_p]", "[h_p,[h_m,h_p]]", "[h_m,[h_m,h_p]]")  # h1 … h5 of the paper
LIN, EXACT = "wall-linearized", "wall"
R, MU = 0.01, 1.0
REF = {"L": 1.0, "lam": 1.0, "y": 2.0}  # the paper's numerical setup, used for the table's "model" column
TOL = 1e-9  # relative agreement required of a closed form

GRIDS: dict[str, dict[str, tuple]] = {
    "quick": {
        "lams": (0.5, 1.0, 3.0),
        "ys": (0.5, 2.0, 10.0),
        "Ls": (1.0,),
        "mus": (1.0,),
        "tilt_lams": (0.5, 1.0, 2.0),
        "tilt_ys": (0.8, 2.0, 5.0),
        "tilts": (-0.3, 0.1, 0.25),
        "lengths": ((1.0, 2.0, 0.5), (0.7, 1.3, 2.0), (2.0, 0.4, 1.1)),
    },
    "default": {
        "lams": (0.25, 0.5, 1.0, 1.7, 3.0, 6.0),
        "ys": (0.3, 0.5, 1.0, 2.0, 5.0, 10.0, 50.0),
        "Ls": (1.0, 2.0),
        "mus": (1.0, 2.5),
        "tilt_lams": (0.5, 1.0, 2.0, 3.0),
        "tilt_ys": (0.8, 1.2, 2.0, 5.0),
        "tilts": (-0.3, -0.1, 0.05, 0.1, 0.25, 0.4),
        "lengths": ((1.0, 2.0, 0.5), (0.7, 1.3, 2.0), (1.0, 1.0, 1.0), (2.0, 0.4, 1.1), (0.3, 0.9, 1.6)),
    },
    "full": {
        "lams": (0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.7, 2.5, 3.0, 4.5, 6.0, 10.0),
        "ys": (0.2, 0.3, 0.5, 0.75, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0, 100.0),
        "Ls": (0.5, 1.0, 2.0),
        "mus": (1.0, 2.5),
        "tilt_lams": (0.5, 1.0, 1.5, 2.0, 3.0),
        "tilt_ys": (0.8, 1.2, 2.0, 3.0, 5.0, 10.0),
        "tilts": (-0.4, -0.3, -0.1, -0.02, 0.02, 0.05, 0.1, 0.25, 0.4),
        "lengths": ((1.0, 2.0, 0.5), (0.7, 1.3, 2.0), (1.0, 1.0, 1.0), (2.0, 0.4, 1.1), (0.3, 0.9, 1.6),
                    (1.5, 0.5, 0.8)),
    },
}
"""Named grids of :func:`check_claims`. The figure grids are :data:`swimmers.paper_figures.GRIDS`."""


# ============================================================================ the record
@dataclass(frozen=True)
class Claim:
    """One claim of the paper and what the model says about it.

    ``paper`` is the printed value or formula (text), ``model`` the model's value (text or number),
    ``agrees`` whether the claim holds on the model, ``evidence`` what was computed, on which law, the
    numbers and the independent check.
    """

    id: str
    claim: str
    paper: str
    model: str | float
    agrees: bool
    evidence: str

    def to_dict(self) -> dict[str, Any]:
        """``{"id", "claim", "paper", "model", "agrees", "evidence"}`` (JSON-serialisable)."""
        model = self.model if isinstance(self.model, str) else float(self.model)
        return {"id": self.id, "claim": self.claim, "paper": self.paper, "model": model,
                "agrees": bool(self.agrees), "evidence": self.evidence}


@dataclass(frozen=True)
class PaperCheck:
    """A reproducible paper check: ``reproduce(out_dir, *, grid="default") -> list[Claim]`` writes the files."""

    name: str
    title: str
    reproduce: Callable[..., list[Claim]] = field(repr=False)
    check_claims: Callable[..., list[Claim]] = field(repr=False)
    description: str = ""


# ============================================================================ number formatting
def _g(x: float, digits: int = 4) -> str:
    """A number with ``digits`` significant digits, ``−`` for minus, ``0`` for |x| < 1e-14."""
    x = float(x)
    if abs(x) < 1e-14:
        return "0"
    return f"{x:.{digits}g}".replace("-", "−")


def _err(x: float) -> str:
    """A (relative) error: two significant digits, ``< 1e-11`` below that (rounding-level values are not
    reproducible across machines, so they are reported as a bound)."""
    x = float(x)
    if not np.isfinite(x):
        return "nan"
    return "< 1e−11" if x < 1e-11 else f"{x:.1e}".replace("-", "−")


def _vec(v: Sequence[float], digits: int = 4) -> str:
    v = np.asarray(v, float)
    scale = float(np.abs(v).max()) if v.size else 0.0
    return "(" + ", ".join("0" if abs(a) <= 1e-13 * max(scale, 1e-300) else _g(a, digits) for a in v) + ")"


def _list(values: Sequence[float], digits: int = 3) -> str:
    return "{" + ", ".join(_g(v, digits) for v in values) + "}"


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    """max |a − b| / max |b| (the scale of the reference)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def _relwise(a: np.ndarray, b: np.ndarray) -> float:
    """max over entries of |a − b| / |b| (entrywise relative)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b) / np.abs(b)))


# ============================================================================ the paper's printed formulas
def _ell(y, r=R):
    return np.log(2 * np.asarray(y, float) / r)


def _printed_h_rows(lam, y, L, l) -> list[list[Any]]:
    """h1 … h5 as printed (rows), in ``ℓ = l``: plain arithmetic, for floats or SymPy symbols alike."""
    h1 = [0, L / (2 * lam + 4), (-3 * lam - 4) / (lam + 2) ** 3, 1, 0]
    h2 = [0, -L / (2 * lam + 4), (-3 * lam - 4) / (lam + 2) ** 3, 0, 1]
    h3 = [L * lam * (2 * lam + 3) / (lam + 2) ** 4, 0, 0, 0, 0]
    a = -(L**2) * lam * (4 * lam**4 + 7 * lam**3 - 18 * lam**2 - 52 * lam - 34) / (6 * (lam + 2) ** 7 * l * y)
    b = (L * lam**2 * (l**2 * y**2 * (18 * lam**3 + 120 * lam**2 + 228 * lam + 132)
                       - L**2 * (2 * lam + 3) * (lam + 2) ** 2 * (2 + l)) / (12 * l**2 * y**2 * (lam + 2) ** 7))
    c = lam * (3 * l**2 * y**2 * (lam + 2) ** 3 - L**2 * (lam + 1) ** 3 * (2 + l)) / (l**2 * y**2 * (lam + 2) ** 7)
    return [h1, h2, h3, [a, b, c, 0, 0], [-a, b, -c, 0, 0]]


def printed_h(lam: float, y: float, L: float = 1.0, r: float = R) -> np.ndarray:
    """h1 … h5 at ``(x, y, 0, 0, 0)`` as printed in the proof of Theorem 1 (rows), linearised law."""
    return np.array(_printed_h_rows(lam, y, L, _ell(y, r)), float)


def _printed_p_of(lam, y, L, l):
    """The printed p(λ, y) in ``ℓ = l`` (floats, arrays or SymPy symbols)."""
    return (L**2 * lam**4 * (2 * lam + 3) * (
        L**4 * (lam + 1) ** 3 * (lam + 2) ** 2 * (2 * lam + 3) * (2 + l) ** 2
        - 3 * L**2 * l**2 * y**2 * (2 + l) * _B(lam)
        + 18 * l**4 * y**4 * (lam + 2) ** 3 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22)))


def printed_p(lam, y, L: float = 1.0, r: float = R):
    """The polynomial p(λ, y) as printed."""
    lam, y = np.asarray(lam, float), np.asarray(y, float)
    return _printed_p_of(lam, y, L, _ell(y, r))


def _A(lam):  # p = L²λ⁴(2λ+3)(A(2+ℓ)² L⁴ − 3B L² (2+ℓ) z + 18 C z²), z = ℓ²y² (coefficients of the printed p)
    return (lam + 1) ** 3 * (lam + 2) ** 2 * (2 * lam + 3)


def _B(lam):
    return 8 * lam**6 + 81 * lam**5 + 324 * lam**4 + 678 * lam**3 + 800 * lam**2 + 512 * lam + 140


def _C(lam):
    return (lam + 2) ** 3 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22)


def _printed_D_of(lam, y, L, l):
    """The printed D = p/(6(λ+2)¹⁰ℓ⁴y⁴) in ``ℓ = l`` (floats, arrays or SymPy symbols)."""
    return _printed_p_of(lam, y, L, l) / (6 * (lam + 2) ** 10 * l**4 * y**4)


def printed_D(lam, y, L: float = 1.0, r: float = R):
    """D(λ) = p(λ, y) / (6 (λ+2)¹⁰ ℓ⁴ y⁴) as printed."""
    lam, y = np.asarray(lam, float), np.asarray(y, float)
    return _printed_D_of(lam, y, L, _ell(y, r))


def corrected_D(lam, y, L: float = 1.0, r: float = R):
    """−p(λ, y) / (6 (λ+2)¹⁸ ℓ⁴ y⁴): the printed D with the factor −(λ+2)⁻⁸ (docs/paper-check.md)."""
    return -printed_p(lam, y, L, r) / (6 * (lam + 2) ** 18 * _ell(y, r) ** 4 * np.asarray(y, float) ** 4)


def _printed_det_M_of(total, l, mu, pi):
    """The printed det M in ``ℓ = l``, ``total = L₋₁+L₀+L₁`` and the number ``pi`` (float or SymPy)."""
    return 8 * pi**3 * mu**3 * total**5 / (3 * l**3)


def printed_det_M(lengths: Sequence[float], y: float, r: float = R, mu: float = MU) -> float:
    """det M = 8π³μ³(L₋₁+L₀+L₁)⁵/(3ℓ³) at the flat horizontal configuration, as printed."""
    return float(_printed_det_M_of(float(sum(lengths)), float(_ell(y, r)), mu, np.pi))


def printed_h3_unequal(Lm: float, L0: float, Lp: float) -> float:
    """x component of h3 for unequal lengths (Remark 1), as printed; the other components are 0."""
    return L0 * Lp * Lm * (Lp * (L0 + Lp) + (L0 + Lp) * Lm + Lm**2) / (L0 + Lp + Lm) ** 4


def printed_v(lam, y, th, L: float = 1.0, r: float = R):
    """The exact norm v of the tilted displacement as printed (section "Swimmer tilted")."""
    l, s2 = _ell(y, r), np.sin(th) ** 2
    num = L * lam * (L**2 * (3 * lam + 4) * (2 * lam**2 + 5 * lam + 4) * s2 - 12 * (2 * lam + 3) * l**2 * y**2)
    return num / (L**2 * (lam + 2) ** 4 * s2 * (lam + 2) ** 2 - 12 * l**2 * y**2)


def corrected_v(lam, y, th, L: float = 1.0, r: float = R):
    """The printed v with its factor (λ+2)⁴ moved to multiply the whole denominator (docs/paper-check.md)."""
    l, s2 = _ell(y, r), np.sin(th) ** 2
    num = L * lam * (L**2 * (3 * lam + 4) * (2 * lam**2 + 5 * lam + 4) * s2 - 12 * (2 * lam + 3) * l**2 * y**2)
    return num / ((lam + 2) ** 4 * (L**2 * s2 * (lam + 2) ** 2 - 12 * l**2 * y**2))


def printed_v_expansion(lam, y, th, L: float = 1.0, r: float = R):
    """The printed expansion of v in powers of 1/ℓ² (without the o(1/ℓ²) rest)."""
    l, s2 = _ell(y, r), np.sin(th) ** 2
    return lam * (3 * L * (2 * lam + 3) * y**2 - L**3 * s2 * (lam + 1) ** 3 / l**2) / (3 * (lam + 2) ** 4 * y**2)


_SM = {-1: -1, 0: -1, 1: 1}  # σ₋
_SP = {-1: -1, 0: 1, 1: 1}  # σ₊
_SS = {-1: 1, 0: -1, 1: 1}  # σ*


def _unit(phi):
    return np.array([np.cos(phi), np.sin(phi)]), np.array([-np.sin(phi), np.cos(phi)])


def printed_delta(q: Sequence[float], lengths: Sequence[float], r: float = R, mu: float = MU,
                  corrected: bool = False) -> float:
    """δₜ (the entry M₃₃) as printed after eq. (total_force_torque), with G, K of eq. (136).

    ``corrected=True`` replaces the printed middle factor ``n⁽⁰⁾·(2I − ½E⁽ⁱ⁾)n⁽⁰⁾`` by ``2 n⁽⁰⁾·n⁽ⁱ⁾``,
    what integrating the printed torque density gives (docs/paper-check.md).
    """
    x, y, th, am, ap = (float(v) for v in q)
    Ls = dict(zip((-1, 0, 1), (float(v) for v in lengths)))
    l = np.log(2 * y / r)
    out = 0.0
    for i in (-1, 0, 1):
        alpha = {-1: am, 0: 0.0, 1: ap}[i]
        G = 2 * np.pi * mu / l * (2 - _SM[i] * Ls[0] * np.sin(th) / (y * l))
        K = -4 * np.pi * mu * _SP[i] * np.sin(th + i * i * alpha) / (y * l**2)
        e, ni = _unit(th + i * i * alpha)
        n0 = _unit(th)[1]
        E, Li = np.outer(e, e), Ls[i]
        middle = 2 * n0 @ ni if corrected else n0 @ (2 * np.eye(2) - E / 2) @ n0
        out += (Ls[0] ** 2 / 4 * (G * Li + K * Li**2 / 2) * n0 @ (np.eye(2) - E / 2) @ n0
                + Ls[0] / 2 * _SS[i] * (G * Li**2 / 2 + K * Li**3 / 3) * middle
                + G * Li**3 / 3 + K * Li**4 / 4)
    return float(out)


# ============================================================================ independent reference (NumPy)
_GL = np.polynomial.legendre.leggauss(48)


def ref_resistance(law: str, q: np.ndarray, lengths: Sequence[float], r: float = R, mu: float = MU) -> np.ndarray:
    """``[M | g⁻ g⁺]`` (3×5) from the printed densities (eqs. forcedensity, torquedensity) and the drag law
    (eq. coefficients: ``law="wall"``; eq. 136: ``"wall-linearized"``), 48-node Gauss–Legendre per link.

    Plain NumPy; ``q`` may be complex (complex-step differentiation: every operation is analytic).
    """
    x, y, th, am, ap = q
    Ls = dict(zip((-1, 0, 1), (float(v) for v in lengths)))
    out = np.zeros((3, 5), dtype=np.result_type(q, float))
    t, w = _GL
    for i in (-1, 0, 1):
        alpha = {-1: am, 0: 0.0 * am, 1: ap}[i]
        Li = Ls[i]
        s, ws = Li * (t + 1) / 2, w * Li / 2
        phi = th + i * i * alpha
        ei, ni = _unit(phi)
        n0 = _unit(th)[1]
        if law == EXACT:
            d = y + _SM[i] * Ls[0] / 2 * np.sin(th) + _SP[i] * s * np.sin(phi)
            C = 4 * np.pi * mu / np.log(2 * d / r)
        elif law == LIN:
            l = np.log(2 * y / r)
            G = 2 * np.pi * mu / l * (2 - _SM[i] * Ls[0] * np.sin(th) / (y * l))
            K = -4 * np.pi * mu * _SP[i] * np.sin(phi) / (y * l**2)
            C = G + s * K
        else:
            raise ValueError(law)
        P = np.eye(2) - 0.5 * np.outer(ei, ei)  # I − E/2
        m0, m1, m2 = (np.sum(ws * C * s**k) for k in (0, 1, 2))  # ∫C, ∫Cs, ∫Cs²
        sm, sp, ss = _SM[i], _SP[i], _SS[i]
        # force: C[(I − E/2)ẋ + σ₊ s (θ̇ + i²α̇) n⁽ⁱ⁾ + σ₋ (L₀/2) θ̇ (I − E/2) n⁽⁰⁾]
        out[0:2, 0:2] += m0 * P
        out[0:2, 2] += sp * m1 * ni + sm * Ls[0] / 2 * m0 * (P @ n0)
        col = {-1: 3, 1: 4}.get(i)
        if col is not None:
            out[0:2, col] += sp * m1 * ni
        # torque density, eq. (torquedensity), term by term
        out[2, 0:2] += sm * Ls[0] / 2 * m0 * (n0 @ P) + sp * m1 * (ni @ P)
        out[2, 2] += (Ls[0] ** 2 / 4 * m0 * (n0 @ P @ n0) + ss * Ls[0] / 2 * m1 * (ni @ P @ n0)
                      + ss * Ls[0] / 2 * m1 * (n0 @ ni) + m2)
        if col is not None:
            out[2, col] += ss * Ls[0] / 2 * m1 * (n0 @ ni) + m2
    return out


def ref_fields(law: str, q: np.ndarray, lengths: Sequence[float], r: float = R, mu: float = MU) -> np.ndarray:
    """``(h⁻, h⁺)`` rows, shape (2, 5): ``[−M⁻¹ g ; e]`` of :func:`ref_resistance`."""
    Rm = ref_resistance(law, q, lengths, r, mu)
    rigid = -np.linalg.solve(Rm[:, :3], Rm[:, 3:])
    eye = np.eye(2, dtype=rigid.dtype)
    return np.vstack([np.concatenate([rigid[:, 0], eye[0]]), np.concatenate([rigid[:, 1], eye[1]])])


def _cs_jacobians(law, q, lengths, r=R, mu=MU, h=1e-30):
    """Complex-step Jacobians of both reference fields, shape (2, 5, 5)."""
    q = np.asarray(q, float)
    cols = []
    for j in range(5):
        z = q.astype(complex)
        z[j] += 1j * h
        cols.append(ref_fields(law, z, lengths, r, mu).imag / h)
    return np.stack(cols, axis=-1)


def ref_bracket(law: str, q: np.ndarray, lengths: Sequence[float], r: float = R, mu: float = MU) -> np.ndarray:
    """``[h⁻, h⁺] = Dh⁺·h⁻ − Dh⁻·h⁺`` of the reference fields (complex-step Jacobians)."""
    f = ref_fields(law, np.asarray(q, float), lengths, r, mu)
    J = _cs_jacobians(law, q, lengths, r, mu)
    return J[1] @ f[0] - J[0] @ f[1]


def ref_bracket3(law: str, q: np.ndarray, lengths: Sequence[float], r: float = R, mu: float = MU,
                 h: float = 1e-3) -> np.ndarray:
    """``(h4, h5) = ([h⁺,[h⁻,h⁺]], [h⁻,[h⁻,h⁺]])`` of the reference fields, shape (2, 5): the Jacobian of
    :func:`ref_bracket` by a fourth-order central difference of step ``h``."""
    q = np.asarray(q, float)
    b = ref_bracket(law, q, lengths, r, mu)
    cols = []
    for j in range(5):
        e = np.zeros(5)
        e[j] = h
        f = [ref_bracket(law, q + k * e, lengths, r, mu) for k in (2, 1, -1, -2)]
        cols.append((-f[0] + 8 * f[1] - 8 * f[2] + f[3]) / (12 * h))
    Jb = np.column_stack(cols)
    fields = ref_fields(law, q, lengths, r, mu)
    J = _cs_jacobians(law, q, lengths, r, mu)
    h4 = Jb @ fields[1] - J[1] @ b  # [h⁺, b] = Db·h⁺ − Dh⁺·b
    h5 = Jb @ fields[0] - J[0] @ b
    return np.vstack([h4, h5])


# ============================================================================ the model
_M_FUNCTIONS: dict[str, tuple[ca.Function, tuple[str, ...]]] = {}


def _model_M(law: str, q: Sequence[float], lengths: Sequence[float], r: float = R, mu: float = MU) -> np.ndarray:
    """The model's grand resistance matrix M (3×3) of the three-link chain with ``law``."""
    if law not in _M_FUNCTIONS:
        ch = LinkChain(3, law, length_names=["L_m", "L_0", "L_p"])
        _M_FUNCTIONS[law] = (ca.Function("M", [ch.q, ch.p], [ch.grand_resistance]), ch.p_names)
    fn, names = _M_FUNCTIONS[law]
    values = {"L_m": lengths[0], "L_0": lengths[1], "L_p": lengths[2], "r": r, "mu": mu}
    return np.asarray(fn(np.asarray(q, float), [values[n] for n in names]))


def _system(law: str) -> lc.DriftlessSystem:
    return pf.system(law)


def _free() -> lc.DriftlessSystem:
    if "free" not in pf._SYSTEMS:
        pf._SYSTEMS["free"] = lc.load_system("purcell-free")
    return pf._SYSTEMS["free"]


def _params(lams, Ls=1.0, r=R, mu=None) -> dict[str, np.ndarray]:
    lams = np.atleast_1d(np.asarray(lams, float))
    Ls = np.broadcast_to(np.asarray(Ls, float), lams.shape)
    out = {"L_m": Ls.copy(), "L_0": lams * Ls, "L_p": Ls.copy(), "r": np.full(lams.shape, r)}
    if mu is not None:
        out["mu"] = np.broadcast_to(np.asarray(mu, float), lams.shape).copy()
    return out


def _evaluate(system: lc.DriftlessSystem, words, pts: np.ndarray, params: dict) -> np.ndarray:
    """Words on a batch: shape (K, N, 5) (one point is a batch of one)."""
    pts = np.atleast_2d(np.asarray(pts, float))
    params = {k: v for k, v in params.items() if k in system.param_names}
    if pts.shape[0] == 1:
        params = {k: float(np.asarray(v).ravel()[0]) for k, v in params.items()}
    out = system.evaluate(list(words), pts, params)
    return out if out.ndim == 3 else out[:, None, :]


def _aligned(ys) -> np.ndarray:
    ys = np.atleast_1d(np.asarray(ys, float))
    pts = np.zeros((ys.size, 5))
    pts[:, 1] = ys
    return pts


def _check_grid(grid: str) -> None:
    if not isinstance(grid, str) or grid not in GRIDS:
        raise lc.InvalidInputError(f"unknown grid {grid!r}; choose one of {', '.join(map(repr, GRIDS))}")


_SCAN = np.logspace(np.log10(0.6 * R), np.log10(5.0), 800)  # heights scanned for sign changes of det[h1 … h5]


class _Context:
    """Grids, the cartesian product of the aligned cases and lazily computed shared results."""

    def __init__(self, grid: str) -> None:
        _check_grid(grid)
        self.grid = grid
        self.g = GRIDS[grid]
        cases = [(L, lam, y) for L in self.g["Ls"] for lam in self.g["lams"] for y in self.g["ys"]]
        self.cases = np.array(cases)  # (N, 3): L, λ, y
        self._cache: dict[str, Any] = {}
        self.symbolic_seconds: dict[str, float] = {}  # wall time of each closed form used (when computed)

    def form(self, name: str) -> tuple[Any, str | None]:
        """The closed form ``name`` of :data:`FORMS` (a ``liecontrol._symbolic.ClosedForm``, or the ``Locus``
        for ``"locus"``) and ``None``, or ``None`` and why it could not be computed (e.g. a
        ``SimplificationTimeout`` after :data:`SYMBOLIC_TIMEOUT` seconds). Computed once per run, and memoised
        for the process (:func:`symbolic_timings`)."""
        key = f"form:{name}"
        if key not in self._cache:
            self._cache[key] = _memo_form(name, self)
            self.symbolic_seconds[name] = self._cache[key][2]
        value, why, _ = self._cache[key]
        return value, why

    def describe_aligned(self) -> str:
        g = self.g
        return (f"λ ∈ {_list(g['lams'])} × y ∈ {_list(g['ys'])} × L ∈ {_list(g['Ls'])} "
                f"({len(self.cases)} aligned states (x, y, 0, 0, 0), r = {_g(R)})")

    def aligned_words(self, law: str) -> np.ndarray:
        """h1 … h5 of the model at every aligned case, shape (5, N, 5)."""
        key = f"aligned:{law}"
        if key not in self._cache:
            L, lam, y = self.cases.T
            self._cache[key] = _evaluate(_system(law), WORDS, _aligned(y), _params(lam, L))
        return self._cache[key]

    def printed_aligned(self) -> np.ndarray:
        """The printed h1 … h5 at every aligned case, shape (5, N, 5)."""
        if "printed" not in self._cache:
            self._cache["printed"] = np.stack([printed_h(lam, y, L) for L, lam, y in self.cases], axis=1)
        return self._cache["printed"]

    def reference_aligned(self, law: str = LIN) -> tuple[np.ndarray, np.ndarray]:
        """Reference (NumPy) h1 … h5 at the aligned cases with L = 1 and the quick-grid λ, y, shape (5, n, 5),
        and those cases (n, 3)."""
        key = f"ref:{law}"
        if key not in self._cache:
            sub = np.array([c for c in self.cases if c[0] == 1.0 and c[1] in GRIDS["quick"]["lams"]
                            and c[2] in GRIDS["quick"]["ys"]] or [c for c in self.cases][:3])
            vals = []
            for L, lam, y in sub:
                q, lengths = np.array([0.0, y, 0, 0, 0]), (L, lam * L, L)
                f = ref_fields(law, q, lengths)
                b = ref_bracket(law, q, lengths)
                b3 = ref_bracket3(law, q, lengths)
                vals.append(np.vstack([f, b[None, :], b3]))
            self._cache[key] = (np.stack(vals, axis=1), sub)
        return self._cache[key]

    def figures(self) -> dict[str, dict[str, np.ndarray]]:
        if "figures" not in self._cache:
            self._cache["figures"] = pf.compute(self.fig_grid)
        return self._cache["figures"]

    @property
    def fig_grid(self) -> str:
        return self.grid if self.grid in pf.GRIDS else "default"

    def band(self) -> dict[float, dict[str, Any]]:
        """For each λ of the grid (L = 1): the heights where the model's det[h1 … h5] changes sign (linearised
        law), found on the model by a scan and root finding; the printed p's roots; rank tests there."""
        if "band" in self._cache:
            return self._cache["band"]
        lin, exact = _system(LIN), _system(EXACT)
        scan, coarse = _SCAN, _SCAN[::4]
        out: dict[float, dict[str, Any]] = {}
        for lam in self.g["lams"]:
            det_lin = np.linalg.det(np.moveaxis(
                _evaluate(lin, WORDS, _aligned(scan), _params(np.full(scan.size, lam))), 0, 1))
            det_exact = np.linalg.det(np.moveaxis(
                _evaluate(exact, WORDS, _aligned(coarse), _params(np.full(coarse.size, lam))), 0, 1))
            p1 = {k: float(v[0]) for k, v in _params(lam).items()}

            def det(y, p1=p1):
                return float(np.linalg.det(lin.evaluate(list(WORDS), [0.0, y, 0.0, 0.0, 0.0], p1)))

            idx = np.flatnonzero(np.sign(det_lin[:-1]) * np.sign(det_lin[1:]) < 0)
            roots = [brentq(det, scan[i], scan[i + 1], xtol=1e-15, rtol=1e-15, maxiter=200) for i in idx]
            pidx = np.flatnonzero(np.diff(np.sign(printed_p(lam, scan))) != 0)
            proots = [brentq(lambda y: float(printed_p(lam, y)), scan[i], scan[i + 1], xtol=1e-15, rtol=1e-15)
                      for i in pidx]
            rank3 = [lc.rank_test(lin, [0.0, y, 0.0, 0.0, 0.0], depth=3, params=p1) for y in roots]
            rank_adaptive = [lc.rank_test(lin, [0.0, y, 0.0, 0.0, 0.0], params=p1) for y in roots]
            rank3_exact = [lc.rank_test(exact, [0.0, y, 0.0, 0.0, 0.0], depth=3, params=p1) for y in roots]
            mid = [0.5 * (roots[0] + roots[1])] if len(roots) == 2 else []
            rank_mid = [lc.rank_test(lin, [0.0, y, 0.0, 0.0, 0.0], depth=3, params=p1) for y in mid]
            out[lam] = {
                "roots": roots,
                "printed_roots": proots,
                "rank3": rank3,
                "rank": rank_adaptive,
                "rank3_exact": rank3_exact,
                "rank_mid": rank_mid,
                "mid": mid,
                "exact_sign_changes": int(np.sum(np.sign(det_exact[:-1]) * np.sign(det_exact[1:]) < 0)),
                "exact_det_spread": float((det_exact.max() - det_exact.min()) / np.abs(det_exact).max()),
                "scan": (float(scan[0]), float(scan[-1]), scan.size, coarse.size),
            }
        self._cache["band"] = out
        return out


# ============================================================================ exact comparisons (SymPy)
SYMBOLIC_TIMEOUT = 60.0
"""Time budget in seconds of each closed form of the model (``liecontrol._symbolic.closed_form``)."""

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

SYMBOLIC_METHOD = "the model's closed form from liecontrol._symbolic.closed_form, see the method note"

_FORM_MEMO: dict[tuple[str, float], tuple[Any, str | None, float]] = {}
LAW_NAMES = {"lin": "linearised law", "exact": "exact law", "free": "free law"}


def _compute_form(name: str, ctx: _Context, timeout: float) -> Any:
    """Compute the closed form ``name`` of :data:`FORMS` from the models (may raise ``SymbolicError``)."""
    from liecontrol._symbolic import SymbolicError, closed_form, closed_form_locus

    if name == "locus":
        lin, why = ctx.form("lin")
        if lin is None:
            raise SymbolicError(f"no closed form of the linearised law ({why})")
        return closed_form_locus(lin, "y", (0.05, 5.0), values={"lam": 1, "L": 1}, solve_for="ell**2*y**2")
    kind, _, law = name.partition(":")
    if kind in ("lin", "exact", "free"):
        system = {"lin": _system(LIN), "exact": _system(EXACT), "free": _free()}[kind]
        keep = ["y"] if kind == "free" else _KEEP_ELL
        return closed_form(system, list(WORDS), at=_AT0, params=_PAPER_LENGTHS, keep=keep, det=True,
                           timeout=timeout)
    if kind == "detM":
        chain = LinkChain(3, {"lin": LIN, "exact": EXACT}[law], length_names=_UNEQUAL,
                          angle_names=["alpha_m", "alpha_p"], field_names=["h_m", "h_p"])
        return closed_form(chain.system(), ca.det(chain.grand_resistance), at=_AT0,
                           keep=["mu", *_UNEQUAL, _KEEP_ELL], timeout=timeout)
    if kind == "h3u":
        system = {"lin": _system(LIN), "exact": _system(EXACT), "free": _free()}[law]
        keep = [*_UNEQUAL, "y" if law == "free" else _KEEP_ELL]
        return closed_form(system, "[h_m,h_p]", at=_AT0, keep=keep, timeout=timeout)
    raise KeyError(name)


def _memo_form(name: str, ctx: _Context) -> tuple[Any, str | None, float]:
    """``(value, None, seconds)`` or ``(None, reason, seconds)``; memoised per name and time budget (a failure
    too: trying again in the same process would spend the budget again)."""
    from liecontrol._symbolic import SymbolicError

    key = (name, float(SYMBOLIC_TIMEOUT))
    if key not in _FORM_MEMO:
        t0 = time.perf_counter()
        try:
            value, why = _compute_form(name, ctx, float(SYMBOLIC_TIMEOUT)), None
        except SymbolicError as exc:  # SimplificationTimeout included: the claim says it was not decided
            value, why = None, str(exc)
        _FORM_MEMO[key] = (value, why, time.perf_counter() - t0)
    return _FORM_MEMO[key]


def symbolic_timings() -> dict[str, float]:
    """Seconds spent on each closed form computed in this process (at the current :data:`SYMBOLIC_TIMEOUT`)."""
    return {name: v[2] for (name, budget), v in _FORM_MEMO.items() if budget == float(SYMBOLIC_TIMEOUT)}


def _symbols(*names: str) -> list[Any]:
    """Real SymPy symbols of these names (those of the closed forms: ``L``, ``lam``, ``y``, ``ell``, ``mu``, …)."""
    import sympy as sp

    return [sp.Symbol(n, real=True) for n in names]


def printed_sympy() -> dict[str, Any]:
    """The printed formulas in SymPy, from the same expressions as the NumPy ``printed_*`` functions:
    ``"h"`` (h1 … h5, columns), ``"p"``, ``"D"``, ``"det_M"`` (lengths ``L_m, L_0, L_p``), ``"h3_unequal"``,
    ``"lambda_star"``; in the symbols ``L, lam, y, ell, mu, L_m, L_0, L_p``."""
    import sympy as sp

    L, lam, y, ell, mu, Lm, L0, Lp = _symbols("L", "lam", "y", "ell", "mu", "L_m", "L_0", "L_p")
    return {
        "h": [sp.Matrix(row) for row in _printed_h_rows(lam, y, L, ell)],
        "p": _printed_p_of(lam, y, L, ell),
        "D": _printed_D_of(lam, y, L, ell),
        "det_M": _printed_det_M_of(Lm + L0 + Lp, ell, mu, sp.pi),
        "h3_unequal": sp.Matrix([printed_h3_unequal(Lm, L0, Lp), 0, 0, 0, 0]),
        "lambda_star": (sp.sqrt(97) - 1) / 8,
    }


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


def _undecided(ctx: _Context, *names: str) -> str | None:
    """Why the exact comparison could not be made (a closed form failed), or None."""
    for n in names:
        value, why = ctx.form(n)
        if value is None:
            return f"Exact comparison not decided symbolically: the closed form ({FORMS[n]}) failed: {why}."
    return None


def _sym_field(ctx: _Context, k: int) -> tuple[bool | None, str]:
    """h1, h2, h3 (k = 0, 1, 2) on both laws: printed − model cancels to 0; no y, no ℓ."""
    why = _undecided(ctx, "lin", "exact")
    if why:
        return None, why
    printed = printed_sympy()["h"][k]
    y, ell = _symbols("y", "ell")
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


def _sym_h45(ctx: _Context, k: int) -> tuple[bool | None, str]:
    """h4, h5: linearised law printed − model cancels to 0; exact law: x as printed, y and θ those of the free
    law."""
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


def _sym_detM(ctx: _Context) -> tuple[bool | None, str]:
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


def _sym_D(ctx: _Context) -> tuple[bool | None, str]:
    """printed D against the model's exact det[h1 … h5]: equal? their ratio; the det of the printed vectors."""
    import sympy as sp

    why = _undecided(ctx, "lin")
    if why:
        return None, why
    P = printed_sympy()
    L, lam, y, ell = _symbols("L", "lam", "y", "ell")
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
    L, lam, z, w = _symbols("L", "lam", "z", "w")
    f1 = 3 * (lam + 2) ** 3 * z - L**2 * (lam + 1) ** 3 * w
    f2 = 6 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22) * z - L**2 * (2 * lam + 3) * (lam + 2) ** 2 * w
    return f1, f2, z, w


def _sym_p(ctx: _Context) -> dict[str, Any]:
    """Exact facts about the printed p and the model's det[h1 … h5] (linearised law): the factorisation, one
    root in z = ℓ²y² per factor for every λ, where the two merge, the certified heights at λ = L = 1.

    Keys: ``text``; ``zeros_every_lam`` (True: p vanishes at some height for every λ > 0, proved; None:
    undecided); ``heights`` (the certified zeros at λ = L = 1, floats)."""
    import sympy as sp

    why = _undecided(ctx, "lin")
    if why:
        return {"text": why, "zeros_every_lam": None, "heights": []}
    P = printed_sympy()
    L, lam, y, ell = _symbols("L", "lam", "y", "ell")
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
            parts.append(f"the two heights coincide only at λ ≈ {_g(float(merge[0]), 6)} (the positive root of "
                         f"c₁ − c₂), where p ≥ 0 with a double zero")
        _, disc = sp.factor_list(sp.expand(_B(lam) ** 2 - 8 * _A(lam) * _C(lam)))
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
                     + f"; {len(heights)} root(s) in y ∈ [0.05, 5]: " + ", ".join(_g(v, 8) for v in heights)
                     + (f", each certified by interval arithmetic (a strict sign change of the factor over an "
                        f"interval of width ≤ {width:.0e})".replace("-", "−") if locus.certified
                        else ", NOT all certified"))
    return {"text": "; ".join(parts) + ".", "zeros_every_lam": zeros_every_lam if factored else None,
            "heights": heights}


def _sym_exact_det(ctx: _Context) -> tuple[bool | None, str]:
    """The exact law's det[h1 … h5] at s⁰: the stated closed form, free of y and ℓ, nonzero for λ, L > 0."""
    why = _undecided(ctx, "exact")
    if why:
        return None, why
    L, lam, y, ell = _symbols("L", "lam", "y", "ell")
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


def _sym_h3_unequal(ctx: _Context) -> tuple[bool | None, str]:
    why = _undecided(ctx, "h3u:lin", "h3u:exact", "h3u:free")
    if why:
        return None, why
    printed = printed_sympy()["h3_unequal"]
    y, ell = _symbols("y", "ell")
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


def _sym_lambda_star(ctx: _Context) -> tuple[bool | None, str]:
    import sympy as sp

    why = _undecided(ctx, "lin")
    if why:
        return None, why
    lam, = _symbols("lam")
    h3x = ctx.form("lin")[0].expr[0, 2]
    num = sp.fraction(sp.factor(sp.diff(h3x, lam)))[0]
    crit = [r for r in sp.solve(num, lam) if r.is_real and r > 0]
    ok = len(crit) == 1 and sp.simplify(crit[0] - printed_sympy()["lambda_star"]) == 0
    return ok, (f"Exact (SymPy; {SYMBOLIC_METHOD}): the derivative of the model's h3ₓ(λ) has numerator "
                + _sx(num) + ", whose positive roots are " + (", ".join(_sx(c) for c in crit) or "none")
                + (" = the printed λ*" if ok else " (NOT only the printed λ*)") + ".")


# ============================================================================ the claims
def _claim_h12(ctx: _Context, k: int) -> Claim:
    name = f"h{k + 1}"
    model_lin = ctx.aligned_words(LIN)[k]
    model_exact = ctx.aligned_words(EXACT)[k]
    printed = ctx.printed_aligned()[k]
    e_lin = _rel(model_lin, printed)
    e_exact = _rel(model_exact, printed)
    ref, sub = ctx.reference_aligned(LIN)
    e_ref = _rel(model_lin[:, :][_index(ctx, sub)], ref[k])
    ref_e, _ = ctx.reference_aligned(EXACT)
    e_ref_exact = _rel(model_exact[_index(ctx, sub)], ref_e[k])
    y_dep = max(_rel(model_lin[i], model_lin[j]) for i, j in _same_lam_pairs(ctx))
    at_ref = model_lin[_ref_index(ctx)]
    exact_ok, exact_text = _sym_field(ctx, k)
    agrees = max(e_lin, e_exact) <= TOL and exact_ok is not False
    field_name = ("h_m", "h_p")[k]
    paper = ("h1 = h⁽⁻¹⁾(s⁰) = (0, L/(2λ+4), −(3λ+4)/(λ+2)³, 1, 0)" if k == 0
             else "h2 = h⁽¹⁾(s⁰) = (0, −L/(2λ+4), −(3λ+4)/(λ+2)³, 0, 1)")
    evidence = (
        f"The model's field `{field_name}` evaluated at the aligned configuration s⁰ = (x, y, 0, 0, 0) on "
        f"{ctx.describe_aligned()}. Linearised law (eq. 136, the law of the theorem): max relative deviation from "
        f"the printed vector {_err(e_lin)}. Exact law: {_err(e_exact)} (at s⁰ every point is at distance y, so "
        f"both laws give the same fields). The vector does not depend on y: max relative change between heights "
        f"at equal λ, L is {_err(y_dep)}. Independent check: the printed force and torque densities integrated "
        f"in NumPy (48-node Gauss–Legendre, no CasADi/AD) give the same field to {_err(e_ref)} (linearised law) "
        f"and {_err(e_ref_exact)} (exact law) on {len(sub)} of the states. {exact_text}")
    return Claim(name, f"the control field {name} at the aligned configuration (proof of Theorem 1)", paper,
                 f"{_vec(at_ref)} at λ = 1, y = 2, L = 1", agrees, evidence)


def _index(ctx: _Context, sub: np.ndarray) -> np.ndarray:
    return np.array([int(np.flatnonzero(np.all(np.isclose(ctx.cases, c), axis=1))[0]) for c in sub])


def _ref_index(ctx: _Context) -> int:
    c = np.array([REF["L"], REF["lam"], REF["y"]])
    return int(np.flatnonzero(np.all(np.isclose(ctx.cases, c), axis=1))[0])


def _same_lam_pairs(ctx: _Context) -> list[tuple[int, int]]:
    pairs = []
    for i, a in enumerate(ctx.cases):
        for j, b in enumerate(ctx.cases):
            if j > i and a[0] == b[0] and a[1] == b[1]:
                pairs.append((i, j))
    return pairs


def _claim_h3(ctx: _Context) -> Claim:
    model_lin, model_exact = ctx.aligned_words(LIN)[2], ctx.aligned_words(EXACT)[2]
    printed = ctx.printed_aligned()[2]
    e_lin, e_exact = _rel(model_lin, printed), _rel(model_exact, printed)
    other = max(float(np.abs(model_lin[:, 1:]).max() / np.abs(model_lin[:, 0]).max()),
                float(np.abs(model_exact[:, 1:]).max() / np.abs(model_exact[:, 0]).max()))
    y_dep = max(_rel(model_lin[i], model_lin[j]) for i, j in _same_lam_pairs(ctx))
    ref, sub = ctx.reference_aligned(LIN)
    e_ref = _rel(model_lin[_index(ctx, sub)], ref[2])
    ref_e, _ = ctx.reference_aligned(EXACT)
    e_ref_e = _rel(model_exact[_index(ctx, sub)], ref_e[2])
    exact_ok, exact_text = _sym_field(ctx, 2)
    agrees = max(e_lin, e_exact) <= TOL and other <= 1e-12 and exact_ok is not False
    evidence = (
        f"The model's bracket `[h_m,h_p]` (automatic differentiation) at s⁰ on {ctx.describe_aligned()}. "
        f"Linearised law: max relative deviation from the printed vector {_err(e_lin)}; exact law {_err(e_exact)}. "
        f"The y and θ components relative to the x component: {_err(other)} (a displacement parallel to the "
        f"wall); max relative change with the height at equal λ, L: {_err(y_dep)} (independent of the distance "
        f"from the wall, as Remark 1 says). Independent check: the bracket of the NumPy reference fields by "
        f"complex-step differentiation agrees to {_err(e_ref)} (linearised) and {_err(e_ref_e)} (exact) on "
        f"{len(sub)} states. {exact_text}")
    at_ref = model_lin[_ref_index(ctx)]
    return Claim("h3", "h3 = [h⁽⁻¹⁾, h⁽¹⁾](s⁰) is a displacement parallel to the wall, independent of y (eq. "
                 "net_displ_x)", "h3 = (Lλ(2λ+3)/(λ+2)⁴, 0, 0, 0, 0)", f"{_vec(at_ref, 6)} at λ = 1, y = 2, L = 1 "
                 f"(5/81 = {_g(5 / 81, 6)})", agrees, evidence)


def _claim_h45(ctx: _Context, k: int) -> Claim:
    name = f"h{k + 1}"
    model_lin, model_exact = ctx.aligned_words(LIN)[k], ctx.aligned_words(EXACT)[k]
    printed = ctx.printed_aligned()[k]
    e_lin = _rel(model_lin, printed)
    e_exact = max(_rel(model_exact[i], printed[i]) for i in range(len(ctx.cases)))
    e_exact_min = min(_rel(model_exact[i], printed[i]) for i in range(len(ctx.cases)))
    ref, sub = ctx.reference_aligned(LIN)
    e_ref = _rel(model_lin[_index(ctx, sub)], ref[k])
    ref_e, _ = ctx.reference_aligned(EXACT)
    e_ref_e = _rel(model_exact[_index(ctx, sub)], ref_e[k])
    exact_ok, exact_text = _sym_h45(ctx, k)
    agrees = e_lin <= TOL and exact_ok is not False
    word = WORDS[k]
    paper = ("h4 = [h⁽¹⁾,[h⁽⁻¹⁾,h⁽¹⁾]](s⁰) = (−L²λ(4λ⁴+7λ³−18λ²−52λ−34)/(6(λ+2)⁷ℓy), "
             "Lλ²(ℓ²y²(18λ³+120λ²+228λ+132) − L²(2λ+3)(λ+2)²(2+ℓ))/(12ℓ²y²(λ+2)⁷), "
             "λ(3ℓ²y²(λ+2)³ − L²(λ+1)³(2+ℓ))/(ℓ²y²(λ+2)⁷), 0, 0)" if k == 3 else
             "h5 = [h⁽⁻¹⁾,[h⁽⁻¹⁾,h⁽¹⁾]](s⁰) = h4 with its x and θ components negated")
    evidence = (
        f"The model's depth-3 bracket `{word}` at s⁰ on {ctx.describe_aligned()}, linearised law (the law the "
        f"proof uses): max relative deviation from the printed vector {_err(e_lin)}. Independent check: the "
        f"bracket of the NumPy reference fields (complex-step Jacobians, then a fourth-order central difference "
        f"of step 1e-3) agrees to {_err(e_ref)} on {len(sub)} states. On the exact law the depth-3 brackets "
        f"differ from the printed (linearised) ones — the linearisation drops the C'' terms — by "
        f"{_err(e_exact_min)} to {_err(e_exact)} relative (the exact law's reference bracket agrees with the "
        f"exact model to {_err(e_ref_e)}); the printed formula is a statement about the linearised law only. "
        f"{exact_text}")
    at_ref = model_lin[_ref_index(ctx)]
    return Claim(name, f"the depth-3 bracket {name} at the aligned configuration (proof of Theorem 1)", paper,
                 f"{_vec(at_ref)} at λ = 1, y = 2, L = 1 (ℓ = log 400)", agrees, evidence)


def _claim_detM(ctx: _Context) -> Claim:
    g = ctx.g
    errs_lin, errs_exact, errs_ref = [], [], []
    length_sets = [(L, lam * L, L) for L in g["Ls"] for lam in g["lams"]] + list(g["lengths"])
    for lengths in length_sets:
        for y in g["ys"]:
            for mu in g["mus"]:
                q = [0.0, y, 0.0, 0.0, 0.0]
                printed = printed_det_M(lengths, y, mu=mu)
                errs_lin.append(abs(np.linalg.det(_model_M(LIN, q, lengths, mu=mu)) / printed - 1))
                errs_exact.append(abs(np.linalg.det(_model_M(EXACT, q, lengths, mu=mu)) / printed - 1))
    for lengths in length_sets[:4]:
        q = np.array([0.0, 2.0, 0.0, 0.0, 0.0])
        errs_ref.append(abs(np.linalg.det(ref_resistance(LIN, q, lengths)[:, :3])
                            / np.linalg.det(_model_M(LIN, q, lengths)) - 1))
    n = len(errs_lin)
    e_lin, e_exact, e_ref = max(errs_lin), max(errs_exact), max(errs_ref)
    at_ref = np.linalg.det(_model_M(LIN, [0, REF["y"], 0, 0, 0], (1.0, 1.0, 1.0)))
    exact_ok, exact_text = _sym_detM(ctx)
    evidence = (
        f"det of the model's grand resistance matrix M (the 3×3 block of the integrated densities) at "
        f"(x, y, 0, 0, 0) for {n} cases: lengths (L, λL, L) with λ ∈ {_list(g['lams'])}, L ∈ {_list(g['Ls'])} "
        f"and the unequal triples {', '.join(_vec(t, 3) for t in g['lengths'])}; y ∈ {_list(g['ys'])}; "
        f"μ ∈ {_list(g['mus'])}. Linearised law: max relative deviation from the printed value {_err(e_lin)}; "
        f"exact law {_err(e_exact)} (the same M at this configuration). Independent check: M from the NumPy "
        f"reference quadrature of the printed densities, det agrees with the model's to {_err(e_ref)}. "
        f"{exact_text}")
    return Claim("detM", "det M at the flat horizontal configuration (after eq. motion_GRM)",
                 "det M = 8π³μ³(L₋₁+L₀+L₁)⁵/(3ℓ³)",
                 f"{_g(at_ref, 6)} at L = λ = 1, y = 2, μ = 1 (printed formula: "
                 f"{_g(printed_det_M((1, 1, 1), REF['y']), 6)})",
                 bool(max(e_lin, e_exact) <= TOL and exact_ok is not False), evidence)


def _claim_D(ctx: _Context) -> Claim:
    H = ctx.aligned_words(LIN)  # (5, N, 5)
    det_model = np.linalg.det(np.moveaxis(H, 0, 1))
    det_printed_vectors = np.linalg.det(np.moveaxis(ctx.printed_aligned(), 0, 1))
    L, lam, y = ctx.cases.T
    D_printed = printed_D(lam, y, L)
    D_corr = corrected_D(lam, y, L)
    ratio = D_printed / det_model
    e_ratio = _relwise(ratio, -((lam + 2) ** 8))
    e_vectors = _relwise(det_model, det_printed_vectors)
    e_corr = _relwise(det_model, D_corr)
    e_printed = _relwise(det_model, D_printed)
    det_exact = np.linalg.det(np.moveaxis(ctx.aligned_words(EXACT), 0, 1))
    i = _ref_index(ctx)
    exact_ok, exact_text = _sym_D(ctx)
    agrees = e_printed <= 1e-6 and exact_ok is not False
    evidence = (
        f"det[h1 | h2 | h3 | h4 | h5] of the model's brackets at s⁰, linearised law, on {ctx.describe_aligned()}. "
        f"The printed D(λ) differs from it: printed/model = −(λ+2)⁸ to {_err(e_ratio)} relative on every state "
        f"(−6561 at λ = 1), and model = −p/(6(λ+2)¹⁸ℓ⁴y⁴) to {_err(e_corr)}. Independent check: the "
        f"determinant of the paper's own printed vectors h1 … h5 equals the model's to {_err(e_vectors)}, so the "
        f"printed vectors are right and the printed D does not follow from them; the polynomial p itself is "
        f"consistent (it is the numerator of the correct determinant). The sign is wrong as well: for p > 0 the "
        f"determinant is negative. Exact law: det[h1 … h5] = {_g(det_exact[i], 5)} at λ = 1, y = 2 (its depth-3 "
        f"brackets differ), relative spread over the heights at λ = 1: "
        f"{_err(_spread(det_exact, ctx, 1.0))} — essentially independent of y (exactly so: see `theorem`). "
        f"{exact_text}")
    return Claim("D", "the determinant of h1 … h5 at the aligned configuration (proof of Theorem 1)",
                 "D(λ) = p(λ, y)/(6(λ+2)¹⁰ℓ⁴y⁴) with the printed p(λ, y)",
                 f"det = −p/(6(λ+2)¹⁸ℓ⁴y⁴): {_g(det_model[i], 5)} at λ = 1, y = 2, L = 1 (printed D: "
                 f"{_g(D_printed[i], 5)})", bool(agrees), evidence)


def _spread(values: np.ndarray, ctx: _Context, lam: float) -> float:
    sel = (ctx.cases[:, 1] == lam) & (ctx.cases[:, 0] == 1.0)
    v = values[sel]
    return float((v.max() - v.min()) / np.abs(v).max())


def _det_roots(lam: float, L: float = 1.0) -> list[float]:
    """Heights where det[h1 … h5] of the linearised model at s⁰ changes sign (scan + root finding)."""
    lin = _system(LIN)
    scan = _SCAN
    det = np.linalg.det(np.moveaxis(_evaluate(lin, WORDS, _aligned(scan), _params(np.full(scan.size, lam), L)), 0, 1))
    p1 = {k: float(v[0]) for k, v in _params(lam, L).items()}

    def f(y):
        return float(np.linalg.det(lin.evaluate(list(WORDS), [0.0, y, 0.0, 0.0, 0.0], p1)))

    idx = np.flatnonzero(np.sign(det[:-1]) * np.sign(det[1:]) < 0)
    return [brentq(f, scan[i], scan[i + 1], xtol=1e-15, rtol=1e-15, maxiter=200) for i in idx]


def _claim_p_positive(ctx: _Context) -> Claim:
    band = ctx.band()
    dense = np.linspace(0.01, 100.0, 100000)
    disc = _B(dense) ** 2 - 8 * _A(dense) * _C(dense)
    rows, root_err = [], 0.0
    all_two = True
    for lam, b in band.items():
        if len(b["roots"]) != 2:
            all_two = False
            rows.append(f"λ = {_g(lam, 3)}: {len(b['roots'])} sign changes")
            continue
        y1, y2 = b["roots"]
        rows.append(f"λ = {_g(lam, 3)}: y ∈ ({_g(y1, 5)}, {_g(y2, 5)}) (y/r ∈ ({_g(y1 / R, 4)}, {_g(y2 / R, 4)}))")
        if len(b["printed_roots"]) == 2:
            root_err = max(root_err, max(abs(a - c) for a, c in zip(b["roots"], b["printed_roots"])))
        else:
            root_err = np.inf
    b1 = band.get(1.0)
    model_text = (f"p < 0 for {_g(b1['roots'][0], 5)} < y < {_g(b1['roots'][1], 5)} at λ = 1 (y/r ≈ "
                  f"{_g(b1['roots'][0] / R, 3)}–{_g(b1['roots'][1] / R, 3)}); "
                  + ("such a band for every λ tested" if all_two else "not for every λ tested")
                  if b1 and len(b1["roots"]) == 2 else "no band at λ = 1")
    exact = _sym_p(ctx)  # exact: p has a zero for every λ > 0 (or undecided)
    agrees = not any(len(b["roots"]) for b in band.values()) and disc.min() < 0 and exact["zeros_every_lam"] is not True
    lo = min(min(b["roots"]) for b in band.values() if b["roots"]) if any(b["roots"] for b in band.values()) else np.nan
    hi = max(max(b["roots"]) for b in band.values() if b["roots"]) if any(b["roots"] for b in band.values()) else np.nan
    roots_L2 = _det_roots(1.0, L=2.0)
    n_exact = sum(b["exact_sign_changes"] for b in band.values())
    spread = max(b["exact_det_spread"] for b in band.values())
    exact_text = (
        "Exact law, every fourth height of the same scan: the determinant "
        + ("has no sign change" if n_exact == 0 else f"changes sign {n_exact} times")
        + f" (its relative spread over all heights is ≤ {_err(spread)} per λ)"
        + (", so the band is an artefact of the linearisation (eq. 136)." if n_exact == 0 else "."))
    band_L2 = (f"L = 2, λ = 1: y/r ∈ ({_g(roots_L2[0] / R, 4)}, {_g(roots_L2[1] / R, 4)})" if len(roots_L2) == 2
               else f"L = 2, λ = 1: {len(roots_L2)} sign changes")
    evidence = (
        "p is quadratic in z = ℓ²y²: p ∝ 18C z² − 3B L²(2+ℓ) z + A L⁴(2+ℓ)² with the printed polynomials A, B, C "
        "in λ, so it has two positive roots in z/(2+ℓ) whenever B² > 8AC; "
        + (f"B² − 8AC > 0 at every λ of a dense grid on [0.01, 100] (min {_g(disc.min(), 3)}; "
           f"{_g(_B(1.0) ** 2, 7)} against {_g(8 * _A(1.0) * _C(1.0), 7)} at λ = 1), and z/(2+ℓ) grows with y "
           f"from 0 (y → r/2) to ∞, so p changes sign twice in y for every such λ. "
           if disc.min() > 0 else f"B² − 8AC ≤ 0 somewhere on [0.01, 100] (min {_g(disc.min(), 3)}). ")
        + f"On the model (linearised law, L = 1, r = {_g(R)}), det[h1 … h5] at s⁰ was scanned on "
        f"{b1['scan'][2] if b1 else 0} log-spaced heights in [{_g(b1['scan'][0] if b1 else 0, 3)}, "
        f"{_g(b1['scan'][1] if b1 else 0, 3)}] and its sign changes refined by root finding: " + "; ".join(rows) + ". "
        f"Independent check: these roots of the model's determinant equal the roots of the printed p to "
        f"{_err(root_err)} (absolute, in y). Between the roots p < 0; at the roots the depth-3 brackets do not "
        f"span (see `theorem`). The paper's reason — y ≫ r makes ℓ > 0 and the quartic term dominates — does not "
        f"hold: ℓ > 0 only needs y > r/2, and the band lies at y/r ∈ [{_g(lo / R, 3)}, {_g(hi / R, 3)}] over the λ "
        f"tested for L = 1 and moves with L ({band_L2}), inside the regime where the log law is used. " + exact_text
        + " " + exact["text"] + _heights_vs_scan(exact["heights"], b1))
    return Claim("p_positive", "p(λ, y) > 0 for y ≫ r, since it is dominated by the term quartic in ℓ (proof of "
                 "Theorem 1)", "p(λ, y) > 0 (hence D ≠ 0 and h1 … h5 span)", model_text, bool(agrees), evidence)


def _heights_vs_scan(heights: list[float], b1: dict | None) -> str:
    """The certified zeros (closed form) against those found numerically on the model, λ = 1."""
    if not heights or not b1 or len(b1["roots"]) != len(heights):
        return ""
    return (f" They equal the zeros found by the numeric scan of the model above to "
            f"{_err(max(abs(a - c) for a, c in zip(heights, b1['roots'])))} (absolute, in y).")


def _claim_theorem(ctx: _Context) -> Claim:
    g = ctx.g
    lin, exact = _system(LIN), _system(EXACT)
    n_points, failures, steps = 0, [], {}
    near, exact_grid, skipped = [], [], 0
    for lam in g["lams"]:
        p1 = {k: float(v[0]) for k, v in _params(lam).items()}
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
        f"states (x, y, 0.05, 0.04, −0.03) for λ ∈ {_list(g['lams'])}, y ∈ {_list(g['ys'])} (L = 1), plus the "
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
        f"of the proof is reported under `p_positive` and `D`. " + _sym_exact_det(ctx)[1])
    return Claim("theorem", "Theorem 1: for every λ > 0 the system (eq. control_sys) is locally controllable near "
                 "the aligned configuration parallel to the wall (θ, α⁽±¹⁾ ≈ 0)",
                 "locally controllable for every λ > 0; proof: h1 … h5 span since D ≠ 0 (p > 0)",
                 "locally controllable at every tested point (rank 5); depth 3 suffices except at the two roots of "
                 "p per λ, where depth 4 is needed", bool(agrees), evidence)


def _claim_h3_unequal(ctx: _Context) -> Claim:
    g = ctx.g
    lin, exact, free = _system(LIN), _system(EXACT), _free()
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
    exact_ok, exact_text = _sym_h3_unequal(ctx)
    agrees = max(errs.values()) <= TOL and other <= 1e-12 and exact_ok is not False
    evidence = (
        f"The model's `[h_m,h_p]` at (x, y, 0, 0, 0) for link lengths (L₋₁, L₀, L₁) ∈ "
        f"{', '.join(_vec(t, 3) for t in g['lengths'])} and y ∈ {_list(g['ys'])} ({n} evaluations): max relative "
        f"deviation of the x component from the printed formula {_err(errs[LIN])} (linearised law), "
        f"{_err(errs[EXACT])} (exact law), {_err(errs['free'])} (no wall); other components {_err(other)} "
        f"of the x component — parallel to the wall, independent of y and of the lengths' symmetry. Independent "
        f"check: the complex-step bracket of the NumPy reference fields agrees to {_err(e_ref)}; the printed "
        f"formula reduces to eq. net_displ_x for (L, λL, L) to {_err(e_special)}. {exact_text}")
    return Claim("h3_unequal", "for unequal links, h3 at the aligned configuration is parallel to the wall, "
                 "independent of y (Remark 1)",
                 "h3 = (L₀L₁L₋₁(L₁(L₀+L₁) + (L₀+L₁)L₋₁ + L₋₁²)/(L₀+L₁+L₋₁)⁴, 0, 0, 0, 0)",
                 f"{_vec(at_ref, 6)} for lengths (0.7, 1.3, 2), y = 2 (printed: {_g(printed_h3_unequal(*t0), 6)})",
                 bool(agrees), evidence)


def _claim_lambda_star(ctx: _Context) -> Claim:
    star = (np.sqrt(97.0) - 1.0) / 8.0
    found = {}
    for law in (LIN, EXACT):
        sysm = _system(law)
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
    exact_ok, exact_text = _sym_lambda_star(ctx)
    evidence = (
        f"The maximiser of the model's h3ₓ(λ) = [h_m,h_p]ₓ at (0, y, 0, 0, 0) (bounded scalar minimisation, "
        f"x-tolerance 1e-10, λ ∈ [0.5, 2]) for y ∈ {{0.5, 2, 10}} on the linearised and the exact law: max "
        f"|λ_max − (√97 − 1)/8| = {_err(err)}. Independent check: the maximiser of the printed closed form "
        f"Lλ(2λ+3)/(λ+2)⁴ is {_g(closed, 8)} (its derivative vanishes where 4λ² + λ − 6 = 0). The simulated "
        f"maximiser (Fig. 4 data) is under `fig4`. {exact_text}")
    return Claim("lambda_star", "the x displacement h3ₓ(λ) is maximal at λ* = (√97 − 1)/8 ≈ 1.10611",
                 "λ* = (√97 − 1)/8 ≈ 1.10611", f"{lam_lin:.6f} (linearised law, y = 2)",
                 bool(err <= 1e-6 and exact_ok is not False), evidence)


def _tilt_cases(ctx: _Context) -> list[tuple[float, float, float]]:
    g = ctx.g
    cases = []
    for lam in g["tilt_lams"]:
        for y in g["tilt_ys"]:
            for th in g["tilts"]:
                if y - (lam / 2 + 1) * abs(np.sin(th)) > 5 * R:  # clear of the wall
                    cases.append((lam, y, th))
    return cases


def _tilted(ctx: _Context, law: str) -> tuple[np.ndarray, np.ndarray]:
    key = f"tilted:{law}"
    if key not in ctx._cache:
        cases = np.array(_tilt_cases(ctx))
        lam, y, th = cases.T
        pts = _aligned(y)
        pts[:, 2] = th
        ctx._cache[key] = (cases, _evaluate(_system(law), ["[h_m,h_p]"], pts, _params(lam))[0])
    return ctx._cache[key]


def _claim_v(ctx: _Context) -> Claim:
    cases, h = _tilted(ctx, LIN)
    lam, y, th = cases.T
    v_model = np.hypot(h[:, 0], h[:, 1])
    vp, vc = printed_v(lam, y, th), corrected_v(lam, y, th)
    ratio = vp / v_model
    e_corr = _relwise(v_model, vc)
    at0 = printed_v(np.array(ctx.g["tilt_lams"]), 2.0, 0.0)
    e_at0 = _relwise(at0, np.array(ctx.g["tilt_lams"]) * (2 * np.array(ctx.g["tilt_lams"]) + 3))
    e_exp = float(np.max(np.abs(vp - printed_v_expansion(lam, y, th)) / v_model))
    _, he = _tilted(ctx, EXACT)
    v_exact = np.hypot(he[:, 0], he[:, 1])
    d_exact = _relwise(v_exact, v_model)
    sub = [c for c in cases if c[0] == 1.0][:3]
    e_ref = max(abs(np.hypot(*ref_bracket(LIN, np.array([0, c[1], c[2], 0, 0]), (1.0, c[0], 1.0))[:2])
                    / corrected_v(*c) - 1) for c in sub)
    k = _find(cases, (1.0, 2.0, 0.1))
    agrees = _relwise(v_model, vp) <= 1e-6
    evidence = (
        f"The norm of the model's first bracket `[h_m,h_p]` at the tilted straight states (0, y, θ0, 0, 0), "
        f"linearised law (the law of the section), for λ ∈ {_list(ctx.g['tilt_lams'])}, y ∈ "
        f"{_list(ctx.g['tilt_ys'])}, θ0 ∈ {_list(ctx.g['tilts'])} ({len(cases)} states clear of the wall). The "
        f"printed v is off by a large factor: printed/model ∈ [{_g(ratio.min(), 4)}, {_g(ratio.max(), 4)}]. "
        f"Moving the factor (λ+2)⁴ to multiply the whole denominator, v = Lλ(L²(3λ+4)(2λ²+5λ+4)sin²θ0 − "
        f"12(2λ+3)ℓ²y²)/((λ+2)⁴(L²(λ+2)²sin²θ0 − 12ℓ²y²)), matches the model to {_err(e_corr)}. Independent "
        f"checks: at θ0 = 0 the printed v is λ(2λ+3) (to {_err(e_at0)}), contradicting the paper's own eq. "
        f"net_displ_x, Lλ(2λ+3)/(λ+2)⁴; the printed expansion (which agrees with the model, `v_tilted_expansion`) "
        f"is not an expansion of the printed v (they differ by up to {_g(e_exp, 3)} times v); the norm of the "
        f"complex-step bracket of the NumPy reference fields equals the corrected v to {_err(e_ref)}. Exact law: "
        f"its ‖h3‖ differs from the linearised law's by up to {_err(d_exact)} relative at these tilts (the printed "
        f"v is neither).")
    return Claim("v_tilted", "the exact norm v of the displacement of a tilted straight swimmer after a small "
                 "stroke (section \"Swimmer tilted\")",
                 "v = Lλ(L²(3λ+4)(2λ²+5λ+4)sin²θ0 − 12(2λ+3)ℓ0²y0²)/(L²(λ+2)⁴sin²θ0(λ+2)² − 12ℓ0²y0²)",
                 f"{_g(v_model[k], 5)} at λ = 1, y = 2, θ0 = 0.1 (printed v: {_g(vp[k], 4)})"
                 if k is not None else _g(v_model[0], 5), bool(agrees), evidence)


def _find(cases: np.ndarray, c: tuple) -> int | None:
    idx = np.flatnonzero(np.all(np.isclose(cases, np.array(c)), axis=1))
    return int(idx[0]) if idx.size else None


def _claim_v_expansion(ctx: _Context) -> Claim:
    rs = np.array([1e-2, 1e-4, 1e-6, 1e-9, 1e-12])  # r → 0 at fixed y: ℓ = log(2y/r) → ∞, 1/ℓ² → 0
    slopes, slopes_exact, slopes_closed, ratios, at_ref = [], [], [], [], None
    lin, exact = _system(LIN), _system(EXACT)
    n = 0
    for lam in ctx.g["tilt_lams"]:
        for y in ctx.g["tilt_ys"]:
            for th in (0.1, 0.4):
                if y - (lam / 2 + 1) * abs(np.sin(th)) <= 5 * R:
                    continue
                pts = _aligned(np.full(rs.size, y))
                pts[:, 2] = th
                prm = {**_params(np.full(rs.size, lam)), "r": rs}
                v = np.linalg.norm(_evaluate(lin, ["[h_m,h_p]"], pts, prm)[0][:, :2], axis=1)
                ve = np.linalg.norm(_evaluate(exact, ["[h_m,h_p]"], pts, prm)[0][:, :2], axis=1)
                ell = _ell(y, rs)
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
        f"(r ∈ {_list(rs, 1)}), for λ ∈ {_list(ctx.g['tilt_lams'])}, y ∈ {_list(ctx.g['tilt_ys'])}, θ0 ∈ "
        f"{{0.1, 0.4}} ({n} curves): fitted order of |rest| in ℓ between {_g(min(slopes), 3)} and {_g(worst, 3)}, "
        f"i.e. O(ℓ⁻⁴) = o(1/ℓ²) as printed; the rest is at most {_g(max(ratios), 2)} of the 1/ℓ² term the "
        f"expansion keeps. Independent check: the printed expansion is the paper's own derivation, and the "
        f"corrected closed form of v (`v_tilted`) minus the expansion has the same order "
        f"({_g(min(slopes_closed), 3)} to {_g(max(slopes_closed), 3)}). Exact law: fitted "
        f"orders {_g(min(slopes_exact), 3)} to {_g(max(slopes_exact), 3)} — on the exact law the 1/ℓ² "
        f"coefficient is different, the expansion belongs to the linearised law.")
    return Claim("v_tilted_expansion", "v = λ(3L(2λ+3)y0² − L³sin²θ0(λ+1)³/ℓ0²)/(3(λ+2)⁴y0²) + o(1/ℓ0²) "
                 "(section \"Swimmer tilted\")", "v = λ(3L(2λ+3)y0² − L³sin²θ0(λ+1)³/ℓ0²)/(3(λ+2)⁴y0²) + o(1/ℓ0²)",
                 f"rest O(ℓ⁻⁴): fitted order {_g(at_ref, 3)} at λ = 1, y = 2, θ0 = 0.4", bool(agrees),
                 evidence)


def h3x0(lam, L: float = 1.0):
    return pf.h3_closed_form(lam, L)


def _norm_h3(law: str, lam: float, y: float, ths: np.ndarray) -> np.ndarray:
    pts = _aligned(np.full(ths.size, y))
    pts[:, 2] = ths
    return np.linalg.norm(_evaluate(_system(law), ["[h_m,h_p]"], pts, _params(np.full(ths.size, lam)))[0][:, :2],
                          axis=1)


def _claim_v_max(ctx: _Context) -> Claim:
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
    thr = ", ".join(f"{_g(t, 4)} (y = {_g(y)})" for y, t in threshold.items() if t is not None)
    evidence = (
        f"‖[h_m,h_p]‖ at (0, y, θ0, 0, 0) on 41 tilts θ0 ∈ [−0.5, 0.5] (those clear of the wall), λ ∈ "
        f"{_list(ctx.g['tilt_lams'])}, y ∈ {_list(ctx.g['tilt_ys'])}. Linearised law (the law of the section and "
        f"of its expansion): the maximum is at θ0 = 0 on "
        f"{'every' if lin_ok else 'not every'} curve (smallest margin {_g(min(g for *_, g in gaps[LIN]), 2)}), as "
        f"the printed expansion says (its θ0 term −L³sin²θ0(λ+1)³/ℓ² is ≤ 0). Exact law: "
        + (f"not so — for λ ∈ {_list(exact_bad)} the norm grows with |θ0| (maximum at the largest tilt); its "
           f"curvature at θ0 = 0 changes sign at λ ≈ {thr} (root finding on the model). Independent check: the "
           f"NumPy reference on the exact law gives ‖h3‖ = {_g(rb[0], 7)} at θ0 = 0 and {_g(rb[1], 7)} at "
           f"θ0 = 0.3 for λ = 2, y = 2. The claim holds for the linearised theory it is derived from; on the "
           f"exact law it holds only for λ below that threshold." if exact_bad else
           "the maximum is at θ0 = 0 on every curve too."))
    model = ("maximum at θ0 = 0 on the linearised law; on the exact law only for λ ≲ "
             f"{_g(threshold.get(2.0) or np.nan, 3)} (y = 2)" if exact_bad else "maximum at θ0 = 0 on both laws")
    return Claim("v_max_parallel", "at leading order the norm of the displacement is maximal when the swimmer is "
                 "parallel to the wall (section \"Swimmer tilted\")", "maximum at θ0 = 0 (at leading order)",
                 model, bool(agrees), evidence)


def _claim_no_rotation(ctx: _Context) -> Claim:
    res = {}
    for law in (LIN, EXACT):
        cases, h = _tilted(ctx, law)
        th = cases[:, 2]
        v = np.hypot(h[:, 0], h[:, 1])
        target = v[:, None] * np.column_stack([np.cos(th), np.sin(th), 0 * th, 0 * th, 0 * th])
        res[law] = float(np.max(np.abs(h - target).max(axis=1) / v))
    cases, h = _tilted(ctx, LIN)
    sub = [i for i, c in enumerate(cases) if c[0] == 1.0][:3]
    e_ref = 0.0
    for law in (LIN, EXACT):
        cases_l, h_l = _tilted(ctx, law)
        for i in sub:
            lam, y, th = cases_l[i]
            rb = ref_bracket(law, np.array([0, y, th, 0, 0]), (1.0, lam, 1.0))
            e_ref = max(e_ref, _rel(h_l[i], rb))
    n3 = pf.key_numbers(ctx.figures())["fig3"]
    agrees = max(res.values()) <= 1e-12
    evidence = (
        f"The model's `[h_m,h_p]` at the tilted straight states (0, y, θ0, 0, 0) for λ ∈ {_list(ctx.g['tilt_lams'])}, "
        f"y ∈ {_list(ctx.g['tilt_ys'])}, θ0 ∈ {_list(ctx.g['tilts'])} ({len(cases)} states): max |h3 − v(cos θ0, "
        f"sin θ0, 0, 0, 0)|/v: {_err(res[LIN])} on the linearised law (the law of the section) and "
        f"{_err(res[EXACT])} on the exact law — a translation along the swimmer's axis e⁽⁰⁾, no rotation, on both. "
        f"Independent check: the complex-step bracket of the NumPy reference fields agrees to {_err(e_ref)} on "
        f"{len(sub)} states per law. Numerics (exact law, Fig. 3 data): at ξ = {_g(n3['xi_small'])}, |Δθ| ≤ "
        f"{_g(n3['max_abs_dtheta_small'], 2)} on all tilts against {_g(n3['max_abs_dtheta_large'], 2)} at ξ = "
        f"{_g(n3['xi_large'])}: the rotation is a finite-ξ effect.")
    return Claim("no_rotation_tilted", "a tilted straight swimmer translates along its axis and does not rotate "
                 "(section \"Swimmer tilted\")", "h̄ = [h⁽⁻¹⁾, h⁽¹⁾](s^θ0) = (v cos θ0, v sin θ0, 0, 0, 0)",
                 "h3 = v(cos θ0, sin θ0, 0, 0, 0) to rounding on both laws", bool(agrees), evidence)


def _claim_tilted_controllable(ctx: _Context) -> Claim:
    counts = {}
    for law in (LIN, EXACT):
        n, bad, steps = 0, 0, set()
        for lam, y, th in _tilt_cases(ctx):
            if abs(th) > 0.3:
                continue
            rep = lc.rank_test(_system(law), [0.0, y, th, 0.0, 0.0],
                               params={k: float(v[0]) for k, v in _params(lam).items()}, max_depth=4)
            n += 1
            bad += not rep.bracket_generating
            steps.add(rep.step)
        counts[law] = (n, bad, steps)
    n, bad, steps = counts[LIN]
    ne, bade, stepse = counts[EXACT]
    evidence = (
        f"Rank test (depth raised up to 4) at the tilted straight states (0, y, θ0, 0, 0) with |θ0| ≤ 0.3, λ ∈ "
        f"{_list(ctx.g['tilt_lams'])}, y ∈ {_list(ctx.g['tilt_ys'])} ({n} states). Linearised law (the law of the "
        f"remark): {n - bad} bracket-generating, degree of nonholonomy "
        f"{', '.join(str(s) for s in sorted(steps, key=str))}. Exact law: {ne - bade} of {ne}, degree "
        f"{', '.join(str(s) for s in sorted(stepse, key=str))}. (The remark's continuity argument needs D ≠ 0 at "
        f"θ0 = 0, which fails at the two roots of p per λ; there the depth-4 brackets take over, see `theorem`.)")
    return Claim("tilted_controllable", "for small |θ0| the system stays controllable at the tilted configuration "
                 "(Remark after the tilted section)", "locally controllable for |θ0| small",
                 "bracket-generating at every tested tilt" if bad == 0 else
                 f"{bad} tested tilts not bracket-generating", bool(bad == 0 and n > 0), evidence)


def _claim_delta(ctx: _Context) -> Claim:
    straight = [([0, 2.0, 0, 0, 0], (1.0, 1.0, 1.0)), ([0, 0.8, 0, 0, 0], (0.9, 1.3, 1.1)),
                ([0, 5.0, 0.3, 0, 0], (1.0, 2.0, 1.0))]
    bent = [([0, 1.5, 0.25, 0.5, -0.7], (0.9, 1.3, 1.1)), ([0, 0.9, -0.2, 1.0, 0.4], (0.9, 1.3, 1.1)),
            ([0, 2.0, 0.0, 0.3, 0.3], (1.0, 1.0, 1.0)), ([0, 3.0, 0.1, -0.6, 0.2], (1.0, 0.5, 1.0))]
    e_straight, e_bent, e_corr, e_ref = 0.0, np.inf, 0.0, 0.0
    for q, lengths in straight + bent:
        m33 = _model_M(LIN, q, lengths)[2, 2]
        ref33 = ref_resistance(LIN, np.array(q, float), lengths)[2, 2]
        printed = printed_delta(q, lengths)
        e_corr = max(e_corr, abs(printed_delta(q, lengths, corrected=True) / m33 - 1))
        e_ref = max(e_ref, abs(ref33 / m33 - 1))
        if (q, lengths) in straight:
            e_straight = max(e_straight, abs(printed / m33 - 1))
        else:
            e_bent = min(e_bent, abs(printed / m33 - 1))
    q0, l0 = bent[0]
    m0, p0 = _model_M(LIN, q0, l0)[2, 2], printed_delta(q0, l0)
    agrees = e_bent <= 1e-6
    evidence = (
        f"The model's M₃₃ (torque per unit θ̇, linearised law) against the printed δₜ with G, K of eq. 136, at "
        f"{len(straight)} straight and {len(bent)} bent states with equal and unequal links. Straight (α = 0): "
        f"agreement to {_err(e_straight)}. Bent: the printed δₜ is off by at least {_g(e_bent, 2)} relative "
        f"(e.g. {_g(p0, 4)} against {_g(m0, 4)} at q = (0, 1.5, 0.25, 0.5, −0.7), lengths (0.9, 1.3, 1.1)). "
        f"Integrating the printed torque density gives the factor n⁽ⁱ⁾·(I − ½E⁽ⁱ⁾)n⁽⁰⁾ + n⁽⁰⁾·n⁽ⁱ⁾ = 2n⁽⁰⁾·n⁽ⁱ⁾ "
        f"where δₜ prints n⁽⁰⁾·(2I − ½E⁽ⁱ⁾)n⁽⁰⁾; the two agree only for α = 0. With 2n⁽⁰⁾·n⁽ⁱ⁾ the formula "
        f"matches the model to {_err(e_corr)}. Independent check: M₃₃ of the NumPy quadrature of the printed "
        f"densities equals the model's to {_err(e_ref)}. Nothing at the aligned configuration depends on this "
        f"(the models integrate the densities, not the assembled matrices).")
    return Claim("delta_t", "the entry δₜ = M₃₃ of the grand resistance matrix (after eq. total_force_torque)",
                 "δₜ = Σᵢ[(L₀²/4)(GᵢLᵢ + KᵢLᵢ²/2) n⁽⁰⁾·(I − ½E⁽ⁱ⁾)n⁽⁰⁾ + (L₀/2)σ*⁽ⁱ⁾(GᵢLᵢ²/2 + KᵢLᵢ³/3) "
                 "n⁽⁰⁾·(2I − ½E⁽ⁱ⁾)n⁽⁰⁾ + GᵢLᵢ³/3 + KᵢLᵢ⁴/4]",
                 f"M₃₃ = {_g(m0, 4)} at q = (0, 1.5, 0.25, 0.5, −0.7), lengths (0.9, 1.3, 1.1) (printed δₜ: "
                 f"{_g(p0, 4)}); equal for straight shapes", bool(agrees), evidence)


# ----------------------------------------------------------------------------- the numerical section
def _claim_fig2(ctx: _Context) -> Claim:
    n2 = pf.key_numbers(ctx.figures())["fig2"]
    d0, h3 = n2["delta_at_xi_min"], n2["h3"]
    agrees = n2["rel_error_x_at_xi_min"] < 1e-3 and 0.85 < n2["order"] < 1.15 and n2["max_shape_return"] < 1e-8
    c, obs = n2["first_order_coefficient"], n2["observed_first_order_at_xi_min"]
    d2 = ctx.figures()["fig2"]
    evidence = (
        f"Exact law (the law of the numerics), start (0, 2, 0, 0, 0), L = λ = 1, r = 0.01; the paper's "
        f"4-periodic control (commutator stroke of [h_m,h_p], segments of time 1) simulated with CVODES at "
        f"rtol 1e-13 for {d2['xi'].size} amplitudes ξ ∈ [{_g(d2['xi'].min())}, {_g(d2['xi'].max())}] (one "
        f"batched simulation). Δ = (x₄ − x₀)/ξ²: at ξ = {_g(n2['xi_min'])}, Δ = {_vec(d0, 8)} against h3 = "
        f"{_vec(h3, 8)} (relative error in x {_err(n2['rel_error_x_at_xi_min'])}); fitted order of |Δ − h3| on "
        f"ξ ∈ [2e-3, 5e-2]: {n2['order']:.2f}; the shape angles return to {_err(n2['max_shape_return'])}. "
        f"Independent check of the O(ξ) term: (Δ − h3)/ξ → (h4 + h5)/2 = {_vec(c, 4)} from the model's "
        f"depth-3 brackets; observed {_vec(obs, 4)} at the smallest ξ (only Δy is first order).")
    return Claim("fig2", "Fig. 2: the normalised displacement Δ converges to h3 as ξ → 0",
                 "Δ = h3 + (O(ξ), O(ξ), O(ξ), 0, 0)",
                 f"Δ(ξ = 1e-3) = {_vec(d0, 4)}, h3 = {_vec(h3, 4)}", bool(agrees), evidence)


def _claim_fig2_drift(ctx: _Context) -> Claim:
    n2 = pf.key_numbers(ctx.figures())["fig2"]
    dy, dth = n2["delta_at_xi_moderate"][1], n2["delta_at_xi_moderate"][2]
    lin = pf.normalised_displacement(0.1, pf.start(0.0), pf.paper_params(), LIN)
    c = n2["first_order_coefficient"]
    agrees = dy > 0 and dth < 0
    evidence = (
        f"Exact law (the law of the numerics), start (0, 2, 0, 0, 0), ξ = {_g(n2['xi_moderate'])}: Δy = "
        f"{_g(dy, 4)} > 0 (away from the wall) and Δθ = {_g(dth, 4)} < 0 (turning towards it). Independent "
        f"check: Δy ≈ ξ·(h4 + h5)_y/2 = {_g(0.1 * c[1], 4)} from the model's depth-3 brackets (the drift is the "
        f"O(ξ) term; h4 and h5 have opposite x and θ components, so Δθ is O(ξ²)). Linearised law, same run: Δy = "
        f"{_g(lin[1], 4)}, Δθ = {_g(lin[2], 4)} — the same signs.")
    return Claim("fig2_drift", "Fig. 2: at ξ ≈ 0.1 the swimmer parallel to the wall drifts away from it (Δy > 0) and "
                 "rotates towards it (Δθ < 0)", "Δy > 0, Δθ < 0 at ξ ≈ 0.1",
                 f"Δy = {_g(dy, 4)}, Δθ = {_g(dth, 4)} at ξ = 0.1", bool(agrees), evidence)


def _claim_fig3(ctx: _Context) -> Claim:
    n3 = pf.key_numbers(ctx.figures())["fig3"]
    tn, dn = np.array(n3["near_tilts"]), np.array(n3["dtheta_near"])
    wrong = tn[((tn > 0) & (dn <= 0)) | ((tn < 0) & (dn >= 0))]
    cross = n3["dtheta_zero_crossing"]
    lin = pf.tilt_sweep(n3["xi_large"], tn, LIN)[:, 2]
    cross_lin = pf.zero_crossing(tn, lin)
    signs = ", ".join(f"{_g(t, 2)}: {'+' if v > 0 else '−'}" for t, v in zip(tn, dn))
    agrees = wrong.size == 0
    evidence = (
        f"Exact law, ξ = {_g(n3['xi_large'])}, starts (0, 2, θ0, 0, 0), one batched simulation over θ0 ∈ "
        f"{_list(tn, 2)}; sign of Δθ per tilt: {signs}. Δθ(θ0 = 0) = {_g(n3['dtheta_at_zero'], 3)} < 0 — the "
        f"Fig. 2 claim, which the model confirms — so the zero of Δθ(θ0) is shifted to θ0 ≈ {_g(cross, 3)} "
        f"(linear interpolation), not at 0: on 0 < θ0 < {_g(cross, 2)} (the tilts closest to parallel) Δθ < 0, "
        + (f"e.g. θ0 = {', '.join(_g(t, 2) for t in wrong)}; " if wrong.size else "")
        + f"for θ0 < 0 and θ0 ≳ {_g(cross, 2)} the paper's reading holds. Linearised law, same ξ: zero at θ0 ≈ "
        f"{_g(cross_lin, 3)}. The statement holds only away from a thin band, and the band is implied by the "
        f"paper's own Fig. 2 claim (Δθ(0) < 0 and continuity).")
    return Claim("fig3", "Fig. 3: near parallel, at ξ = 0.1, Δθ > 0 for θ0 > 0 and Δθ < 0 for θ0 < 0",
                 "Δθ > 0 for θ0 > 0, Δθ < 0 for θ0 < 0 (nearly parallel)",
                 f"Δθ < 0 for 0 < θ0 < {_g(cross, 2)}; zero of Δθ(θ0) at θ0 ≈ {_g(cross, 3)}", bool(agrees), evidence)


def _claim_fig3_norm(ctx: _Context) -> Claim:
    n3 = pf.key_numbers(ctx.figures())["fig3"]
    d2 = ctx.figures()["fig2"]
    i_small, i_large = int(np.argmin(d2["xi"])), int(np.argmin(np.abs(d2["xi"] - 0.1)))
    norm_small = float(np.hypot(*d2["delta"][i_small, :2]))
    norm_large = float(np.hypot(*d2["delta"][i_large, :2]))
    agrees = (n3["min_norm_deficit_large"] > 0 and n3["max_abs_dtheta_large"] > n3["max_abs_dtheta_small"]
              and norm_large < norm_small)
    evidence = (
        f"Exact law, starts (0, 2, θ0, 0, 0) on {n3['n_tilts']} tilts θ0 ∈ [{_g(n3['theta_range'][0], 3)}, "
        f"{_g(n3['theta_range'][1], 3)}] (those clear of the wall): ‖Δx‖ at ξ = {_g(n3['xi_large'])} is smaller "
        f"than at ξ = {_g(n3['xi_small'])} on every tilt, by {_g(n3['min_norm_deficit_large'], 2)} to "
        f"{_g(n3['max_norm_deficit_large'], 2)}; max |Δθ| is {_g(n3['max_abs_dtheta_large'], 2)} against "
        f"{_g(n3['max_abs_dtheta_small'], 2)}. Independent check: at the small ξ, ‖Δx‖ follows ‖h3‖ of the "
        f"exact model to {_err(n3['max_norm_error_exact_small'])} and, on the linearised law, the linearised "
        f"model's ‖h3‖ to {_err(n3['max_norm_error_lin_small'])}.")
    return Claim("fig3_norm", "Fig. 3: the larger ξ = 0.1 gives smaller ‖Δx‖ and larger deviations of Δθ from 0",
                 "‖Δx‖(ξ = 0.1) < ‖Δx‖(ξ → 0); |Δθ| larger at ξ = 0.1",
                 f"‖Δx‖ = {_g(norm_large, 6)} at ξ = 0.1 against {_g(norm_small, 6)} at ξ = 1e-3 (θ0 = 0)",
                 bool(agrees), evidence)


def _claim_fig4(ctx: _Context) -> Claim:
    n4 = pf.key_numbers(ctx.figures())["fig4"]
    fine = pf.fig4(np.linspace(0.9, 1.3, 9))
    lam_max = float(fine["lam_max"])
    star = (np.sqrt(97.0) - 1.0) / 8.0
    scale = float(np.max(ctx.figures()["fig4"]["h3_paper"]))
    agrees = n4["max_dx_error"] < 1e-3 * scale and abs(lam_max - star) < 5e-3
    evidence = (
        f"Exact law, start (0, 2, 0, 0, 0), ξ = {_g(n4['xi'])}, {n4['n_lambda']} values λ ∈ "
        f"[{_g(n4['lambda_range'][0])}, {_g(n4['lambda_range'][1])}] (one batched simulation): max |Δx − "
        f"Lλ(2λ+3)/(λ+2)⁴| = {_err(n4['max_dx_error'])} (relative to the peak {_err(n4['max_dx_error'] / scale)}); "
        f"max |Δy| = {_g(n4['max_abs_dy'], 2)} (the O(ξ) drift), max |Δθ| = {_g(n4['max_abs_dtheta'], 2)}. The "
        f"model's h3ₓ equals the printed closed form to {_err(n4['max_model_h3_vs_closed_form'])} (the exact and "
        f"linearised laws have the same h3 at this configuration). Maximiser of the simulated Δx: "
        f"{_g(n4['lambda_max'], 6)} from the figure grid (largest sample {_g(n4['lambda_max_grid'], 4)}), "
        f"{_g(lam_max, 6)} from 9 simulations on [0.9, 1.3] (local polynomial fit); λ* = {_g(star, 6)}.")
    return Claim("fig4", "Fig. 4: the simulated Δx(λ) agrees closely with h3ₓ(λ) = Lλ(2λ+3)/(λ+2)⁴, maximal at λ*",
                 "Δx ≈ Lλ(2λ+3)/(λ+2)⁴, maximum at λ* ≈ 1.10611",
                 f"maximiser of simulated Δx: {lam_max:.4f}", bool(agrees), evidence)


# ============================================================================ public API
_ORDER: list[tuple[str, Callable[[_Context], Claim]]] = [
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
    ("v_tilted", _claim_v),
    ("v_tilted_expansion", _claim_v_expansion),
    ("v_max_parallel", _claim_v_max),
    ("no_rotation_tilted", _claim_no_rotation),
    ("tilted_controllable", _claim_tilted_controllable),
    ("fig2", _claim_fig2),
    ("fig2_drift", _claim_fig2_drift),
    ("fig3", _claim_fig3),
    ("fig3_norm", _claim_fig3_norm),
    ("fig4", _claim_fig4),
]

CLAIM_IDS = tuple(name for name, _ in _ORDER)


def check_claims(*, grid: str = "default", figures_dir: str | Path | None = None) -> list[Claim]:
    """Check every claim of the paper on the models; return the :class:`Claim` records (in paper order).

    Parameters
    ----------
    grid : {"quick", "default", "full"}
        Size of the parameter grids (:data:`GRIDS`) and of the figure grids
        (:data:`swimmers.paper_figures.GRIDS`).
    figures_dir : path, optional
        Also write Figs. 2–4 (PNG + CSV) there, from the same simulations.
    """
    ctx = _Context(grid)
    claims = [fn(ctx) for _, fn in _ORDER]
    if figures_dir is not None:
        pf.write_figures(figures_dir, ctx.fig_grid, data=ctx.figures())
    return claims


METHOD = (
    "Every claim below was evaluated at run time on the `swimmers` models of the Purcell three-link swimmer, "
    "which are built from the paper's model — link geometry (eq. 62), resistive-force densities (eqs. "
    "forcedensity, torquedensity), the wall drag law (eq. coefficients) and its linearisation (eq. 136, "
    "obtained by automatic differentiation) — and never from its assembled closed forms; the printed formulas "
    "are typed in as the reference. Brackets are computed by automatic differentiation in CasADi, rank tests "
    "with `liecontrol.rank_test`, and the numerics with the paper's 4-periodic stroke simulated by CVODES. The "
    "theory is checked on the linearised law (the law it is stated for) and the numerics on the exact law, each "
    "also on the other law where they differ. The independent check is a second implementation of the printed "
    "densities in NumPy (Gauss–Legendre quadrature, no CasADi or automatic differentiation) with brackets by "
    "complex-step and finite differences. Closed forms are also compared exactly: "
    "`liecontrol._symbolic.closed_form` evaluates the model's CasADi algorithm (the AD brackets included) in exact "
    "rational arithmetic at θ = α = 0, with ℓ = log(2y/r) kept as a symbol and L₋₁ = L₁ = L, L₀ = λL (or "
    "symbolic lengths), and SymPy cancels its difference with the printed formula (typed in from the same "
    "expressions as the numeric reference); no SymPy model is written by hand. Each closed form has a budget of "
    f"{SYMBOLIC_TIMEOUT:g} s; one that is not computed in time is reported as not decided symbolically and the "
    "numeric verdict stands, a printed formula that differs exactly makes `agrees` false. Defaults: L = 1, "
    "r = 0.01, μ = 1; `agrees` says whether the claim as printed holds on the model.")


def _md(text: Any) -> str:
    """Text for Markdown: ``*`` escaped (λ*, σ* are not emphasis)."""
    return str(text).replace("*", "\\*")


def _cell(text: Any) -> str:
    return _md(text).replace("|", "\\|").replace("\n", " ")


def render_markdown(claims: Sequence[Claim], *, grid: str = "default", docs: bool = False) -> str:
    """The Markdown page: title, method note, the table (id | claim | paper | model | agrees), the evidence.

    ``docs=True``: the page of the documentation (``docs/paper-claims.md``), which links to
    ``paper-check.md`` beside it; otherwise the report of :func:`reproduce`, which names the figure files.
    """
    g = GRIDS[grid]
    fig_grid = grid if grid in pf.GRIDS else "default"
    where = ("Generated by `python -m swimmers.paper --docs docs/paper-claims.md`; do not edit by hand. Background "
             "and the discussion of the disagreements: [paper-check.md](paper-check.md)." if docs else
             "Generated by `swimmers.paper.reproduce`; Figs. 2–4 of the paper are `fig2.png` … `fig4.png` (data in "
             "`fig2.csv` … `fig4.csv`) beside this file, the claims as JSON in `paper-check.json`.")
    lines = [
        f"# Paper claims: \"{TITLE}\"",
        "",
        f"{AUTHORS}. {where} Grid `{grid}`: λ ∈ {_list(g['lams'])}, y ∈ {_list(g['ys'])} (and the grids named in "
        f"the evidence); figure grid `{fig_grid}`.",
        "",
        METHOD,
        "",
        f"{sum(c.agrees for c in claims)} of {len(claims)} claims agree with the model.",
        "",
        "| id | claim | paper | model | agrees |",
        "|---|---|---|---|---|",
    ]
    for c in claims:
        model = c.model if isinstance(c.model, str) else _g(c.model, 6)
        lines.append(f"| `{c.id}` | {_cell(c.claim)} | {_cell(c.paper)} | {_cell(model)} | "
                     f"{'yes' if c.agrees else '**no**'} |")
    lines += ["", "## Evidence", ""]
    for c in claims:
        lines += [f"### `{c.id}` — {'agrees' if c.agrees else 'disagrees'}", "", f"Claim: {_md(c.claim)}.", "",
                  f"Paper: {_md(c.paper)}", "", _md(c.evidence), ""]
    return "\n".join(lines).rstrip() + "\n"


def to_json(claims: Sequence[Claim]) -> str:
    """``{"paper": …, "claims": [claim dicts]}`` as JSON text."""
    return json.dumps({"paper": PAPER_NAME, "claims": [c.to_dict() for c in claims]}, indent=2,
                      ensure_ascii=False) + "\n"


def reproduce(out_dir: str | Path, *, grid: str = "default") -> list[Claim]:
    """Check the claims and write ``paper-check.md``, ``paper-check.json`` and Figs. 2–4 (``fig2.png``,
    ``fig2.csv`` … ``fig4.csv``) into ``out_dir`` (created if needed); return the claims."""
    _check_grid(grid)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    claims = check_claims(grid=grid, figures_dir=out)
    (out / "paper-check.md").write_text(render_markdown(claims, grid=grid), encoding="utf-8")
    (out / "paper-check.json").write_text(to_json(claims), encoding="utf-8")
    return claims


PAPER = PaperCheck(
    name="purcell-wall",
    title=f"{TITLE} ({AUTHORS})",
    reproduce=reproduce,
    check_claims=check_claims,
    description="Theorem 1, the closed forms of the controllability section and the tilted swimmer, Figs. 2–4, "
                "checked on the swimmers models",
)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m swimmers.paper [-o DIR] [--docs FILE] [--grid quick|default|full]``."""
    parser = argparse.ArgumentParser(prog="python -m swimmers.paper",
                                     description=f"Check the claims of \"{TITLE}\" on the swimmers models.")
    parser.add_argument("-o", "--out", metavar="DIR", help="write paper-check.md, paper-check.json and the figures")
    parser.add_argument("--docs", metavar="FILE", help="write the Markdown page only (e.g. docs/paper-claims.md)")
    parser.add_argument("--grid", choices=list(GRIDS), default="default", help="grid size (default: default)")
    args = parser.parse_args(argv)
    if args.out:
        claims = reproduce(args.out, grid=args.grid)
        print(f"wrote paper-check.md, paper-check.json and figures to {args.out}/")
    else:
        claims = check_claims(grid=args.grid)
    if args.docs:
        Path(args.docs).write_text(render_markdown(claims, grid=args.grid, docs=True), encoding="utf-8")
        print(f"wrote {args.docs}")
    width = max(len(c.id) for c in claims)
    for c in claims:
        print(f"{c.id.ljust(width)}  {'agrees' if c.agrees else 'DISAGREES'}")
    times = symbolic_timings()
    if times:
        print(f"closed forms ({sum(times.values()):.1f} s): "
              + ", ".join(f"{name} {t:.2f} s" for name, t in times.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
