"""Closed forms of the Purcell swimmer at the aligned configuration θ = α = 0, against the paper.

Paper: "Purcell swimmer near a wall" (Micalizio, Morandotti, Shum, Zoppello),
proof of Theorem 1: h1 … h5 (the words h_m, h_p, [h_m,h_p], [h_p,[h_m,h_p]],
[h_m,[h_m,h_p]]) for the linearised law, det M, and D(λ) = det(h1 … h5)
printed as p(λ, y)/(6(λ+2)¹⁰ℓ⁴y⁴), with L₋₁ = L₁ = L, L₀ = λL and
ℓ = log(2y/r). The printed formulas are those of ``tests/swimmers/test_purcell.py``
(``paper_h``, ``paper_p``) written in SymPy.

The closed forms are computed from the model (``liecontrol.closed_form``:
the CasADi algorithm of the AD brackets evaluated in exact rational
arithmetic) and compared symbolically: the difference with a printed formula
simplifies to 0, or the exact discrepancy is pinned down. Simplification
times are printed (``pytest -s``) and recorded as test properties. The
closed forms of h1 … h5 of the three laws are the claims table's
(``swimmers.paper``, memoised per process: the suite computes them once);
the printed formulas here are typed in separately from ``swimmers.paper``'s.
"""

import time

import casadi as ca
import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq

import liecontrol as lc
from liecontrol.symbolic import SimplificationTimeout, closed_form, closed_form_locus
from swimmers.paper import context
from swimmers.chain import LinkChain

WORDS = ["h_m", "h_p", "[h_m,h_p]", "[h_p,[h_m,h_p]]", "[h_m,[h_m,h_p]]"]  # h1 … h5 of the paper
ALIGNED = {"theta": 0, "alpha_m": 0, "alpha_p": 0}
PAPER_LENGTHS = {"L_m": "L", "L_0": "lam*L", "L_p": "L"}
ELL = {"ell": "log(2*y/r)"}
TIMES: dict[str, float] = {}

L, lam, y, ell = sp.symbols("L lam y ell", real=True)


def paper_h():
    """h1 … h5 as printed in the proof of Theorem 1 (columns), in SymPy."""
    h1 = [0, L / (2 * lam + 4), (-3 * lam - 4) / (lam + 2) ** 3, 1, 0]
    h2 = [0, -L / (2 * lam + 4), (-3 * lam - 4) / (lam + 2) ** 3, 0, 1]
    h3 = [L * lam * (2 * lam + 3) / (lam + 2) ** 4, 0, 0, 0, 0]
    a = -(L**2) * lam * (4 * lam**4 + 7 * lam**3 - 18 * lam**2 - 52 * lam - 34) / (6 * (lam + 2) ** 7 * ell * y)
    b = (
        L * lam**2
        * (ell**2 * y**2 * (18 * lam**3 + 120 * lam**2 + 228 * lam + 132) - L**2 * (2 * lam + 3) * (lam + 2) ** 2 * (2 + ell))
        / (12 * ell**2 * y**2 * (lam + 2) ** 7)
    )
    c = lam * (3 * ell**2 * y**2 * (lam + 2) ** 3 - L**2 * (lam + 1) ** 3 * (2 + ell)) / (ell**2 * y**2 * (lam + 2) ** 7)
    return [sp.Matrix(h1), sp.Matrix(h2), sp.Matrix(h3), sp.Matrix([a, b, c, 0, 0]), sp.Matrix([-a, b, -c, 0, 0])]


def paper_p():
    """The polynomial p(λ, y) as printed."""
    return (
        L**2 * lam**4 * (2 * lam + 3)
        * (
            L**4 * (lam + 1) ** 3 * (lam + 2) ** 2 * (2 * lam + 3) * (2 + ell) ** 2
            - 3 * L**2 * ell**2 * y**2 * (2 + ell)
            * (8 * lam**6 + 81 * lam**5 + 324 * lam**4 + 678 * lam**3 + 800 * lam**2 + 512 * lam + 140)
            + 18 * ell**4 * y**4 * (lam + 2) ** 3 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22)
        )
    )


