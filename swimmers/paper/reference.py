"""The independent reference: the paper's printed force and torque densities with either drag law, in plain
NumPy, integrated by Gauss–Legendre quadrature (no CasADi, no automatic differentiation); brackets of the
reference fields by complex-step differentiation (depth 2) and a fourth-order central difference of the
complex-step bracket (depth 3)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .printed import EXACT, LIN, MU, R, SIGMA_M, SIGMA_P, SIGMA_STAR, unit_vectors

__all__ = ["ref_resistance", "ref_fields", "ref_bracket", "ref_bracket3"]

_GL = np.polynomial.legendre.leggauss(48)


def ref_resistance(law: str, q: np.ndarray, lengths: Sequence[float], r: float = R, mu: float = MU) -> np.ndarray:
    """``[M | g⁻ g⁺]`` (3×5) from the printed densities (eqs. forcedensity, torquedensity) and the drag law
    (eq. coefficients: ``law="wall"``; eq. 136: ``"wall-linearized"``), 48-node Gauss–Legendre per link.

    Plain NumPy; ``q`` may be complex (complex-step differentiation: every operation is analytic).

    Parameters
    ----------
    law : str
        ``"wall"`` (exact law) or ``"wall-linearized"`` (eq. 136).
    q : array_like
        State ``(x, y, θ, α₋, α₊)`` (complex for complex-step differentiation where noted).
    lengths : sequence of float
        Link lengths ``(L₋₁, L₀, L₁)``.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).
    mu : float, optional
        Viscosity.

    Returns
    -------
    numpy.ndarray
        Shape (3, 5).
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
        ei, ni = unit_vectors(phi)
        n0 = unit_vectors(th)[1]
        if law == EXACT:
            d = y + SIGMA_M[i] * Ls[0] / 2 * np.sin(th) + SIGMA_P[i] * s * np.sin(phi)
            C = 4 * np.pi * mu / np.log(2 * d / r)
        elif law == LIN:
            l = np.log(2 * y / r)
            G = 2 * np.pi * mu / l * (2 - SIGMA_M[i] * Ls[0] * np.sin(th) / (y * l))
            K = -4 * np.pi * mu * SIGMA_P[i] * np.sin(phi) / (y * l**2)
            C = G + s * K
        else:
            raise ValueError(law)
        P = np.eye(2) - 0.5 * np.outer(ei, ei)  # I − E/2
        m0, m1, m2 = (np.sum(ws * C * s**k) for k in (0, 1, 2))  # ∫C, ∫Cs, ∫Cs²
        sm, sp, ss = SIGMA_M[i], SIGMA_P[i], SIGMA_STAR[i]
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
    """``(h⁻, h⁺)`` rows, shape (2, 5): ``[−M⁻¹ g ; e]`` of :func:`ref_resistance`.

    Parameters
    ----------
    law : str
        ``"wall"`` (exact law) or ``"wall-linearized"`` (eq. 136).
    q : array_like
        State ``(x, y, θ, α₋, α₊)`` (complex for complex-step differentiation where noted).
    lengths : sequence of float
        Link lengths ``(L₋₁, L₀, L₁)``.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).
    mu : float, optional
        Viscosity.

    Returns
    -------
    numpy.ndarray
        Shape (2, 5).
    """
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
    """``[h⁻, h⁺] = Dh⁺·h⁻ − Dh⁻·h⁺`` of the reference fields (complex-step Jacobians).

    Parameters
    ----------
    law : str
        ``"wall"`` (exact law) or ``"wall-linearized"`` (eq. 136).
    q : array_like
        State ``(x, y, θ, α₋, α₊)`` (complex for complex-step differentiation where noted).
    lengths : sequence of float
        Link lengths ``(L₋₁, L₀, L₁)``.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).
    mu : float, optional
        Viscosity.

    Returns
    -------
    numpy.ndarray
        Shape (5,).
    """
    f = ref_fields(law, np.asarray(q, float), lengths, r, mu)
    J = _cs_jacobians(law, q, lengths, r, mu)
    return J[1] @ f[0] - J[0] @ f[1]


def ref_bracket3(law: str, q: np.ndarray, lengths: Sequence[float], r: float = R, mu: float = MU,
                 h: float = 1e-3) -> np.ndarray:
    """``(h4, h5) = ([h⁺,[h⁻,h⁺]], [h⁻,[h⁻,h⁺]])`` of the reference fields, shape (2, 5): the Jacobian of
    :func:`ref_bracket` by a fourth-order central difference of step ``h``.

    Parameters
    ----------
    law : str
        ``"wall"`` (exact law) or ``"wall-linearized"`` (eq. 136).
    q : array_like
        State ``(x, y, θ, α₋, α₊)`` (complex for complex-step differentiation where noted).
    lengths : sequence of float
        Link lengths ``(L₋₁, L₀, L₁)``.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).
    mu : float, optional
        Viscosity.
    h : float, optional
        Step of the central difference.

    Returns
    -------
    numpy.ndarray
        Shape (2, 5).
    """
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
