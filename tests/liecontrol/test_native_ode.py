"""The native stroke integrator (Dormand–Prince 8(5,3) in C): its tableau, its order, and its place in ``simulate``.

References: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., Springer
1993 — section II.2 (order conditions: one per rooted tree ``t``, ``Σ b_i Φ_i(t) = 1/γ(t)``), II.4 (step-size
control), II.10 (the method DOP853: order 8, embedded estimators of orders 5 and 3, dense output of order 7).
"""

from __future__ import annotations

import itertools

import casadi as ca
import numpy as np
import pytest

import liecontrol as lc
from liecontrol import DriftlessSystem, SimulationError, Stroke, ValidityError, simulate
from liecontrol import _jit, _native_ode, _simulate
from liecontrol._native_ode import coefficients, native_integrator

needs_cc = pytest.mark.skipif(lc._compile.compiler() is None, reason="no C compiler")


# --------------------------------------------------------------------------- the tableau


def trees(order: int) -> list[tuple]:
    """Rooted trees with ``order`` vertices, each a sorted tuple of its subtrees (the leaf is ``()``)."""
    if order == 1:
        return [()]
    found = set()
    for parts in _partitions(order - 1):
        for children in itertools.product(*(trees(p) for p in parts)):
            found.add(tuple(sorted(children)))
    return sorted(found)


def _partitions(n: int, largest: int | None = None) -> list[tuple[int, ...]]:
    largest = n if largest is None else largest
    if n == 0:
        return [()]
    return [(k, *rest) for k in range(min(n, largest), 0, -1) for rest in _partitions(n - k, k)]


def weights(A: np.ndarray, t: tuple) -> np.ndarray:
    """The elementary weights ``Φ_i(t)``: 1 for the leaf, ``Π_children (A Φ(child))_i`` otherwise."""
    out = np.ones(A.shape[0])
    for child in t:
        out = out * (A @ weights(A, child))
    return out


def gamma(t: tuple) -> int:
    """The density ``γ(t) = |t| · Π γ(children)``."""
    size = lambda s: 1 + sum(size(c) for c in s)  # noqa: E731
    return size(t) * int(np.prod([gamma(c) for c in t]))


def test_tree_counts():
    """1, 1, 2, 4, 9, 20, 48, 115 rooted trees of orders 1-8 (OEIS A000081)."""
    assert [len(trees(q)) for q in range(1, 9)] == [1, 1, 2, 4, 9, 20, 48, 115]


def test_tableau_satisfies_every_order_condition_up_to_8():
    tab = coefficients()
    A, b, c = tab["A"][:12, :12], tab["B"], tab["C"][:12]
    np.testing.assert_allclose(tab["A"].sum(axis=1), tab["C"], atol=1e-14)  # c_i = Σ_j a_ij (all 16 stages)
    np.testing.assert_allclose(tab["A"][12, :12], b, rtol=0, atol=0)  # the 13th evaluation is f(y_new)
    for q in range(1, 9):  # 200 conditions: Σ b = 1, Σ b c = 1/2, ..., Σ b_i a_ij c_j = 1/6, ...
        for t in trees(q):
            assert b @ weights(A, t) == pytest.approx(1 / gamma(t), abs=2e-13), (q, t)
    assert abs(b @ c**8 - 1 / 9) > 1e-6  # order 8 exactly: the quadrature condition of order 9 fails


@pytest.mark.parametrize("which, order", [("E5", 5), ("E3", 3)])
def test_embedded_estimators_have_orders_5_and_3(which, order):
    """``b − E`` are the weights of the embedded solutions (HNW II.10: orders 5 and 3)."""
    tab = coefficients()
    A, c = tab["A"][:12, :12], tab["C"][:12]
    bhat = tab["B"] - tab[which][:12]
    assert tab[which][12] == 0
    for q in range(1, order + 1):
        for t in trees(q):
            assert bhat @ weights(A, t) == pytest.approx(1 / gamma(t), abs=2e-13)
    assert abs(bhat @ c**order - 1 / (order + 1)) > 1e-5


