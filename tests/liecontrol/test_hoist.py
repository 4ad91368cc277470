"""Parameter hoisting (liecontrol._hoist): parameter-only subexpressions split out, the values unchanged."""

from __future__ import annotations

import casadi as ca
import numpy as np

import liecontrol as lc
from liecontrol._hoist import hoist


def _depends(e: ca.SX, symbols: ca.SX) -> bool:
    return bool(ca.depends_on(e, symbols))


def test_toy_expression_frontier_and_leaves():
    """Parameter-only operations become q (the largest ones that feed the rest); parameter symbols, constants and
    state-dependent nodes stay; outputs that are parameter-only operations become q themselves."""
    y, k = ca.SX.sym("y", 2), ca.SX.sym("k", 2)
    e = ca.vertcat(k[0] * 2, y[0] * ca.sin(k[1]) + k[0] / k[1], 3.0, k[1], ca.exp(y[1] * ca.cos(k[0] * k[1])))
    h = hoist(e, k)
    assert h is not None and h.q.numel() == h.values.numel() == 4
    assert not _depends(h.values, y)  # q in the parameters alone
    main = h.expression
    assert main.shape == e.shape
    # every operation left in the main expression involves the state (or is a bare symbol / constant)
    assert [_depends(main[i], y) for i in range(5)] == [False, True, False, False, True]
    assert str(main[2]) == "3" and str(main[3]) == "k_1"
    fq = ca.Function("fq", [k], [h.values])
    fm = ca.Function("fm", [y, k, h.q], [main])
    f = ca.Function("f", [y, k], [e])
    rng = np.random.default_rng(0)
    for _ in range(20):
        yv, kv = rng.uniform(-2, 2, 2), rng.uniform(0.5, 2, 2)
        np.testing.assert_array_equal(np.asarray(fm(yv, kv, fq(kv))), np.asarray(f(yv, kv)))


def test_swimmer_fields_are_the_same_to_the_last_bit():
    """The fields and validity values of purcell-wall (the native integrator's function) with the parameter-only
    subexpressions computed apart: equal bit for bit at random states and parameters, with fewer instructions in
    the part evaluated per state."""
    sw = lc.load_system("purcell-wall")
    x, p = sw.state, sw.params
    G = ca.horzcat(*[sw.fields[k] for k in sw.field_names])
    cond = ca.vertcat(*[ca.mmin(e) for e in sw.validity_expressions.values()])
    expr = ca.cse(ca.vertcat(ca.vec(G), cond))
    h = hoist(expr, p)
    assert h is not None and h.q.numel() > 50
    f = ca.Function("f", [x, p], [expr])
    fm = ca.Function("fm", [x, p, h.q], [ca.cse(h.expression)])
    fq = ca.Function("fq", [p], [ca.cse(h.values)])
    assert fm.n_instructions() < f.n_instructions()
    rng = np.random.default_rng(1)
    p0 = np.array([sw.param_defaults[k] for k in sw.param_names])
    for _ in range(10):
        xv = np.array([0.0, 2.0, 0.0, 0.0, 0.0]) + rng.uniform(-0.3, 0.3, 5)
        pv = p0 * rng.uniform(0.9, 1.1, p0.size)
        np.testing.assert_array_equal(np.asarray(fm(xv, pv, fq(pv))), np.asarray(f(xv, pv)))


def test_without_parameters_or_parameter_only_parts_nothing_moves():
    y, k = ca.SX.sym("y", 2), ca.SX.sym("k", 0)
    e = ca.sin(y[0]) * y[1]
    h = hoist(e, k)
    assert h is not None and h.q.numel() == 0 and str(h.expression) == str(e)


def test_a_call_node_is_left_alone():
    m = ca.MX.sym("m", 2)
    solve = ca.Function("solve", [m], [ca.solve(ca.vertcat(ca.horzcat(2 + m[0] ** 2, 1), ca.horzcat(1, 3)), m, "qr")],
                        {"never_inline": True})
    y, k = ca.SX.sym("y", 2), ca.SX.sym("k", 1)
    assert hoist(solve(y * k)[0] + k * 2, k) is None


def test_a_deep_graph_needs_no_recursion():
    """A chain of 5,000 operations (deeper than Python's default recursion limit of 1,000) is walked iteratively;
    after cse its 7 distinct parameter-only terms are the q."""
    y, k = ca.SX.sym("y"), ca.SX.sym("k")
    e = y
    for i in range(5_000):
        e = e * 0.5 + ca.sin(k + i % 7)
    e = ca.cse(e)
    h = hoist(e, k)
    assert h is not None and h.q.numel() == 7
    f, fm, fq = (ca.Function("f", [y, k], [e]), ca.Function("fm", [y, k, h.q], [h.expression]),
                 ca.Function("fq", [k], [h.values]))
    assert float(fm(0.3, 1.2, fq(1.2))) == float(f(0.3, 1.2))
