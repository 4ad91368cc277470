"""The input metric of the RFT swimmers: the power dissipated by the fluid, against independent references.

In resistive force theory (Gray & Hancock, J. Exp. Biol. 32, 1955; Lighthill,
*Mathematical Biofluiddynamics*, SIAM 1975, and SIAM Rev. 18, 1976) the force
density on a slender filament is ``f = [C_par E + C_perp (I − E)] v``; the
power the body spends against the fluid is ``P = Σ_links ∫ f·v ds``, which is
≥ 0 with equality only at rest, since ``C_perp, C_par > 0``. With the body
velocities of force- and torque-free swimming, ``P = uᵀ Q u`` in the shape
rates ``u``: the metric of the swimmer's sub-Riemannian structure (Shapere &
Wilczek, J. Fluid Mech. 198, 1989; Avron, Gat & Kenneth, PRL 93, 2004).

References used here, none of which shares code with ``swimmers``' assembly
of ``Q``:

- the force densities as printed in "Purcell swimmer near a wall"
  (Micalizio, Morandotti, Shum, Zoppello; ``/work/shared/000_6124e9cded283cb5.txt``):
  eq. (forcedensity) in its expanded form (``tests/swimmers/reference.py``),
  the drag laws of eq. (coefficients) (Katz, Blake & Paveri-Fontana, J. Fluid
  Mech. 72, 1975) and eq. (136), and the point velocity of eq. (83) written
  here in NumPy; the power is the 48-node Gauss–Legendre sum of ``f·v``;
- for chains of ``N`` links, the geometry of the chain written again in NumPy
  and the velocities of the quadrature nodes by complex-step differentiation
  (Squire & Trapp, SIAM Rev. 40, 1998);
- the body velocities from the fields of the system (or, for the energy of a
  stroke, from the reference fields of ``swimmers/paper/reference.py``), the
  energy ``∫ P dt`` by SciPy's DOP853 on the reference model;
- for the three-sphere swimmer, ``Σ F_i v_i`` from a NumPy solve of the
  Stokes–Oseen mobility problem in physical units.
"""

from __future__ import annotations

import pickle

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import liecontrol as lc
from swimmers.chain import LinkChain
from swimmers.paper.reference import ref_fields
from swimmers.purcell import nlink, purcell
from tests.swimmers import reference as ref

LAWS = ("wall", "wall-linearized", "free")
SYSTEMS = ("purcell-wall", "purcell-wall-linearized", "purcell-free", "nlink-free", "nlink-wall")
R_, MU = 0.01, 1.0
GL_T, GL_W = np.polynomial.legendre.leggauss(48)
SIGMA_M = {-1: -1, 0: -1, 1: 1}  # σ₋ of eq. (62)
SIGMA_P = {-1: -1, 0: 1, 1: 1}  # σ₊


def _n(phi):
    return np.array([-np.sin(phi), np.cos(phi)])


def printed_power(law: str, q: np.ndarray, qdot: np.ndarray, lengths=(1.0, 1.0, 1.0), ratio=0.5) -> float:
    """``Σ_links Σ_nodes w f·v``: ``f`` from eq. (forcedensity) (``reference.densities``), ``v`` from eq. (83)."""
    L = dict(zip((-1, 0, 1), lengths))
    th = q[2]
    alpha_dot = {-1: qdot[3], 0: 0.0, 1: qdot[4]}
    alpha = {-1: q[3], 0: 0.0, 1: q[4]}
    total = 0.0
    for i in (-1, 0, 1):
        for t, w in zip(GL_T, GL_W):
            s = L[i] * (t + 1) / 2
            f = ref.densities(law, i, s, q, L, R_, MU, ratio)[0:2] @ qdot
            v = (qdot[0:2] + SIGMA_M[i] * L[0] / 2 * qdot[2] * _n(th)
                 + SIGMA_P[i] * s * (qdot[2] + i * i * alpha_dot[i]) * _n(th + i * i * alpha[i]))
            total += w * L[i] / 2 * (f @ v)
    return total


