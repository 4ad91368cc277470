"""Split C code of large CasADi functions (liecontrol._codegen) and its use by liecontrol._compile."""

from __future__ import annotations

import tempfile
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import liecontrol as lc
from liecontrol import _codegen, _compile

needs_cc = pytest.mark.skipif(_compile.compiler() is None, reason="no C compiler")


def every_op() -> ca.Function:
    """An SX function of (x (3,), p (2,)) using every scalar operation CasADi generates, plus outputs far apart."""
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p", 2)
    a, b, c = x[0], x[1], x[2]
    pos = a * a + 1.5  # > 0
    unit = ca.tanh(b) * 0.9  # in (-1, 1)
    terms = [
        a + b, a - b, a * b, a / pos, -a, ca.exp(b), ca.log(pos), ca.power(pos, b), ca.constpow(pos, 2.5),
        pos ** 0.5, ca.sqrt(pos), b * b, 2 * a, ca.sin(a), ca.cos(b), ca.tan(unit), ca.asin(unit),
        ca.acos(unit), ca.atan(a), a < b, a <= b, a == b, a != b, ca.logic_not(a < b),
        ca.logic_and(a < b, b < c), ca.logic_or(a < b, b < c), ca.floor(a), ca.ceil(b), ca.fmod(a, pos),
        ca.fabs(a), ca.sign(b), ca.copysign(a, b), ca.if_else(a < b, a * c, b - c), ca.if_else(a > c, 1.0, c),
        ca.erf(b), ca.fmin(a, b), ca.fmax(b, c), 1 / pos, ca.sinh(b), ca.cosh(b), ca.tanh(a), ca.asinh(a),
        ca.acosh(pos + 1), ca.atanh(unit), ca.atan2(a, b), ca.atan2(p[0], c), p[0] * a + p[1],
        ca.hypot(a, b), ca.log1p(pos), ca.expm1(unit), ca.remainder(a, pos), 3.25,
    ]
    acc = []
    s = a  # a long chain, so that values cross many chunks
    for k, t in enumerate(terms):
        s = ca.sin(s) * 0.5 + t * (1.0 + 0.01 * k)
        acc.append(s)
    out = ca.vertcat(*terms, *acc, a, b + c * s)
    return ca.Function("every_op", [x, p], [out, ca.vertcat(a, s)], ["x", "p"], ["v", "w"])


def qr_solve() -> ca.Function:
    """An MX function with a QR linear solve, kept as a call node when called on SX."""
    m = ca.MX.sym("m", 2)
    a = ca.vertcat(ca.horzcat(2 + m[0] * m[0], 1), ca.horzcat(1, 3))
    return ca.Function("solve", [m], [ca.solve(a, m, "qr")], {"never_inline": True})


def build(fn: ca.Function, chunk: int, flag: str = "-O1") -> ca.Function:
    """``fn`` split into chunks of ``chunk`` statements, compiled and loaded."""
    with tempfile.TemporaryDirectory() as tmp:
        target = Path(tmp, "lib.so")

        def write(directory: Path) -> list[tuple[Path, str]]:
            sources = _codegen.split_sources(fn, directory, "part0", chunk=chunk, flag=flag)
            assert sources is not None
            return sources

        assert _compile.build_library(fn.name(), target, write) == target
        return ca.external(fn.name(), str(target))


def points(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-2.0, 2.0, (3, n))
    x[:, :5] = np.array([[0.5, 0.5, 0.5], [1.0, 1.0, -1.0], [0.0, 0.0, 0.0], [-1.0, 2.0, 2.0], [1.0, -1.0, 1.0]]).T
    return x, rng.uniform(-1.0, 1.0, (2, n))


def test_chunks_reproduce_the_virtual_machine_for_every_op():
    fn = every_op()
    ops = {fn.instruction_id(k) for k in range(fn.n_instructions())}
    for name in ("IF_ELSE_ZERO", "FMIN", "FMAX", "ATAN2", "POW", "CONSTPOW", "SQRT", "LOG", "EXP", "SIN", "COS",
                 "TAN", "ACOS", "FMOD", "COPYSIGN", "ERF", "HYPOT", "LOG1P", "EXPM1", "REMAINDER", "AND", "OR"):
        assert getattr(ca, f"OP_{name}") in ops, name
    with tempfile.TemporaryDirectory() as tmp:
        sources = _codegen.split_sources(fn, Path(tmp), "part0", chunk=25)
        assert sources is not None and len(sources) > 10  # the interface file and many chunks
    if _compile.compiler() is None:
        pytest.skip("no C compiler")
    for chunk, flag in ((25, "-O1"), (4, "-O0"), (10_000, "-O2")):
        ext = build(fn, chunk, flag)
        x, p = points(64)
        want = fn.map(64)(x, p)
        got = ext.map(64)(x, p)
        for w, g in zip(want, got):
            w, g = np.asarray(w), np.asarray(g)
            assert np.array_equal(np.isnan(w), np.isnan(g))
            np.testing.assert_allclose(g[~np.isnan(g)], w[~np.isnan(w)], rtol=1e-14, atol=1e-14)


