"""Planar chains of slender links in resistive force theory.

A chain of ``N`` straight links of lengths ``L_k`` joined at hinges. One link
is *central* (index ``c = (N − 1) // 2``, counted from the left); the state is
``(x, y, θ, α_k for k ≠ c)``: the midpoint ``(x, y)`` of the central link,
its angle ``θ`` to the wall (the ``x`` axis), and for every other link its
angle relative to its neighbour towards the centre. The controls are the
rates of the relative angles.

For ``N = 3`` this is the Purcell swimmer exactly as in "Purcell swimmer near
a wall" (Micalizio, Morandotti, Shum, Zoppello): a point of link ``i`` is

``x⁽ⁱ⁾(s) = x + σ₋⁽ⁱ⁾ (L₀/2) e⁽⁰⁾ + σ₊⁽ⁱ⁾ s e⁽ⁱ⁾``, ``s ∈ [0, L_i]`` (eq. 62),

with ``e⁽ⁱ⁾ = (cos(θ + i²α⁽ⁱ⁾), sin(θ + i²α⁽ⁱ⁾))``. Velocities are the time
derivatives of these positions, taken by automatic differentiation. The
force density on a point is ``f = [C_par E + C_perp (I − E)] v``
(``E = e ⊗ e``), the torque density about ``(x, y)`` is ``(x⁽ⁱ⁾(s) − x) × f``;
total force and torque are Gauss–Legendre sums over each link. They are
linear in the velocities: ``[F; T] = M (ẋ, ẏ, θ̇) + G α̇`` with ``M`` the grand
resistance matrix. Force- and torque-free swimming gives the fields
``h_k = [−M⁻¹ G e_k ; e_k]``; the 3×3 solve stays symbolic.

The power dissipated by the fluid, ``P = Σ_links ∫ f·v ds = q̇ᵀ D q̇`` with
``D = Σ_links ∫ Jᵀ K J ds`` (``v = J q̇``, ``f = K v``; same law, same
quadrature), is with ``q̇ = H u`` (``H = [−M⁻¹G; I]``) the quadratic form
``uᵀ Q u``, ``Q = Hᵀ D H``: the system's input metric (cost ``∫ uᵀQu dt``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import casadi as ca
import numpy as np

from liecontrol import DriftlessSystem, ParameterError
from liecontrol.checks import check_int

from .drag import DragLaw, drag_law

__all__ = ["LinkChain", "DEFAULT_NODES", "check_n_links"]

DEFAULT_NODES = 24
"""Gauss–Legendre nodes per link.

