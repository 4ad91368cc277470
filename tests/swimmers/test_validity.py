"""The physical validity conditions of the swimmer models, against geometry computed independently.

References: the link positions of eq. (62) of "Purcell swimmer near a wall" (hinges ``x ∓ (L_0/2) e⁽⁰⁾``, the
outer links running away from them), evaluated here in NumPy; distances between segments by dense sampling and
crossings by solving the 2×2 system of the two lines (not the closed form of :func:`swimmers.chain.segment_gap`);
the three spheres at ``x − L1, x, x + L2`` (Najafi & Golestanian 2004) overlapping when two centres are closer than
``2a``; slenderness ``r ≪ L`` of resistive-force theory (Gray & Hancock 1955, Lighthill 1976, the paper's §2).
"""

from __future__ import annotations

import re
import warnings

import casadi as ca
import numpy as np
import pytest

import liecontrol as lc
from liecontrol import cli
from swimmers.chain import (FAR_FROM_WALL, MAX_LINKS, MAX_NODES, SLENDER_LIMIT, LinkChain, folding_angle,
                            rank_memory_estimate, segment_gap)
from swimmers.purcell import nlink, purcell
from swimmers.three_sphere import three_sphere

R = 0.01  # the default thickness


# ----------------------------------------------------------------------------------------------- references


def _unit(phi: float) -> np.ndarray:
    return np.array([np.cos(phi), np.sin(phi)])


def chain_segments(q, lengths) -> list[tuple[np.ndarray, np.ndarray]]:
    """End points of every link of a chain, left to right (central link ``c = (N − 1)//2``), from eq. (62).

    Absolute angles: ``φ_c = θ``, ``φ_k = φ_{k∓1} + α_k`` away from the centre; a link right of the centre runs
    from its hinge along ``+e(φ_k)``, one left of it along ``−e(φ_k)``.
    """
    N = len(lengths)
    c = (N - 1) // 2
    others = [k for k in range(N) if k != c]
    alpha = dict(zip(others, q[3:]))
    phi = [0.0] * N
    phi[c] = q[2]
    for k in range(c + 1, N):
        phi[k] = phi[k - 1] + alpha[k]
    for k in range(c - 1, -1, -1):
        phi[k] = phi[k + 1] + alpha[k]
    mid = np.asarray(q[:2], float)
    segs: list[tuple[np.ndarray, np.ndarray]] = [None] * N  # type: ignore[list-item]
    left, right = mid - lengths[c] / 2 * _unit(phi[c]), mid + lengths[c] / 2 * _unit(phi[c])
    segs[c] = (left, right)
    for k in range(c + 1, N):
        segs[k] = (right, right + lengths[k] * _unit(phi[k]))
        right = segs[k][1]
    for k in range(c - 1, -1, -1):
        segs[k] = (left, left - lengths[k] * _unit(phi[k]))
        left = segs[k][1]
    return segs


def crosses(a, b) -> bool:
    """Whether two segments cross at inner points: ``a0 + s(a1 − a0) = b0 + t(b1 − b0)`` with ``s, t ∈ (0, 1)``."""
    da, db = a[1] - a[0], b[1] - b[0]
    mat = np.column_stack([da, -db])
    if abs(np.linalg.det(mat)) < 1e-14:
        return False
    s, t = np.linalg.solve(mat, b[0] - a[0])
    return 0 < s < 1 and 0 < t < 1


def sampled_distance(a, b, samples: int = 4001) -> float:
    """Distance of two segments: ``samples`` points on each, projected on the other (error ``O((L/samples)²)``)."""
    def to_segment(points, seg):
        d = seg[1] - seg[0]
        t = np.clip((points - seg[0]) @ d / (d @ d), 0.0, 1.0)
        return np.linalg.norm(points - seg[0] - t[:, None] * d, axis=1).min()

    s = np.linspace(0.0, 1.0, samples)[:, None]
    return float(min(to_segment(a[0] + s * (a[1] - a[0]), b), to_segment(b[0] + s * (b[1] - b[0]), a)))


def physically_valid(q, lengths, r=R) -> bool:
    """The links of thickness ``r`` neither fold at a hinge nor touch unless neighbours (brute force)."""
    segs = chain_segments(q, lengths)
    N = len(lengths)
    for k in range(N - 1):  # at a hinge: the points at the shorter length from it, on both links, > r apart
        ell = min(lengths[k], lengths[k + 1])
        shared = segs[k][1] if np.allclose(segs[k][1], segs[k + 1][0]) else segs[k][0]
        far = [seg[1] if np.allclose(seg[0], shared) else seg[0] for seg in (segs[k], segs[k + 1])]
        ends = [shared + ell * (p - shared) / np.linalg.norm(p - shared) for p in far]
        if np.linalg.norm(ends[0] - ends[1]) <= r:
            return False
    for i in range(N):
        for j in range(i + 2, N):
            if crosses(segs[i], segs[j]) or sampled_distance(segs[i], segs[j]) <= r:
                return False
    return True


