"""Chen–Fliess prediction of the end state.

References: the Chen–Fliess series (Fliess 1981; Isidori, *Nonlinear Control
Systems*, §3.1) and Chen's identity for the iterated integrals of a
concatenation; the shuffle identity S_a S_b = S_ab + S_ba.
"""

import math

import numpy as np
import pytest

import liecontrol as lc
from liecontrol import Stroke, predict, signature, simulate


def test_signature_of_one_segment():
    s = Stroke([0.7], [[2.0, -1.0]])
    sig = signature(s, 4)
    for w, v in sig.items():
        u = np.array([2.0, -1.0])[list(w)]
        assert v == pytest.approx(0.7 ** len(w) * np.prod(u) / math.factorial(len(w)))


def test_signature_shuffle_identity_and_chen():
    rng = np.random.default_rng(2)
    s = Stroke(rng.uniform(0.2, 1, 5), rng.normal(size=(5, 2)))
    sig = signature(s, 3)
    for a in range(2):
        for b in range(2):
            assert sig[(a,)] * sig[(b,)] == pytest.approx(sig[(a, b)] + sig[(b, a)])
    np.testing.assert_allclose([sig[(0,)], sig[(1,)]], s.net_input)
    # Chen: the signature of a stroke followed by its inverse vanishes
    back = signature(s + s.inverse(), 3)
    assert max(abs(v) for v in back.values()) < 1e-12


def test_nonholonomic_integrator_order_two_is_exact():
    h = lc.load_system("heisenberg")
    rng = np.random.default_rng(5)
    for seed in range(3):
        s = Stroke(rng.uniform(0.3, 1.5, 6), rng.normal(size=(6, 2)), h.field_names)
        x0 = rng.normal(size=3)
        np.testing.assert_allclose(predict(h, s, x0, order=2), simulate(h, s, x0).final, atol=1e-10)


def test_purcell_wall_error_falls_like_amplitude_to_k_plus_1():
    sw = lc.load_system("purcell-wall")
    x0 = {"y": 1.0, "theta": 0.2, "alpha_m": 0.3}
    base = Stroke([1.0, 1.0, 1.0, 1.0, 1.0], [[1, 0], [0, 1], [-1, 0.5], [0, -1], [0.3, -0.2]], sw.field_names)
    amps = np.array([0.02, 0.04, 0.08, 0.16])
    finals = simulate(sw, [base.scaled(a) for a in amps], x0, rtol=1e-13, atol=1e-15).final
    for k in (2, 3, 4):
        errs = [np.linalg.norm(f - predict(sw, base.scaled(a), x0, order=k)) for a, f in zip(amps, finals)]
        slope = np.polyfit(np.log(amps), np.log(errs), 1)[0]
        assert abs(slope - (k + 1)) < 0.2, (k, slope)


def test_prediction_of_the_commutator_stroke_is_the_bracket():
    sw = lc.load_system("purcell-wall")
    s = lc.commutator_stroke(sw, "[h_m,h_p]", 1e-2)
    pred = predict(sw, s, {"y": 2.0}, order=2)
    np.testing.assert_allclose((pred - sw.point({"y": 2.0})) / 1e-4, sw.evaluate("[h_m,h_p]", {"y": 2.0}),
                               atol=1e-12)


def test_bad_order():
    h = lc.load_system("heisenberg")
    with pytest.raises(lc.InvalidInputError, match="order"):
        predict(h, lc.commutator_stroke(h, "f", 1.0), [0, 0, 0], order=0)


# --------------------------------------------------------------------------- validity of the predicted path


def _half_plane() -> lc.DriftlessSystem:
    """x' = u1, y' = u2, valid for y > 0: the series of order 1 is exact (constant fields)."""
    import casadi as ca

    s = ca.SX.sym("s", 2)
    return lc.DriftlessSystem(s, {"f": ca.vertcat(1, 0), "g": ca.vertcat(0, 1)}, state_names=["x", "y"],
                              validity={"above": (s[1], "y > 0")}, name="half-plane")


def test_a_prediction_through_the_boundary_is_refused():
    hp = _half_plane()
    down = Stroke([1.5], [[0.0, -1.0]], hp.field_names)  # from y = 1 to y = -0.5, y = 0.25 at the middle
    with pytest.raises(lc.ValidityError, match=r"end of segment 1 of 1 \(t = 1.5\).*'above'"):
        predict(hp, down, [0.0, 1.0], order=1)
    with pytest.raises(lc.ValidityError, match=r"middle of segment 1 of 1 \(t = 1\)"):
        predict(hp, Stroke([2.0], [[0.0, -1.0]], hp.field_names), [0.0, 1.0], order=1)  # y = 0 at t = 1
    # out and back: the end (y = 1) is valid, the path is not: caught at the end of the first segment
    out_and_back = Stroke([1.5, 1.5], [[0.0, -1.0], [0.0, 1.0]], hp.field_names)
    hp.check_validity([0.0, 1.0])  # the end state itself is valid
    with pytest.raises(lc.ValidityError, match=r"end of segment 1 of 2 \(t = 1.5\)"):
        predict(hp, out_and_back, [0.0, 1.0], order=1)
    np.testing.assert_allclose(predict(hp, Stroke([1.0], [[1.0, -0.5]], hp.field_names), [0.0, 1.0], order=1),
                               [1.0, 0.5])


def test_a_purcell_stroke_into_the_wall_is_refused():
    sw = lc.load_system("purcell-wall")
    stroke = Stroke([1.2, 1.2], [[1.0, 0.0], [-1.0, 0.0]], sw.field_names)  # the rear link swings to the wall
    with pytest.raises(lc.ValidityError, match="segment 1 of 2.*outside the validity") as info:
        predict(sw, stroke, {"y": 0.4}, order=2)
    assert "simulate" in str(info.value)
    with pytest.raises(lc.ValidityError):
        simulate(sw, stroke, {"y": 0.4})  # the simulation agrees: it leaves the validity too


def test_order_8_is_refused_before_it_is_built():
    sw = lc.load_system("purcell-wall")
    s = lc.commutator_stroke(sw, "[h_m,h_p]", 0.1)
    with pytest.raises(lc.BudgetError, match="instructions") as info:
        predict(sw, s, {"y": 2.0}, order=8)
    assert info.value.estimate > 1e8 and info.value.budget == 1e7
    built = sw.evaluator.caches()["lie_derivatives"]["expressions"]
    assert max(map(len, built)) <= 4  # only the cheap probes


def test_signature_is_bounded_by_the_words_budget():
    s = Stroke([0.5, 0.5], [[1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(lc.BudgetError, match="words") as info:
        signature(s, 15)
    assert info.value.estimate == 2**16 - 2
    assert len(signature(s, 15, budget={"words": 2**16})) == 2**16 - 2
