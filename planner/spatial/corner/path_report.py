"""The report's ``path`` section of the corner-first plan: what the corner search of
:mod:`planner.spatial.corner.path` found (configurations, transitions with their
kinds, events, strategy steps, exact margins and score terms), the strategy steps
mapped onto it, the alternatives and the forbidden (wedging) states; and its
report.md table."""

from __future__ import annotations

import math

import numpy as np

from contacts.spec import SpatialSpec
from planner.spatial.corner.path import FREE, STEP_NAMES, PivotGraph, world_rotation
from planner.spatial.graph import node_id
from planner.spatial.graph.search import SearchResult


def _fits_down(spec: SpatialSpec, x: np.ndarray, depth: float) -> bool:
    """The peg at pose ``x`` pushed straight down ``depth`` (m): every bottom vertex, and
    each side edge where it crosses the rim, inside the opening (to 1e-9 of l)."""
    R = world_rotation(x)
    p = -R @ x[3:6] - np.array([0.0, 0.0, depth])
    tol = 1e-9 * spec.l
    a = R[:, 2]
    for sx in (-1, 1):
        for sy in (-1, 1):
            v = p + R @ np.array([sx * spec.l / 2, sy * spec.w / 2, -spec.L])
            pts = [v] + ([v + a * (-v[2] / a[2])] if v[2] < 0 else [])
            if any(q[0] < -tol or q[0] > spec.lp + tol or q[1] < -tol or q[1] > spec.wp + tol
                   for q in pts):
                return False
    return True


def path_section(spec: SpatialSpec, graph: PivotGraph, res: SearchResult, goal_depth: float,
                 weights: dict) -> dict:
    """The report's ``path``: the configurations the corner search found, each
    transition's kind, event, step and score terms, the strategy steps mapped onto the
    path, the alternatives and the forbidden (wedging) states.  Lengths in spec units."""
    sc = spec.scale

    def cid(c):
        return c or FREE

    # The module is now planner.spatial.corner.path; the report keeps the name it was first
    # written with, so that reports stay byte-identical across the rooms' renaming (issue 19).
    out = {"found_by": "k-best search of the configuration graph from the corner-first start "
                       "(planner.spatial.corner_path): each state moved by the damped Coulomb "
                       "mode of the strategy step active at its sensed pose, to the first event",
           "weights": dict(weights), "expansions": res.expansions,
           "forbidden": [{"transition": f"{cid(node_id(t.source))} -> {cid(node_id(t.target))}",
                          "kind": t.kind, "reason": why} for t, why in res.forbidden]}
    out["explored"] = [f"{cid(a)} -> {cid(b)} ({d['kind']})"
                       for a, b, d in sorted(graph.graph.edges(data=True))]
    if not res.paths:
        out.update(found=False, configurations=[], transitions=[], steps={},
                   why="no explored state reaches the free peg in the hole (the rule's motion "
                       "ends held, on the rim, or at an event the graph cannot continue)")
        return out
    best = res.paths[0]
    rows = []
    for t, s in zip(best.transitions, best.scores, strict=True):
        m = t.extra.get("margin")
        rows.append({"from": cid(node_id(t.source)), "to": cid(node_id(t.target)), "kind": t.kind,
                     "event": t.event, "steps_along_source": list(t.extra.get("steps_along", [])),
                     "step_at_target": t.extra.get("step"),
                     "margin": None if m is None or not math.isfinite(m) else float(m),
                     "margin_terms": {k: float(v) for k, v in t.extra.get("margin_terms", {}).items()
                                      if isinstance(v, float) and math.isfinite(v)},
                     "scores": {k: float(v) for k, v in s.items()}})
    confs = [cid(c) for c in best.configurations]
    steps: dict[str, list] = {n: [] for n in STEP_NAMES}
    for i, c in enumerate(confs):
        along = rows[i]["steps_along_source"] if i < len(rows) else ["free push"]
        for n in along:
            steps[n].append({"index": i, "configuration": c})
    last = best.transitions[-1].target_x
    out.update(found=True, configurations=confs, cost=float(best.cost), transitions=rows,
               steps=steps,
               goal={"configuration": FREE, "free_push_depth": float(goal_depth / sc),
                     "tilt_at_release": float(math.acos(min(1.0, world_rotation(last)[2, 2]))),
                     "fits_at_depth": bool(_fits_down(spec, last, goal_depth))},
               alternatives=[{"configurations": [cid(c) for c in p.configurations],
                              "cost": float(p.cost)} for p in res.paths[1:]])
    return out


def path_markdown(sec: dict | None, ang=lambda v: f"{v:.3g} rad") -> list[str]:
    """The report.md table "Path found by the search" (empty without a path); ``ang``
    writes an angle (rad) in the report's angle unit."""
    if not sec:
        return []
    if not sec.get("found"):
        return ["## Path found by the search", "",
                f"None: {sec.get('why', 'no path')}. Explored: "
                + ("; ".join(f"`{e}`" for e in sec.get("explored", [])) or "nothing") + ".", ""]
    lines = ["## Path found by the search", "",
             f"{sec['found_by'][0].upper()}{sec['found_by'][1:]}; cost {sec['cost']:.3g} "
             f"({sec['expansions']} expansions; {len(sec['forbidden'])} wedging state(s) "
             "forbidden).", "",
             "| # | configuration | entered by | strategy step(s) there | exact margin | score |",
             "|---|---|---|---|---|---|"]
    confs, rows = sec["configurations"], sec["transitions"]
    for i, c in enumerate(confs):
        along = rows[i]["steps_along_source"] if i < len(rows) else ["free push"]
        if i == 0:
            by, mg, sc = "start", "", ""
        else:
            r = rows[i - 1]
            by, sc = r["kind"], f"{r['scores']['total']:.3g}"
            mg = "free" if r["margin"] is None else f"{r['margin']:.3g}"
        lines.append(f"| {i} | `{c}` | {by} | {', '.join(along)} | {mg} | {sc} |")
    g = sec["goal"]
    lines += ["", f"Then the free push to the goal depth {g['free_push_depth']:.4g}: the peg, "
              f"released at a tilt of {ang(g['tilt_at_release'])}, "
              + ("fits straight down." if g["fits_at_depth"] else
                 "does not fit straight down: the walls must straighten it further on the way "
                 "(shown only by simulation)."), ""]
    return lines


__all__ = ["path_section", "path_markdown"]
