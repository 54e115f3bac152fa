"""Following one 3-D configuration between two of its poses.

The independent position parameters move on the straight line from their values at the
first pose to their values at the second; at every point of the way the pose is re-solved
from the contact equations with those parameters held, continued from the last pose solved
(so the follower stays on the branch of solutions it started on).  ``chamferless check``
(:mod:`planner.feasibility.check.spatial`) certifies the strategy at such poses, and the exact
3-D strategy (:func:`planner.spatial.exact.strategy.samples_between`) makes LP rows of them:
both follow the path here, so both see the same poses.

Frames and units: those of :mod:`contacts.spatial.kinematics` (peg frame, metres, radians).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from contacts.spatial.kinematics import Configuration3D

# (configuration, start guess, {unknown index: value held}) -> solved unknowns, or None when
# the contact equations have no solution near the guess.  The projection is the planner's
# (planner.spatial.graph.project), passed in because the mechanics never import the planner.
Project = Callable[[Configuration3D, np.ndarray, dict[int, float]], "np.ndarray | None"]


class PathFollower:
    """A pose of ``cfg`` moved from unknowns ``xa`` towards ``xb`` along the straight line of
    the ``independent`` parameters, each point projected from the last one solved."""

    def __init__(self, cfg: Configuration3D, xa: np.ndarray, xb: np.ndarray,
                 independent: Sequence[str], project: Project):
        names = cfg.unknowns
        self.cfg = cfg
        self.independent = tuple(independent)
        self.start = np.array([xa[names.index(n)] for n in self.independent])
        self.end = np.array([xb[names.index(n)] for n in self.independent])
        self.x = xa  # the last pose solved: where the next projection starts
        self._index = [names.index(n) for n in self.independent]
        self._project = project

    def values(self, t: float) -> np.ndarray:
        """The independent parameters a fraction ``t`` of the way (0: ``xa``, 1: ``xb``)."""
        return (1 - t) * self.start + t * self.end

    def advance(self, values: np.ndarray) -> np.ndarray | None:
        """The pose with the independent parameters at ``values``, solved from the last pose;
        None (and the last pose kept) when there is none."""
        fixed = {k: float(v) for k, v in zip(self._index, values, strict=True)}
        x = self._project(self.cfg, self.x, fixed)
        if x is not None:
            self.x = x
        return x
