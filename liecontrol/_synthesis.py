"""Stroke synthesis for a target direction, and steering to a target state."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._errors import InvalidInputError, LieControlError, SteeringError, ValidityError
from ._bases import hall_basis
from ._rank import pivot, rank_test
from ._simulate import SimulationError, simulate
from ._stroke import Stroke, commutator_stroke
from ._system import DriftlessSystem
from ._words import format_word, parse_word, word_depth

__all__ = ["synthesize", "steer", "SynthesisResult", "SteerResult", "SteeringError"]


@dataclass(frozen=True)
class SynthesisResult:
    """Result of :func:`synthesize`.

    Attributes
    ----------
    stroke : Stroke
        The synthesized stroke (zero segments removed, equal neighbours merged).
    x0, target, final : numpy.ndarray, shape (n,)
        Start, target ``x0 + size·direction`` and simulated end state.
    words : tuple of str
        The brackets the direction was written in (the rank test's basis, or,
        when no net motion along the fields is asked for, independent brackets
        of depth ≥ 2 only).
    coefficients : numpy.ndarray, shape (r,)
        ``direction = Σ_j coefficients[j] · [words[j]](x0)``.
    amplitudes : numpy.ndarray, shape (r,)
        Signed commutator amplitudes after refinement (0 for unused words).
    error_before, error_after : float
        ``|final − target| / |size·direction|`` of the unrefined and the refined stroke.
    iterations : int
        Newton iterations of the refinement.
    converged : bool
        ``error_after <= tol``.
    """

    stroke: Stroke
    x0: np.ndarray
    target: np.ndarray
    final: np.ndarray
    words: tuple[str, ...]
    coefficients: np.ndarray
    amplitudes: np.ndarray
    error_before: float
    error_after: float
    iterations: int
    converged: bool

    @property
    def n_segments(self) -> int:
        """Number of segments of the stroke."""
        return self.stroke.n_segments

    @property
    def effort(self) -> float:
        """Control effort ``∫ |u|² dt`` of the stroke."""
        return self.stroke.effort

    @property
    def closed(self) -> bool:
        """True when the controls return the shape to its start (``∫ u dt = 0``)."""
        return self.stroke.is_closed()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dictionary (the command line's ``synthesize --format json`` without ``system``)."""
        return {
            "x0": self.x0.tolist(),
            "target": self.target.tolist(),
            "final": self.final.tolist(),
            "words": list(self.words),
            "coefficients": self.coefficients.tolist(),
            "amplitudes": self.amplitudes.tolist(),
            "error_before": self.error_before,
            "error_after": self.error_after,
            "iterations": self.iterations,
            "converged": self.converged,
            "closed": self.closed,
            "effort": self.effort,
            "stroke": self.stroke.to_dict(),
        }

    def summary(self) -> str:
        """One paragraph: errors before and after refinement, segments, effort."""
        return (
            f"stroke of {self.n_segments} segments (T = {self.stroke.total_time:g}, effort {self.effort:.4g}, "
            f"{'closed' if self.closed else 'not closed'}); relative error {self.error_before:.2e} before and "
            f"{self.error_after:.2e} after {self.iterations} Newton iteration(s)"
        )


def _optimal_synthesis(
    system: DriftlessSystem, point: np.ndarray, d: np.ndarray, size: float, closed: bool, words: list[str],
    coeffs: np.ndarray, params: Any, tol: float, segments: int, jit: bool,
) -> SynthesisResult:
    """``synthesize(method="optimal")``: the length-optimal stroke, reported as a synthesis."""
    import warnings

    from ._optimal import optimal_stroke  # the optimiser starts from this module's strokes (deferred import)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the result says converged=False itself
        res = optimal_stroke(system, point, direction=d, size=size, segments=segments, closed=closed or None,
                             params=params, tol=tol, jit=jit)
    return SynthesisResult(
        stroke=res.stroke,
        x0=point,
        target=point + size * d,
        final=res.final,
        words=tuple(words),
        coefficients=np.asarray(coeffs, dtype=float),
        amplitudes=np.zeros(len(words)),
        error_before=res.error,
        error_after=res.error,
        iterations=res.iterations,
        converged=res.converged,
    )


def _signed_word(tree: Any, negative: bool) -> Any:
    """For an even-depth word, the negative direction is the swapped bracket ``[B, A] = −[A, B]``."""
    return (tree[1], tree[0]) if negative else tree


