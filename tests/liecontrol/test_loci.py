"""Singular loci against known ones.

References: the Martinet distribution f = (1, 0, y²/2), g = (0, 1, 0) has det(f, g, [f,g]) = −y, rank 2 at
depth 2 on the plane y = 0, restored at depth 3 by [g,[f,g]] = (0, 0, −1) (Bellaïche 1996, §2). The
linearised Purcell swimmer near a wall (paper eq. 136) loses rank at depth 3 where the paper's polynomial
p(λ, y) changes sign (λ = 1, L = 1, r = 0.01: y ≈ 0.19523 and 0.20270, see docs/paper-check.md); the exact law
does not. Both heights lie in one cell of the default grid y = 0.05:1.0 (21 points, Δy = 0.0475): the
adaptive refinement must find them. Synthetic planar systems f = (1, 0), g = (0, q(y)) have det(f, g) = q(y)
by construction (f = ∂x), so q with a double root, two roots 1e-4 apart or a positive minimum gives loci known
in closed form.
"""

from __future__ import annotations

import json

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

import liecontrol as lc
from liecontrol import BudgetError, ConvergenceError, ConvergenceWarning, InvalidInputError, rank_test
from liecontrol._loci import DEFAULT_WORK, POINT_OVERHEAD, LocusResult, singular_locus
from liecontrol._loci_refine import SAFETY, refine_lines


@pytest.fixture(scope="module")
def martinet():
    return lc.load_system("martinet")


@pytest.fixture(scope="module")
def lin():
    return lc.load_system("purcell-wall-linearized")


def paper_p(y, lam=1.0, L=1.0, r=0.01):
    """The paper's printed polynomial p(λ, y) (proof of Theorem 1), whose sign changes are the rank drops."""
    l = np.log(2 * y / r)
    return (
        L**2 * lam**4 * (2 * lam + 3)
        * (
            L**4 * (lam + 1) ** 3 * (lam + 2) ** 2 * (2 * lam + 3) * (2 + l) ** 2
            - 3 * L**2 * l**2 * y**2 * (2 + l)
            * (8 * lam**6 + 81 * lam**5 + 324 * lam**4 + 678 * lam**3 + 800 * lam**2 + 512 * lam + 140)
            + 18 * l**4 * y**4 * (lam + 2) ** 3 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22)
        )
    )


@pytest.mark.parametrize("ys", [np.linspace(-1.0, 1.3, 24), np.linspace(-1.0, 1.0, 21)])
def test_martinet_plane(martinet, ys):
    loc = singular_locus(martinet, {"y": ys}, at={"x": 0.4, "z": -1.0}, depth=2)
    assert isinstance(loc, LocusResult) and loc.measure == "det" and loc.words == ("f", "g", "[f,g]")
    np.testing.assert_allclose(loc.values, -ys, atol=1e-15)  # det(f, g, [f,g]) = −y
    assert len(loc) == 1
    (p,) = loc.points
    assert abs(p.coordinates["y"]) <= 1e-12
    np.testing.assert_allclose(p.state, [0.4, p.coordinates["y"], -1.0])
    assert p.rank == 2 and p.growth == (2, 2, 3) and p.step == 3 and p.restored
    assert p.restoring == ("[g,[f,g]]",)
    assert loc.roots.shape == (1, 1)


def test_martinet_plane_in_two_dimensions(martinet):
    xs = np.array([-1.0, 0.0, 2.5])
    loc = singular_locus(martinet, {"y": np.linspace(-0.7, 0.9, 9), "x": xs}, depth=2)
    assert loc.values.shape == (9, 3) and len(loc) == 3
    np.testing.assert_allclose(loc.roots[:, 0], 0.0, atol=1e-12)
    np.testing.assert_array_equal(loc.roots[:, 1], xs)
    assert all(p.restoring == ("[g,[f,g]]",) and p.growth == (2, 2, 3) for p in loc)


def test_martinet_with_the_singular_value_measure(martinet):
    loc = singular_locus(martinet, {"y": np.linspace(-1.0, 1.3, 24)}, depth=2, measure="svd")
    assert loc.measure == "svd" and len(loc) == 1
    assert abs(loc.points[0].coordinates["y"]) <= 1e-12
    assert loc.points[0].restoring == ("[g,[f,g]]",)


