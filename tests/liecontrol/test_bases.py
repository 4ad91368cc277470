"""Tests of liecontrol._bases: Witt dimensions, Lyndon and Hall bases."""

from __future__ import annotations

import re
from collections import Counter, defaultdict

import pytest
import sympy
from hypothesis import given, settings
from hypothesis import strategies as st

from liecontrol._bases import hall_basis, lyndon_basis, witt_dimension

A, B = "a", "b"


# --------------------------------------------------------------------------- helpers


def parse(text: str):
    """Parse ``"[a,[a,b]]"`` into nested tuples ``("a", ("a", "b"))``."""
    tokens = re.findall(r"\[|\]|,|\w+", text)
    assert "".join(tokens) == text, f"unexpected characters in {text!r}"
    pos = 0

    def node():
        nonlocal pos
        tok = tokens[pos]
        pos += 1
        if tok != "[":
            return tok
        left = node()
        assert tokens[pos] == ","
        pos += 1
        right = node()
        assert tokens[pos] == "]"
        pos += 1
        return (left, right)

    tree = node()
    assert pos == len(tokens)
    return tree


def flatten(tree) -> tuple[str, ...]:
    return (tree,) if isinstance(tree, str) else flatten(tree[0]) + flatten(tree[1])


def expand(tree) -> dict[tuple[str, ...], int]:
    """Expand a Lie tree in the free associative algebra: [P,Q] = PQ - QP."""
    if isinstance(tree, str):
        return {(tree,): 1}
    p, q = expand(tree[0]), expand(tree[1])
    out: dict[tuple[str, ...], int] = defaultdict(int)
    for wp, cp in p.items():
        for wq, cq in q.items():
            out[wp + wq] += cp * cq
            out[wq + wp] -= cp * cq
    return {w: c for w, c in out.items() if c}


def by_length(basis: list[str]) -> dict[int, list]:
    groups: dict[int, list] = defaultdict(list)
    for text in basis:
        tree = parse(text)
        groups[len(flatten(tree))].append(tree)
    return groups


def is_lyndon(word) -> bool:
    return all(word < word[i:] for i in range(1, len(word)))


def names(m: int) -> list[str]:
    return [f"X{i}" for i in range(1, m + 1)]


BASES = pytest.mark.parametrize("basis", [hall_basis, lyndon_basis], ids=["hall", "lyndon"])


# --------------------------------------------------------------------------- Witt's formula


def test_witt_dimension_known_values():
    # OEIS A001037 (binary Lyndon words / dim of free Lie algebra on 2 generators)
    assert [witt_dimension(2, k) for k in range(1, 11)] == [2, 1, 2, 3, 6, 9, 18, 30, 56, 99]
    # OEIS A027376 (ternary Lyndon words / free Lie algebra on 3 generators)
    assert [witt_dimension(3, k) for k in range(1, 7)] == [3, 3, 8, 18, 48, 116]
    assert [witt_dimension(1, k) for k in range(1, 5)] == [1, 0, 0, 0]


@BASES
@pytest.mark.parametrize("m, depth", [(2, 7), (3, 6), (4, 6)])
def test_counts_match_witt(basis, m, depth):
    counts = Counter(len(flatten(parse(s))) for s in basis(m, depth))
    assert [counts[k] for k in range(1, depth + 1)] == [witt_dimension(m, k) for k in range(1, depth + 1)]


@BASES
def test_one_generator(basis):
    assert basis(["x"], 5) == ["x"]


# --------------------------------------------------------------------------- explicit lists


def test_hall_two_generators_explicit():
    assert hall_basis([A, B], 4) == [
        "a", "b", "[a,b]", "[a,[a,b]]", "[b,[a,b]]",
        "[a,[a,[a,b]]]", "[b,[a,[a,b]]]", "[b,[b,[a,b]]]",
    ]  # fmt: skip
    length5 = hall_basis([A, B], 5)[8:]
    assert len(length5) == 6
    assert "[[a,b],[a,[a,b]]]" in length5 and "[[a,b],[b,[a,b]]]" in length5


def test_lyndon_two_generators_explicit():
    # aabb has longest proper Lyndon suffix abb, so its standard bracketing is [a,[[a,b],b]]
    assert lyndon_basis([A, B], 4) == [
        "a", "b", "[a,b]", "[a,[a,b]]", "[[a,b],b]",
        "[a,[a,[a,b]]]", "[a,[[a,b],b]]", "[[[a,b],b],b]",
    ]  # fmt: skip


def test_int_generators_and_alphabet_order():
    assert hall_basis(2, 2) == ["X1", "X2", "[X1,X2]"]
    assert lyndon_basis(["b", "a"], 2) == ["b", "a", "[b,a]"]  # order of the sequence, not of the names


# --------------------------------------------------------------------------- structure


