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
rule evaluated when its step begins, a continuous rule (the planar push's tilt
feedback, the 3-D re-aim) re-evaluated at every sensing, and a step's recovery
(:class:`~planner.policy.steps.Recovery`: on a stop short of the hole, a move and a step
to go back to), watched for when the sensing's time is given.

At run time it needs only numpy.  The simulator (:mod:`planner.feasibility.sim.driver`)
drives its trials through this class, so that what is verified is what is deployed;
:class:`planner.policy.Policy` is this class with its loaders (``from_report``, which
reads the report with the planner's reader, and ``from_document``).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from planner.policy.steps import Recovery, WrenchStep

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
        self._recovering: Recovery | None = None  # the recovery under way, if any
        self._tries = 0  # recoveries begun in this run
        self._window: deque = deque()  # (t, force point) sensed in the current step

    # -- the two calls a controller makes ------------------------------------------------
    def start(self, p: np.ndarray, R: np.ndarray, contacts: Contacts = None) -> Command:
        """The first command: branch steps whose switch condition already holds at the start
        pose are skipped, as a robot goes straight to the step that applies."""
        self.k = 0
        self._recovering, self._tries = None, 0
        self._skip_branches(p, R, contacts)
        return self._begin(R)

    def _skip_branches(self, p: np.ndarray, R: np.ndarray, contacts: Contacts) -> None:
        """From step ``k`` on, skip the branch steps whose skip condition holds at (p, R)."""
        while self.k + 1 < len(self.steps) and self.steps[self.k].skip_at_start:
            step = self.steps[self.k]
            cond = step.skip_when if step.skip_when is not None else step.until
            if cond is None or not condition_met(cond, p, R, self.loc, _names(contacts)):
                break
            self.k += 1

    def command(self, p: np.ndarray, R: np.ndarray, contacts: Contacts = None,
                t: float | None = None) -> Command | None:
        """One sensing at time ``t`` (s): the new command (a switch, a recovery, or a
        continuous rule's update), or None to hold the last one.  Without ``t`` no stop is
        watched for, so no recovery begins: pass it once the full force is applied (a peg
        under a ramping load is still, not stopped)."""
        cmd = self.continuous(R)
        cmd = self.switch(p, R, contacts) or cmd
        if t is None:
            return cmd
        return self.watch(p, R, t, contacts=contacts) or cmd

    # -- its parts, which the simulator calls on its own cadence ------------------------
    def continuous(self, R: np.ndarray) -> Command | None:
        """A continuous rule's wrench at the sensed rotation (None for a held step)."""
        if self._rule is None:
            return None
        f, m = self._rule.wrench(R)
        return self._cmd(f, m, False)

    @property
    def recovering(self) -> bool:
        """Whether a recovery move is under way."""
        return self._recovering is not None

    @property
    def recoveries(self) -> int:
        """The recovery moves begun since the start."""
        return self._tries

    @property
    def can_switch(self) -> bool:
        """Whether the current step has a switch to test (a recovery move always has)."""
        if self._recovering is not None:
            return True
        return self.current.until is not None and self.k + 1 < len(self.steps)

    def watch(self, p: np.ndarray, R: np.ndarray, t: float,
              depth: float | None = None, contacts: Contacts = None) -> Command | None:
        """The recovery move's first command when the peg has stopped short of the hole in a
        step that carries a recovery (:class:`~planner.policy.steps.Recovery`), else None.
        During a recovery move: the resumed step's first command when the move has itself
        stopped short of its switch (a re-tilt the contacts hold cannot reach its lean, and
        a robot must not hold it for ever), else None.  ``t`` (s): the time of this sensing;
        ``depth`` and ``contacts`` as for :meth:`switch`."""
        if self._recovering is not None:
            return self._resume(p, R, contacts) if self._stalled(t, p, self._recovering) else None
        rec = self.steps[self.k].on_stall
        if rec is None or self._tries >= rec.tries:
            return None
        if (depth if depth is not None else rim_depth(p, R, self.loc)) >= rec.above:
            self._window.clear()
            return None
        if not self._stalled(t, p, rec):
            return None
        self._recovering, self._tries = rec, self._tries + 1
        self._window.clear()
        return self._begin_step(rec.move, R)

    def _stalled(self, t: float, p: np.ndarray, rec: Recovery) -> bool:
        """Whether the force point has moved less than ``rec.still`` over the last
        ``rec.window`` of sensings (this one added to the window)."""
        win = self._window
        win.append((t, np.array(p, float)))
        while win and t - win[0][0] > rec.window + 1e-9:
            win.popleft()
        if t - win[0][0] < rec.window - 1e-9:
            return False
        return max(float(np.linalg.norm(q - win[0][1])) for _, q in win) < rec.still

    def _resume(self, p: np.ndarray, R: np.ndarray, contacts: Contacts) -> Command:
        """The recovery move is over: back into the policy at its resume step, its branch
        steps skipped as at a start."""
        self.k, self._recovering = self._recovering.resume, None
        self._skip_branches(p, R, contacts)
        return self._begin(R)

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
        if not self.can_switch:
            return None
        names = _names(contacts) if self.needs_contacts() else set()
        if self.switch_kind == "pose":
            dep = depth if depth is not None else rim_depth(p, R, self.loc)
            ok = cond.met(dep, names, R)
        else:
            ok = condition_met(cond, p, R, self.loc, names)
        if not ok:
            return None
        if self._recovering is not None:  # the move is done
            return self._resume(p, R, contacts)
        self.k += 1
        return self._begin(R)

    def _begin(self, R: np.ndarray) -> Command:
        """Step ``k`` begins at the sensed rotation."""
        self._window.clear()
        return self._begin_step(self.steps[self.k], R)

    def _begin_step(self, step: WrenchStep, R: np.ndarray) -> Command:
        """``step`` begins at the sensed rotation: its wrench resolved, its rule kept when
        the rule is continuous."""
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


def rim_depth(p: np.ndarray, R: np.ndarray, loc: np.ndarray) -> float:
    """The depth (m, positive below) under the rim of the peg's highest bottom corner, the
    peg at pose (p, R) with bottom corners ``loc`` in its own frame (the rim at z = 0)."""
    return float(-(p[2] + loc @ R[2]).max())


def condition_met(cond, p: np.ndarray, R: np.ndarray, loc: np.ndarray, names: set[str]) -> bool:
    """Whether a (non-pose) switch condition holds at pose (p, R) with contacts ``names``:
    the depth of the highest (``low_depth``: the lowest) bottom corner below the rim, and
    the tilt of the peg axis from the vertical (rad)."""
    z = p[2] + loc @ R[2]
    dep = float(-(z.min() if cond.kind == "low_depth" else z.max()))
    tilt = math.acos(max(-1.0, min(1.0, float(R[2, 2]))))
    return cond.met(dep, names, tilt)