def conditions(system: lc.DriftlessSystem, q, params=None) -> dict[str, float]:
    """The smallest entry of every validity condition at ``q`` (no exception)."""
    fn = system.bracket_function(system.field_names[0])
    pvals = [dict(system.param_defaults, **(params or {}))[nm] for nm in system.param_names]
    values = np.asarray(fn(np.asarray(q, float), pvals)[1]).ravel()
    return dict(zip(system.validity_conditions, values))


GEOMETRIC = ("no_folding", "links_apart")


# ---------------------------------------------------------------------------------------- the segment gap


@pytest.mark.parametrize(
    "a, b, expected",
    [
        (((0, 0), (1, 0)), ((0, 1), (1, 1)), 1.0),  # parallel, one above the other
        (((0, 0), (1, 0)), ((2, 0), (3, 0)), 1.0),  # collinear, end to end
        (((0, 0), (1, 0)), ((0.5, 0.2), (0.5, 3)), 0.2),  # an end point above the other's middle
        (((0, 0), (2, 2)), ((0, 2), (2, 0)), -np.sqrt(2)),  # crossing in the middle: minus the end-point distance
        (((0, 0), (1, 0)), ((1, 1), (2, 2)), 1.0),  # closest: (1, 0) to (1, 1)
    ],
)
def test_segment_gap_by_hand(a, b, expected):
    pts = [ca.SX(ca.DM(p)) for p in (*a, *b)]
    got = float(ca.evalf(segment_gap(*pts)))
    assert got == pytest.approx(expected, abs=1e-15)


def test_collinear_links_do_not_cross_by_rounding():
    """A straight swimmer tilted by θ: the outer links lie on one line, ``L_0`` apart; the cross products of
    their end points are rounding errors of either sign, which must not make them cross."""
    system = purcell("wall")
    for theta in np.linspace(-0.5, 0.5, 41):
        for L_0 in (0.2, 0.616, 1.0, 3.0):
            gap = conditions(system, [0.0, 2.0, theta, 0.0, 0.0], {"L_0": L_0})["links_apart"]
            assert gap == pytest.approx(L_0 - R, rel=1e-12), (theta, L_0)


# ---------------------------------------------------------------------------------------- three links


@pytest.fixture(scope="module")
def wall():
    return purcell("wall")


@pytest.fixture(scope="module")
def free():
    return purcell("free")


def test_folded_hinge_by_hand(wall):
    """``α_m = π − δ``: the left link (``L_m = 0.6``) folds onto the central one when ``2·0.6·cos(α_m/2) ≤ r``."""
    params = {"L_m": 0.6}
    critical = np.pi - 2 * np.arcsin(R / (2 * 0.6))  # 2ℓ cos(α/2) = r
    assert folding_angle(0.6, R) == pytest.approx(critical, rel=1e-15)
    for alpha, ok in [(critical - 1e-4, True), (critical + 1e-4, False), (-critical + 1e-4, True),
                      (-critical - 1e-4, False), (3.14159, False), (np.pi, False), (2.0, True)]:
        q = [0.0, 2.0, 0.0, alpha, 0.0]
        assert physically_valid(q, [0.6, 1.0, 1.0]) is ok, alpha
        cond = conditions(wall, q, params)
        assert bool(cond["no_folding"] > 0) is ok, (alpha, cond)
        assert cond["links_apart"] > 0  # the folded left link stays far from the right one (shorter than L_0)
        if ok:
            wall.evaluate("h_m", q, params)
        else:
            with pytest.raises(lc.ValidityError, match="no_folding"):
                wall.evaluate("h_m", q, params)


def test_the_issue_folded_state_is_refused(wall, free):
    q = wall.point({"alpha_m": 3.14159, "alpha_p": -3.14159})
    assert not physically_valid(q, [1.0, 1.0, 1.0])
    for system in (wall, free):
        with pytest.raises(lc.ValidityError, match="no_folding.*alpha_m"):
            lc.rank_test(system, q)