@pytest.mark.parametrize("m, depth", [(2, 7), (3, 5)])
def test_hall_conditions(m, depth):
    basis = [parse(s) for s in hall_basis(m, depth)]
    order = {t: i for i, t in enumerate(basis)}
    assert len(order) == len(basis)
    lengths = [len(flatten(t)) for t in basis]
    assert lengths == sorted(lengths)
    assert basis[:m] == names(m)
    for t in basis[m:]:
        u, v = t
        assert u in order and v in order
        assert order[u] < order[v]
        if not isinstance(v, str):
            assert order[v[0]] <= order[u]
    for k, group in by_length(hall_basis(m, depth)).items():
        assert len({flatten(t) for t in group}) == len(group), f"repeated foliage at length {k}"


@pytest.mark.parametrize("m, depth", [(2, 7), (3, 5)])
def test_lyndon_bracketing(m, depth):
    alphabet = names(m)
    basis = lyndon_basis(alphabet, depth)
    assert len(set(basis)) == len(basis)
    words = [tuple(alphabet.index(x) for x in flatten(parse(s))) for s in basis]
    assert all(is_lyndon(w) for w in words)
    assert words == sorted(words, key=lambda w: (len(w), w))
    for s in basis:
        tree = parse(s)
        if not isinstance(tree, str):
            u, v = (tuple(alphabet.index(x) for x in flatten(part)) for part in tree)
            w = u + v
            assert is_lyndon(u) and is_lyndon(v)
            # v is the longest proper Lyndon suffix
            assert not any(is_lyndon(w[i:]) for i in range(1, len(u)))


@BASES
@pytest.mark.parametrize("m, depth", [(2, 6), (3, 4)])
def test_linear_independence(basis, m, depth):
    for k, group in by_length(basis(m, depth)).items():
        polys = [expand(t) for t in group]
        words = sorted({w for p in polys for w in p})
        matrix = sympy.Matrix([[p.get(w, 0) for w in words] for p in polys])
        assert matrix.rank() == len(group), f"dependent elements at length {k}"


@settings(max_examples=30, deadline=None)
@given(
    st.lists(st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,5}", fullmatch=True), min_size=1, max_size=3, unique=True),
    st.integers(1, 5),
)
def test_renaming_generators(custom, depth):
    m = len(custom)
    rename = dict(zip(names(m), custom))
    for basis in (hall_basis, lyndon_basis):
        expected = [re.sub(r"\w+", lambda g: rename[g.group()], s) for s in basis(m, depth)]
        assert basis(custom, depth) == expected


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "m, k, name",
    [(0, 3, "`m`"), (2, 0, "`k`"), (2.0, 3, "`m`"), (2, "3", "`k`"), (True, 2, "`m`"), (2, -1, "`k`")],
)
def test_witt_bad_input(m, k, name):
    with pytest.raises(ValueError, match=name):
        witt_dimension(m, k)


@BASES
@pytest.mark.parametrize(
    "generators, message",
    [
        ([], "`generators`.*at least one"),
        (["a", "a"], "`generators`.*distinct"),
        (["a", ""], "`generators`.*identifiers"),
        (["a", "b c"], "`generators`.*identifiers"),
        (["a", "[b]"], "`generators`.*identifiers"),
        (["a", 3], "`generators`.*identifiers"),
        ("ab", "`generators`.*list"),
        (0, "`generators` must be an integer >= 1"),
        (None, "`generators`"),
        (2.5, "`generators`"),
    ],
)
def test_bad_generators(basis, generators, message):
    with pytest.raises(ValueError, match=message):
        basis(generators, 3)


@BASES
@pytest.mark.parametrize("depth", [0, -2, 2.0, "3", None, True])
def test_bad_depth(basis, depth):
    with pytest.raises(ValueError, match="`depth` must be an integer >= 1"):
        basis(["a", "b"], depth)


# --------------------------------------------------------------------------- large counts, levels and budgets


def test_witt_dimension_of_large_lengths():
    """Independent closed forms: a prime p gives (2^p − 2)/p (μ(1) = 1, μ(p) = −1); 64 = 2^6 gives (2^64 − 2^32)/64."""
    assert witt_dimension(2, 10007) == (2**10007 - 2) // 10007
    assert witt_dimension(2, 64) == (2**64 - 2**32) // 64
    assert witt_dimension(3, 12) == (3**12 - 3**6 - 3**4 + 3**2) // 12  # μ(1), μ(2), μ(3), μ(6)


def test_hall_levels_are_the_basis_by_length():
    from liecontrol._bases import hall_level

    names = ("p", "q", "r")
    basis = hall_basis(list(names), 5)
    levels = [hall_level(names, k) for k in (3, 1, 5, 2, 4)]  # any order: built incrementally
    assert [w for k in range(1, 6) for w in hall_level(names, k)] == basis
    assert [len(lv) for lv in levels] == [witt_dimension(3, k) for k in (3, 1, 5, 2, 4)]


@BASES
def test_bases_are_bounded_by_the_words_budget(basis):
    import liecontrol as lc

    with pytest.raises(lc.BudgetError, match="words") as info:
        basis(["a", "b"], 40)
    assert info.value.estimate > 2**40 / 40 and info.value.budget == 20_000
    assert len(basis(["a", "b"], 12, budget={"words": 747})) == 747
    with pytest.raises(lc.BudgetError):
        basis(["a", "b"], 12, budget={"words": 746})
