"""The 3-D side of the simulation: start pose from a spatial report, pose angles, diagnosis.

Thesis convention (:mod:`contacts.spatial.kinematics`): the hole moves around
the peg, a hole point R' is the peg point R = C R' + R0 with
C = ROT(z', tz) ROT(y', ty) ROT(x', tx).  The simulation's world is the hole
frame, so the peg's force point is at p = -C^T R0 and its axes are the
columns of C^T.
"""

from __future__ import annotations

import math

import numpy as np

from contacts.errors import InputError
from contacts.spatial.kinematics import rpy_matrix
from planner.feasibility.sim.diagnose import wedged_pairs


def pose_from_thesis(tx, ty, tz, R0) -> tuple[np.ndarray, np.ndarray]:
    C = rpy_matrix(tx, ty, tz)
    return -C.T @ np.asarray(R0, float), C.T.copy()


def rpy_of(R: np.ndarray) -> dict:
    """Thesis angles and R0 (metres) of a world pose's rotation (peg axes = columns of R)."""
    C = R.T
    ty = -math.asin(max(-1.0, min(1.0, C[2, 0])))
    return {"tx": math.atan2(C[2, 1], C[2, 2]), "ty": ty, "tz": math.atan2(C[1, 0], C[0, 0])}


def spatial_start(data: dict, spec) -> tuple[tuple[np.ndarray, np.ndarray], dict]:
    ic = data.get("initial_condition")
    pose = ic.get("pose") if isinstance(ic, dict) else None
    keys = ("tx", "ty", "tz", "Rx", "Ry", "Rz")
    if not isinstance(pose, dict) or any(not isinstance(pose.get(k), (int, float)) for k in keys):
        raise InputError("initial_condition.pose", pose, f"must give numbers {', '.join(keys)}")
    R0 = np.array([pose["Rx"], pose["Ry"], pose["Rz"]], float) * spec.scale
    return pose_from_thesis(pose["tx"], pose["ty"], pose["tz"], R0), {
        "configuration": ic.get("configuration"), **{k: float(pose[k]) for k in keys}}


def diagnose_spatial(run: dict, spec) -> dict:
    names = run["contacts"]
    out = {"outcome": run["outcome"], "depth": spec.to_display(run["depth"]), "contacts": names,
           "final_pose": run["final_pose"]}
    wedges = wedged_pairs(run["contact_points"], spec.mu)
    if run["outcome"] == "jammed" and wedges:
        out["assumption"] = "wedging (§2.2.2)"
        out["evidence"] = (f"{len(wedges)} pair(s) of opposed contacts with the connecting line inside "
                           f"both friction cones (mu = {spec.mu}): "
                           + ", ".join(f"({names_of(run, i)}, {names_of(run, j)})" for i, j in wedges[:3]))
    elif run["outcome"] == "jammed":
        out["assumption"] = "sufficiency of the delta test"
        out["evidence"] = ("the static-hold LP holds the active wrench on the final contacts "
                           f"{names} although the planner's delta test chose it to slide")
    else:
        out["assumption"] = "discrete-state assumption (§3.2.1.5)"
        out["evidence"] = (f"{run['outcome']} with contacts {names}: the peg left the planned "
                           "states between the discrete states the planner checked")
    return out


def names_of(run: dict, i: int) -> str:
    p = run["contact_points"][i]
    return f"({p[0]:.4g}, {p[1]:.4g}, {p[2]:.4g}) m"
