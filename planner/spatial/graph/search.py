"""k best candidate paths from a start state to the goal (lazy best-first search).

The search runs over *states* ``(configuration, entry pose)``: a transition's
move cost depends on where the peg entered the configuration, so a
configuration reached along two different paths is expanded from two
different poses.  Labels are popped in order of path cost (all costs are
non-negative, :mod:`planner.spatial.graph.heuristics`); every configuration is
expanded at most ``k`` times and a path never revisits a configuration (unless
``revisits`` allows it: the corner search's touch-and-release contacts), so
the first ``k`` labels that reach a goal configuration are the ``k`` cheapest
simple paths found by this label-setting scheme.  Expansion stops at goal
configurations and after ``max_expansions`` pops (reported); labels are popped by
cost plus an admissible, consistent estimate of the cost to go (:func:`cost_to_go`, A*), which
keeps the order of goal labels; a path holds at most
``max_breaks`` breaking moves (``contact broken``, ``rim cleared``).  Ties are broken
by the configuration ids of the path, so the result is deterministic.

With ``eps`` given, a bound event whose linearized velocity error cone
(:func:`planner.spatial.graph.states.error_cone`, 3.76-3.81) is empty for that
uncertainty from the entry pose is rejected: no unit velocity guarantees that
the intended event comes first from everywhere in the uncertainty box.  The
rejected transitions and the reasons are returned (``SearchResult.rejected``).
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from contacts.spec import SpatialSpec
from planner.spatial.graph import Contacts, GraphBuilder, Pending, Transition, is_goal, node_id
from planner.spatial.graph.heuristics import BREAKING_KINDS, score
from planner.spatial.graph.states import cone_verdict


@dataclass(frozen=True)
class CandidatePath:
    configurations: tuple[str, ...]
    contacts: tuple[Contacts, ...]
    transitions: tuple[Transition, ...]
    scores: tuple[dict, ...]  # per transition
    cost: float
    start_x: np.ndarray

    @property
    def breaks(self) -> int:
        return sum(1 for t in self.transitions if t.kind in ("contact broken", "rim cleared"))


@dataclass(frozen=True)
class SearchResult:
    paths: list[CandidatePath]
    expansions: int
    exhausted: bool  # the frontier emptied before max_expansions
    # transitions rejected for an empty velocity error cone: (transition, reason, entry x)
    rejected: tuple = ()
    eps: float | None = None  # the uncertainty the cones were checked with (None: not)
    # the search with cone rejection found no path; these paths come from a second
    # search without it (not guaranteed under the uncertainty)
    strict_failed: bool = False
    strict_expansions: int | None = None
    # transitions not expanded because ``forbid`` refused their target: (transition, reason)
    forbidden: tuple = ()


class _Frontier:
    """The labels and pending events still to pop, by cost plus estimate to go (ties: the
    path's configuration ids, then insertion order), and the transitions ``forbid`` refused."""

    def __init__(self, builder: GraphBuilder, weights: dict, revisits: int, max_breaks: int,
                 forbid: Callable | None, start: Contacts, start_x: np.ndarray):
        self.builder, self.spec, self.weights = builder, builder.spec, weights
        self.revisits, self.max_breaks, self.forbid = revisits, max_breaks, forbid
        self.forbidden: dict[tuple, tuple] = {}
        self.counter = 0
        # heap entries: (priority = cost + h, ids, counter, cost, contacts, x, trail,
        #                x_parent, pending)
        self.heap = [(round(cost_to_go(start, weights), 12), (node_id(start),), self.counter, 0.0,
                      start, start_x, (), None, None)]

    def pop(self) -> tuple:
        """The next entry: a label, or a pending event (its last item not None)."""
        return heapq.heappop(self.heap)

    def push(self, cost: float, ids: tuple, x: np.ndarray, trail: tuple, t: Transition) -> None:
        """Queue the label transition ``t`` leads to, unless the path may not take it."""
        tid = node_id(t.target)
        if ids.count(tid) > self.revisits:
            return
        if t.kind in BREAKING_KINDS and \
                sum(1 for u in trail if u.kind in BREAKING_KINDS) >= self.max_breaks:
            return
        why = self.forbid(t) if self.forbid is not None else None
        if why:
            self.forbidden.setdefault((node_id(t.source), tid, t.kind), (t, why))
            return
        self.builder.add_edge(t)
        c = round(cost + score(t, self.spec, self.weights)["total"], 12)
        self.counter += 1
        heapq.heappush(self.heap, (round(c + cost_to_go(t.target, self.weights), 12), ids + (tid,),
                                   self.counter, c, t.target, t.target_x, trail + (t,), x, None))

    def expand(self, cost: float, ids: tuple, cur: Contacts, x: np.ndarray, trail: tuple) -> None:
        """Queue a label's transitions, and its pending events at a lower bound of their cost."""
        ts, pending = self.builder.transitions_lazy(cur, x)
        for t in ts:
            self.push(cost, ids, x, trail, t)
        for p in pending:
            lb = pending_lower_bound(p, self.spec, self.weights, ids, trail, self.max_breaks)
            if lb is None:
                continue
            self.counter += 1
            heapq.heappush(self.heap, (round(cost + lb, 12), ids, self.counter, cost, cur, x, trail,
                                       None, p))


def _cone_rejected(t: Transition, x_parent: np.ndarray, cid: str, spec: SpatialSpec, eps: float,
                   verdicts: dict, rejected: dict) -> bool:
    """Whether the move into a popped label has an empty error cone (recorded in ``rejected``)."""
    hit = verdicts.get(id(t))
    if hit is None or hit[0] is not t or hit[1] is not x_parent:
        hit = verdicts[id(t)] = (t, x_parent, cone_verdict(t, x_parent, spec, eps))
    v = hit[2]
    if v is not None and v["empty"]:
        rejected.setdefault((node_id(t.source), cid, t.kind), (t, v["reason"], x_parent))
        return True
    return False


def k_best_paths(builder: GraphBuilder, start: Contacts, start_x: np.ndarray, k: int,
                 weights: dict, max_expansions: int = 400, max_depth: int = 10,
                 max_breaks: int = 1, eps: float | None = None, goal=None,
                 forbid=None, revisits: int = 0) -> SearchResult:
    """``goal(contacts, spec, x)``: the goal test (default :func:`is_goal`);
    ``forbid(transition)``: a reason not to expand the transition's target, or None
    (default: none is forbidden) -- e.g. a wedging state
    (:func:`planner.spatial.corner.path.wedge_reason`); ``revisits``: how many times a
    path may re-enter a configuration it left (default 0: simple paths; a re-entry is
    a new state, from another pose, and counts ``k`` pops of its own)."""
    spec: SpatialSpec = builder.spec
    goal = is_goal if goal is None else goal
    rejected: dict[tuple, tuple] = {}
    builder.add_node(start, start_x)
    frontier = _Frontier(builder, weights, revisits, max_breaks, forbid, start, start_x)
    pops: dict[str, int] = {}
    found: list[CandidatePath] = []
    expansions = 0
    verdicts: dict[int, tuple] = {}
    while frontier.heap and len(found) < k and expansions < max_expansions:
        _prio, ids, _, cost, cur, x, trail, x_parent, pend = frontier.pop()
        if pend is not None:
            # an event queued at a lower bound of its cost (continuation or contact
            # made): resolve it now and queue its transitions at their real costs
            # (>= the bound, so the order of real labels is that of eager expansion)
            for t in builder.resolve(pend):
                frontier.push(cost, ids, x, trail, t)
            continue
        cid = ids[-1]
        visit = (cid, ids.count(cid))
        if pops.get(visit, 0) >= k:
            continue
        # the cone of the move into this label, checked when the label is popped
        # (labels left on the frontier never need it; the order is unchanged)
        if eps is not None and trail and _cone_rejected(trail[-1], x_parent, cid, spec, eps,
                                                         verdicts, rejected):
            continue
        pops[visit] = pops.get(visit, 0) + 1
        if len(ids) > 1 and goal(cur, spec, x):
            found.append(_path(ids, trail, start_x, spec, weights, cost))
            continue
        if len(ids) > max_depth:
            continue
        expansions += 1
        frontier.expand(cost, ids, cur, x, trail)
    rej = tuple(rejected[k] for k in sorted(rejected))
    forbidden = frontier.forbidden
    return SearchResult(found, expansions, not frontier.heap, rej, eps,
                        forbidden=tuple(forbidden[k] for k in sorted(forbidden)))


def cost_to_go(contacts: Contacts, weights: dict) -> float:
    """Admissible, consistent estimate of the cost still to go (A*): a goal has no
    bottom-edge contact and one transition ends at most one (its event contact), so a
    configuration with n bottom-edge contacts needs at least n more transitions, each
    costing at least step + dof (DOF >= 1: 1/11) + corner (at most two corner contacts:
    1/3) in the weights of :mod:`planner.spatial.graph.heuristics`."""
    n = sum(1 for p, _ in contacts if p.startswith("BE"))
    return n * (weights["step"] + weights["dof"] / 11.0 + weights["corner"] / 3.0)


def pending_lower_bound(p: Pending, spec: SpatialSpec, weights, ids, trail, max_breaks) -> float | None:
    """Least score plus estimate-to-go (:func:`cost_to_go`) of any transition of pending event
    ``p`` (None: none allowed): its move is at least the event parameter's own travel;
    the other terms are those of its possible targets."""
    from planner.spatial.graph.heuristics import SCORES

    breaks = sum(1 for u in trail if u.kind in BREAKING_KINDS)
    best = None
    for tgt in p.targets:
        if node_id(tgt) in ids:
            continue
        kind = p.kind if p.kind != "bound" else (
            "rim cleared" if len(tgt) < len(p.source) else "peg corner crossed")
        if kind in BREAKING_KINDS and breaks >= max_breaks:
            continue
        probe = Transition(p.source, tgt, kind, "", p.x, p.x, p.min_move)
        v = sum(weights[n] * f(probe, spec) for n, f in SCORES.items()) + cost_to_go(tgt, weights)
        best = v if best is None else min(best, v)
    return best


def _path(ids, trail, start_x, spec, weights, cost) -> CandidatePath:
    contacts = (trail[0].source,) + tuple(t.target for t in trail)
    return CandidatePath(tuple(ids), contacts, tuple(trail),
                         tuple(score(t, spec, weights) for t in trail), float(cost), start_x)


__all__ = ["CandidatePath", "SearchResult", "k_best_paths", "cost_to_go", "pending_lower_bound"]
