"""SymPy translation, exact closed forms and exact / certified rank decisions.

References: the brackets of the catalog systems are recomputed independently
in SymPy by Jacobians (``SympySystem.bracket``); the Martinet distribution has
growth vector (2, 3) off ``y = 0`` and (2, 2, 3) on it (Bellaïche 1996, §2);
the unicycle (2, 3) (Murray, Li & Sastry 1994, §7.2).
"""

import math
import time

import casadi as ca
import mpmath
import numpy as np
import pytest
import sympy as sp

import liecontrol as lc
from liecontrol import DriftlessSystem, InvalidInputError, rank_test
from liecontrol.symbolic import certify_minor, exact_ranks
from liecontrol.symbolic import (
    ClosedForm,
    SimplificationTimeout,
    SymbolicError,
    UnsupportedOperationError,
    bracket_sympy,
    closed_form,
    recognise_constant,
    system_to_sympy,
    to_sympy,
)

_MP_FUNCS = {
    sp.sin: mpmath.sin, sp.cos: mpmath.cos, sp.tan: mpmath.tan, sp.exp: mpmath.exp, sp.log: mpmath.log,
    sp.asin: mpmath.asin, sp.acos: mpmath.acos, sp.atan: mpmath.atan, sp.sinh: mpmath.sinh, sp.cosh: mpmath.cosh,
    sp.tanh: mpmath.tanh, sp.asinh: mpmath.asinh, sp.acosh: mpmath.acosh, sp.atanh: mpmath.atanh,
    sp.Abs: abs, sp.erf: mpmath.erf, sp.atan2: mpmath.atan2, sp.floor: mpmath.floor, sp.ceiling: mpmath.ceil,
    sp.sign: mpmath.sign, sp.erfinv: lambda v: mpmath.erfinv(v),
    sp.Min: min, sp.Max: max,
}


def mp_eval(expr, env, memo=None):
    """Evaluate a SymPy expression at 30 digits, memoised on the shared graph (linear in its size)."""
    memo = {} if memo is None else memo

    def rec(e):
        key = id(e)
        if key in memo:
            return memo[key]
        if e.is_Symbol:
            v = env[e]
        elif e.is_Rational:
            v = mpmath.mpf(int(e.p)) / int(e.q)
        elif e.is_Float:
            v = mpmath.mpf(str(e))
        elif e is sp.pi:
            v = +mpmath.pi
        elif e.is_Add:
            v = mpmath.fsum(rec(a) for a in e.args)
        elif e.is_Mul:
            v = mpmath.fprod(rec(a) for a in e.args)
        elif e.is_Pow:
            v = rec(e.base) ** rec(e.exp)
        elif isinstance(e, sp.Piecewise):
            v = None
            for val, cond in e.args:
                if bool(cond.xreplace({s: sp.Float(str(env[s]), 30) for s in cond.free_symbols})):
                    v = rec(val)
                    break
        else:
            v = _MP_FUNCS[type(e)](*[rec(a) for a in e.args])
        memo[key] = v
        return v

    with mpmath.workdps(30):
        return rec(expr)


def mp_matrix(mat, env):
    memo = {}
    return np.array([[float(mp_eval(mat[i, j], env, memo)) for j in range(mat.shape[1])] for i in range(mat.shape[0])])


def assert_rel(got, ref, rtol=1e-12):
    ref = np.asarray(ref, float)
    scale = max(float(np.max(np.abs(ref))), 1e-300)
    assert float(np.max(np.abs(np.asarray(got, float) - ref))) <= rtol * scale


# --------------------------------------------------------------------------- to_sympy


def test_scalar_and_matrix_translation():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    e = to_sympy(x * ca.sin(y) + 0.5 * x**2)
    X, Y = sp.symbols("x y", real=True)
    assert sp.simplify(e - (X * sp.sin(Y) + X**2 / 2)) == 0
    m = to_sympy(ca.vertcat(ca.horzcat(x, 0), ca.horzcat(1, y)))
    assert m == sp.Matrix([[X, 0], [1, Y]])
    assert to_sympy(ca.SX(3.0)) == 3
    assert to_sympy(ca.DM([[1, 2]])) == sp.Matrix([[1, 2]])


