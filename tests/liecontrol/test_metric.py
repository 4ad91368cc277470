"""Input metrics of DriftlessSystem: ``metric=Q``, ``system.metric``, ``system.metric_at``.

A metric ``Q(x, p)`` makes a driftless system sub-Riemannian: the cost of a
control is ``∫ uᵀ Q(x) u dt`` (R. Montgomery, *A Tour of Subriemannian
Geometries*, AMS 2002, ch. 1; A. Agrachev, D. Barilari, U. Boscain, *A
Comprehensive Introduction to Sub-Riemannian Geometry*, CUP 2019, §3.1: the
length of an admissible curve from a quadratic form on the controls, which
must be symmetric positive definite). The tests check the construction
errors, that the values are those of the expression (NumPy evaluation of the
same formula), symmetric and positive definite, batches against single
points, the validity conditions, copies and pickling (format 2, format 1 still
read, unknown formats rejected).
"""

from __future__ import annotations

import copy
import pickle

import casadi as ca
import numpy as np
import pytest

import liecontrol as lc
from liecontrol import catalog
from liecontrol import DriftlessSystem, InvalidInputError, SystemDefinitionError, ValidityError


def _unicycle(metric, **kwargs):
    x = ca.SX.sym("x", 3)
    k = ca.SX.sym("k")
    fields = {"f": ca.vertcat(ca.cos(x[2]), ca.sin(x[2]), 0), "g": ca.vertcat(0, 0, 1)}
    Q = metric(x, k) if callable(metric) else metric
    return DriftlessSystem(
        x, fields, params=k, param_defaults={"k": 2.0}, state_names=["x", "y", "theta"], name="uni",
        validity={"left_of_wall": (5 - x[0], "x < 5")}, metric=Q, **kwargs,
    )


def _q(x, k):
    """A state- and parameter-dependent SPD metric: [[1 + x², k sin θ / 4], [k sin θ / 4, k]]."""
    off = k * ca.sin(x[2]) / 4
    return ca.blockcat([[1 + x[0] ** 2, off], [off, k]])


def _q_numpy(pt, k=2.0):
    off = k * np.sin(pt[2]) / 4
    return np.array([[1 + pt[0] ** 2, off], [off, k]])


@pytest.fixture(scope="module")
def system():
    return _unicycle(_q)


# ----------------------------------------------------------------- construction


def test_no_metric_by_default():
    sys_ = catalog.unicycle()
    assert sys_.metric is None
    with pytest.raises(InvalidInputError, match="declares no input metric"):
        sys_.metric_at()
    with pytest.raises(InvalidInputError, match="declares no input metric"):
        sys_.evaluator.metric_function()


def test_metric_is_the_sx_matrix(system):
    assert isinstance(system.metric, ca.SX)
    assert system.metric.shape == (2, 2)
    for i in range(2):
        for j in range(2):
            assert ca.is_equal(system.metric[i, j], system.metric[j, i], 2)


def test_constant_metric_from_an_array():
    sys_ = _unicycle(np.diag([1.0, 3.0]))
    np.testing.assert_array_equal(sys_.metric_at([1.0, 2.0, 3.0]), np.diag([1.0, 3.0]))
    sys_ = _unicycle([[2.0, 0.5], [0.5, 1.0]])
    np.testing.assert_array_equal(sys_.metric_at(), [[2.0, 0.5], [0.5, 1.0]])
    x = ca.SX.sym("x", 3)
    sys_ = DriftlessSystem(x, [ca.vertcat(1, 0, 0), ca.vertcat(0, 1, x[0])], metric=[[1 + x[1] ** 2, 0], [0, 1]])
    np.testing.assert_array_equal(sys_.metric_at([0.0, 2.0, 0.0]), [[5.0, 0.0], [0.0, 1.0]])


