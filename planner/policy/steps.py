"""A strategy's steps as a controller executes them: the wrench of each step and what ends it.

A step's wrench is given in the peg (tool) frame, per unit force: the force direction
``f`` (unit 3-vector) and ``M/F`` (3-vector, metres) about the force point (the peg-frame
origin, on the axis at L above the tip).  Planar wrenches (alpha, M/F) map to
``f = (sin alpha, 0, -cos alpha)`` and a torque ``-M/F`` about the peg's y axis (a CCW
moment in the planar plane is a rotation about world -y).  A step may instead carry a
*rule* (:class:`planner.policy.pose.PoseRule`, :class:`planner.policy.planar.TiltFeedback`):
its wrench computed from the sensed rotation when the step begins, and at every sensing
when the rule is continuous.

Only numpy: this is the part of the planner that runs on the robot
(:class:`planner.policy.runtime.Policy`), and the simulator executes the same code.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np


class SwitchKind(enum.StrEnum):
    """What ends a step: a depth, the low corner's depth, named contacts, or the tilt."""

    DEPTH = "depth"
    LOW_DEPTH = "low_depth"
    CONTACTS = "contacts"
    TILT = "tilt"


@dataclass(frozen=True)
class SwitchCondition:
    """When a step ends: ``depth`` (m, peg's highest bottom corner below the rim),
    ``contacts`` (all the named contacts of :func:`contact_name` present), or
    ``tilt`` (the sensed tilt, i.e. the angle in radians between the peg axis and
    the world vertical, at most ``tilt_below``; for the planar model that is
    |θ|).  The tilt is what a robot's joint encoders give it directly, so a
    tilt switch needs no contact sensing."""

    kind: SwitchKind
    depth: float | None = None
    contacts: tuple[str, ...] = ()
    tilt_below: float | None = None
    # "contacts" only: also met when the sensed tilt is at most this (the planar drop ends
    # at FB/CL, which cannot be made below the corner-crossing tilt)
    or_tilt_below: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", SwitchKind(self.kind))  # a misspelt kind fails here

    def met(self, d_now: float, names: set[str], tilt_now: float = math.inf) -> bool:
        if self.kind in ("depth", "low_depth"):
            return d_now >= self.depth
        if self.kind == "tilt":
            return tilt_now <= self.tilt_below
        return set(self.contacts) <= names or (self.or_tilt_below is not None
                                               and tilt_now <= self.or_tilt_below)

    def describe(self) -> dict:
        if self.kind == "depth":
            return {"depth": self.depth}
        if self.kind == "low_depth":
            return {"low_corner_depth": self.depth}
        if self.kind == "tilt":
            return {"tilt_below": self.tilt_below}
        out = {"contacts": list(self.contacts)}
        if self.or_tilt_below is not None:
            out["or_tilt_below"] = self.or_tilt_below
        return out


@dataclass(frozen=True)
class WrenchStep:
    force: tuple[float, float, float]  # unit force direction, peg frame
    moment: tuple[float, float, float]  # M/F (m), peg frame
    until: SwitchCondition | None = None  # or a feedback.PoseSwitch
    label: dict = field(default_factory=dict, compare=False)  # the wrench as the report writes it
    rule: object | None = None  # a feedback.PoseRule: force/moment recomputed when the step begins
    # A branch step (planar, for starts in configuration 1): skipped when its switch condition
    # already holds at the start, as a robot would go straight to the step that applies.
    skip_at_start: bool = False
    # A branch step may be skipped on a condition of its own instead of its switch condition
    # (the 3-D slide: skipped once the low corner is below the rim at all, ended only when
    # it is well below it).
    skip_when: SwitchCondition | None = None
    # The fraction of the full force the step is applied with (same direction and M/F): a
    # slower turn runs on less after its switch (planner.planar.exact.robust).
    fraction: float = 1.0
    name: str = field(default="", compare=False)  # the step's name in the report, if any
    # What the robot does when the peg stops short of the hole during this step: a move and
    # a step to resume (a back-transition of the policy; None: a stop ends the run).
    on_stall: Recovery | None = None

    def resolved(self, R: np.ndarray) -> WrenchStep:
        """This step with its wrench evaluated at the sensed rotation (constant steps: itself)."""
        if self.rule is None:
            return self
        f, m = self.rule.wrench(R)
        return WrenchStep(tuple(map(float, f)), tuple(map(float, m)), self.until, self.label,
                          skip_at_start=self.skip_at_start, skip_when=self.skip_when,
                          fraction=self.fraction, name=self.name, on_stall=self.on_stall)

    @staticmethod
    def planar(alpha: float, m: float, until: SwitchCondition | None = None,
               label: dict | None = None, skip_at_start: bool = False) -> WrenchStep:
        return WrenchStep((math.sin(alpha), 0.0, -math.cos(alpha)), (0.0, -m, 0.0), until,
                          label or {}, skip_at_start=skip_at_start)

    @staticmethod
    def spatial(alpha: float, beta: float, moments, until: SwitchCondition | None = None,
                label: dict | None = None) -> WrenchStep:
        f = (math.sin(alpha) * math.cos(beta), math.sin(alpha) * math.sin(beta), -math.cos(alpha))
        return WrenchStep(f, tuple(float(x) for x in moments), until, label or {})

    def planar_alpha_m(self) -> tuple[float, float]:
        return math.atan2(self.force[0], -self.force[2]), -self.moment[1]


@dataclass(frozen=True)
class Recovery:
    """A back-transition of the policy: what the robot does when the peg has stopped short
    of the hole.

    It applies while a step that carries it runs and the peg's highest bottom corner is
    less than ``above`` (m) below the rim (the peg has not gone in): when the force point
    has moved less than ``still`` (m) over the last ``window`` (s) of sensed poses, the
    robot applies ``move`` (a step: its wrench or rule, and its switch condition) until
    ``move``'s switch condition holds, and then resumes the policy at step ``resume``
    (0-based).  At most ``tries`` recoveries in a run: a peg that keeps stopping ends as
    the run would have without them.  The stop is read from the force point's position
    alone, which the robot's kinematics give it exactly; the sensed rotation carries the
    tilt noise."""

    move: WrenchStep
    resume: int
    window: float
    still: float
    above: float = 0.0
    tries: int = 3

    def describe(self) -> dict:
        return {"resume_step": self.resume + 1, "window_s": self.window, "still": self.still,
                "above": self.above, "tries": self.tries}
