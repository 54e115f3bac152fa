"""Figures of the exact-formulation planar report: for each step of the
strategy, the (α, M/F) wrenches the exact damped-Coulomb model certifies over
all of the step's states, with the chosen wrench and its admissible M/F
interval.  α from the peg axis in the spec's ``angle_units``, M/F in the spec's
length unit.

The certified set is drawn as the grid's own cells (one opaque cell per
certified grid point, with a thin edge of the same colour), not as a contour of
the grid: the certification is made on the grid, and a band one or two grid
points wide, which a contour breaks into scattered dashes, stays a band of
cells.  When the set covers a small part of the axes a second panel zooms in on
it.  When certified points reach the end of the M/F grid, dashed lines mark
that end (the robot's M/F cap, or the edge of the step's own finer grid) and the
caption says that the region is cut there, not by the mechanics."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

from contacts.units import Display  # noqa: E402
from planner.planar.exact.steps import ExactPlan, step_region  # noqa: E402

FACE, EDGE = "#6baed6", "#08519c"  # the certified cells: opaque, so the legend patch matches
BAR, STAR, LIMIT = "#e6550d", "#d62728", "0.25"
# A zoom panel is added when the box around the certified set (and the chosen wrench)
# covers less than this fraction of the full axes: below it the set reads as a speck.
ZOOM_AREA = 0.1


@dataclass(frozen=True)
class RegionView:
    """What one step's figure draws, in display units (α in the spec's angle unit, M/F in
    its length unit), so that the drawing can be built and tested without a plan."""

    alpha: np.ndarray  # the grid's α values
    m: np.ndarray  # the grid's M/F values (symmetric: -m[-1] .. m[-1])
    ok: np.ndarray  # certified grid points, shape (len(alpha), len(m))
    chosen: tuple[float, float]  # the chosen (α, M/F)
    interval: tuple[float, float] | None  # the admissible M/F at the chosen α
    cap: float  # the robot's |M/F| cap (max_moment_over_force)
    title: str  # "Step 3 (3 slide, 2 turn)"
    chosen_text: str  # "α = -1.45 rad, M/F = 10.6 in"
    margin: float  # the step's robust margin per unit load
    angle_label: str = "rad"
    units: str = "in"

    @property
    def clipped(self) -> bool:
        """Whether certified points lie on the first or last M/F row: the region goes on
        beyond the grid, which ends there (at the cap or at the step grid's edge)."""
        return bool(self.ok[:, 0].any() or self.ok[:, -1].any())

    @property
    def at_cap(self) -> bool:
        """Whether the grid's M/F range ends at the robot's cap (the finer grid of the
        upright push may end before it, at L + D)."""
        return bool(abs(self.m[-1] - self.cap) <= 1e-6 * max(abs(self.cap), 1e-12))


def step_view(plan: ExactPlan, i: int) -> RegionView:
    """Step ``i``'s certified grid, chosen wrench and cap, in the spec's display units."""
    sp = plan.spec
    disp = Display.of_spec(sp)
    grid, margin = step_region(plan, i)
    st = plan.steps[i]
    interval = None if st.interval is None else tuple(sp.to_display(v) for v in st.interval)
    return RegionView(
        alpha=np.asarray(disp.angle_value(np.asarray(grid.alpha)), float),
        m=np.array([sp.to_display(v) for v in grid.m]), ok=margin > 0,
        chosen=(float(disp.angle_value(st.alpha)), float(sp.to_display(st.m))),
        interval=interval, cap=float(sp.to_display(plan.opts.m_limit)),
        title=f"Step {i + 1} ({', '.join(st.segments)})",
        chosen_text=f"α = {disp.ang(st.alpha, 4)}, M/F = {sp.to_display(st.m):.3g} {sp.units}",
        margin=float(st.margin), angle_label=disp.angle_label, units=sp.units)


def _edges(x: np.ndarray) -> np.ndarray:
    """Cell edges around grid values ``x``: midway between neighbours, and the outer cells
    end at the grid's ends, so that no cell reaches beyond the cap line."""
    x = np.asarray(x, float)
    if len(x) < 2:
        return np.array([x[0] - 0.5, x[0] + 0.5])
    return np.concatenate([[x[0]], 0.5 * (x[1:] + x[:-1]), [x[-1]]])


def _full_limits(v: RegionView) -> tuple[tuple[float, float], tuple[float, float]]:
    """The whole grid with a little room: a chosen α at the grid's edge and the cap lines
    at the ends of the M/F grid stay visible inside the axes."""
    a0, a1, top = float(v.alpha[0]), float(v.alpha[-1]), float(v.m[-1])
    pa, pm = 0.03 * (a1 - a0), 0.06 * top
    return (a0 - pa, a1 + pa), (-top - pm, top + pm)


def _zoom_limits(v: RegionView) -> tuple[tuple[float, float], tuple[float, float]] | None:
    """The box around the certified cells, the chosen wrench and its bar, with room, when
    it covers less than ``ZOOM_AREA`` of the full axes; else None (no zoom panel)."""
    if not v.ok.any():
        return None
    ea, em = _edges(v.alpha), _edges(v.m)
    ia, im = np.nonzero(v.ok.any(axis=1))[0], np.nonzero(v.ok.any(axis=0))[0]
    xs = [ea[ia[0]], ea[ia[-1] + 1], v.chosen[0]]
    ys = [em[im[0]], em[im[-1] + 1], v.chosen[1], *(v.interval or ())]
    (fx0, fx1), (fy0, fy1) = _full_limits(v)
    # at least a few cells of room, so that a single certified cell is not the whole panel
    px = max(0.2 * (max(xs) - min(xs)), 3 * float(np.diff(ea).max()))
    py = max(0.2 * (max(ys) - min(ys)), 3 * float(np.diff(em).max()))
    x0, x1 = max(min(xs) - px, fx0), min(max(xs) + px, fx1)
    y0, y1 = max(min(ys) - py, fy0), min(max(ys) + py, fy1)
    if (x1 - x0) * (y1 - y0) >= ZOOM_AREA * (fx1 - fx0) * (fy1 - fy0):
        return None
    return (x0, x1), (y0, y1)


def _limit_label(v: RegionView) -> str:
    top = f"±{float(v.m[-1]):.3g} {v.units}"
    return f"M/F cap {top}" if v.at_cap else f"end of this step's M/F grid {top}"


def _cells(ax: Axes, v: RegionView) -> None:
    """One rectangle per run of certified points in each α column: every certified grid
    point is inside a drawn cell, and the edge of the cell's own colour keeps a cell a
    fraction of a pixel high visible on the full axes."""
    ea, em = _edges(v.alpha), _edges(v.m)
    boxes = []
    for i in np.nonzero(v.ok.any(axis=1))[0]:
        col = np.concatenate([[False], v.ok[i], [False]]).astype(int)
        starts, ends = np.nonzero(np.diff(col) == 1)[0], np.nonzero(np.diff(col) == -1)[0]
        for s, e in zip(starts, ends, strict=True):
            x0, x1, y0, y1 = ea[i], ea[i + 1], em[s], em[e]
            boxes.append([(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
    ax.add_collection(PolyCollection(boxes, facecolors=FACE, edgecolors=FACE, linewidths=0.6,
                                     zorder=2))


def _draw_panel(ax: Axes, v: RegionView, xlim: tuple[float, float],
                ylim: tuple[float, float], star: float = 14) -> list:
    """The certified cells, the admissible bar, the chosen wrench (a star ``star`` points
    wide) and (when the region reaches the end of the M/F grid) the dashed lines there;
    the legend's handles."""
    _cells(ax, v)
    handles: list = [Patch(facecolor=FACE, edgecolor=FACE,
                           label="certified at every state of the step (a cell per grid point)")]
    a, m = v.chosen
    if v.interval is not None:
        lo, hi = v.interval
        handles += ax.plot([a, a], [lo, hi], color=BAR, linewidth=2.5, zorder=6,
                           label=f"admissible M/F at the chosen α: {lo:.3g} to {hi:.3g} {v.units}")
    # hollow and above the cells: the cells under it stay visible; the bar is drawn over
    # it, as a short bar (the push's is a few hundredths of an inch) is smaller than the star
    # (the zoom panel's star is smaller still, for the same reason)
    handles += ax.plot([a], [m], marker="*", markersize=star, markerfacecolor="none",
                       markeredgecolor=STAR, markeredgewidth=1.6, linestyle="none", zorder=5,
                       label=f"chosen: {v.chosen_text}")
    if v.clipped:
        top = float(v.m[-1])
        for y in (top, -top):
            ax.axhline(y, color=LIMIT, linestyle="--", linewidth=1.1, zorder=3)
        handles.append(Line2D([], [], color=LIMIT, linestyle="--", linewidth=1.1,
                              label=_limit_label(v)))
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xlabel(f"α ({v.angle_label} from the peg axis)")
    ax.set_ylabel(f"M/F ({v.units})")
    return handles


def region_figure(v: RegionView) -> tuple[Figure, list[Axes]]:
    """The step's figure: the full grid, and beside it a zoom on the certified set when
    that set is small on the full axes (the dashed box on the left marks the zoom)."""
    zoom = _zoom_limits(v)
    fig, axes = plt.subplots(1, 2 if zoom else 1, figsize=(11.0 if zoom else 6.4, 5.0), squeeze=False)
    axes = list(axes[0])
    handles = _draw_panel(axes[0], v, *_full_limits(v))
    axes[0].set_title(f"{v.title}: certified wrenches", fontsize=9)
    if zoom is not None:
        (x0, x1), (y0, y1) = zoom
        axes[0].add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor="k",
                                    linestyle=":", linewidth=1.0, zorder=6))
        _draw_panel(axes[1], v, *zoom, star=10)
        axes[1].set_title("zoom on the certified set (the dotted box on the left)", fontsize=9)
    # below the axes, where it covers no part of the region
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.11, 1, 1))
    return fig, axes


