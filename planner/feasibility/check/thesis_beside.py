"""The thesis's verdict beside the exact one, on the corner-first pivot (issue 11).

The corner-first 3-D strategy's pivot is certified by the exact damped Coulomb mode
(:func:`planner.spatial.corner.starts.pivot_margin`).  This module asks the thesis's own
question at the same poses and the same wrench: the δ test of formulation (a), eq. 3.66
(:func:`planner.feasibility.check.spatial.evaluate_state`, smallest per-row δ), for the
motion the exact mode says the peg makes (its parameter rates, from
:func:`planner.feasibility.check.spatial.lcp_sliding`).  δ ≥ 0 is the thesis's
necessary condition for impending sliding; where its rows are not defined (a one-contact
state whose statics has no δ row) the pose is counted as undefined.
"""

from __future__ import annotations

import numpy as np

from planner.feasibility.check.spatial import evaluate_state, lcp_sliding


def thesis_beside_pivot(spec, poses: list, rule, C: np.ndarray) -> dict:
    """δ at each pivot pose ((R, pose) of :func:`planner.spatial.corner.starts.pivot_poses`) under
    ``rule`` (a :class:`planner.policy.pose.PoseRule`, metres); moments in the spec's
    display unit as everywhere in the 3-D check."""
    deltas: list[float | None] = []
    sticking = 0
    for R, pose in poses:
        f, m = rule.wrench(R)
        W = np.concatenate([f, m / spec.scale])
        ind = ("tx", "ty", "tz", pose.config.unknowns[6])
        mode = lcp_sliding(pose, {n: 1.0 for n in ind}, spec, W, C)
        if all(s == "stick" for s in mode["states"]):
            # The thesis's statics gives each contact's friction along its sliding velocity:
            # with the contact at rest there is no δ row to evaluate.
            sticking += 1
            deltas.append(None)
            continue
        ev = evaluate_state(pose, mode["rates"], {}, spec, W, C)
        deltas.append(None if ev.get("delta") is None else float(ev["delta"]))
    defined = [d for d in deltas if d is not None]
    if not defined and sticking == len(deltas):
        verdict = ("not applicable: in the exact mode the corner contact sticks at every pivot "
                   "pose (the edge pivots in the corner without sliding), and the thesis's δ test "
                   "presumes sliding contacts, so it can neither accept nor reject this step")
    elif not defined:
        verdict = "undefined (no δ row at any pivot pose)"
    elif all(d >= 0 for d in defined):
        verdict = "passes (δ ≥ 0 wherever defined)"
    else:
        verdict = "fails (δ < 0 at some pivot pose)"
    return {"test": "thesis delta (formulation (a), eq. 3.66) at the exact mode's motion",
            "poses": len(deltas), "sticking": sticking, "defined": len(defined),
            "negative": sum(1 for d in defined if d < 0),
            "delta_min": min(defined) if defined else None, "verdict": verdict}
