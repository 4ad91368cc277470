"""Budgets: the most work one call may do, estimated before the work is done.

Computations whose cost grows quickly with their arguments (bracket depth, series order, number of states,
grid points) first estimate that cost, and raise :class:`~liecontrol.BudgetError` when the estimate is above
a budget. The error names the estimate, the budget and how to raise it, and comes before the expensive work
(a computation that is refused allocates nothing large and builds at most the cheap probe levels described
below). Nothing is ever cut short silently: a result is either complete or not returned.

Budgets
-------

| budget | default | unit | what it bounds | how to raise it |
|---|---|---|---|---|
| `words` | 20 000 | words | the bracket words one call enumerates, builds or evaluates: `hall_basis` and `lyndon_basis` (words of length ≤ depth), a rank test (the Hall words through the depth it reaches, or through `depth`; also each depth of a rank map), a word set compiled at once (`DriftlessSystem.evaluate`, `bracket_function`), the words of the Chen–Fliess series of `predict` and of a `signature` (`m + m² + … + m^order`) | `budget={"words": …}`, `liecontrol.budget(words=…)`, `--budget words=…`, `LIECONTROL_BUDGET=words=…` |
| `instructions` | 10 000 000 | SX nodes (CasADi operations before common-subexpression elimination; about 6 µs and 300 bytes each to compile) | the expressions one call builds by automatic differentiation (brackets, iterated Lie derivatives of `predict`, the fields of `catalog.chained`), and any one set of words compiled into a function (measured exactly before CasADi's common-subexpression elimination, the expensive step) | `budget={"instructions": …}`, `liecontrol.budget(instructions=…)`, `--budget instructions=…`, `LIECONTROL_BUDGET=instructions=…` |
| `bytes` | 1 073 741 824 (1 GiB) | bytes | the numeric arrays one call allocates: the points and results of a sweep or a singular locus (estimated before the grid is built), bracket values at many points, the `n × n` matrices of a rank test, a signature, the system of `catalog.chained` | `budget={"bytes": …}`, `liecontrol.budget(bytes=…)`, `--budget bytes=…`, `LIECONTROL_BUDGET=bytes=…` |
| letters of a word | 200 | letters | one bracket word (a longer one is a `WordError`) | fixed (:data:`MAX_LETTERS`) |

Raising a budget
----------------

One :class:`Budget` value holds the three; the effective budget of a call is, in this order of precedence:

1. the ``budget=`` keyword of the call — ``rank_test``, ``sweep``, ``predict``, ``signature``,
   ``hall_basis``, ``lyndon_basis`` take it: a :class:`Budget`, or a mapping of the budgets to change
   (``budget={"instructions": 5e7}``; the others keep their current values);
2. the innermost ``with liecontrol.budget(instructions=5e7):`` block — it reaches every call made inside it,
   also by other functions (``synthesize``, ``steer``, ``singular_locus``, closed forms,
   ``DriftlessSystem.evaluate``); it is context-local (:mod:`contextvars`: per thread and asyncio task; a
   sweep carries its budget to its chunks, whichever executor runs them);
3. the environment variable ``LIECONTROL_BUDGET``, e.g. ``LIECONTROL_BUDGET=instructions=5e7,bytes=4e9``
   (budgets not named keep their defaults) — the way for a whole process, e.g. the command line;
4. the defaults above.

``inf`` (``math.inf``, or ``inf`` in the variable) lifts a budget. The command line reads the same variable;
its option ``--budget NAME=VALUE[,NAME=VALUE]`` (read by :func:`budget_from_text`) sets the budget of one
command.

Estimators, and what they were calibrated on
--------------------------------------------

- **Words** are counted exactly, without enumerating them: the Hall basis (like the Lyndon basis) has
  ``witt(m, k) = (1/k) Σ_{d|k} μ(d) m^{k/d}`` elements of length ``k`` over ``m`` letters (Witt's formula;
  Reutenauer, *Free Lie Algebras*, 1993, Cor. 4.14; Serre, *Lie Algebras and Lie Groups*, Part I,
  Ch. IV, Thm 6.1); the Chen–Fliess series has ``m^k`` words of length ``k``.
- **Instructions** of expressions built level by level (a level: the words of one length) are measured
  where built (CasADi ``n_nodes``) and extrapolated elsewhere: a word ``[a, b]`` (or a Lie derivative
  ``L_a L_w x``) is estimated at ``growth · max(size(a), size(b))``, where ``growth`` is the largest ratio
  measured at the deepest level built so far (:data:`GROWTH_PRIOR` before any). Levels are built in order;
  a level is built as a *probe* while everything built so far in the call stays within
  :data:`PROBE_SHARE` of the budget; past the probes, the levels left are estimated with the growth just
  measured and refused when the sum is above the budget. A compiled word set is then measured exactly
  before its common-subexpression elimination. Measured (CasADi 3.8, nodes per word by length 1, 2, 3, …,
  and the ratio to the larger part): ``purcell-wall`` 2141, 6975, 19932, 56434, 130297, 336954 (mean),
  ratios 3.26, 2.86, 2.83, 2.89, 2.96; ``purcell-free`` ratios 2.01, 2.44, 2.73, 3.13; ``nlink-free``
  1.99, 2.44, 3.86; ``nlink-wall`` 3.26, 2.86; ``three-sphere`` 4.02, 2.92, 3.10, 3.17; ``heisenberg``
  7, 5, 4, 4, … (ratios ≤ 1: polynomial fields); ``chained`` ≤ 1; ``unicycle`` ≤ 1.25. Estimated from
  depths ≤ 4, the per-word sums of ``purcell-wall`` at depths 5 and 6 came out at 0.98 and 0.95 of the
  measured ones, of ``three-sphere`` 1.03 and 0.99, of ``nlink-free`` at depth 5 0.77 (its growth rises);
  the graph of a word set, shared subexpressions counted once, is 0.6–0.7 of the per-word sum, so the
  estimate is nearly always an upper bound of what the exact check before compiling finds. The Hall
  words of ``purcell-wall`` through depth 6 are 4.0e6 nodes word by word, 2.7e6 as one graph (estimate
  3.9e6 with probes through depth 4); compiling them took 20 s and 1.1 GB (about 6 µs and 300 bytes a
  node; 31 s on a loaded machine). Depth 7 is estimated at 1.45e7 (after 2.2e5 nodes of probes, 0.15 s)
  and refused by the default; it took over 60 s and 3.7 GB. ``nlink-wall`` with 8 links at depth 3 (140
  words) is 6.3e6 nodes word by word, 4.0e6 as one graph, compiled in 32 s: within the default. The
  iterated Lie derivatives of ``purcell-wall`` grow by 2.14, 2.42, 2.65, 2.82 per letter (per word 2141,
  4551, 11007, 29156, 82153 nodes); orders ≤ 5 are 2.4e6 nodes, compiled in 20.6 s; order 8 is estimated
  at 3e8 and refused after 1.1e5 nodes of probes.
- **Bytes** are shapes times 8 bytes times the copies made: a rank test keeps its word values three
  times and its pivoting as Python lists (32 bytes a number); the directions it misses take ``(n - r) × n``
  numbers and their QR factorisation ``3 n (n + r)`` (input, factors). A sweep needs :func:`grid_bytes`
  per point (the points, parameters and mesh of the grid, the result arrays twice) plus one chunk's
  working arrays; a
  rank sweep of ``heisenberg`` over 10⁶ points peaked at 198 MB (estimate 270 bytes a point, 270 MB). The
  chained form takes about 700 bytes a state (measured 680: 68 MB for 10⁵ states, built in 3 s).
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import numbers
import os
from collections.abc import Callable, Hashable, Iterator, Mapping, MutableMapping, Sequence
from dataclasses import dataclass, fields, replace
from functools import lru_cache
from typing import Any, TypeVar

import casadi as ca

from ._errors import BudgetError, InvalidInputError

__all__ = [
    "Budget", "budget", "current", "using", "explained", "check", "over_budget", "ENV_VAR", "CLI_OPTION", "MAX_LETTERS", "GROWTH_PRIOR",
    "PROBE_SHARE", "NUMBER_BYTES", "LIST_NUMBER_BYTES", "CHAINED_BYTES_PER_STATE", "witt_count", "hall_count",
    "series_count", "build_in_stages", "grid_bytes", "rank_bytes", "budget_from_text", "format_amount",
]

ENV_VAR = "LIECONTROL_BUDGET"
"""The environment variable that sets the budgets of a process (``words=…,instructions=…,bytes=…``)."""

CLI_OPTION = "--budget"
"""The command-line option that sets the budgets of one command."""

MAX_LETTERS = 200
"""Most letters of one bracket word (a fixed limit, not a budget: words are parsed recursively)."""

GROWTH_PRIOR = 4.0
"""Growth of an expression per bracket level assumed before any is measured (largest measured: 4.02)."""

PROBE_SHARE = 0.05
"""Levels are built as probes (to measure the growth) while the call's total stays within this share of the budget."""