def test_more_words_than_states_uses_the_smallest_singular_value():
    # f = (1, 0), g = (0, x²): [f,g] = (0, 2x); at x = 0 depth 2 spans one direction, [f,[f,g]] = (0, 2) restores
    s = ca.SX.sym("s", 2)
    system = lc.DriftlessSystem(s, {"f": ca.vertcat(1, 0), "g": ca.vertcat(0, s[0] ** 2)}, state_names=["x", "y"])
    loc = singular_locus(system, {"x": np.linspace(-0.9, 1.1, 11)}, depth=2)
    assert loc.measure == "svd" and loc.words == ("f", "g", "[f,g]")
    assert len(loc) == 1
    p = loc.points[0]
    assert abs(p.coordinates["x"]) <= 1e-12
    assert p.rank == 1 and p.growth == (1, 1, 2) and p.restoring == ("[f,[f,g]]",)
    # the same rank drop of a system whose higher brackets never restore it: reported, not restored
    flat = lc.DriftlessSystem(s, {"f": ca.vertcat(1, 0), "g": ca.vertcat(0, s[1] ** 2)}, state_names=["x", "y"])
    loc = singular_locus(flat, {"y": np.linspace(-0.9, 1.1, 11)}, at={"x": 0.3}, depth=1)
    assert len(loc) == 1 and abs(loc.points[0].coordinates["y"]) < 1e-6
    assert not loc.points[0].restored and loc.points[0].restoring == ()


def test_linearised_purcell_swimmer_has_two_depth_3_roots(lin):
    loc = singular_locus(lin, {"y": np.linspace(0.15, 0.3, 31)}, depth=3)
    assert loc.measure == "det" and loc.words == ("h_m", "h_p", "[h_m,h_p]", "[h_m,[h_m,h_p]]", "[h_p,[h_m,h_p]]")
    roots = loc.roots[:, 0]
    assert roots.shape == (2,)
    # the paper's polynomial p, an independent closed form, vanishes at the same heights
    reference = [brentq(paper_p, 0.19, 0.2, xtol=1e-14), brentq(paper_p, 0.2, 0.21, xtol=1e-14)]
    np.testing.assert_allclose(roots, reference, atol=1e-10)
    np.testing.assert_allclose(roots, [0.19523, 0.20270], atol=1e-5)
    for p in loc:
        assert p.rank == 4 and p.growth == (2, 3, 4, 5) and p.step == 4 and p.restored
        assert p.restoring and all(lc.word_depth(lc.parse_word(w)) == 4 for w in p.restoring)
        assert rank_test(lin, p.state, depth=3).growth_vector == (2, 3, 4)


def test_exact_wall_law_has_no_depth_3_root():
    exact = lc.load_system("purcell-wall")
    loc = singular_locus(exact, {"y": np.linspace(0.15, 0.3, 31)}, depth=3)
    assert len(loc) == 0 and np.all(np.isfinite(loc.values))
    assert np.all(np.sign(loc.values) == np.sign(loc.values.flat[0]))
    assert "no point where the rank at depth 3 drops below 5 was found" in str(loc)
    assert loc.converged and loc.findings[0].startswith("no rank drop found on y in [0.15, 0.3]")


def test_outputs(martinet):
    loc = singular_locus(martinet, {"y": np.linspace(-1.0, 1.3, 24)}, depth=2)
    d = json.loads(json.dumps(loc.to_dict(), allow_nan=False))
    assert d["schema"] == "liecontrol.singular-locus/2" and d["depth"] == 2 and d["measure"] == "det"
    assert d["converged"] is True and d["conclusion"].startswith("1 rank drop(s) located on y in [-1, 1.3]")
    assert d["conclusion"] == "; ".join(d["findings"]) and len(d["lines"]) == 1
    line = d["lines"][0]
    assert line["conclusive"] and line["spacing"][1] == pytest.approx(0.1) and len(line["t"]) == len(line["values"])
    assert d["points"][0]["restoring"] == ["[g,[f,g]]"] and d["points"][0]["growth_vector"] == [2, 2, 3]
    text = str(loc)
    assert "rank 2 at depth 2, growth (2, 2, 3); restored at depth 3 by [g,[f,g]]" in text
    assert "1 point(s)" in repr(loc)


def test_invalid_samples_are_skipped(lin):
    loc = singular_locus(lin, {"y": np.concatenate([[0.001, 0.003], np.linspace(0.15, 0.3, 31)])}, depth=3)
    assert loc.invalid_points == 2 and np.isnan(loc.values[:2]).all() and len(loc) == 2


