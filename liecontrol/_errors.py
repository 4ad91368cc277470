"""Every public exception of liecontrol, in one place.

The hierarchy, and what the command line does with each:

- :class:`LieControlError` — base of all of them.

  - :class:`InvalidInputError` (also a :class:`ValueError`) — the caller can fix
    it by changing the input; the message names the argument and the fix. The
    command line exits with status 2.

    - :class:`SystemDefinitionError`, :class:`WordError`, :class:`ParameterError`,
      :class:`UnknownSystemError`, :class:`UnknownPaperError` (also :class:`LookupError`),
      :class:`ValidityError` (a state outside the model's validity),
      :class:`BudgetError` (the estimated work is above a documented budget; the message names the
      estimate and the option that raises the budget).
    - :class:`SymbolicError` — a symbolic computation cannot be done as asked;
      :class:`UnsupportedOperationError` — an operation without an exact counterpart.
    - :class:`OptionalDependencyError` (also an :class:`ImportError`) — an optional
      package is missing; the message names the extra to install (or another
      output that needs none).

  - :class:`SimplificationTimeout` (also a :class:`TimeoutError`) — a symbolic
    computation ran out of its time budget (raise ``timeout``). Exit status 2.
  - :class:`SimulationError`, :class:`SteeringError` (also :class:`RuntimeError`) —
    a computation failed. Exit status 3.
  - :class:`ConvergenceError` (also :class:`RuntimeError`) — a result missed its
    tolerance and the caller asked for an error (``strict=True``) instead of the
    :class:`ConvergenceWarning`, or the result cannot be used (a closed form that
    failed its numeric check). Exit status 3.

- :class:`ConvergenceWarning` (a :class:`UserWarning`) — a result missed its tolerance;
  the result is returned all the same and says so (``converged=False``). Turn it into
  an error with ``strict=True`` where offered, or ``warnings.simplefilter("error",
  ConvergenceWarning)``.

Any other exception is a bug (exit status 1).

Modules raise these classes only; none defines an exception of its own
except private, internal signals that never leave their module.
"""

from __future__ import annotations

__all__ = [
    "LieControlError",
    "InvalidInputError",
    "SystemDefinitionError",
    "WordError",
    "ParameterError",
    "UnknownSystemError",
    "UnknownPaperError",
    "ValidityError",
    "SymbolicError",
    "UnsupportedOperationError",
    "OptionalDependencyError",
    "SimplificationTimeout",
    "SimulationError",
    "SteeringError",
    "ConvergenceError",
    "ConvergenceWarning",
    "BudgetError",
]

import warnings


class LieControlError(Exception):
    """Base class of all errors raised by liecontrol."""


class InvalidInputError(LieControlError, ValueError):
    """An argument has the wrong type, shape or value; the message says which and how to fix it."""


class SystemDefinitionError(InvalidInputError):
    """A :class:`~liecontrol.DriftlessSystem` was constructed from inconsistent pieces."""


class WordError(InvalidInputError):
    """A bracket word is malformed or names a field the system does not have."""


class ParameterError(InvalidInputError):
    """A model parameter is unknown, has a non-finite value, or fails a condition on the parameters."""


class UnknownSystemError(InvalidInputError, LookupError):
    """No registered system has the requested name."""


class UnknownPaperError(InvalidInputError, LookupError):
    """No registered paper reproduction has the requested name (or none, or several when no name is given)."""


class ValidityError(InvalidInputError):
    """A state lies outside the region where the model is valid (a declared validity condition fails)."""


class SymbolicError(InvalidInputError):
    """A symbolic computation cannot be done as asked; the message says why and what to change."""


class UnsupportedOperationError(SymbolicError):
    """The CasADi expression contains an operation that has no SymPy or exact counterpart."""


class OptionalDependencyError(InvalidInputError, ImportError):
    """An optional package needed for the requested output is not installed.

    Parameters
    ----------
    message : str
        What needed the package and what else the caller can do.
    extra : str, optional
        The extra of the ``liecontrol`` distribution that installs it (``"plots"``,
        ``"xarray"``, ``"dask"``, ``"docs"``); named in the message as
        ``pip install 'liecontrol[extra]'`` when the message does not name it already.
    """

    def __init__(self, message: str, extra: str | None = None) -> None:
        self.extra = extra
        if extra is not None and f"liecontrol[{extra}]" not in message:
            message = f"{message} (pip install 'liecontrol[{extra}]')"
        super().__init__(message)


class BudgetError(InvalidInputError):
    """The estimated work (words, instructions, bytes, points, steps) is above a documented budget.

    Parameters
    ----------
    message : str
        What was asked and why it is too much; should name the option that raises the budget.
    estimate : float, optional
        The estimated amount of work, in the budget's unit.
    budget : float, optional
        The budget it exceeds.
    """

    def __init__(self, message: str, estimate: float | None = None, budget: float | None = None) -> None:
        self.estimate = estimate
        self.budget = budget
        super().__init__(message)


class SimplificationTimeout(LieControlError, TimeoutError):
    """A closed form could not be computed and simplified within the time budget (``timeout``)."""


class SimulationError(LieControlError, RuntimeError):
    """The integrator failed or produced non-finite states."""


class SteeringError(LieControlError, RuntimeError):
    """Steering cannot make progress (singular point, validity boundary, no convergence)."""




class ConvergenceError(LieControlError, RuntimeError):
    """A result missed its tolerance: the caller asked for an error (``strict=True``), or the result cannot
    be used (a closed form that failed its numeric check).

    Parameters
    ----------
    message : str
        What missed which tolerance, by how much.
    result : object, optional
        The result that missed it (:attr:`result`), for inspection.
    """

    def __init__(self, message: str, result: object = None) -> None:
        self.result = result
        super().__init__(message)


class ConvergenceWarning(UserWarning):
    """A result missed its tolerance; it is returned all the same, marked ``converged=False``."""


def not_converged(message: str, *, strict: bool = False, stacklevel: int = 3) -> None:
    """Say loudly that a result missed its tolerance: a :class:`ConvergenceWarning`, or with ``strict`` a
    :class:`ConvergenceError`.

    Parameters
    ----------
    message : str
        What missed which tolerance, by how much, and what may help.
    strict : bool, default False
        Raise :class:`ConvergenceError` instead of warning.
    stacklevel : int, default 3
        Passed to :func:`warnings.warn` (3: the caller of the function that calls this).
    """
    if strict:
        raise ConvergenceError(message)
    warnings.warn(message, ConvergenceWarning, stacklevel=stacklevel)
