"""The drag-law interface of resistive force theory.

A drag law gives the two resistive coefficients of a slender filament at a
point, ``C_perp`` (motion normal to the filament) and ``C_par`` (motion along
it), as CasADi SX expressions; the force density on the filament is
``f = [C_par E + C_perp (I − E)] v`` with ``E = e ⊗ e`` the projector on the
tangent ``e`` and ``v`` the velocity of the point.

Contract of a subclass (each a small frozen object, final):

1. :attr:`name` is the registry name, :meth:`parameters` the names and
   defaults of the model parameters it uses (kept symbolic by the builders).
2. :meth:`coefficients` returns ``(C_perp, C_par)`` at a point at distance
   ``d`` from the wall, knowing the distance ``y`` of the swimmer's reference
   point (used by laws linearised about it); both expressions may depend on
   ``d``, ``y`` and the parameters only.
3. :meth:`validity` returns named SX conditions (every entry must stay > 0)
   on the distances ``ends`` of the link end points from the wall, outside
   of which the law is not valid (e.g. a point within ``r/2`` of the wall).
   Since every law here is a function of ``d`` and ``d`` is affine along a
   straight link, conditions on the end points hold along whole links.
4. A parameter named ``r`` is the thickness (diameter) of the links: the
   chain's geometric conditions (links apart, no folding) and its
   slenderness check use it. A law without one (free space) gets the
   chain's constant thickness instead (``swimmers.chain.DEFAULT_THICKNESS``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping

import casadi as ca

__all__ = ["DragLaw"]


class DragLaw(ABC):
    """Base class of drag laws (see the module docstring for the contract)."""

    name: str = ""

    @abstractmethod
    def parameters(self) -> dict[str, float]:
        """Names and default values of the model parameters the law uses."""

    @abstractmethod
    def coefficients(self, d: ca.SX, y: ca.SX, p: Mapping[str, ca.SX]) -> tuple[ca.SX, ca.SX]:
        """``(C_perp, C_par)`` at distance ``d`` from the wall (reference point at distance ``y``).

        Parameters
        ----------
        d : casadi.SX
            Distance of the point of the filament from the wall (scalar or column).
        y : casadi.SX
            Distance of the swimmer's reference point from the wall (for laws linearised about it).
        p : mapping of str to casadi.SX
            The model parameters by name (the symbols of :meth:`parameters`).

        Returns
        -------
        (casadi.SX, casadi.SX)
            The normal and tangential coefficients, shaped like ``d``.
        """

    def validity(self, ends: ca.SX, y: ca.SX, p: Mapping[str, ca.SX]) -> dict[str, tuple[ca.SX, str]]:
        """Named validity conditions on the end-point distances ``ends`` (column); default none.

        Parameters
        ----------
        ends : casadi.SX, shape (m, 1)
            Distances of the link end points from the wall.
        y : casadi.SX
            Distance of the swimmer's reference point from the wall.
        p : mapping of str to casadi.SX
            The model parameters by name.

        Returns
        -------
        dict of str to (casadi.SX, str)
            Condition name -> (expression whose every entry must be > 0, description).
        """
        return {}

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"
