"""DriftlessSystem: construction, brackets by AD, evaluation and caching.

References: closed-form brackets of the unicycle and of Brockett's
nonholonomic integrator (R. W. Brockett 1982; Murray, Li & Sastry, *A
Mathematical Introduction to Robotic Manipulation*, 1994, ch. 7), the
Lie-algebra identities (antisymmetry, bilinearity, Jacobi), central finite
differences of the fields, and the flow of the group commutator.
"""

import casadi as ca
import numpy as np
import pytest
from tests.helpers import central_jacobian, numeric_field, random_fields_system
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import solve_ivp

import liecontrol as lc
from liecontrol import (
    DriftlessSystem,
    ParameterError,
    SystemDefinitionError,
    ValidityError,
    WordError,
)


def _params_system():
    s = ca.SX.sym("s", 2)
    p = ca.vertcat(ca.SX.sym("a"), ca.SX.sym("b"))
    f = ca.vertcat(1, p[0] * s[0] ** 2)
    g = ca.vertcat(p[1] * ca.sin(s[1]), 1)
    return DriftlessSystem(s, {"f": f, "g": g}, params=p, param_defaults={"a": 2.0, "b": 0.5}, name="pp")


# ----------------------------------------------------------------- construction


def test_attributes():
    sys_ = _params_system()
    assert sys_.dimension == 2
    assert sys_.state_names == ("s_0", "s_1")
    assert sys_.field_names == ("f", "g")
    assert sys_.param_names == ("a", "b")
    assert dict(sys_.param_defaults) == {"a": 2.0, "b": 0.5}
    with pytest.raises(TypeError):
        sys_.param_defaults["a"] = 3.0
    with pytest.raises(AttributeError):
        sys_.dimension = 3
    with pytest.raises(ValueError):
        sys_.default_point[0] = 1.0


def test_list_of_fields_gets_names_g1_g2():
    s = ca.SX.sym("s", 2)
    sys_ = DriftlessSystem(s, [ca.vertcat(1, 0), ca.vertcat(0, s[0])])
    assert sys_.field_names == ("g1", "g2")
    np.testing.assert_allclose(sys_.evaluate("[g1,g2]", [0.0, 0.0]), [0.0, 1.0])


def test_state_names_and_default_point():
    s = ca.SX.sym("s", 2)
    sys_ = DriftlessSystem(s, [ca.vertcat(1, 0)], state_names=["x", "y"], default_point={"y": 2.0})
    np.testing.assert_array_equal(sys_.default_point, [0.0, 2.0])
    np.testing.assert_array_equal(sys_.point({"x": 1.0}), [1.0, 2.0])


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda s, p: dict(state=s.T, fields=[ca.vertcat(1, 0)]), "column of shape"),
        (lambda s, p: dict(state=2 * s, fields=[ca.vertcat(1, 0)]), "pure symbols"),
        (lambda s, p: dict(state=ca.vertcat(s[0], s[0]), fields=[ca.vertcat(1, 0)]), "same symbol twice"),
        (lambda s, p: dict(state=np.zeros(2), fields=[ca.vertcat(1, 0)]), "SX column symbol"),
        (lambda s, p: dict(state=s, fields=[ca.vertcat(1, 0, 0)]), r"shape \(2, 1\)"),
        (lambda s, p: dict(state=s, fields={}), "at least one field"),
        (lambda s, p: dict(state=s, fields="f"), "mapping name"),
        (lambda s, p: dict(state=s, fields={"1f": ca.vertcat(1, 0)}), "not a valid name"),
        (lambda s, p: dict(state=s, fields={"f g": ca.vertcat(1, 0)}), "not a valid name"),
        (lambda s, p: dict(state=s, fields=[ca.vertcat(p, 0)]), "neither state nor parameters"),
        (
            lambda s, p: dict(state=s, fields=[ca.vertcat(p, 0)], params=p, param_defaults={}),
            "lacks a value for parameter",
        ),
        (
            lambda s, p: dict(state=s, fields=[ca.vertcat(p, 0)], params=p, param_defaults={"k": 1.0, "q": 2}),
            "unknown parameter",
        ),
        (
            lambda s, p: dict(state=s, fields=[ca.vertcat(p, 0)], params=p, param_defaults={"k": float("nan")}),
            "must be finite",
        ),
        (lambda s, p: dict(state=s, fields=[ca.vertcat(1, 0)], state_names=["x"]), "sequence of 2 names"),
        (lambda s, p: dict(state=s, fields=[ca.vertcat(1, 0)], state_names=["x", "x"]), "duplicate name"),
        (lambda s, p: dict(state=s, fields=[ca.vertcat(1, 0)], default_point=[1.0]), "default_point"),
        (lambda s, p: dict(state=s, fields=[ca.vertcat(1, 0)], default_point={"q": 1.0}), "unknown state variable"),
        (lambda s, p: dict(state=s, fields=[ca.vertcat(1, 0)], validity={"ok": p}), "neither state nor parameters"),
    ],
)
def test_construction_errors(make, match):
    s = ca.SX.sym("s", 2)
    p = ca.SX.sym("k")
    kwargs = make(s, p)
    with pytest.raises(SystemDefinitionError, match=match):
        DriftlessSystem(kwargs.pop("state"), kwargs.pop("fields"), **kwargs)