@pytest.mark.parametrize(
    "metric, match",
    [
        (lambda x, k: ca.SX.eye(3), r"`metric` must have shape \(2, 2\)"),
        (lambda x, k: ca.vertcat(1, 1), r"`metric` must have shape \(2, 2\)"),
        (lambda x, k: ca.blockcat([[1, ca.SX.sym("z")], [0, 1]]), "`metric` depends on symbol.* z"),
        (lambda x, k: ca.blockcat([[1, x[0]], [0, 1]]), "`metric` must be symmetric.*near the default point"),
        (lambda x, k: ca.blockcat([[1, 1 + x[0]], [0, 1]]), "`metric` must be symmetric.*at the default point"),
        (lambda x, k: -ca.SX.eye(2), "`metric` must be positive definite.*smallest eigenvalue is -1"),
        (lambda x, k: ca.blockcat([[1, 2], [2, 1]]), "`metric` must be positive definite"),
        (lambda x, k: ca.diag(ca.vertcat(1, x[0])), "`metric` must be positive definite.*smallest eigenvalue is 0"),
        (lambda x, k: ca.diag(ca.vertcat(1, 1 / x[0])), "`metric` is not finite at the default point"),
        (lambda x, k: "Q", "`metric` must be a CasADi SX expression"),
        (lambda x, k: [[1, 0], [0]], "`metric` must be a CasADi SX matrix"),
        (lambda x, k: [[1, "a"], [0, 1]], "`metric` must be a CasADi SX matrix"),
    ],
)
def test_construction_errors(metric, match):
    with pytest.raises(SystemDefinitionError, match=match):
        _unicycle(metric)


def test_default_point_outside_validity_skips_the_numeric_checks():
    # a model singular at its default point (e.g. a singular resistance matrix) can still be built
    sys_ = _unicycle(lambda x, k: ca.diag(ca.vertcat(1, 1 / (x[0] - 6))), default_point=[6.0, 0.0, 0.0])
    with pytest.raises(ValidityError):
        sys_.metric_at()
    np.testing.assert_allclose(sys_.metric_at([4.0, 0.0, 0.0]), np.diag([1.0, -0.5]))  # checked at the default only
    with pytest.raises(SystemDefinitionError, match="must be symmetric.*near the default point"):
        _unicycle(lambda x, k: ca.blockcat([[1, x[0] - 6], [0, 1]]), default_point=[6.0, 0.0, 0.0])


def test_rounding_asymmetry_is_accepted_and_symmetrised():
    sys_ = _unicycle(lambda x, k: ca.blockcat([[2, x[0] + 1e-15], [x[0], 1]]))
    Q = sys_.metric_at([0.3, 0.0, 0.0])
    np.testing.assert_array_equal(Q, Q.T)
    np.testing.assert_allclose(Q, [[2, 0.3], [0.3, 1]], rtol=1e-14)


# ------------------------------------------------------------------ evaluation


def test_values_symmetric_positive_definite(system):
    rng = np.random.default_rng(1)
    for pt in rng.uniform(-2, 2, (10, 3)):
        Q = system.metric_at(pt)
        assert Q.shape == (2, 2)
        np.testing.assert_allclose(Q, _q_numpy(pt), rtol=1e-15, atol=1e-15)
        np.testing.assert_array_equal(Q, Q.T)
        assert np.linalg.eigvalsh(Q)[0] > 0
        np.linalg.cholesky(Q)


def test_batch_equals_single_points(system):
    pts = np.random.default_rng(2).uniform(-2, 2, (7, 3))
    batch = system.metric_at(pts)
    assert batch.shape == (7, 2, 2)
    for pt, Q in zip(pts, batch):
        np.testing.assert_array_equal(Q, system.metric_at(pt))
    one = system.metric_at(pts[:1])  # a batch of one stays a batch
    assert one.shape == (1, 2, 2)


def test_parameters_scalars_and_arrays(system):
    pt = np.array([0.5, 0.0, 0.7])
    np.testing.assert_allclose(system.metric_at(pt, {"k": 3.0}), _q_numpy(pt, 3.0), rtol=1e-15)
    ks = np.array([1.0, 2.0, 4.0])
    out = system.metric_at(pt, {"k": ks})
    assert out.shape == (3, 2, 2)
    for k, Q in zip(ks, out):
        np.testing.assert_allclose(Q, _q_numpy(pt, k), rtol=1e-15)
    np.testing.assert_allclose(system.metric_at({"x": 1.0}), _q_numpy([1.0, 0.0, 0.0]), rtol=1e-15)