def _word_stroke(system: DriftlessSystem, tree: Any, z: float) -> Stroke:
    """Commutator stroke of ``tree`` whose leading displacement is ``z · [tree]``."""
    k = word_depth(tree)
    a = abs(z) ** (1.0 / k)
    if z < 0 and k % 2 == 1:
        return commutator_stroke(system, tree, -a)
    return commutator_stroke(system, _signed_word(tree, z < 0), a)


def _stroke_of(system: DriftlessSystem, trees: list[Any], z: np.ndarray) -> Stroke:
    return Stroke.concatenate([_word_stroke(system, t, float(zj)) for t, zj in zip(trees, z)])


def _closed_basis(
    system: DriftlessSystem, point: np.ndarray, params: Any, d: np.ndarray, report: Any, max_depth: int
) -> tuple[list[str], np.ndarray] | None:
    """Independent brackets of depth ≥ 2 (Hall words up to one more than the rank test needed) and the
    least-squares coefficients of ``d`` in them; None when ``d`` is not in their span."""
    top = min(max_depth, max(report.depth, 2) + 1)
    by_depth: dict[int, list[str]] = {}
    for w in hall_basis(list(system.field_names), top):
        by_depth.setdefault(word_depth(parse_word(w)), []).append(w)
    scale = float(np.linalg.norm(system.evaluate(by_depth[1], point, params), axis=1).max())
    basis = np.zeros((system.dimension, 0))
    chosen: list[str] = []
    for k in range(2, top + 1):
        level = by_depth.get(k, [])
        if not level:
            continue
        vals = np.atleast_2d(system.evaluate(level, point, params))
        scale = max(scale, float(np.linalg.norm(vals, axis=1).max()))
        basis, taken, _, _ = pivot(basis, level, vals, scale, report.tol)
        chosen.extend(taken)
    if not chosen:
        return None
    values = np.atleast_2d(system.evaluate(chosen, point, params))
    coeffs, *_ = np.linalg.lstsq(values.T, d, rcond=None)
    if np.linalg.norm(values.T @ coeffs - d) > 1e-9 * np.linalg.norm(d):
        return None
    return chosen, coeffs


