"""The model side: the swimmers systems of the paper's laws, the grand resistance matrix, and the helpers that
evaluate bracket words on batches of states with the paper's parametrisation of the link lengths."""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

import liecontrol as lc

from ..chain import LinkChain
from .printed import MU, R

__all__ = ["system", "model_M", "length_params", "evaluate_words", "aligned_states"]

_SYSTEMS: dict[str, lc.DriftlessSystem] = {}


def system(law: str = "wall") -> lc.DriftlessSystem:
    """The registered Purcell swimmer of a law, built once per process.

    Parameters
    ----------
    law : {"wall", "wall-linearized", "free"}
        The exact wall law (eq. coefficients), its linearisation (eq. 136), or no wall
        (the systems ``purcell-wall``, ``purcell-wall-linearized``, ``purcell-free``).

    Returns
    -------
    liecontrol.DriftlessSystem
    """
    if law not in _SYSTEMS:
        _SYSTEMS[law] = lc.load_system(f"purcell-{law}")
    return _SYSTEMS[law]


_M_FUNCTIONS: dict[str, tuple[ca.Function, tuple[str, ...]]] = {}


def model_M(law: str, q: Sequence[float], lengths: Sequence[float], r: float = R, mu: float = MU) -> np.ndarray:
    """The model's grand resistance matrix M (3×3) of the three-link chain with ``law``.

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
        Shape (3, 3).
    """
    if law not in _M_FUNCTIONS:
        ch = LinkChain(3, law, length_names=["L_m", "L_0", "L_p"])
        _M_FUNCTIONS[law] = (ca.Function("M", [ch.q, ch.p], [ch.grand_resistance]), ch.p_names)
    fn, names = _M_FUNCTIONS[law]
    values = {"L_m": lengths[0], "L_0": lengths[1], "L_p": lengths[2], "r": r, "mu": mu}
    return np.asarray(fn(np.asarray(q, float), [values[n] for n in names]))


def length_params(lams, Ls=1.0, r=R, mu=None) -> dict[str, np.ndarray]:
    """The paper's parametrisation ``L_m = L_p = L``, ``L_0 = λL`` (and ``r``, ``mu``) for a batch of λ.

    Parameters
    ----------
    lams : array_like
        Length ratios λ.
    Ls : float or array_like, optional
        Lengths of the outer links.
    r : float, optional
        Thickness of the links (``r = 0.01`` in the paper).
    mu : float, optional
        Viscosity.

    Returns
    -------
    dict of str to numpy.ndarray
    """
    lams = np.atleast_1d(np.asarray(lams, float))
    Ls = np.broadcast_to(np.asarray(Ls, float), lams.shape)
    out = {"L_m": Ls.copy(), "L_0": lams * Ls, "L_p": Ls.copy(), "r": np.full(lams.shape, r)}
    if mu is not None:
        out["mu"] = np.broadcast_to(np.asarray(mu, float), lams.shape).copy()
    return out


def evaluate_words(system: lc.DriftlessSystem, words, pts: np.ndarray, params: dict) -> np.ndarray:
    """Words on a batch: shape (K, N, 5) (one point is a batch of one).

    Parameters
    ----------
    system : liecontrol.DriftlessSystem
        The model.
    words : sequence of str
        Bracket words.
    pts : array_like
        States, shape (N, 5) (or one state).
    params : dict
        Parameter values (scalars or arrays of length N).

    Returns
    -------
    numpy.ndarray
        Shape (K, N, 5).
    """
    pts = np.atleast_2d(np.asarray(pts, float))
    params = {k: v for k, v in params.items() if k in system.param_names}
    if pts.shape[0] == 1:
        params = {k: float(np.asarray(v).ravel()[0]) for k, v in params.items()}
    out = system.evaluate(list(words), pts, params)
    return out if out.ndim == 3 else out[:, None, :]


def aligned_states(ys) -> np.ndarray:
    """The aligned states ``(0, y, 0, 0, 0)`` at the heights ``ys``.

    Parameters
    ----------
    ys : array_like
        Heights.

    Returns
    -------
    numpy.ndarray
        Shape (N, 5).
    """
    ys = np.atleast_1d(np.asarray(ys, float))
    pts = np.zeros((ys.size, 5))
    pts[:, 1] = ys
    return pts
