"""The robot-side runtime: a report's strategy as a policy from sensed pose to commanded wrench.

    policy = Policy.from_report("out/report.yaml")
    cmd = policy.start(p, R)            # once, at the start pose
    while not done:                     # every sensing period
        cmd = policy.command(p, R) or cmd
        send(cmd.force, cmd.moment, cmd.fraction)

Frames and units (SI): the world is the hole frame (origin at the hole's corner C00 on
the rim, z up out of the hole); ``p`` is the force point in the world (m), ``R`` the peg
axes as the columns of a world rotation.  A :class:`Command` is in the peg (tool) frame,
per unit force: ``force`` a unit direction, ``moment`` the M/F (m) about the force point,
``fraction`` the share of the full force the step is applied with.  ``contacts``, where a
switch names some, are the contact ids of :mod:`contacts.ids` the robot senses (a set, or
a function that gives it when it is asked, since sensing them may cost).

What it executes, every rule a report can hold: the branch steps skipped at the start
when their switch condition already holds, the switch conditions (depth, the low corner's
depth, contacts, tilt, and the 3-D pose switches on lean, yaw and depth), the wrench of a
rule evaluated when its step begins, and a continuous rule (the planar push's tilt
feedback, the 3-D re-aim) re-evaluated at every sensing.

At run time it needs only numpy.  The simulator (:mod:`planner.feasibility.sim.driver`)
drives its trials through this class, so that what is verified is what is deployed;
:class:`planner.policy.Policy` is this class with its loaders (``from_report``, which
reads the report with the planner's reader, and ``from_document``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from planner.policy.steps import WrenchStep

Contacts = Iterable[str] | Callable[[], Iterable[str]] | None


@dataclass(frozen=True)
class Command:
    """The wrench to command now (peg frame, per unit force), and which step it belongs to."""

    force: tuple[float, float, float]  # unit direction
    moment: tuple[float, float, float]  # M/F (m) about the force point
    fraction: float  # of the full force
    step: int  # 1-based, as the reports count
    name: str  # the step's name in the report ("" where it has none)
    switched: bool  # this command begins its step (the start or a switch)


class Policy:
    """A strategy's steps (:class:`planner.policy.steps.WrenchStep`) executed from sensed
    poses.  ``bottom_corners``: the peg's four bottom corners in the peg frame (4 x 3, m),
    from which the depth switches are read."""

    def __init__(self, steps: Sequence[WrenchStep], bottom_corners: np.ndarray):
        if not steps:
            raise ValueError("a policy needs at least one step")
        self.steps = tuple(steps)
        self.loc = np.asarray(bottom_corners, float)
        self.k = 0
        self.current = self.steps[0]  # the step being applied, its wrench resolved
        self._rule = None  # the current step's continuous rule, if it has one

    # -- the two calls a controller makes ------------------------------------------------
    def start(self, p: np.ndarray, R: np.ndarray, contacts: Contacts = None) -> Command:
        """The first command: branch steps whose switch condition already holds at the start
        pose are skipped, as a robot goes straight to the step that applies."""
        self.k = 0
        while self.k + 1 < len(self.steps) and self.steps[self.k].skip_at_start:
            step = self.steps[self.k]
            cond = step.skip_when if step.skip_when is not None else step.until
            if cond is None or not condition_met(cond, p, R, self.loc, _names(contacts)):
                break
            self.k += 1
        return self._begin(R)

    def command(self, p: np.ndarray, R: np.ndarray, contacts: Contacts = None) -> Command | None:
        """One sensing: the new command (a switch, or a continuous rule's update), or None to
        hold the last one."""
        cmd = self.continuous(R)
        return self.switch(p, R, contacts) or cmd

    # -- its parts, which the simulator calls on its own cadence ------------------------
    def continuous(self, R: np.ndarray) -> Command | None:
        """A continuous rule's wrench at the sensed rotation (None for a held step)."""
        if self._rule is None:
            return None
        f, m = self._rule.wrench(R)
        return self._cmd(f, m, False)

    @property
    def switch_kind(self) -> str:
        """The kind of the current step's switch condition ("" for the last step)."""
        return str(getattr(self.current.until, "kind", ""))

    def needs_contacts(self) -> bool:
        """Whether the current switch condition reads the sensed contacts."""
        cond = self.current.until
        return self.switch_kind == "contacts" or bool(getattr(cond, "needs_contacts", False))

    def switch(self, p: np.ndarray, R: np.ndarray, contacts: Contacts = None,
               depth: float | None = None) -> Command | None:
        """The next step's first command when the current step's switch condition holds at
        the sensed pose, else None.  ``depth`` (m): the depth below the rim of the peg's
        highest bottom corner if the caller has it (the pose switches read it; by default
        it is computed from ``p`` and ``R``)."""
        cond = self.current.until
        if cond is None or self.k + 1 >= len(self.steps):
            return None
        names = _names(contacts) if self.needs_contacts() else set()
        if self.switch_kind == "pose":
            dep = depth if depth is not None else float(-(p[2] + self.loc @ R[2]).max())
            ok = cond.met(dep, names, R)
        else:
            ok = condition_met(cond, p, R, self.loc, names)
        if not ok:
            return None
        self.k += 1
        return self._begin(R)

    def _begin(self, R: np.ndarray) -> Command:
        """Step ``k`` begins at the sensed rotation: its wrench resolved, its rule kept when
        the rule is continuous."""
        step = self.steps[self.k]
        self._rule = step.rule if getattr(step.rule, "continuous", False) else None
        self.current = step.resolved(R)
        return self._cmd(self.current.force, self.current.moment, True)

    def _cmd(self, f, m, switched: bool) -> Command:
        return Command(tuple(map(float, f)), tuple(map(float, m)), float(self.current.fraction),
                       self.k + 1, self.current.name, switched)


def _names(contacts: Contacts) -> set[str]:
    if contacts is None:
        return set()
    return set(contacts() if callable(contacts) else contacts)


def condition_met(cond, p: np.ndarray, R: np.ndarray, loc: np.ndarray, names: set[str]) -> bool:
    """Whether a (non-pose) switch condition holds at pose (p, R) with contacts ``names``:
    the depth of the highest (``low_depth``: the lowest) bottom corner below the rim, and
    the tilt of the peg axis from the vertical (rad)."""
    z = p[2] + loc @ R[2]
    dep = float(-(z.min() if cond.kind == "low_depth" else z.max()))
    tilt = math.acos(max(-1.0, min(1.0, float(R[2, 2]))))
    return cond.met(dep, names, tilt)