def test_outer_links_crossing_by_hand(wall):
    """``α_m = −α_p = 2.5``: the outer links run from ``(∓0.5, 0)`` to ``(±0.3, −0.6)`` and cross below the centre."""
    q = [0.0, 2.0, 0.0, 2.5, -2.5]
    segs = chain_segments(q, [1.0, 1.0, 1.0])
    np.testing.assert_allclose(segs[0][1], [-0.5 - np.cos(2.5), 2.0 - np.sin(2.5)])
    assert segs[0][1][0] > 0 > segs[2][1][0]  # the tips have swapped sides
    assert crosses(segs[0], segs[2])
    assert conditions(wall, q)["links_apart"] < 0
    with pytest.raises(lc.ValidityError, match="links_apart"):
        wall.evaluate("h_m", q)
    # at α = ±2 the tips are at (∓0.084, −0.909), 1 − 2|cos 2| = 0.168 > r apart: valid
    q = [0.0, 2.0, 0.0, 2.0, -2.0]
    gap = 1 - 2 * abs(np.cos(2.0))
    assert sampled_distance(*chain_segments(q, [1.0, 1.0, 1.0])[::2]) == pytest.approx(gap, abs=1e-3)
    assert conditions(wall, q)["links_apart"] == pytest.approx(gap - R, rel=1e-12)
    wall.evaluate("h_m", q)


def test_three_link_conditions_agree_with_brute_force(free):
    """Random shapes over the whole ``(−π, π)²`` square: valid exactly where the brute-force geometry says so."""
    rng = np.random.default_rng(11)
    lengths = [0.8, 1.0, 1.2]
    params = dict(zip(("L_m", "L_0", "L_p"), lengths))
    disagree, invalid = [], 0
    for _ in range(300):
        q = [0.3, 2.0, rng.uniform(-np.pi, np.pi), *rng.uniform(-np.pi, np.pi, 2)]
        cond = conditions(free, q, params)
        got = min(cond[k] for k in GEOMETRIC) > 0
        ref = physically_valid(q, lengths)
        invalid += not ref
        if got != ref and abs(min(cond[k] for k in GEOMETRIC)) > 1e-3:  # away from the boundary
            disagree.append(q)
    assert not disagree, disagree[:3]
    assert 20 < invalid < 280  # both kinds of shapes were drawn


def test_n_link_conditions_agree_with_brute_force():
    system = nlink(5, "free")
    rng = np.random.default_rng(12)
    disagree, invalid = [], 0
    for _ in range(150):
        q = [0.0, 0.0, rng.uniform(-np.pi, np.pi), *rng.uniform(-2.8, 2.8, 4)]
        cond = conditions(system, q)
        got = min(cond[k] for k in GEOMETRIC) > 0
        ref = physically_valid(q, [1.0] * 5)
        invalid += not ref
        if got != ref and abs(min(cond[k] for k in GEOMETRIC)) > 1e-3:
            disagree.append(q)
    assert not disagree, disagree[:3]
    assert 10 < invalid < 140


def test_n_link_non_neighbours_crossing():
    """Four links, the two right ones bent back: link 4 crosses the central link 2 (not neighbours)."""
    system = nlink(4, "free")  # state (x, y, θ, α_1, α_3, α_4), central link 2
    q = [0.0, 0.0, 0.0, 0.0, 2.2, 2.2]
    segs = chain_segments(q, [1.0] * 4)
    assert crosses(segs[1], segs[3])  # link 4 comes back through the central link 2 at y = 0
    with pytest.raises(lc.ValidityError, match="links_apart"):
        system.evaluate("h_1", q)
    assert "L1–L3" in system.validity_conditions["links_apart"]


# ------------------------------------------------------------------------------------------------ the wall


def test_wall_contact_is_the_thickness(wall):
    """A straight swimmer at height ``y`` touches the wall when its centreline is ``r/2`` from it (thickness r)."""
    for y, ok in [(0.5 * R * 1.01, True), (0.5 * R * 0.99, False)]:
        cond = conditions(wall, [0.0, y, 0.0, 0.0, 0.0])
        assert bool(cond["wall_clearance"] > 0) is ok
        assert cond["wall_clearance"] == pytest.approx(y - R / 2, rel=1e-12)


def test_far_from_the_wall_is_out_of_range(wall):
    far = FAR_FROM_WALL * 3.0  # swimmer lengths: L_m + L_0 + L_p = 3
    assert conditions(wall, [0.0, 0.99 * far, 0.0, 0.0, 0.0])["wall_range"] > 0
    assert conditions(wall, [0.0, 1.01 * far, 0.0, 0.0, 0.0])["wall_range"] < 0
    with pytest.raises(lc.ValidityError, match="wall_range.*height y"):
        wall.evaluate("h_m", {"y": 1e308})
    assert "wall_range" not in lc.load_system("purcell-free").validity_conditions


# ------------------------------------------------------------------------------------------- slenderness


def test_thick_links_are_refused_and_fairly_thick_ones_warned():
    with pytest.raises(lc.ParameterError, match=r"`r`.*r/L = 3\.9.*slender"):
        purcell("wall", r=3.9)
    with pytest.raises(lc.ParameterError, match=r"r/L = 0\.5\b"):
        purcell("wall", r=0.3, L_m=0.6)
    with pytest.warns(UserWarning, match="not slender"):
        purcell("wall", r=0.2)
    with pytest.warns(UserWarning, match="not slender"):
        purcell("free", r=0.2)  # in free space r is the thickness of the geometric conditions
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        purcell("wall", r=0.1)
        nlink(4, "free", r=0.05)


