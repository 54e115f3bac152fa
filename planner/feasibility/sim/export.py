"""The simulated set-up as a MuJoCo MJCF file (``chamferless export --mjcf``):
exactly the model ``simulate`` runs (:func:`planner.feasibility.sim.model.model_xml`),
plus a keyframe ``start`` that puts the peg at the report's nominal start pose,
so that MuJoCo's viewer opens on the start of the strategy.  SI units, world
frame as in the simulation (hole opening in the plane z = 0, the cavity below).
"""

from __future__ import annotations

import math

import numpy as np

from planner.feasibility.sim.model import geometry, model_xml
from planner.feasibility.sim.settings import settings_from_spec


def quaternion_of(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    t = np.trace(R)
    if t > 0:
        s = 2 * math.sqrt(t + 1)
        q = [s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2 * math.sqrt(1 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0] * 4
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = s / 4
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q) * (1 if q[0] >= 0 else -1)


def start_qpos(kind: str, p: np.ndarray, R: np.ndarray) -> list[float]:
    """The joint positions of a peg pose, in the model's joint order (as the driver sets them)."""
    if kind == "planar":
        return [float(p[0]), float(p[2]), math.atan2(R[0, 2], R[0, 0])]
    return [*map(float, p), *map(float, quaternion_of(np.asarray(R)))]


def mjcf(rep) -> str:
    """The MJCF text of a loaded plan report (:func:`report_io.load_report`)."""
    geom = geometry(rep.spec, rep.goal_depth)
    xml = model_xml(geom, settings_from_spec(rep.spec))
    qpos = " ".join(f"{v:.12g}" for v in start_qpos(rep.kind, *rep.start))
    key = f'  <keyframe>\n    <key name="start" qpos="{qpos}"/>\n  </keyframe>\n'
    head = (f"<!-- chamferless: {rep.spec.name or rep.kind} set-up from {rep.path.name}; "
            "SI units; keyframe 'start' is the report's nominal start pose -->\n")
    return head + xml.replace("</mujoco>", key + "</mujoco>")