def test_symbols_given_by_name_or_by_symbol():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    a, b = sp.symbols("a b", positive=True)
    assert to_sympy(x + y, {"x": a, y: b}) == a + b
    with pytest.raises(SymbolicError, match="symbols"):
        to_sympy(x, {3: a})


def test_constants_are_recognised_exactly():
    x = ca.SX.sym("x")
    X = sp.Symbol("x", real=True)
    assert to_sympy(4 * np.pi * x) == 4 * sp.pi * X
    assert to_sympy(0.1 * x) == X / 10
    assert to_sympy(x / 3) == X / 3
    g = to_sympy(0.21132486540518713 * x)  # a Gauss node: not a simple number
    assert isinstance(g.as_coeff_Mul()[0], sp.Float)
    assert isinstance(to_sympy(0.5 * x, constants="float").as_coeff_Mul()[0], sp.Float)
    exact = to_sympy(0.1 * x, constants="exact").as_coeff_Mul()[0]
    assert exact == sp.Rational(*(0.1).as_integer_ratio())
    assert recognise_constant(12.566370614359172) == ("pi", 4)
    assert recognise_constant(float("nan")) is None
    with pytest.raises(SymbolicError, match="constants"):
        to_sympy(x, constants="decimal")


def _all_ops(x, y):
    return [
        x + y, x - y, x * y, x / y, -x, x**2, 2 * x, 1 / x, x**y, x**3.5, ca.sqrt(x), ca.exp(x), ca.log(x),
        ca.sin(x), ca.cos(x), ca.tan(x), ca.asin(x / 4), ca.acos(x / 4), ca.atan(x), ca.atan2(y, x), ca.sinh(x),
        ca.cosh(x), ca.tanh(x), ca.asinh(x), ca.acosh(1 + x), ca.atanh(x / 4), ca.fabs(x - y), ca.sign(x - y),
        ca.fmin(x, y), ca.fmax(x, y), ca.if_else(x > y, x, y), ca.floor(3 * x), ca.ceil(3 * x), ca.erf(x),
        ca.log1p(x), ca.expm1(x), ca.hypot(x, y), ca.fmod(5 * x, y), ca.copysign(x, -y), x < y, x <= y,
        x == y, x != y, ca.logic_not(x - y), ca.logic_and(x, y), ca.logic_or(x, y - y),
    ]


def test_every_operation_round_trips_numerically():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    exprs = _all_ops(x, y)
    fn = ca.Function("f", [x, y], [ca.vertcat(*exprs)])
    X, Y = sp.symbols("x y", real=True)
    for evaluate in (True, False):
        mat = to_sympy(ca.vertcat(*exprs), evaluate=evaluate)
        for xv, yv in [(0.7, 1.3), (1.9, 0.4), (0.25, 2.0)]:
            ref = np.asarray(fn(xv, yv)).ravel()
            got = mp_matrix(mat, {X: mpmath.mpf(xv), Y: mpmath.mpf(yv)}).ravel()
            np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-14)


def test_unsupported_operation_is_named():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    with pytest.raises(UnsupportedOperationError, match="remainder"):
        to_sympy(ca.remainder(x, y))
    with pytest.raises(SymbolicError, match="SX"):
        to_sympy("x")


CATALOG = [("heisenberg", {}), ("martinet", {}), ("unicycle", {}), ("chained", {"n": 4})]


@pytest.mark.parametrize("name, options", CATALOG)
def test_catalog_brackets_agree_with_sympy_jacobians(name, options):
    system = lc.load_system(name, **options)
    S = system_to_sympy(system)
    assert [s.name for s in S.state] == list(system.state_names)
    for w in lc.hall_basis(list(system.field_names), 3):
        translated = bracket_sympy(system, w)
        independent = S.bracket(w)
        assert sp.simplify(translated - independent) == sp.zeros(system.dimension, 1), w


@pytest.mark.parametrize("name, options", CATALOG)
def test_catalog_round_trip_at_random_points(name, options):
    system = lc.load_system(name, **options)
    S = system_to_sympy(system)
    rng = np.random.default_rng(7)
    words = lc.hall_basis(list(system.field_names), 3)
    mats = {w: bracket_sympy(system, w) for w in words}
    for _ in range(3):
        x = rng.normal(size=system.dimension)
        env = dict(zip(S.state, map(mpmath.mpf, x)))
        for w in words:
            assert_rel(mp_matrix(mats[w], env).ravel(), system.evaluate(w, x))


