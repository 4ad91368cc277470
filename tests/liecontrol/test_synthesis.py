"""Stroke synthesis and steering, checked by simulation of the synthesized strokes."""

import casadi as ca
import numpy as np
import pytest

import liecontrol as lc
from liecontrol import DriftlessSystem, InvalidInputError, SteeringError, simulate, steer, synthesize


@pytest.fixture(scope="module")
def swimmer():
    return lc.load_system("purcell-wall")


@pytest.mark.parametrize(
    "direction",
    [[1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, 1, 0, 0], [0.3, -1.0, 0.5, 0, 0]],
    ids=["x", "y", "theta", "mixed"],
)
def test_swimmer_synthesis_hits_the_target(swimmer, direction):
    x0 = {"y": 2.0}
    res = synthesize(swimmer, x0, direction, 1e-3)
    assert res.converged and res.error_after <= 1e-9
    assert res.error_before > res.error_after
    assert res.closed  # no net shape change: the controls return the shape to its start
    # an independent simulation of the returned stroke at the default tolerances
    end = simulate(swimmer, res.stroke, x0, rtol=1e-12, atol=1e-14).final
    np.testing.assert_allclose(end - res.x0, 1e-3 * np.array(direction, float), atol=1e-11)
    assert res.n_segments == res.stroke.n_segments and res.effort > 0
    assert "Newton" in res.summary()


def test_unicycle_sideways_needs_a_depth_three_bracket():
    """Sideways motion of the unicycle: [drive,turn] alone drifts along the heading at third order; the closed
    basis adds [turn,[drive,turn]] (= drive) so that the refinement can cancel it."""
    uni = lc.load_system("unicycle")
    x0 = np.array([0.0, 0.0, 0.3])
    side = np.array([-np.sin(0.3), np.cos(0.3), 0.0])
    res = synthesize(uni, x0, side, 0.01)
    assert res.words == ("[drive,turn]", "[turn,[drive,turn]]")
    assert res.converged and res.closed and res.error_before > 1e-2


def test_bent_tilted_start_and_shape_direction(swimmer):
    x0 = [0.0, 1.2, 0.2, 0.3, -0.2]
    res = synthesize(swimmer, x0, [0.2, 0.5, -0.3, 0, 0], 2e-3)
    assert res.converged and res.closed
    # a direction with a shape component gives an open stroke with that net shape change
    shape = synthesize(swimmer, x0, [0, 0, 0, 1, 0], 1e-3)
    assert shape.converged and not shape.closed
    np.testing.assert_allclose(shape.stroke.net_input, [1e-3, 0], atol=1e-12)


def test_nonholonomic_integrator_is_exact_without_refinement():
    h = lc.load_system("heisenberg")
    res = synthesize(h, [0, 0, 0], [0, 0, 1], 0.5, refine=False)
    assert res.error_before < 1e-12 and res.iterations == 0
    assert res.words == ("[f,g]",)  # no motion along f or g asked for: brackets of depth >= 2 only
    np.testing.assert_allclose(res.amplitudes, [0.5])  # z = 0.25 along [f,g] = (0,0,2)
    mixed = synthesize(h, [0, 0, 0], [1, 0, 1], 0.5, refine=False)
    assert mixed.words == ("f", "g", "[f,g]") and not mixed.closed


def test_negative_even_depth_uses_the_swapped_bracket():
    h = lc.load_system("heisenberg")
    res = synthesize(h, [0, 0, 0], [0, 0, -1], 0.5, refine=False)
    np.testing.assert_allclose(res.final, [0, 0, -0.5], atol=1e-12)
    assert res.amplitudes[0] < 0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(direction=[1, 0]), r"shape \(3,\)"),
        (dict(direction=[0, 0, 0]), "non-zero"),
        (dict(direction=[np.nan, 0, 0]), "finite"),
        (dict(size=0.0), "size"),
        (dict(size=np.inf), "size"),
        (dict(size="big"), "size"),
    ],
)
def test_bad_input(kwargs, match):
    h = lc.load_system("heisenberg")
    args = dict(direction=[0, 0, 1], size=0.1)
    args.update(kwargs)
    with pytest.raises(InvalidInputError, match=match):
        synthesize(h, [0, 0, 0], args["direction"], args["size"])


