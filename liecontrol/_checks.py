"""Argument checks at the public boundary: one set, used everywhere.

Each check returns the normalised value or raises
:class:`~liecontrol.InvalidInputError` (or the subclass given) with a message
that names the argument and says what is expected, e.g. "`depth` must be an
integer >= 1, got 0". Public functions call these first and then work on
checked values only.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

from ._errors import InvalidInputError
from ._system import DriftlessSystem

__all__ = [
    "check_bool",
    "check_instance",
    "check_int",
    "check_positive",
    "check_system",
    "positive_int",
    "unit_interval",
]


def check_instance(value: Any, cls: type | tuple[type, ...], name: str, hint: str = "", error: type = InvalidInputError) -> Any:
    """``value`` unchanged if it is an instance of ``cls``; else ``error`` naming ``name`` (and ``hint``).

    Parameters
    ----------
    value : object
        The argument.
    cls : type or tuple of type
        The accepted classes.
    name : str
        Its name in the message (``"`stroke` must be a Stroke, got list"``).
    hint : str
        Added after the class name (e.g. ``" (from rank_test)"``).
    error : type
        The exception class.

    Returns
    -------
    object
        ``value``.
    """
    if not isinstance(value, cls):
        wanted = cls.__name__ if isinstance(cls, type) else " or ".join(c.__name__ for c in cls)
        raise error(f"`{name}` must be a {wanted}{hint}, got {type(value).__name__}")
    return value


def check_system(value: Any, name: str = "system", error: type = InvalidInputError) -> DriftlessSystem:
    """``value`` unchanged if it is a :class:`~liecontrol.DriftlessSystem`; else an error naming ``name``.

    Parameters
    ----------
    value : object
        The argument.
    name : str
        Its name in the message.
    error : type
        The exception class.

    Returns
    -------
    DriftlessSystem
    """
    return check_instance(value, DriftlessSystem, name, error=error)


def check_int(
    value: Any,
    name: str,
    minimum: int | None = None,
    maximum: int | None = None,
    *,
    what: str = "",
    integral_float: bool = False,
    error: type = InvalidInputError,
) -> int:
    """``value`` as an ``int`` within ``[minimum, maximum]`` where given; bools refused.

    Parameters
    ----------
    value : object
        The argument.
    name : str
        Its name in the message (``"`depth` must be an integer >= 1, got 0"``).
    minimum, maximum : int, optional
        Bounds (inclusive).
    what : str
        What it is, added to the name in the message (``"`N` (number of links) must be ..."``).
    integral_float : bool
        Accept floats with an integral value (``4.0``), as numbers parsed from text are.
    error : type
        The exception class (an :class:`InvalidInputError` subclass, e.g. ``ParameterError``).

    Returns
    -------
    int
    """
    if type(value) is int and (minimum is None or value >= minimum) and (maximum is None or value <= maximum):
        return value  # the common case, without building the message
    label = f"`{name}`" + (f" ({what})" if what else "")
    ok_type = isinstance(value, numbers.Integral) or (integral_float and isinstance(value, numbers.Real))
    if isinstance(value, bool) or not ok_type:
        raise error(f"{label} must be an integer{_range(minimum, maximum)}, got {value!r}")
    if not isinstance(value, numbers.Integral) and not (math.isfinite(value) and int(value) == value):
        raise error(f"{label} must be an integer{_range(minimum, maximum)}, got {value!r}")
    v = int(value)
    if (minimum is not None and v < minimum) or (maximum is not None and v > maximum):
        raise error(f"{label} must be an integer{_range(minimum, maximum)}, got {value!r}")
    return v


def positive_int(value: Any, name: str) -> int:
    """``value`` as an int ≥ 1 (bools refused).

    Parameters
    ----------
    value : object
        The argument.
    name : str
        Its name in the message.

    Returns
    -------
    int
    """
    return check_int(value, name, minimum=1)


def check_positive(
    value: Any,
    name: str,
    *,
    what: str = "",
    allow_zero: bool = False,
    error: type = InvalidInputError,
) -> float:
    """``value`` as a finite float > 0 (or ≥ 0 with ``allow_zero``); bools refused.

    Parameters
    ----------
    value : object
        The argument.
    name : str
        Its name in the message.
    what : str
        What it is, added to the name in the message (``"`r` (sphere radius) must be ..."``).
    allow_zero : bool
        Accept 0.
    error : type
        The exception class (an :class:`InvalidInputError` subclass).

    Returns
    -------
    float
    """
    label = f"`{name}`" + (f" ({what})" if what else "")
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{label} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise error(f"{label} must be finite and {'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return v


def check_bool(value: Any, name: str) -> bool:
    """``value`` if it is a bool (``numpy.bool_`` accepted); else an error naming ``name``.

    Parameters
    ----------
    value : object
        The argument.
    name : str
        Its name in the message.

    Returns
    -------
    bool
    """
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return bool(value)
    raise InvalidInputError(f"`{name}` must be True or False, got {value!r}")


def unit_interval(value: Any, name: str, hint: str = "") -> float:
    """``value`` as a float in the open interval (0, 1), e.g. a relative tolerance.

    Parameters
    ----------
    value : object
        The argument.
    name : str
        Its name in the message.
    hint : str
        Added to the range in the message (e.g. ``" (a relative tolerance, e.g. 1e-8)"``).

    Returns
    -------
    float
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"`{name}` must be a number in (0, 1), got {value!r}") from None
    if not (0.0 < v < 1.0):
        raise InvalidInputError(f"`{name}` must be in (0, 1){hint}, got {value!r}")
    return v


def _range(minimum: int | None, maximum: int | None) -> str:
    if minimum is not None and maximum is not None:
        return f" in [{minimum}, {maximum}]"
    if minimum is not None:
        return f" >= {minimum}"
    if maximum is not None:
        return f" <= {maximum}"
    return ""
