"""The Purcell swimmer near a wall against the paper and against independent references.

Paper: "Purcell swimmer near a wall" (Micalizio, Morandotti, Shum, Zoppello),
LaTeX source in the project's shared folder. References used here:

- ``tests/swimmers/reference.py``: the paper's printed force and torque
  densities (eqs. forcedensity, torquedensity) and drag laws (eqs.
  coefficients, 136), integrated by adaptive quadrature — no CasADi, no AD;
- central finite differences of those reference fields (brackets);
- the paper's closed forms at the aligned configuration (proof of Theorem 1),
  the unequal-length h3 (Remark 1), λ* = (√97 − 1)/8, det M, the tilted
  displacement v and its expansion.

Where a printed formula disagrees with the model, the test pins down the
disagreement and the independent evidence; see ``docs/paper-check.md``.
"""

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

import liecontrol as lc
from swimmers.chain import LinkChain
from swimmers.drag import LinearizedWallDrag, WallDrag, drag_law
from swimmers.purcell import nlink, paper_lengths, purcell
from tests.helpers import central_jacobian
from tests.swimmers import reference as ref

WORDS = ["h_m", "h_p", "[h_m,h_p]", "[h_p,[h_m,h_p]]", "[h_m,[h_m,h_p]]"]  # h1 … h5 of the paper
R_ = 0.01


@pytest.fixture(scope="module")
def lin():
    return purcell("wall-linearized")


@pytest.fixture(scope="module")
def exact():
    return purcell("wall")


@pytest.fixture(scope="module")
def free():
    return purcell("free")


def paper_h(lam, y, L=1.0, r=R_):
    """h1 … h5 as printed in the proof of Theorem 1 (rows)."""
    l = np.log(2 * y / r)
    h1 = [0, L / (2 * lam + 4), (-3 * lam - 4) / (lam + 2) ** 3, 1, 0]
    h2 = [0, -L / (2 * lam + 4), (-3 * lam - 4) / (lam + 2) ** 3, 0, 1]
    h3 = [L * lam * (2 * lam + 3) / (lam + 2) ** 4, 0, 0, 0, 0]
    a = -(L**2) * lam * (4 * lam**4 + 7 * lam**3 - 18 * lam**2 - 52 * lam - 34) / (6 * (lam + 2) ** 7 * l * y)
    b = (
        L
        * lam**2
        * (l**2 * y**2 * (18 * lam**3 + 120 * lam**2 + 228 * lam + 132) - L**2 * (2 * lam + 3) * (lam + 2) ** 2 * (2 + l))
        / (12 * l**2 * y**2 * (lam + 2) ** 7)
    )
    c = lam * (3 * l**2 * y**2 * (lam + 2) ** 3 - L**2 * (lam + 1) ** 3 * (2 + l)) / (l**2 * y**2 * (lam + 2) ** 7)
    return np.array([h1, h2, h3, [a, b, c, 0, 0], [-a, b, -c, 0, 0]])


def paper_p(lam, y, L=1.0, r=R_):
    """The polynomial p(λ, y) as printed."""
    l = np.log(2 * y / r)
    return (
        L**2
        * lam**4
        * (2 * lam + 3)
        * (
            L**4 * (lam + 1) ** 3 * (lam + 2) ** 2 * (2 * lam + 3) * (2 + l) ** 2
            - 3 * L**2 * l**2 * y**2 * (2 + l) * (8 * lam**6 + 81 * lam**5 + 324 * lam**4 + 678 * lam**3 + 800 * lam**2 + 512 * lam + 140)
            + 18 * l**4 * y**4 * (lam + 2) ** 3 * (3 * lam**3 + 20 * lam**2 + 38 * lam + 22)
        )
    )


def params(lam, L=1.0, r=R_):
    return {**paper_lengths(L, lam), "r": r}


CASES = [(lam, y) for lam in (0.5, 1.0, 1.7, 3.0) for y in (0.5, 2.0, 10.0)]

# --------------------------------------------------------------------- the model against the printed densities

