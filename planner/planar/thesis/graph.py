"""The planar configuration graph (thesis §2.4.2, Figs 2.8–2.10) and its search.

Nodes are the 14 configurations 1–7, 1′–7′ plus the goal ``inserted`` (the
peg in the hole, deeper than the goal depth).  Edges are the physically
possible transitions of a sliding peg, each with a kind and a cost:

* ``corner crossing`` (Fig. 2.10): 3 → 5 at θ = θc, when the peg's upper
  bottom corner passes the hole corner it was resting on;
* ``contact made``: a second contact appears (DOF 2 → 1), or a corner drops
  past the rim onto the next element (1 → 2, 7 → 4);
* ``contact broken``: a two-point state loses one contact (allowed only as an
  explicit, penalised move: the thesis avoids it, §2.3.2);
* ``tilt through zero`` (Fig. 2.9, plane-plane contact): the tilt changes
  sign, to the primed mirror configuration;
* ``depth reached``: the peg, inside the hole, reaches the goal depth.

Costs are heuristic (§3.2.1): moves that reduce the degrees of freedom or
keep them are cheap; breaking contacts and tilting through zero are dear.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import islice

import networkx as nx

from contacts.planar.model import CONFIGS, LABELS

GOAL = "inserted"

DEFAULT_COSTS = {
    "corner crossing": 1.0,
    "contact made": 1.0,
    "depth reached": 1.0,
    "contact broken": 5.0,
    "tilt through zero": 8.0,
}


@dataclass(frozen=True)
class Transition:
    source: str
    target: str
    kind: str
    event: str  # what happens, in words


def _base_transitions() -> list[Transition]:
    """Transitions among the unprimed configurations; primed ones mirror them."""
    return [
        Transition("1", "2", "contact made", "VR passes CR and drops; CR now touches FR"),
        Transition("7", "4", "contact made", "VR passes CL and drops; CL now touches FB"),
        Transition("2", "3", "contact made", "FB comes down onto CL"),
        Transition("4", "3", "contact made", "FR comes over onto CR"),
        Transition("2", "5", "contact made", "VL passes below the rim clear of CL and meets WL"),
        Transition("6", "5", "contact made", "FR comes over onto CR"),
        Transition("3", "5", "corner crossing", "VL passes CL at θ = θc = arccos(d/D)"),
        Transition("3", "2", "contact broken", "FB lifts off CL"),
        Transition("3", "4", "contact broken", "FR leaves CR"),
        Transition("5", "6", "contact broken", "FR leaves CR"),
        Transition("5", "2", "contact broken", "VL leaves WL"),
        Transition("5", GOAL, "depth reached", "the tip reaches the goal depth"),
        Transition("6", GOAL, "depth reached", "the tip reaches the goal depth"),
    ]


def _prime(label: str) -> str:
    return label if label == GOAL else CONFIGS[label].mirror


def transitions() -> list[Transition]:
    base = _base_transitions()
    out = list(base)
    out += [Transition(_prime(t.source), _prime(t.target), t.kind, t.event + " (mirrored)")
            for t in base]
    for b in ("1", "5", "6"):  # plane-plane contact lets the tilt pass through zero
        for src, dst in ((b, b + "'"), (b + "'", b)):
            out.append(Transition(src, dst, "tilt through zero",
                                  "the tilt passes through zero via a plane-plane contact"))
    return out


def build_graph(costs: dict[str, float] | None = None) -> nx.DiGraph:
    costs = {**DEFAULT_COSTS, **(costs or {})}
    g = nx.DiGraph()
    for label in LABELS:
        info = CONFIGS[label]
        g.add_node(label, dof=info.dof, contacts=info.contacts)
    g.add_node(GOAL, dof=1, contacts=())
    for t in transitions():
        g.add_edge(t.source, t.target, kind=t.kind, event=t.event, cost=costs[t.kind])
    return g


def candidate_paths(graph: nx.DiGraph, start: str, k: int = 5) -> list[list[str]]:
    """The k cheapest simple paths from ``start`` to the goal (ties broken by name)."""
    paths = nx.shortest_simple_paths(graph, start, GOAL, weight="cost")
    return [list(p) for p in islice(paths, k)]


def path_cost(graph: nx.DiGraph, path: list[str]) -> float:
    return float(sum(graph.edges[a, b]["cost"] for a, b in zip(path[:-1], path[1:], strict=False)))
