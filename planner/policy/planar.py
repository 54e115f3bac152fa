"""The planar push with tilt feedback, as the robot executes it.

Frames and signs (world = hole frame, z up out of the hole; the planar plane
is world (x, z); SI units): the peg's signed CCW tilt in the plane is
``θ = −atan2(R[0, 2], R[2, 2])`` (:func:`planner.feasibility.sim.geometry.planar_pose_world`:
a CCW tilt is a rotation about world −y).  The planar M/F ``m`` is CCW positive
about the force point; in the peg frame it is the moment ``(0, −m, 0)``.

Rule: force direction ``(sin α, 0, −cos α)`` in the peg frame, and
``M/F = m0 − k θ`` with θ the sensed tilt, re-evaluated at every sensing: for
k > 0 the moment turns the peg back toward upright, the more the more it
leans.  The planner certifies each push state with its own wrench
(:func:`planner.planar.exact.segments.evaluate_segment`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def planar_tilt(R: np.ndarray) -> float:
    """The signed CCW tilt (rad) in the planar plane of a world rotation (peg axes = columns)."""
    return -math.atan2(float(R[0, 2]), float(R[2, 2]))


@dataclass(frozen=True)
class TiltFeedback:
    """``alpha`` (rad) the force direction from straight down, ``m0`` (m) the M/F upright,
    ``k`` (m/rad) the M/F taken off per radian of sensed signed tilt."""

    alpha: float
    m0: float
    k: float
    continuous: bool = True  # re-evaluated at every sensing

    def wrench(self, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(force direction, M/F) in the peg frame for the sensed rotation ``R``."""
        m = self.m0 - self.k * planar_tilt(R)
        return (np.array([math.sin(self.alpha), 0.0, -math.cos(self.alpha)]),
                np.array([0.0, -m, 0.0]))