STATES = [
    [0.0, 2.0, 0.0, 0.0, 0.0],
    [0.3, 1.5, 0.2, 0.4, -0.3],
    [0.0, 0.8, -0.3, 0.5, 0.6],
    [-1.0, 3.0, 0.7, -0.9, 1.1],
]


@pytest.mark.parametrize("law", ["wall", "wall-linearized", "free"])
@pytest.mark.parametrize("q", STATES)
def test_fields_equal_the_printed_densities_integrated_adaptively(law, q, lin, exact, free):
    system = {"wall": exact, "wall-linearized": lin, "free": free}[law]
    hm, hp = ref.fields(law, q, L_m=0.9, L_0=1.3, L_p=1.1)
    got = system.evaluate(["h_m", "h_p"], q, {"L_m": 0.9, "L_0": 1.3, "L_p": 1.1})
    np.testing.assert_allclose(got, [hm, hp], rtol=1e-12, atol=1e-13)


def test_point_velocity_is_eq_83():
    """The AD velocity of a point equals eq. (83): ẋ + σ₋ (L₀/2) θ̇ n⁽⁰⁾ + σ₊ s (θ̇ + i²α̇⁽ⁱ⁾) n⁽ⁱ⁾."""
    ch = LinkChain(3, "wall", length_names=["L_m", "L_0", "L_p"])
    rng = np.random.default_rng(3)
    q, qdot = rng.normal(size=5), rng.normal(size=5)
    q[1] = 3.0
    pvals = [0.9, 1.3, 1.1, 0.01, 1.0]
    L0 = pvals[1]
    for k, i in enumerate((-1, 0, 1)):
        s = 0.37
        J = ca.Function("J", [ch.q, ch.p], [ca.jacobian(ch.point(k, s), ch.q)])(q, pvals)
        v = np.asarray(J) @ qdot
        alpha, alphadot = {-1: (q[3], qdot[3]), 0: (0, 0), 1: (q[4], qdot[4])}[i]
        n0, ni = ref._n(q[2]), ref._n(q[2] + i * i * alpha)
        expected = qdot[0:2] + ref.SIGMA_MINUS[i] * L0 / 2 * qdot[2] * n0 + ref.SIGMA_PLUS[i] * s * (qdot[2] + i * i * alphadot) * ni
        np.testing.assert_allclose(v, expected, rtol=1e-14, atol=1e-14)


def test_linearized_law_is_the_papers_G_plus_sK():
    """The AD Taylor expansion of the exact law about d = y equals eq. (136) on every link."""
    ch = LinkChain(3, "wall-linearized", length_names=["L_m", "L_0", "L_p"])
    rng = np.random.default_rng(4)
    pvals = [0.9, 1.3, 1.1, 0.01, 1.0]
    L = {-1: 0.9, 0: 1.3, 1: 1.1}
    for _ in range(5):
        q = np.array([0.2, rng.uniform(1, 4), rng.uniform(-0.3, 0.3), rng.uniform(-1, 1), rng.uniform(-1, 1)])
        for k, i in enumerate((-1, 0, 1)):
            s = rng.uniform(0, L[i])
            P = ch.point(k, s)
            c = ca.Function("c", [ch.q, ch.p], [ca.vertcat(*ch.drag_coefficients(P[1]))])(q, pvals)
            expected = ref.c_perp("wall-linearized", i, s, q, L, 0.01, 1.0)
            np.testing.assert_allclose(np.asarray(c).ravel(), [expected, expected / 2], rtol=1e-13)


def test_grand_resistance_matrix_is_symmetric_positive_definite():
    ch = LinkChain(3, "wall", length_names=["L_m", "L_0", "L_p"])
    M = ca.Function("M", [ch.q, ch.p], [ch.grand_resistance])
    for q in STATES:
        m = np.asarray(M(q, [0.9, 1.3, 1.1, 0.01, 1.0]))
        np.testing.assert_allclose(m, m.T, rtol=1e-13, atol=1e-13)
        assert np.linalg.eigvalsh(m).min() > 0


# --------------------------------------------------------------------- quadrature


def _resistance_function(law, nodes):
    ch = LinkChain(3, law, length_names=["L_m", "L_0", "L_p"], nodes=nodes)
    return ca.Function("R", [ch.q, ch.p], [ch.resistance])