def test_outside_validity_is_an_error(system):
    with pytest.raises(ValidityError, match="condition 'left_of_wall'"):
        system.metric_at([6.0, 0.0, 0.0])
    with pytest.raises(ValidityError, match="1 of 2 points fail"):
        system.metric_at([[0.0, 0.0, 0.0], [6.0, 0.0, 0.0]])


def test_non_finite_values_are_errors():
    sys_ = _unicycle(lambda x, k: ca.diag(ca.vertcat(1, 1 / (1 - x[0]))))
    with pytest.raises(ValidityError, match="input metric .* is not finite"):
        sys_.metric_at([1.0, 0.0, 0.0])


def test_compiled_once_and_cached(system):
    fn = system.evaluator.metric_function()
    assert fn is system.evaluator.metric_function()
    assert fn.name_out() == ["metric", "validity"]
    pts = np.random.default_rng(3).uniform(-1, 1, (5, 3))
    system.metric_at(pts[0])
    system.metric_at(pts)
    sizes = {k: len(v) for k, v in system.evaluator.caches().items() if isinstance(v, dict)}
    for i in range(20):
        system.metric_at(pts[i % 5])
        system.metric_at(pts * (1 + i / 100))
    assert {k: len(v) for k, v in system.evaluator.caches().items() if isinstance(v, dict)} == sizes


# ----------------------------------------------------------- copies and pickles


def test_copies_keep_the_metric(system):
    pt = [0.5, 0.0, 0.7]
    new = system.with_param_defaults(k=3.0)
    assert new.metric is system.metric
    np.testing.assert_allclose(new.metric_at(pt), _q_numpy(pt, 3.0), rtol=1e-15)
    np.testing.assert_allclose(system.metric_at(pt), _q_numpy(pt, 2.0), rtol=1e-15)
    for other in (copy.copy(system), copy.deepcopy(system)):
        np.testing.assert_array_equal(other.metric_at(pt), system.metric_at(pt))


def test_pickle_round_trip(system):
    back = pickle.loads(pickle.dumps(system))
    assert back.metric is not None and back.metric.shape == (2, 2)
    pts = np.random.default_rng(4).uniform(-2, 2, (6, 3))
    np.testing.assert_array_equal(back.metric_at(pts), system.metric_at(pts))
    np.testing.assert_array_equal(back.metric_at(pts, {"k": 5.0}), system.metric_at(pts, {"k": 5.0}))
    with pytest.raises(ValidityError):
        back.metric_at([6.0, 0.0, 0.0])
    assert back.evaluator.structure()[1] == system.evaluator.structure()[1]
    twice = pickle.loads(pickle.dumps(back))
    np.testing.assert_array_equal(twice.metric_at(pts), system.metric_at(pts))


def test_pickle_without_metric_and_the_digest():
    plain = catalog.unicycle()
    back = pickle.loads(pickle.dumps(plain))
    assert back.metric is None
    with_metric = _unicycle(_q)
    without = _unicycle(None)
    assert with_metric.evaluator.structure()[1] != without.evaluator.structure()[1]


def test_pickle_formats():
    plain = _unicycle(None)
    rebuild, (payload,) = plain.__reduce__()
    assert payload["version"] == 2 and payload["has_metric"] is False
    old = {k: v for k, v in payload.items() if k != "has_metric"}
    old["version"] = 1  # the format before metrics: no "has_metric", no metric output
    back = rebuild(old)
    assert back.metric is None
    np.testing.assert_array_equal(back.evaluate("[f,g]", [0.1, 0.2, 0.3]), plain.evaluate("[f,g]", [0.1, 0.2, 0.3]))
    with pytest.raises(SystemDefinitionError, match="pickle format 99.*reads formats 1, 2"):
        rebuild({**payload, "version": 99})
