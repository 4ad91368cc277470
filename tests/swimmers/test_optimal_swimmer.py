"""Optimal strokes of the Purcell swimmer near a wall: bounds, margins, the dissipated-power cost, synthesis.

References: the dissipated power ``P = uᵀQ(x)u`` declared as the swimmer's
input metric (resistive force theory; Shapere & Wilczek, J. Fluid Mech. 198,
1989), integrated here independently by composite Simpson quadrature of the
dense path re-simulated by :func:`liecontrol.simulate` with
``system.metric_at``; the re-simulated path (rtol 1e-12) for bounds, margins
and targets; :func:`liecontrol.synthesize`'s stroke as an upper bound of the
optimum. Few segments and two RK4 steps per segment keep the programs small.
"""

from __future__ import annotations

import warnings

import casadi as ca
import numpy as np
import pytest

import liecontrol as lc
from liecontrol import optimal_stroke, simulate

K, S = 6, 2
SHAPE = {"alpha_m": (-0.3, 0.3), "alpha_p": (-0.3, 0.3)}


@pytest.fixture(scope="module")
def swimmer():
    return lc.load_system("purcell-wall")


@pytest.fixture(scope="module")
def x0(swimmer):
    return swimmer.point({"y": 2.0})


def dense_path(system, stroke, x0, points=64):
    return simulate(system, stroke, x0, dense=points, rtol=1e-12, atol=1e-14)


def metric_energy(system, stroke, x0, points=64) -> float:
    """``∫ uᵀQ(x)u dt`` by composite Simpson's rule on every segment of the dense re-simulated path."""
    sim = dense_path(system, stroke, x0, points)
    Q = system.metric_at(sim.trajectory)  # (N, m, m)
    total = 0.0
    for k, (tau, u) in enumerate(zip(stroke.durations, stroke.controls)):
        q = np.einsum("i,nij,j->n", u, Q[k * points:(k + 1) * points + 1], u)
        total += tau / (3 * points) * (q[0] + q[-1] + 4 * q[1:-1:2].sum() + 2 * q[2:-1:2].sum())
    return float(total)


@pytest.fixture(scope="module")
def bounded(swimmer, x0):
    return optimal_stroke(swimmer, x0, direction=[1, 0, 0, 0, 0], size=1e-2, segments=K, substeps=S, bounds=SHAPE)


@pytest.mark.slow
def test_shape_bounds_hold_on_the_dense_path(swimmer, x0, bounded):
    """|alpha_m|, |alpha_p| ≤ 0.3 on the dense re-simulated path (64 points per segment) to 1e-9; target reached to
    1e-9 relative; the wall clearance stays positive."""
    res = bounded
    assert res.converged, res.message
    sim = dense_path(swimmer, res.stroke, x0)
    shape = sim.trajectory[:, 3:]
    assert np.abs(shape).max() <= 0.3 + 1e-9
    assert res.margins["bounds"] >= -1e-9
    target = x0 + np.array([1e-2, 0, 0, 0, 0])
    assert np.linalg.norm(sim.final - target) <= 1e-9 * 1e-2
    assert res.error <= 1e-9 and res.margins["validity"] >= 0


@pytest.mark.slow
def test_infeasible_shape_bounds_are_reported(swimmer, x0):
    """|alpha| ≤ 0.05 cannot move the swimmer by 1e-2 along the wall with 6 segments: converged=False, a message
    naming the bound, a UserWarning."""
    with pytest.warns(UserWarning, match="did not converge"):
        res = optimal_stroke(swimmer, x0, direction=[1, 0, 0, 0, 0], size=1e-2, segments=K, substeps=S,
                             bounds={"alpha_m": (-0.05, 0.05), "alpha_p": (-0.05, 0.05)})
    assert not res.converged
    assert "bound of 'alpha_m'" in res.message or "bound of 'alpha_p'" in res.message
    assert "NOT converged" in res.summary()