@pytest.fixture(scope="module")
def lin():
    return lc.load_system("purcell-wall-linearized")


def test_purcell_round_trip_at_random_points(lin):
    S = system_to_sympy(lin)
    assert set(S.fields) == {"h_m", "h_p"}
    rng = np.random.default_rng(11)
    params = {"L_m": 0.9, "L_0": 1.3, "L_p": 1.1, "r": 0.01, "mu": 1.0}
    fields = {nm: S.fields[nm] for nm in lin.field_names}  # evaluated SymPy (default)
    deep = {w: bracket_sympy(lin, w, evaluate=False) for w in ("[h_m,h_p]", "[h_m,[h_m,h_p]]")}
    for _ in range(3):
        x = np.array([rng.normal(), rng.uniform(1.5, 3), rng.uniform(-0.3, 0.3), rng.uniform(-1, 1), rng.uniform(-1, 1)])
        env = {**dict(zip(S.state, map(mpmath.mpf, x))), **{s: mpmath.mpf(params[s.name]) for s in S.params}}
        for nm, mat in fields.items():
            assert_rel(mp_matrix(mat, env).ravel(), lin.evaluate(nm, x, params))
        for w, mat in deep.items():
            assert_rel(mp_matrix(mat, env).ravel(), lin.evaluate(w, x, params))


def test_system_to_sympy_defaults_and_errors():
    S = system_to_sympy(lc.load_system("purcell-free"))
    assert S.param_defaults[sp.Symbol("ratio", real=True)] == sp.Rational(1, 2)
    assert set(S.symbols) >= {"x", "y", "theta", "L_m", "mu"}
    with pytest.raises(SymbolicError, match="DriftlessSystem"):
        system_to_sympy("heisenberg")
    with pytest.raises(SymbolicError, match="DriftlessSystem"):
        bracket_sympy(None, "[f,g]")
    s = ca.SX.sym("r")
    p = ca.SX.sym("r")
    clash = DriftlessSystem(ca.vertcat(s), {"f": ca.vertcat(p)}, params=p, param_defaults={"r": 1.0})
    with pytest.raises(SymbolicError, match="both a state variable and a parameter"):
        system_to_sympy(clash)


# ------------------------------------------------------------------------ closed forms


def test_closed_form_of_the_heisenberg_bracket():
    h = lc.load_system("heisenberg")
    cf = closed_form(h, "[f,g]")
    assert isinstance(cf, ClosedForm)
    assert cf.expr == sp.Matrix([0, 0, 2]) and cf.exact
    x, y = sp.symbols("x y", real=True)
    f = closed_form(h, ["f", "g", "[f,g]"], keep=["x", "y"], det=True)
    assert f.expr == sp.Matrix([[1, 0, 0], [0, 1, 0], [-y, x, 2]])
    assert f.det == 2
    assert f.symbols == {"x": x, "y": y}
    assert f.verified is not None and f.verified < 1e-14
    assert f.seconds >= 0 and "2" in f.latex("det")
    assert f.latex().startswith("\\left[")
    # the method form of the issue: system.closed_form(word, at=..., keep=...)
    m = h.closed_form(["f", "g", "[f,g]"], keep=["x", "y"], det=True)
    assert m.expr == f.expr and m.det == f.det


def test_closed_form_with_trigonometric_atoms_and_new_symbols():
    u = lc.load_system("unicycle")
    th, phi = sp.Symbol("theta", real=True), sp.Symbol("phi", real=True)
    cf = closed_form(u, "[drive,turn]", keep=["theta"])
    assert cf.expr == sp.Matrix([sp.sin(th), -sp.cos(th), 0])
    assert closed_form(u, "[drive,turn]", at={"theta": "2*phi"}).expr == sp.Matrix([sp.sin(2 * phi), -sp.cos(2 * phi), 0])
    assert closed_form(u, "drive", at={"theta": 0}).expr == sp.Matrix([1, 0, 0])
    c, s = sp.symbols("c s", real=True)
    named = closed_form(u, "[drive,turn]", keep={"c": "cos(theta)", "s": "sin(theta)"})
    assert named.expr == sp.Matrix([s, -c, 0])
    assert named.definitions == {c: sp.cos(th), s: sp.sin(th)}
    np.testing.assert_allclose(named.numeric({"theta": 0.3}).ravel(), [math.sin(0.3), -math.cos(0.3), 0])


