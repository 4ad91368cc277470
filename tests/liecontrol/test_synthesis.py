"""Stroke synthesis and steering, checked by simulation of the synthesized strokes."""

import casadi as ca
import numpy as np
import pytest

import liecontrol as lc
from liecontrol import DriftlessSystem, InvalidInputError, SteeringError, simulate, steer, synthesize
from liecontrol import _synthesis as lc_synthesis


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


def test_steer_from_outside_the_validity_is_bad_input(swimmer):
    with pytest.raises(lc.ValidityError, match="`x0`.*wall_clearance"):
        steer(swimmer, swimmer.point({"y": 0.001}), swimmer.point({"y": 0.3}))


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


# ---------------------------------------------------------------------------------------------- no silent failures
def test_sizes_below_the_rounding_are_refused_with_the_bound():
    """``tol·|size·direction|`` below the rounding of the state (RESOLUTION·max(1, |x0|∞)) cannot be met: refused
    before any work, naming ``size`` and the smallest admissible size (was: 55 % off at 1e-20, ZeroDivisionError at
    1e-300). Just above the bound the synthesis converges."""
    h = lc.load_system("heisenberg")
    x0 = [5.0, 5.0, 5.0]  # |x0|∞ = 5: the bound is RESOLUTION·5/tol = 5.6e-7 for tol = 1e-9
    bound = lc_synthesis.RESOLUTION * 5 / 1e-9
    for size in (1e-300, -1e-20, 1e-7):
        with pytest.raises(InvalidInputError, match=r"`size` \(--size\) = .* too small .* use \|size\| >= 5.6e-07"):
            synthesize(h, x0, [0, 0, 1], size)
    assert synthesize(h, x0, [0, 0, 1], 1.01 * bound).converged
    assert synthesize(h, x0, [0, 0, 1], 1e-7, tol=1e-7).converged  # a looser tolerance admits smaller sizes
    # the bound is relative to |x0|∞, and to |size·direction| (a longer direction, a smaller size)
    assert synthesize(h, [0, 0, 0], [0, 0, 1], 2e-7).converged
    with pytest.raises(InvalidInputError, match="too small"):
        synthesize(h, x0, [0, 0, 10], 0.1 * bound / 10 * 9)
    assert synthesize(h, x0, [0, 0, 10], 1.01 * bound / 10).converged


def test_sizes_beyond_a_local_synthesis_are_refused_quickly(swimmer):
    """A size whose commutator amplitudes exceed ``max_amplitude`` is refused before any simulation, naming the
    largest size that fits (was: 25 s and a SimulationError at 1e6)."""
    import re
    import time

    t = time.perf_counter()
    beyond = r"`size` \(--size\) = 1e\+06 is beyond the reach.*max_amplitude"
    with pytest.raises(InvalidInputError, match=beyond) as exc:
        synthesize(swimmer, {}, [1, 0, 0, 0, 0], 1e6)
    assert time.perf_counter() - t < 3
    assert "liecontrol steer" in str(exc.value)
    h = lc.load_system("heisenberg")
    with pytest.raises(InvalidInputError, match=r"sizes up to \|size\| = ([0-9.e+-]+) fit") as exc:
        synthesize(h, [0, 0, 0], [0, 0, 1], -1e6)
    largest = float(re.search(r"\|size\| = ([0-9.e+-]+) fit", str(exc.value)).group(1))
    assert largest == pytest.approx(200.0, rel=1e-3)  # [f,g] = (0, 0, 2): amplitude sqrt(size/2) <= 10
    assert synthesize(h, [0, 0, 0], [0, 0, 1], -0.99 * largest).converged  # negative sizes move the other way
    assert synthesize(h, [0, 0, 0], [0, 0, 1], 1e3, max_amplitude=40).converged


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(size=True), "`size` must be a number"),
        (dict(size=np.nan), "finite and non-zero"),
        (dict(size=-0.0), "finite and non-zero"),
        (dict(tol=0.0), "`tol` must be in"),
        (dict(tol=1.5), "`tol` must be in"),
        (dict(max_amplitude=0), "`max_amplitude`"),
        (dict(max_iter=-1), "`max_iter`"),
        (dict(refine="no"), "`refine`"),
        (dict(strict=1), "`strict`"),
        (dict(direction=[1e308, 1e308, 0], size=1e10), "must be finite"),
    ],
)
def test_more_bad_input(kwargs, match):
    h = lc.load_system("heisenberg")
    args = dict(direction=[0, 0, 1], size=0.1)
    args.update(kwargs)
    direction, size = args.pop("direction"), args.pop("size")
    with pytest.raises(InvalidInputError, match=match):
        synthesize(h, [0, 0, 0], direction, size, **args)


