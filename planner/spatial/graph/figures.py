"""Figures of the 3-D report, after thesis Figs 3.28-3.32.

* ``config_space_paths.png`` (Figs 3.31-3.32): every candidate path in
  configuration space -- the peg's roll-pitch-yaw angles ``tx, ty, tz`` (in the
  spec's ``angle_units``, as every angle axis here)
  and the depth of its bottom-face centre below the rim (``z'``, spec length
  unit) against the state index, configuration changes marked (filled markers
  = a configuration's entry state, open = its event state), the chosen path
  drawn thick; and the chosen path's states projected on ``(tx, ty)`` with
  their error boxes (the ``+-eps`` box of the independent position parameters
  mapped to the angles through the rate Jacobian, linearized).
* ``strategy_step<k>.png`` (Figs 3.28-3.29): for strategy step ``k`` the
  breaking-contact regions of its segment's states superposed in the
  ``(alpha, beta)`` plane (one outline per state), their intersection shaded
  light, the part where all three moment intervals are non-empty (the
  Fig. 3.29 projection) shaded dark, the chosen ``(alpha, beta)`` a red star;
  and the ``Mx/F, My/F, Mz/F`` intervals against ``alpha`` at the chosen
  ``beta`` (each state's lower/upper surfaces, the common interval shaded,
  the chosen moment a red star).
* ``state_<ii>.png``: a 3-D drawing of each state of the chosen path in the
  hole frame (Fig. 3.9): the hole's rim rectangle and walls, the peg as a
  box from its bottom face up to the force point (the peg-frame origin), the
  contact points (red), and the applied force of the strategy step covering
  the state (arrow at the peg-frame origin; none if no step covers it).

Regions that a legend names are opaque (grey levels, or a hatched patch with an
opaque edge) and error boxes are outlines: translucent fills blend where they
overlap into colours no legend entry has.  The report.md captions are in
:func:`planner.spatial.graph.report_markdown.figure_caption`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from contacts.errors import InputError, MechanicsError  # noqa: E402
from contacts.spatial.kinematics import rpy_matrix  # noqa: E402
from contacts.spec import SpatialSpec  # noqa: E402
from contacts.units import Display  # noqa: E402
from planner.spatial.graph.states import rate_jacobian  # noqa: E402
from planner.spatial.thesis.strategy import MOMENTS, Step, intersect  # noqa: E402

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from planner.spatial.graph.route import PathPlan

COLORS = plt.rcParams["axes.prop_cycle"].by_key()["color"]
ANGLES = ("tx", "ty", "tz")


def _save(fig, path: Path) -> str:
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return path.name


def _to_hole(x: np.ndarray, pts_peg: np.ndarray) -> np.ndarray:
    """Peg-frame points (n x 3, metres) in hole coordinates: R' = C^T (R - R0)."""
    C = rpy_matrix(*x[:3])
    return (np.asarray(pts_peg) - x[3:6]) @ C


def depth(spec, x: np.ndarray) -> float:
    """z' of the peg's bottom-face centre (display units; negative = below the rim)."""
    return spec.to_display(float(_to_hole(x, np.array([[0.0, 0.0, -spec.L]]))[0, 2]))


# Error boxes wider than this (rad) in the path figure are linearizations near a kinematic
# singularity: drawn clipped and dashed, not as a region the peg can be in.
BOX_CAP = 0.25


def error_box(state, spec) -> np.ndarray | None:
    """Half-widths of (tx, ty, tz) for the +-eps box of the independent parameters."""
    eps = spec.uncertainty
    try:
        G = rate_jacobian(state.pose, state.independent)
    except (MechanicsError, InputError):
        return None
    steps = np.array([eps / spec.L if n in ANGLES else eps for n in state.independent])
    return np.abs(G[:3]) @ steps


