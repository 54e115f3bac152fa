"""Solver-independent geometry of a simulated pose: penetration, lift-off, depth, poses.

World frame as in :mod:`planner.feasibility.sim.model` (the hole frame; z up).  A peg
pose is ``(p, R)``: ``p`` the force point (peg-frame origin) in the world,
``R`` the 3 x 3 matrix whose columns are the peg axes in the world.

The penetration depth is computed from the spec's boxes with the separating
axis theorem (15 axes of two boxes: exact minimum translation distance), so
it checks MuJoCo's contact solver without using anything MuJoCo computed
except the peg's pose.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from contacts.planar.model import PlanarState
from planner.feasibility.sim.model import Geometry

_SIGNS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))


def box_vertices(centre: np.ndarray, half: np.ndarray, R: np.ndarray | None = None,
                 p: np.ndarray | None = None) -> np.ndarray:
    """8 x 3 vertices of the box (centre, half) given in a frame (p, R) (identity if None)."""
    local = centre + _SIGNS * half
    if R is None:
        return local
    return p + local @ R.T


def sat_depth(va: np.ndarray, axes_a: np.ndarray, vb: np.ndarray, axes_b: np.ndarray) -> float:
    """Penetration depth of two boxes (vertices and axes); 0 if they are separate."""
    cr = np.cross(axes_a[:, None, :], axes_b[None, :, :]).reshape(-1, 3)
    n = np.linalg.norm(cr, axis=1)
    axes = np.vstack([axes_a, axes_b, cr[n > 1e-9] / n[n > 1e-9, None]])
    pa, pb = va @ axes.T, vb @ axes.T
    overlap = np.minimum(pa.max(0), pb.max(0)) - np.maximum(pa.min(0), pb.min(0))
    return float(max(0.0, overlap.min()))


_BOXES: dict = {}


def _hole_boxes(geom: Geometry) -> tuple[np.ndarray, np.ndarray]:
    """Centres and half sizes (k x 3) of the hole's boxes, cached per geometry."""
    if geom not in _BOXES:
        boxes = geom.hole_boxes()
        _BOXES[geom] = (np.array([c for _, c, _ in boxes]), np.array([h for _, _, h in boxes]))
    return _BOXES[geom]


def penetration(geom: Geometry, p: np.ndarray, R: np.ndarray) -> float:
    """Largest penetration depth (m) of the peg into any solid of the hole.

    The separating-axis test of :func:`sat_depth` for all hole boxes at once,
    with every box's projection onto an axis ``a`` written in closed form
    (centre ``c . a``, half-width ``sum_k h_k |a . e_k|``) instead of from
    its vertices: the same intervals, hence the same depth.
    """
    centre, half = geom.peg_box_local()
    cb, hb = _hole_boxes(geom)
    e = np.eye(3)
    cr = np.cross(e[:, None, :], R.T[None, :, :]).reshape(-1, 3)
    n = np.linalg.norm(cr, axis=1)
    good = n > 1e-9
    axes = np.vstack([e, R.T, cr[good] / n[good, None]])  # m x 3
    cp = (p + R @ centre) @ axes.T  # m
    rp = np.abs(axes @ R) @ half  # m: peg half-widths along each axis
    cbp = cb @ axes.T  # k x m
    rbp = hb @ np.abs(axes.T)  # k x m
    overlap = np.minimum(cp + rp, cbp + rbp) - np.maximum(cp - rp, cbp - rbp)
    return float(max(0.0, overlap.min(axis=1).max()))


def penetration_reference(geom: Geometry, p: np.ndarray, R: np.ndarray) -> float:
    """:func:`penetration` from the boxes' vertices, one box at a time (for the tests)."""
    centre, half = geom.peg_box_local()
    vp = box_vertices(centre, half, R, p)
    eye = np.eye(3)
    return max(sat_depth(vp, R.T, box_vertices(c, h), eye) for _, c, h in geom.hole_boxes())


def lift_to_contact(geom: Geometry, p: np.ndarray, R: np.ndarray, gap: float = 0.0,
                    iterations: int = 80) -> np.ndarray:
    """Raise the peg along world z until it just stops penetrating (plus ``gap``).

    ``iterations`` bisection steps over (peg length + depth): 80 reaches the last bit
    of a double (the simulation's starts); 30 resolves 1e-9 of it, enough to classify
    a start (:mod:`planner.feasibility.sim.coverage`)."""
    up = np.array([0.0, 0.0, 1.0])
    if penetration(geom, p, R) == 0.0:
        # Lower it onto the hole instead, so that the trial starts in contact.
        lo, hi = 0.0, geom.peg_length + geom.depth
        if penetration(geom, p - hi * up, R) == 0.0:
            return p
        for _ in range(iterations):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if penetration(geom, p - mid * up, R) == 0.0 else (lo, mid)
        return p - lo * up + gap * up
    lo, hi = 0.0, geom.peg_length + geom.depth
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if penetration(geom, p + mid * up, R) == 0.0 else (mid, hi)
    return p + hi * up + gap * up


def bottom_corners(geom: Geometry) -> np.ndarray:
    """The peg's four bottom corners in the peg frame (4 x 3)."""
    hx, hy = geom.peg_half
    return np.array([[sx * hx, sy * hy, -geom.L] for sx in (-1, 1) for sy in (-1, 1)])


