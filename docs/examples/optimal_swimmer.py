"""Tutorial: optimal strokes and gaits of the Purcell swimmer near a wall.

Run with ``python docs/examples/optimal_swimmer.py [DIR]``: it prints the numbers of the tutorial and saves the
figures in DIR (default: a new temporary directory). The test suite runs it too.
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import liecontrol as lc
from liecontrol.report import optimal_figures

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="optimal_swimmer_"))
out.mkdir(parents=True, exist_ok=True)

swimmer = lc.load_system("purcell-wall")
x0 = swimmer.point({"y": 2.0})  # aligned, parallel to the wall, 2 L above it
away = [0, 1, 0, 0, 0]  # y: away from the wall
FAST = {"substeps": 2}  # Runge–Kutta steps per segment inside the program (the result is re-simulated anyway)


def length(stroke):
    """∫|u| dt: the length of the path in shape space."""
    return float(stroke.durations @ np.linalg.norm(stroke.controls, axis=1))


def energy(stroke):
    """∫ uᵀQ(x)u dt with the swimmer's metric Q (the power dissipated in the fluid), on the simulated path."""
    sim = lc.simulate(swimmer, stroke, x0, dense=16, rtol=1e-10, atol=1e-12)
    Q = swimmer.metric_at(sim.trajectory)  # (P, 2, 2)
    k = np.minimum(np.searchsorted(stroke.switch_times, sim.times, side="right") - 1, stroke.n_segments - 1)
    u = stroke.controls[k]  # the control at every time
    power = np.einsum("pi,pij,pj->p", u, Q, u)
    return float(np.sum(np.diff(sim.times) * (power[1:] + power[:-1]) / 2))


def save(name, system, result, **kw):
    for fig, png in optimal_figures(system, result, **kw).items():
        (out / f"{name}_{fig}.png").write_bytes(png)


# 1. synthesize's stroke for the 1e-3 move away from the wall, and the shortest stroke of 12 segments.
syn = lc.synthesize(swimmer, x0, away, 1e-3)
opt = lc.optimal_stroke(swimmer, x0, direction=away, size=1e-3, segments=12, closed=True, **FAST)
assert syn.converged and opt.converged
print(f"synthesize:            {syn.stroke.n_segments:3d} segments, length {length(syn.stroke):.4f}, "
      f"effort {syn.stroke.effort:.4f}, energy {energy(syn.stroke):.4f}")
print(f"optimal_stroke length: {opt.stroke.n_segments:3d} segments, length {opt.length:.4f}, "
      f"effort {opt.effort:.4f}, energy {energy(opt.stroke):.4f}")
print(f"  {opt.iterations} IPOPT iterations, relative error {opt.error:.1e}, {opt.solve_time:.1f} s")
print(f"  the optimal stroke is {100 * (1 - opt.length / length(syn.stroke)):.0f} % shorter")
save("length", swimmer, opt)

# 2. Joint limits |alpha| <= 0.3, and a margin: every validity condition stays >= 0.005 along the path. The
#    margin applies to every condition of the model, the wall clearance (1.995 at the start) and r = 0.01 among
#    them, so it can keep the swimmer off the wall only by less than r here.
limited = lc.optimal_stroke(swimmer, x0, direction=away, size=1e-3, segments=12, closed=True,
                            bounds={"alpha_m": (-0.3, 0.3), "alpha_p": (-0.3, 0.3)}, margin=0.005, **FAST)
assert limited.converged
print(f"limited:               length {limited.length:.4f}, effort {limited.effort:.4f}, margins "
      + ", ".join(f"{k} {v:.3g}" for k, v in limited.margins.items()))

# 3. The dissipated energy as the cost (the swimmer's metric), from the shortest stroke.
metric = lc.optimal_stroke(swimmer, x0, direction=away, size=1e-3, segments=12, closed=True, cost="metric",
                           start=opt.stroke, **FAST)
assert metric.converged
print(f"optimal_stroke metric: energy {metric.cost:.4f} (re-simulated {energy(metric.stroke):.4f}), "
      f"length {metric.length:.4f}, effort {metric.effort:.4f}")

# 4. An optimal gait: the closed stroke of effort at most 2 (total time 12) that moves farthest from the wall.
gait = lc.optimal_gait(swimmer, x0, away, segments=12, cost="effort", budget=2.0, total_time=12.0,
                       start=opt.stroke, **FAST)
assert gait.converged
print(f"optimal_gait effort 2: displacement {gait.displacement:.4e} for effort {gait.cost:.4f} "
      f"(efficiency {gait.efficiency:.4e} per unit of effort)")
save("gait", swimmer, gait, x0=x0)

print(f"figures in {out}: {', '.join(sorted(p.name for p in out.glob('*.png')))}")