def paper_D():
    return paper_p() / (6 * (lam + 2) ** 10 * ell**4 * y**4)


def _timed(key, record_property, **kwargs):
    form = closed_form(**kwargs)
    TIMES[key] = form.seconds
    record_property(f"seconds_{key}", round(form.seconds, 3))
    print(f"\nclosed form {key}: {form.seconds:.2f} s ({', '.join(f'{k} {v:.2f}' for k, v in form.timings.items())})")
    return form


def is_zero(expr):
    """A rational expression (or every entry of a matrix) cancels to 0."""
    if isinstance(expr, sp.MatrixBase):
        return all(is_zero(e) for e in expr)
    return sp.cancel(sp.together(expr)) == 0


def shared_form(name):
    """A closed form of the claims table (``swimmers.paper.FORMS``), memoised there for the process, so the suite
    computes each once (here, when this module runs first). ``"lin"`` is
    ``closed_form(load_system("purcell-wall-linearized"), WORDS, at=ALIGNED, params=PAPER_LENGTHS, keep=ELL,
    det=True)``, ``"exact"`` the same for ``"purcell-wall"``, ``"free"`` for ``"purcell-free"`` with
    ``keep=["y"]`` (``swimmers.paper.exact._compute_form``); the symbols and definitions are checked below."""
    form, why = context.Context("quick").form(name)
    assert form is not None, why
    return form


@pytest.fixture(scope="module")
def lin_form():
    form = shared_form("lin")
    TIMES["linearized"] = form.seconds
    return form


@pytest.fixture(scope="module")
def free_form():
    form = shared_form("free")
    assert set(form.symbols) == {"L", "lam", "y"} and not form.definitions
    return form


# ----------------------------------------------------------------------- linearised law


def test_linearized_closed_forms_are_exact_and_verified(lin_form, record_property):
    record_property("seconds_linearized", round(lin_form.seconds, 3))
    print(f"\nlinearised law, h1 … h5 and det: {lin_form.seconds:.2f} s ({lin_form.timings})")
    assert lin_form.exact
    assert lin_form.verified is not None and lin_form.verified < 1e-12
    assert set(lin_form.symbols) == {"L", "lam", "y", "ell"}
    assert lin_form.definitions == {ell: sp.log(200 * y)}  # r = 1/100 (default)
    assert lin_form.seconds < 60


def test_h1_to_h5_equal_the_printed_formulas(lin_form):
    for k, printed in enumerate(paper_h()):
        assert is_zero(lin_form.column(k) - printed), WORDS[k]


def test_h3_closed_form(lin_form):
    h3 = lin_form.column(2)
    assert sp.simplify(h3[0] - L * lam * (2 * lam + 3) / (lam + 2) ** 4) == 0
    assert list(h3[1:]) == [0, 0, 0, 0]
    assert h3[0].free_symbols == {L, lam}  # no y, no ℓ: h3 does not feel the wall


def test_det_M_at_the_aligned_configuration():
    chain = LinkChain(3, "wall-linearized", length_names=["L_m", "L_0", "L_p"], angle_names=["alpha_m", "alpha_p"],
                      field_names=["h_m", "h_p"])
    system = chain.system()
    form = closed_form(system, ca.det(chain.grand_resistance), at=ALIGNED, params=PAPER_LENGTHS, keep=["mu", ELL])
    mu = sp.Symbol("mu", real=True)
    printed = 8 * sp.pi**3 * mu**3 * (L + lam * L + L) ** 5 / (3 * ell**3)
    assert is_zero(form.expr[0] - printed)
    assert form.exact and form.verified < 1e-12