def test_construction_errors_are_value_errors():
    assert issubclass(SystemDefinitionError, ValueError)


# ----------------------------------------------------------------- closed forms


def test_unicycle_bracket_closed_form():
    uni = lc.load_system("unicycle")
    rng = np.random.default_rng(0)
    for th in rng.uniform(-np.pi, np.pi, 5):
        x = np.array([0.3, -1.2, th])
        # [drive, turn] = D(turn)·drive − D(drive)·turn = (sin θ, −cos θ, 0)
        np.testing.assert_allclose(uni.evaluate("[drive,turn]", x), [np.sin(th), -np.cos(th), 0.0], atol=1e-15)
        # [drive,[drive,turn]] = 0 and [turn,[drive,turn]] = (cos θ, sin θ, 0) = drive
        np.testing.assert_allclose(uni.evaluate("[drive,[drive,turn]]", x), 0.0, atol=1e-15)
        np.testing.assert_allclose(uni.evaluate("[turn,[drive,turn]]", x), [np.cos(th), np.sin(th), 0], atol=1e-15)


def test_heisenberg_bracket_closed_form():
    h = lc.load_system("heisenberg")
    x = np.array([0.7, -0.4, 3.0])
    np.testing.assert_allclose(h.evaluate("[f,g]", x), [0, 0, 2])
    np.testing.assert_allclose(h.evaluate("[g,f]", x), [0, 0, -2])
    for w in ["[f,[f,g]]", "[g,[f,g]]", "[[f,g],[f,[f,g]]]"]:
        np.testing.assert_allclose(h.evaluate(w, x), 0.0, atol=0)


def test_bracket_returns_sx_column_and_accepts_tuples():
    h = lc.load_system("heisenberg")
    b = h.bracket(("f", "g"))
    assert isinstance(b, ca.SX) and b.shape == (3, 1)
    assert h.bracket("[ f , g ]").shape == (3, 1)
    with pytest.raises(WordError, match="unknown field"):
        h.bracket("[f,q]")
    with pytest.raises(WordError, match="malformed"):
        h.bracket("[f,")


def test_bracket_against_finite_differences():
    """[f,g] = Dg·f − Df·g with Jacobians from central differences of the numeric fields."""
    rng = np.random.default_rng(1)
    coeffs = [rng.normal(size=(3, 9)) for _ in range(2)]
    sys_ = random_fields_system(coeffs, ["f", "g"])
    x = rng.normal(size=3)
    f, g = numeric_field(sys_, "f"), numeric_field(sys_, "g")
    fg = central_jacobian(g, x) @ f(x) - central_jacobian(f, x) @ g(x)
    np.testing.assert_allclose(sys_.evaluate("[f,g]", x), fg, rtol=1e-8, atol=1e-8)
    # one level deeper: [f,[f,g]] from differences of the AD bracket
    b = numeric_field(sys_, "[f,g]")
    ffg = central_jacobian(b, x) @ f(x) - central_jacobian(f, x) @ b(x)
    np.testing.assert_allclose(sys_.evaluate("[f,[f,g]]", x), ffg, rtol=1e-7, atol=1e-7)


