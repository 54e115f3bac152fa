"""Draw docs/figures/corner_pivot.png: the corner pivot of the thesis-3d start search.

Side view along the hole's diagonal (the plane of the lean) of the peg at the chosen
start and pivoted about the contact point down to the switch tilt, with the hole's
corner C00; computed from planner.spatial.corner.starts (python docs/figures/corner_pivot.py).
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from contacts.spec import load_spec
from planner.feasibility.check.spatial import damping_metric
from planner.spatial.corner.starts import CornerStart, choose_start

spec = load_spec(Path(__file__).resolve().parents[2] / "configs/thesis-3d.yaml")
ch = choose_start(spec, damping_metric(spec), spec.uncertainty, spec.uncertainty / spec.w)
s0 = ch.start
_, _, t = s0.pose(spec)
d = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)  # horizontal axis of the view: into the hole
fig, ax = plt.subplots(figsize=(6, 4.5))
for tilt, col in zip(np.linspace(s0.tilt, 0.03, 4), ("C0", "C1", "C2", "C3"), strict=True):
    s = CornerStart(s0.corner, float(tilt), s0.offset)
    _, R, _ = s.pose(spec)
    V = -t * R[:, 2]  # low corner, with the contact point (on the edge) at the corner
    p = V - R @ np.array([-spec.l / 2, -spec.w / 2, -spec.L])
    box = [(-spec.l / 2, -spec.w / 2), (spec.l / 2, spec.w / 2)]
    pts = [p + R @ np.array([x, y, z]) for (x, y) in box for z in (-spec.L, 1.0 * spec.L)]
    seq = [pts[0], pts[2], pts[3], pts[1], pts[0]]
    ax.plot([q @ d / spec.scale for q in seq], [q[2] / spec.scale for q in seq], col,
            label=f"tilt {tilt:.2f} rad")
ax.fill_between([-1.0, 0.0], [-1.5, -1.5], [0, 0], color="0.8")
ax.fill_between([np.hypot(spec.lp, spec.wp) / spec.scale, 2.6], [-1.5, -1.5], [0, 0], color="0.8")
ax.plot([0], [0], "ko")
ax.annotate("hole corner C00 (SE--/C00 pivot)", (0, 0), (0.2, 0.9), arrowprops={"arrowstyle": "->"})
ax.set_aspect("equal")
ax.set_xlabel("along the hole diagonal (in)")
ax.set_ylabel("z (in)")
ax.set_title("corner pivot: side edge SE-- turning about the hole corner")
ax.legend(loc="lower right", fontsize=8)
fig.tight_layout()
fig.savefig(Path(__file__).with_name("corner_pivot.png"), dpi=110)