NUMBER_BYTES = 8
"""Bytes of one float64."""

LIST_NUMBER_BYTES = 32
"""Bytes of one number in a Python list (8 for the pointer, 24 for the float)."""

CHAINED_BYTES_PER_STATE = 700
"""Memory of the chained form per state (measured 680 bytes, 68 MB for 10⁵ states)."""

_UNITS = {"words": "words", "instructions": "SX instructions", "bytes": "bytes"}

_K = TypeVar("_K", bound=Hashable)


@dataclass(frozen=True)
class Budget:
    """The budgets of a computation (see :mod:`liecontrol._budget` for what each bounds).

    Attributes
    ----------
    words : float, default 20000
        Bracket (or series) words one call enumerates, builds or evaluates.
    instructions : float, default 1e7
        SX nodes of the expressions one call builds, and of any one compiled set of words.
    bytes : float, default 2**30
        Bytes of the numeric arrays one call allocates.

    Notes
    -----
    ============== ================ ================================================================
    budget         default          bounds, per call
    ============== ================ ================================================================
    words          20 000           bracket or series words enumerated, built or evaluated
    instructions   1e7 SX nodes     expressions built by automatic differentiation, and any one
                                    compiled set of words (about 6 µs and 300 bytes a node)
    bytes          2**30 (1 GiB)    numeric arrays: grids and sweep results, n × n matrices, values
    ============== ================ ================================================================

    The effective budget is the ``budget=`` keyword of a call, else the innermost
    :func:`liecontrol.budget` block, else ``$LIECONTROL_BUDGET`` (``words=…,instructions=…,bytes=…``),
    else these defaults; ``inf`` lifts a budget. Above a budget, a :class:`~liecontrol.BudgetError`
    names the estimate, the budget and these ways to raise it, before the expensive work.

    Examples
    --------
    >>> Budget().instructions
    10000000.0
    >>> Budget(instructions=5e7).replace(bytes=4e9).bytes
    4000000000.0
    """

    words: float = 20_000.0
    instructions: float = 1e7
    bytes: float = float(2**30)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not value > 0:
                raise InvalidInputError(
                    f"budget {f.name!r} must be a number > 0 (math.inf: no limit), got {value!r}"
                )
            object.__setattr__(self, f.name, float(value))

    def replace(self, **limits: float) -> "Budget":
        """A copy with some budgets changed.

        Parameters
        ----------
        **limits : float
            New values by name (``words``, ``instructions``, ``bytes``).

        Returns
        -------
        Budget
        """
        unknown = sorted(set(limits) - set(_UNITS))
        if unknown:
            raise InvalidInputError(
                f"unknown budget(s) {', '.join(map(repr, unknown))}; the budgets are {', '.join(_UNITS)}"
            )
        return replace(self, **limits)


