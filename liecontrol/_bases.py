"""Bases of the free Lie algebra: Witt dimensions, Lyndon and Hall bases.

The free Lie algebra on ``m`` generators is graded by bracket length; its
degree-``k`` component has the dimension given by Witt's formula. Two classical
bases are provided, each returned as a list of bracket strings such as
``"[a,[a,b]]"`` ordered by length:

* the **Lyndon basis**: Lyndon words with their standard bracketing
  (Chen, Fox & Lyndon 1958; Reutenauer, *Free Lie Algebras*, 1993);
* the **Philip Hall basis** in the right-nested convention of control theory
  (Lafferriere & Sussmann 1991; Sussmann's Hall sets).

Internally an element is a tree: a generator name (``str``) or a pair
``(left, right)`` of trees, the same canonical form as :mod:`liecontrol._words`.
"""

from __future__ import annotations

import numbers
import threading
from collections import OrderedDict
from collections.abc import Iterator, Mapping, Sequence
from functools import lru_cache

from ._budget import Budget, check, hall_count, using, witt_count
from ._checks import positive_int
from ._errors import InvalidInputError
from ._words import Tree as _Tree
from ._words import format_word

__all__ = ["witt_dimension", "lyndon_basis", "hall_basis", "hall_level"]


# --------------------------------------------------------------------------- validation


def _check_generators(generators: object) -> list[str]:
    if isinstance(generators, numbers.Integral) and not isinstance(generators, bool):
        m = positive_int(generators, "generators")
        check("words", m, f"{m} generators", "use fewer generators")
        return [f"X{i}" for i in range(1, m + 1)]
    if isinstance(generators, str) or not isinstance(generators, Sequence):
        raise InvalidInputError(
            "`generators` must be an int m >= 1 or a sequence of distinct names such as "
            f"['a', 'b'], got {generators!r}"
            + ("; pass list(...) to use the characters of a string" if isinstance(generators, str) else "")
        )
    names = list(generators)
    if not names:
        raise InvalidInputError("`generators` must contain at least one name, got an empty sequence")
    for name in names:
        if not isinstance(name, str) or not name.isidentifier():
            raise InvalidInputError(
                f"`generators` must contain non-empty names that are valid Python identifiers "
                f"(letters, digits, '_', not starting with a digit), got {name!r}"
            )
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise InvalidInputError(f"`generators` must be distinct; remove the repeated names {duplicates}")
    return names


# --------------------------------------------------------------------------- public API


def witt_dimension(m: int, k: int) -> int:
    """Dimension of the degree-``k`` component of the free Lie algebra on ``m`` generators.

    Parameters
    ----------
    m : int
        Number of generators, ``m >= 1``.
    k : int
        Degree (bracket length), ``k >= 1``.

    Returns
    -------
    int
        Witt's formula ``(1/k) * sum_{d | k} mobius(d) * m**(k/d)``, which is also
        the number of Lyndon words of length ``k`` over ``m`` letters.

    Raises
    ------
    ValueError
        If ``m`` or ``k`` is not an integer >= 1.

    Examples
    --------
    >>> [witt_dimension(2, k) for k in range(1, 7)]
    [2, 1, 2, 3, 6, 9]
    """
    m = positive_int(m, "m")
    k = positive_int(k, "k")
    return witt_count(m, k)


def _lyndon_words(m: int, n: int) -> Iterator[tuple[int, ...]]:
    """Lyndon words of length <= n over letters 0..m-1, in lexicographic order (Duval)."""
    w = [0]
    while w:
        yield tuple(w)
        period = len(w)
        while len(w) < n:
            w.append(w[len(w) - period])
        while w and w[-1] == m - 1:
            w.pop()
        if w:
            w[-1] += 1


def _is_lyndon(w: tuple[int, ...]) -> bool:
    return all(w < w[i:] for i in range(1, len(w)))


def _lyndon_trees(names: list[str], depth: int) -> list[_Tree]:
    cache: dict[tuple[int, ...], _Tree] = {}

    def bracket(w: tuple[int, ...]) -> _Tree:
        if w not in cache:
            if len(w) == 1:
                cache[w] = names[w[0]]
            else:
                # standard factorization: v = longest proper suffix that is a Lyndon word
                i = next(i for i in range(1, len(w)) if _is_lyndon(w[i:]))
                cache[w] = (bracket(w[:i]), bracket(w[i:]))
        return cache[w]

    words = sorted(_lyndon_words(len(names), depth), key=len)  # stable: lexicographic within a length
    return [bracket(w) for w in words]


class _HallLevels:
    """The Hall basis over one alphabet, extended one length at a time (every length is built once)."""

    def __init__(self, names: tuple[str, ...]) -> None:
        self.basis: list[_Tree] = list(names)
        self.index: dict[_Tree, int] = {t: i for i, t in enumerate(names)}  # position = the Hall order
        self.length: dict[_Tree, int] = {t: 1 for t in names}
        self.by_length: dict[int, list[_Tree]] = {1: list(names)}
        self.text: dict[int, tuple[str, ...]] = {1: tuple(names)}

    def level(self, depth: int) -> tuple[str, ...]:
        """The Hall words of length ``depth``, formatted (built with the shorter ones first if need be)."""
        for k in range(len(self.by_length) + 1, depth + 1):
            new: list[_Tree] = []
            for u in self.basis:  # all elements generated so far have length < k
                for v in self.by_length.get(k - self.length[u], ()):
                    if self.index[u] < self.index[v] and (isinstance(v, str) or self.index[v[0]] <= self.index[u]):
                        new.append((u, v))
            for t in new:
                self.index[t] = len(self.basis)
                self.length[t] = k
                self.basis.append(t)
            self.by_length[k] = new
            self.text[k] = tuple(format_word(t) for t in new)
        return self.text[depth]