def test_point_where_the_rank_test_fails():
    s = ca.SX.sym("s", 3)
    flat = DriftlessSystem(s, {"f": ca.vertcat(1, 0, 0), "g": ca.vertcat(0, 1, 0)}, name="flat")
    with pytest.raises(InvalidInputError, match="rank test fails"):
        synthesize(flat, [0, 0, 0], [0, 0, 1], 0.1, max_depth=3)
    with pytest.raises(SteeringError, match="rank test fails"):
        steer(flat, [0, 0, 0], [0, 0, 1])


def test_steer_heisenberg():
    h = lc.load_system("heisenberg")
    res = steer(h, [0, 0, 0], [0.3, -0.2, 0.5], max_step=0.2)
    assert res.error < 1e-8
    np.testing.assert_allclose(simulate(h, res.stroke, [0, 0, 0]).final, [0.3, -0.2, 0.5], atol=1e-8)
    assert res.states.shape[1] == 3 and res.trajectory.shape[1] == 3


def test_steer_swimmer_away_from_the_wall_and_parallel_again(swimmer):
    start = swimmer.point({"y": 2.0})
    goal = swimmer.point({"y": 2.05})
    res = steer(swimmer, start, goal)
    assert res.error < 1e-8
    end = simulate(swimmer, res.stroke, start, rtol=1e-12, atol=1e-14).final
    np.testing.assert_allclose(end, goal, atol=1e-8)
    assert res.stroke.is_closed()


def test_steer_into_the_wall_stops_clearly(swimmer):
    with pytest.raises(lc.ValidityError, match="target cannot be reached.*wall_clearance"):
        steer(swimmer, {"y": 0.3}, swimmer.point({"y": 0.001}))


def test_steer_near_the_wall_shortens_steps(swimmer):
    # at y = 0.3 a full-size first step would bend a link into the wall; shorter steps get there
    res = steer(swimmer, {"y": 0.3}, swimmer.point({"y": 0.3, "x": 0.02}))
    assert res.error < 1e-8


def test_optimal_method_is_never_longer_than_the_brackets():
    """``synthesize(method="optimal")`` returns the length-optimal 12-segment stroke: it reaches the same target to
    1e-9 and its length ∫|u| dt is at most that of the commutator stroke (the optimiser starts from it). On the
    Heisenberg system a pure z move is the regular 12-gon (polygonal isoperimetric inequality)."""
    import math

    from liecontrol.catalog import HEISENBERG

    h = HEISENBERG.build()
    brackets = lc.synthesize(h, np.zeros(3), np.array([0.0, 0.0, 1.0]), 0.1)
    optimal = lc.synthesize(h, np.zeros(3), np.array([0.0, 0.0, 1.0]), 0.1, method="optimal")
    assert optimal.converged and optimal.error_after <= 1e-9
    assert optimal.closed and optimal.n_segments == 12
    length = lambda s: float(s.durations @ np.linalg.norm(s.controls, axis=1))  # noqa: E731
    assert length(optimal.stroke) <= length(brackets.stroke)
    assert length(optimal.stroke) == pytest.approx(math.sqrt(4 * 12 * math.tan(math.pi / 12) * 0.05), rel=1e-6)
    with pytest.raises(lc.InvalidInputError, match="`method`"):
        lc.synthesize(h, np.zeros(3), np.array([0.0, 0.0, 1.0]), 0.1, method="fast")


def test_optimal_steering_is_one_stroke():
    """``steer(method="optimal")``: one optimal stroke to the target (states: start and end), reached to 1e-9."""
    from liecontrol.catalog import HEISENBERG

    h = HEISENBERG.build()
    goal = np.array([0.2, -0.1, 0.05])
    res = lc.steer(h, np.zeros(3), goal, method="optimal", segments=8)
    assert res.error <= 1e-9 * max(1.0, float(np.linalg.norm(goal)))
    assert res.states.shape == (2, 3) and len(res.steps) == 1 and res.stroke.n_segments == 8
    np.testing.assert_allclose(res.trajectory[-1], res.final, atol=1e-9)