_CURRENT: contextvars.ContextVar[Budget | None] = contextvars.ContextVar("liecontrol_budget", default=None)


def _parse(text: str, source: str) -> dict[str, float]:
    """``"words=1e5,instructions=inf"`` as a mapping (errors name ``source``)."""
    out: dict[str, float] = {}
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        key, sep, value = part.partition("=")
        key = key.strip()
        if not sep or key not in _UNITS:
            raise InvalidInputError(
                f"{source}: expected NAME=VALUE with NAME one of {', '.join(_UNITS)}, got {part!r}"
            )
        try:
            number = float(value)
        except ValueError:
            raise InvalidInputError(f"{source}: {key}={value.strip()!r} is not a number (inf: no limit)") from None
        if not number > 0:
            raise InvalidInputError(f"{source}: {key} must be > 0 (inf: no limit), got {value.strip()}")
        out[key] = number
    return out


@lru_cache(maxsize=8)
def _from_environment(text: str) -> Budget:
    return Budget(**_parse(text, f"${ENV_VAR}"))


def current() -> Budget:
    """The effective budget here: the innermost ``budget`` block, else ``$LIECONTROL_BUDGET``, else the defaults.

    Returns
    -------
    Budget
    """
    value = _CURRENT.get()
    if value is not None:
        return value
    return _from_environment(os.environ.get(ENV_VAR, "").strip())


