"""k best candidate paths from a start state to the goal (lazy best-first search).

The search runs over *states* ``(configuration, entry pose)``: a transition's
move cost depends on where the peg entered the configuration, so a
configuration reached along two different paths is expanded from two
different poses.  Labels are popped in order of path cost (all costs are
non-negative, :mod:`planner.spatial_heuristics`); every configuration is
expanded at most ``k`` times and a path never revisits a configuration, so
the first ``k`` labels that reach a goal configuration are the ``k`` cheapest
simple paths found by this label-setting scheme.  Expansion stops at goal
configurations and after ``max_expansions`` pops (reported); a path holds at most
``max_breaks`` breaking moves (``contact broken``, ``rim cleared``).  Ties are broken
by the configuration ids of the path, so the result is deterministic.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from contacts.spec import SpatialSpec

from .spatial_graph import Contacts, GraphBuilder, Transition, is_goal, node_id
from .spatial_heuristics import BREAKING_KINDS, score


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


def k_best_paths(builder: GraphBuilder, start: Contacts, start_x: np.ndarray, k: int,
                 weights: dict, max_expansions: int = 400, max_depth: int = 10,
                 max_breaks: int = 1) -> SearchResult:
    spec: SpatialSpec = builder.spec
    builder.add_node(start, start_x)
    counter = 0
    heap = [(0.0, (node_id(start),), counter, start, start_x, ())]
    pops: dict[str, int] = {}
    found: list[CandidatePath] = []
    expansions = 0
    while heap and len(found) < k and expansions < max_expansions:
        cost, ids, _, cur, x, trail = heapq.heappop(heap)
        cid = ids[-1]
        if pops.get(cid, 0) >= k:
            continue
        pops[cid] = pops.get(cid, 0) + 1
        if len(ids) > 1 and is_goal(cur, spec, x):
            found.append(_path(ids, trail, start_x, spec, weights, cost))
            continue
        if len(ids) > max_depth:
            continue
        expansions += 1
        for t in builder.transitions(cur, x):
            tid = node_id(t.target)
            if tid in ids:
                continue
            if t.kind in BREAKING_KINDS and \
                    sum(1 for u in trail if u.kind in BREAKING_KINDS) >= max_breaks:
                continue
            builder.add_edge(t)
            c = cost + score(t, spec, weights)["total"]
            counter += 1
            heapq.heappush(heap, (round(c, 12), ids + (tid,), counter, t.target, t.target_x,
                                  trail + (t,)))
    return SearchResult(found, expansions, not heap)


def _path(ids, trail, start_x, spec, weights, cost) -> CandidatePath:
    contacts = (trail[0].source,) + tuple(t.target for t in trail)
    return CandidatePath(tuple(ids), contacts, tuple(trail),
                         tuple(score(t, spec, weights) for t in trail), float(cost), start_x)


__all__ = ["CandidatePath", "SearchResult", "k_best_paths"]