def test_dense_output_is_exact_on_a_constant_field():
    """With every stage equal (a constant field), the interpolant must be the straight line: its lower coefficients
    vanish by construction, so each row of ``D`` (its four highest ones) must sum to zero."""
    D = coefficients()["D"]
    np.testing.assert_allclose(D.sum(axis=1), 0.0, atol=1e-10)
    assert np.abs(D).max() > 100  # not trivially zero


# --------------------------------------------------------------------------- the compiled method


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("native_ode")


@pytest.fixture
def warm(cache, monkeypatch):
    """One disk cache for the module's libraries (each model compiled once)."""
    monkeypatch.setenv("LIECONTROL_CACHE", str(cache))
    return cache


def circle(t: np.ndarray) -> np.ndarray:
    """The unicycle with ``u = (1, 1)`` from 0: ``(sin t, 1 − cos t, t)``."""
    return np.stack([np.sin(t), 1 - np.cos(t), t], axis=-1)


@needs_cc
def test_measured_convergence_order_is_8(warm):
    """On the unicycle's circle (closed form above) the global error falls as (steps)^-8: the slope of
    log(error) against log(accepted steps) over tolerances 1e-5..1e-10, with one watch point (no interpolation)."""
    uni = lc.load_system("unicycle")
    fast = native_integrator(uni, True)
    tau = 40.0
    errs, steps = [], []
    for tol in 10.0 ** -np.arange(5, 11):
        out = fast.run(np.zeros((1, 3)), np.ones((1, 1, 2)), np.array([[tau]]), np.zeros((1, 0)), rtol=tol,
                       atol=tol, points=1, max_steps=10**6, limit=np.inf, dense=False)
        errs.append(np.abs(out.ends[0, -1] - circle(np.array(tau))).max())
        steps.append(out.counts[1])
    slope = -np.polyfit(np.log(steps), np.log(errs), 1)[0]
    assert 7.0 < slope < 9.0, (slope, steps, errs)


@needs_cc
def test_dense_output_on_the_closed_form(warm):
    """The watch points (dense output of order 7) of a circle of 5 radians lie on the circle."""
    uni = lc.load_system("unicycle")
    r = simulate(uni, Stroke([5.0], [[1.0, 1.0]], uni.field_names), [0, 0, 0], dense=25, jit=True)
    np.testing.assert_allclose(r.trajectory, circle(r.times), rtol=0, atol=1e-9)