_TIP_AT_2R = float(np.arcsin(0.1 - 0.02))  # tips of the outer links at height 2r = 0.02


@pytest.mark.parametrize(
    "q",
    [
        [0, 2.0, 0.3, 0.5, -0.4],
        [0, 0.6, 0.1, 0.3, -0.2],
        [0, 0.3, 0.0, 0.25, -0.25],
        [0, 1.2, -0.5, -0.3, 0.4],
        [0, 0.1, 0.0, _TIP_AT_2R, -_TIP_AT_2R],
    ],
)
def test_exact_law_quadrature_converges_to_1e12(q):
    """Default Gauss–Legendre nodes: relative error ≤ 1e-12 against adaptive quadrature wherever every point is at
    least 2r from the wall; the error falls with the number of nodes."""
    pvals = [1.0, 1.0, 1.0, 0.01, 1.0]
    reference = ref.resistance("wall", np.array(q, float))
    scale = np.abs(reference).max()
    errors = {}
    for nodes in (4, 8, 24):
        errors[nodes] = np.abs(np.asarray(_resistance_function("wall", nodes)(q, pvals)) - reference).max() / scale
    assert errors[24] <= 1e-12
    assert errors[4] > errors[8] > errors[24] or errors[8] <= 1e-14


def test_linearized_integrand_is_exact_with_two_nodes():
    """G + sK makes every integrand a cubic in s: two Gauss–Legendre nodes are exact."""
    pvals = [0.9, 1.3, 1.1, 0.01, 1.0]
    q = [0.0, 1.5, 0.25, 0.5, -0.7]
    two = np.asarray(_resistance_function("wall-linearized", 2)(q, pvals))
    many = np.asarray(_resistance_function("wall-linearized", 24)(q, pvals))
    np.testing.assert_allclose(two, many, rtol=1e-14, atol=1e-14 * np.abs(many).max())
    np.testing.assert_allclose(many, ref.resistance("wall-linearized", np.array(q), L_m=0.9, L_0=1.3, L_p=1.1),
                               rtol=1e-12, atol=1e-13)


# --------------------------------------------------------------------- the paper's closed forms (linearised law)


@pytest.mark.parametrize("lam, y", CASES)
def test_h1_to_h5_at_the_aligned_configuration(lin, lam, y):
    got = lin.evaluate(WORDS, [0.0, y, 0.0, 0.0, 0.0], params(lam))
    np.testing.assert_allclose(got, paper_h(lam, y), rtol=1e-10, atol=1e-15)


@pytest.mark.parametrize("lam, y", CASES)
def test_det_M_at_the_aligned_configuration(lam, y):
    ch = LinkChain(3, "wall-linearized", length_names=["L_m", "L_0", "L_p"])
    m = np.asarray(ca.Function("M", [ch.q, ch.p], [ch.grand_resistance])([0, y, 0, 0, 0], [1, lam, 1, R_, 1.0]))
    ell = np.log(2 * y / R_)
    printed = 8 * np.pi**3 * (1 + lam + 1) ** 5 / (3 * ell**3)
    assert np.linalg.det(m) == pytest.approx(printed, rel=1e-12)


@pytest.mark.parametrize("lam, y", CASES)
def test_printed_D_lacks_a_factor_minus_lambda_plus_2_to_the_8(lin, lam, y):
    """det[h1 … h5] of the model equals det of the paper's own printed h1 … h5, and
    −p/(6 (λ+2)^18 ℓ⁴ y⁴) — not the printed p/(6 (λ+2)^10 ℓ⁴ y⁴)."""
    model = np.linalg.det(lin.evaluate(WORDS, [0.0, y, 0.0, 0.0, 0.0], params(lam)))
    printed_vectors = np.linalg.det(paper_h(lam, y))
    ell = np.log(2 * y / R_)
    printed_D = paper_p(lam, y) / (6 * (lam + 2) ** 10 * ell**4 * y**4)
    assert model == pytest.approx(printed_vectors, rel=1e-9)
    assert model == pytest.approx(-paper_p(lam, y) / (6 * (lam + 2) ** 18 * ell**4 * y**4), rel=1e-9)
    assert printed_D / model == pytest.approx(-((lam + 2) ** 8), rel=1e-9)