def synthesize(
    system: DriftlessSystem,
    x0: Any,
    direction: Any,
    size: float,
    *,
    params: Mapping[str, float] | None = None,
    refine: bool = True,
    tol: float = 1e-9,
    max_iter: int = 25,
    max_depth: int = 6,
    rtol: float = 1e-12,
    atol: float = 1e-14,
    jit: bool = False,
    method: str = "brackets",
    segments: int = 12,
) -> SynthesisResult:
    """A stroke whose net displacement from ``x0`` is ``size · direction``.

    1. The rank test at ``x0`` gives a basis of brackets ``[w_j](x0)``; the
       direction is written in it, ``direction = Σ c_j [w_j](x0)``. When it
       has no component along the fields themselves, it is written instead in
       independent brackets of depth ≥ 2 (Hall words up to one more than the
       rank test needed), whose strokes are closed, so that the refinement can
       correct every direction those brackets span.
    2. Each word contributes its group-commutator stroke with amplitude
       ``(size·|c_j|)^(1/depth_j)``, with the sign of ``c_j`` (a negative
       amplitude for odd depth, the swapped bracket for even depth); the
       strokes are concatenated (zero words dropped).
    3. With ``refine``, Newton's method on the simulated end state corrects
       the signed displacements ``z_j`` (the stroke of word ``j`` has
       amplitude ``|z_j|^(1/depth_j)``) until ``|x(T) − target| ≤ tol·|size·direction|``;
       the Jacobian comes from one batched simulation of forward differences
       and is then updated by Broyden's rule from each step (one simulation
       per iteration), differenced afresh when the residual stops halving.

    Commutators return the controls' integral to zero, so the stroke is
    closed whenever the direction has no component along the fields
    themselves (for swimmers: no net shape change).

    Parameters
    ----------
    system : DriftlessSystem
    x0 : array_like (n,) or mapping
        Start state; the rank test must pass there.
    direction : array_like, shape (n,)
        Tangent vector at ``x0`` (any non-zero vector).
    size : float
        Non-zero, finite; the target displacement is ``size · direction``.
    params : mapping, optional
    refine : bool, default True
    tol : float, default 1e-9
        Relative target accuracy of the refinement.
    max_iter : int, default 25
    max_depth : int, default 6
        Largest bracket depth of the rank test.
    rtol, atol : float
        Integrator tolerances (tighter than :func:`simulate`'s defaults so that
        the refinement can reach ``tol``).
    jit : bool, default False
        Natively compiled right-hand side (see :func:`simulate`).
    method : {"brackets", "optimal"}, default "brackets"
        ``"brackets"``: commutator strokes of the spanning brackets, refined by
        Newton. ``"optimal"``: the shortest stroke of ``segments`` segments
        (:func:`liecontrol.optimal_stroke`, cost ``"length"``; closed when no
        net motion along the fields is asked for), started from the brackets'
        stroke; ``words`` and ``coefficients`` are still those of the brackets.
    segments : int, default 12
        Segments of the optimal stroke (``method="optimal"``).

    Returns
    -------
    SynthesisResult
    """
    n = system.dimension
    pts, single = system.points(x0)
    if not single:
        raise InvalidInputError(f"`x0` must be one point of shape ({n},)")
    point = pts[0]
    try:
        d = np.asarray(direction, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"`direction` must be an array of {n} numbers, got {direction!r}") from None
    if d.shape != (n,):
        raise InvalidInputError(f"`direction` must have shape ({n},) like the state, got {d.shape}")
    if not np.all(np.isfinite(d)) or not np.any(d):
        raise InvalidInputError("`direction` must be finite and non-zero")
    try:
        size = float(size)
    except (TypeError, ValueError):
        raise InvalidInputError(f"`size` must be a number, got {size!r}") from None
    if not np.isfinite(size) or size == 0:
        raise InvalidInputError(f"`size` must be finite and non-zero, got {size!r}")
    if method not in ("brackets", "optimal"):
        raise InvalidInputError(f"`method` must be 'brackets' or 'optimal', got {method!r}")
    report = rank_test(system, point, params=params, max_depth=max_depth)
    if not report.bracket_generating:
        raise InvalidInputError(
            f"the rank test fails at x0 = {system.format_point(point)} (rank {report.rank} < {n} up to depth "
            f"{report.depth}): no stroke can move the state in an arbitrary direction there"
        )
    coeffs = np.linalg.solve(report.values.T, d)
    words = list(report.spanning)
    depths = np.array([word_depth(parse_word(w)) for w in words])
    closed = not np.any(np.abs(coeffs[depths == 1]) > 1e-12 * np.abs(coeffs).max())
    if method == "optimal":
        return _optimal_synthesis(system, point, d, size, closed, words, coeffs, params, tol, segments, jit)
    if closed:
        # no net motion along the fields themselves is asked for: write the direction in brackets of depth >= 2
        # only (their strokes are closed), taking enough of them to span all that such brackets span here
        words, coeffs = _closed_basis(system, point, params, d, report, max_depth) or (words, coeffs)
    trees = [parse_word(w) for w in words]
    z = size * coeffs
    z[np.abs(z) <= 1e-12 * np.abs(z).max()] = 0.0
    depths = np.array([word_depth(t) for t in trees])
    # words refined by Newton: all brackets, and the fields themselves only where the direction asks for them
    # (commutators have zero net input, so keeping the fields' z at 0 keeps the stroke closed)
    free = (depths > 1) | (z != 0)
    displacement = size * d
    target = point + displacement
    scale = float(np.linalg.norm(displacement))

    def end_states(zs: np.ndarray) -> np.ndarray:
        strokes = [_stroke_of(system, trees, zz) for zz in np.atleast_2d(zs)]
        return np.atleast_2d(simulate(system, strokes, point, params=params, rtol=rtol, atol=atol, jit=jit).final)

    final = end_states(z)[0]
    error_before = float(np.linalg.norm(final - target)) / scale
    error, iterations = error_before, 0
    if refine:
        cols = np.flatnonzero(free)
        jac: np.ndarray | None = None
        jac_fresh = True
        while error > tol and iterations < max_iter:
            if jac is None:
                # forward differences around the current point: one batched simulation of len(cols) strokes
                h = 1e-6 * max(np.abs(z).max(), 1e-300)
                states = end_states(z + h * np.eye(z.size)[cols])
                jac = (states - final).T / h
            residual = final - target
            step = np.zeros(z.size)
            step[cols] = np.linalg.lstsq(jac, residual, rcond=None)[0]
            # damped step: halve it until the residual decreases
            for _ in range(8):
                candidate = z - step
                new_final = end_states(candidate)[0]
                new_error = float(np.linalg.norm(new_final - target)) / scale
                if new_error < error:
                    break
                step = step / 2
            else:
                if jac_fresh:
                    break
                jac, jac_fresh = None, True  # a stale quasi-Newton Jacobian: difference again
                continue
            # Broyden's update of the Jacobian from the step just taken (one simulation per iteration); a fresh
            # difference Jacobian when the residual fell by less than half
            s = -step[cols]
            jac = jac + np.outer((new_final - final) - jac @ s, s) / float(s @ s)
            jac_fresh = False
            if new_error > 0.5 * error:
                jac, jac_fresh = None, True
            z, final, error = candidate, new_final, new_error
            iterations += 1
    stroke = _stroke_of(system, trees, z).simplified()
    amplitudes = np.array([np.sign(zj) * abs(zj) ** (1.0 / word_depth(t)) for zj, t in zip(z, trees)])
    return SynthesisResult(
        stroke=stroke,
        x0=point.copy(),
        target=target,
        final=final,
        words=tuple(format_word(t) for t in trees),
        coefficients=coeffs,
        amplitudes=amplitudes,
        error_before=error_before,
        error_after=error,
        iterations=iterations,
        converged=error <= tol,
    )