@pytest.mark.parametrize(
    "over, kwargs, match",
    [
        ({"w": [0.0, 1.0]}, {"depth": 2}, r"unknown axis 'w'.*state variables: x, y, z"),
        ({"x": [0.0], "y": [0.0], "z": [0.0]}, {"depth": 2}, "1 to 2 axes"),
        ({"y": [0.0, 1.0]}, {"depth": 0}, "depth"),
        ({"y": [0.0, 1.0]}, {"depth": 1}, "can never span"),
        ({"y": [0.0, 1.0]}, {"depth": 2, "measure": "qr"}, "measure"),
        ({"y": [0.0, 1.0]}, {"depth": 2, "xtol": -1.0}, "xtol"),
        ({"y": [0.0, 1.0]}, {"depth": 2, "tol": 0.0}, "tol"),
    ],
)
def test_bad_input(martinet, over, kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        singular_locus(martinet, over, **kwargs)


def test_no_spanning_point_is_reported():
    s = ca.SX.sym("s", 3)
    involutive = lc.DriftlessSystem(s, {"f": ca.vertcat(1, 0, 0), "g": ca.vertcat(0, 1, 0)})
    with pytest.raises(InvalidInputError, match="do not span at any valid sampled point"):
        singular_locus(involutive, {"s_1": [0.0, 1.0]}, depth=2)


# ---------------------------------------------------------------- adaptive refinement and what it shows


def planar(q, name: str = "planar") -> lc.DriftlessSystem:
    """f = (1, 0), g = (0, q(y)): det(f, g) = q(y), and the measure det/s² is q/max(1, |q|)."""
    s = ca.SX.sym("s", 2)
    return lc.DriftlessSystem(s, {"f": ca.vertcat(1, 0), "g": ca.vertcat(0, q(s[1]))}, state_names=["x", "y"],
                              name=name)


A = 0.3137  # between the samples 0.3 and 0.4 of the grid below
GRID = np.linspace(-1.0, 1.0, 21)


def test_default_grid_finds_both_linearised_heights(lin):
    # the measured failure: both heights in the cell [0.1925, 0.24] of the default grid, no sign change there
    ys = np.linspace(0.05, 1.0, 21)
    assert np.searchsorted(ys, 0.1952) == np.searchsorted(ys, 0.2027)
    loc = singular_locus(lin, {"y": ys}, depth=3)
    reference = [brentq(paper_p, 0.19, 0.2, xtol=1e-14), brentq(paper_p, 0.2, 0.21, xtol=1e-14)]
    np.testing.assert_allclose(loc.roots[:, 0], reference, atol=1e-10)
    assert loc.converged and all(p.rank == 4 and p.growth == (2, 3, 4, 5) for p in loc)
    (line,) = loc.lines
    assert line.conclusive and not line.unresolved and line.curvature_ratio >= SAFETY
    assert line.t.size > ys.size and line.evaluations <= loc.refine
    assert loc.findings[0] == "2 rank drop(s) located on y in [0.05, 1]"


def test_two_dimensional_slice_refines_every_line(lin):
    # the parameter r enters the paper's p only through log(2y/r): the heights move with r
    rs = [0.005, 0.02]
    loc = singular_locus(lin, {"y": np.linspace(0.05, 1.0, 21), "r": rs}, depth=3)
    assert loc.converged and len(loc.lines) == 2
    for r, line in zip(rs, loc.lines):
        ys = np.linspace(0.1, 0.3, 2001)
        change = np.flatnonzero(np.diff(np.sign(paper_p(ys, r=r))))
        assert change.size == 2
        reference = [brentq(paper_p, ys[i], ys[i + 1], args=(1.0, 1.0, r), xtol=1e-14) for i in change]
        got = loc.roots[loc.roots[:, 1] == r, 0]
        np.testing.assert_allclose(got, reference, atol=1e-10)
        assert line.coordinates == {"r": r}


def test_double_root_is_located_without_a_sign_change():
    loc = singular_locus(planar(lambda y: (y - A) ** 2), {"y": GRID}, depth=1)
    assert loc.converged and len(loc) == 1
    (p,) = loc.points
    assert abs(p.coordinates["y"] - A) < 1e-6 and p.rank == 1  # a double root: located to ~√ε
    (m,) = loc.lines[0].minima
    assert m.kind == "root" and m.bracket[0] <= A <= m.bracket[1]


def test_two_roots_closer_than_the_grid_are_bracketed():
    loc = singular_locus(planar(lambda y: (y - A) * (y - A - 1e-4)), {"y": GRID}, depth=1)
    assert loc.converged
    np.testing.assert_allclose(loc.roots[:, 0], [A, A + 1e-4], atol=1e-12)
    assert all(p.rank == 1 for p in loc)


def test_positive_minimum_is_shown_with_its_resolution():
    loc = singular_locus(planar(lambda y: (y - A) ** 2 + 1e-4), {"y": GRID}, depth=1)
    assert loc.converged and len(loc) == 0
    (line,) = loc.lines
    # the measure is q = (y − A)² + 1e-4 near A: smallest sampled value ≥ its true minimum 1e-4
    assert 1e-4 <= line.smallest[0] < 2e-4 and abs(line.smallest[1] - A) < 0.02
    assert line.curvature_ratio >= SAFETY and line.spacing[0] < 0.1
    text = str(loc)
    assert "no rank drop found on y in [-1, 1]" in text and "could be missed only where |d²m/dy²| exceeds" in text
    assert "INCONCLUSIVE" not in text


def test_no_root_far_from_zero_needs_no_refinement():
    loc = singular_locus(planar(lambda y: 1 + y**2), {"y": GRID}, depth=1)
    (line,) = loc.lines
    assert loc.converged and len(loc) == 0 and line.evaluations == 0
    # 8·min|m|/Δy² with the smallest |m| = 0.5 of a cell at the ends (m = q/q² = 1/q there): 8·0.5/0.01
    assert line.curvature_bound == pytest.approx(400.0)


def test_a_minimum_at_the_tolerance_is_inconclusive(monkeypatch, capsys):
    near = planar(lambda y: (y - A) ** 2 + 1e-7, "near")  # 1e-7 is within CLOSE_FACTOR = 100 of tol = 1e-8
    with pytest.warns(ConvergenceWarning, match="inconclusive"):
        loc = singular_locus(near, {"y": GRID}, depth=1)
    assert not loc.converged and len(loc) == 0
    (m,) = loc.lines[0].minima
    assert m.kind == "inconclusive" and abs(m.t - A) < 1e-6 and m.value == pytest.approx(1e-7, rel=1e-6)
    assert loc.findings[-1].startswith("INCONCLUSIVE") and "inconclusive" in repr(loc)
    assert json.loads(json.dumps(loc.to_dict()))["converged"] is False
    with pytest.raises(ConvergenceError):
        singular_locus(near, {"y": GRID}, depth=1, strict=True)
    # the command line prints the result and exits with status 3
    from liecontrol import cli

    monkeypatch.setattr("liecontrol._cli.maps.load_system", lambda name, **kw: near)
    assert cli.main(["singular-locus", "near", "--vary", "y=-1:1", "--depth", "1"]) == 3
    out, err = capsys.readouterr()
    assert "shown (inconclusive):" in out and err.startswith("liecontrol: error: the singular locus is inconclusive")


def test_spent_refinement_is_inconclusive(lin):
    with pytest.warns(ConvergenceWarning):
        loc = singular_locus(lin, {"y": np.linspace(0.05, 1.0, 21)}, depth=3, refine=0)
    (line,) = loc.lines
    assert not loc.converged and len(loc) == 0 and line.capped and line.unresolved
    assert any(a <= 0.1952 and 0.2027 <= b for a, b in line.unresolved)  # the cell that hides both heights
    assert "raise `refine`" in loc.findings[-1]


def test_stated_curvature_bound_holds_for_a_hidden_dip():
    # m = 1 − 1.5 exp(−((t − a)/w)²): two roots 2w√ln(1.5) apart, |m''| up to 3/w² = 3e6; samples miss the dip
    w = 1e-3

    def m(t):
        return 1 - 1.5 * np.exp(-(((np.asarray(t) - A) / w) ** 2))

    t0 = np.linspace(-1.0, 1.0, 21)
    (line,) = refine_lines([t0], [m(t0)], [{}], batch=lambda _, ts: m(ts), point=lambda _, t: float(m(t)),
                           decide=lambda *a: ("positive", ""), signed=True, refine=300, floor=1e-12, xtol=1e-14)
    if not line.roots:  # not found: then the stated bound must be below the true curvature (an honest guarantee)
        assert line.curvature_bound < 3 / w**2
    else:
        np.testing.assert_allclose(line.roots, A + np.array([-1, 1]) * w * np.sqrt(np.log(1.5)), atol=1e-12)


def test_random_root_clusters_are_all_found():
    # m = Π (t − r_i) with pairs of roots 1e-6 … 1e-1 apart, often three in one grid cell (one sign change):
    # every root is found, or the line says it is not conclusive
    rng = np.random.default_rng(1)
    t0 = np.linspace(-1.0, 1.0, 21)
    cases = [np.array([0.2030, 0.2032, 0.2036, 0.2416]), np.array([0.6273, 0.6502, 0.6504, 0.6515])]  # 3 in a cell
    for _ in range(60):
        centres = rng.uniform(-0.9, 0.9, rng.integers(1, 4))
        gaps = 10 ** rng.uniform(-6, -1, centres.size)
        cases.append(np.sort(np.concatenate([centres - gaps / 2, centres + gaps / 2])))
    for roots in cases:

        def m(t, roots=roots):
            return np.prod([np.asarray(t, float) - r for r in roots], axis=0)

        (line,) = refine_lines([t0], [m(t0)], [{}], batch=lambda _, ts: m(ts), point=lambda _, t: float(m(t)),
                               decide=lambda _, t, v, c: ("root" if abs(v) < 1e-13 else "positive", ""),
                               signed=True, refine=300, floor=1e-12, xtol=1e-14)
        found = np.array(line.roots)
        missed = [r for r in roots if not (found.size and np.min(np.abs(found - r)) < 1e-9)]
        assert not missed or not line.conclusive, (roots, found)
        if roots is cases[0] or roots is cases[1]:
            assert not missed and found.size == roots.size and line.conclusive


def test_triple_root_is_not_claimed_single():
    # (y − a)³ changes sign once, but no finite sampling tells it from three simple roots: inconclusive
    with pytest.warns(ConvergenceWarning):
        loc = singular_locus(planar(lambda y: (y - A) ** 3), {"y": GRID}, depth=1)
    assert not loc.converged and len(loc) == 1 and abs(loc.roots[0, 0] - A) < 1e-12
    (line,) = loc.lines
    assert all(a <= A + 1e-7 and b >= A - 1e-7 for a, b in line.unresolved)
    assert "not resolved by the curvature test" in loc.findings[-1]


def test_work_is_bounded_before_evaluating(lin):
    with pytest.raises(BudgetError, match=r"raise `max_work` \(--max-work") as err:
        singular_locus(lin, {"y": np.linspace(0.1, 0.3, 21)}, depth=3, max_work=1e6)
    cost = lin.evaluator.function(tuple(singular_locus(lin, {"y": [0.2, 0.3]}, depth=3).words)).n_instructions()
    assert err.value.estimate == pytest.approx((21 + 300) * (cost + POINT_OVERHEAD)) and err.value.budget == 1e6
    with pytest.raises(BudgetError, match="1000 point"):  # refused on the point count alone
        singular_locus(lin, {"y": np.linspace(0.1, 0.3, 1000), "r": np.linspace(0.01, 0.02, 1000)}, depth=3)
    assert DEFAULT_WORK == 2e9


def test_command_line_refuses_a_huge_grid_without_allocating_it(capsys):
    import tracemalloc

    from liecontrol import cli

    tracemalloc.start()
    try:
        status = cli.main(["singular-locus", "purcell-wall-linearized", "--vary", "y=0:1:10000000", "--depth", "3"])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    err = capsys.readouterr().err
    assert status == 2 and "--max-work" in err and "10000000" in err and err.count("\n") == 1
    assert peak < 8e6  # the 80 MB of the grid's axis were never allocated


def test_command_line_default_grid(capsys):
    from liecontrol import cli

    assert cli.main(["singular-locus", "purcell-wall-linearized", "--vary", "y=0.05:1.0", "--depth", "3"]) == 0
    out = capsys.readouterr().out
    assert "y=0.195226895256:" in out and "y=0.202701191923:" in out and "shown:" in out
    assert cli.main(["singular-locus", "purcell-wall-linearized", "--vary", "y=0.05:1.0", "--depth", "3",
                     "--refine", "-1"]) == 2
    assert cli.main(["singular-locus", "purcell-wall-linearized", "--vary", "y=0.05:1.0", "--depth", "3",
                     "--max-work", "0"]) == 2


def test_help_states_the_library_defaults(capsys):
    import re

    from liecontrol import cli
    from liecontrol._loci_refine import DEFAULT_REFINE

    with pytest.raises(SystemExit):
        cli.main(["singular-locus", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"(default {DEFAULT_REFINE};" in text and f"+ {POINT_OVERHEAD})" in text
    assert float(re.search(r"before evaluating \(default ([0-9.e+]+)\)", text).group(1)) == DEFAULT_WORK
