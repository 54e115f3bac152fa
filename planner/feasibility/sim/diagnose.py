"""Where a simulated strategy failed, and which modelling assumption that points at.

For every failed trial of the planner's strategy: the final state (pose,
depth, contact set) and, for the planar model, the configuration the
contact set matches.  The failure is attributed to one of the thesis's
modelling assumptions:

* ``wedging (§2.2.2)`` - two of the final contacts are on opposite walls and
  the line joining them lies inside both friction cones: the contacts can
  hold each other whatever the applied wrench (the planner does not model
  wedging);
* ``discrete-state assumption (§3.2.1.5)`` - the configuration is on the
  planned path (or its contact set is one the planner did not expect), and
  the dense certification at that exact state fails a test although the
  planner's discrete states all passed;
* ``sufficiency of the delta test`` - the state satisfies the thesis's
  conditions (delta >= 0, f >= 0 on the impending-motion boundary) but the
  static-hold LP finds holding forces, or the exact sliding mode breaks a
  contact: the delta test said "slides" and the peg did not.
"""

from __future__ import annotations

import math

import numpy as np

from contacts import ids
from contacts.errors import MechanicsError
from contacts.planar.model import CONFIGS, planar_state, tilt_range


def wedged_pairs(points_normals: list[list[float]], mu: float) -> list[tuple[int, int]]:
    """Pairs of contacts (peg frame) whose connecting line lies inside both cones."""
    half = math.atan(mu)
    out = []
    pn = [(np.array(x[:3]), np.array(x[3:6])) for x in points_normals]
    for i in range(len(pn)):
        for j in range(i + 1, len(pn)):
            (pi, ni), (pj, nj) = pn[i], pn[j]
            d = pj - pi
            L = np.linalg.norm(d)
            if L < 1e-9 or ni @ nj > -0.2:  # only contacts facing each other
                continue
            d /= L
            ai = math.acos(max(-1.0, min(1.0, float(ni @ d))))  # force at i pushes toward j
            aj = math.acos(max(-1.0, min(1.0, float(-nj @ d))))
            if ai <= half and aj <= half:
                out.append((i, j))
    return out


def planar_configuration(names: list[str]) -> str | None:
    pairs = {tuple(n.split(ids.PAIR)) for n in names}
    for label, info in CONFIGS.items():
        if set(info.contacts) == pairs:
            return label
    return None


def diagnose_planar(run: dict, spec, path_configs: list[str], wrench: tuple[float, float]) -> dict:
    from planner.feasibility.check.planar import evaluate_state, failed_tests

    names = run["contacts"]
    label = planar_configuration(names)
    pose = run["final_pose"]
    tilt = abs(pose["tilt"])
    out = {"outcome": run["outcome"], "depth": spec.to_display(run["depth"]),
           "tilt": pose["tilt"], "contacts": names, "configuration": label}
    wedges = wedged_pairs(run["contact_points"], spec.mu)
    if run["outcome"] == "jammed" and wedges:
        pts = run["contact_points"]
        out["assumption"] = "wedging (§2.2.2)"
        out["evidence"] = (f"contacts {names} include a pair on opposite walls whose connecting line "
                           f"lies inside both friction cones (mu = {spec.mu}): "
                           + ", ".join(f"({_nm(pts, i, names)}, {_nm(pts, j, names)})" for i, j in wedges))
        return out
    exact = None
    if label is not None:
        lo, hi = tilt_range(label, spec)
        try:
            st = planar_state(label, min(max(tilt, lo), hi), spec)
            exact = evaluate_state(st, spec, *wrench)
        except MechanicsError:
            exact = None
    if exact is not None:
        bad = failed_tests(exact)
        # A margin the test cannot bound (no hold LP solution: inf) is written as null: the
        # report writer accepts finite numbers only.
        out["tests_at_state"] = {k: (v if v is None or math.isfinite(v) else None)
                                 for k, v in exact.items()}
        thesis_ok = exact["delta"] is not None and exact["delta"] >= 0
        if label in path_configs and bad and thesis_ok:
            out["assumption"] = "sufficiency of the delta test"
            out["evidence"] = (f"at {label}@{tilt:.4g} the thesis's delta = {exact['delta']:.3g} >= 0 "
                               f"(slides), but the exact tests fail: {bad}")
        else:
            out["assumption"] = "discrete-state assumption (§3.2.1.5)"
            out["evidence"] = (f"final contacts form configuration {label} at tilt {tilt:.4g}"
                               + (" (on the planned path)" if label in path_configs
                                  else f" (not on the planned path {path_configs})")
                               + (f"; tests failing there: {bad}" if bad else ""))
    else:
        out["assumption"] = "discrete-state assumption (§3.2.1.5)"
        out["evidence"] = (f"final contact set {names} is not a configuration of the planned "
                           f"path {path_configs}: the peg left the planned states between them")
    return out


def _nm(pts, i, names):
    return f"contact {i} at ({pts[i][0]:.4g}, {pts[i][2]:.4g}) m"