def bottom_vertices(geom: Geometry, p: np.ndarray, R: np.ndarray) -> np.ndarray:
    """The peg's four bottom corners in the world (hole) frame at pose (p, R)."""
    return p + bottom_corners(geom) @ R.T


def depth(geom: Geometry, p: np.ndarray, R: np.ndarray) -> float:
    """Depth below the rim of the peg's highest bottom corner (m; < 0 above the rim)."""
    return float(-bottom_vertices(geom, p, R)[:, 2].max())


# ----------------------------------------------------------------------------- planar poses
def planar_pose_world(x: float, y: float, signed_tilt: float) -> tuple[np.ndarray, np.ndarray]:
    """Planar hole-frame pose (x', y', signed CCW tilt) -> world (p, R).

    The planar plane (x', y') is world (x, z); a CCW tilt in the plane is a
    rotation about world -y, i.e. hinge angle q = -signed_tilt about +y.
    """
    q = -signed_tilt
    c, s = math.cos(q), math.sin(q)
    R = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    return np.array([x, 0.0, y]), R


def planar_qpos(x: float, y: float, signed_tilt: float) -> np.ndarray:
    return np.array([x, y, -signed_tilt])


def planar_state_world(state: PlanarState) -> tuple[np.ndarray, np.ndarray]:
    return planar_pose_world(*state.pose)


def planar_from_world(p: np.ndarray, R: np.ndarray) -> tuple[float, float, float]:
    """World (p, R) -> planar (x', y', signed CCW tilt)."""
    q = math.atan2(R[0, 2], R[0, 0])
    return float(p[0]), float(p[2]), -q


# ----------------------------------------------------------------------------- start classification
def start_configuration(geom: Geometry, p: np.ndarray, R: np.ndarray) -> str:
    """Which configuration family a (lifted-to-contact) start pose belongs to.

    Planar, by where the peg's bottom corners are (hole frame, tolerance 5 % of
    the clearance), with the thesis's labels (unprimed: the peg's top leans
    right, VR lowest):

    * ``3`` - the lowest corner below the rim inside the opening, the other above
      it: the tilted start of the plan, and its one-point neighbours (FR/CR, which
      the drop brings into 3, and FB/CL left of 3, configuration 4, which the bottom
      slide brings back when the plan has one: docs/planar.md);
    * ``1`` / ``7`` - the lowest corner resting on the top surface right / left of
      the opening;
    * ``inside`` - both bottom corners below the rim inside the opening;
    * primed labels for the mirror image (top leaning left).

    3-D: ``start`` when the lowest bottom corner is below the rim inside the
    opening, ``corner on top surface`` otherwise.
    """
    w = bottom_vertices(geom, p, R)
    tol = 0.05 * geom.clearance
    ox, oy = geom.opening

    def inside(v) -> bool:
        ok = -tol <= v[0] <= ox + tol
        return ok and (geom.kind == "planar" or -tol <= v[1] <= oy + tol)

    low = w[np.argmin(w[:, 2])]
    if geom.kind == "spatial":
        return "start" if low[2] < -tol and inside(low) else "corner on top surface"
    below = [v for v in w if v[2] < -tol]
    if len(below) == len(w) and all(inside(v) for v in w):
        return "inside"
    _, _, signed = planar_from_world(p, R)
    primed = signed > 0  # CCW tilt: the top leans left, the mirror image
    if inside(low) and low[2] < tol:
        label = "3"
    else:
        right = low[0] > ox
        label = "1" if right != primed else "7"
    return label + ("'" if primed else "")


def corner_in_opening(geom: Geometry, p: np.ndarray, R: np.ndarray, loc: np.ndarray) -> bool:
    """Some bottom corner of the peg below the rim and inside the opening (world frame,
    the tolerance of :func:`corners_inside_opening`): the peg is in the hole region."""
    w = p + loc @ R.T
    tol = 0.05 * geom.clearance
    ox, oy = geom.opening
    inside = (w[:, 2] < 0.0) & (w[:, 0] >= -tol) & (w[:, 0] <= ox + tol)
    if geom.kind == "spatial":
        inside &= (w[:, 1] >= -tol) & (w[:, 1] <= oy + tol)
    return bool(inside.any())


def corners_inside_opening(geom: Geometry, p: np.ndarray, R: np.ndarray,
                           loc: np.ndarray | None = None) -> bool:
    """Every bottom corner of the peg below the rim and inside the opening (world frame).

    Planar: 0 <= x <= D (the slab's y is unbounded).  3-D: 0 <= x <= l', 0 <= y <= w'.
    The tolerance is the contact solver's penetration scale (5 % of the clearance).
    """
    loc = bottom_corners(geom) if loc is None else loc
    w = p + loc @ R.T
    tol = 0.05 * geom.clearance
    ox, oy = geom.opening
    ok = bool(np.all(w[:, 2] < 0.0) and np.all(w[:, 0] >= -tol) and np.all(w[:, 0] <= ox + tol))
    if geom.kind == "spatial":
        ok = ok and bool(np.all(w[:, 1] >= -tol) and np.all(w[:, 1] <= oy + tol))
    return ok

