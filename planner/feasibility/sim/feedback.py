"""Pose-feedback steps as the simulation executes them.

The rules and switch conditions are the planner's (:mod:`planner.policy.pose`):
a step with a ``rule`` has its wrench computed from the pose sensed when the step
begins (:meth:`planner.feasibility.sim.driver.WrenchStep.resolved`), a
:class:`~planner.policy.pose.PoseSwitch` ends a step on sensed lean, yaw,
depth and contacts.  This module turns a report's written rule back into them.
"""

from __future__ import annotations

from planner.policy.pose import PoseRule, PoseSwitch, sensed

__all__ = ["PoseRule", "PoseSwitch", "sensed", "rule_from_report", "switch_from_report"]


def rule_from_report(raw: dict, scale: float) -> PoseRule:
    """A report's ``rule`` ({alpha, m_right, k_yaw, k_lean, continuous}; lengths in the
    spec's unit)."""
    toward = raw.get("toward")
    return PoseRule(float(raw["alpha"]), float(raw["m_right"]) * scale,
                    float(raw.get("k_yaw", 0.0)) * scale, float(raw.get("k_lean", 0.0)) * scale,
                    bool(raw.get("continuous", False)),
                    None if toward is None else (float(toward[0]), float(toward[1])))


def switch_from_report(raw: dict, scale: float) -> PoseSwitch:
    """A report's pose ``switch_condition`` (angles rad, depth in the spec's unit)."""
    return PoseSwitch(lean_below=raw.get("lean_below"), any_lean_below=raw.get("any_lean_below"),
                      depth=None if raw.get("depth") is None else float(raw["depth"]) * scale,
                      yaw_below=raw.get("yaw_below"),
                      contacts=tuple(str(c) for c in raw.get("contacts", ()) or ()),
                      tilt_above=raw.get("tilt_above"))