def chain_nodes(q, lengths):
    """Positions ``(N, K, 2)`` and unit tangents ``(N, 2)`` of the Gauss–Legendre nodes of a chain (complex-safe).

    State ``(x, y, θ, α_k for k ≠ c)``, central link ``c = (N − 1) // 2`` with midpoint ``(x, y)`` and angle θ,
    every other link at angle ``α_k`` to its neighbour towards the centre.
    """
    N = len(lengths)
    c = (N - 1) // 2
    others = [k for k in range(N) if k != c]
    alpha = dict(zip(others, q[3:]))
    phi = [None] * N
    phi[c] = q[2]
    for k in range(c + 1, N):
        phi[k] = phi[k - 1] + alpha[k]
    for k in range(c - 1, -1, -1):
        phi[k] = phi[k + 1] + alpha[k]
    e = [np.array([np.cos(p), np.sin(p)]) for p in phi]
    mid = np.array([q[0], q[1]])
    start = {c: mid - lengths[c] / 2 * e[c]}
    direction = {c: e[c]}
    hinge = mid + lengths[c] / 2 * e[c]
    for k in range(c + 1, N):
        start[k], direction[k] = hinge, e[k]
        hinge = hinge + lengths[k] * e[k]
    hinge = mid - lengths[c] / 2 * e[c]
    for k in range(c - 1, -1, -1):
        start[k], direction[k] = hinge, -e[k]
        hinge = hinge - lengths[k] * e[k]
    pos = np.stack([start[k][None, :] + (lengths[k] * (GL_T[:, None] + 1) / 2) * direction[k][None, :]
                    for k in range(N)])
    return pos, np.stack(e)


def chain_power(law: str, q, qdot, lengths, ratio=0.5) -> float:
    """``Σ_links Σ_nodes w f·v`` for a chain: velocities by complex step of :func:`chain_nodes`, ``f = K v``."""
    h = 1e-30
    pos, e = chain_nodes(np.asarray(q, float), lengths)
    vel = chain_nodes(np.asarray(q, complex) + 1j * h * np.asarray(qdot, float), lengths)[0].imag / h
    total = 0.0
    for k in range(len(lengths)):
        d = pos[k, :, 1]
        if law == "free":
            c_perp = np.full_like(d, 4 * np.pi * MU)
            c_par = ratio * c_perp
        elif law == "wall":
            c_perp = 4 * np.pi * MU / np.log(2 * d / R_)
            c_par = c_perp / 2
        else:
            raise ValueError(law)
        v = vel[k]
        vt = v @ e[k]
        f = c_par[:, None] * vt[:, None] * e[k][None, :] + c_perp[:, None] * (v - vt[:, None] * e[k][None, :])
        total += np.sum(GL_W * lengths[k] / 2 * np.einsum("ij,ij->i", f, v))
    return total


def _stroke_samples(system, x0, amplitude=0.4, dense=8):
    """States, controls and times along the simulated commutator stroke of ``[h_m,h_p]`` (or of the first two fields)."""
    a, b = system.field_names[:2]
    stroke = lc.commutator_stroke(system, f"[{a},{b}]", amplitude)
    sim = lc.simulate(system, stroke, x0, dense=dense)
    states, controls, times = [], [], []
    for k in range(stroke.n_segments):
        idx = slice(k * dense, k * dense + dense + 1)
        states.append(sim.trajectory[idx])
        times.append(sim.times[idx])
        u = stroke.control_at(0.5 * (sim.times[k * dense] + sim.times[k * dense + dense]))  # constant on the segment
        controls.append(np.repeat(u[None, :], dense + 1, axis=0))
    return stroke, sim, states, controls, times


# --------------------------------------------------------------- registration


@pytest.mark.parametrize("name", SYSTEMS)
def test_every_chain_system_declares_a_metric(name):
    system = lc.load_system(name)
    m = system.n_inputs
    assert system.metric is not None and system.metric.shape == (m, m)
    Q = system.metric_at()
    np.testing.assert_array_equal(Q, Q.T)
    assert np.linalg.eigvalsh(Q)[0] > 0


# --------------------------------------------------------- independent power