@needs_cc
def test_the_work_vector_holds_every_value_that_crosses_chunks():
    fn = every_op()
    ext = build(fn, 10)
    with tempfile.TemporaryDirectory() as tmp:
        sources = _codegen.split_sources(fn, Path(tmp), "part0", chunk=10)
        assert sources is not None
        text = sources[0][0].read_text()
    assert ext.sz_w() >= 1 and f"*sz_w = {ext.sz_w()};" in text
    assert (ext.n_in(), ext.n_out(), ext.name_in(), ext.name_out()) == (2, 2, ["x", "p"], ["v", "w"])
    assert ext.sparsity_out(0) == fn.sparsity_out(0)


def test_functions_with_call_nodes_or_mx_are_not_split():
    x = ca.SX.sym("x", 2)
    m = ca.MX.sym("m", 2)
    solve = qr_solve()
    caller = ca.Function("caller", [x], [solve(x) * x[0]])
    mx = ca.Function("mx", [m], [ca.sin(m) * 2])
    plain = ca.Function("plain", [x], [ca.sin(x) * 2])
    assert not _codegen.splittable(caller) and not _codegen.splittable(mx) and _codegen.splittable(plain)
    with tempfile.TemporaryDirectory() as tmp:
        assert _codegen.split_sources(caller, Path(tmp), "part0") is None
        assert _codegen.split_sources(mx, Path(tmp), "part1") is None
        assert _codegen.split_sources(plain, Path(tmp), "part2") is not None


def test_casadi_sources_splits_only_large_optimised_sx_functions(monkeypatch):
    monkeypatch.setattr(_compile, "SPLIT_LIMIT", 5)
    fn = every_op()
    x = ca.SX.sym("x", 2)
    m = ca.MX.sym("m", 2)
    solve = qr_solve()
    caller = ca.Function("caller", [x], [solve(x) * x[0] + ca.sin(x) * ca.cos(x) * ca.exp(x)])
    with tempfile.TemporaryDirectory() as tmp:
        files = _compile.casadi_sources([(fn, "-O1"), (fn, "-O0"), (caller, "-O1")])(Path(tmp))
    names = [src.name for src, _ in files]
    assert names[0] == "part0.c" and "part0_c0.c" in names
    assert "part1.c" in names and not any(n.startswith("part1_c") for n in names)
    assert "part2.c" in names and not any(n.startswith("part2_c") for n in names)


@needs_cc
def test_native_with_a_call_node_falls_back_to_casadi_codegen(monkeypatch):
    monkeypatch.setattr(_compile, "SPLIT_LIMIT", 5)
    monkeypatch.setenv("LIECONTROL_CACHE", tempfile.mkdtemp())
    x = ca.SX.sym("x", 2)
    m = ca.MX.sym("m", 2)
    solve = qr_solve()
    caller = ca.Function("caller", [x], [solve(x) * x[0] + ca.sin(x) * ca.cos(x) * ca.exp(x)])
    ext = _compile.native(caller, jacobian=False, flag="-O1")
    assert ext is not None
    np.testing.assert_allclose(np.asarray(ext([0.3, -0.7])), np.asarray(caller([0.3, -0.7])), rtol=1e-13)