def test_p_is_not_positive_everywhere_depth_3_rank_drops(lin, exact):
    """The proof says p(λ, y) > 0 for y ≫ r. For λ = 1, r = 0.01, L = 1 it has two roots near y ≈ 0.2
    (y/r ≈ 20): there the depth-3 brackets of the linearised model do not span and depth 4 is needed.
    The exact law does not have this artefact."""
    p = lambda y: paper_p(1.0, y)  # noqa: E731
    assert p(0.2) < 0 < p(0.19) and p(0.21) > 0
    det = lambda y: np.linalg.det(lin.evaluate(WORDS, [0, y, 0, 0, 0], params(1.0)))  # noqa: E731
    y1, y2 = brentq(det, 0.19, 0.2, xtol=1e-14), brentq(det, 0.2, 0.21, xtol=1e-14)
    assert brentq(p, 0.19, 0.2, xtol=1e-14) == pytest.approx(y1, abs=1e-10)
    assert brentq(p, 0.2, 0.21, xtol=1e-14) == pytest.approx(y2, abs=1e-10)
    at_root = lc.rank_test(lin, [0, y1, 0, 0, 0], depth=3)
    assert at_root.growth_vector == (2, 3, 4)
    restored = lc.rank_test(lin, [0, y1, 0, 0, 0])
    assert restored.rank == 5 and restored.step == 4
    # exact law at the same height: full rank at depth 3
    assert lc.rank_test(exact, [0, y1, 0, 0, 0], depth=3).growth_vector == (2, 3, 5)


@pytest.mark.parametrize("lengths", [(1.0, 2.0, 0.5), (0.7, 1.3, 2.0), (1.0, 1.0, 1.0), (2.0, 0.4, 1.1)])
@pytest.mark.parametrize("law", ["wall-linearized", "wall", "free"])
def test_h3_unequal_lengths(lengths, law, lin, exact, free):
    system = {"wall": exact, "wall-linearized": lin, "free": free}[law]
    Lm, L0, Lp = lengths
    got = system.evaluate("[h_m,h_p]", [0, 2.0, 0, 0, 0], {"L_m": Lm, "L_0": L0, "L_p": Lp})
    printed = L0 * Lp * Lm * (Lp * (L0 + Lp) + (L0 + Lp) * Lm + Lm**2) / (L0 + Lp + Lm) ** 4
    np.testing.assert_allclose(got, [printed, 0, 0, 0, 0], rtol=1e-12, atol=1e-15)


def test_lambda_star_maximises_h3(lin):
    res = minimize_scalar(lambda lam: -lin.evaluate("[h_m,h_p]", [0, 2, 0, 0, 0], params(lam))[0],
                          bounds=(0.5, 2.0), method="bounded", options={"xatol": 1e-10})
    assert res.x == pytest.approx((np.sqrt(97) - 1) / 8, abs=1e-6)


# --------------------------------------------------------------------- tilted straight configurations

TILTS = [(lam, y, th) for lam in (0.5, 1.0, 2.0) for y in (0.8, 2.0, 5.0) for th in (-0.3, 0.1, 0.25)]


def v_corrected(lam, y, th, L=1.0, r=R_):
    """The printed v with its factor (λ+2)^4 moved to multiply the whole denominator."""
    l, s2 = np.log(2 * y / r), np.sin(th) ** 2
    num = L * lam * (L**2 * (3 * lam + 4) * (2 * lam**2 + 5 * lam + 4) * s2 - 12 * (2 * lam + 3) * l**2 * y**2)
    return num / ((lam + 2) ** 4 * (L**2 * s2 * (lam + 2) ** 2 - 12 * l**2 * y**2))


def v_printed(lam, y, th, L=1.0, r=R_):
    l, s2 = np.log(2 * y / r), np.sin(th) ** 2
    num = L * lam * (L**2 * (3 * lam + 4) * (2 * lam**2 + 5 * lam + 4) * s2 - 12 * (2 * lam + 3) * l**2 * y**2)
    return num / (L**2 * (lam + 2) ** 4 * s2 * (lam + 2) ** 2 - 12 * l**2 * y**2)