@pytest.mark.parametrize("law", LAWS)
def test_power_along_a_stroke_equals_the_printed_densities(law):
    """``uᵀQu`` at the states of a simulated ``[h_m,h_p]`` stroke equals ``Σ f·v`` of the printed densities."""
    system = purcell(law)
    x0 = {"y": 1.5, "theta": 0.3, "alpha_m": 0.2, "alpha_p": -0.4}
    _, _, states, controls, _ = _stroke_samples(system, x0)
    worst = 0.0
    for X, U in zip(states, controls):
        for q, u in zip(X[::2], U[::2]):
            qdot = system.evaluate(["h_m", "h_p"], q).T @ u  # body velocity from the fields
            power = u @ system.metric_at(q) @ u
            expected = printed_power(law, q, qdot)
            assert expected > 0
            worst = max(worst, abs(power - expected) / expected)
    assert worst <= 1e-10, worst


@pytest.mark.parametrize("law", ("free", "wall"))
@pytest.mark.parametrize("N", (2, 4, 5))
def test_chain_power_equals_the_numpy_chain(law, N):
    """``uᵀQu`` of an ``N``-link chain equals ``Σ f·v`` over the nodes of an independent NumPy chain."""
    system = nlink(N, law)
    lengths = [system.param_defaults[f"L{k + 1}"] for k in range(N)]
    rng = np.random.default_rng(N)
    worst = 0.0
    for _ in range(6):
        q = np.concatenate([[rng.uniform(-1, 1), rng.uniform(2.5, 4.0), rng.uniform(-0.4, 0.4)],
                            rng.uniform(-0.5, 0.5, N - 1)])
        u = rng.standard_normal(N - 1)
        qdot = system.evaluate(list(system.field_names), q).T @ u
        power = u @ system.metric_at(q) @ u
        expected = chain_power(law, q, qdot, lengths)
        worst = max(worst, abs(power - expected) / expected)
    assert worst <= 1e-10, worst


def test_energy_of_a_stroke():
    """``∫ uᵀQu dt`` along the simulated stroke (Simpson on the dense path) equals the energy of the reference.

    The reference integrates ``q' = H_ref(q) u``, ``E' = Σ f·v`` with SciPy (DOP853), fields from
    ``swimmers/paper/reference.py`` (printed densities, 48-node Gauss–Legendre), the power from eq. (83)
    and eq. (forcedensity): nothing of liecontrol or of the swimmer's CasADi model.
    """
    system = purcell("wall")
    x0 = system.point({"y": 1.5, "theta": 0.3, "alpha_m": 0.2, "alpha_p": -0.4})
    _, sim, states, controls, times = _stroke_samples(system, x0, amplitude=0.5, dense=64)
    energy = 0.0
    for X, U, T in zip(states, controls, times):
        P = np.einsum("ti,tij,tj->t", U, system.metric_at(X), U)
        h = T[1] - T[0]
        energy += h / 3 * (P[0] + P[-1] + 4 * P[1:-1:2].sum() + 2 * P[2:-1:2].sum())

    def rhs(t, z, u):
        q = z[:5]
        qdot = ref_fields("wall", q, (1.0, 1.0, 1.0)).T @ u
        return np.concatenate([qdot, [printed_power("wall", q, qdot)]])

    z = np.concatenate([x0, [0.0]])
    for U in controls:
        z = solve_ivp(rhs, (0, 1), z, args=(U[0],), method="DOP853", rtol=1e-12, atol=1e-13).y[:, -1]
    np.testing.assert_allclose(z[:5], sim.trajectory[-1], rtol=0, atol=1e-9)
    assert energy > 0
    assert abs(energy - z[5]) / z[5] <= 1e-10, (energy, z[5])  # measured 1.2e-11


# ------------------------------------------------------------------- physics


@pytest.mark.parametrize("name", SYSTEMS)
def test_power_is_positive_except_at_rest(name):
    """``P ≥ 0``, and ``P = 0`` only for ``u = 0``: ``Q`` is positive definite at every valid state."""
    system = lc.load_system(name)
    n, m = system.dimension, system.n_inputs
    rng = np.random.default_rng(7)
    pts = np.column_stack([rng.uniform(-1, 1, 40), rng.uniform(2.5, 4.0, 40), rng.uniform(-0.5, 0.5, 40),
                           rng.uniform(-0.6, 0.6, (40, n - 3))])
    Q = system.metric_at(pts)
    assert np.all(np.linalg.eigvalsh(Q)[:, 0] > 0)
    u = rng.standard_normal((40, m))
    assert np.all(np.einsum("ti,tij,tj->t", u, Q, u) > 0)
    np.testing.assert_array_equal(Q @ np.zeros(m), np.zeros((40, m)))