_HALL_LOCK = threading.Lock()
_HALL: OrderedDict[tuple[str, ...], _HallLevels] = OrderedDict()
_HALL_KEPT = 32  # alphabets whose Hall levels are kept


def hall_level(names: tuple[str, ...], depth: int) -> tuple[str, ...]:
    """The Hall words of length exactly ``depth`` over the checked alphabet ``names``, in Hall order.

    Built incrementally and cached per alphabet: asking for depth ``k`` builds the lengths up to ``k``
    that were not built yet, never more (the caller checks the budget, e.g. with :func:`hall_count`).

    Parameters
    ----------
    names : tuple of str
        Distinct generator names, in alphabet order.
    depth : int
        The length, ``>= 1``.

    Returns
    -------
    tuple of str
        ``witt_dimension(len(names), depth)`` words.
    """
    with _HALL_LOCK:
        levels = _HALL.get(names)
        if levels is None:
            levels = _HALL[names] = _HallLevels(names)
            if len(_HALL) > _HALL_KEPT:
                _HALL.popitem(last=False)
        else:
            _HALL.move_to_end(names)
        return levels.level(depth)


def _check_words(names: list[str], depth: int, kind: str) -> None:
    check("words", hall_count(len(names), depth), f"{kind} basis on {len(names)} generators up to length {depth}",
          "lower the depth")


def _checked(generators: object, depth: object, budget: Budget | Mapping[str, float] | None,
             kind: str) -> tuple[list[str], int]:
    """The generators' names and the depth of a basis, checked against the budget; one generator: depth 1 (there
    are no brackets at all)."""
    with using(budget):
        names = _check_generators(generators)
        depth = positive_int(depth, "depth")
        _check_words(names, depth, kind)
    return names, (1 if len(names) == 1 else depth)


def lyndon_basis(
    generators: Sequence[str] | int, depth: int, *, budget: Budget | Mapping[str, float] | None = None
) -> list[str]:
    """Lyndon basis of the free Lie algebra, up to bracket length ``depth``.

    Parameters
    ----------
    generators : sequence of str or int
        Distinct generator names (valid Python identifiers); their order is the
        order of the alphabet. An int ``m >= 1`` means ``"X1", ..., "Xm"``.
    depth : int
        Largest bracket length, ``depth >= 1``.
    budget : Budget or mapping, optional
        Raises the ``words`` budget (default 20 000 words; see :func:`liecontrol.budget`).

    Returns
    -------
    list of str
        The standard bracketings of all Lyndon words of length ``1..depth``,
        ordered by length and lexicographically within one length. A Lyndon word
        ``w`` of length > 1 is split as ``w = uv`` with ``v`` its longest proper
        Lyndon suffix and bracketed as ``[bracket(u),bracket(v)]``.

    Raises
    ------
    ValueError
        If ``generators`` or ``depth`` is invalid.
    BudgetError
        If the basis has more words than the ``words`` budget (counted by Witt's formula before any is built).

    Examples
    --------
    >>> lyndon_basis(["a", "b"], 3)
    ['a', 'b', '[a,b]', '[a,[a,b]]', '[[a,b],b]']
    """
    names, depth = _checked(generators, depth, budget, "Lyndon")
    return list(_lyndon_formatted(tuple(names), depth))


def hall_basis(
    generators: Sequence[str] | int, depth: int, *, budget: Budget | Mapping[str, float] | None = None
) -> list[str]:
    """Philip Hall basis of the free Lie algebra, up to bracket length ``depth``.

    The right-nested convention of Lafferriere & Sussmann (1991): the letters come
    first, in alphabet order; a bracket ``[u,v]`` of Hall elements is a Hall
    element iff ``u < v`` and, when ``v = [v1,v2]``, ``v1 <= u``. Elements are
    ordered by length, and within one length by order of generation (``u`` in
    Hall order as the outer loop, ``v`` in Hall order as the inner loop).

    Parameters
    ----------
    generators : sequence of str or int
        Distinct generator names (valid Python identifiers); their order is the
        order of the alphabet. An int ``m >= 1`` means ``"X1", ..., "Xm"``.
    depth : int
        Largest bracket length, ``depth >= 1``.
    budget : Budget or mapping, optional
        Raises the ``words`` budget (default 20 000 words; see :func:`liecontrol.budget`).

    Returns
    -------
    list of str
        The Hall elements of length ``1..depth`` in Hall order.

    Raises
    ------
    ValueError
        If ``generators`` or ``depth`` is invalid.
    BudgetError
        If the basis has more words than the ``words`` budget (counted by Witt's formula before any is built).

    Examples
    --------
    >>> hall_basis(["a", "b"], 3)
    ['a', 'b', '[a,b]', '[a,[a,b]]', '[b,[a,b]]']
    """
    names, depth = _checked(generators, depth, budget, "Hall")
    return [w for k in range(1, depth + 1) for w in hall_level(tuple(names), k)]


@lru_cache(maxsize=64)
def _lyndon_formatted(names: tuple[str, ...], depth: int) -> tuple[str, ...]:
    return tuple(format_word(t) for t in _lyndon_trees(list(names), depth))