def step_caption(v: RegionView) -> str:
    """The figure's one-line caption (report.yaml's ``figures`` and report.md)."""
    text = (f"{v.title}: the wrenches (α in {v.angle_label}, M/F in {v.units}) the exact damped "
            f"Coulomb model certifies at every state of the step (blue cells, one per grid "
            f"point), the admissible M/F at the chosen α (orange bar) and the chosen wrench "
            f"(red star), robust margin {v.margin:.3g} per unit load.")
    if _zoom_limits(v) is not None:
        text += " The right panel zooms in on the certified set (the dotted box on the left)."
    if v.clipped:
        top = f"±{float(v.m[-1]):.3g} {v.units}"
        why = ("the robot's M/F cap (max_moment_over_force)" if v.at_cap
               else "the end of the finer M/F grid this step is searched on")
        text += (f" The region is cut at M/F = {top} (dashed lines) by {why}, "
                 f"not by the mechanics.")
    return text


def step_figure(plan: ExactPlan, i: int, path: Path) -> str:
    """Draw step ``i``'s figure into ``path``; its caption."""
    v = step_view(plan, i)
    fig, _ = region_figure(v)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return step_caption(v)


def all_figures(plan: ExactPlan, folder: Path) -> list[dict]:
    """Draw every step's figure into ``folder``; ``[{file, caption}]``."""
    out = []
    for i in range(len(plan.steps or [])):
        name = f"step{i + 1}_region.png"
        out.append({"file": name, "caption": step_figure(plan, i, folder / name)})
    return out
