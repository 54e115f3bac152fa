"""Following a configuration to a bound event when the direct minimum-norm
jump lands on a pose the sliding peg never reaches
(:meth:`Continuation._continue_to`).  A mixin of
:class:`planner.spatial.graph.builder.GraphBuilder`: it uses the builder's
``spec`` and ``_event_sets`` cache."""

from __future__ import annotations

import numpy as np

from contacts.spatial.kinematics import Configuration3D
from planner.spatial.graph.nodes import param_index
from planner.spatial.graph.poses import at_bound, move_distance, project, valid_pose

# steps of the continuation that follows a configuration to a bound event when the
# direct minimum-norm jump gives no valid pose (GraphBuilder._continue_to)
CONTINUATION = 10
# the event set is scanned (GraphBuilder._event_set) in steps of max(l, w) / EVENT_SCAN,
# at most EVENT_REACH x max(l, w) each way
EVENT_SCAN = 20
EVENT_REACH = 0.5
# valid event poses tried, nearest first, by the straight-path continuation
EVENT_TRIES = 4


def _path_to(cfg: Configuration3D, x: np.ndarray, ks: list[int], targets: list[float]
             ) -> tuple[np.ndarray, float] | None:
    """Move unknowns ``ks`` linearly from ``x`` to ``targets`` in ``CONTINUATION`` steps
    (minimum-norm projection of the rest from the previous pose); every pose valid.
    Returns the final pose and the path length in contact parameters."""
    xc = np.array(x, float)
    v0 = [float(xc[k]) for k in ks]
    move = 0.0
    for n in range(1, CONTINUATION + 1):
        f = n / CONTINUATION
        xn = project(cfg, xc, {k: a + (b - a) * f for k, a, b in zip(ks, v0, targets,
                                                                       strict=True)})
        if xn is None or valid_pose(cfg, xn):
            return None
        move += move_distance(cfg, xc, xn)
        xc = xn
    return xc, move


def _drop(x: np.ndarray, k: int) -> np.ndarray:
    """``x`` with unknown ``k`` marked as not at a bound (NaN), for :func:`at_bound`."""
    y = np.array(x, float)
    y[k] = np.nan
    return y


class Continuation:
    """Continuation to bound events and the sampled event set (mixin)."""

    def _continue_to(self, cfg, x, k, bound
                     ) -> tuple[np.ndarray | None, float | None, tuple[int, ...]]:
        """Follow the configuration from ``x`` to a pose with unknown ``k`` at ``bound``.

        The single minimum-norm jump to the event can land on a pose the sliding
        peg never reaches (past a rotation the contacts force on it: e.g. the
        peg must straighten up before its far vertex can reach the rim).  Two
        continuations are tried, each in ``CONTINUATION`` equal steps, every
        intermediate pose required valid for the configuration (no contact leaves
        its element, no penetration):

        1. the event parameter moves to its bound, each step a minimum-norm
           projection from the previous pose (the remaining freedom takes the path
           of least motion);
        2. if that fails and the configuration has more than one degree of
           freedom: the event set (``k`` at ``bound``, ``DOF - 1`` dimensional) is
           sampled (:meth:`_event_set`), and for the valid event poses, nearest
           first, a straight path in ``DOF`` independent contact parameters (the
           event one and those that vary along the sample) from the entry pose to
           the event pose is followed.  The free rates of a configuration with
           DOF > 1 are chosen by the applied wrench (§3.5.1: the state's unit
           velocity is the planner's to choose), so any valid sliding path is
           a candidate motion; the nearest valid event pose along a straight path
           is the one the states' velocities then point to.

        Returns the event pose, the path length in contact parameters and the
        unknowns moved linearly (``Transition.extra["continuation"]``), or
        ``(None, None, ())`` when neither reaches a valid event pose.
        """
        out = _path_to(cfg, x, [k], [bound])
        if out is not None:
            return out[0], out[1], (k,)
        if cfg.dof < 2:
            return None, None, ()
        cands = self._event_set(cfg, x, k, bound)
        for _d, j, xe in cands[:EVENT_TRIES]:
            out = _path_to(cfg, x, [k, j], [bound, float(xe[j])])
            if out is not None:
                return out[0], out[1], (k, j)
        return None, None, ()

    def _event_set(self, cfg, x, k, bound) -> list[tuple[float, int, np.ndarray]]:
        """Valid poses of ``cfg`` with unknown ``k`` at ``bound``, nearest first.

        Each other contact parameter ``j`` that can be held together with ``k`` is
        scanned in turn (steps of ``max(l, w) / EVENT_SCAN``, at most
        ``EVENT_REACH max(l, w)`` each way, within its element), ``k`` held at
        the bound, every sample a minimum-norm projection from the previous one;
        a sample is kept if it is valid, non-degenerate and puts no other parameter
        exactly at an element end.  Distances are in contact parameters
        (:func:`move_distance`)."""
        key = (tuple((c.peg.name, c.hole.name) for c in cfg.contacts), k, float(bound))
        found = self._event_sets.get(key)
        if found is None:
            found = self._event_sets[key] = self._scan_event_set(cfg, x, k, bound)
        out = [(move_distance(cfg, x, y), j, y) for j, y in found]
        out.sort(key=lambda t: (round(t[0], 15), t[1]))
        return out

    def _scan_event_set(self, cfg, x, k, bound) -> list[tuple[int, np.ndarray]]:
        spec = self.spec
        x0 = project(cfg, x, {k: bound})
        if x0 is None:
            return []
        tol = 1e-6 * spec.clearance
        step = max(spec.l, spec.w) / EVENT_SCAN
        out = []
        J = cfg.jacobian(x0)
        for i, side, jj, j in param_index(cfg):
            if j == k:
                continue
            # only parameters that can be held together with the event one (the others
            # are functions of those along the event set: scanning them repeats it)
            rest = [m for m in range(len(x0)) if m not in (k, j)]
            if np.linalg.cond(J[:, rest]) > 1e10:
                continue
            c = cfg.contacts[i]
            el = c.peg if side == "peg" else c.hole
            lo, hi = el.lower[jj], el.upper[jj]
            for sgn in (1.0, -1.0):
                prev = x0
                for n in range(1, int(EVENT_SCAN * EVENT_REACH) + 1):
                    v = x0[j] + sgn * n * step
                    if v < lo or v > hi:
                        break
                    y = project(cfg, prev, {k: bound, j: v})
                    if y is None:
                        break
                    prev = y
                    if not valid_pose(cfg, y) and not at_bound(cfg, _drop(y, k), tol):
                        out.append((j, y))
                        break  # the nearest valid sample in this direction
        return out
