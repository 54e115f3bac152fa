"""The slide: a branch step for starts whose low corner lands on the top surface.

A corner-first start (:mod:`planner.spatial.corner.starts`) puts the peg's low
bottom corner inside the opening, ``offset`` from both walls of the hole corner
``c``.  A start box wider than that offset puts it on the top surface instead,
outside the wall it overshot: the one-contact configuration ``V/T`` (the low
vertex on the top face, 5 DOF).  The pivot's force there points away from the
hole (toward ``c``), and the peg is lost (measured: thesis-3d with its box
tripled, 13 of 30 starts, every one "contact lost").

The slide pushes the other way.  Its rule is the pivot's form
(:class:`planner.policy.pose.PoseRule`) with a *negative* force angle: the force
``f = -cos(alpha) e_z + sin(alpha) h`` with ``alpha < 0`` points from ``c`` toward
the hole's centre (``h`` is the lean direction, toward ``c``), and ``m_right``
(often negative: lean-holding) keeps the tilt while the corner slides.  It is a
branch: skipped at the start when the low corner is already below the rim
(its switch condition, the low corner's depth, holds), so a start in the
planned configuration goes straight to the pivot.

**Certified by the mechanics** at ``V/T``.  The contact is a single point on a
plane, so its damped Coulomb mode (:func:`contacts.spatial.coulomb.pose_mode`)
depends on the peg's rotation only, not on where on the top face the corner is:
the poses are the start family's rotation at the corners of its orientation box
(tilt, lean direction and yaw each +-the orientation uncertainty).  Each must

* keep the contact (normal force > 0);
* slide the corner toward the hole: both of its horizontal velocity components
  point into the opening (whichever wall it overshot, it crosses back), the
  smaller one the ``slide`` term;
* hold the tilt: over the longest slide the box allows, ``reach`` (the
  position uncertainty plus the force-point lever times the orientation
  uncertainty, along both axes), the tilt changes by at most half the start's
  tilt; the ``drift`` term is ``slide * (1 - |dtilt| / (tilt / 2))``.

The margin is the smallest of the normal force, ``slide`` and ``drift`` (per unit
force, with unit translational damping, so speeds and forces compare), and rules
are ranked per unit wrench as the pivot's are.  What the peg does after the
corner drops over the rim is not modelled here: the pivot's certificate is at
the planned offset, so the hand-over is verified by simulation only.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from contacts.errors import MechanicsError
from contacts.spatial.coulomb import pose_mode
from contacts.spatial.kinematics import build_configuration, solve_pose
from contacts.spec import SpatialSpec
from planner.policy.pose import UP, PoseRule
from planner.spatial.corner.starts import CORNERS, CornerStart, thesis_angles

# low vertex of the peg at each hole corner (the bottom end of CORNERS' side edge)
LOW_VERTEX = {c: "V" + CORNERS[c][2][2:] for c in CORNERS}
SLIDE_ALPHAS = tuple(-a for a in np.round(np.linspace(0.2, 1.4, 13), 3))
SLIDE_MOMENTS = tuple(np.round(np.linspace(-3.0, 1.0, 17), 3))  # x L
# The slide ends once the low corner is this fraction of the pivot start's corner depth
# below the rim: deep enough that it has dropped over the rim (not a sensing blip),
# shallow enough that the pivot takes over before the slide's inward push wedges it.
END_FRACTION = 0.25


@dataclass(frozen=True)
class SlidePlan:
    """The slide's rule, its switch depth (m, the low corner below the rim) and its
    margin terms (spec display units, per unit force)."""

    rule: PoseRule
    end_depth: float
    margin: dict


def reach(spec: SpatialSpec, unc: float) -> float:
    """The longest slide (m) a start in the box can need: the shift plus the force-point
    lever times the orientation uncertainty, along both axes."""
    return math.sqrt(2.0) * (spec.uncertainty + (spec.L + 0.5 * max(spec.l, spec.w)) * unc)


def slide_rotations(start: CornerStart, unc: float, spec: SpatialSpec) -> list[np.ndarray]:
    """The start family's rotation at the 8 corners of its (tilt, lean direction, yaw)
    box and at its centre."""
    out = [start.pose(spec)[1]]
    for dt, dl, dy in itertools.product((-unc, unc), repeat=3):
        s = CornerStart(start.corner, max(start.tilt + dt, 1e-3), start.offset, dy, dl)
        out.append(s.pose(spec)[1])
    return out


def slide_poses(spec: SpatialSpec, start: CornerStart, unc: float) -> list:
    """(R, kinematics pose) of ``V/T`` at :func:`slide_rotations`, the corner on the top
    face outside the hole corner (where does not change the mode).  Raises MechanicsError
    if one is invalid."""
    cfg = build_configuration(((LOW_VERTEX[start.corner], "T"),), spec)
    sx, sy, _ = CORNERS[start.corner]
    c = np.array([0.0 if sx < 0 else spec.lp, 0.0 if sy < 0 else spec.wp])
    out = []
    for R in slide_rotations(start, unc, spec):
        tx, ty, tz = thesis_angles(R)
        at = c + spec.uncertainty * np.array([sx, sy])
        ind = {"tx": tx, "ty": ty, "tz": tz, cfg.unknowns[6]: float(at[0]),
               cfg.unknowns[7]: float(at[1])}
        out.append((R, solve_pose(cfg, independent=ind)))
    return out


def slide_margin(spec: SpatialSpec, poses: list, rule: PoseRule, C: np.ndarray,
                 start: CornerStart, unc: float) -> dict:
    """Worst-pose margin terms of the slide under ``rule`` (module docstring) and the
    worst margin per unit wrench."""
    sc = spec.scale
    sx, sy, _ = CORNERS[start.corner]
    inward = np.array([-sx, -sy, 0.0])
    budget, dist = 0.5 * start.tilt, reach(spec, unc) / sc  # the mode's length unit
    worst = {"normal": math.inf, "slide": math.inf, "drift": math.inf, "per_wrench": math.inf}
    ell = math.sqrt(C[3, 3])
    for R, pose in poses:
        f, m = rule.wrench(R)
        mode = pose_mode(pose, np.concatenate([f, m / sc]), C, sc)
        mc = mode.contacts[0]
        if mc.state == "break":
            return {**worst, "margin": -math.inf, "per_wrench": -math.inf,
                    "why": "the corner leaves the top face"}
        v = (R @ mc.velocity) * inward
        slide = float(min(v[0], v[1]))
        axis = np.cross(R[:, 2], UP)
        axis /= np.linalg.norm(axis)
        rate = abs(float((R @ mode.twist[3:]) @ axis))  # rad per unit (slide) time
        dtilt = rate * dist / slide if slide > 0 else math.inf
        terms = {"normal": float(mc.normal_forces.sum()), "slide": slide,
                 "drift": slide * (1.0 - dtilt / budget) if slide > 0 else slide}
        for k, val in terms.items():
            worst[k] = min(worst[k], val)
        norm = math.sqrt(float(f @ f) + float(m @ m) / sc ** 2 / ell ** 2)
        worst["per_wrench"] = min(worst["per_wrench"], min(terms.values()) / norm)
    worst["margin"] = min(worst["normal"], worst["slide"], worst["drift"])
    return worst


def best_slide(spec: SpatialSpec, start: CornerStart, unc: float, C: np.ndarray,
               pivot_depth: float) -> SlidePlan | None:
    """The slide rule of largest certified margin per unit wrench on the (alpha, m_right)
    grid (None: no rule certified, or the box never puts the corner on the top face)."""
    try:
        poses = slide_poses(spec, start, unc)
    except MechanicsError:
        return None
    best = None
    for a, mm in itertools.product(SLIDE_ALPHAS, SLIDE_MOMENTS):
        rule = PoseRule(float(a), float(mm) * spec.L)
        mg = slide_margin(spec, poses, rule, C, start, unc)
        if mg["margin"] > 0 and (best is None or mg["per_wrench"] > best[1]["per_wrench"]):
            best = (rule, mg)
    if best is None:
        return None
    return SlidePlan(best[0], END_FRACTION * pivot_depth, best[1])


def low_corner_depth(spec: SpatialSpec, start: CornerStart) -> float:
    """Depth (m) below the rim of the start's low corner, at the nominal start pose."""
    p, R, _ = start.pose(spec)
    sx, sy, _ = CORNERS[start.corner]
    v = p + R @ np.array([sx * spec.l / 2, sy * spec.w / 2, -spec.L])
    return float(-v[2])


def needs_slide(spec: SpatialSpec, start: CornerStart, unc: float) -> bool:
    """Whether the start box can put the low corner outside the opening: its horizontal
    reach along an axis exceeds the start's offset from the walls."""
    return reach(spec, unc) / math.sqrt(2.0) > start.offset

