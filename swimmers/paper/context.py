"""The shared state of one check: the grids, the aligned cases, and the results several claims use
(the model's and the printed h1 … h5 there, the reference brackets, the figure data, the singular band,
the tilted states), each computed once per run; the closed forms through :func:`.exact.memoised_form`."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import brentq

import liecontrol as lc

from . import figures as pf
from ._format import fmt_num, fmt_set
from .exact import memoised_form
from .model import aligned_states, evaluate_words, length_params, system
from .printed import EXACT, LIN, R, WORDS, printed_h, printed_p
from .reference import ref_bracket, ref_bracket3, ref_fields

__all__ = ["GRIDS", "SCAN_HEIGHTS", "check_grid", "Context"]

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


def check_grid(grid: str) -> None:
    """Check a grid name of :data:`GRIDS`.

    Parameters
    ----------
    grid : str
        A grid name (``"quick"``, ``"default"``, ``"full"``).

    Returns
    -------
    None
    """
    if not isinstance(grid, str) or grid not in GRIDS:
        raise lc.InvalidInputError(f"unknown grid {grid!r}; choose one of {', '.join(map(repr, GRIDS))}")


SCAN_HEIGHTS = np.logspace(np.log10(0.6 * R), np.log10(5.0), 800)  # heights scanned for sign changes of det[h1 … h5]


class Context:
    """Grids, the cartesian product of the aligned cases and lazily computed shared results.

    Parameters
    ----------
    grid : {"quick", "default", "full"}
        A name of :data:`GRIDS`.
    """

    def __init__(self, grid: str) -> None:
        check_grid(grid)
        self.grid = grid
        self.g = GRIDS[grid]
        cases = [(L, lam, y) for L in self.g["Ls"] for lam in self.g["lams"] for y in self.g["ys"]]
        self.cases = np.array(cases)  # (N, 3): L, λ, y
        self._cache: dict[str, Any] = {}
        self.symbolic_seconds: dict[str, float] = {}  # wall time of each closed form used (when computed)

    def form(self, name: str) -> tuple[Any, str | None]:
        """The closed form ``name`` of :data:`FORMS` (a ``liecontrol.ClosedForm``, or the ``Locus``
        for ``"locus"``) and ``None``, or ``None`` and why it could not be computed (e.g. a
        ``SimplificationTimeout`` after :data:`SYMBOLIC_TIMEOUT` seconds). Computed once per run, and memoised
        for the process (:func:`symbolic_timings`).

        Parameters
        ----------
        name : str
            A key of :data:`~swimmers.paper.exact.FORMS`.

        Returns
        -------
        tuple
            ``(closed form, None)`` or ``(None, reason)``.
        """
        key = f"form:{name}"
        if key not in self._cache:
            self._cache[key] = memoised_form(name, self)
            self.symbolic_seconds[name] = self._cache[key][2]
        value, why, _ = self._cache[key]
        return value, why

    def describe_aligned(self) -> str:
        """The aligned cases of the run, as text for the evidence.

        Returns
        -------
        str
        """
        g = self.g
        return (f"λ ∈ {fmt_set(g['lams'])} × y ∈ {fmt_set(g['ys'])} × L ∈ {fmt_set(g['Ls'])} "
                f"({len(self.cases)} aligned states (x, y, 0, 0, 0), r = {fmt_num(R)})")

    def aligned_words(self, law: str) -> np.ndarray:
        """h1 … h5 of the model at every aligned case, shape (5, N, 5).

        Parameters
        ----------
        law : str
            ``"wall"`` (exact law) or ``"wall-linearized"`` (eq. 136).

        Returns
        -------
        numpy.ndarray
            Shape (5, N, 5).
        """
        key = f"aligned:{law}"
        if key not in self._cache:
            L, lam, y = self.cases.T
            self._cache[key] = evaluate_words(system(law), WORDS, aligned_states(y), length_params(lam, L))
        return self._cache[key]

    def printed_aligned(self) -> np.ndarray:
        """The printed h1 … h5 at every aligned case, shape (5, N, 5).

        Returns
        -------
        numpy.ndarray
            Shape (5, N, 5).
        """
        if "printed" not in self._cache:
            self._cache["printed"] = np.stack([printed_h(lam, y, L) for L, lam, y in self.cases], axis=1)
        return self._cache["printed"]

    def reference_aligned(self, law: str = LIN) -> tuple[np.ndarray, np.ndarray]:
        """Reference (NumPy) h1 … h5 at the aligned cases with L = 1 and the quick-grid λ, y, shape (5, n, 5),
        and those cases (n, 3).

        Parameters
        ----------
        law : str
            ``"wall"`` (exact law) or ``"wall-linearized"`` (eq. 136).

        Returns
        -------
        tuple of numpy.ndarray
        """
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
        """The figure data of the run, computed once.

        Returns
        -------
        dict
            The data of Figs. 2–4 (:func:`.figures.compute`).
        """
        if "figures" not in self._cache:
            self._cache["figures"] = pf.compute(self.fig_grid)
        return self._cache["figures"]

    @property
    def fig_grid(self) -> str:
        return self.grid if self.grid in pf.GRIDS else "default"

    def band(self) -> dict[float, dict[str, Any]]:
        """For each λ of the grid (L = 1): the heights where the model's det[h1 … h5] changes sign (linearised
        law), found on the model by a scan and root finding; the printed p's roots; rank tests there.

        Returns
        -------
        dict
            Per λ: roots, printed roots, rank reports, scan details.
        """
        if "band" in self._cache:
            return self._cache["band"]
        lin, exact = system(LIN), system(EXACT)
        scan, coarse = SCAN_HEIGHTS, SCAN_HEIGHTS[::4]
        out: dict[float, dict[str, Any]] = {}
        for lam in self.g["lams"]:
            det_lin = np.linalg.det(np.moveaxis(
                evaluate_words(lin, WORDS, aligned_states(scan), length_params(np.full(scan.size, lam))), 0, 1))
            det_exact = np.linalg.det(np.moveaxis(
                evaluate_words(exact, WORDS, aligned_states(coarse), length_params(np.full(coarse.size, lam))), 0, 1))
            p1 = {k: float(v[0]) for k, v in length_params(lam).items()}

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

    def tilt_cases(self) -> list[tuple[float, float, float]]:
        """The tilted straight states of the grid clear of the wall.

        Returns
        -------
        list of tuple
            ``(λ, y, θ0)`` for the grid's ``tilt_lams × tilt_ys × tilts`` whose lowest point stays above ``5r``.
        """
        g = self.g
        cases = []
        for lam in g["tilt_lams"]:
            for y in g["tilt_ys"]:
                for th in g["tilts"]:
                    if y - (lam / 2 + 1) * abs(np.sin(th)) > 5 * R:  # clear of the wall
                        cases.append((lam, y, th))
        return cases

    def tilted(self, law: str) -> tuple[np.ndarray, np.ndarray]:
        """The model's first bracket ``[h_m,h_p]`` at the tilted straight states of :meth:`tilt_cases`.

        Parameters
        ----------
        law : str
            ``"wall"`` or ``"wall-linearized"``.

        Returns
        -------
        cases : numpy.ndarray
            Shape (n, 3): ``λ, y, θ0``.
        brackets : numpy.ndarray
            Shape (n, 5).
        """
        key = f"tilted:{law}"
        if key not in self._cache:
            cases = np.array(self.tilt_cases())
            lam, y, th = cases.T
            pts = aligned_states(y)
            pts[:, 2] = th
            self._cache[key] = (cases, evaluate_words(system(law), ["[h_m,h_p]"], pts, length_params(lam))[0])
        return self._cache[key]