@dataclass(frozen=True)
class SteerResult:
    """Result of :func:`steer`.

    Attributes
    ----------
    stroke : Stroke
        The concatenated stroke.
    states : numpy.ndarray, shape (S + 1, n)
        The state after each synthesized step (the first row is ``x0``).
    trajectory, times : numpy.ndarray
        Dense simulated trajectory ``(M, n)`` of the whole stroke and its times ``(M,)``.
    final : numpy.ndarray, shape (n,)
    target : numpy.ndarray, shape (n,)
    steps : tuple of SynthesisResult
        The synthesis behind each step (a repeated gait appears once per repetition).
    """

    stroke: Stroke
    states: np.ndarray
    trajectory: np.ndarray
    times: np.ndarray
    final: np.ndarray
    target: np.ndarray
    steps: tuple[SynthesisResult, ...]

    @property
    def error(self) -> float:
        """``|final − target|``."""
        return float(np.linalg.norm(self.final - self.target))

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dictionary: start, target, end state, error, number of gait cycles, the stroke."""
        return {
            "start": self.states[0].tolist(),
            "target": self.target.tolist(),
            "final": self.final.tolist(),
            "error": self.error,
            "cycles": len(self.steps),
            "stroke": self.stroke.to_dict(),
        }


def steer(
    system: DriftlessSystem,
    x0: Any,
    x_target: Any,
    *,
    max_step: float = 0.05,
    max_amplitude: float = 0.5,
    tol: float = 1e-8,
    max_steps: int = 500,
    params: Mapping[str, float] | None = None,
    progress: bool = False,
    jit: bool = False,
    method: str = "brackets",
    segments: int = 12,
) -> SteerResult:
    """Reach ``x_target`` from ``x0`` by repeated synthesis of small strokes, or by one optimal stroke.

    Each new step synthesizes (with refinement) a stroke moving the state by at
    most ``max_step`` (Euclidean, in the coordinates) straight towards the
    target, with commutator amplitudes of at most about ``max_amplitude``
    (the step is shortened until the unrefined amplitudes respect it),
    simulates it from the state actually reached (a step whose stroke would
    leave the model's validity is halved, up to 6 times). The stroke is then
    repeated as long as each repetition still heads for the target (within
    8°) and the target is farther than 1.5 repetitions; then a new step is
    synthesized from the state reached. A step whose refinement does not
    converge is halved (up to 6 times).

    Parameters
    ----------
    system : DriftlessSystem
    x0, x_target : array_like (n,) or mapping
    max_step : float, default 0.05
        Largest distance of one step.
    max_amplitude : float, default 0.5
        Largest control amplitude of a commutator in one step.
    tol : float, default 1e-8
        Distance to the target (relative to ``max(1, |x_target|)``) at which to stop.
    max_steps : int, default 500
    params : mapping, optional
    progress : bool, default False
        Show a progress bar (tqdm).
    jit : bool, default False
        Natively compiled right-hand side (see :func:`simulate`).
    method : {"brackets", "optimal"}, default "brackets"
        ``"brackets"``: the repeated syntheses above. ``"optimal"``: one
        length-optimal stroke of ``segments`` segments from ``x0`` to the target
        (:func:`liecontrol.optimal_stroke`); ``steps`` holds it as one synthesis.
    segments : int, default 12
        Segments of the optimal stroke.

    Raises
    ------
    ValidityError
        When the target lies outside the model's validity.
    SteeringError
        When a step cannot be synthesized (the rank test fails, the stroke
        would leave the model's validity) or makes no progress.
    """
    n = system.dimension
    start = system.points(x0)[0][0]
    goal = system.points(x_target)[0][0]
    try:
        system.check_validity(goal, params)
    except ValidityError as exc:
        raise ValidityError(f"the target cannot be reached: {exc}") from None
    if not (np.isfinite(max_step) and max_step > 0):
        raise InvalidInputError(f"`max_step` must be positive, got {max_step!r}")
    if method not in ("brackets", "optimal"):
        raise InvalidInputError(f"`method` must be 'brackets' or 'optimal', got {method!r}")
    if method == "optimal":
        return _optimal_steer(system, start, goal, params, segments, jit)
    x = start.copy()
    states, steps = [x.copy()], []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=float(np.linalg.norm(goal - start)), unit="dist", disable=None)
    try:
        for _ in range(max_steps):
            gap = goal - x
            dist = float(np.linalg.norm(gap))
            if dist <= tol * max(1.0, float(np.linalg.norm(goal))):
                break
            size = min(dist, max_step)
            try:
                report = rank_test(system, x, params=params)
                if report.bracket_generating:
                    c = np.linalg.solve(report.values.T, gap / dist)
                    k = np.array([word_depth(parse_word(w)) for w in report.spanning])
                    used = np.abs(c) > 1e-12 * np.abs(c).max()
                    size = min(size, float(np.min(max_amplitude ** k[used] / np.abs(c[used]))))
                res, failure = None, None
                for _halving in range(6):
                    try:
                        res = synthesize(system, x, gap / dist, size, params=params, jit=jit)
                    except (ValidityError, SimulationError) as exc:  # the stroke left the model: shorter step
                        failure, res = exc, None
                        size /= 2
                        continue
                    if res.converged:
                        break
                    size /= 2
                if res is None:
                    raise failure
            except (InvalidInputError, LieControlError) as exc:
                raise SteeringError(
                    f"steering stopped at {system.format_point(x)}, {dist:.3g} from the target: {exc}"
                ) from exc
            new_dist = float(np.linalg.norm(goal - res.final))
            if not new_dist < dist:
                raise SteeringError(
                    f"steering makes no progress at {system.format_point(x)} ({dist:.3g} from the target; "
                    f"the step's relative error was {res.error_after:.2e})"
                )
            x = res.final
            states.append(x.copy())
            steps.append(res)
            if bar is not None:
                bar.update(dist - new_dist)
            # repeat the gait while it still heads for the target (the fields of many models, swimmers among
            # them, do not depend on the position, so the same stroke keeps moving the state the same way)
            moved = res.final - res.x0
            while True:
                gap = goal - x
                dist = float(np.linalg.norm(gap))
                if dist <= 1.5 * float(np.linalg.norm(moved)):
                    break
                try:
                    nxt = simulate(system, res.stroke, x, params=params, rtol=1e-12, atol=1e-14, jit=jit).final
                except LieControlError:
                    break
                step_vec = nxt - x
                if float(np.dot(step_vec, gap)) < 0.99 * float(np.linalg.norm(step_vec)) * dist:
                    break
                x = nxt
                states.append(x.copy())
                steps.append(res)
                if bar is not None:
                    bar.update(dist - float(np.linalg.norm(goal - x)))
        else:
            raise SteeringError(f"the target was not reached in {max_steps} steps ({np.linalg.norm(goal - x):.3g} left)")
    finally:
        if bar is not None:
            bar.close()
    if not steps:
        stroke = Stroke([1.0], np.zeros((1, system.n_inputs)), system.field_names)
    else:
        stroke = Stroke.concatenate([s.stroke for s in steps])
    sim = simulate(system, stroke, start, params=params, rtol=1e-12, atol=1e-14, dense=True, jit=jit)
    return SteerResult(stroke, np.array(states).reshape(-1, n), sim.trajectory, sim.times, x, goal, tuple(steps))


def _optimal_steer(
    system: DriftlessSystem, start: np.ndarray, goal: np.ndarray, params: Any, segments: int, jit: bool
) -> SteerResult:
    """``steer(method="optimal")``: one length-optimal stroke from ``start`` to ``goal``."""
    import warnings

    from ._optimal import optimal_stroke

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = optimal_stroke(system, start, goal, segments=segments, params=params, jit=jit)
    if not res.converged:
        raise SteeringError(f"no optimal stroke of {segments} segments reaches the target: {res.message}")
    sim = simulate(system, res.stroke, start, params=params, rtol=1e-12, atol=1e-14, dense=True, jit=jit)
    step = SynthesisResult(res.stroke, start, goal, res.final, (), np.zeros(0), np.zeros(0), res.error, res.error,
                           res.iterations, res.converged)
    return SteerResult(res.stroke, np.array([start, res.final]), sim.trajectory, sim.times, res.final, goal, (step,))
