"""A minimal honest 3-D outcome rule (issue 11; the planar issue's branch owns the full one).

* ``inside_opening``: every bottom corner of the peg is below the rim (z < 0) and
  horizontally inside the opening ``[0, l'] x [0, w']`` (world = hole frame, metres).
* A 3-D trial is ``inserted`` only when the peg is inside the opening and the depth of
  its highest bottom corner is at least the goal depth, which for 3-D reports is at
  least half the peg's smaller width (:func:`goal_depth_3d`).
* ``contact lost`` only when the peg has no contact *and* is not inside the opening: a
  peg falling freely inside the hole has not lost the hole.
* A start is *in the planned configuration* when the perturbed, lowered start touches
  the hole only with the planned contacts' elements (:func:`start_matches`).
"""

from __future__ import annotations

import numpy as np

from planner.feasibility.sim.model import Geometry


def bottom_world(geom: Geometry, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    hx, hy = geom.peg_half
    loc = np.array([[sx * hx, sy * hy, -geom.L] for sx in (-1, 1) for sy in (-1, 1)])
    return p + loc @ R.T


def inside_opening(geom: Geometry, p: np.ndarray, R: np.ndarray) -> bool:
    if geom.kind != "spatial":
        return True
    v = bottom_world(geom, p, R)
    lp, wp = geom.opening
    return bool(np.all(v[:, 2] < 0) and np.all((v[:, 0] > 0) & (v[:, 0] < lp))
                and np.all((v[:, 1] > 0) & (v[:, 1] < wp)))


def goal_depth_3d(goal: float, peg_half: tuple[float, float]) -> float:
    """The honest 3-D goal depth: at least half the peg's smaller width."""
    return max(goal, min(peg_half))


def start_matches(names: set[str], planned: str | None) -> bool:
    """Whether the simulated start contacts ``names`` are the planned configuration's
    (``planned`` a configuration id, e.g. ``SE--/C00``); None or empty: no claim."""
    if not planned:
        return True
    want = {c.strip() for c in planned.split(",")}
    return bool(names) and names <= want