@pytest.mark.parametrize("name", ("purcell-free", "nlink-free"))
def test_free_space_metric_depends_on_the_shape_only(name):
    """In unbounded fluid the dissipation is invariant under rigid motions: ``Q`` does not depend on ``(x, y, θ)``."""
    system = lc.load_system(name)
    rng = np.random.default_rng(8)
    m = system.n_inputs
    shape = rng.uniform(-0.7, 0.7, m)
    pts = np.column_stack([rng.uniform(-10, 10, 12), rng.uniform(-10, 10, 12), rng.uniform(-np.pi, np.pi, 12),
                           np.repeat(shape[None, :], 12, axis=0)])
    Q = system.metric_at(pts)
    np.testing.assert_allclose(Q, np.repeat(Q[:1], 12, axis=0), rtol=1e-12, atol=1e-14 * np.abs(Q).max())
    other = system.metric_at(np.concatenate([pts[0, :3], shape + 0.2]))
    assert np.abs(other - Q[0]).max() > 1e-3 * np.abs(Q[0]).max()


@pytest.mark.parametrize("wall, free", [("purcell-wall", "purcell-free"), ("purcell-wall-linearized", "purcell-free"),
                                        ("nlink-wall", "nlink-free")])
def test_wall_metric_tends_to_the_free_one(wall, free):
    """Far from the wall ``C_perp = 4πμ/log(2d/r)``: ``Q_wall · log(2y/r)/(4πμ) → Q_free/(4πμ)`` as ``y → ∞``.

    The relative difference is ``O(L/(y log(2y/r)))`` (the heights of the points differ from ``y`` by ``O(L)``).
    """
    sw, sf = lc.load_system(wall), lc.load_system(free)
    shape = np.linspace(-0.5, 0.6, sw.n_inputs)
    errors = []
    for y in (1e2, 1e4, 1e6):
        q = np.concatenate([[0.3, y, 0.4], shape])
        ratio = sw.metric_at(q) * np.log(2 * y / R_)
        errors.append(np.abs(ratio - sf.metric_at(q)).max() / np.abs(sf.metric_at(q)).max())
        assert errors[-1] <= 10 / (y * np.log(2 * y / R_)), (y, errors[-1])
    assert errors[0] > errors[1] > errors[2]


def test_viscosity_scales_the_power_not_the_motion():
    """``Q ∝ μ`` (every coefficient is), while the fields do not depend on ``μ`` (the scale cancels in ``M⁻¹G``)."""
    system = purcell("wall")
    q = system.point({"y": 1.5, "theta": 0.3, "alpha_m": 0.2})
    np.testing.assert_allclose(system.metric_at(q, {"mu": 3.0}), 3 * system.metric_at(q), rtol=1e-13)
    np.testing.assert_allclose(system.evaluate("h_m", q, {"mu": 3.0}), system.evaluate("h_m", q), rtol=1e-13)


# -------------------------------------------------------------- the assembly


@pytest.mark.parametrize("law", LAWS)
def test_dissipation_moments_equal_the_node_sum_and_the_resistance(law):
    """``D`` by moments equals the node-by-node sum of ``Jᵀ K J``; its rows for ``(x, y, θ)`` are ``R``;
    ``D`` is symmetric and ``R H = 0`` (force- and torque-free)."""
    chain = LinkChain(4, law)
    fn = ca.Function("d", [chain.q, chain.p],
                     [chain.dissipation, chain.dissipation_by_nodes(), chain.resistance, chain.velocity_matrix])
    q = np.array([0.2, 1.7, 0.3, 0.4, -0.5, 0.6])
    D, Dn, R, H = (np.asarray(v) for v in fn(q, [chain.param_defaults[nm] for nm in chain.p_names]))
    scale = np.abs(D).max()
    np.testing.assert_allclose(D, Dn, rtol=0, atol=1e-14 * scale)
    np.testing.assert_allclose(D[:3], R, rtol=0, atol=1e-14 * scale)
    np.testing.assert_allclose(D, D.T, rtol=0, atol=1e-15 * scale)
    np.testing.assert_allclose(R @ H, 0, atol=1e-13 * scale)