def v_expansion(lam, y, th, L=1.0, r=R_):
    l, s2 = np.log(2 * y / r), np.sin(th) ** 2
    return lam * (3 * L * (2 * lam + 3) * y**2 - L**3 * s2 * (lam + 1) ** 3 / l**2) / (3 * (lam + 2) ** 4 * y**2)


@pytest.mark.parametrize("lam, y, th", TILTS)
def test_tilted_first_bracket_is_a_translation_along_the_axis(lin, exact, lam, y, th):
    for system in (lin, exact):
        h = system.evaluate("[h_m,h_p]", [0.4, y, th, 0, 0], params(lam))
        v = np.hypot(h[0], h[1])
        np.testing.assert_allclose(h, [v * np.cos(th), v * np.sin(th), 0, 0, 0], atol=1e-15, rtol=1e-12)


@pytest.mark.parametrize("lam, y, th", TILTS)
def test_tilted_norm_v(lin, lam, y, th):
    v = np.linalg.norm(lin.evaluate("[h_m,h_p]", [0, y, th, 0, 0], params(lam))[:2])
    assert v == pytest.approx(v_corrected(lam, y, th), rel=1e-12)
    assert abs(v_printed(lam, y, th) / v - 1) > 1.0  # the printed exact v is off by a large factor
    if th != 0:
        assert v_printed(lam, y, 0.0) == pytest.approx(lam * (2 * lam + 3))  # at θ0 = 0 it lacks 1/(λ+2)^4


def test_tilted_expansion_error_is_order_ell_minus_4(lin):
    """v − v_expansion = O(1/ℓ⁴) as y grows (r fixed)."""
    lam, th = 1.0, 0.4
    ys = np.array([1.0, 10.0, 100.0, 1000.0])
    ells = np.log(2 * ys / R_)
    errs = [abs(np.linalg.norm(lin.evaluate("[h_m,h_p]", [0, y, th, 0, 0], params(lam))[:2]) - v_expansion(lam, y, th))
            for y in ys]
    slope = np.polyfit(np.log(ells), np.log(errs), 1)[0]
    assert slope < -3.5


# --------------------------------------------------------------------- brackets of the exact law by finite differences


def _fd_bracket(f, g, x, h=1e-4):
    return central_jacobian(g, x, h) @ f(x) - central_jacobian(f, x, h) @ g(x)


@pytest.mark.parametrize("q", [[0, 2.0, 0.0, 0.0, 0.0], [0, 1.2, 0.25, 0.4, -0.3]])
def test_exact_law_brackets_against_finite_differences_of_the_reference(exact, q):
    q = np.array(q, float)
    hm = lambda x: ref.fields("wall", x)[0]  # noqa: E731
    hp = lambda x: ref.fields("wall", x)[1]  # noqa: E731
    fd = _fd_bracket(hm, hp, q)
    np.testing.assert_allclose(exact.evaluate("[h_m,h_p]", q), fd, atol=1e-8)
    # depth 3: differences of the AD depth-2 bracket against the AD depth-3 bracket
    b = lambda x: exact.evaluate("[h_m,h_p]", x)  # noqa: E731
    np.testing.assert_allclose(exact.evaluate("[h_p,[h_m,h_p]]", q), _fd_bracket(hp, b, q), atol=1e-7)


def test_exact_and_linearized_agree_to_first_order_only(lin, exact):
    """At θ = α = 0 every point is at d = y: fields and first brackets coincide; depth 3 differs (C'' terms)."""
    q = [0, 2.0, 0, 0, 0]
    np.testing.assert_allclose(exact.evaluate(WORDS[:3], q), lin.evaluate(WORDS[:3], q), atol=1e-15)
    d3 = np.abs(exact.evaluate(WORDS[3], q) - lin.evaluate(WORDS[3], q)).max()
    assert d3 > 1e-5


# --------------------------------------------------------------------- symmetries and limits


def test_fields_do_not_depend_on_x(exact, lin, free):
    for system in (exact, lin, free):
        for w in ("h_m", "h_p", "[h_m,h_p]"):
            assert not ca.depends_on(system.bracket(w), system.state[0])


