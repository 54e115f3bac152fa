"""The Drake engine of a simulated trial: the primitives the run loop of
:mod:`planner.feasibility.sim.driver` calls (pose, step, wrench, contacts), on the model of
:mod:`planner.feasibility.sim.drake.model`.

The strategy is executed by the same run loop, the same policy runtime
(:class:`planner.policy.runtime.Policy`) and the same outcome tests as in MuJoCo: only
the physics differs.
"""

from __future__ import annotations

import math

import numpy as np

from planner.feasibility.sim.drake.model import _PLANE, CONTACT, DrakeContact, build
from planner.feasibility.sim.driver import RunResult, SimContact, WrenchStep, contact_name, run_strategy
from planner.feasibility.sim.model import Geometry
from planner.feasibility.sim.settings import SimSettings

PROBE = 1e-3  # of the clearance: the depth at which a start's touching contacts are read


class DrakeEngine:
    """One Drake diagram, reused across trials (:meth:`set_pose` resets it)."""

    name = "drake"
    per_step_supported = False

    def __init__(self, geom: Geometry, settings: SimSettings, contact: DrakeContact = CONTACT):
        from pydrake.systems.analysis import Simulator

        self.geom, self.settings = geom, settings
        self.m = build(geom, settings, contact)
        self.sim = Simulator(self.m.diagram)
        self.root = self.sim.get_mutable_context()
        self.ctx = self.m.plant.GetMyMutableContextFromRoot(self.root)
        self.wctx = self.m.wrench.GetMyMutableContextFromRoot(self.root)
        self.sim.Initialize()
        self.gear = np.zeros(6)
        self.load = 0.0
        self._steps = 0

    # -- state ----------------------------------------------------------------------------
    def set_pose(self, p: np.ndarray, R: np.ndarray) -> None:
        """Reset to rest at the force point ``p`` with peg axes ``R`` (world)."""
        self.root.SetTime(0.0)
        self.m.plant.SetDefaultContext(self.ctx)
        self._place(p, R)
        self._steps = 0
        self.load = 0.0  # as MuJoCo's reset zeroes ctrl: no wrench until the run ramps it in
        self._write()
        self.sim.Initialize()

    def _place(self, p: np.ndarray, R: np.ndarray) -> None:
        """Put the peg's force point at ``p`` with axes ``R`` (the joint's pose only)."""
        R = np.asarray(R, float)
        c = np.asarray(p, float) + self.m.centre * R[:, 2]  # the compliance centre, world
        j = self.m.joint
        if self.m.planar:
            xz = _PLANE.T @ c
            j.set_pose(self.ctx, xz[:2], -math.atan2(R[0, 2], R[0, 0]))
        else:
            from pydrake.math import RigidTransform, RotationMatrix

            j.SetPose(self.ctx, RigidTransform(RotationMatrix(R), c))

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        X = self.m.plant.EvalBodyPoseInWorld(self.ctx, self.m.peg)
        return X.translation().copy(), X.rotation().matrix().copy()

    @property
    def time(self) -> float:
        return self._steps * self.settings.dt

    # -- the wrench and the steps ---------------------------------------------------------
    def set_gear(self, gear: np.ndarray) -> None:
        """The wrench in the peg frame (N, N m about the force point) at full load."""
        self.gear = np.asarray(gear, float).copy()
        self._write()

    def _write(self) -> None:
        self.wctx.get_mutable_numeric_parameter(0).SetFromVector(self.gear * self.load)

    def step(self, k: int, load: float) -> None:
        """Advance ``k`` time steps with the wrench at ``load`` (the ramp's fraction)."""
        if load != self.load:
            self.load = load
            self._write()
        self._steps += k
        # a whole number of steps: time as a step count, so that records stay on the grid
        self.sim.AdvanceTo(self._steps * self.settings.dt)

    def run(self, steps: list[WrenchStep], goal_depth: float, **kw) -> RunResult:
        """The strategy's run (keywords of :meth:`planner.feasibility.sim.driver.Driver.run`)."""
        return run_strategy(self, steps, goal_depth, **kw)

    # -- contacts -------------------------------------------------------------------------
    def _pairs(self):
        return self.m.plant.get_contact_results_output_port().Eval(self.ctx)

    def contact_depths(self) -> np.ndarray:
        """Penetration depth (m, > 0 overlapping) of every contact pair now."""
        res = self._pairs()
        return np.array([res.point_pair_contact_info(i).point_pair().depth
                         for i in range(res.num_point_pair_contacts())])

    def contacts(self) -> list[SimContact]:
        """The peg's contacts in the peg frame (point, normal of the force on the peg), named
        as the MuJoCo engine names them."""
        res = self._pairs()
        p, R = self.pose()
        peg = self.m.peg.index()
        out = []
        for i in range(res.num_point_pair_contacts()):
            info = res.point_pair_contact_info(i)
            pp = info.point_pair()
            # nhat_BA_W points from B into A: the force on A is along it, on B against it
            n = np.asarray(pp.nhat_BA_W) * (1.0 if info.bodyA_index() == peg else -1.0)
            other = pp.id_B if info.bodyA_index() == peg else pp.id_A
            name = self.m.hole_names.get(other, "base")
            pw = np.asarray(info.contact_point())
            pt = R.T @ (pw - p)
            out.append(SimContact(pt, R.T @ n, name, contact_name(self.geom, pt, pw, name)))
        return out

    def in_contact(self) -> bool:
        return self._pairs().num_point_pair_contacts() > 0

    def deep_contact(self, trigger: float) -> bool:
        """Whether a contact overlaps by more than ``-trigger`` (m; trigger < 0)."""
        d = self.contact_depths()
        return bool(d.size and d.max() > -trigger)

    def touching_contacts(self) -> list[SimContact]:
        """The contacts of a pose that touches without overlap (a start).  Drake's point
        contact reports only overlapping pairs, so they are read with the peg lowered by
        ``PROBE`` of the clearance, and the pose is then restored."""
        p, R = self.pose()
        self._place(p - np.array([0.0, 0.0, PROBE * self.geom.clearance]), R)
        try:
            return self.contacts()
        finally:
            self._place(p, R)
