"""Pose-feedback steps (the planner's rules): switch conditions on the sensed pose and wrench rules.

A strategy step may be a *rule* instead of a constant wrench: the wrench is
computed from the pose sensed at the moment the step begins (the start, or
the switch that ends the previous step) and is then held constant **in the
peg frame** until the next switch, as a constant step is.  This is what a
robot controller can implement with a wrist force/torque loop and the pose
it reads from its joints at the switch: it evaluates the formulas of
:meth:`PoseRule.describe` once and commands the result.

Frames and signs (world = hole frame, z up out of the hole; SI units):

* ``a = R[:, 2]``: the peg axis (up the peg) in the world;
* sensed lean per component: ``lean_x = atan2(a_x, a_z)``,
  ``lean_y = atan2(a_y, a_z)`` (rad; positive when the peg's top leans toward
  +x / +y);  ``tilt = acos(a_z)``;
* sensed yaw: ``yaw = atan2(R[1,0] - R[0,1], R[0,0] + R[1,1])`` (rad, the peg's
  rotation about the vertical relative to the hole's axes, exact for an
  upright peg);
* depth: the depth below the rim of the peg's highest bottom corner (m).

Rule (all per unit force; the force magnitude is the controller's):

* force direction ``f = -cos(alpha) e_z + sin(alpha) h``, where ``h`` is the
  unit horizontal lean direction ``(a_x, a_y)/|(a_x, a_y)|`` (toward the
  hole corner the peg leans over: "pressed into the corner"), ``h = 0`` when
  the peg is upright to 1e-9;
* moment about the force point
  ``M/F = m_right * unit(a x e_z) - k_yaw * yaw * a``: ``m_right`` (m) turns the
  peg upright about the axis recomputed from the sensed lean, ``k_yaw``
  (m/rad) turns it back toward zero yaw about its own axis.

Both are rotated into the peg frame with the sensed ``R`` (``R^T f``,
``R^T M``) and applied at the force point by :class:`~planner.feasibility.sim.driver.Driver`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

UP = np.array([0.0, 0.0, 1.0])


def sensed(R: np.ndarray) -> dict[str, float]:
    """Lean components, tilt and yaw (rad) of a world rotation (peg axes = columns)."""
    a = R[:, 2]
    return {"lean_x": math.atan2(a[0], a[2]), "lean_y": math.atan2(a[1], a[2]),
            "tilt": math.acos(max(-1.0, min(1.0, a[2]))),
            "yaw": math.atan2(R[1, 0] - R[0, 1], R[0, 0] + R[1, 1])}


# PoseSwitch's bounds in the order documents write them, and the angle bounds (rad) of them
POSE_KEYS = ("lean_below", "any_lean_below", "depth", "yaw_below", "contacts", "tilt_above")
POSE_ANGLE_KEYS = tuple(k for k in POSE_KEYS if k not in ("depth", "contacts"))


@dataclass(frozen=True)
class PoseSwitch:
    """A step ends when every given bound holds.

    ``lean_below``: both lean components' magnitudes below it (rad);
    ``any_lean_below``: at least one lean component's magnitude below it (rad) --
    the first component to come upright ends the step, so that the next step is
    re-aimed at the other before it over-rotates;
    ``depth``: the depth (m) reached;
    ``yaw_below``: |yaw| below it (rad);
    ``contacts``: all the named simulated contacts present;
    ``tilt_above``: the tilt (rad, the axis from the vertical) at least it (a recovery's
    re-tilt ends on it).
    """

    lean_below: float | None = None
    any_lean_below: float | None = None
    depth: float | None = None
    yaw_below: float | None = None
    contacts: tuple[str, ...] = ()
    kind: str = "pose"
    tilt_above: float | None = None

    def met(self, d_now: float, names: set[str], R: np.ndarray | None = None) -> bool:
        if self.depth is not None and d_now < self.depth:
            return False
        if self.contacts and not set(self.contacts) <= names:
            return False
        if R is not None and (self.lean_below is not None or self.any_lean_below is not None
                              or self.yaw_below is not None or self.tilt_above is not None):
            s = sensed(R)
            if self.tilt_above is not None and s["tilt"] < self.tilt_above:
                return False
            lx, ly = abs(s["lean_x"]), abs(s["lean_y"])
            if self.lean_below is not None and max(lx, ly) >= self.lean_below:
                return False
            if self.any_lean_below is not None and min(lx, ly) >= self.any_lean_below:
                return False
            if self.yaw_below is not None and abs(s["yaw"]) >= self.yaw_below:
                return False
        return True

    @property
    def needs_contacts(self) -> bool:
        return bool(self.contacts)

    def describe(self) -> dict:
        out = {k: getattr(self, k)
               for k in ("lean_below", "any_lean_below", "depth", "yaw_below", "tilt_above")
               if getattr(self, k) is not None}
        if self.contacts:
            out["contacts"] = list(self.contacts)
        return out


@dataclass(frozen=True)
class PoseRule:
    """A wrench computed from the sensed pose (module docstring): ``alpha`` (rad) of the
    force from straight down toward the lean direction, ``m_right`` (m) the upright-turning
    M/F, ``k_yaw`` (m/rad) the yaw-correcting M/F per radian of yaw."""

    alpha: float
    m_right: float
    k_yaw: float = 0.0
    # Continuous feedback (a push): re-evaluated at every sensing interval, with an
    # upright-turning M/F of k_lean (m/rad) per radian of sensed tilt added to m_right.
    k_lean: float = 0.0
    continuous: bool = False
    # A fixed lean direction (world, horizontal unit (x, y)) used for h instead of the sensed
    # one, and unit(h x e_z) as the moment's axis: a recovery's re-tilt toward the plan's
    # hole corner, which must work from an upright peg (whose sensed lean has no direction).
    toward: tuple[float, float] | None = None

    def wrench(self, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(force direction, M/F) in the peg frame for the sensed rotation ``R``."""
        a = R[:, 2]
        if self.toward is not None:
            h = np.array([self.toward[0], self.toward[1], 0.0])
            axis = np.cross(h, UP)
        else:
            hz = np.array([a[0], a[1], 0.0])
            nh = float(np.linalg.norm(hz))
            h = hz / nh if nh > 1e-9 else np.zeros(3)
            axis = np.cross(a, UP)
        f = -math.cos(self.alpha) * UP + math.sin(self.alpha) * h
        f /= np.linalg.norm(f)
        na = float(np.linalg.norm(axis))
        tilt = math.acos(max(-1.0, min(1.0, float(a[2]))))
        m = (self.m_right + self.k_lean * tilt) * axis / na if na > 1e-9 else np.zeros(3)
        m = m - self.k_yaw * sensed(R)["yaw"] * a
        return R.T @ f, R.T @ m

    def describe(self, length_unit: str = "m", scale: float = 1.0) -> dict:
        """The rule as a controller implements it (lengths in ``length_unit``: metres / scale)."""
        return {"alpha": self.alpha, "m_right": self.m_right / scale,
                "k_yaw": self.k_yaw / scale, "k_lean": self.k_lean / scale,
                "continuous": self.continuous, "units": length_unit,
                "force": "f = -cos(alpha) e_z + sin(alpha) h, h = unit((a_x, a_y, 0)) of the "
                         "sensed peg axis a (0 when upright)",
                "moment": "M/F = (m_right + k_lean tilt) unit(a x e_z) - k_yaw yaw a, about the "
                          "force point (tilt = acos(a_z))",
                "frame": ("recomputed in the hole (world) frame from the pose sensed at every "
                          "sensing interval (1 ms) and commanded in the peg (tool) frame"
                          if self.continuous else
                          "computed in the hole (world) frame from the pose sensed when the step "
                          "begins, then held constant in the peg (tool) frame")}
