"""The figures of a corner-first 3-D plan (matplotlib, Agg), drawn into the report folder:

* ``pivot.png``: the start, the peg leaning into the hole corner with its side edge on it,
  beside the peg at the pivot's switch tilt (the same contact point), over the opening;
* ``lean_vs_time.png``: the lean components the switches read, in a simulated run from
  the nominal start, with the switch thresholds and the step changes marked;
* ``verification_depth.png``: the depth of every verification trial over time (the
  verification's own trials, so the figure shows what the rate was measured on).

Lengths in the spec's unit, angles in its angle unit, time in seconds.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np

from contacts.spec import SpatialSpec
from contacts.units import Display
from planner.spatial.corner.strategy import CAPTIONS  # noqa: F401  (the report's captions)


def corner_figures(spec: SpatialSpec, report: dict, cp, results: list | None, folder: Path) -> list[str]:
    """Draw the figures that apply into ``folder``; their file names."""
    import importlib.util

    import matplotlib

    matplotlib.use("Agg")
    done = [_pivot(spec, report, cp, folder / "pivot.png")]
    if importlib.util.find_spec("mujoco") is not None:
        done.append(_lean(spec, report, cp, folder / "lean_vs_time.png"))
    if results:
        from planner.feasibility.sim.plots import depth_plot

        depth_plot(results, ["planner strategy"], min(spec.l, spec.w) / 2, spec.scale, spec.units,
                   folder / "verification_depth.png")
        done.append("verification_depth.png")
    return done


def _box(spec: SpatialSpec, p: np.ndarray, R: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """The peg's 12 edges at pose (p, R), world frame (m)."""
    v = {(sx, sy, sz): p + R @ np.array([sx * spec.l / 2, sy * spec.w / 2, -spec.L if sz < 0 else 0])
         for sx, sy, sz in itertools.product((-1, 1), repeat=3)}
    return [(v[a], v[b]) for a, b in itertools.combinations(v, 2)
            if sum(x != y for x, y in zip(a, b, strict=True)) == 1]


def _pivot(spec: SpatialSpec, report: dict, cp, dest: Path) -> str:
    import matplotlib.pyplot as plt

    from planner.spatial.corner.starts import CornerStart

    sc = spec.scale
    s = cp.start
    p0, R0, t = s.pose(spec)
    tilt1 = float(report["strategy"]["parameters"]["switch_1"])
    # the same contact point (t up the edge) at the switch tilt
    p1, R1, _ = CornerStart(s.corner, tilt1, t * math.sin(tilt1) / math.sqrt(2)).pose(spec)
    fig = plt.figure(figsize=(5.2, 4.6))
    ax = fig.add_subplot(projection="3d")
    ring = np.array([[0, 0, 0], [spec.lp, 0, 0], [spec.lp, spec.wp, 0], [0, spec.wp, 0], [0, 0, 0]])
    ax.plot(*(ring / sc).T, "k--", lw=0.8, label="opening")
    end = f"switch tilt {Display.of_spec(spec).ang(tilt1, 3)}"
    for (p, R), colour, label in (((p0, R0), "tab:blue", "start"), ((p1, R1), "tab:cyan", end)):
        for k, (a, b) in enumerate(_box(spec, p, R)):
            ax.plot(*(np.array([a, b]) / sc).T, color=colour, lw=1.0, label=label if k == 0 else None)
    pts = np.array([q for (p, R) in ((p0, R0), (p1, R1)) for e in _box(spec, p, R) for q in e]
                   + list(ring)) / sc
    ax.set_box_aspect(tuple(np.ptp(pts, axis=0)))  # equal scales: the peg's true shape
    ax.view_init(elev=22, azim=-60)
    ax.set_xlabel(f"x ({spec.units})")
    ax.set_ylabel(f"y ({spec.units})")
    ax.set_zlabel(f"z ({spec.units})")
    ax.set_title(f"corner {s.corner}, start tilt {Display.of_spec(spec).ang(s.tilt, 3)}", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(dest, dpi=110)
    plt.close(fig)
    return dest.name


def _lean(spec: SpatialSpec, report: dict, cp, dest: Path) -> str:
    """One run from the nominal start under the report's (final) parameters."""
    import matplotlib.pyplot as plt

    from planner.feasibility.sim.driver import Driver
    from planner.feasibility.sim.model import geometry
    from planner.feasibility.sim.refinement import steps_of
    from planner.feasibility.sim.settings import settings_from_spec
    from planner.spatial.corner.strategy import si_params

    par = dict(report["strategy"]["parameters"])
    params = si_params(par, spec.scale)
    goal = min(spec.l, spec.w) / 2
    dr = Driver(geometry(spec, goal), settings_from_spec(spec))
    dr.set_pose(*cp.start.pose(spec)[:2])
    res = dr.run(list(steps_of(params, spec)), goal, trace_lean=True)
    disp = Display.of_spec(spec)
    lean = np.array(res.trace.lean)
    t = np.array(res.trace.t)
    fig, ax = plt.subplots(figsize=(5.6, 3.4))
    for k, name in enumerate(("lean x", "lean y")):
        ax.plot(t, [disp.angle_value(abs(v)) for v in lean[:, k]], lw=1.0, label=f"|{name}|")
    for key, what in (("switch_1", "pivot ends (one below)"), ("switch_2", "re-aim ends (both below)")):
        ax.axhline(disp.angle_value(float(par[key])), ls="--", lw=0.8,
                   color="k" if key == "switch_1" else "gray",
                   label=f"{what}: {disp.ang(float(par[key]), 3)}")
    for i in range(1, len(res.trace.step)):
        if res.trace.step[i] != res.trace.step[i - 1]:
            ax.axvline(t[i], ls=":", lw=0.8, color="tab:red")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"lean ({disp.angle_label})")
    ax.set_title(f"nominal start: {res.status}", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(dest, dpi=110)
    plt.close(fig)
    return dest.name
