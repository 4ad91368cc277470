"""Argument checks for plugin authors: the checks the library itself applies at its boundary.

A system builder in a plugin package validates its options with these, so
that its messages read like the library's (``"`N` (number of links) must be
an integer >= 2, got 1"``) and raise the library's exception classes::

    from liecontrol import ParameterError
    from liecontrol.checks import check_int

    def build(*, N: int = 3):
        N = check_int(N, "N", 2, what="number of links", integral_float=True, error=ParameterError)
"""

from ._checks import check_bool as check_bool
from ._checks import check_instance as check_instance
from ._checks import check_int as check_int
from ._checks import check_positive as check_positive
from ._checks import check_system as check_system
from ._checks import positive_int as positive_int
from ._checks import unit_interval as unit_interval

__all__ = [
    "check_bool",
    "check_instance",
    "check_int",
    "check_positive",
    "check_system",
    "positive_int",
    "unit_interval",
]