def test_D_is_minus_p_over_lambda_plus_2_to_the_18(lin_form):
    """det[h1 … h5] = −p/(6(λ+2)¹⁸ℓ⁴y⁴): the printed D = p/(6(λ+2)¹⁰ℓ⁴y⁴) is off by the factor −(λ+2)⁸."""
    D = lin_form.det
    assert is_zero(D + paper_p() / (6 * (lam + 2) ** 18 * ell**4 * y**4))
    assert sp.factor(sp.cancel(paper_D() / D)) == -((lam + 2) ** 8)
    # the determinant of the printed vectors is the model's: the vectors are right, the printed D is not
    assert is_zero(sp.Matrix.hstack(*paper_h()).det(method="berkowitz") - D)


def test_p_factors_into_two_quadratics_in_z(lin_form):
    """p = L²λ⁴(2λ+3)·(3(λ+2)³z − L²(λ+1)³(2+ℓ))·(6(3λ³+20λ²+38λ+22)z − L²(2λ+3)(λ+2)²(2+ℓ)), z = ℓ²y²:
    D vanishes exactly where the y or the θ component of h4 does."""
    z = ell**2 * y**2
    f1 = 3 * (lam + 2) ** 3 * z - L**2 * (lam + 1) ** 3 * (2 + ell)
    f2 = 6 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22) * z - L**2 * (2 * lam + 3) * (lam + 2) ** 2 * (2 + ell)
    assert sp.expand(paper_p() - L**2 * lam**4 * (2 * lam + 3) * f1 * f2) == 0
    h4 = lin_form.column(3)
    assert is_zero(h4[1] - L * lam**2 * f2 / (12 * ell**2 * y**2 * (lam + 2) ** 7))
    assert is_zero(h4[2] - lam * f1 / (ell**2 * y**2 * (lam + 2) ** 7))


def test_singular_heights_of_the_depth_3_determinant(lin_form):
    """λ = 1, L = 1, r = 0.01: D = 0 at y ≈ 0.19523 and y ≈ 0.20270 (certified), and nowhere else on [0.05, 5]."""
    locus = closed_form_locus(lin_form, "y", (0.05, 5.0), values={"lam": 1, "L": 1}, solve_for="ell**2*y**2")
    print(f"\nlocus: {locus.values} in {locus.seconds:.2f} s, solutions z = {locus.solutions}")
    assert len(locus.roots) == 2 and locus.certified
    y1, y2 = locus.values
    assert y1 == pytest.approx(0.19523, abs=1e-5) and y2 == pytest.approx(0.20270, abs=1e-5)
    # the roots of the printed p (numerically, as in test_purcell)
    p = sp.lambdify(y, paper_p().subs({lam: 1, L: 1, ell: sp.log(200 * y)}), "math")
    assert y1 == pytest.approx(brentq(p, 0.19, 0.2, xtol=1e-15), abs=1e-12)
    assert y2 == pytest.approx(brentq(p, 0.2, 0.21, xtol=1e-15), abs=1e-12)
    # the symbolic solutions of p in z = ℓ²y²
    assert {sp.nsimplify(s) for s in locus.solutions} == {8 * (2 + ell) / 81, 15 * (2 + ell) / 166}
    for r in locus.roots:
        lo, hi = r.bracket
        assert lo < r.value < hi and hi - lo < 1e-20
    # without the symbolic step the same roots come from the factors directly
    plain = closed_form_locus(lin_form, "y", (0.05, 5.0), values={"lam": 1, "L": 1})
    np.testing.assert_allclose(plain.values, locus.values, rtol=1e-14)


