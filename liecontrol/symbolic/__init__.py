"""The symbolic layer: SymPy views of CasADi SX expressions, exact closed forms of brackets, singular loci,
exact and certified rank decisions.

Imported on first use (``liecontrol.closed_form`` and the other symbolic names
of :mod:`liecontrol` load it lazily), so ``import liecontrol`` needs no SymPy.
One concept per module:

- ``_algorithm``: the instruction list of an SX expression, run over any
  backend; the simple numbers its floating-point constants stand for;
- ``_sympy``: translation into SymPy (:func:`to_sympy`,
  :func:`system_to_sympy`, :func:`bracket_sympy`, :class:`SympySystem`);
- ``_exact``: exact evaluation in a field of rational functions (the engine
  of closed forms and of exact rank decisions, :func:`rational_values`);
- ``_spec``: what the caller asks of a closed form, read (values, the
  keep-spec :func:`normalise_keep`, :func:`apply_parametrisation`);
- ``_parse``: :func:`parse_expression`, the restricted reader of user text
  (numbers, names, arithmetic and a whitelist of functions; never Python);
- ``_timelimit``: computations under a time budget in a child process;
- ``_closed_form``: :func:`closed_form` and :class:`ClosedForm`;
- ``_locus``: :func:`closed_form_locus` (where a closed form vanishes, roots
  certified by interval arithmetic);
- ``_interval``: all interval arithmetic (``mpmath.iv``);
- ``_certify``: the exact and certified rank decisions of
  ``rank_test(..., exact=True)``.

Floating-point constants
------------------------
CasADi stores numbers as doubles. A constant is read exactly when it is the
double of a simple number (:func:`recognise_constant`): a rational with
denominator at most ``RECOGNISE_DENOMINATOR`` (10 000) within
``RECOGNISE_ULPS`` (4) units in the last place, a decimal with at most 8
significant digits (``0.01`` → 1/100), or a rational multiple of π with
denominator at most 10 000 (``12.566370614359172`` → 4π; π is then a
generator of the field). Numbers given by the caller (values in
``at``/``params``, parameter defaults) are read by their shortest decimal
(``0.1`` → 1/10).

Other constants (e.g. the nodes and weights of a Gauss–Legendre rule) are
taken at their exact binary value and marked *inexact*; in
:func:`closed_form` a value computed from inexact ones is *snapped* when every
coefficient of its reduced form (denominator made monic) lies within
``SNAP_TOLERANCE`` (1e-13, relative) of a rational with denominator at most
``SNAP_DENOMINATOR`` (100 000), coefficients below ``SNAP_TOLERANCE`` times
the largest one counting as 0. That is how a quadrature that is exact in
exact arithmetic (the moments ``Σ w_j s_j^m`` of a Gauss rule with enough
nodes) yields exact rationals — the Purcell models integrate their drag
densities with 24 Gauss–Legendre nodes. A value that never snaps keeps Float
coefficients (:attr:`ClosedForm.exact` is False). Every closed form is
checked against the CasADi evaluation at random points
(:attr:`ClosedForm.verified`) and rejected beyond :data:`VERIFY_TOLERANCE`.

The exact rank decisions (:func:`exact_ranks`) use the same evaluator
without atoms and without snapping: every constant must be recognised as a
rational there.
"""

from .._errors import SimplificationTimeout as SimplificationTimeout
from .._errors import SymbolicError as SymbolicError
from .._errors import UnsupportedOperationError as UnsupportedOperationError
from ._algorithm import recognise_constant as recognise_constant
from ._certify import DECISIONS as DECISIONS
from ._certify import PRECISIONS as PRECISIONS
from ._certify import Decision as Decision
from ._certify import certify_minor as certify_minor
from ._certify import certify_rank as certify_rank
from ._certify import choose_rows as choose_rows
from ._certify import exact_ranks as exact_ranks
from ._closed_form import DEFAULT_TIMEOUT as DEFAULT_TIMEOUT
from ._closed_form import VERIFY_TOLERANCE as VERIFY_TOLERANCE
from ._closed_form import ClosedForm as ClosedForm
from ._closed_form import closed_form as closed_form
from ._exact import rational_values as rational_values
from ._locus import Locus as Locus
from ._locus import LocusRoot as LocusRoot
from ._locus import closed_form_locus as closed_form_locus
from ._spec import KeepItem as KeepItem
from ._spec import apply_parametrisation as apply_parametrisation
from ._spec import normalise_keep as normalise_keep
from ._spec import split_top as split_top
from ._sympy import SympySystem as SympySystem
from ._sympy import bracket_sympy as bracket_sympy
from ._sympy import system_to_sympy as system_to_sympy
from ._sympy import to_sympy as to_sympy
from ._parse import parse_expression as parse_expression

__all__ = [
    "to_sympy",
    "system_to_sympy",
    "bracket_sympy",
    "SympySystem",
    "closed_form",
    "ClosedForm",
    "closed_form_locus",
    "Locus",
    "LocusRoot",
    "SymbolicError",
    "UnsupportedOperationError",
    "SimplificationTimeout",
    "recognise_constant",
    "rational_values",
    "DEFAULT_TIMEOUT",
    "VERIFY_TOLERANCE",
    "KeepItem",
    "normalise_keep",
    "split_top",
    "apply_parametrisation",
    "parse_expression",
    "Decision",
    "exact_ranks",
    "certify_minor",
    "certify_rank",
    "choose_rows",
    "PRECISIONS",
    "DECISIONS",
]
