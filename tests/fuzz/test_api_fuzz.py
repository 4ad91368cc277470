"""Property-based fuzzing of the public Python API.

Hypothesis calls the public functions with well-formed and malformed arguments of every kind (right and
wrong types, shapes, names; NaN, inf, -0, 1e308, 1e-300; huge sizes): ``load_system`` with random builder
options, ``hall_basis``, ``parse_word``, ``DriftlessSystem.evaluate`` and ``bracket``, ``rank_test``,
``Stroke`` and ``commutator_stroke``, ``simulate``, ``predict``, ``synthesize``, ``steer``, ``sweep`` and
``singular_locus``, on cheap systems (heisenberg, unicycle, martinet, chained, three-sphere; the
wall-linearized Purcell swimmer now and then).

Property, for every call (``tests/fuzz/_harness.py``, :func:`api_problem`): it returns, or raises an
``InvalidInputError`` subclass (bad input) or one of the documented computation errors (``SimulationError``,
``SteeringError``, ``ConvergenceError``, ``SimplificationTimeout``) -- never another exception type (a
``TypeError``, ``IndexError`` or ``ZeroDivisionError`` from inside, a CasADi ``RuntimeError``, a
``MemoryError``); within the per-case time and memory budget (``LIECONTROL_FUZZ_TIMEOUT``, 20 s;
``LIECONTROL_FUZZ_MEMORY_GB``, 3 GB of address space beyond the test process); and a result that claims
success holds no NaN (a synthesis may carry one only when ``converged`` is False; sweeps and loci only at grid
points they mark invalid).  Every call runs in a child forked from the test process, so that a call breaking a
limit is a failure naming its arguments.  Failures are raised as classes named after their cause, so that
hypothesis reports distinct bugs separately.

Profiles (``fuzz_settings``): derandomized fixed examples by default and with ``CI=true`` (no shrinking on
CI), ``LIECONTROL_FUZZ=long`` for ten times as many random ones, ``LIECONTROL_FUZZ_EXAMPLES=N`` per test.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import liecontrol as lc
from tests.fuzz._harness import check_api, failure, fuzz_settings, run_isolated

SYSTEMS = {
    "heisenberg": (("x", "y", "z"), ("f", "g"), ()),
    "unicycle": (("x", "y", "theta"), ("drive", "turn"), ()),
    "martinet": (("x", "y", "z"), ("f", "g"), ()),
    "chained": (("x1", "x2", "x3", "x4"), ("g1", "g2"), ()),
    "three-sphere": (("x", "L1", "L2"), ("h1", "h2"), ("a", "mu")),
    "purcell-wall-linearized": (("x", "y", "theta", "alpha_m", "alpha_p"), ("h_m", "h_p"), ("L_m", "L_0", "L_p", "r", "mu")),
}
DEFAULT_POINT = {"three-sphere": [0.0, 1.0, 1.0], "purcell-wall-linearized": [0.0, 2.0, 0.0, 0.0, 0.0]}
OPTIONS = {
    "chained": ("n",),
    "three-sphere": ("L1", "L2", "a", "mu"),
    "purcell-wall": ("L", "lam", "L_m", "L_0", "L_p", "r", "mu", "ratio", "nodes", "name"),
    "purcell-wall-linearized": ("L", "lam", "L_m", "L_0", "L_p", "r", "mu", "ratio", "nodes", "name"),
    "purcell-free": ("L", "lam", "L_m", "L_0", "L_p", "r", "mu", "ratio", "nodes", "name"),
    "nlink-free": ("N", "L", "r", "mu", "ratio", "nodes"),
    "nlink-wall": ("N", "L", "r", "mu", "ratio", "nodes"),
}

system_names = st.sampled_from(["heisenberg", "heisenberg", "unicycle", "martinet", "chained", "three-sphere",
                                "purcell-wall-linearized"])

# ---------------------------------------------------------------------------------------------------------
# values of every kind

SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, -1e-300, 5e-324, 1e308, -1e308, 1e300, 1e-20, 1e6, float("nan"),
           float("inf"), -float("inf")]
special_float = st.sampled_from(SPECIAL)
any_float = st.one_of(special_float, st.floats(), st.floats(-3, 3))
odd_scalar = st.one_of(st.none(), st.booleans(), st.integers(-(10**20), 10**20), st.text(max_size=5), st.complex_numbers(),
                       st.just(b"1"), st.just(object()), st.just(np.float32(1.5)), st.just(np.int64(3)),
                       st.just(np.array(1.0)), st.just(float("nan")), st.just(1j))


def arrays(shape):
    return st.one_of(
        st.lists(st.floats(-2, 2), min_size=shape, max_size=shape).map(np.array),
        st.lists(any_float, min_size=shape, max_size=shape).map(np.array),
        st.lists(st.floats(-2, 2), min_size=0, max_size=shape + 2).map(np.array),
        st.just(np.zeros((shape, 1))), st.just(np.zeros((1, shape))), st.just(np.zeros((2, shape))),
        st.just(np.zeros(0)), st.just(np.zeros(shape, dtype=complex)), st.just(np.array(["1"] * shape)),
        st.lists(st.floats(-2, 2), min_size=shape, max_size=shape),  # a plain list
        st.lists(st.floats(-2, 2), min_size=shape, max_size=shape).map(tuple),
        st.just(np.zeros(shape, dtype=object)), st.just(np.ma.masked_all(shape)),
    )


anything = st.one_of(odd_scalar, st.lists(odd_scalar, max_size=3), st.dictionaries(st.text(max_size=3), odd_scalar, max_size=2),
                     arrays(3))


def point_for(name):
    """A point of ``name``: a mapping (good or bad names and values), a vector (good or bad shape), or anything."""
    states = SYSTEMS[name][0]
    n = len(states)
    base = DEFAULT_POINT.get(name, [0.0] * n)
    good_vec = st.lists(st.floats(-0.3, 0.3), min_size=n, max_size=n).map(lambda d: np.array(base) + np.array(d))
    return st.one_of(
        st.none(), good_vec, good_vec,
        st.dictionaries(st.sampled_from(states), st.floats(-0.3, 0.3), max_size=2).map(
            lambda d: {k: v + base[states.index(k)] for k, v in d.items()}),
        st.dictionaries(st.one_of(st.sampled_from(states), st.text(max_size=3)), st.one_of(any_float, odd_scalar), max_size=3),
        arrays(n), anything,
    )


def params_for(name):
    params = SYSTEMS[name][2]
    keys = st.one_of(st.sampled_from(params or ("p",)), st.text(max_size=3))
    return st.one_of(st.none(), st.just({}), st.dictionaries(keys, st.one_of(any_float, odd_scalar), max_size=2),
                     st.dictionaries(st.sampled_from(params or ("p",)), st.floats(0.05, 2.0), max_size=2), anything)


def tree(fields, leaves=4):
    return st.recursive(st.sampled_from(fields), lambda inner: st.tuples(inner, inner), max_leaves=leaves)


def _fmt(t):
    return t if isinstance(t, str) else f"[{_fmt(t[0])},{_fmt(t[1])}]"


def word_for(fields, leaves=4):
    """A word as a string or a tuple tree, well-formed or not."""
    return st.one_of(
        tree(fields, leaves).map(_fmt), tree(fields, leaves).map(_fmt), tree(fields, leaves),
        tree((*fields, "q"), leaves).map(_fmt),
        st.sampled_from(["", "[", "]", "[f,g", "[f]", "[f,g,h]", "()", "[[f,g]]", "λ", " ", "[f,[g]]"]),
        st.sampled_from([(), ("f",), ("f", "g", "h"), (1, 2), ("", "g"), ((), "g"), ("[f,g]", "g"), ("f g", "g")]),
        st.just("[" * 3000 + fields[0] + ("," + fields[-1] + "]") * 3000),
        st.just(_deep_tuple(fields, 300)),  # deeper tuples than this break repr() itself (hypothesis' reports)
        odd_scalar, st.lists(st.sampled_from(fields), max_size=3),
    )


def _deep_tuple(fields, depth):
    t = fields[-1]
    for _ in range(depth):
        t = (fields[0], t)
    return t


def positive_ints(good=(1, 2, 3)):
    return st.one_of(st.sampled_from(good), st.sampled_from([0, -1, 10**6, 10**18, 2.0, 2.5, True, None, "2", float("nan"),
                                                              np.int64(2), float("inf")]))


# ---------------------------------------------------------------------------------------------------------
# helpers


def _call(label, fn, *, nan_ok=None, allowed=None):
    out = run_isolated(fn, label, record_warnings=True)
    check_api(out, allowed, nan_ok=nan_ok)
    return out


def _label(func, **kw):
    """``func(k=v, ...)`` with long reprs cut."""
    def short(v):
        r = repr(v)
        return r if len(r) < 200 else r[:200] + f"... ({len(r)} chars)"
    return f"{func}(" + ", ".join(f"{k}={short(v)}" for k, v in kw.items()) + ")"


def _rank_summary(report):
    return {"rank": report.rank, "growth": report.growth_vector, "values": report.values,
            "singular_values": report.singular_values, "word_values": report.word_values, "point": report.point}


# ---------------------------------------------------------------------------------------------------------
# tests


@fuzz_settings(40)
@given(st.one_of(st.sampled_from(sorted(lc.available_systems())), st.text(max_size=8), odd_scalar),
       st.data())
def test_load_system(name, data):
    opts = OPTIONS.get(name, ()) if isinstance(name, str) else ()
    keys = st.one_of(st.sampled_from(opts or ("n",)), st.text(max_size=4))
    values = st.one_of(st.sampled_from([0, 1, 2, 3, 4, 12, 100000, -1, 0.5, 1.2, 3.9, 1e-9, 1e300, float("nan"),
                                        float("inf"), -0.0, 2.0, 2.5]), odd_scalar)
    params = data.draw(st.dictionaries(keys, values, max_size=3))

    def call():
        s = lc.load_system(name, **params)
        return {"name": s.name, "states": tuple(s.state_names), "defaults": dict(s.param_defaults), "point": s.default_point}

    _call(_label("load_system", name=name, params=params), call)


@fuzz_settings(40)
@given(st.one_of(st.lists(st.sampled_from(["f", "g", "h", "a", "", "f g", "[f]", "1"]), max_size=4), st.integers(-2, 6),
                 st.sampled_from([10**6, 2.0, True]), odd_scalar, st.text(max_size=4)),
       st.one_of(st.integers(-2, 7), st.sampled_from([20, 30, 100, 10**9, 2.0, 2.5, None, "3", float("nan")])))
def test_hall_basis(generators, depth):
    def call():
        words = lc.hall_basis(generators, depth)
        if not all(isinstance(w, str) for w in words):
            raise failure("hall_basis non-string", f"hall_basis returned non-strings: {words[:5]!r}")
        return len(words)

    _call(_label("hall_basis", generators=generators, depth=depth), call)


@fuzz_settings(40)
@given(word_for(("f", "g")), st.one_of(st.none(), st.just(["f", "g"]), st.just([]), st.just("fg"), st.just([1, 2])))
def test_parse_word(word, allowed_names):
    def call():
        t = lc.parse_word(word, allowed_names)
        return lc.format_word(t), lc.word_depth(t)

    _call(_label("parse_word", word=word, names=allowed_names), call)


@fuzz_settings(50)
@given(system_names, st.data())
def test_evaluate(name, data):
    states, fields, _ = SYSTEMS[name]
    many = data.draw(st.booleans())
    words = data.draw(st.lists(word_for(fields, 4), min_size=0, max_size=4)) if many else data.draw(word_for(fields, 4))
    at = data.draw(point_for(name))
    params = data.draw(params_for(name))

    def call():
        s = lc.load_system(name)
        return np.asarray(s.evaluate(words, at, params))

    _call(_label("evaluate", system=name, words=words, at=at, params=params), call)


@fuzz_settings(30)
@given(system_names, st.data())
def test_bracket(name, data):
    word = data.draw(word_for(SYSTEMS[name][1], 4))

    def call():
        s = lc.load_system(name)
        return str(s.bracket(word))[:200]

    _call(_label("bracket", system=name, word=word), call)


@fuzz_settings(50)
@given(system_names, st.data())
def test_rank_test(name, data):
    cheap = name != "purcell-wall-linearized"
    at = data.draw(point_for(name))
    depth = data.draw(st.one_of(st.none(), positive_ints((1, 2, 3, 4) if cheap else (1, 2, 3))))
    max_depth = data.draw(st.one_of(st.just(6), positive_ints((1, 2, 3, 6, 22) if cheap else (1, 2, 3))))
    tol = data.draw(st.one_of(st.none(), st.sampled_from([1e-8, 1e-12, 0.5]), any_float, odd_scalar))
    exact = data.draw(st.sampled_from([False, False, True, 1, None, "yes"])) if cheap else False
    params = data.draw(params_for(name))

    def call():
        s = lc.load_system(name)
        return _rank_summary(lc.rank_test(s, at, depth=depth, max_depth=max_depth, params=params, tol=tol, exact=exact))

    _call(_label("rank_test", system=name, at=at, depth=depth, max_depth=max_depth, params=params, tol=tol,
                 exact=exact), call)


def durations_strategy():
    return st.one_of(
        st.lists(st.floats(0.01, 2), min_size=1, max_size=5),
        st.lists(any_float, min_size=0, max_size=5),
        st.just([]), st.just(1.0), st.just([[1.0]]), st.just(np.ones((2, 2))), odd_scalar,
        st.just([1.0] * 100000),
    )


def controls_strategy(m):
    row = st.lists(st.floats(-1, 1), min_size=m, max_size=m)
    return st.one_of(
        st.integers(1, 5).flatmap(lambda k: st.lists(row, min_size=k, max_size=k)),
        st.lists(st.lists(any_float, min_size=0, max_size=m + 1), min_size=0, max_size=5),
        st.just(np.ones((2, m, 1))), st.just([[1.0, 0.0], [0.0]]), odd_scalar, st.just(np.ones(m)),
    )


@fuzz_settings(40)
@given(st.sampled_from([("f", "g"), ("drive", "turn"), ("g1", "g2"), ()]), st.data())
def test_stroke(inputs, data):
    m = len(inputs) or 2
    durations = data.draw(durations_strategy())
    controls = data.draw(controls_strategy(m))
    inputs = data.draw(st.one_of(st.just(inputs), st.just(("f", "f")), st.just(("f",)), st.just(("", "g")),
                                 st.just("fg"), st.just((1, 2)), odd_scalar))

    def call():
        s = lc.Stroke(durations, controls, inputs)
        return {"durations": np.asarray(s.durations), "controls": np.asarray(s.controls), "effort": s.effort,
                "n": s.n_segments, "dict": s.to_dict()}

    _call(_label("Stroke", durations=durations, controls=controls, inputs=inputs), call)


@fuzz_settings(40)
@given(system_names, st.data())
def test_commutator_stroke(name, data):
    word = data.draw(word_for(SYSTEMS[name][1], 5))
    amplitude = data.draw(st.one_of(st.sampled_from([0.1, -0.1, 0.0]), any_float, odd_scalar))

    def call():
        s = lc.load_system(name)
        st_ = lc.commutator_stroke(s, word, amplitude)
        return {"durations": np.asarray(st_.durations), "controls": np.asarray(st_.controls)}

    _call(_label("commutator_stroke", system=name, word=word, amplitude=amplitude), call)


def stroke_for(name, data):
    """A Stroke object for ``name`` (commutator or random), a list of strokes, or something else."""
    fields = SYSTEMS[name][1]
    m = len(fields)
    kind = data.draw(st.integers(0, 5))
    if kind <= 2:
        word = data.draw(tree(fields, 3).map(_fmt))
        amp = data.draw(st.sampled_from([0.1, -0.2, 0.01, 1.0]))
        return ("commutator", word, amp)
    if kind == 3:
        k = data.draw(st.integers(1, 4))
        d = data.draw(st.lists(st.floats(0.01, 2), min_size=k, max_size=k))
        c = data.draw(st.lists(st.lists(st.one_of(st.floats(-1, 1), st.sampled_from([1e6, 1e150])), min_size=m, max_size=m),
                               min_size=k, max_size=k))
        return ("stroke", d, c, data.draw(st.sampled_from([fields, fields[::-1], ()])))
    if kind == 4:
        return ("list", data.draw(tree(fields, 2).map(_fmt)), data.draw(st.integers(0, 3)))
    return ("raw", data.draw(anything))


def build_stroke(s, spec):
    kind = spec[0]
    if kind == "commutator":
        return lc.commutator_stroke(s, spec[1], spec[2])
    if kind == "stroke":
        return lc.Stroke(spec[1], spec[2], tuple(spec[3]))
    if kind == "list":
        return [lc.commutator_stroke(s, spec[1], 0.1)] * spec[2]
    return spec[1]


def _simulation_summary(res):
    if isinstance(res, (list, tuple)):
        return [_simulation_summary(r) for r in res]
    return {"final": res.final, "initial": res.initial, "segment_states": res.segment_states, "times": res.times,
            "trajectory": res.trajectory}


@fuzz_settings(50)
@given(system_names, st.data())
def test_simulate(name, data):
    spec = stroke_for(name, data)
    x0 = data.draw(point_for(name))
    params = data.draw(params_for(name))
    rtol = data.draw(st.one_of(st.just(1e-10), st.sampled_from([1e-6, 1e-3, 1e-20, 0.0, -1e-6, 1.0, 10.0]), any_float,
                               odd_scalar))
    atol = data.draw(st.one_of(st.just(1e-12), st.sampled_from([1e-9, 1e-30, 0.0, -1.0, float("nan")]), odd_scalar))
    dense = data.draw(st.one_of(st.sampled_from([False, True, 0, 5, 50]), st.sampled_from([-1, 10**9, 2.5, "yes", None])))

    def call():
        s = lc.load_system(name)
        return _simulation_summary(lc.simulate(s, build_stroke(s, spec), x0, params=params, rtol=rtol, atol=atol,
                                               dense=dense))

    _call(_label("simulate", system=name, stroke=spec, x0=x0, params=params, rtol=rtol, atol=atol, dense=dense), call)


@fuzz_settings(40)
@given(system_names, st.data())
def test_predict(name, data):
    spec = stroke_for(name, data)
    x0 = data.draw(point_for(name))
    order = data.draw(positive_ints((1, 2, 3) if name != "purcell-wall-linearized" else (1, 2)))
    params = data.draw(params_for(name))

    def call():
        s = lc.load_system(name)
        return np.asarray(lc.predict(s, build_stroke(s, spec), x0, order=order, params=params))

    _call(_label("predict", system=name, stroke=spec, x0=x0, order=order, params=params), call)


def direction_for(n):
    return st.one_of(
        st.lists(st.sampled_from([0.0, 1.0, -1.0, 0.5, -0.0]), min_size=n, max_size=n).filter(any).map(np.array),
        st.lists(any_float, min_size=n, max_size=n).map(np.array),
        st.just(np.zeros(n)), st.just(np.ones(n + 1)), st.just(np.ones((n, 1))), anything,
    )


def _synthesis_nan_ok(value):
    return isinstance(value, dict) and value.get("converged") is False


@fuzz_settings(40)
@given(st.sampled_from(["heisenberg", "heisenberg", "unicycle", "martinet", "chained", "three-sphere"]), st.data())
def test_synthesize(name, data):
    n = len(SYSTEMS[name][0])
    x0 = data.draw(point_for(name))
    direction = data.draw(direction_for(n))
    size = data.draw(st.one_of(st.sampled_from([1e-3, 1e-2, -1e-3, 0.1]), any_float, odd_scalar))
    kw = data.draw(st.fixed_dictionaries({}, optional={
        "refine": st.sampled_from([True, False, 0, "no", None]),
        "tol": st.one_of(st.sampled_from([1e-9, 1e-6, 0.0, -1.0, 1e-300, 2.0]), odd_scalar),
        "max_iter": positive_ints((1, 5, 25)),
        "max_depth": positive_ints((2, 3, 6)),
        "method": st.sampled_from(["brackets", "optimal", "other", "", None, 1]),
        "segments": positive_ints((4, 8, 12)),
        "params": params_for(name),
    }))

    def call():
        s = lc.load_system(name)
        r = lc.synthesize(s, x0, direction, size, **kw)
        return {"converged": r.converged, "final": r.final, "target": r.target, "error_after": r.error_after,
                "amplitudes": r.amplitudes, "coefficients": r.coefficients, "durations": np.asarray(r.stroke.durations),
                "controls": np.asarray(r.stroke.controls)}

    _call(_label("synthesize", system=name, x0=x0, direction=direction, size=size, **kw), call,
          nan_ok=_synthesis_nan_ok)


@fuzz_settings(30)
@given(st.sampled_from(["heisenberg", "unicycle", "martinet", "chained"]), st.data())
def test_steer(name, data):
    x0 = data.draw(point_for(name))
    target = data.draw(point_for(name))
    kw = data.draw(st.fixed_dictionaries({}, optional={
        "max_step": st.one_of(st.sampled_from([0.05, 0.1, 0.0, -0.1, 1e-9, 1e-300, 1e300]), odd_scalar),
        "max_amplitude": st.one_of(st.sampled_from([0.5, 0.0, -1.0, 1e300]), odd_scalar),
        "tol": st.one_of(st.sampled_from([1e-8, 0.0, 1e-300, 1.0]), odd_scalar),
        "max_steps": positive_ints((1, 10, 500)),
        "method": st.sampled_from(["brackets", "other", None]),
    }))

    def call():
        s = lc.load_system(name)
        r = lc.steer(s, x0, target, **kw)
        return {"converged": r.converged, "final": r.final, "target": r.target, "states": r.states,
                "trajectory": r.trajectory, "durations": np.asarray(r.stroke.durations)}

    _call(_label("steer", system=name, x0=x0, target=target, **kw), call, nan_ok=_synthesis_nan_ok)


def axis_values():
    return st.one_of(
        st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.integers(1, 6)).map(lambda t: np.linspace(*t)),
        st.lists(st.floats(-1, 1), min_size=1, max_size=5),
        st.sampled_from([np.zeros(0), np.array([np.nan, 0.0]), np.array([np.inf]), np.zeros((2, 2)), 1.0, "0:1",
                         range(10**8), np.array([1e308, -1e308]), [0.0, 0.0], [1, "a"], None]),
        odd_scalar,
    )


def over_for(name):
    states, _, params = SYSTEMS[name]
    keys = st.one_of(st.sampled_from((*states, *params)), st.sampled_from(["amplitude", "q", ""]), st.text(max_size=3))
    return st.one_of(st.dictionaries(st.sampled_from(states), axis_values(), min_size=1, max_size=2),
                     st.dictionaries(keys, axis_values(), min_size=0, max_size=4), anything)


def _masked_nan_ok(value):
    """NaN only at grid points the result marks invalid (``valid`` False)."""
    if not isinstance(value, dict) or "valid" not in value:
        return False
    valid = np.asarray(value["valid"], bool)
    for key, arr in value.items():
        if key == "valid" or not isinstance(arr, np.ndarray) or arr.dtype.kind != "f":
            continue
        bad = ~np.isfinite(arr)
        if bad.ndim > valid.ndim:
            bad = bad.reshape(valid.shape + (-1,)).any(axis=-1)
        if bad.shape == valid.shape and np.any(bad & valid):
            return False
    return True


@fuzz_settings(40)
@given(system_names, st.data())
def test_sweep(name, data):
    over = data.draw(over_for(name))
    at = data.draw(point_for(name))
    params = data.draw(params_for(name))
    kw = data.draw(st.fixed_dictionaries({}, optional={
        "depth": st.one_of(st.none(), positive_ints((1, 2, 3))),
        "max_depth": positive_ints((2, 3, 6)),
        "tol": st.one_of(st.none(), any_float),
        "executor": st.sampled_from([None, "auto", "threads", "processes", "", 0]),
        "chunk_size": st.one_of(st.none(), positive_ints((1, 7, 1000))),
        "stroke": st.sampled_from(["commutator", "callable", "bad"]),
    }))
    kw.setdefault("executor", None)

    def call():
        s = lc.load_system(name)
        extra = dict(kw)
        if "stroke" in extra:
            kind = extra.pop("stroke")
            f = SYSTEMS[name][1]
            extra["stroke"] = {"commutator": lc.commutator_stroke(s, f"[{f[0]},{f[1]}]", 0.1),
                               "callable": lambda amplitude: lc.commutator_stroke(s, f"[{f[0]},{f[1]}]", amplitude),
                               "bad": "[f,g]"}[kind]
        r = lc.sweep(s, over, at=at, params=params, progress=False, **extra)
        return {k: np.asarray(v) for k, v in r.data.items()}

    _call(_label("sweep", system=name, over=over, at=at, params=params, **kw), call, nan_ok=_masked_nan_ok)


def _locus_summary(r):
    values = np.asarray(r.values, float)
    return {"points": [(dict(p.coordinates), p.state, p.value) for p in r.points], "n_points": len(r.points),
            "invalid": int(r.invalid_points), "all_values_nan": bool(values.size and np.all(np.isnan(values))),
            "values_finite_or_nan": bool(np.all(np.isfinite(values) | np.isnan(values)))}


@fuzz_settings(40)
@given(system_names, st.data())
def test_singular_locus(name, data):
    over = data.draw(over_for(name))
    at = data.draw(point_for(name))
    params = data.draw(params_for(name))
    depth = data.draw(positive_ints((2, 3) if name in ("chained", "purcell-wall-linearized") else (1, 2, 3)))
    kw = data.draw(st.fixed_dictionaries({}, optional={
        "tol": st.one_of(st.none(), any_float),
        "measure": st.sampled_from(["auto", "det", "svd", "other", None]),
        "xtol": st.one_of(st.sampled_from([1e-14, 1e-3, 0.0, -1.0]), odd_scalar),
        "extra_depth": positive_ints((0, 1, 3)),
    }))

    def call():
        s = lc.load_system(name)
        return _locus_summary(lc.singular_locus(s, over, at=at, params=params, depth=depth, **kw))

    def nan_ok(value):  # the values at invalid points are NaN by design; located points must be finite
        return isinstance(value, dict) and all(
            all(math.isfinite(v) for v in c.values()) and np.all(np.isfinite(st_)) and math.isfinite(val)
            for c, st_, val in value["points"]) and value["values_finite_or_nan"]

    _call(_label("singular_locus", system=name, over=over, at=at, params=params, depth=depth, **kw), call,
          nan_ok=nan_ok)