def test_a_missed_tolerance_warns_and_strict_raises():
    """The unicycle sideways by 10 (amplitudes about 3, far outside the local regime) misses its tolerance: a
    ConvergenceWarning naming the miss and the tolerance, the result marked and explained; ``strict=True``
    raises ConvergenceError. (The fastest reproduction of purcell-wall's --size 1, which was 36 % off silently.)"""
    uni = lc.load_system("unicycle")
    with pytest.warns(lc.ConvergenceWarning, match=r"NOT CONVERGED: .* off the target by .* \(.*tolerance 1e-09\)"):
        res = synthesize(uni, [0, 0, 0], [0, 1, 0], 10)
    assert not res.converged and res.error_after > 1e-3
    assert res.message.startswith("NOT CONVERGED") and "smaller size" in res.message
    data = res.to_dict()
    assert data["converged"] is False and data["tol"] == 1e-9 and data["message"] == res.message
    assert data["absolute_error"] == pytest.approx(np.linalg.norm(res.final - res.target))
    with pytest.raises(lc.ConvergenceError, match="NOT CONVERGED"):
        synthesize(uni, [0, 0, 0], [0, 1, 0], 10, strict=True)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # converged, or not refined: no warning
        assert synthesize(uni, [0, 0, 0], [0, 1, 0], 0.5).message.startswith("converged")
        raw = synthesize(uni, [0, 0, 0], [0, 1, 0], 0.5, refine=False)
    assert not raw.converged and not raw.refined and "not refined" in raw.message


def test_results_have_short_reprs():
    h = lc.load_system("heisenberg")
    res = synthesize(h, [0, 0, 0], [0, 0, 1], 0.1)
    assert len(repr(res)) < 200 and repr(res).startswith("SynthesisResult(converged=True")
    steered = steer(h, [0, 0, 0], [0.3, -0.2, 0.5], max_step=0.2)
    text = repr(steered)
    assert len(text) < 200 and text.startswith("SteerResult(converged=True, steps=")
    summary = steered.summary()
    assert summary.splitlines()[0].startswith("converged: ") and 5 <= len(summary.splitlines()) <= 8
    assert "gait cycles" in summary and "max_step 0.2" in summary


# ---------------------------------------------------------------------------------------------- bounded steering
def test_steer_refuses_targets_beyond_the_step_budget():
    """No step is longer than max_step, so a target farther than max_steps·max_step is refused before any work
    (was: 400 s without output for x = 1000, a hang for max_step 1e-9)."""
    h = lc.load_system("heisenberg")
    with pytest.raises(lc.BudgetError, match=r"`max_step` = 0.05 \(--max-step\).*2000.*`max_steps` = 500 "
                                              r"\(--max-steps\)") as exc:
        steer(h, [0, 0, 0], [0, 0, 100])
    assert exc.value.estimate == 2000 and exc.value.budget == 500
    with pytest.raises(lc.BudgetError, match="max_steps"):
        steer(h, [0, 0, 0], [0, 0, 0.02], max_step=1e-9)


def test_steer_stops_within_its_budget_and_says_how_far_it_is():
    """Steps limited to 0.02 by max_amplitude = 0.1 cannot cover 1 in 20 steps: the gait repeats count against the
    budget (they were not counted), steering stops after exactly 20 and warns with the remaining distance;
    ``strict`` raises."""
    h = lc.load_system("heisenberg")
    kwargs = dict(max_step=0.2, max_amplitude=0.1, max_steps=20)
    with pytest.warns(lc.ConvergenceWarning, match=r"steering stopped 0.6 from the target .* after 20 steps"):
        res = steer(h, [0, 0, 0], [0, 0, 1], **kwargs)
    assert not res.converged and len(res.steps) == 20 and res.states.shape == (21, 3)
    assert res.error == pytest.approx(0.6) and res.limits == ("max_amplitude",)
    assert "max_amplitude (--max-amplitude)" in res.message
    data = res.to_dict()
    assert data["converged"] is False and data["cycles"] == 20 and data["max_steps"] == 20
    np.testing.assert_allclose(simulate(h, res.stroke, [0, 0, 0]).final, res.final, atol=1e-9)
    with pytest.raises(lc.ConvergenceError, match="after 20 steps"):
        steer(h, [0, 0, 0], [0, 0, 1], strict=True, **kwargs)


def test_max_step_bounds_every_step_and_the_limit_is_reported():
    """Every step, repeated ones too, is at most max_step; a max_step above what max_amplitude allows has no
    effect, and the result says which limit set the steps."""
    h = lc.load_system("heisenberg")
    res = steer(h, [0, 0, 0], [0, 0, 0.5], max_step=0.07)
    assert res.converged and res.largest_step <= 0.07 * (1 + 1e-6)
    assert "max_step = 0.07" in res.step_note()
    wide = steer(h, [0, 0, 0], [0, 0, 1.0], max_step=10)
    assert wide.converged and wide.largest_step == pytest.approx(0.5)  # amplitude 0.5: z = 2·0.5², [f,g] = (0, 0, 2)
    assert wide.limits[0] == "max_amplitude" and "max_amplitude = 0.5 in" in wide.step_note()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(max_steps=0), "`max_steps`"),
        (dict(max_steps=2.5), "`max_steps`"),
        (dict(max_step=np.nan), "`max_step`"),
        (dict(max_amplitude=-1), "`max_amplitude`"),
        (dict(tol=0), "`tol`"),
        (dict(tol=1e-20), r"`tol` must be >= 1e-14"),
        (dict(progress="yes"), "`progress`"),
        (dict(method="fast"), "`method`"),
        (dict(max_amplitude=1e-9), r"`max_amplitude` \(--max-amplitude\) = 1e-09 limits the steps to 2e-18, too short"),
    ],
)
def test_steer_bad_input(kwargs, match):
    h = lc.load_system("heisenberg")
    with pytest.raises(InvalidInputError, match=match):
        steer(h, [0, 0, 0], [0, 0, 0.1], **kwargs)
    with pytest.raises(InvalidInputError, match="`x_target` must be one point"):
        steer(h, [0, 0, 0], [[0, 0, 0.1], [0, 0, 0.2]])