@pytest.mark.slow
def test_small_margin_holds_along_the_path(swimmer, x0):
    """margin 0.005: every validity condition (the wall clearance among them) stays ≥ 0.005 on the dense path."""
    res = optimal_stroke(swimmer, x0, direction=[1, 0, 0, 0, 0], size=1e-2, segments=K, substeps=S, bounds=SHAPE,
                         margin=0.005)
    assert res.converged, res.message
    assert res.margins["validity"] >= -1e-9
    sim = dense_path(swimmer, res.stroke, x0, 16)
    conds = ca.Function("v", [swimmer.state, swimmer.params],
                        [ca.vertcat(*[ca.vec(e) for e in swimmer.validity_expressions.values()])])
    pvec = swimmer.param_matrix(None)[0][:, 0]
    values = np.array([np.asarray(conds(x, pvec)).ravel() for x in sim.trajectory])
    assert values.min() >= 0.005 - 1e-9


def test_wall_clearance_margin_far_from_the_wall(swimmer, x0):
    """A clearance margin of 0.5 is inactive at y = 2 (clearance 1.995): the result converges."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = optimal_stroke(swimmer, x0, direction=[1, 0, 0, 0, 0], size=1e-2, segments=K, substeps=S,
                             bounds=SHAPE, margin=0.5)
    assert res.converged, res.message


@pytest.fixture(scope="module")
def metric_and_length(swimmer, x0):
    kw = dict(direction=[1, 0, 0, 0, 0], size=1e-2, segments=K, substeps=S)
    return optimal_stroke(swimmer, x0, cost="metric", **kw), optimal_stroke(swimmer, x0, **kw)


@pytest.mark.slow
def test_metric_cost_is_the_dissipated_energy(swimmer, x0, metric_and_length):
    """cost='metric': the reported cost (RK4 quadrature inside the program) equals ∫ uᵀQ(x)u dt by Simpson
    quadrature of the dense re-simulated path to 1e-4 relative."""
    res, _ = metric_and_length
    assert res.converged, res.message
    energy = metric_energy(swimmer, res.stroke, x0)
    assert energy > 0 and res.cost == pytest.approx(energy, rel=1e-4)


@pytest.mark.slow
def test_metric_optimum_beats_the_length_optimum(swimmer, x0, metric_and_length):
    """The metric optimum dissipates no more than the length-optimal stroke of the same total time."""
    res, length = metric_and_length
    assert length.converged and res.total_time == pytest.approx(length.total_time, rel=1e-12)
    assert res.cost <= metric_energy(swimmer, length.stroke, x0) * (1 + 1e-6)


def test_never_worse_than_synthesize(swimmer, x0):
    """The effort optimum (free durations, the synthesized total time) has less effort, and less length, than
    :func:`liecontrol.synthesize`'s stroke for the same target; it reaches the target to 1e-9."""
    d, size = np.array([1.0, 0, 0, 0, 0]), 2e-3
    syn = lc.synthesize(swimmer, x0, d, size)
    assert syn.converged
    s = syn.stroke
    syn_length = float(s.durations @ np.linalg.norm(s.controls, axis=1))
    effort = optimal_stroke(swimmer, x0, direction=d, size=size, segments=K, substeps=S, cost="effort",
                            durations="free", total_time=s.total_time)
    assert effort.converged, effort.message
    assert effort.cost <= s.effort * (1 + 1e-9)
    assert effort.length <= syn_length * (1 + 1e-9)
    end = simulate(swimmer, effort.stroke, x0, rtol=1e-12, atol=1e-14).final
    assert np.linalg.norm(end - x0 - size * d) <= 1e-9 * size


@pytest.mark.slow
def test_closed_stroke_returns_the_shape(swimmer, x0, bounded):
    """A target fixing the shape at its start gives a closed stroke (net input zero): the shape returns."""
    np.testing.assert_allclose(bounded.stroke.net_input, 0, atol=1e-9)
    assert bounded.stroke.is_closed()
