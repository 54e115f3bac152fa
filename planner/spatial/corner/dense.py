"""The pivot certified densely: the exact damped Coulomb mode at many tilts of the pivot.

The start search (:mod:`planner.spatial.corner.starts`) compares rules at 3 tilts; the plan's
final rule and ``chamferless check`` re-solve it at ``n`` tilts from the start's down to
the switch tilt (with the orientation-uncertainty box of :func:`pivot_rotations`).  Two
kinds of pose do not pass:

* **refuted**: the peg is in the corner contact and a test of
  :func:`planner.spatial.corner.starts.pose_margin` fails (a contact breaks, the corner
  slides down, the peg does not turn upright) -- the mechanics says the step fails;
* **another contact**: the peg turning about its sticking corner would pass through the
  hole's material (a bottom corner reaches the far wall), so another contact is made
  there; the one-contact model says nothing of those tilts, which are left to
  simulation as the re-aim and the push are.

Tilts in rad; margins per unit force (lengths in the spec's unit).
"""

from __future__ import annotations

import math

import numpy as np

from contacts.errors import MechanicsError
from contacts.spec import SpatialSpec
from planner.policy.pose import PoseRule
from planner.spatial.corner.starts import CornerStart, config_pose, pivot_rotations, pose_margin

TERMS = ("normal", "edge", "righting", "margin")
PLAN_TILTS = 25  # tilts of the plan's own dense pivot check (check's default is 100)


def dense_pivot(spec: SpatialSpec, start: CornerStart, unc: float, switch: float, rule: PoseRule,
                C: np.ndarray, n: int, progress=None) -> dict:
    """Every pivot pose's margins: the minima, the first refuted pose, and the range of
    tilts where another contact is made."""
    _, _, t = start.pose(spec)
    rots = pivot_rotations(spec, start, unc, switch, n)
    low = dict.fromkeys(TERMS, math.inf)
    refuted, elsewhere = None, []
    for i, (tilt, R) in enumerate(rots):
        try:
            pm = pose_margin(spec, config_pose(spec, start.corner, R, t), R, rule, C)
        except MechanicsError:
            elsewhere.append(tilt)
            continue
        failed = ["contact"] if pm is None else [k for k in TERMS[:3] if pm.get(k, math.inf) <= 0]
        for k in TERMS:
            low[k] = -math.inf if pm is None else min(low[k], pm.get(k, math.inf))
        if failed and refuted is None:
            refuted = {"state": f"pose {i}", "tilt": tilt, "failed": failed}
        if progress is not None:
            progress(i + 1, len(rots))
    out = {"states_checked": len(rots), "in_model": len(rots) - len(elsewhere),
           "certified": refuted is None and not elsewhere, "refuted": refuted is not None,
           "first_failure": refuted, "margins": {k: _word(v) for k, v in low.items()},
           "other_contact_tilts": [min(elsewhere), max(elsewhere)] if elsewhere else None}
    out["certified_down_to"] = _down_to(rots, refuted, elsewhere)
    return out


def _down_to(rots, refuted, elsewhere) -> float:
    """The smallest tilt (rad) down to which every pose from the start's passes (the
    poses run from the start's tilt down)."""
    bad = list(elsewhere) + ([refuted["tilt"]] if refuted else [])
    stop = max(bad, default=-math.inf)
    ok = [tilt for tilt, _ in rots if tilt > stop]
    return float(min(ok)) if ok else float(rots[0][0])


def _word(v: float):
    """A margin as report.yaml keeps it: a number, or a word where it is unbounded."""
    if np.isfinite(v):
        return float(v)
    return "unbounded" if v > 0 else "fails (a contact breaks)"


def pivot_sentence(d: dict, ang=lambda v: f"{v:.3g} rad") -> str:
    """What the dense pivot check says, in one sentence (for the status and the check)."""
    if d["refuted"]:
        ff = d["first_failure"]
        return f"the mechanics refutes the pivot at tilt {ang(ff['tilt'])} ({', '.join(ff['failed'])})"
    if d["certified"]:
        return f"the pivot is certified by the mechanics at all {d['states_checked']} poses"
    lo, hi = d["other_contact_tilts"]
    return (f"the pivot is certified by the mechanics from the start down to tilt "
            f"{ang(d['certified_down_to'])}; at tilts {ang(lo)} to {ang(hi)} a bottom corner "
            "reaches the far wall, so another contact is made, which the one-contact model "
            "does not cover (simulation only there)")