@pytest.mark.parametrize("lam, y", CASES[:6])
def test_mirror_relations_at_the_aligned_configuration(exact, lin, free, lam, y):
    for system in (exact, lin, free):
        pv = {k: v for k, v in params(lam).items() if k in system.param_names}
        h1, h2, h3, h4, h5 = system.evaluate(WORDS, [0.0, y, 0.0, 0.0, 0.0], pv)
        np.testing.assert_allclose(h2[:3], h1[:3] * [1, -1, 1], atol=1e-15, rtol=1e-13)
        np.testing.assert_allclose(h5[:3], h4[:3] * [-1, 1, -1], atol=1e-15, rtol=1e-12)
        np.testing.assert_allclose(h3[1:], 0, atol=1e-15)


def test_wall_models_tend_to_free_far_from_the_wall(exact, lin, free):
    q = np.array([0.0, 0.0, 0.3, 0.5, -0.4])
    target = free.evaluate(["h_m", "h_p", "[h_m,h_p]"], q)
    for system in (exact, lin):
        errs = []
        for y in (2.0, 20.0, 200.0, 2e4, 2e6):
            q[1] = y
            errs.append(np.abs(system.evaluate(["h_m", "h_p", "[h_m,h_p]"], q) - target).max())
        assert all(a > b for a, b in zip(errs, errs[1:]))
        assert errs[-1] < 1e-6 * errs[0]


def test_nlink_with_three_links_is_purcell(exact):
    chain = nlink(3, "wall")
    assert chain.param_names[:3] == ("L1", "L2", "L3")
    q = [0.2, 1.3, 0.2, 0.4, -0.5]
    pv = {"L_m": 0.9, "L_0": 1.2, "L_p": 1.1}
    words_n = ["h_1", "h_3", "[h_1,h_3]", "[h_3,[h_1,h_3]]"]
    got = chain.evaluate(words_n, q, {"L1": 0.9, "L2": 1.2, "L3": 1.1})
    np.testing.assert_allclose(got, exact.evaluate(["h_m", "h_p", "[h_m,h_p]", "[h_p,[h_m,h_p]]"], q, pv), rtol=1e-13,
                               atol=1e-15)


# --------------------------------------------------------------------- rank tests and validity


def test_rank_test_near_the_wall(exact):
    rep = lc.rank_test(exact, {"y": 2.0})
    assert rep.growth_vector == (2, 3, 5) and rep.bracket_generating
    assert rep.spanning[:3] == ("h_m", "h_p", "[h_m,h_p]")


@pytest.mark.parametrize(
    "q, condition",
    [
        ([0, 0.004, 0, 0, 0], "wall_clearance"),  # d = 0.004 < r/2 = 0.005
        ([0, 0.005, 0, 0, 0], "wall_clearance"),  # exactly r/2: the log law is zero
        ([0, -1.0, 0, 0, 0], "wall_clearance"),  # below the wall
        ([0, 0.5, 0.6, 0, 0], "wall_clearance"),  # a tip touches the wall
        ([0, 1.0, 0.0, 1.5, 0], "wall_clearance"),  # a bent link reaches through the wall
    ],
)
def test_states_at_or_below_the_wall_are_errors(exact, lin, q, condition):
    for system in (exact, lin):
        with pytest.raises(lc.ValidityError, match=condition):
            system.evaluate("h_m", q)
        with pytest.raises(lc.ValidityError, match=condition):
            lc.rank_test(system, q)


def test_linearized_drag_turning_negative_is_an_error(lin):
    # no point touches the wall, but a tip rises by more than y·ℓ above the midpoint, where G + sK < 0
    q = [0, 0.02, 0.3, -0.8, 1.0]
    pv = {"L_m": 0.05, "L_0": 0.02, "L_p": 0.05, "r": 0.005}  # r/L_0 = 1/4: slender enough to be valid
    with pytest.raises(lc.ValidityError, match="positive_linearized_drag"):
        lin.evaluate("h_m", q, pv)
    purcell("wall").evaluate("h_m", q, pv)  # the exact law is valid there


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(L=-1.0), "`L` must be a positive number"),
        (dict(lam=0.0), "`lam` must be a positive number"),
        (dict(L_0=0.0), "L_0 must be a positive number"),
        (dict(r=0.0), "parameter r must be a positive number"),
        (dict(r=-0.1), "parameter r must be a positive number"),
        (dict(mu=float("nan")), "parameter mu must be a positive number"),
        (dict(nodes=1), "`nodes`"),
    ],
)
def test_bad_builder_arguments(kwargs, match):
    with pytest.raises(lc.ParameterError, match=match):
        purcell("wall", **kwargs)