@pytest.mark.parametrize("name", ("purcell-wall", "nlink-wall"))
def test_pickle_and_copies_keep_the_metric(name):
    system = lc.load_system(name)
    rng = np.random.default_rng(9)
    n = system.dimension
    pts = np.column_stack([rng.uniform(-1, 1, 5), rng.uniform(1.5, 3.0, 5), rng.uniform(-0.3, 0.3, 5),
                           rng.uniform(-0.5, 0.5, (5, n - 3))])
    back = pickle.loads(pickle.dumps(system))
    np.testing.assert_allclose(back.metric_at(pts), system.metric_at(pts), rtol=1e-14, atol=0)
    longer = system.with_param_defaults(**{system.param_names[0]: 1.5})
    np.testing.assert_allclose(longer.metric_at(pts), system.metric_at(pts, {system.param_names[0]: 1.5}), rtol=1e-15)
    batch = system.metric_at(pts)
    for pt, Q in zip(pts, batch):
        np.testing.assert_allclose(system.metric_at(pt), Q, rtol=1e-15, atol=0)


# ------------------------------------------------------------- three spheres


def _three_sphere_power(L1, L2, u, a, mu=1.0):
    """``Σ F_i v_i`` of the Najafi–Golestanian swimmer: Stokes drags plus Oseen interactions on the line, solved
    in NumPy in physical units for the forces and the swimming speed (zero net force)."""
    pos = np.array([-L1, 0.0, L2])
    mob = np.eye(3) / (6 * np.pi * mu * a)
    for i in range(3):
        for j in range(3):
            if i != j:
                mob[i, j] = 1 / (4 * np.pi * mu * abs(pos[i] - pos[j]))
    A = np.zeros((4, 4))
    A[:3, :3], A[:3, 3], A[3, :3] = mob, -1.0, 1.0
    F1, F2, F3, xdot = np.linalg.solve(A, [-u[0], 0.0, u[1], 0.0])
    return np.array([F1, F2, F3]) @ np.array([xdot - u[0], xdot, xdot + u[1]])


def test_three_sphere_power_equals_the_direct_solve():
    """The three-sphere metric is the power of the Stokes drags with Oseen interactions (Najafi & Golestanian,
    PRE 69, 2004; Golestanian & Ajdari, PRE 77, 2008), against an independent NumPy solve in physical units."""
    system = lc.load_system("three-sphere")
    rng = np.random.default_rng(10)
    for a in (0.1, 0.3):
        for _ in range(5):
            L1, L2 = rng.uniform(2 * a + 0.05, 3.0, 2)
            u = rng.standard_normal(2)
            power = u @ system.metric_at([0.3, L1, L2], {"a": a, "mu": 2.0}) @ u
            expected = _three_sphere_power(L1, L2, u, a, mu=2.0)
            assert expected > 0
            assert abs(power - expected) <= 1e-12 * expected


def test_three_sphere_metric_without_interactions_and_positive():
    """Without interaction (``a/L → 0``) the forces for ``u = e₁`` are ``6πμa (−2/3, 1/3, 1/3)``, so
    ``Q → 6πμa [[2/3, 1/3], [1/3, 2/3]]``; with them ``Q`` stays positive definite down to touching spheres."""
    system = lc.load_system("three-sphere")
    a = 1e-7
    Q = system.metric_at([0.0, 1.0, 1.0], {"a": a}) / (6 * np.pi * a)
    np.testing.assert_allclose(Q, [[2 / 3, 1 / 3], [1 / 3, 2 / 3]], rtol=1e-5)
    grid = np.array([[0.0, L1, L2] for L1 in np.linspace(0.2001, 4, 12) for L2 in np.linspace(0.2001, 4, 12)])
    assert np.all(np.linalg.eigvalsh(system.metric_at(grid))[:, 0] > 0)
    back = pickle.loads(pickle.dumps(system))
    np.testing.assert_allclose(back.metric_at(grid), system.metric_at(grid), rtol=1e-14)