# --------------------------------------------------------------------------- paths
def _path_panels(panels: list, plans: list[PathPlan], chosen_rank: int, spec: SpatialSpec,
                 disp: Display) -> None:
    """Angles and depth against the state index, one line per path (the chosen one thick, on top)."""
    for p in sorted(plans, key=lambda q: q.rank == chosen_rank):  # the chosen one on top
        chosen = p.rank == chosen_rank
        c = COLORS[(p.rank - 1) % len(COLORS)]
        idx = np.arange(len(p.states))
        vals = [[disp.angle_value(s.pose.x[k]) for s in p.states] for k in range(3)]
        vals.append([depth(spec, s.pose.x) for s in p.states])
        entry = np.array([k == 0 or p.states[k].config_id != p.states[k - 1].config_id
                          for k in idx])
        for (ax, _), v in zip(panels, vals, strict=True):
            v = np.asarray(v)
            ax.plot(idx, v, "-", color=c, lw=2.6 if chosen else 1.0, alpha=1 if chosen else 0.7,
                    label=f"path {p.rank}" + (" (chosen)" if chosen else ""))
            ax.plot(idx[entry], v[entry], "o", color=c, ms=6 if chosen else 4)
            ax.plot(idx[~entry], v[~entry], "o", mfc="none", color=c, ms=6 if chosen else 4)
        if chosen:
            for ax, _ in panels:
                for k in idx[entry][1:]:
                    ax.axvline(k - 0.5, color="0.7", lw=0.7, ls=":")
    for ax, lab in panels:
        ax.set_xlabel("state index")
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    panels[0][0].legend(fontsize=8)
    panels[3][0].axhline(0, color="k", lw=0.8)
    panels[3][0].text(0, 0, " rim", va="bottom", fontsize=8)


