"""The robot-side policy: the wrench rules a controller evaluates from what it senses.

:class:`Policy` executes a report's strategy from sensed poses (the runtime,
:mod:`planner.policy.runtime`, with its loaders here); the simulator
(:mod:`planner.feasibility.sim.driver`) drives its trials through the same runtime, so
that one copy of each rule exists and what is verified is what is deployed.  The steps
(:mod:`planner.policy.steps`), the 3-D pose rules (:mod:`planner.policy.pose`) and the
planar tilt feedback (:mod:`planner.policy.planar`) need only numpy.
"""

from __future__ import annotations

from pathlib import Path

from planner.policy import runtime
from planner.policy.runtime import Command

__all__ = ["Command", "Policy"]


class Policy(runtime.Policy):
    """:class:`planner.policy.runtime.Policy` with its loaders (docs/policy.md)."""

    @classmethod
    def from_document(cls, doc: dict) -> Policy:
        """The policy of a ``policy.json`` document (:mod:`planner.policy.document`)."""
        from planner.policy.document import policy_from_document

        return policy_from_document(doc, cls)

    @classmethod
    def from_report(cls, path: str | Path) -> Policy:
        """The strategy of a report folder (or its report.yaml), as the simulator reads it."""
        from planner.feasibility.sim.geometry import bottom_corners
        from planner.feasibility.sim.model import geometry
        from planner.feasibility.sim.report_io import load_report

        rep = load_report(str(path))
        # the bottom corners exactly as the simulator has them
        return cls(rep.steps, bottom_corners(geometry(rep.spec, rep.goal_depth)))
