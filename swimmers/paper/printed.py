"""The paper's setup and its printed formulas, typed in: NumPy functions and the same expressions in SymPy.

The ``printed_*`` functions evaluate the formulas as printed (and ``corrected_*`` the corrections the check
finds, docs/paper-check.md); :func:`printed_sympy` gives the same expressions as SymPy objects for the exact
comparisons. Nothing here uses the models.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["TITLE", "AUTHORS", "PAPER_NAME", "WORDS", "LIN", "EXACT", "R", "MU", "REF", "SIGMA_M", "SIGMA_P",
           "SIGMA_STAR", "ell_of", "printed_h", "printed_p", "printed_D", "corrected_D", "printed_det_M",
           "printed_h3_unequal", "printed_v", "corrected_v", "printed_v_expansion", "printed_delta", "unit_vectors",
           "p_coeff_A", "p_coeff_B", "p_coeff_C", "real_symbols", "printed_sympy"]

TITLE = "Purcell swimmer near a wall"
AUTHORS = "E. Micalizio, M. Morandotti, H. Shum, M. Zoppello"
PAPER_NAME = f"{TITLE} ({AUTHORS})"

WORDS = ("h_m", "h_p", "[h_m,h_p]", "[h_p,[h_m,h_p]]", "[h_m,[h_m,h_p]]")  # h1 … h5 of the paper
LIN, EXACT = "wall-linearized", "wall"
R, MU = 0.01, 1.0
REF = {"L": 1.0, "lam": 1.0, "y": 2.0}  # the paper's numerical setup, used for the table's "model" column


def ell_of(y, r=R):
    """ℓ = log(2y/r), the logarithm of the drag law.

    Parameters
    ----------
    y : float or array_like
        Height of the centre of the middle link above the wall.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).

    Returns
    -------
    numpy.ndarray
    """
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
    """h1 … h5 at ``(x, y, 0, 0, 0)`` as printed in the proof of Theorem 1 (rows), linearised law.

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.
    y : float or array_like
        Height of the centre of the middle link above the wall.
    L : float, optional
        Length of the outer links.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).

    Returns
    -------
    numpy.ndarray
        Shape (5, 5): h1 … h5 as rows.
    """
    return np.array(_printed_h_rows(lam, y, L, ell_of(y, r)), float)


def _printed_p_of(lam, y, L, l):
    """The printed p(λ, y) in ``ℓ = l`` (floats, arrays or SymPy symbols)."""
    return (L**2 * lam**4 * (2 * lam + 3) * (
        L**4 * (lam + 1) ** 3 * (lam + 2) ** 2 * (2 * lam + 3) * (2 + l) ** 2
        - 3 * L**2 * l**2 * y**2 * (2 + l) * p_coeff_B(lam)
        + 18 * l**4 * y**4 * (lam + 2) ** 3 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22)))


def printed_p(lam, y, L: float = 1.0, r: float = R):
    """The polynomial p(λ, y) as printed.

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.
    y : float or array_like
        Height of the centre of the middle link above the wall.
    L : float, optional
        Length of the outer links.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).

    Returns
    -------
    numpy.ndarray
    """
    lam, y = np.asarray(lam, float), np.asarray(y, float)
    return _printed_p_of(lam, y, L, ell_of(y, r))


def p_coeff_A(lam):  # p = L²λ⁴(2λ+3)(A(2+ℓ)² L⁴ − 3B L² (2+ℓ) z + 18 C z²), z = ℓ²y² (coefficients of the printed p)
    """The coefficient A(λ) of the printed p (in z = ℓ²y²).

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.

    Returns
    -------
    float or numpy.ndarray
    """
    return (lam + 1) ** 3 * (lam + 2) ** 2 * (2 * lam + 3)


def p_coeff_B(lam):
    """The coefficient B(λ) of the printed p.

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.

    Returns
    -------
    float or numpy.ndarray
    """
    return 8 * lam**6 + 81 * lam**5 + 324 * lam**4 + 678 * lam**3 + 800 * lam**2 + 512 * lam + 140


def p_coeff_C(lam):
    """The coefficient C(λ) of the printed p.

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.

    Returns
    -------
    float or numpy.ndarray
    """
    return (lam + 2) ** 3 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22)


def _printed_D_of(lam, y, L, l):
    """The printed D = p/(6(λ+2)¹⁰ℓ⁴y⁴) in ``ℓ = l`` (floats, arrays or SymPy symbols)."""
    return _printed_p_of(lam, y, L, l) / (6 * (lam + 2) ** 10 * l**4 * y**4)


def printed_D(lam, y, L: float = 1.0, r: float = R):
    """D(λ) = p(λ, y) / (6 (λ+2)¹⁰ ℓ⁴ y⁴) as printed.

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.
    y : float or array_like
        Height of the centre of the middle link above the wall.
    L : float, optional
        Length of the outer links.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).

    Returns
    -------
    numpy.ndarray
    """
    lam, y = np.asarray(lam, float), np.asarray(y, float)
    return _printed_D_of(lam, y, L, ell_of(y, r))


def corrected_D(lam, y, L: float = 1.0, r: float = R):
    """−p(λ, y) / (6 (λ+2)¹⁸ ℓ⁴ y⁴): the printed D with the factor −(λ+2)⁻⁸ (docs/paper-check.md).

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.
    y : float or array_like
        Height of the centre of the middle link above the wall.
    L : float, optional
        Length of the outer links.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).

    Returns
    -------
    numpy.ndarray
    """
    return -printed_p(lam, y, L, r) / (6 * (lam + 2) ** 18 * ell_of(y, r) ** 4 * np.asarray(y, float) ** 4)


def _printed_det_M_of(total, l, mu, pi):
    """The printed det M in ``ℓ = l``, ``total = L₋₁+L₀+L₁`` and the number ``pi`` (float or SymPy)."""
    return 8 * pi**3 * mu**3 * total**5 / (3 * l**3)


def printed_det_M(lengths: Sequence[float], y: float, r: float = R, mu: float = MU) -> float:
    """det M = 8π³μ³(L₋₁+L₀+L₁)⁵/(3ℓ³) at the flat horizontal configuration, as printed.

    Parameters
    ----------
    lengths : sequence of float
        Link lengths ``(L₋₁, L₀, L₁)``.
    y : float or array_like
        Height of the centre of the middle link above the wall.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).
    mu : float, optional
        Viscosity.

    Returns
    -------
    float
    """
    return float(_printed_det_M_of(float(sum(lengths)), float(ell_of(y, r)), mu, np.pi))


def printed_h3_unequal(Lm: float, L0: float, Lp: float) -> float:
    """x component of h3 for unequal lengths (Remark 1), as printed; the other components are 0.

    Parameters
    ----------
    Lm : float
        Length L₋₁.
    L0 : float
        Length L₀.
    Lp : float
        Length L₁.

    Returns
    -------
    float
    """
    return L0 * Lp * Lm * (Lp * (L0 + Lp) + (L0 + Lp) * Lm + Lm**2) / (L0 + Lp + Lm) ** 4


def printed_v(lam, y, th, L: float = 1.0, r: float = R):
    """The exact norm v of the tilted displacement as printed (section "Swimmer tilted").

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.
    y : float or array_like
        Height of the centre of the middle link above the wall.
    th : float or array_like
        Tilt θ0 of the straight swimmer.
    L : float, optional
        Length of the outer links.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).

    Returns
    -------
    numpy.ndarray
    """
    l, s2 = ell_of(y, r), np.sin(th) ** 2
    num = L * lam * (L**2 * (3 * lam + 4) * (2 * lam**2 + 5 * lam + 4) * s2 - 12 * (2 * lam + 3) * l**2 * y**2)
    return num / (L**2 * (lam + 2) ** 4 * s2 * (lam + 2) ** 2 - 12 * l**2 * y**2)


def corrected_v(lam, y, th, L: float = 1.0, r: float = R):
    """The printed v with its factor (λ+2)⁴ moved to multiply the whole denominator (docs/paper-check.md).

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.
    y : float or array_like
        Height of the centre of the middle link above the wall.
    th : float or array_like
        Tilt θ0 of the straight swimmer.
    L : float, optional
        Length of the outer links.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).

    Returns
    -------
    numpy.ndarray
    """
    l, s2 = ell_of(y, r), np.sin(th) ** 2
    num = L * lam * (L**2 * (3 * lam + 4) * (2 * lam**2 + 5 * lam + 4) * s2 - 12 * (2 * lam + 3) * l**2 * y**2)
    return num / ((lam + 2) ** 4 * (L**2 * s2 * (lam + 2) ** 2 - 12 * l**2 * y**2))


def printed_v_expansion(lam, y, th, L: float = 1.0, r: float = R):
    """The printed expansion of v in powers of 1/ℓ² (without the o(1/ℓ²) rest).

    Parameters
    ----------
    lam : float or array_like
        The length ratio λ = L₀/L.
    y : float or array_like
        Height of the centre of the middle link above the wall.
    th : float or array_like
        Tilt θ0 of the straight swimmer.
    L : float, optional
        Length of the outer links.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).

    Returns
    -------
    numpy.ndarray
    """
    l, s2 = ell_of(y, r), np.sin(th) ** 2
    return lam * (3 * L * (2 * lam + 3) * y**2 - L**3 * s2 * (lam + 1) ** 3 / l**2) / (3 * (lam + 2) ** 4 * y**2)


SIGMA_M = {-1: -1, 0: -1, 1: 1}  # σ₋
SIGMA_P = {-1: -1, 0: 1, 1: 1}  # σ₊
SIGMA_STAR = {-1: 1, 0: -1, 1: 1}  # σ*


def unit_vectors(phi):
    """Tangent and normal of a link at angle ``phi``.

    Parameters
    ----------
    phi : float
        Angle of the link.

    Returns
    -------
    tuple of numpy.ndarray
        ``(e, n)``.
    """
    return np.array([np.cos(phi), np.sin(phi)]), np.array([-np.sin(phi), np.cos(phi)])


def printed_delta(q: Sequence[float], lengths: Sequence[float], r: float = R, mu: float = MU,
                  corrected: bool = False) -> float:
    """δₜ (the entry M₃₃) as printed after eq. (total_force_torque), with G, K of eq. (136).

    ``corrected=True`` replaces the printed middle factor ``n⁽⁰⁾·(2I − ½E⁽ⁱ⁾)n⁽⁰⁾`` by ``2 n⁽⁰⁾·n⁽ⁱ⁾``,
    what integrating the printed torque density gives (docs/paper-check.md).

    Parameters
    ----------
    q : array_like
        State ``(x, y, θ, α₋, α₊)`` (complex for complex-step differentiation where noted).
    lengths : sequence of float
        Link lengths ``(L₋₁, L₀, L₁)``.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).
    mu : float, optional
        Viscosity.
    corrected : bool, optional
        Use the corrected middle factor.

    Returns
    -------
    float
    """
    x, y, th, am, ap = (float(v) for v in q)
    Ls = dict(zip((-1, 0, 1), (float(v) for v in lengths)))
    l = np.log(2 * y / r)
    out = 0.0
    for i in (-1, 0, 1):
        alpha = {-1: am, 0: 0.0, 1: ap}[i]
        G = 2 * np.pi * mu / l * (2 - SIGMA_M[i] * Ls[0] * np.sin(th) / (y * l))
        K = -4 * np.pi * mu * SIGMA_P[i] * np.sin(th + i * i * alpha) / (y * l**2)
        e, ni = unit_vectors(th + i * i * alpha)
        n0 = unit_vectors(th)[1]
        E, Li = np.outer(e, e), Ls[i]
        middle = 2 * n0 @ ni if corrected else n0 @ (2 * np.eye(2) - E / 2) @ n0
        out += (Ls[0] ** 2 / 4 * (G * Li + K * Li**2 / 2) * n0 @ (np.eye(2) - E / 2) @ n0
                + Ls[0] / 2 * SIGMA_STAR[i] * (G * Li**2 / 2 + K * Li**3 / 3) * middle
                + G * Li**3 / 3 + K * Li**4 / 4)
    return float(out)


def real_symbols(*names: str) -> list[Any]:
    """Real SymPy symbols of these names (those of the closed forms: ``L``, ``lam``, ``y``, ``ell``, ``mu``, …).

    Parameters
    ----------
    *names : str
        Symbol names.

    Returns
    -------
    list of sympy.Symbol
    """
    import sympy as sp

    return [sp.Symbol(n, real=True) for n in names]


def printed_sympy() -> dict[str, Any]:
    """The printed formulas in SymPy, from the same expressions as the NumPy ``printed_*`` functions:
    ``"h"`` (h1 … h5, columns), ``"p"``, ``"D"``, ``"det_M"`` (lengths ``L_m, L_0, L_p``), ``"h3_unequal"``,
    ``"lambda_star"``; in the symbols ``L, lam, y, ell, mu, L_m, L_0, L_p``.

    Returns
    -------
    dict
        SymPy expressions by name.
    """
    import sympy as sp

    L, lam, y, ell, mu, Lm, L0, Lp = real_symbols("L", "lam", "y", "ell", "mu", "L_m", "L_0", "L_p")
    return {
        "h": [sp.Matrix(row) for row in _printed_h_rows(lam, y, L, ell)],
        "p": _printed_p_of(lam, y, L, ell),
        "D": _printed_D_of(lam, y, L, ell),
        "det_M": _printed_det_M_of(Lm + L0 + Lp, ell, mu, sp.pi),
        "h3_unequal": sp.Matrix([printed_h3_unequal(Lm, L0, Lp), 0, 0, 0, 0]),
        "lambda_star": (sp.sqrt(97) - 1) / 8,
    }