def test_bad_parameters_at_evaluation_are_validity_errors(exact):
    with pytest.raises(lc.ValidityError, match="positive_lengths"):
        exact.evaluate("h_m", [0, 2, 0, 0, 0], {"L_0": -1.0})
    with pytest.raises(lc.ValidityError, match="positive_parameters"):
        exact.evaluate("h_m", [0, 2, 0, 0, 0], {"r": -0.01})


class _NoAxialDrag(WallDrag):
    """A law without resistance to sliding along the filament (and, on purpose, without validity conditions)."""

    def coefficients(self, d, y, p):
        return 1.0 + 0 * d, 0 * d

    def validity(self, ends, y, p):
        return {}


def test_singular_resistance_matrix_is_an_error():
    # with C_par = 0 nothing resists a straight swimmer sliding along its axis: M is singular there
    system = purcell(_NoAxialDrag())
    with pytest.raises(lc.ValidityError, match="regular_resistance"):
        system.evaluate("h_m", [0, 2, 0, 0, 0])
    system.evaluate("h_m", [0, 2, 0, 0.5, -0.4])  # a bent swimmer is resisted in every direction


def test_unknown_drag_law():
    with pytest.raises(lc.InvalidInputError, match="unknown drag law 'mud'.*'free', 'wall', 'wall-linearized'"):
        purcell("mud")
    assert isinstance(drag_law("wall"), WallDrag)
    assert isinstance(drag_law(LinearizedWallDrag()), LinearizedWallDrag)


@pytest.mark.parametrize("N", [0, 1, 2.5, "3"])
def test_bad_number_of_links(N):
    with pytest.raises(lc.ParameterError, match="`N`"):
        nlink(N)


def _delta(q, L, middle):
    """δ_t as printed after eq. (total_force_torque), with its middle factor supplied by ``middle(n0, ni, E)``."""
    x, y, th, am, ap = q
    ell = np.log(2 * y / R_)
    out = 0.0
    for i in (-1, 0, 1):
        alpha = {-1: am, 0: 0.0, 1: ap}[i]
        G = 2 * np.pi / ell * (2 - ref.SIGMA_MINUS[i] * L[0] * np.sin(th) / (y * ell))
        K = -4 * np.pi * ref.SIGMA_PLUS[i] * np.sin(th + i * i * alpha) / (y * ell**2)
        e, n0, ni = ref._e(th + i * i * alpha), ref._n(th), ref._n(th + i * i * alpha)
        E, Li = np.outer(e, e), L[i]
        out += (
            L[0] ** 2 / 4 * (G * Li + K * Li**2 / 2) * n0 @ (np.eye(2) - E / 2) @ n0
            + L[0] / 2 * ref.SIGMA_STAR[i] * (G * Li**2 / 2 + K * Li**3 / 3) * middle(n0, ni, E)
            + G * Li**3 / 3
            + K * Li**4 / 4
        )
    return out


