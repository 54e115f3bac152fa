"""Figures of the exact-formulation planar report: for each step of the
strategy, the (α, M/F) wrenches the exact damped-Coulomb model certifies over
all of the step's states, with the chosen wrench and its admissible M/F
interval.  α in radians from the peg axis, M/F in the spec's length unit."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from planner.planar.steps import ExactPlan, step_region  # noqa: E402


def step_figure(plan: ExactPlan, i: int, path: Path) -> str:
    sp = plan.spec
    grid, margin = step_region(plan, i)
    st = plan.steps[i]
    m_disp = np.array([sp.to_display(v) for v in grid.m])
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    A, M = np.meshgrid(grid.alpha, m_disp, indexing="ij")
    ok = margin > 0
    ax.contourf(A, M, ok.astype(float), levels=[0.5, 1.5], colors=["#9ecae1"])
    if ok.any() and not ok.all():
        ax.contour(A, M, margin, levels=[0.0], colors=["#08519c"], linewidths=1.0)
    if st.interval is not None:
        lo, hi = (sp.to_display(v) for v in st.interval)
        ax.plot([st.alpha, st.alpha], [lo, hi], color="#e6550d", linewidth=2.5,
                label=f"admissible M/F at the chosen α: {lo:.3g} to {hi:.3g} {sp.units}")
    ax.plot([st.alpha], [sp.to_display(st.m)], marker="*", color="#d62728", markersize=15,
            linestyle="none", label=f"chosen: α = {st.alpha:.3f} rad, M/F = {sp.to_display(st.m):.3g} "
                                    f"{sp.units}")
    ax.set_xlabel("α (rad from the peg axis)")
    ax.set_ylabel(f"M/F ({sp.units})")
    caption = (f"Step {i + 1} ({', '.join(st.segments)}): wrenches certified by the exact damped "
               f"Coulomb model at every state of the step (blue), margin {st.margin:.3g}.")
    ax.set_title(caption, fontsize=8, wrap=True)
    ax.legend(fontsize=7, loc="lower right")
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
