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
    """Unit quaternion (w, x, y, z) of a rotation matrix, w >= 0 (MuJoCo's order)."""
    from scipy.spatial.transform import Rotation

    q = Rotation.from_matrix(np.asarray(R, float)).as_quat(scalar_first=True)
    return q if q[0] >= 0 else -q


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
