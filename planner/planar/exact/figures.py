"""Figures of the exact-formulation planar report: for each step of the
strategy, the (α, M/F) wrenches the exact damped-Coulomb model certifies over
all of the step's states, with the chosen wrench and its admissible M/F
interval.  α from the peg axis in the spec's ``angle_units``, M/F in the spec's
length unit.  The certified set is an opaque hatched patch with a legend entry
of the same look (a translucent fill would not match its legend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from contacts.units import Display  # noqa: E402
from planner.planar.exact.steps import ExactPlan, step_region  # noqa: E402


def step_figure(plan: ExactPlan, i: int, path: Path) -> str:
    sp = plan.spec
    disp = Display.of_spec(sp)
    grid, margin = step_region(plan, i)
    st = plan.steps[i]
    m_disp = np.array([sp.to_display(v) for v in grid.m])
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    A, M = np.meshgrid(disp.angle_value(np.asarray(grid.alpha)), m_disp, indexing="ij")
    ok = margin > 0
    face, edge, hatch = "#c6dbef", "#08519c", "//"
    ax.contourf(A, M, ok.astype(float), levels=[0.5, 1.5], colors=[face], hatches=[hatch])
    if ok.any() and not ok.all():
        ax.contour(A, M, margin, levels=[0.0], colors=[edge], linewidths=1.0)
    handles = [Patch(facecolor=face, edgecolor=edge, hatch=hatch,
                     label="certified at every state of the step")]
    a_disp = disp.angle_value(st.alpha)
    if st.interval is not None:
        lo, hi = (sp.to_display(v) for v in st.interval)
        handles += ax.plot([a_disp, a_disp], [lo, hi], color="#e6550d", linewidth=2.5,
                           label=f"admissible M/F at the chosen α: {lo:.3g} to {hi:.3g} {sp.units}")
    handles += ax.plot([a_disp], [sp.to_display(st.m)], marker="*", color="#d62728",
                       markersize=15, linestyle="none",
                       label=f"chosen: α = {disp.ang(st.alpha, 4)}, M/F = "
                             f"{sp.to_display(st.m):.3g} {sp.units}")
    # a little room beyond the grid: a chosen α at the grid's edge stays visible
    span = float(A.max() - A.min())
    ax.set_xlim(float(A.min()) - 0.03 * span, float(A.max()) + 0.03 * span)
    ax.set_xlabel(f"α ({disp.angle_label} from the peg axis)")
    ax.set_ylabel(f"M/F ({sp.units})")
    ax.set_title(f"Step {i + 1} ({', '.join(st.segments)}): certified wrenches", fontsize=9)
    caption = (f"Step {i + 1} ({', '.join(st.segments)}): the wrenches (α in "
               f"{disp.angle_label}, M/F in {sp.units}) the exact damped Coulomb model certifies "
               f"at every state of the step (blue hatch), the admissible M/F at the chosen α "
               f"(orange bar) and the chosen wrench (red star), robust margin {st.margin:.3g} "
               f"per unit load.")
    ax.legend(handles=handles, fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return caption


def all_figures(plan: ExactPlan, folder: Path) -> list[dict]:
    """Draw every step's figure into ``folder``; ``[{file, caption}]``."""
    out = []
    for i in range(len(plan.steps or [])):
        name = f"step{i + 1}_region.png"
        out.append({"file": name, "caption": step_figure(plan, i, folder / name)})
    return out