def _resolve(limits: Budget | Mapping[str, float] | None, values: Mapping[str, float]) -> Budget:
    if isinstance(limits, Budget):
        base = limits
    elif limits is None:
        base = current()
    elif isinstance(limits, Mapping):
        base = current().replace(**dict(limits))
    else:
        raise InvalidInputError(
            f"`budget` must be a liecontrol.Budget or a mapping such as {{'instructions': 5e7}}, "
            f"got {type(limits).__name__}"
        )
    return base.replace(**values) if values else base


@contextlib.contextmanager
def budget(limits: Budget | Mapping[str, float] | None = None, **values: float) -> Iterator[Budget]:
    """Set the budgets of every computation in a ``with`` block (calls made by other functions included).

    Parameters
    ----------
    limits : Budget or mapping of str to float, optional
        A whole budget, or the budgets to change; without it the current budget.
    **values : float
        Budgets to change by name: ``words``, ``instructions``, ``bytes`` (``math.inf``: no limit).

    Yields
    ------
    Budget
        The budget in force inside the block.

    Examples
    --------
    >>> import liecontrol as lc
    >>> with lc.budget(instructions=5e7) as b:
    ...     b.instructions
    50000000.0
    """
    value = _resolve(limits, values)
    token = _CURRENT.set(value)
    try:
        yield value
    finally:
        _CURRENT.reset(token)


@contextlib.contextmanager
def explained(prefix: str) -> Iterator[None]:
    """Re-raise a :class:`BudgetError` of the block with ``prefix`` (what the caller was doing) in front."""
    try:
        yield
    except BudgetError as exc:
        raise BudgetError(f"{prefix}: {exc}", estimate=exc.estimate, budget=exc.budget) from None


def using(limits: Budget | Mapping[str, float] | None) -> contextlib.AbstractContextManager[Any]:
    """The ``budget=`` keyword of a public function: a :func:`budget` block, or nothing for ``None``."""
    return contextlib.nullcontext() if limits is None else budget(limits)


def budget_from_text(items: Sequence[str] | None, option: str = CLI_OPTION) -> contextlib.AbstractContextManager[Any]:
    """The command line's ``--budget NAME=VALUE[,NAME=VALUE]`` (repeatable) as a :func:`budget` block.

    Parameters
    ----------
    items : sequence of str or None
        The option's values; None or empty: the current budget (``$LIECONTROL_BUDGET`` or the defaults).
    option : str
        The option's name in error messages.

    Returns
    -------
    context manager
    """
    values: dict[str, float] = {}
    for item in items or ():
        values.update(_parse(item, option))
    return budget(**values) if values else contextlib.nullcontext()


def format_amount(value: float) -> str:
    """A count or size in three significant digits (``3.1e+07``, ``2.3e+03``; ``inf`` for an unbounded one)."""
    if math.isinf(value):
        return "inf"
    return f"{value:.3g}" if value >= 1e4 else f"{value:.4g}"