def test_unoptimised_functions_are_cut_into_one_piece_per_compiler(monkeypatch):
    fn = every_op()
    monkeypatch.setattr(_codegen, "PARALLEL_CHUNK", 10)
    monkeypatch.setattr(_compile, "PARALLEL_CHUNK", 10)
    monkeypatch.setenv("LIECONTROL_JOBS", "3")
    assert _compile.pieces(fn, "-O0") == 3 and _compile.pieces(fn, "-O1") == 1
    monkeypatch.setenv("LIECONTROL_JOBS", "1")
    assert _compile.pieces(fn, "-O0") == 1
    monkeypatch.setattr(_compile, "PARALLEL_CHUNK", fn.n_instructions() // 2)
    monkeypatch.setenv("LIECONTROL_JOBS", "8")
    assert _compile.pieces(fn, "-O0") == 2  # at least PARALLEL_CHUNK statements a piece
    with tempfile.TemporaryDirectory() as tmp:
        files = _compile.casadi_sources([(fn, "-O0")])(Path(tmp))
        sizes = [len(src.read_text().splitlines()) for src, _ in files[1:]]
    assert [src.name for src, _ in files] == ["part0.c", "part0_c0.c", "part0_c1.c"]
    assert {opt for _, opt in files} == {"-O0"} and abs(sizes[0] - sizes[1]) < 0.2 * max(sizes)


@needs_cc
def test_pieces_compiled_in_parallel_give_the_virtual_machine_values_exactly(monkeypatch):
    fn = every_op()
    monkeypatch.setattr(_compile, "PARALLEL_CHUNK", 10)
    monkeypatch.setenv("LIECONTROL_JOBS", "2")
    monkeypatch.setenv("LIECONTROL_CACHE", tempfile.mkdtemp())
    ext = _compile.native(fn, jacobian=False, flag="-O0")
    assert ext is not None
    single = build(fn, 10**9, "-O0")  # one chunk: CasADi's statements in one function
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, p = rng.uniform(-1.5, 1.5, 3), rng.uniform(-1, 1, 2)
        for got, one in zip(ext(x, p), single(x, p)):
            np.testing.assert_array_equal(np.asarray(got), np.asarray(one))  # the same statements: bit for bit
        for got, want in zip(ext(x, p), fn(x, p)):
            np.testing.assert_allclose(np.asarray(got), np.asarray(want), rtol=1e-13, atol=1e-15)


def test_flag_for_by_size_and_kind(monkeypatch):
    x = ca.SX.sym("x")
    small = ca.Function("small", [x], [ca.sin(x)])
    assert _compile.flag_for(small) == "-O2"
    monkeypatch.setattr(_compile, "SPLIT_LIMIT", 1)
    assert _compile.flag_for(small) == "-O1"
    monkeypatch.setattr(_compile, "OPTIMISE_LIMIT", 2)
    assert _compile.flag_for(small) == "-O0"
    m = ca.MX.sym("m")
    assert _compile.flag_for(ca.Function("mx", [m], [ca.sin(m)])) == "-O2"


def test_jobs_from_the_environment(monkeypatch):
    monkeypatch.setenv("LIECONTROL_JOBS", "3")
    assert _compile.jobs() == 3
    monkeypatch.setenv("LIECONTROL_JOBS", "none")
    assert _compile.jobs() >= 1


@needs_cc
def test_a_failing_chunk_is_reported_and_gives_none():
    fn = every_op()
    with tempfile.TemporaryDirectory() as tmp:
        def write(directory: Path) -> list[tuple[Path, str]]:
            sources = _codegen.split_sources(fn, directory, "part0", chunk=50)
            assert sources is not None
            sources[-1][0].write_text("this is not C;\n")
            return sources

        with pytest.warns(RuntimeWarning, match="native compilation of 'every_op' failed"):
            assert _compile.build_library("every_op", Path(tmp, "lib.so"), write) is None


@pytest.mark.slow
@needs_cc
def test_purcell_wall_depth4_split_matches_the_virtual_machine():
    s = lc.load_system("purcell-wall")
    lc.rank_test(s, None, depth=4, jit=False)
    key = next(iter(s.evaluator.caches()["functions"]))
    fn = s.evaluator.function(key)
    assert fn.n_instructions() > 50_000 and _codegen.splittable(fn)
    ext = build(fn, _codegen.CHUNK, "-O0")  # -O0 keeps the test short; the chunking is what is tested
    rng = np.random.default_rng(1)
    n = 200
    x = np.tile(np.asarray(s.default_point, float)[:, None], (1, n))
    x[1] = rng.uniform(1.0, 3.0, n)
    x[[0, 2, 3, 4]] += rng.uniform(-0.5, 0.5, (4, n))
    p = np.tile(np.array([s.param_defaults[k] for k in s.param_names])[:, None], (1, n))
    want = [np.asarray(v) for v in fn.map(n)(x, p)]
    got = [np.asarray(v) for v in ext.map(n)(x, p)]
    assert np.isfinite(want[0]).all() and np.abs(want[0]).max() > 0
    for w, g in zip(want, got):
        scale = np.max(np.abs(w)) + 1.0
        np.testing.assert_allclose(g, w, rtol=1e-12, atol=1e-12 * scale)