With 24 nodes the exact wall law's integrals agree with adaptive quadrature to
1e-12 relative wherever every point of the swimmer is at least ``2r`` from the
wall (measured: 5e-16 at 2r, 1e-10 at r, 4e-5 at 0.6r for a tip approaching
the wall). The log law has its pole at ``d = r/2``; closer than ``2r`` (where
the model ``r ≪ d`` is doubtful anyway) pass ``nodes=64`` (3e-12 at 0.6r).
The linearised law's integrands are cubics: 2 nodes are exact.
"""


def check_n_links(n_links: object) -> int:
    """``n_links`` as an int, or a :class:`~liecontrol.ParameterError` unless it is an integer ≥ 2."""
    return check_int(n_links, "N", 2, what="number of links", integral_float=True, error=ParameterError)


@dataclass(frozen=True)
class _Link:
    index: int  # position in the chain, 0 = leftmost
    side: int  # −1 left of the centre, 0 central, +1 right


class LinkChain:
    """The resistive-force-theory model of a planar chain of ``N`` links.

    Parameters
    ----------
    n_links : int
        Number of links, ``N ≥ 2``.
    drag : str or DragLaw
        ``'free'``, ``'wall'``, ``'wall-linearized'`` or a drag-law object.
    length_names : sequence of str, optional
        Names of the length parameters, left to right (default ``L1 … LN``).
    angle_names, field_names : sequence of str, optional
        Names of the ``N − 1`` relative angles and of their fields, in the
        order of the links left to right skipping the central one (defaults
        ``alpha_k`` and ``h_k`` with ``k`` the link number).
    lengths : sequence of float, optional
        Default link lengths (default all 1).
    param_defaults : mapping, optional
        Defaults of the drag law's parameters (e.g. ``r``, ``mu``).
    nodes : int, default :data:`DEFAULT_NODES`
        Gauss–Legendre nodes per link.
    name : str, optional
        Name of the system.
    """

    def __init__(
        self,
        n_links: int,
        drag: str | DragLaw = "free",
        *,
        length_names: Sequence[str] | None = None,
        angle_names: Sequence[str] | None = None,
        field_names: Sequence[str] | None = None,
        lengths: Sequence[float] | None = None,
        param_defaults: Mapping[str, float] | None = None,
        nodes: int = DEFAULT_NODES,
        name: str | None = None,
    ) -> None:
        n_links = check_n_links(n_links)
        nodes = check_int(nodes, "nodes", 2, what="Gauss–Legendre nodes per link", error=ParameterError)
        self.n_links = N = int(n_links)
        self.nodes = int(nodes)
        self.drag = drag_law(drag)
        self.central = c = (N - 1) // 2
        others = [k for k in range(N) if k != c]
        self.length_names = tuple(length_names or [f"L{k + 1}" for k in range(N)])
        self.angle_names = tuple(angle_names or [f"alpha_{k + 1}" for k in others])
        self.field_names = tuple(field_names or [f"h_{k + 1}" for k in others])
        for what, names, size in [
            ("length_names", self.length_names, N),
            ("angle_names", self.angle_names, N - 1),
            ("field_names", self.field_names, N - 1),
        ]:
            if len(names) != size:
                raise ParameterError(f"`{what}` must have {size} entries for {N} links, got {len(names)}")
        defaults_l = [1.0] * N if lengths is None else [float(v) for v in lengths]
        if len(defaults_l) != N:
            raise ParameterError(f"`lengths` must have {N} entries, got {len(defaults_l)}")
        for nm, v in zip(self.length_names, defaults_l):
            if not np.isfinite(v) or v <= 0:
                raise ParameterError(f"link length {nm} must be a positive number, got {v!r}")
        law_defaults = self.drag.parameters()
        for key, value in dict(param_defaults or {}).items():
            if key not in law_defaults:
                raise ParameterError(
                    f"unknown parameter {key!r} for drag law {self.drag.name!r}; it has: {', '.join(law_defaults)}"
                )
            law_defaults[key] = float(value)
        for key, value in law_defaults.items():
            if not np.isfinite(value) or value <= 0:
                raise ParameterError(f"parameter {key} must be a positive number, got {value!r}")
        self.param_defaults = {**dict(zip(self.length_names, defaults_l)), **law_defaults}
        self.name = name or f"nlink-{N}-{self.drag.name}"
        self.links = tuple(_Link(k, int(np.sign(k - c))) for k in range(N))
        self._others = others

        # symbols
        self.q = ca.SX.sym("q", 3 + N - 1)
        self.state_names = ("x", "y", "theta", *self.angle_names)
        self.length_symbols = [ca.SX.sym(nm) for nm in self.length_names]
        self.law_symbols = {nm: ca.SX.sym(nm) for nm in law_defaults}
        self.p = ca.vertcat(*self.length_symbols, *self.law_symbols.values())

    # ----------------------------------------------------------------- geometry
    @cached_property
    def _angles(self) -> list[ca.SX]:
        """Absolute angle of every link."""
        q, c, N = self.q, self.central, self.n_links
        alpha = {k: q[3 + j] for j, k in enumerate(self._others)}
        phi: list[ca.SX] = [ca.SX(0)] * N
        phi[c] = q[2]
        for k in range(c + 1, N):
            phi[k] = phi[k - 1] + alpha[k]
        for k in range(c - 1, -1, -1):
            phi[k] = phi[k + 1] + alpha[k]
        return phi

    def tangent(self, k: int) -> ca.SX:
        """Unit tangent ``e`` of link ``k`` (pointing away from the centre; left to right for the central link)."""
        phi = self._angles[k]
        return ca.vertcat(ca.cos(phi), ca.sin(phi))

    @cached_property
    def _hinges(self) -> dict[int, ca.SX]:
        """Start of every link relative to ``(x, y)``: its hinge towards the centre (the left end of the central link)."""
        c, L = self.central, self.length_symbols
        start: dict[int, ca.SX] = {c: -L[c] / 2 * self.tangent(c)}
        hinge = L[c] / 2 * self.tangent(c)
        for k in range(c + 1, self.n_links):
            start[k] = hinge
            hinge = hinge + L[k] * self.tangent(k)
        hinge = -L[c] / 2 * self.tangent(c)
        for k in range(c - 1, -1, -1):
            start[k] = hinge
            hinge = hinge - L[k] * self.tangent(k)
        return start

    def offset(self, k: int, s: ca.SX | float) -> ca.SX:
        """Position relative to ``(x, y)`` of the point at arclength ``s ∈ [0, L_k]`` of link ``k``.

        Outer links run away from the centre (``σ₊ = −1`` on the left), the
        central link from its left end.
        """
        sigma_plus = -1 if self.links[k].side < 0 else 1
        return self._hinges[k] + sigma_plus * s * self.tangent(k)

    def point(self, k: int, s: ca.SX | float) -> ca.SX:
        """Position of the point at arclength ``s`` of link ``k`` (eq. 62 for ``N = 3``)."""
        return self.q[0:2] + self.offset(k, s)

    def end_points(self) -> ca.SX:
        """Every hinge and both tips, shape ``(2, N + 1)``, left to right."""
        pts = [self.point(0, self.length_symbols[0])]
        for k in range(self.n_links):
            far = self.point(k, self.length_symbols[k])
            near = self.q[0:2] + self._hinges[k]
            pts.append(far if self.links[k].side >= 0 else near)
        return ca.horzcat(*pts)

    # --------------------------------------------------------------- mechanics
    def drag_coefficients(self, d: ca.SX) -> tuple[ca.SX, ca.SX]:
        """``(C_perp, C_par)`` of the drag law at distance ``d`` from the wall."""
        return self.drag.coefficients(d, self.q[1], self.law_symbols)

    def density_matrix(self, k: int, s: ca.SX | float) -> ca.SX:
        """The 3×n matrix ``D(s)`` with ``[f; τ](s) = D(s) q̇``: force and torque densities at a point of link ``k``."""
        rel = self.offset(k, s)
        J = ca.jacobian(self.q[0:2] + rel, self.q)  # velocity of the point: v = J q̇ (eq. 83)
        e = self.tangent(k)
        E = e @ e.T
        c_perp, c_par = self.drag_coefficients(self.q[1] + rel[1])
        K = c_par * E + c_perp * (ca.SX.eye(2) - E)
        f = K @ J
        tau = rel[0] * f[1, :] - rel[1] * f[0, :]  # torque density about (x, y)
        return ca.vertcat(f, tau)

    @cached_property
    def _link_terms(self) -> list[tuple[ca.SX, ...]]:
        """Per link: ``r₀, r₁, J₀, J₁, E, I − E`` and the moments ``P_k = ∫ C_perp s^k``, ``Q_k = ∫ C_par s^k``.

        Along a straight link the tangent ``e`` is constant and the offset
        ``r(s) = r₀ + s r₁`` and the velocity Jacobian ``J(s) = J₀ + s J₁`` are
        affine in ``s``, so every integral of the densities (forces, torques,
        dissipated power) reduces to the moments ``P_k``, ``Q_k``
        (``k = 0, 1, 2``) of the drag coefficients, taken by Gauss–Legendre
        quadrature with :attr:`nodes` nodes.
        """
        t, w = np.polynomial.legendre.leggauss(self.nodes)
        q = self.q
        out = []
        for k in range(self.n_links):
            Lk = self.length_symbols[k]
            r0 = self.offset(k, 0.0)
            r1 = self.offset(k, 1.0) - r0
            J0 = ca.jacobian(q[0:2] + r0, q)
            J1 = ca.jacobian(r1, q)
            e = self.tangent(k)
            E = e @ e.T
            P, Q = [0, 0, 0], [0, 0, 0]
            for tj, wj in zip(t, w):
                sj = Lk * (tj + 1) / 2
                c_perp, c_par = self.drag_coefficients(q[1] + r0[1] + sj * r1[1])
                for m in range(3):
                    P[m] = P[m] + (wj * Lk / 2) * c_perp * sj**m
                    Q[m] = Q[m] + (wj * Lk / 2) * c_par * sj**m
            out.append((r0, r1, J0, J1, E, ca.SX.eye(2) - E, P, Q))
        return out

    @cached_property
    def resistance(self) -> ca.SX:
        """``R = [M | G]``, shape ``(3, n)``: total force and torque ``= R q̇``.

        Integrals of the densities by the moments of :attr:`_link_terms`: this
        is the node-by-node quadrature of :meth:`density_matrix` regrouped
        (equal up to rounding, tested), with a fraction of the operations.
        """
        total = ca.SX.zeros(3, self.q.numel())
        for r0, r1, J0, J1, E, N, P, Q in self._link_terms:
            force = E @ (Q[0] * J0 + Q[1] * J1) + N @ (P[0] * J0 + P[1] * J1)
            R0 = ca.vertcat(-r0[1], r0[0]).T  # torque arm: a × b = (R a)·b, R the rotation by π/2
            R1 = ca.vertcat(-r1[1], r1[0]).T
            torque = 0
            for B, mom in ((E, Q), (N, P)):
                torque = torque + (R0 @ B @ J0) * mom[0] + (R0 @ B @ J1 + R1 @ B @ J0) * mom[1] + (R1 @ B @ J1) * mom[2]
            total += ca.vertcat(force, torque)
        return ca.cse(total)

    @cached_property
    def dissipation(self) -> ca.SX:
        """The full resistance ``D``, shape ``(n, n)``: the power dissipated by the fluid is ``q̇ᵀ D q̇``.

        ``P = Σ_links ∫ f·v ds`` with ``v = J(s) q̇`` and ``f = K(s) v``,
        ``K = C_par E + C_perp (I − E)``, so ``D = Σ_links ∫ Jᵀ K J ds``
        (symmetric, positive semi-definite), by the moments of the same drag
        law and quadrature as :attr:`resistance`. Its rows for ``(x, y, θ)``
        are :attr:`resistance` (generalised forces of the rigid motions).
        """
        total = ca.SX.zeros(self.q.numel(), self.q.numel())
        for _, _, J0, J1, E, N, P, Q in self._link_terms:
            for B, mom in ((E, Q), (N, P)):
                cross = J0.T @ B @ J1
                total += (J0.T @ B @ J0) * mom[0] + (cross + cross.T) * mom[1] + (J1.T @ B @ J1) * mom[2]
        return ca.cse(total)

    def dissipation_by_nodes(self) -> ca.SX:
        """``D`` as the plain node-by-node Gauss–Legendre sum of ``Jᵀ K J`` (a reference for tests)."""
        t, w = np.polynomial.legendre.leggauss(self.nodes)
        q = self.q
        total = ca.SX.zeros(q.numel(), q.numel())
        for k in range(self.n_links):
            Lk = self.length_symbols[k]
            e = self.tangent(k)
            E = e @ e.T
            for tj, wj in zip(t, w):
                sj = Lk * (tj + 1) / 2
                rel = self.offset(k, sj)
                J = ca.jacobian(q[0:2] + rel, q)
                c_perp, c_par = self.drag_coefficients(q[1] + rel[1])
                total += (wj * Lk / 2) * (J.T @ (c_par * E + c_perp * (ca.SX.eye(2) - E)) @ J)
        return total

    def resistance_by_nodes(self) -> ca.SX:
        """``R`` as the plain node-by-node Gauss–Legendre sum of :meth:`density_matrix` (a reference for tests)."""
        t, w = np.polynomial.legendre.leggauss(self.nodes)
        total = ca.SX.zeros(3, self.q.numel())
        for k in range(self.n_links):
            Lk = self.length_symbols[k]
            for tj, wj in zip(t, w):
                total += (wj * Lk / 2) * self.density_matrix(k, Lk * (tj + 1) / 2)
        return total

    @property
    def grand_resistance(self) -> ca.SX:
        """The grand resistance matrix ``M``, shape ``(3, 3)``."""
        return self.resistance[:, 0:3]

    @property
    def coupling(self) -> ca.SX:
        """The coupling columns ``G = [g_k]``, shape ``(3, N − 1)``."""
        return self.resistance[:, 3:]

    @cached_property
    def velocity_matrix(self) -> ca.SX:
        """``H = [−M⁻¹ G ; I]``, shape ``(n, N − 1)``: the generalised velocity ``q̇ = H u``; its columns are the fields."""
        rigid = ca.cse(-ca.solve(self.grand_resistance, self.coupling))
        return ca.vertcat(rigid, ca.SX.eye(self.n_links - 1))

    @cached_property
    def fields(self) -> dict[str, ca.SX]:
        """``h_k = [−M⁻¹ g_k ; e_k]`` by name."""
        H = self.velocity_matrix
        return {nm: H[:, j] for j, nm in enumerate(self.field_names)}

    @cached_property
    def metric(self) -> ca.SX:
        """The input metric ``Q = Hᵀ D H``, shape ``(N − 1, N − 1)``: the dissipated power is ``uᵀ Q u``.

        With the body velocities solved from zero net force and torque
        (:attr:`velocity_matrix`), the power ``q̇ᵀ D q̇`` of :attr:`dissipation`
        is a quadratic form in the shape velocities. Built exactly symmetric
        (``Q[j, i]`` is the expression of ``Q[i, j]``).
        """
        H = self.velocity_matrix
        full = ca.cse(H.T @ self.dissipation @ H)
        m = self.n_links - 1
        out = ca.SX.zeros(m, m)
        for i in range(m):
            for j in range(i, m):
                out[i, j] = out[j, i] = (full[i, j] + full[j, i]) / 2
        return out

    def validity(self) -> dict[str, tuple[ca.SX, str]]:
        """Validity conditions: positive lengths, the drag law's conditions, a regular resistance matrix."""
        ends = self.end_points()[1, :].T
        M = self.grand_resistance
        det = ca.det(M)
        conditions: dict[str, tuple[ca.SX, str]] = {
            "positive_lengths": (ca.vertcat(*self.length_symbols), "link lengths are positive"),
        }
        conditions.update(self.drag.validity(ends, self.q[1], self.law_symbols))
        conditions["regular_resistance"] = (
            det / (M[0, 0] * M[1, 1] * M[2, 2]) - 1e-12,
            "the grand resistance matrix is regular (det M / (M11 M22 M33) > 1e-12)",
        )
        return conditions

    def draw(self, ax, state, params: Mapping[str, float] | None = None, **style) -> None:
        """Draw the links of the chain at ``state`` on a matplotlib axes (and the wall, for wall laws)."""
        values = dict(self.param_defaults)
        values.update(params or {})
        fn = self._ends_function()
        ends = np.asarray(fn(np.asarray(state, float), [values[str(nm)] for nm in self.p_names]))
        style = {"marker": "o", "ms": 3, "lw": 2, **style}
        ax.plot(ends[0], ends[1], **style)

    @cached_property
    def p_names(self) -> tuple[str, ...]:
        """Names of the parameters, in the order of :attr:`p`."""
        return tuple(self.p[i].name() for i in range(self.p.numel()))

    def _ends_function(self) -> ca.Function:
        if not hasattr(self, "_ends_fn"):
            self._ends_fn = ca.Function("ends", [self.q, self.p], [self.end_points()])
        return self._ends_fn

    def system(
        self,
        *,
        description: str | None = None,
        default_point: Mapping[str, float] | None = None,
        metadata: Mapping[str, Any] | None = None,
    ) -> DriftlessSystem:
        """The driftless system ``q' = Σ_k h_k u_k``.

        Its input metric is the dissipated power, :attr:`metric`. Its
        metadata: ``plane = ("x", "y", "theta")``, ``draw`` (the links),
        ``wall = 0.0`` for the wall laws, ``links = N``, and the entries of
        ``metadata``.
        """
        return DriftlessSystem(
            self.q,
            self.fields,
            params=self.p,
            param_defaults=self.param_defaults,
            state_names=self.state_names,
            name=self.name,
            default_point={"y": 2.0} if default_point is None else default_point,
            validity=self.validity(),
            description=description,
            metric=self.metric,
            metadata={
                "plane": ("x", "y", "theta"),
                "draw": self.draw,
                "links": self.n_links,
                **({"wall": 0.0} if self.drag.name != "free" else {}),
                **dict(metadata or {}),
            },
        )