@pytest.mark.parametrize("q", [[0, 2.0, 0, 0, 0], [0, 1.5, 0.25, 0.5, -0.7], [0, 0.9, -0.2, 1.0, 0.4]])
def test_printed_delta_holds_only_for_straight_shapes(q):
    """δ_t (= M₃₃) as printed has n⁽⁰⁾·(2I − E/2)n⁽⁰⁾ where the torque density gives 2 n⁽⁰⁾·n⁽ⁱ⁾."""
    q = np.array(q, float)
    L = {-1: 0.9, 0: 1.3, 1: 1.1}
    ch = LinkChain(3, "wall-linearized", length_names=["L_m", "L_0", "L_p"])
    m33 = float(ca.Function("M", [ch.q, ch.p], [ch.grand_resistance[2, 2]])(q, [0.9, 1.3, 1.1, R_, 1.0]))
    printed = _delta(q, L, lambda n0, ni, E: n0 @ (2 * np.eye(2) - E / 2) @ n0)
    corrected = _delta(q, L, lambda n0, ni, E: 2 * n0 @ ni)
    assert m33 == pytest.approx(corrected, rel=1e-12)
    assert m33 == pytest.approx(ref.resistance("wall-linearized", q, L_m=0.9, L_0=1.3, L_p=1.1)[2, 2], rel=1e-12)
    if q[3] == q[4] == 0:
        assert printed == pytest.approx(m33, rel=1e-12)
    else:
        assert abs(printed / m33 - 1) > 1e-3


@pytest.mark.parametrize("name, N, growth", [("nlink-free", 2, (1, 1)), ("nlink-wall", 4, (3, 6))])
def test_nlink_registered_and_rank(name, N, growth):
    chain = lc.load_system(name, N=N)
    assert chain.dimension == 3 + N - 1 and chain.n_inputs == N - 1
    bent = {"y": 1.5, **{nm: 0.2 * (j + 1) for j, nm in enumerate(chain.state_names[3:])}}
    rep = lc.rank_test(chain, bent, depth=2)
    assert rep.growth_vector == growth


def test_all_swimmers_are_registered():
    names = lc.available_systems()
    for name in ["purcell-wall", "purcell-wall-linearized", "purcell-free", "nlink-free", "nlink-wall", "three-sphere"]:
        assert name in names and not names[name].startswith("(cannot")
    sw = lc.load_system("purcell-wall", L=2.0, lam=0.5, r=0.02)
    assert dict(sw.param_defaults) == {"L_m": 2.0, "L_0": 1.0, "L_p": 2.0, "r": 0.02, "mu": 1.0}


@pytest.mark.parametrize("law", ["wall", "wall-linearized", "free"])
def test_moment_assembly_equals_node_by_node_quadrature(law):
    """The resistance assembled from drag moments equals the plain Gauss–Legendre sum of the densities."""
    ch = LinkChain(3, law, length_names=["L_m", "L_0", "L_p"])
    f = ca.Function("R", [ch.q, ch.p], [ch.resistance, ch.resistance_by_nodes()])
    pv = [0.9, 1.3, 1.1, *ch.drag.parameters().values()]
    for q in STATES:
        a, b = (np.asarray(v) for v in f(q, pv))
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-14 * np.abs(b).max())


def test_metadata_draws_the_links(exact):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    assert exact.metadata["plane"] == ("x", "y", "theta") and exact.metadata["wall"] == 0.0
    fig, ax = plt.subplots()
    exact.metadata["draw"](ax, exact.point({"alpha_m": 0.5}), {"L_m": 2.0})
    xy = ax.lines[0].get_xydata()
    plt.close(fig)
    # the left tip: hinge (−0.5, 2) minus L_m (cos 0.5, sin 0.5)
    np.testing.assert_allclose(xy[0], [-0.5 - 2 * np.cos(0.5), 2 - 2 * np.sin(0.5)], atol=1e-14)
    np.testing.assert_allclose(xy[1:], [[-0.5, 2], [0.5, 2], [1.5, 2]], atol=1e-14)


@pytest.mark.parametrize("kwargs", [dict(lam=1.2, L_0=3.0), dict(L=2.0, L_m=1.0), dict(L=2.0, L_p=1.0)])
def test_conflicting_lengths_are_an_error(kwargs):
    """``lam`` with ``L_0`` (or ``L`` with ``L_m``/``L_p``) set the same link twice: a ParameterError naming both,
    never one silently ignored."""
    from liecontrol import ParameterError

    with pytest.raises(ParameterError, match="both set the length"):
        purcell("wall", **kwargs)


def test_cli_conflicting_lengths_exit_2(capsys):
    from liecontrol.cli import main

    assert main(["rank", "purcell-wall", "--param", "lam=1.2", "--param", "L_0=3"]) == 2
    assert "both set the length" in capsys.readouterr().err