@pytest.mark.slow
def test_tilted_straight_swimmer_corrected_v(record_property):
    """θ₀ kept, α = 0: the first bracket is v(cos θ₀, sin θ₀, 0, 0, 0) with the corrected
    v = Lλ(L²(3λ+4)(2λ²+5λ+4) sin²θ₀ − 12(2λ+3)ℓ₀²y₀²) / ((λ+2)⁴ (L²(λ+2)² sin²θ₀ − 12ℓ₀²y₀²)),
    not the printed one (whose (λ+2)⁴ multiplies only the first term of the denominator)."""
    form = _timed("tilted", record_property, system=lc.load_system("purcell-wall-linearized"), word="[h_m,h_p]",
                  at={"alpha_m": 0, "alpha_p": 0}, params=PAPER_LENGTHS, keep=["theta", ELL], timeout=90)
    th = sp.Symbol("theta", real=True)
    s2 = sp.sin(th) ** 2
    num = L * lam * (L**2 * (3 * lam + 4) * (2 * lam**2 + 5 * lam + 4) * s2 - 12 * (2 * lam + 3) * ell**2 * y**2)
    v = num / ((lam + 2) ** 4 * (L**2 * (lam + 2) ** 2 * s2 - 12 * ell**2 * y**2))
    printed = num / (L**2 * (lam + 2) ** 4 * s2 * (lam + 2) ** 2 - 12 * ell**2 * y**2)
    h = form.column(0)
    assert is_zero(h[0] - v * sp.cos(th)) and is_zero(h[1] - v * sp.sin(th)) and list(h[2:]) == [0, 0, 0]
    assert not is_zero(h[0] - printed * sp.cos(th))
    assert sp.simplify(v.subs(th, 0) - L * lam * (2 * lam + 3) / (lam + 2) ** 4) == 0


# ----------------------------------------------------------------------- exact and free laws


def test_exact_law_with_a_short_budget_returns_or_fails_cleanly():
    system = lc.load_system("purcell-wall")
    t0 = time.perf_counter()
    try:
        form = closed_form(system, WORDS, at=ALIGNED, params=PAPER_LENGTHS, keep=ELL, det=True, timeout=1.0)
    except SimplificationTimeout as exc:
        assert "within 1 s" in str(exc)
    else:
        assert form.exact
    assert time.perf_counter() - t0 < 4


@pytest.mark.slow
def test_exact_law_closed_forms(free_form, lin_form, record_property):
    """Exact (KBPF) law at θ = α = 0: h1, h2, h3 as for the other laws; h4, h5 have the linearised law's x
    component and the free law's y and θ components; the depth-3 determinant equals the free law's, for every y:
    −3L²λ⁴(2λ+3)(3λ³+20λ²+38λ+22)/(λ+2)¹⁵ ≠ 0 — no singular band, unlike the linearised law."""
    form = shared_form("exact")
    TIMES["exact"] = form.seconds
    record_property("seconds_exact", round(form.seconds, 3))
    print(f"\nclosed form exact: {form.seconds:.2f} s ({', '.join(f'{k} {v:.2f}' for k, v in form.timings.items())})")
    assert form.exact and form.verified < 1e-12
    assert set(form.symbols) == {"L", "lam", "y", "ell"} and form.definitions == {ell: sp.log(200 * y)}
    for k in range(3):
        assert is_zero(form.column(k) - lin_form.column(k)), WORDS[k]
    for k in (3, 4):
        assert is_zero(form.expr[0, k] - lin_form.expr[0, k])
        assert is_zero(form.expr[1, k] - free_form.expr[1, k]) and is_zero(form.expr[2, k] - free_form.expr[2, k])
    expected = -3 * L**2 * lam**4 * (2 * lam + 3) * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22) / (lam + 2) ** 15
    assert is_zero(form.det - expected) and is_zero(free_form.det - expected)


def test_free_law_closed_forms(free_form, record_property):
    record_property("seconds_free", round(free_form.seconds, 3))
    print(f"\nfree law: {free_form.seconds:.2f} s")
    assert free_form.exact and free_form.seconds < 30
    h = paper_h()
    for k in range(3):
        assert is_zero(free_form.column(k) - h[k]), WORDS[k]
    h4 = free_form.column(3)
    assert list(h4) == [0, L * lam**2 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22) / (2 * (lam + 2) ** 7),
                        3 * lam / (lam + 2) ** 4, 0, 0]
    # the far-wall limit of the linearised h4 (ℓ → ∞ with y fixed) is the free law's
    lin_limit = [sp.limit(e, ell, sp.oo) for e in paper_h()[3]]
    assert [sp.simplify(a - b) for a, b in zip(lin_limit, h4)] == [0] * 5