def _suggestion(value: float) -> str:
    """The estimate rounded up to two significant digits: a value of the budget that admits it."""
    if not math.isfinite(value) or value <= 0:
        return "inf"
    exponent = math.floor(math.log10(value)) - 1
    rounded = math.ceil(value / 10.0**exponent) * 10.0**exponent
    return f"{rounded:.2g}" if rounded >= 1e4 else f"{rounded:.0f}"


def check(kind: str, estimate: float, what: str, advice: str = "") -> None:
    """Raise :class:`BudgetError` when ``estimate`` is above the current budget ``kind``.

    Parameters
    ----------
    kind : str
        ``"words"``, ``"instructions"`` or ``"bytes"``.
    estimate : float
        The estimated amount of work, in the budget's unit.
    what : str
        What was asked (the start of the message), e.g. ``"rank test of 'purcell-wall' through depth 7"``.
    advice : str
        How else to ask for less (e.g. ``"lower the depth"``), or empty.
    """
    limit = getattr(current(), kind)
    if estimate > limit:
        raise over_budget(kind, estimate, what, advice, limit)


def over_budget(kind: str, estimate: float, what: str, advice: str = "", limit: float | None = None) -> BudgetError:
    """The :class:`BudgetError` of ``estimate`` above the budget ``kind`` (see :func:`check`)."""
    limit = getattr(current(), kind) if limit is None else limit
    unit = _UNITS[kind]
    value = _suggestion(estimate)
    if value == "inf":
        raise_it = f"the estimate is unbounded: {advice or 'ask for less'}"
    else:
        raise_it = (
            f"{advice + ', or ' if advice else ''}raise the budget to {value}: with liecontrol.budget({kind}={value}) "
            f"(or budget={{'{kind}': {value}}} where the function takes it) in Python, {CLI_OPTION} {kind}={value} "
            f"or {ENV_VAR}={kind}={value} on the command line"
        )
    return BudgetError(
        f"{what}: about {format_amount(estimate)} {unit}, above the budget of {format_amount(limit)} {unit}; "
        f"{raise_it}",
        estimate=float(estimate),
        budget=float(limit),
    )


# --------------------------------------------------------------------------- counts


def _mobius(n: int) -> int:
    result, p = 1, 2
    while p * p <= n:
        if n % p == 0:
            n //= p
            if n % p == 0:
                return 0
            result = -result
        p += 1
    return -result if n > 1 else result