def test_closed_form_parameters_take_exact_defaults():
    s = ca.SX.sym("s", 2)
    k = ca.SX.sym("k")
    system = DriftlessSystem(s, {"f": ca.vertcat(1, k * s[0] ** 2), "g": ca.vertcat(0, 1)}, params=k,
                             param_defaults={"k": 0.1}, state_names=["a", "b"])
    a = sp.Symbol("a", real=True)
    assert closed_form(system, "f", keep=["a"]).expr == sp.Matrix([1, a**2 / 10])
    kk = sp.Symbol("k", real=True)
    assert closed_form(system, "f", keep=["a", "k"]).expr == sp.Matrix([1, kk * a**2])
    assert closed_form(system, "f", at={"a": 3}, params={"k": "q/2"}).expr == sp.Matrix([1, sp.Symbol("q", real=True) * 9 / 2])
    square = (k * s[0] + 1) ** 2
    assert closed_form(system, square, keep=["a", "k"]).expr[0] == (kk * a + 1) ** 2
    expanded = closed_form(system, square, keep=["a", "k"], simplify=False)
    assert expanded.expr[0] == kk**2 * a**2 + 2 * kk * a + 1


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(word="f"), "y"),  # depends on y, neither given nor kept
        (dict(word="f", at={"w": 1}), "unknown state variable or parameter 'w'"),
        (dict(word="f", keep=["w"]), "unknown state variable or parameter 'w'"),
        (dict(word="f", keep=["y"], at={"y": 1}), "both kept and given"),
        (dict(word="f", keep={"x": "sin(y)"}), "clashes"),
        (dict(word="f", keep={"q": "y**2"}), "function application"),
        (dict(word="f", at={"y": "1+"}), "cannot parse"),
        (dict(word="f", keep=["y"], timeout=-1), "timeout"),
        (dict(word="f", keep=["y"], timeout="soon"), "timeout"),
        (dict(word=["f", "g"], keep=["x", "y"], det=True), "square"),
        (dict(word="h", keep=["y"]), "h"),
        (dict(word="f", at={"y": 1}, params={"y": 2}), "unknown parameter 'y'"),
    ],
)
def test_closed_form_bad_input(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        closed_form(lc.load_system("heisenberg"), **kwargs)


def test_closed_form_of_a_singular_configuration_is_an_error():
    s = ca.SX.sym("s", 2)
    system = DriftlessSystem(s, {"f": ca.vertcat(1, 1 / s[0]), "g": ca.vertcat(0, 1)})
    with pytest.raises(SymbolicError, match="singular at the chosen configuration"):
        closed_form(system, "f", at={"s_0": 0})
    with pytest.raises(SymbolicError, match="singular at the chosen configuration"):
        closed_form(system, "f", at={"s_0": "s_1 - s_1"}, keep=["s_1"])


def test_closed_form_of_an_expression_and_foreign_symbols():
    h = lc.load_system("heisenberg")
    x = h.state[0]
    assert closed_form(h, x**2 + 1, keep=["x"]).expr == sp.Matrix([sp.Symbol("x", real=True) ** 2 + 1])
    with pytest.raises(SymbolicError, match="neither the state"):
        closed_form(h, ca.SX.sym("q") * x, keep=["x"])


# Closed forms of the catalog systems against hand computations with the convention [f,g] = Dg·f − Df·g
# (Df the Jacobian of f). Every state variable is kept, so the result is the vector field itself.
_TH = sp.Symbol("theta", real=True)
_Y = sp.Symbol("y", real=True)
_X2, _X3 = sp.symbols("x2 x3", real=True)

HAND = {
    # unicycle: drive = (cos θ, sin θ, 0), turn = (0, 0, 1); D(turn) = 0, D(drive)·turn = (−sin θ, cos θ, 0)
    "unicycle": ({}, {
        "[drive,turn]": [sp.sin(_TH), -sp.cos(_TH), 0],        # 0 − D(drive)·turn
        "[turn,[drive,turn]]": [sp.cos(_TH), sp.sin(_TH), 0],  # D(v)·turn with v = (sin θ, −cos θ, 0): = drive
        "[drive,[drive,turn]]": [0, 0, 0],                      # D(v)·drive − D(drive)·v, both 0 (no θ-component)
    }),
    # Heisenberg: f = (1, 0, −y), g = (0, 1, x); Dg·f = (0, 0, 1), Df·g = (0, 0, −1); [f,g] is constant
    "heisenberg": ({}, {
        "[f,[f,g]]": [0, 0, 0],                                 # 0 − Df·(0, 0, 2) = 0: Df has no z-column
        "[g,[f,g]]": [0, 0, 0],
    }),
    # Martinet: f = (1, 0, y²/2), g = (0, 1, 0); Df·g = (0, 0, y), Dg = 0
    "martinet": ({}, {
        "[f,g]": [0, 0, -_Y],                                   # 0 − Df·g
        "[g,[f,g]]": [0, 0, -1],                                # D(0, 0, −y)·g − 0
        "[f,[f,g]]": [0, 0, 0],                                 # D(0, 0, −y)·f − Df·(0, 0, −y) = 0 − 0
    }),
    # chained form, n = 5: g1 = (1, 0, x2, x3, x4), g2 = (0, 1, 0, 0, 0); Dg1 shifts: (Dg1·v)_k = v_{k-1}, k ≥ 3
    "chained": ({"n": 5}, {
        "[g1,g2]": [0, 0, -1, 0, 0],                            # 0 − Dg1·e2
        "[g1,[g1,g2]]": [0, 0, 0, 1, 0],                        # 0 − Dg1·(−e3)
        "[g2,[g1,g2]]": [0, 0, 0, 0, 0],                        # constant field, Dg2 = 0
        "[g1,[g1,[g1,g2]]]": [0, 0, 0, 0, -1],                  # 0 − Dg1·e4
        "[g1,[g1,[g1,[g1,g2]]]]": [0, 0, 0, 0, 0],              # Dg1·e5 = 0
    }),
}


@pytest.mark.parametrize("name", list(HAND))
def test_closed_forms_of_catalog_brackets_match_hand_computation(name):
    options, expected = HAND[name]
    system = lc.load_system(name, **options)
    words = list(expected)
    cf = closed_form(system, words, keep=list(system.state_names))
    assert cf.exact and cf.words == tuple(words)
    for k, w in enumerate(words):
        hand = sp.Matrix(expected[w])
        assert sp.simplify(cf.column(k) - hand) == sp.zeros(system.dimension, 1), w
        # the SymPy translation of the CasADi bracket agrees as well
        assert sp.simplify(bracket_sympy(system, w) - hand) == sp.zeros(system.dimension, 1), w


def test_chained_form_brackets_by_hand_at_n_4_with_det():
    """n = 4: g1, g2, [g1,g2], [g1,[g1,g2]] = e1 + x2 e3 + x3 e4, e2, −e3, e4: determinant −1 everywhere."""
    c4 = lc.load_system("chained", n=4)
    words = ["g1", "g2", "[g1,g2]", "[g1,[g1,g2]]"]
    cf = closed_form(c4, words, keep=list(c4.state_names), det=True)
    hand = sp.Matrix([[1, 0, 0, 0], [0, 1, 0, 0], [_X2, 0, -1, 0], [_X3, 0, 0, 1]])
    assert sp.simplify(cf.expr - hand) == sp.zeros(4, 4)
    assert cf.det == hand.det() == -1


def test_closed_form_timeout_is_clean():
    s = ca.SX.sym("s", 2)
    e = s[0]
    for _ in range(14):
        e = e * e + s[1]  # degree 2^14 in s_0: far beyond a 0.5 s budget
    system = DriftlessSystem(s, {"f": ca.vertcat(1, e), "g": ca.vertcat(0, 1)}, state_names=["a", "b"])
    t0 = time.perf_counter()
    with pytest.raises(SimplificationTimeout, match="within 0.5 s"):
        closed_form(system, "[f,g]", keep=["a", "b"], timeout=0.5)
    assert time.perf_counter() - t0 < 5


# ------------------------------------------------------------------ exact rank decisions


def test_martinet_exact_ranks():
    m = lc.load_system("martinet")
    d2 = rank_test(m, [0.0, 0.0, 0.0], depth=2, exact=True)
    assert d2.decision == "exact" and d2.rank == 2 and d2.growth_vector == (2, 2) and not d2.bracket_generating
    d3 = rank_test(m, [0.0, 0.0, 0.0], depth=3, exact=True)
    assert d3.decision == "exact" and d3.rank == 3 and d3.growth_vector == (2, 2, 3)
    assert d3.spanning == ("f", "g", "[g,[f,g]]")
    # numerically [f,g] = (0, 0, -1e-9) is zero (relative size 1e-9 < tol); exactly it is not
    numeric = rank_test(m, [0.0, 1e-9, 0.0], depth=2)
    assert numeric.rank == 2 and numeric.decision == "numeric" and numeric.close
    near = rank_test(m, [0.0, 1e-9, 0.0], depth=2, exact=True)
    assert near.decision == "exact" and near.rank == 3 and near.growth_vector == (2, 3) and near.step == 2
    assert not near.close and "numeric decision was close" in near.certificate
    adaptive = rank_test(m, [0.0, 1e-9, 0.0], exact=True)
    assert adaptive.growth_vector == (2, 3) and adaptive.depth == 2 and adaptive.words[-1] == "[f,g]"
    np.testing.assert_allclose(np.abs(d2.missing), [[0, 0, 1]], atol=1e-12)


@pytest.mark.parametrize("name, options, growth", [("heisenberg", {}, (2, 3)), ("chained", {"n": 5}, (2, 3, 4, 5))])
def test_exact_ranks_of_rational_systems(name, options, growth):
    system = lc.load_system(name, **options)
    rng = np.random.default_rng(3)
    rep = rank_test(system, rng.normal(size=system.dimension), max_depth=len(growth), exact=True)
    assert rep.decision == "exact" and rep.growth_vector == growth and rep.bracket_generating


def test_exact_ranks_see_parameters():
    s = ca.SX.sym("s", 3)
    k = ca.SX.sym("k")
    system = DriftlessSystem(s, {"f": ca.vertcat(1, 0, -k * s[1]), "g": ca.vertcat(0, 1, k * s[0])}, params=k,
                             param_defaults={"k": 1.0})
    assert rank_test(system, params={"k": 1e-12}, exact=True, max_depth=2).growth_vector == (2, 3)
    zero = rank_test(system, params={"k": 0.0}, exact=True, max_depth=2)
    assert zero.decision == "exact" and zero.growth_vector == (2, 2)


def test_unicycle_is_certified():
    rep = rank_test(lc.load_system("unicycle"), [1.0, -2.0, 2.5], exact=True)
    assert rep.decision == "certified" and rep.rank == 3 and "interval arithmetic" in rep.certificate


def test_purcell_linearized_is_certified_at_the_papers_point(lin):
    rep = rank_test(lin, [0.0, 2.0, 0.0, 0.0, 0.0], exact=True)
    assert rep.decision == "certified" and rep.growth_vector == (2, 3, 5)
    assert "5×5 minor" in rep.certificate


def test_rank_deficit_of_a_transcendental_system_is_not_certified():
    """[f, g] = g identically (an involutive distribution with exp): the 3×3 minor is exactly 0."""
    s = ca.SX.sym("s", 3)
    system = DriftlessSystem(s, {"f": ca.vertcat(1, 0, 0), "g": ca.vertcat(0, ca.exp(s[0]), 0)})
    with pytest.warns(lc.ConvergenceWarning, match="could not certify the rank"):  # a failed certificate is loud
        rep = rank_test(system, [0.1, 0.2, 0.3], max_depth=3, exact=True)
    assert rep.decision == "uncertified" and rep.rank == 2
    assert "rank ≥ 2 is certified" in rep.certificate
    ok, text = certify_minor(system, ["f", "g", "[f,g]"], [0, 1, 2], np.array([0.1, 0.2, 0.3]), {})
    assert not ok and "could not be certified" in text


def test_an_exactly_zero_minor_is_never_certified():
    m = lc.load_system("martinet")
    s = ca.SX.sym("s", 3)
    dependent = DriftlessSystem(s, {"f": ca.vertcat(1, 0, ca.sin(s[2])), "g": ca.vertcat(0, ca.exp(s[0]), 0)})
    rng = np.random.default_rng(5)
    for _ in range(5):
        x, z = rng.normal(size=2)
        ok, _ = certify_minor(m, ["f", "g", "[f,g]"], [0, 1, 2], np.array([x, 0.0, z]), {})
        assert not ok
        # [f,g] = g identically: the 3×3 minor of f, g, [f,g] is exactly 0 at every point
        ok, _ = certify_minor(dependent, ["f", "g", "[f,g]"], [0, 1, 2], rng.normal(size=3), {})
        assert not ok
    ok, _ = certify_minor(m, ["f", "g", "[f,g]"], [0, 1, 2], np.array([0.3, 1e-9, 0.0]), {})
    assert ok  # the minor is -1e-9 exactly; 53-bit intervals already separate it from 0


def test_exact_ranks_return_none_for_transcendental_fields():
    u = lc.load_system("unicycle")
    assert exact_ranks(u, np.array([0.0, 0.0, 0.5]), {}, {1: ["drive", "turn"]}, 1, False) is None
    # cos(0) = 1 and sin(0) = 0 are exact: the unicycle at theta = 0 is rational
    rep = rank_test(u, [0.0, 0.0, 0.0], exact=True)
    assert rep.decision == "exact" and rep.growth_vector == (2, 3)


def test_decision_in_outputs():
    rep = rank_test(lc.load_system("martinet"), [0.0, 0.0, 0.0], exact=True)
    d = rep.to_dict()
    assert d["decision"] == "exact" and "rational arithmetic" in d["certificate"]
    assert "schema" in d and "close_reason" in d  # existing keys kept
    assert "decision: exact" in str(rep) and "decision: exact" in rep.to_markdown()
    plain = rank_test(lc.load_system("martinet"), [0.0, 0.0, 0.0])
    assert plain.decision == "numeric" and plain.to_dict()["decision"] == "numeric"
    assert "decision: numeric" in str(plain)
    with pytest.raises(InvalidInputError, match="exact"):
        rank_test(lc.load_system("martinet"), exact="yes")


# ---------------------------------------------------------------------------- loci


def test_locus_of_simple_expressions():
    from liecontrol.symbolic import closed_form_locus

    y, c = sp.symbols("y c", real=True)
    loc = closed_form_locus((y**2 - 2) * (y - 5) / (y + 7), "y", (0.0, 3.0))
    assert loc.values == [pytest.approx(math.sqrt(2), abs=1e-15)] and loc.certified
    assert set(loc.factors) == {y**2 - 2, y - 5}
    ell = sp.Symbol("ell", real=True)
    logs = closed_form_locus(ell - 1, "y", (0.5, 10), definitions={"ell": "log(y)"})
    assert logs.values == [pytest.approx(math.e, rel=1e-15)] and logs.certified
    # a double root: found through its square-free factor, which changes sign
    double = closed_form_locus((y - 1) ** 2 * (c**2 + 1), "y", (0, 2), values={"c": 3})
    assert double.values == [1.0] and double.certified
    # symbolic solve in a monomial, then the branches numerically
    branch = closed_form_locus(y**4 * ell**2 - 3 * ell - 1, "y", (1.1, 4), definitions={"ell": "log(y)"},
                               solve_for="ell*y**2")
    assert len(branch.solutions) == 2 and len(branch.roots) == 1 and branch.certified
    v = float(branch.roots[0].value)
    assert v**4 * math.log(v) ** 2 == pytest.approx(3 * math.log(v) + 1, rel=1e-12)


def test_locus_bad_input():
    from liecontrol.symbolic import closed_form_locus

    y, q = sp.symbols("y q", real=True)
    with pytest.raises(SymbolicError, match="variable"):
        closed_form_locus(y - 1, "x", (0, 2))
    with pytest.raises(SymbolicError, match="still depends on q"):
        closed_form_locus(y - q, "y", (0, 2))
    with pytest.raises(SymbolicError, match="interval"):
        closed_form_locus(y - 1, "y", (2, 0))
    with pytest.raises(SymbolicError, match="samples"):
        closed_form_locus(y - 1, "y", (0, 2), samples=3)
    with pytest.raises(SymbolicError, match="monomial"):
        closed_form_locus(y**2 - 1, "y", (0, 2), solve_for="y + 1")
    with pytest.raises(SymbolicError, match="ClosedForm"):
        closed_form_locus("y - 1", "y", (0, 2))
    with pytest.raises(SymbolicError, match="scalar"):
        closed_form_locus(closed_form(lc.load_system("heisenberg"), "[f,g]"), "y", (0, 2))