def _error_box_panel(ax: Axes, ch: PathPlan, chosen_rank: int, spec: SpatialSpec, disp: Display) -> None:
    """The chosen path's states on (tx, ty) with their linearized ±ε error boxes."""
    au = disp.angle_label
    txs = disp.angle_value(np.array([s.pose.x[0] for s in ch.states]))
    tys = disp.angle_value(np.array([s.pose.x[1] for s in ch.states]))
    # Near a kinematic singularity the linearized box is meaningless (it can span
    # hundreds of radians): boxes beyond the cap are drawn clipped, dashed and unfilled.
    cap = max(disp.angle_value(BOX_CAP), 0.5 * float(np.ptp(txs) + np.ptp(tys)))
    clipped = 0
    for k, s in enumerate(ch.states):
        c = COLORS[k % len(COLORS)]
        hw = error_box(s, spec)
        tx, ty = txs[k], tys[k]
        if hw is not None:
            hw = disp.angle_value(hw)
            big = bool(hw[0] > cap or hw[1] > cap)
            clipped += big
            w, h = min(hw[0], cap), min(hw[1], cap)
            # outlines, not fills: overlapping translucent boxes blend into other colours
            ax.add_patch(plt.Rectangle((tx - w, ty - h), 2 * w, 2 * h, fc="none", ec=c,
                                       lw=1.2, ls="-" if not big else "--"))
        ax.plot([tx], [ty], "o", color=c, ms=4)
        ax.annotate(str(k), (tx, ty), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.plot(txs, tys, "-", color="k", lw=0.8)
    ax.set_xlabel(f"tx, roll ({au})")
    ax.set_ylabel(f"ty, pitch ({au})")
    ax.set_title(f"chosen path {chosen_rank}: states and ±ε error boxes (linearized)"
                 + (f"; {clipped} near-singular, clipped at ±{cap:.2g} {au} (dashed)"
                    if clipped else ""), fontsize=8)
    pad = 1.2 * cap
    ax.set_xlim(txs.min() - pad, txs.max() + pad)
    ax.set_ylim(tys.min() - pad, tys.max() + pad)
    ax.grid(alpha=0.3)


def _entries_panel(ax: Axes, ch: PathPlan) -> None:
    """The state at which the chosen path enters each configuration, as text."""
    ax.axis("off")
    lines = []
    prev = None
    for k, s in enumerate(ch.states):
        if s.config_id != prev:
            lines.append(f"{k}: {s.config_id}")
            prev = s.config_id
    ax.text(0, 1, "chosen path, configuration entered at state:\n" + "\n".join(lines),
            va="top", family="monospace", fontsize=7.5, transform=ax.transAxes)


def paths_figure(plans, chosen_rank: int, spec, out: Path) -> str:
    """``config_space_paths.png``: every candidate path in configuration space."""
    disp = Display.of_spec(spec)
    au = disp.angle_label
    fig, axes = plt.subplots(2, 3, figsize=(14, 8))
    panels = [(axes[0, 0], f"tx, roll ({au})"), (axes[0, 1], f"ty, pitch ({au})"),
              (axes[0, 2], f"tz, yaw ({au})"),
              (axes[1, 0], f"bottom-centre depth z' ({spec.units})")]
    _path_panels(panels, plans, chosen_rank, spec, disp)
    ch = next(p for p in plans if p.rank == chosen_rank)
    _error_box_panel(axes[1, 1], ch, chosen_rank, spec, disp)
    _entries_panel(axes[1, 2], ch)
    fig.suptitle("Candidate paths in configuration space (cf. Figs 3.31–3.32); "
                 "filled = entry state, open = event state, dotted = configuration change",
                 fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "config_space_paths.png")


# --------------------------------------------------------------------------- strategy
def _regions_panel(ax: Axes, regs: list, step: Step, k: int, A: np.ndarray, B: np.ndarray,
                   mask: np.ndarray, ok: np.ndarray, wa: float, wb: float, lim: float, au: str) -> None:
    """Step ``k``'s breaking-contact regions in (α, β), their intersection and the chosen (α, β)."""
    if mask.any():
        ax.contourf(A, B, mask.astype(float), levels=[0.5, 1.5], colors=["0.85"])
    if ok.any():
        ax.contourf(A, B, ok.astype(float), levels=[0.5, 1.5], colors=["0.55"])
    handles = []
    for i, r in enumerate(regs):
        c = COLORS[i % len(COLORS)]
        idx = step.first + i
        if r.sectioned or not r.mask.any() or r.mask.all():
            lab = f"state {idx} ({'sectioned: at the wrench only' if r.sectioned else 'no outline'})"
        else:
            ax.contour(A, B, r.mask.astype(float), levels=[0.5], colors=[c], linewidths=1.3)
            lab = f"state {idx}"
        handles.append(plt.Line2D([], [], color=c, label=lab))
    handles += [plt.Rectangle((0, 0), 1, 1, fc="0.85", label="contacts kept by all"),
                plt.Rectangle((0, 0), 1, 1, fc="0.55", label="…and all M/F intervals non-empty")]
    ax.plot([wa], [wb], "r*", ms=13)
    handles.append(plt.Line2D([], [], color="r", marker="*", ls="", ms=10, label="chosen (α, β)"))
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel(f"α, force tilt from the peg axis ({au})")
    ax.set_ylabel(f"β, force azimuth ({au})")
    ax.set_title(f"step {k + 1}: breaking-contact regions (cf. Fig. 3.28)", fontsize=9)
    ax.legend(handles=handles, fontsize=6, loc="best", framealpha=0.5)


def _moment_panels(axes: np.ndarray, regs: list, step: Step, A: np.ndarray, B: np.ndarray,
                   lo: np.ndarray, hi: np.ndarray, ok: np.ndarray, wa: float, lim: float, disp: Display,
                   spec: SpatialSpec) -> None:
    """Mx/F, My/F, Mz/F against α at the chosen β: each state's surfaces and the common interval."""
    w = step.wrench
    au = disp.angle_label
    j = int(np.argmin(np.abs(B[0, :] - w.beta)))
    a = A[:, j]
    for m, name in enumerate(MOMENTS):
        ax = axes[m + 1]
        for i, r in enumerate(regs):
            if r.sectioned:
                continue
            c = COLORS[i % len(COLORS)]
            keep = r.mask[:, j]
            capv = float(np.max(np.abs(r.upper[m]))) * (1 - 1e-9)
            lo_i = np.where(keep & (r.lower[m, :, j] > -capv), r.lower[m, :, j], np.nan)
            hi_i = np.where(keep & (r.upper[m, :, j] < capv), r.upper[m, :, j], np.nan)
            ax.plot(a, lo_i, "--", color=c, lw=1)
            ax.plot(a, hi_i, "-", color=c, lw=1, label=f"state {step.first + i}")
        good = ok[:, j]
        # an opaque hatched band under the curves (a translucent one would tint them)
        ax.fill_between(a, lo[m, :, j], hi[m, :, j], where=good, facecolor="0.85",
                        edgecolor="0.35", hatch="..", lw=0.8, zorder=0, label="common interval")
        ax.plot([wa], [w.moments[m]], "r*", ms=12)
        ax.axvline(wa, color="r", lw=0.6, ls=":")
        cap = float(np.max(np.abs(regs[0].upper))) if regs else 1.0
        ax.set_ylim(-cap * 1.05, cap * 1.05)
        ax.set_xlim(-lim, lim)
        ax.set_xlabel(f"α ({au})")
        ax.set_ylabel(f"{name}/F ({spec.units})")
        ax.set_title(f"{name}/F vs α at β = {disp.ang(float(B[0, j]), 4)} (cf. Fig. 3.29)",
                     fontsize=9)
        ax.grid(alpha=0.3)


def strategy_figure(p, k: int, A, B, spec, out: Path) -> str:
    """``strategy_step<k>.png``: step ``k``'s regions in (α, β) and its M/F intervals."""
    step = p.steps[k]
    regs = p.regions[step.first:step.last + 1]
    w = step.wrench
    mask, lo, hi, ok = intersect(regs)
    disp = Display.of_spec(spec)
    au = disp.angle_label
    A, B = disp.angle_value(A), disp.angle_value(B)
    lim = disp.angle_value(math.pi / 2)
    wa, wb = disp.angle_value(w.alpha), disp.angle_value(w.beta)
    fig, axes = plt.subplots(1, 4, figsize=(17, 4.6))
    _regions_panel(axes[0], regs, step, k, A, B, mask, ok, wa, wb, lim, au)
    _moment_panels(axes, regs, step, A, B, lo, hi, ok, wa, lim, disp, spec)
    axes[1].legend(fontsize=6.5, loc="lower left")
    fig.suptitle(f"Strategy step {k + 1}, states {step.first}..{step.last}: α = "
                 f"{disp.ang(w.alpha, 4)}, β = {disp.ang(w.beta, 4)}, M/F = ({w.moments[0]:.3f}, "
                 f"{w.moments[1]:.3f}, {w.moments[2]:.3f}) {spec.units}, margin {w.margin:.3g} "
                 f"{spec.units}\n"
                 "M/F panels: solid = upper surface, dashed = lower surface (a one-sided bound "
                 "at the ±cap is not drawn), shaded = common interval", fontsize=10)
    fig.tight_layout()
    return _save(fig, out / f"strategy_step{k + 1}.png")


# --------------------------------------------------------------------------- 3-D states
def _box_faces(spec, H: float) -> list[np.ndarray]:
    hl, hw = spec.l / 2, spec.w / 2
    z0, z1 = -spec.L, -spec.L + H
    v = np.array([[sx * hl, sy * hw, z] for z in (z0, z1) for sx, sy in
                  ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    quads = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    return [v[list(q)] for q in quads]


def _draw_hole(ax: Axes, spec: SpatialSpec, D: float) -> tuple[np.ndarray, np.ndarray]:
    """The hole's rim, the surface around it and its walls ``D`` deep; (rim, outer) in metres."""
    to = spec.to_display
    lp, wp = spec.lp, spec.wp
    m = 0.35 * max(lp, wp)
    rim = np.array([[0, 0, 0], [lp, 0, 0], [lp, wp, 0], [0, wp, 0], [0, 0, 0]])
    ax.plot(*to(rim).T, color="k", lw=1.6)
    outer = np.array([[-m, -m, 0], [lp + m, -m, 0], [lp + m, wp + m, 0], [-m, wp + m, 0],
                      [-m, -m, 0]])
    ax.plot(*to(outer).T, color="0.6", lw=0.8)
    walls = []
    for a, b in ((0, 1), (1, 2), (2, 3), (3, 0)):
        walls.append(np.array([rim[a], rim[b], rim[b] - [0, 0, D], rim[a] - [0, 0, D]]))
    ax.add_collection3d(Poly3DCollection([to(wl) for wl in walls], facecolor="0.75",
                                         edgecolor="0.45", alpha=0.25, lw=0.6))
    return rim, outer


def _draw_force(ax: Axes, p: PathPlan, i: int, x: np.ndarray, spec: SpatialSpec, disp: Display,
                origin: np.ndarray) -> tuple[np.ndarray | None, str]:
    """The covering step's force as an arrow to the peg-frame origin: (its tail or None, title words)."""
    to = spec.to_display
    step = next((st for st in p.steps if st.first <= i <= st.last), None)
    if step is None:
        return None, "no strategy step covers this state"
    w = step.wrench
    F = np.array([math.sin(w.alpha) * math.cos(w.beta), math.sin(w.alpha) * math.sin(w.beta),
                  -math.cos(w.alpha)])
    Fh = rpy_matrix(*x[:3]).T @ F
    Lf = 0.6 * to(spec.L)
    tail = origin - Fh * Lf
    ax.quiver(*tail, *(Fh * Lf), color="darkred", lw=2, arrow_length_ratio=0.2)
    return tail, (f"force α = {disp.ang(w.alpha, 4)}, β = {disp.ang(w.beta, 4)} "
                  f"(step {p.steps.index(step) + 1})")


def state_figure(p, i: int, spec, out: Path) -> str:
    """``state_<ii>.png``: state ``i`` of the chosen path drawn in the hole frame."""
    s = p.states[i]
    x = s.pose.x
    to = spec.to_display
    disp = Display.of_spec(spec)
    H = spec.L
    fig = plt.figure(figsize=(6.4, 6.0))
    ax = fig.add_subplot(projection="3d")
    D = 0.5 * spec.L
    rim, outer = _draw_hole(ax, spec, D)
    faces = [to(_to_hole(x, f)) for f in _box_faces(spec, H)]
    ax.add_collection3d(Poly3DCollection(faces, facecolor="tab:blue", edgecolor="navy",
                                         alpha=0.35, lw=0.9))
    try:
        cp = to(np.asarray(s.pose.points_hole()))
        ax.scatter(*cp.T, color="red", edgecolor="k", s=45, depthshade=False, zorder=10,
                   label="contact points")
    except (MechanicsError, InputError, ValueError):
        pass
    origin = to(_to_hole(x, np.zeros((1, 3)))[0])
    tail, force = _draw_force(ax, p, i, x, spec, disp, origin)
    ax.scatter(*origin, color="k", s=12)
    pts = np.vstack([np.vstack(faces), to(outer), to(rim) - [0, 0, to(D)]]
                    + ([tail[None, :]] if tail is not None else []))
    lo_, hi_ = pts.min(axis=0), pts.max(axis=0)
    c = (lo_ + hi_) / 2
    r = 0.5 * float(np.max(hi_ - lo_))
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=22, azim=-58)
    ax.set_xlabel(f"x' ({spec.units})")
    ax.set_ylabel(f"y' ({spec.units})")
    ax.set_zlabel(f"z' ({spec.units})")
    ax.set_title(f"state {i} ({s.role}): {s.config_id}\n"
                 f"tx, ty, tz = {disp.ang(x[0], 4)}, {disp.ang(x[1], 4)}, {disp.ang(x[2], 4)}; "
                 f"{force}", fontsize=8.5)
    fig.tight_layout()
    return _save(fig, out / f"state_{i:02d}.png")


def all_figures(plans, chosen, spec, A, B, out: Path) -> list[str]:
    """Write every figure into ``out``; return their file names (report order)."""
    names = [paths_figure(plans, chosen.rank, spec, out)]
    for k in range(len(chosen.steps)):
        names.append(strategy_figure(chosen, k, A, B, spec, out))
    for i in range(len(chosen.states)):
        names.append(state_figure(chosen, i, spec, out))
    return names


__all__ = ["all_figures", "paths_figure", "strategy_figure", "state_figure", "depth",
           "error_box"]
