"""Driftless control-affine systems ``x' = sum_i g_i(x) u_i`` on CasADi SX expressions."""

from __future__ import annotations

import math
import pickle
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import casadi as ca
import numpy as np

from ._definition import (
    check_names,
    check_parameter_values,
    check_symbols,
    column,
    finite,
    metric_matrix,
    param_defaults_for,
    parameter_conditions,
    symbol_column,
)
from ._errors import InvalidInputError, ParameterError, SystemDefinitionError, WordError
from ._evaluation import Evaluator
from ._jit import check_jit
from ._threads import SYMBOLIC_LOCK
from ._words import Word, parse_word

__all__ = ["DriftlessSystem", "rebuild_system"]

_PICKLE_VERSION = 2
"""Format of the pickle payload: 1 without input metric; 2 adds ``has_metric`` (the metric follows the validity
expressions among the structure function's outputs) and, optionally, ``symmetry`` (``{"group", "coordinates"}``;
absent in older pickles: no symmetry). Both are read."""

_READABLE_VERSIONS = (1, 2)


class DriftlessSystem:
    """A driftless control-affine system ``x' = sum_i g_i(x, p) u_i``.

    The fields are CasADi SX expressions in the state ``x`` (shape ``(n, 1)``)
    and in model parameters ``p`` that stay symbolic, so one compiled function
    serves every parameter value.

    Parameters
    ----------
    state : casadi.SX, shape (n, 1)
        Column of distinct state symbols, e.g. ``ca.SX.sym('x', 3)``.
    fields : mapping of str to casadi.SX, or sequence of casadi.SX
        The control fields, each of shape ``(n, 1)``. A sequence gets the
        names ``g1, g2, ...``.
    params : casadi.SX, shape (p, 1), optional
        Column of parameter symbols the fields may depend on.
    param_defaults : mapping of str to float, optional
        Numeric default of every parameter (required for each one).
    state_names : sequence of str, optional
        Names of the coordinates; by default the names of the state symbols.
    name : str, optional
        Name of the system used in reports.
    default_point : mapping of str to float or array_like of shape (n,), optional
        The point at which reports are made when none is given (default: the
        origin; coordinates not named in a mapping are 0).
    validity : mapping of str to casadi.SX, optional
        Named conditions of validity of the model: expressions in state and
        parameters whose every entry must be strictly positive. A value may
        also be a pair ``(expression, description)``; the description should
        name the coordinates and the range (it is quoted in errors). Every
        consumer checks them where a state enters: evaluation, metrics and
        rank tests raise :class:`ValidityError` at states where one fails,
        simulations watch them along the path, optimal strokes keep them
        with a margin, sweeps mark the points. Conditions that depend on the
        parameters only are also checked at the defaults here and in
        :meth:`with_param_defaults` (:class:`ParameterError`).
    description : str, optional
        One-line description.
    metadata : mapping, optional
        Free-form information for reports and plots, read by whoever knows the
        keys. Conventions: ``"plane"``, the names of the coordinates of the
        physical plane and heading (e.g. ``("x", "y", "theta")``); ``"draw"``,
        a callable ``draw(ax, state, params)`` drawing the body on a
        matplotlib axes; ``"wall"``, the height of a wall ``y = wall``.
    metric : casadi.SX or array_like, shape (m, m), optional
        An input metric ``Q(x, p)``: a symmetric positive-definite matrix in
        the state and parameters, one row and column per field (in the order
        of ``fields``). It makes the system sub-Riemannian: a control ``u(t)``
        costs ``∫ uᵀ Q(x) u dt`` (for a swimmer, the power dissipated by the
        fluid). Symmetry is checked symbolically or to rounding at the default
        point, positive definiteness numerically there (Cholesky).
    symmetry : liecontrol.Symmetry or (str, sequence of str), optional
        A group acting on some state coordinates (``Symmetry("SE2", ("x", "y", "theta"))``, ``"R"``, ``"R2"``,
        ``"SO2"``); the others are the base (shape). Checked: distinct state names, as many as the group's
        dimension; invariance of the fields: :func:`liecontrol.check_symmetry`. Read by :mod:`liecontrol.geometry`.

    Notes
    -----
    Lie brackets follow the convention ``[f, g] = Dg·f − Df·g``: following
    the flows of ``f``, ``g``, ``−f``, ``−g`` for a time ``ε`` each moves the
    state from ``x`` to ``x + ε²[f, g](x) + O(ε³)``.
    """

    def __init__(
        self,
        state: ca.SX,
        fields: Mapping[str, ca.SX] | Sequence[ca.SX],
        *,
        params: ca.SX | None = None,
        param_defaults: Mapping[str, float] | None = None,
        state_names: Sequence[str] | None = None,
        name: str | None = None,
        default_point: Mapping[str, float] | Sequence[float] | np.ndarray | None = None,
        validity: Mapping[str, Any] | None = None,
        description: str | None = None,
        metadata: Mapping[str, Any] | None = None,
        metric: Any = None,
        symmetry: Any = None,
    ) -> None:
        hint = "create it with casadi.SX.sym('x', n)"
        self._state = symbol_column(state, "state", hint)
        self._dimension = int(self._state.numel())
        n = self._state.numel()
        if n == 0:
            raise SystemDefinitionError("`state` is empty; a system needs at least one state variable")
        self._params = (
            ca.SX(0, 1) if params is None else symbol_column(params, "params", "create it with casadi.SX.sym('p', k)")
        )
        self._name = "system" if name is None else str(name)
        self._description = "" if description is None else str(description)
        if metadata is not None and not isinstance(metadata, Mapping):
            raise SystemDefinitionError(f"`metadata` must be a mapping, got {type(metadata).__name__}")
        self._metadata = dict(metadata or {})

        if state_names is None:
            state_names = [e.name() for e in self._state.elements()]
        elif isinstance(state_names, str) or len(state_names) != n:
            raise SystemDefinitionError(
                f"`state_names` must be a sequence of {n} names (one per state variable), got {state_names!r}"
            )
        self._state_names = check_names(state_names, "`state_names`")
        self._param_names = check_names(
            [e.name() for e in self._params.elements()], "`params` (symbol names)"
        )

        # Fields.
        if isinstance(fields, Mapping):
            items = list(fields.items())
        elif isinstance(fields, (list, tuple)):
            items = [(f"g{i + 1}", f) for i, f in enumerate(fields)]
        else:
            raise SystemDefinitionError(
                f"`fields` must be a mapping name -> SX expression or a list of SX expressions, "
                f"got {type(fields).__name__}"
            )
        if not items:
            raise SystemDefinitionError("`fields` is empty; a control system needs at least one field")
        self._field_names = check_names([k for k, _ in items], "`fields` (names)")
        allowed = {e.element_hash() for e in self._state.elements() + self._params.elements()}
        self._fields: dict[str, ca.SX] = {}
        for key, value in items:
            expr = column(value, f"field {key!r}")
            if expr.shape != (n, 1):
                raise SystemDefinitionError(
                    f"field {key!r} must have shape ({n}, 1) like the state, got {expr.shape}"
                )
            check_symbols(expr, allowed, f"field {key!r}")
            self._fields[key] = expr

        self._param_defaults = param_defaults_for(self._param_names, param_defaults)

        # Default point.
        self._default_point = np.zeros(n)
        if default_point is not None:
            if isinstance(default_point, Mapping):
                try:
                    self._default_point = self.point(default_point, what="`default_point`", base=np.zeros(n))
                except InvalidInputError as exc:
                    raise SystemDefinitionError(str(exc)) from None
            else:
                pt = np.asarray(default_point, dtype=float)
                if pt.shape != (n,) or not np.all(np.isfinite(pt)):
                    raise SystemDefinitionError(
                        f"`default_point` must be {n} finite numbers or a mapping name -> value, got {default_point!r}"
                    )
                self._default_point = pt.copy()
        self._default_point.setflags(write=False)

        # Validity conditions.
        self._validity: dict[str, tuple[ca.SX, str]] = {}
        for key, value in (validity or {}).items():
            if not isinstance(key, str) or not key.isidentifier():
                raise SystemDefinitionError(f"`validity`: {key!r} is not a valid condition name; use an identifier")
            text = key
            if isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], str):
                value, text = value
            expr = column(value, f"validity condition {key!r}")
            expr = ca.vec(expr)
            check_symbols(expr, allowed, f"validity condition {key!r}")
            self._validity[key] = (expr, text)

        # Conditions on the parameters alone hold at the defaults.
        pvals = np.array([self._param_defaults[p] for p in self._param_names], dtype=float)
        self._param_conditions = parameter_conditions(self._validity, self._state, self._params)
        check_parameter_values(self._param_conditions, self._validity, self._param_names, pvals, self._name)

        # Input metric.
        self._metric: ca.SX | None = None if metric is None else metric_matrix(
            metric, len(self._fields), self._state, self._params, allowed, self._default_point, pvals,
            ca.vertcat(ca.SX(0, 1), *[e for e, _ in self._validity.values()]),
        )

        self._evaluator = Evaluator(
            self._name,
            self._state,
            self._params,
            MappingProxyType(self._fields),
            MappingProxyType(self._validity),
            self._state_names,
            self._param_names,
            self._metric,
        )
        self._default_pmat: tuple[dict[str, float], np.ndarray] | None = None
        self._symmetry = None if symmetry is None else _declared_symmetry(symmetry, self._state_names, self._name)

    # --------------------------------------------------------------- attributes
    @property
    def name(self) -> str:
        """Name of the system."""
        return self._name

    @property
    def description(self) -> str:
        """One-line description (may be empty)."""
        return self._description

    @property
    def metadata(self) -> Mapping[str, Any]:
        """Free-form information for reports and plots (read-only mapping)."""
        return MappingProxyType(self._metadata)

    @property
    def dimension(self) -> int:
        """Number ``n`` of state variables."""
        return self._dimension

    @property
    def n_inputs(self) -> int:
        """Number of control fields."""
        return len(self._fields)

    @property
    def state(self) -> ca.SX:
        """The state symbols, shape ``(n, 1)``."""
        return self._state

    @property
    def params(self) -> ca.SX:
        """The parameter symbols, shape ``(p, 1)``."""
        return self._params

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state variables, in order."""
        return self._state_names

    @property
    def field_names(self) -> tuple[str, ...]:
        """Names of the control fields, in order."""
        return self._field_names

    @property
    def param_names(self) -> tuple[str, ...]:
        """Names of the parameters, in order."""
        return self._param_names

    @property
    def param_defaults(self) -> Mapping[str, float]:
        """Default value of every parameter (read-only mapping)."""
        return MappingProxyType(self._param_defaults)

    @property
    def default_point(self) -> np.ndarray:
        """The point used when none is given, shape ``(n,)`` (read-only)."""
        return self._default_point

    @property
    def fields(self) -> Mapping[str, ca.SX]:
        """The control fields by name (read-only mapping of SX columns)."""
        return MappingProxyType(self._fields)

    @property
    def validity_conditions(self) -> Mapping[str, str]:
        """Names and descriptions of the declared validity conditions."""
        return MappingProxyType({k: v[1] for k, v in self._validity.items()})

    @property
    def validity_expressions(self) -> Mapping[str, ca.SX]:
        """The declared validity conditions as SX columns by name (every entry must be > 0)."""
        return MappingProxyType({k: v[0] for k, v in self._validity.items()})

    @property
    def metric(self) -> ca.SX | None:
        """The input metric ``Q(x, p)``, an SX matrix ``(m, m)`` (rows and columns in the order of the fields), or None.

        The cost of a control ``u(t)`` is ``∫ uᵀ Q(x) u dt``; evaluate it with :meth:`metric_at`.
        """
        return self._metric

    @property
    def symmetry(self) -> Any:
        """The declared :class:`~liecontrol.Symmetry` (group and group coordinates), or None."""
        return self._symmetry

    def with_symmetry(self, symmetry: Any) -> "DriftlessSystem":
        """A copy declaring ``symmetry`` (None: none), sharing the expressions and compiled functions.

        Parameters
        ----------
        symmetry : liecontrol.Symmetry, (str, sequence of str) or None
            As the constructor's ``symmetry`` (a :class:`SystemDefinitionError` if malformed).
        """
        new = self.__copy__()
        new._symmetry = None if symmetry is None else _declared_symmetry(symmetry, self._state_names, self._name)
        return new

    @property
    def evaluator(self) -> Evaluator:
        """The compiled evaluation of this model's brackets and its caches (shared by copies of the system).

        Other modules of the package evaluate through it and keep their
        per-system caches in its :meth:`~liecontrol._evaluation.Evaluator.memo`.
        """
        return self._evaluator

    def __repr__(self) -> str:
        return (
            f"DriftlessSystem({self._name!r}, state=({', '.join(self._state_names)}), "
            f"fields=({', '.join(self._field_names)}), params=({', '.join(self._param_names)}))"
        )

    # ------------------------------------------------------------------ pickling
    def __reduce__(self) -> tuple[Any, tuple[dict[str, Any]]]:
        """Pickle support: the fields, validity conditions and metric travel as a serialised CasADi Function.

        Metadata values that cannot be pickled (e.g. the ``draw`` callable)
        are dropped; the rest of the metadata is kept. Compiled functions are
        not sent: the receiving process compiles what it evaluates.
        """
        text, digest = self._evaluator.structure()
        metadata = {}
        for key, value in self._metadata.items():
            if callable(value):
                continue
            try:
                pickle.dumps(value)
            except Exception:  # noqa: BLE001 - anything that does not pickle is dropped
                continue
            metadata[key] = value
        payload = {
            "version": _PICKLE_VERSION,
            "function": text,
            "digest": digest,
            "name": self._name,
            "description": self._description,
            "state_names": self._state_names,
            "param_names": self._param_names,
            "field_names": self._field_names,
            "validity": tuple((k, v[1]) for k, v in self._validity.items()),
            "has_metric": self._metric is not None,
            "param_defaults": dict(self._param_defaults),
            "default_point": [float(v) for v in self._default_point],
            "metadata": metadata,
            "symmetry": None if self._symmetry is None else self._symmetry.to_dict(),
        }
        return (rebuild_system, (payload,))

    def __copy__(self) -> "DriftlessSystem":
        """A copy sharing the (immutable) expressions and compiled functions; not a pickle round trip."""
        new = object.__new__(DriftlessSystem)
        new.__dict__.update(self.__dict__)
        return new

    def __deepcopy__(self, memo: dict[int, Any]) -> "DriftlessSystem":
        """Like :meth:`__copy__` with its own defaults and metadata dictionaries (SX expressions are immutable)."""
        new = self.__copy__()
        new._param_defaults = dict(self._param_defaults)
        new._metadata = dict(self._metadata)
        memo[id(self)] = new
        return new

    def with_param_defaults(self, **values: float) -> "DriftlessSystem":
        """Return a copy whose parameter defaults are updated with ``values``.

        The copy shares the symbolic expressions and the compiled functions.

        Parameters
        ----------
        **values : float
            New defaults by parameter name.

        Returns
        -------
        DriftlessSystem

        Raises
        ------
        ParameterError
            If a name is not a parameter, a value is not a finite number, or
            the values fail a validity condition on the parameters alone.
        """
        unknown = sorted(set(values) - set(self._param_names))
        if unknown:
            raise ParameterError(
                f"unknown parameter(s) {', '.join(unknown)}; the parameters of {self._name!r} are: "
                f"{', '.join(self._param_names) or '(none)'}"
            )
        new = object.__new__(DriftlessSystem)
        new.__dict__.update(self.__dict__)
        new._param_defaults = dict(self._param_defaults)
        for key, value in values.items():
            new._param_defaults[key] = finite(value, f"parameter {key!r}")
        pvals = np.array([new._param_defaults[p] for p in self._param_names], dtype=float)
        check_parameter_values(self._param_conditions, self._validity, self._param_names, pvals, self._name)
        return new

    def point(
        self,
        at: Mapping[str, float] | None = None,
        *,
        base: Any = None,
        what: str = "`at`",
    ) -> np.ndarray:
        """A point ``(n,)``: ``base`` (default: the default point) with the coordinates named in ``at`` replaced.

        Parameters
        ----------
        at : mapping of str to float, optional
            Coordinates by state name.
        base : array_like, shape (n,), optional
            The point whose other coordinates are kept (default: :attr:`default_point`).
        what : str
            How the argument is named in error messages (e.g. ``"--to"``).

        Returns
        -------
        numpy.ndarray, shape (n,)
            A new array.

        Raises
        ------
        InvalidInputError
            If ``at`` names an unknown coordinate or a value is not a finite number.
        """
        pt = np.array(self._default_point if base is None else base, dtype=float)
        if at is None:
            return pt
        if not isinstance(at, Mapping):
            raise InvalidInputError(f"{what} must be a mapping state name -> value, got {type(at).__name__}")
        for key, value in at.items():
            if key not in self._state_names:
                raise InvalidInputError(
                    f"{what} names unknown state variable {key!r}; the state variables are: "
                    f"{', '.join(self._state_names)}"
                )
            pt[self._state_names.index(key)] = finite(value, f"{what}[{key!r}]")
        return pt

    def points(self, at: Any = None, *, what: str = "`at`") -> tuple[np.ndarray, bool]:
        """Checked points ``(N, n)`` from one point, a batch or a mapping, and whether one point was given.

        Parameters
        ----------
        at : array_like, shape (n,) or (N, n), or mapping, optional
            The point(s); a mapping names some coordinates of the default
            point; ``None`` is the default point.
        what : str
            How the argument is named in error messages.

        Returns
        -------
        points : numpy.ndarray, shape (N, n)
        single : bool
            True when ``at`` was one point (then ``N == 1``).

        Raises
        ------
        InvalidInputError
            On a wrong shape or non-finite coordinates.
        """
        n = self._dimension
        if at is None:
            return self._default_point[None, :].copy(), True
        if isinstance(at, Mapping):
            return self.point(at, what=what)[None, :], True
        try:
            arr = np.asarray(at, dtype=float)
        except (TypeError, ValueError):
            raise InvalidInputError(f"{what} must be an array of shape ({n},) or (N, {n}), got {at!r}") from None
        if arr.ndim == 1 and arr.shape == (n,):
            pts, single = arr[None, :], True
        elif arr.ndim == 2 and arr.shape[1] == n and arr.shape[0] >= 1:
            pts, single = arr, False
        else:
            raise InvalidInputError(
                f"{what} must have shape ({n},) or (N, {n}) for the {n} state variables "
                f"({', '.join(self._state_names)}), got shape {arr.shape}"
            )
        if not (all(map(math.isfinite, pts.ravel().tolist())) if pts.size <= 64 else np.isfinite(pts).all()):
            raise InvalidInputError(f"{what} contains non-finite values; give finite coordinates")
        return pts, single

    def format_point(self, point: Any) -> str:
        """The point as ``(x=1, y=2, ...)`` with the state names (6 significant digits).

        Parameters
        ----------
        point : array_like, shape (n,)

        Returns
        -------
        str
        """
        return self._evaluator.format_point(np.asarray(point, dtype=float))

    # ------------------------------------------------------------------ brackets
    def bracket(self, word: Word) -> ca.SX:
        """The vector field of a bracket word as an SX column ``(n, 1)``.

        Parameters
        ----------
        word : str or tuple
            ``"[f,[f,g]]"`` or ``("f", ("f", "g"))``; a bare name gives the field.

        Returns
        -------
        casadi.SX, shape (n, 1)
            ``[a, b] = Db·a − Da·b`` applied recursively, by forward-mode
            automatic differentiation (one directional derivative per term).
        """
        return self._evaluator.expression(parse_word(word, self._field_names))

    def canonical_words(self, words: Word | Sequence[Word]) -> tuple[tuple[str, ...], bool]:
        """Canonical strings of ``words`` and whether a single word was given.

        Parameters
        ----------
        words : str, tuple or sequence of them
            A string or a tuple is one word; a list (or other sequence) is a list of words.

        Returns
        -------
        key : tuple of str
            The canonical words (``"[f,[f,g]]"``, no spaces), the key of the compiled functions.
        single : bool
            True when one word was given.
        """
        single = isinstance(words, (str, tuple))
        try:
            seq = (words,) if single else tuple(words)
        except TypeError:
            raise WordError(
                f"`words` must be a word (a string such as '[f,g]', or a tuple) or a sequence of words, got "
                f"{type(words).__name__}"
            ) from None
        if not seq:
            raise InvalidInputError("`words` is empty; give a word such as '[f,g]' or a list of words")
        return self._evaluator.canonical(seq), single

    def bracket_function(self, words: Word | Sequence[Word]) -> ca.Function:
        """Compiled function ``(x (n,1), p (p,1)) -> (values (n,K), validity (c,1))`` for ``words``.

        ``values[:, k]`` is the bracket ``words[k]``; ``validity[j]`` is the
        smallest entry of the ``j``-th validity condition. Built once per set
        of words (common subexpressions eliminated) and cached.

        Parameters
        ----------
        words : str, tuple or sequence of them
            One word or a list of ``K`` words.

        Returns
        -------
        casadi.Function
        """
        key, _ = self.canonical_words(words)
        return self._evaluator.function(key)

    # --------------------------------------------------------------- evaluation
    def param_matrix(self, params: Mapping[str, Any] | None, n: int | None = None) -> tuple[np.ndarray, int | None]:
        """Parameter values as an array ``(p, N)`` (or ``(p, 1)``) and the batch size they imply.

        Parameters not in ``params`` take their defaults; a value may be a
        scalar or an array of shape ``(N,)`` for a batch.

        Parameters
        ----------
        params : mapping of str to float or array (N,), or None
            Parameter values by name.
        n : int, optional
            The batch size already implied by the points (the arrays must match it).

        Returns
        -------
        matrix : numpy.ndarray, shape (p, N) or (p, 1)
        batch : int or None
            ``N`` when a batch is implied, else None.

        Raises
        ------
        ParameterError
            On unknown names, non-finite values or arrays of inconsistent lengths.
        """
        if params is not None and not isinstance(params, Mapping):
            raise ParameterError(f"`params` must be a mapping name -> value, got {type(params).__name__}")
        if not params:
            cached = self._default_pmat  # (the defaults' dict, matrix): a copy with new defaults has a new dict
            if cached is None or cached[0] is not self._param_defaults:
                values = [self._param_defaults[p] for p in self._param_names]
                cached = self._default_pmat = (self._param_defaults, np.array(values, dtype=float).reshape(-1, 1))
            mat = cached[1].copy()
            return (mat if n is None else np.repeat(mat, n, axis=1)), n
        params = dict(params) if isinstance(params, Mapping) else params
        if not isinstance(params, dict):
            raise ParameterError("`params` must be a mapping name -> value")
        unknown = sorted(set(params) - set(self._param_names))
        if unknown:
            raise ParameterError(
                f"unknown parameter(s) {', '.join(unknown)} in `params`; the parameters of {self._name!r} are: "
                f"{', '.join(self._param_names) or '(none)'}"
            )
        batch = n
        cols = []
        for p in self._param_names:
            raw = params.get(p, self._param_defaults[p])
            try:
                arr = np.asarray(raw, dtype=float)
            except (TypeError, ValueError):
                raise ParameterError(f"parameter {p!r} must be a number or an array of numbers, got {raw!r}") from None
            if arr.ndim > 1:
                raise ParameterError(f"parameter {p!r} must be a scalar or a 1-D array (N,), got shape {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ParameterError(f"parameter {p!r} must be finite, got {raw!r}")
            if arr.ndim == 1:
                if batch is not None and arr.shape[0] != batch:
                    raise ParameterError(
                        f"parameter {p!r} has {arr.shape[0]} values but the batch has {batch}; "
                        "give scalars or arrays of one common length N"
                    )
                batch = arr.shape[0]
            cols.append(arr)
        width = 1 if batch is None else batch
        mat = np.empty((len(cols), width))
        for i, arr in enumerate(cols):
            mat[i, :] = arr
        return mat, batch

    def evaluate(
        self,
        words: Word | Sequence[Word],
        at: Any = None,
        params: Mapping[str, Any] | None = None, *, jit: bool | None = None,
    ) -> np.ndarray:
        """Evaluate brackets numerically at one point or a batch of points.

        Parameters
        ----------
        words : str, tuple or sequence of them
            One word, e.g. ``"[f,[f,g]]"``, or a list of ``K`` words.
        at : array_like, shape (n,) or (N, n), or mapping, optional
            The point(s); a mapping names some coordinates of the default
            point; ``None`` is the default point.
        params : mapping of str to float or array (N,), optional
            Parameter values; the others take their defaults. Arrays of
            length ``N`` give one value per point of a batch.
        jit : bool or None, default None
            Native code: automatic (``None``), now (``True``) or never (``False``); see :func:`liecontrol.rank_test`.

        Returns
        -------
        numpy.ndarray
            ``(n,)`` for one word at one point, ``(N, n)`` for one word on a
            batch, ``(K, n)`` or ``(K, N, n)`` for ``K`` words.

        Raises
        ------
        ValidityError
            If a point violates a declared validity condition, or a field is
            not finite there.
        """
        key, single_word = self.canonical_words(words)
        values, single_point = self.evaluate_canonical(key, at, params, jit=check_jit(jit))  # (N, n, K)
        out = np.moveaxis(values, 2, 0)  # (K, N, n)
        if single_point:
            out = out[:, 0, :]
        return out[0] if single_word else out

    def evaluate_canonical(
        self, key: tuple[str, ...], at: Any = None, params: Mapping[str, Any] | None = None, *, jit: bool | None = None
    ) -> tuple[np.ndarray, bool]:
        """Values of canonical words and whether one point was given (the batch form of :meth:`evaluate`).

        Parameters
        ----------
        key : tuple of str
            Canonical words (from :meth:`canonical_words`), ``K`` of them.
        at, params
            As in :meth:`evaluate`.
        jit : bool or None, default None
            As in :meth:`evaluate`.

        Returns
        -------
        values : numpy.ndarray, shape (N, n, K)
        single : bool
            True when one point (and scalar parameters) was given.
        """
        pts, pmat, single = self._batch(at, params)
        return self._evaluator.values(key, pts, pmat, jit), single

    def _batch(self, at: Any, params: Mapping[str, Any] | None) -> tuple[np.ndarray, np.ndarray, bool]:
        """Checked points ``(N, n)``, parameters ``(p, 1 or N)`` and whether one point (and scalars) was given."""
        pts, single = self.points(at)
        pmat, batch = self.param_matrix(params, None if single else pts.shape[0])
        if batch is not None and single:
            return np.repeat(pts, batch, axis=0), pmat, False
        return pts, pmat, single

    def metric_at(self, at: Any = None, params: Mapping[str, Any] | None = None) -> np.ndarray:
        """The input metric evaluated at one point or a batch of points.

        Parameters
        ----------
        at : array_like, shape (n,) or (N, n), or mapping, optional
            The point(s), as in :meth:`evaluate`; ``None`` is the default point.
        params : mapping of str to float or array (N,), optional
            Parameter values, as in :meth:`evaluate`.

        Returns
        -------
        numpy.ndarray
            ``(m, m)`` at one point, ``(N, m, m)`` on a batch.

        Raises
        ------
        InvalidInputError
            If the system declares no metric.
        ValidityError
            If a point violates a declared validity condition, or the metric is
            not finite there.
        """
        if self._metric is None:
            raise InvalidInputError(
                f"system {self._name!r} declares no input metric; build it with DriftlessSystem(..., metric=Q)"
            )
        pts, pmat, single = self._batch(at, params)
        values = self._evaluator.metric_values(pts, pmat)
        return values[0] if single else values

    def closed_form(self, word: Any, **kwargs: Any) -> Any:
        """The bracket ``word`` at a configuration in exact closed form: :func:`liecontrol.closed_form` for this system.

        ``system.closed_form("[h_m,h_p]", at={...}, keep=[...])`` is
        ``liecontrol.closed_form(system, "[h_m,h_p]", at={...}, keep=[...])``.
        SymPy is imported on first use.

        Parameters
        ----------
        word : str, tuple or sequence of them
            The bracket word(s).
        **kwargs
            The keywords of :func:`liecontrol.closed_form`: ``at``, ``params``,
            ``keep``, ``simplify``, ``det``, ``verify``, ``timeout``.

        Returns
        -------
        ClosedForm
        """
        from .symbolic import closed_form

        return closed_form(self, word, **kwargs)

    def check_validity(self, at: Any, params: Mapping[str, Any] | None = None) -> None:
        """Raise :class:`ValidityError` unless every point of ``at`` satisfies the validity conditions.

        Parameters
        ----------
        at : array_like, shape (n,) or (N, n), or mapping
            The point(s), as in :meth:`evaluate`.
        params : mapping, optional
            Parameter values, as in :meth:`evaluate`.
        """
        self.evaluate_canonical(self.field_names, at, params)


def _declared_symmetry(value: Any, state_names: tuple[str, ...], name: str) -> Any:
    """The checked :class:`~liecontrol.Symmetry` of a declaration (the geometry package, imported when used)."""
    from .geometry import Symmetry
    return Symmetry.declared(value, state_names, name)


def rebuild_system(payload: Mapping[str, Any]) -> DriftlessSystem:
    """Rebuild a pickled :class:`DriftlessSystem`: call the deserialised Function on fresh SX symbols.

    Parameters
    ----------
    payload : mapping
        The payload of :meth:`DriftlessSystem.__reduce__` (formats 1 and 2).

    Returns
    -------
    DriftlessSystem

    Raises
    ------
    SystemDefinitionError
        On a payload of an unknown format.
    """
    version = payload.get("version")
    if version not in _READABLE_VERSIONS:
        raise SystemDefinitionError(
            f"cannot unpickle a DriftlessSystem of pickle format {version!r}; this liecontrol reads formats "
            f"{', '.join(map(str, _READABLE_VERSIONS))}"
        )
    state_names, param_names = tuple(payload["state_names"]), tuple(payload["param_names"])
    field_names, validity = tuple(payload["field_names"]), tuple(payload["validity"])
    with SYMBOLIC_LOCK:
        fn = ca.Function.deserialize(payload["function"])
        x = ca.vertcat(*[ca.SX.sym(nm) for nm in state_names])
        p = ca.vertcat(*[ca.SX.sym(nm) for nm in param_names]) if param_names else None
        outs = fn.call([x, ca.SX(0, 1) if p is None else p])
        m = len(field_names)
        metric = outs[m + len(validity)] if payload.get("has_metric", False) else None
        system = DriftlessSystem(
            x,
            {nm: outs[i] for i, nm in enumerate(field_names)},
            params=p,
            param_defaults=payload["param_defaults"],
            state_names=state_names,
            name=payload["name"],
            default_point=payload["default_point"],
            validity={nm: (outs[m + j], text) for j, (nm, text) in enumerate(validity)},
            description=payload["description"],
            metadata=payload["metadata"],
            metric=metric,
            symmetry=payload.get("symmetry"),  # absent from pickles written before symmetries
        )
    system.evaluator.set_structure(payload["function"], payload["digest"])
    return system
