"""The robot-side policy: the wrench rules a controller evaluates from what it senses.

:class:`Policy` (:mod:`planner.policy.runtime`) executes a report's strategy from sensed
poses; the simulator (:mod:`planner.feasibility.sim.driver`) drives its trials through it,
so that one copy of each rule exists and what is verified is what is deployed.  The steps
(:mod:`planner.policy.steps`), the 3-D pose rules (:mod:`planner.policy.pose`) and the
planar tilt feedback (:mod:`planner.policy.planar`) need only numpy.
"""

from planner.policy.runtime import Command, Policy

__all__ = ["Command", "Policy"]