# ----------------------------------------------------------------- Lie identities (property tests)

_coeff = arrays(np.float64, (3, 9), elements=st.floats(-2, 2, allow_nan=False, width=64))
_point = arrays(np.float64, (3,), elements=st.floats(-1.5, 1.5, allow_nan=False, width=64))


@settings(max_examples=20, deadline=None)
@given(cf=_coeff, cg=_coeff, ch=_coeff, a=st.floats(-3, 3), b=st.floats(-3, 3), x=_point)
def test_antisymmetry_bilinearity_jacobi(cf, cg, ch, a, b, x):
    sys_ = random_fields_system([cf, cg, ch, a * cf + b * ch], ["f", "g", "h", "k"])
    ev = lambda w: sys_.evaluate(w, x)  # noqa: E731
    scale = 1.0 + max(np.abs(ev(w)).max() for w in ["[f,[g,h]]", "[g,[h,f]]", "[h,[f,g]]"])
    np.testing.assert_allclose(ev("[f,g]"), -ev("[g,f]"), atol=1e-12 * scale)
    np.testing.assert_allclose(ev("[f,f]"), 0.0, atol=0)
    np.testing.assert_allclose(ev("[k,g]"), a * ev("[f,g]") + b * ev("[h,g]"), atol=1e-11 * scale)
    jacobi = ev("[f,[g,h]]") + ev("[g,[h,f]]") + ev("[h,[f,g]]")
    np.testing.assert_allclose(jacobi, 0.0, atol=1e-11 * scale)


# ----------------------------------------------------------------- sign convention by flows


def _commutator_end(sys_: DriftlessSystem, x0: np.ndarray, eps: float) -> np.ndarray:
    """Follow f, g, −f, −g for time ε each (scipy DOP853, tight tolerances)."""
    f, g = numeric_field(sys_, "f"), numeric_field(sys_, "g")
    x = np.asarray(x0, float)
    for field, sign in [(f, 1), (g, 1), (f, -1), (g, -1)]:
        sol = solve_ivp(lambda t, y: sign * field(y), (0, eps), x, method="DOP853", rtol=1e-13, atol=1e-15)
        x = sol.y[:, -1]
    return x


def test_bracket_sign_matches_commutator_flow():
    """The flow of f, g, −f, −g for ε each moves x by ε²[f,g] + O(ε³) (non-nilpotent fields)."""
    s = ca.SX.sym("s", 3)
    f = ca.vertcat(ca.cos(s[2]), ca.sin(s[2]), s[1])
    g = ca.vertcat(s[2], 1 + s[0] ** 2, ca.sin(s[0]))
    sys_ = DriftlessSystem(s, {"f": f, "g": g})
    x0 = np.array([0.2, -0.3, 0.5])
    fg = sys_.evaluate("[f,g]", x0)
    errs = []
    for eps in [0.02, 0.01, 0.005]:
        delta = (_commutator_end(sys_, x0, eps) - x0) / eps**2
        errs.append(np.linalg.norm(delta - fg))
        assert np.linalg.norm(delta + fg) > np.linalg.norm(fg)  # the opposite sign is wrong
    # the remainder is O(ε): halving ε halves the error
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    np.testing.assert_allclose(rates, 1.0, atol=0.15)
    assert errs[-1] < 0.05 * np.linalg.norm(fg)


# ----------------------------------------------------------------- evaluation