@needs_cc
@pytest.mark.parametrize("name", ["unicycle", "heisenberg", "martinet", "chained", "purcell-wall"])
def test_both_integrators_agree_to_the_tolerance(warm, name):
    """Native DOP853 and CVODES (virtual machine) on random 5-segment strokes, against scipy DOP853 at rtol 1e-13."""
    from tests.liecontrol.test_simulate import random_stroke, reference_end

    system = lc.load_system(name)
    x0 = {"purcell-wall": [0.0, 1.5, 0.1, 0.2, -0.3]}.get(name, 0.1 * np.arange(1, system.dimension + 1))
    stroke = random_stroke(system, 5, 11, 0.3)
    ref = reference_end(system, stroke, x0)
    fast = simulate(system, stroke, x0, jit=True, dense=True)
    vm = simulate(system, stroke, x0, jit=False, dense=True)
    np.testing.assert_allclose(fast.final, ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(vm.final, ref, rtol=0, atol=5e-9)
    np.testing.assert_allclose(fast.trajectory, vm.trajectory, rtol=0, atol=1e-8)
    np.testing.assert_array_equal(fast.times, vm.times)
    assert fast.segment_states.shape == vm.segment_states.shape


@needs_cc
def test_paper_stroke_on_both_integrators(warm):
    """The paper's stroke ``[h_m,h_p]`` at ξ = 0.1 from (0, 2, 0, 0, 0): both integrators within 1e-9 of CVODES at
    rtol 1e-13, the native one far closer."""
    sw = lc.load_system("purcell-wall")
    stroke = lc.commutator_stroke(sw, "[h_m,h_p]", 0.1)
    x0 = [0.0, 2.0, 0.0, 0.0, 0.0]
    tight = simulate(sw, stroke, x0, rtol=1e-13, atol=1e-15, jit=False).final
    fast = simulate(sw, stroke, x0, jit=True).final
    vm = simulate(sw, stroke, x0, jit=False).final
    np.testing.assert_allclose(fast, tight, rtol=0, atol=1e-12)
    np.testing.assert_allclose(vm, tight, rtol=0, atol=1e-9)


@needs_cc
def test_a_gently_turning_segment_is_tried_in_one_step(warm):
    """A stroke's first segment starts with one step over the whole segment when its velocity turns by less than
    WHOLE_TURN radians. On the paper stroke each segment then passes the error test in one step (4 steps, 1 + 4·12
    field evaluations: the start, whose fields also give the validity check and the first velocity, and 12 stages a
    step, the last at the segment's end, whose fields give the next segment's first velocity; no dense output,
    every state valid), and the end state is CVODES' at rtol 1e-13 to 1e-12."""
    sw = lc.load_system("purcell-wall")
    stroke = lc.commutator_stroke(sw, "[h_m,h_p]", 0.1)
    x0 = np.array([[0.0, 2.0, 0.0, 0.0, 0.0]])
    p = np.array([[sw.param_defaults[k] for k in sw.param_names]])
    out = native_integrator(sw, True).run(x0, np.asarray(stroke.controls, float)[None],
                                          np.asarray(stroke.durations, float)[None], p, rtol=1e-10, atol=1e-12,
                                          points=8, max_steps=10**4, limit=np.inf, dense=False)
    assert (out.turn < _native_ode.WHOLE_TURN).all()
    assert out.counts.tolist() == [49, 4, 0]
    tight = simulate(sw, stroke, x0[0], rtol=1e-13, atol=1e-15, jit=False).final
    np.testing.assert_allclose(out.ends[0, -1], tight, rtol=0, atol=1e-12)


@needs_cc
def test_a_whole_segment_step_that_is_too_long_is_rejected(warm):
    """The unicycle's arc of 0.6 (turning 0.42 rad < WHOLE_TURN) at rtol = atol = 1e-10: the whole-segment step
    fails the error test, and the end state still meets the tolerance against the closed form (sin t, 1 − cos t, t)."""
    uni = lc.load_system("unicycle")
    tau = 0.6
    out = native_integrator(uni, True).run(np.zeros((1, 3)), np.ones((1, 1, 2)), np.array([[tau]]),
                                           np.zeros((1, 0)), rtol=1e-10, atol=1e-10, points=1, max_steps=10**4,
                                           limit=np.inf, dense=False)
    assert out.turn[0, 0] < _native_ode.WHOLE_TURN and out.counts[2] >= 1
    np.testing.assert_allclose(out.ends[0, -1], circle(np.array(tau)), rtol=0, atol=1e-9)


@needs_cc
def test_batch_over_threads_equals_the_loop_bit_for_bit(warm, monkeypatch):
    """A batch of 40 strokes split over 2 threads (re-entrant C, work arrays per call) gives exactly the single
    runs."""
    monkeypatch.setenv("LIECONTROL_THREADS", "2")
    sw = lc.load_system("purcell-wall")
    strokes = [lc.commutator_stroke(sw, "[h_m,h_p]", float(v)) for v in np.linspace(0.01, 0.2, 40)]
    batch = simulate(sw, strokes, [0.0, 2.0, 0.0, 0.0, 0.0], jit=True, dense=True)
    for j in (0, 13, 39):
        one = simulate(sw, strokes[j], [0.0, 2.0, 0.0, 0.0, 0.0], jit=True, dense=True)
        np.testing.assert_array_equal(batch.final[j], one.final)
        np.testing.assert_array_equal(batch.trajectory[j], one.trajectory)


@needs_cc
def test_automatic_mode_switches_to_native_after_the_background_build(tmp_path, monkeypatch):
    """``jit=None``: CVODES on the virtual machine while the work is below a tenth of the estimated compile time
    (the unicycle's tiny fields never reach it); with ``$LIECONTROL_JIT=eager`` the build starts on the first call,
    in the background, and a call after it has finished runs natively."""
    monkeypatch.setenv("LIECONTROL_CACHE", str(tmp_path))
    monkeypatch.delenv(_jit.ENV, raising=False)
    uni = lc.load_system("unicycle")
    stroke = Stroke([1.0, 2.0], [[1.0, 0.5], [0.3, -1.0]], uni.field_names)
    vm = simulate(uni, stroke, [0, 0, 0], jit=False).final
    np.testing.assert_array_equal(simulate(uni, [stroke] * 50, [0, 0, 0]).final[7], vm)
    assert not _jit.pending() and not list(tmp_path.glob("*.so"))
    monkeypatch.setenv(_jit.ENV, "eager")
    fresh = lc.load_system("unicycle")
    np.testing.assert_array_equal(simulate(fresh, stroke, [0, 0, 0]).final, vm)  # the first call never waits
    assert _jit.wait(600)
    assert list(tmp_path.glob("*_ode_*.so"))
    after = simulate(fresh, stroke, [0, 0, 0]).final
    np.testing.assert_array_equal(after, simulate(fresh, stroke, [0, 0, 0], jit=True).final)
    assert np.abs(after - vm).max() > 0  # another integrator


@needs_cc
def test_jit_0_keeps_cvodes_with_a_warm_cache(warm, monkeypatch):
    uni = lc.load_system("unicycle")
    stroke = Stroke([1.0, 2.0], [[1.0, 0.5], [0.3, -1.0]], uni.field_names)
    native = simulate(uni, stroke, [0, 0, 0], jit=True).final  # the library is in the cache now
    vm = simulate(uni, stroke, [0, 0, 0], jit=False).final
    monkeypatch.setenv(_jit.ENV, "0")
    np.testing.assert_array_equal(simulate(uni, stroke, [0, 0, 0]).final, vm)
    assert native_integrator(uni, None) is None
    monkeypatch.delenv(_jit.ENV)
    np.testing.assert_array_equal(simulate(lc.load_system("unicycle"), stroke, [0, 0, 0]).final, native)


def test_without_a_compiler_every_mode_runs_cvodes(tmp_path, monkeypatch):
    monkeypatch.setenv("LIECONTROL_CACHE", str(tmp_path))
    monkeypatch.setenv(_jit.ENV, "eager")  # would build at once if there were a compiler
    monkeypatch.setattr(lc._compile, "compiler", lambda: None)
    h = lc.load_system("heisenberg")
    s = lc.commutator_stroke(h, "[f,g]", 0.2)
    vm = simulate(h, s, [0, 0, 0], jit=False).final
    for jit in (None, True):
        np.testing.assert_array_equal(simulate(h, s, [0, 0, 0], jit=jit).final, vm)
    assert native_integrator(h, None) is None and native_integrator(h, True) is None
    assert not list(tmp_path.glob("*.so"))
    assert not _jit.pending()


# --------------------------------------------------------------------------- failures, as on CVODES


@needs_cc
@pytest.mark.parametrize("jit", [True, False])
def test_swimmer_touching_the_wall_is_watched(warm, jit):
    """Bending the left link towards the wall from y = 0.3: its tip touches it at t = 0.7636 (as on CVODES)."""
    sw = lc.load_system("purcell-wall")
    stroke = Stroke([3.0], [[1.0, 0.0]], sw.field_names)
    with pytest.raises(ValidityError, match=r"t = 0\.7636.*segment 1 of 1.*wall_clearance.*alpha_m=0\.7636"):
        simulate(sw, stroke, {"y": 0.3}, jit=jit)
    with pytest.raises(ValidityError, match=r"segment 2 of 2.*wall_clearance"):  # a later segment, in a batch
        simulate(sw, [Stroke([0.5, 3.0], [[0.0, 0.1], [1.0, 0.0]], sw.field_names)] * 3, {"y": 0.3}, jit=jit)
    with pytest.raises(ValidityError, match="outside the validity.*wall_clearance"):  # the start state
        simulate(sw, stroke, {"y": 0.001}, jit=jit)


@needs_cc
def test_turning_of_a_multiple_of_an_earlier_control_is_scaled_not_evaluated(warm):
    """The turning τκ with κ = |Dv·v|/|v|, v = G(x)u, is homogeneous of degree 1 in u: a segment whose control is
    c times an earlier one's gets |c|·(τ_k/τ_i) times that segment's turning. Checked against the turning function
    evaluated segment by segment at the stroke's start (liecontrol._simulate.turning_function)."""
    sw = lc.load_system("purcell-wall")
    U = np.array([[0.1, 0.0], [0.0, 0.1], [-0.2, 0.0], [0.0, -0.1], [0.3, 0.2], [0.6, 0.4], [0.3, 0.0]])
    T = np.array([1.0, 2.0, 0.5, 1.0, 1.0, 0.25, 0.0])
    x0 = np.array([0.0, 2.0, 0.1, 0.2, -0.3])
    p = np.array([sw.param_defaults[k] for k in sw.param_names])
    out = native_integrator(sw, True).run(x0[None], U[None], T[None], p[None], rtol=1e-10, atol=1e-12, points=2,
                                          max_steps=10**4, limit=np.inf, dense=False)
    direct = [float(_simulate.turning_function(sw)(x0, u, t, p)) for u, t in zip(U, T)]
    np.testing.assert_allclose(out.turn[0], direct, rtol=1e-12, atol=1e-300)
    assert direct[-1] == 0.0 and min(direct[:-1]) > 0


def band_system(lo: float, hi: float) -> DriftlessSystem:
    """``x' = u`` on the line, valid outside the band ``lo < x < hi`` (condition ``band``)."""
    s = ca.SX.sym("s", 1)
    return DriftlessSystem(s, {"f": ca.SX(1)}, name=f"band_{int(lo * 1000)}_{int(hi * 1000)}",
                           validity={"band": (s - lo) * (s - hi)})


def test_dop853_nodes_of_the_band_tests():
    """The stage nodes c_i of DOP853 (HNW II.10) that the band tests below rely on: 0.3074 is one, none lies in
    (0.49, 0.51), 0.6 is one."""
    c = coefficients()["C"][:12]
    assert np.any(np.abs(c - 0.3074) < 1e-3) and not np.any((c > 0.49) & (c < 0.51)) and np.any(c == 0.6)


@needs_cc
def test_a_stage_outside_validity_sends_its_step_to_the_watch_points(warm):
    """x = t through the band (0.30, 0.31): one step over [0, 1] (no turning), whose stage at c = 0.3074 is in the
    band. The integrator then checks the step's watch points (dense output: 3 more right-hand sides), which all lie
    outside it: no failure, as on CVODES, which checks the watch points only."""
    sys_ = band_system(0.30, 0.31)
    clear = band_system(0.70, 0.71)  # no stage or watch point in its band: the watch points are not evaluated
    fast = native_integrator(sys_, True)
    args = dict(rtol=1e-10, atol=1e-12, points=8, max_steps=100, limit=np.inf, dense=False)
    out = fast.run(np.zeros((1, 1)), np.ones((1, 1, 1)), np.ones((1, 1)), np.zeros((1, 0)), **args)
    ref = native_integrator(clear, True).run(np.zeros((1, 1)), np.ones((1, 1, 1)), np.ones((1, 1)),
                                             np.zeros((1, 0)), **args)
    assert out.status.tolist() == [_native_ode.OK] and out.counts.tolist() == [16, 1, 0]
    assert ref.counts.tolist() == [13, 1, 0]
    for jit in (True, False):
        np.testing.assert_allclose(simulate(sys_, Stroke([1.0], [[1.0]], ("f",)), [0.0], jit=jit).final, [1.0],
                                   rtol=0, atol=1e-12)


@needs_cc
@pytest.mark.parametrize("jit", [True, False])
def test_a_watch_point_in_the_band_is_reported_where_cvodes_reports_it(warm, jit):
    """x = t through the band (0.58, 0.64), which it leaves again: the stage at c = 0.6 is in it, so the step's
    watch points are checked; the first one in the band is t = 0.625, and bisection from the one before (0.5)
    reports where the band is entered, t = 0.58, on both integrators. (Bisecting the whole segment from its end, a
    valid state again, found no failure and reported a non-finite state at t = 1.)"""
    sys_ = band_system(0.58, 0.64)
    with pytest.raises(ValidityError, match=r"t = 0\.58 .*segment 1 of 1.*band.*s=0\.58\)"):
        simulate(sys_, Stroke([1.0], [[1.0]], ("f",)), [0.0], jit=jit)


@needs_cc
@pytest.mark.parametrize("jit", [True, False])
def test_step_budget_and_blow_up(warm, jit):
    uni = lc.load_system("unicycle")
    tau = 2e4
    stroke = Stroke([tau], [[1.0, 1.0]], uni.field_names)
    with pytest.raises(SimulationError, match=r"ran out of steps.*max_steps = 2000 .*raise `max_steps`"):
        simulate(uni, stroke, [0, 0, 0], max_steps=2000, jit=jit)
    with pytest.raises(lc.BudgetError, match=r"max_steps = 10000.*segment 2 of 2"):
        simulate(uni, Stroke([1.0, 1e9], [[1.0, 0.0], [1.0, 1.0]], uni.field_names), [0, 0, 0], jit=jit)
    s = ca.SX.sym("s", 1)
    blow = DriftlessSystem(s, {"f": s**2}, name="blow")  # x' = x²: x = 1/(1 − t) from 1, infinite at t = 1
    with pytest.raises(SimulationError, match=r"t = 1 \(segment 1 of 1"):
        simulate(blow, Stroke([2.0], [[1.0]], ("f",)), [1.0], jit=jit)


@needs_cc
def test_a_segment_above_the_budget_is_refused_before_any_step(warm):
    """The circle of duration 1e9 turns by 1e9/√2 radians: refused in C before integrating anything."""
    fast = native_integrator(lc.load_system("unicycle"), True)
    out = fast.run(np.zeros((2, 3)), np.ones((2, 2, 2)), np.array([[1.0, 1.0], [1.0, 1e9]]), np.zeros((2, 0)),
                   rtol=1e-10, atol=1e-12, points=8, max_steps=10000, limit=10000 * 8, dense=False)
    assert out.refused and out.counts.tolist() == [0, 0, 0]
    np.testing.assert_allclose(out.turn, [[2**-0.5] * 2, [2**-0.5, 1e9 * 2**-0.5]], rtol=1e-12)


@needs_cc
def test_refusal_reports_an_invalid_start_first(warm):
    """A batch with an invalid start state and a segment above the budget: the start is reported (as on CVODES)."""
    sw = lc.load_system("purcell-wall")
    stroke = Stroke([1e9], [[1.0, 0.0]], sw.field_names)
    x0 = [[0.0, 2.0, 0.0, 0.0, 0.0], [0.0, 0.001, 0.0, 0.0, 0.0]]
    for jit in (True, False):
        with pytest.raises(ValidityError, match=r"outside the validity.*wall_clearance"):
            simulate(sw, stroke, x0, jit=jit)
        with pytest.raises(lc.BudgetError, match="segment 1 of 1"):
            simulate(sw, stroke, x0[0], jit=jit)


def test_code_for_this_cpu_is_cached_under_its_digest(monkeypatch, tmp_path):
    """Where the integrator is built with -march=native (Linux on x86-64) the cache key names the CPU, so machines
    sharing a cache keep one library each; elsewhere neither the flag nor the digest."""
    uni = lc.load_system("unicycle")
    cpu = lc._compile.host_cpu()
    key = _native_ode.library_key(uni)[1]
    flags = {opt for _, opt in _native_ode.writer(uni)(tmp_path)}
    if cpu is None:
        assert "cpu=" not in key and not any("-march" in f for f in flags)
    else:
        assert key.endswith(f"|cpu={cpu}") and len(cpu) == 16 and all(f.endswith(" -march=native") for f in flags)
    monkeypatch.setattr(lc._compile, "host_cpu", lambda: None)
    assert "cpu=" not in _native_ode.library_key(uni)[1]
    assert not any("-march" in opt for _, opt in _native_ode.writer(uni)(tmp_path / "portable"))


def test_cache_key_is_the_model_and_the_code_version():
    a, b = lc.load_system("unicycle"), lc.load_system("unicycle")
    name, key, prefix = _native_ode.library_key(a)
    assert (name, key, prefix) == _native_ode.library_key(b)
    assert a.evaluator.structure()[1] in key and _native_ode.VERSION in key and "1e-" not in key
    assert _native_ode.library_key(lc.load_system("heisenberg"))[1] != key
    assert _simulate.WATCH_POINTS == 8