def test_slenderness_is_checked_where_parameters_enter(wall):
    with pytest.raises(lc.ParameterError, match="slender"):
        wall.with_param_defaults(r=0.6)
    with pytest.raises(lc.ParameterError, match="slender"):
        lc.load_system("purcell-wall").with_param_defaults(L_0=0.01)
    with pytest.raises(lc.ValidityError, match="slender"):
        wall.evaluate("h_m", None, {"r": 0.6})
    assert SLENDER_LIMIT == 0.5


# ------------------------------------------------------------------------------------------- three spheres


def test_spheres_overlap_by_hand():
    """Centres at ``x − L1, x, x + L2``, radius ``a``: neighbours overlap when closer than ``2a``."""
    a = 0.1
    system = three_sphere(a=a)
    for L1, L2, ok in [(0.2 * 1.001, 1.0, True), (0.2 * 0.999, 1.0, False), (1.0, 0.2 * 0.999, False)]:
        centres = np.array([-L1, 0.0, L2])
        overlap = bool(np.abs(centres[:, None] - centres[None, :])[np.triu_indices(3, 1)].min() <= 2 * a)
        assert overlap is (not ok)
        if ok:
            system.evaluate("h1", [0.0, L1, L2])
        else:
            with pytest.raises(lc.ValidityError, match="no_overlap"):
                system.evaluate("h1", [0.0, L1, L2])


# ------------------------------------------------------------------------------------------- budgets


def test_budget_of_links_is_refused_before_building(monkeypatch):
    import swimmers.chain as chain

    monkeypatch.setattr(chain, "_gauss_legendre", lambda n: pytest.fail("the chain was built"))
    with pytest.raises(lc.BudgetError, match=r"`N` = 12 links.*budget of 10.*max_links=12") as info:
        nlink(12, "wall")
    assert (info.value.estimate, info.value.budget) == (12, MAX_LINKS)
    assert f"{rank_memory_estimate(12) / 1e9:.3g} GB" in str(info.value)
    with pytest.raises(lc.BudgetError, match=r"`nodes` = 100000.*budget of 256.*80 GB.*max_nodes=100000") as info:
        purcell("wall", nodes=100000)
    assert (info.value.estimate, info.value.budget) == (100000, MAX_NODES)


def test_budgets_can_be_raised():
    assert nlink(11, "free", max_links=11).dimension == 13
    assert LinkChain(2, "free", nodes=300, max_nodes=300).nodes == 300
    with pytest.raises(lc.ParameterError, match="max_links"):
        nlink(4, "free", max_links=0)


def test_rank_memory_estimate_fits_the_measurements():
    measured = {(4, 24): 0.16e9, (6, 24): 0.50e9, (8, 24): 1.49e9, (10, 24): 3.76e9, (4, 96): 0.26e9,
                (4, 256): 0.48e9}  # peak resident memory of `liecontrol rank nlink-wall`
    for (N, nodes), value in measured.items():
        assert rank_memory_estimate(N, nodes) == pytest.approx(value, rel=0.4), (N, nodes)


# ----------------------------------------------------------------------------------------- the command line


def _run(argv, capsys) -> tuple[int, str]:
    status = cli.main(argv)
    err = capsys.readouterr().err
    return status, err


@pytest.mark.parametrize(
    "argv, names",
    [
        (["rank", "purcell-wall", "--at", "y=1e308"], ("y", "wall_range")),
        (["rank", "purcell-wall", "--at", "alpha_m=3.14159,alpha_p=-3.14159"], ("alpha_m", "no_folding")),
        (["rank", "purcell-free", "--at", "alpha_m=2.5,alpha_p=-2.5"], ("links_apart",)),
        (["rank", "purcell-wall", "--param", "r=3.9"], ("r", "slender")),
        (["rank", "nlink-wall", "--param", "N=12"], ("budget", "max_links")),
        (["rank", "nlink-wall", "--param", "nodes=100000"], ("budget", "max_nodes")),
    ],
)
def test_command_line_refuses_in_one_line(argv, names, capsys):
    status, err = _run(argv, capsys)
    lines = [line for line in err.splitlines() if line.strip()]
    assert status == 2, err
    assert len(lines) == 1 and lines[0].startswith("liecontrol: error: "), err
    assert "Traceback" not in err
    for name in names:
        assert re.search(rf"(?<![\w-]){re.escape(name)}(?!\w)", lines[0]), (name, lines[0])