def test_evaluate_shapes_and_batch_equals_loop():
    uni = lc.load_system("unicycle")
    rng = np.random.default_rng(2)
    X = rng.normal(size=(7, 3))
    words = ["drive", "[drive,turn]", "[turn,[drive,turn]]"]
    assert uni.evaluate("drive", X[0]).shape == (3,)
    assert uni.evaluate("drive", X).shape == (7, 3)
    assert uni.evaluate(words, X[0]).shape == (3, 3)
    batch = uni.evaluate(words, X)
    assert batch.shape == (3, 7, 3)
    loop = np.array([[uni.evaluate(w, x) for x in X] for w in words])
    np.testing.assert_allclose(batch, loop, rtol=0, atol=1e-15)
    # a mapping names coordinates of the default point; None is the default point
    np.testing.assert_allclose(uni.evaluate("drive", {"theta": np.pi / 2}), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(uni.evaluate("drive"), [1, 0, 0])


def test_parameters_are_symbolic_and_compiled_once():
    sys_ = _params_system()
    x = np.array([0.5, 0.25])
    fn = sys_.bracket_function(["[f,g]"])
    assert sys_.bracket_function(["[f,g]"]) is fn  # cached
    assert sys_.bracket_function(["[ f,g ]"]) is fn  # same canonical word
    # [f,g] = Dg f − Df g; Df = [[0,0],[2 a s0, 0]], Dg = [[0, b cos s1],[0,0]]
    def closed(a, b):
        f = np.array([1, a * x[0] ** 2])
        g = np.array([b * np.sin(x[1]), 1])
        dg = np.array([[0, b * np.cos(x[1])], [0, 0]])
        df = np.array([[0, 0], [2 * a * x[0], 0]])
        return dg @ f - df @ g

    np.testing.assert_allclose(sys_.evaluate("[f,g]", x), closed(2.0, 0.5), rtol=1e-14)
    np.testing.assert_allclose(sys_.evaluate("[f,g]", x, {"a": -1.0}), closed(-1.0, 0.5), rtol=1e-14)
    assert sys_.bracket_function(["[f,g]"]) is fn
    # one parameter value per point of a batch
    a = np.linspace(-1, 1, 5)
    out = sys_.evaluate("[f,g]", np.tile(x, (5, 1)), {"a": a})
    np.testing.assert_allclose(out, [closed(ai, 0.5) for ai in a], rtol=1e-14)
    # parameter arrays at a single point broadcast the point
    np.testing.assert_allclose(sys_.evaluate("[f,g]", x, {"a": a}), out)
    # new defaults share the compiled functions
    other = sys_.with_param_defaults(b=2.0)
    assert other.bracket_function(["[f,g]"]) is fn
    np.testing.assert_allclose(other.evaluate("[f,g]", x), closed(2.0, 2.0), rtol=1e-14)
    assert sys_.param_defaults["b"] == 0.5


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(at=[1.0, 2.0, 3.0]), lc.InvalidInputError, r"shape \(2,\) or \(N, 2\)"),
        (dict(at=[[1.0, 2.0, 3.0]]), lc.InvalidInputError, r"shape \(2,\) or \(N, 2\)"),
        (dict(at=[np.nan, 0.0]), lc.InvalidInputError, "non-finite"),
        (dict(at=np.array([0.0, np.inf])), lc.InvalidInputError, "non-finite"),  # a float64 array of shape (n,)
        (dict(at="ab"), lc.InvalidInputError, "must be an array"),
        (dict(at=[0.0, 0.0], params={"c": 1.0}), ParameterError, r"unknown parameter\(s\) c.*a, b"),
        (dict(at=[0.0, 0.0], params={"a": np.inf}), ParameterError, "finite"),
        (dict(at=[0.0, 0.0], params={"a": "x"}), ParameterError, "number"),
        (dict(at=np.zeros((3, 2)), params={"a": [1.0, 2.0]}), ParameterError, "batch has 3"),
        (dict(at=[0.0, 0.0], params={"a": np.ones((2, 2))}), ParameterError, "1-D"),
    ],
)
def test_evaluate_bad_input(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        _params_system().evaluate("[f,g]", **kwargs)


def test_evaluate_bad_words():
    sys_ = _params_system()
    with pytest.raises(lc.InvalidInputError, match="empty"):
        sys_.evaluate([], [0.0, 0.0])
    with pytest.raises(WordError):
        sys_.evaluate(["f", "[f,h]"], [0.0, 0.0])


def test_validity_conditions_are_checked():
    s = ca.SX.sym("s", 2)
    r = ca.SX.sym("r")
    # a field that is singular at s1 = 0, valid only for s1 > r
    sys_ = DriftlessSystem(
        s,
        {"f": ca.vertcat(1 / s[1], 0), "g": ca.vertcat(0, 1)},
        params=r,
        param_defaults={"r": 0.1},
        validity={"clearance": (ca.vertcat(s[1] - r, s[1] + 5), "distance above the floor minus r")},
        name="floor",
    )
    assert dict(sys_.validity_conditions) == {"clearance": "distance above the floor minus r"}
    np.testing.assert_allclose(sys_.evaluate("[f,g]", [0.0, 0.5]), [4.0, 0.0])
    with pytest.raises(ValidityError, match=r"condition 'clearance'.*-0\.05.*must be > 0"):
        sys_.evaluate("[f,g]", [0.0, 0.05])
    with pytest.raises(ValidityError, match=r"1 of 3 points fail"):
        sys_.evaluate("f", [[0, 1.0], [0, 0.0], [0, 2.0]])
    with pytest.raises(ValidityError, match="clearance"):
        sys_.evaluate("f", [0.0, 0.5], params={"r": 0.6})
    sys_.check_validity([0.0, 1.0])
    with pytest.raises(ValidityError):
        sys_.check_validity([0.0, -1.0])


def _rod_system(length: float = 1.0, thickness: float = 0.1) -> DriftlessSystem:
    """A rod of ``length`` and ``thickness`` (parameters) sliding on a line, valid for ``length > 2·thickness``."""
    s, L, r = ca.SX.sym("s"), ca.SX.sym("L"), ca.SX.sym("r")
    return DriftlessSystem(
        ca.vertcat(s), {"f": ca.vertcat(L)}, params=ca.vertcat(L, r), param_defaults={"L": length, "r": thickness},
        validity={"slender": (L - 2 * r, "L > 2r"), "ahead": (s + 10, "s > -10")}, name="rod",
    )


def test_conditions_on_the_parameters_alone_are_checked_where_parameters_enter():
    """``slender`` does not depend on the state: it holds or fails at every state, so it is a condition on the
    parameter values, checked at the defaults, in ``with_param_defaults`` and (as before) at evaluation."""
    rod = _rod_system()
    with pytest.raises(ParameterError, match=r"the parameters L = 0\.1, r = 0\.1 of 'rod' fail its condition "
                                             r"'slender' \(L > 2r\): it is -0\.1, it must be > 0"):
        _rod_system(length=0.1)
    with pytest.raises(ParameterError, match="slender"):
        rod.with_param_defaults(r=0.5)
    assert rod.with_param_defaults(r=0.4).param_defaults["r"] == 0.4
    with pytest.raises(ValidityError, match="slender"):
        rod.evaluate("f", [0.0], {"r": 0.5})
    # the state-dependent condition does not make the defaults invalid; a pickled copy checks the same
    import pickle

    back = pickle.loads(pickle.dumps(rod))
    with pytest.raises(ParameterError, match="slender"):
        back.with_param_defaults(L=0.1)


def test_non_finite_fields_are_errors_not_nans():
    s = ca.SX.sym("s", 2)
    sys_ = DriftlessSystem(s, {"f": ca.vertcat(1 / s[0], 0), "g": ca.vertcat(0, 1)}, name="sing")
    with pytest.raises(ValidityError, match="not finite.*s_0=0"):
        sys_.evaluate("f", [0.0, 1.0])


def test_any_system_name_compiles():
    s = ca.SX.sym("s", 3)
    x, y = s[0], s[1]
    odd = DriftlessSystem(s, {"f": ca.vertcat(1, 0, -y), "g": ca.vertcat(0, 1, x)}, name="<b>a&&b __ 3")
    assert lc.rank_test(odd).growth_vector == (2, 3)
    np.testing.assert_allclose(lc.simulate(odd, lc.commutator_stroke(odd, "[f,g]", 0.1), [0, 0, 0]).final,
                               [0, 0, 0.02], atol=1e-12)