def witt_count(m: int, k: int) -> int:
    """Witt's formula ``(1/k) Σ_{d|k} μ(d) m^{k/d}``: the Hall (or Lyndon) words of length ``k`` over ``m`` letters.

    The divisors are found up to ``√k``, so that the count of a large ``k`` costs no more than its big integers.
    """
    total, d = 0, 1
    while d * d <= k:
        if k % d == 0:
            total += _mobius(d) * m ** (k // d)
            e = k // d
            if e != d:
                total += _mobius(e) * m ** (k // e)
        d += 1
    return total // k


def hall_count(m: int, depth: int) -> float:
    """Number of Hall words of length ``1 … depth`` over ``m`` letters (``inf`` beyond about 2^1000).

    Parameters
    ----------
    m : int
        Letters (fields), ≥ 1.
    depth : int
        Longest word, ≥ 0.

    Returns
    -------
    float
        ``Σ_{k ≤ depth} witt(m, k)``, exact while below 2^53.
    """
    if depth < 1:
        return 0.0
    if m == 1:
        return 1.0
    if depth * math.log2(m) > 1000:
        return math.inf
    return float(sum(witt_count(m, k) for k in range(1, depth + 1)))


def series_count(m: int, order: int) -> float:
    """Number of words of length ``1 … order`` over ``m`` letters, ``m + m² + … + m^order`` (``inf`` beyond 2^1000)."""
    if order < 1:
        return 0.0
    if m == 1:
        return float(order)
    if order * math.log2(m) > 1000:
        return math.inf
    return float(m * (m**order - 1) // (m - 1))


# --------------------------------------------------------------------------- expressions built level by level


def _growth_at(growth: Mapping[int, float], depth: int) -> float:
    """The growth to assume at ``depth``: measured there, else at the deepest level measured below, else the prior."""
    if depth in growth:
        return growth[depth]
    below = [d for d in growth if d < depth]
    return growth[max(below)] if below else GROWTH_PRIOR


def build_in_stages(
    pending: Mapping[int, Sequence[_K]],
    parts: Callable[[_K], Sequence[_K]],
    sizes: MutableMapping[_K, int],
    growth: MutableMapping[int, float],
    build: Callable[[_K], ca.SX],
    what: str,
    advice: str = "",
) -> float:
    """Build expressions level by level within the budget: probes first, then only what the estimate admits.

    Parameters
    ----------
    pending : mapping of int to sequence
        The items to build, by level (depth); an item's parts are built (at lower levels, or before).
    parts : callable
        ``parts(item)``: the items it is built from (their sizes are in ``sizes`` once built).
    sizes : mutable mapping
        SX nodes of the items built (read, and updated with the new ones).
    growth : mutable mapping of int to float
        The largest ratio ``size(item) / max(size(part))`` measured per level (read, and updated).
    build : callable
        ``build(item) -> casadi.SX``: builds one item (the caller keeps it).
    what : str
        What is built, for the messages.
    advice : str
        How else to ask for less, for the messages.

    Returns
    -------
    float
        The SX nodes built.

    Raises
    ------
    BudgetError
        Before building past the probes, when the nodes built and the estimate of the levels left are above
        the ``instructions`` budget; and before anything, when the items are more than the ``words`` budget.
    """
    limits = current()
    check("words", sum(len(v) for v in pending.values()), what, advice)
    depths = sorted(d for d in pending if pending[d])
    spent = 0.0
    for i, depth in enumerate(depths):
        estimates: dict[_K, float] = {}  # the items not built, from the sizes measured or estimated of their parts
        levels = []
        for d in depths[i:]:
            g = _growth_at(growth, d)
            for item in pending[d]:
                estimates[item] = g * max(sizes[p] if p in sizes else estimates[p] for p in parts(item))
            levels.append(sum(estimates[item] for item in pending[d]))
        probe = spent + levels[0] <= PROBE_SHARE * limits.instructions
        if not probe and spent + sum(levels) > limits.instructions:
            how = "measured" if growth else "assumed"
            probes = f", {format_amount(spent)} built to measure it" if spent else ""
            raise over_budget(
                "instructions", spent + sum(levels),
                f"{what} (growth ×{_growth_at(growth, depth):.2f} per level, {how}{probes})", advice,
                limits.instructions,
            )
        ratio = 1.0
        for item in pending[depth]:
            expr = build(item)
            sizes[item] = int(ca.n_nodes(expr))
            spent += sizes[item]
            ratio = max(ratio, sizes[item] / max(1, max(sizes[p] for p in parts(item))))
        growth[depth] = ratio
    return spent


# --------------------------------------------------------------------------- bytes


def grid_bytes(n: int, p: int, axes: int, result: int) -> int:
    """Bytes per point of a grid: its state ``n``, parameters ``p``, mesh and flattened axes, and ``result`` bytes.

    Parameters
    ----------
    n, p : int
        States and parameters of the system.
    axes : int
        Axes of the grid.
    result : int
        Bytes of the results at one point (all their copies).

    Returns
    -------
    int
    """
    return NUMBER_BYTES * (n + p + 2 * axes) + result


def rank_bytes(n: int, words: float, rank: int | None = None) -> float:
    """Bytes of a rank test at one point with ``words`` words in ``n`` states (with the missing directions when ``rank < n``).

    Parameters
    ----------
    n : int
        States.
    words : float
        Words evaluated.
    rank : int, optional
        The rank reached (None: count the missing directions as for rank ``min(words, n)``).

    Returns
    -------
    float
    """
    r = min(n, words) if rank is None else rank
    values = NUMBER_BYTES * 3 * words * n + LIST_NUMBER_BYTES * (words + r) * n
    missing = NUMBER_BYTES * ((n - r) * n + 3 * n * (n + r)) if r < n else 0
    return float(values + missing)
