"""The planar planning job: graph search, path evaluation, one wrench for the path.

spec → configuration graph → candidate paths → states → regions →
intersection → wrench.  The result is a plain dataclass; reports and figures
are written from it by :mod:`planner.planar.thesis.report` and
:mod:`planner.planar.thesis.figures`.
"""

from __future__ import annotations

from dataclasses import dataclass

from contacts import ids
from contacts.planar.model import CONFIGS, corner_crossing_tilt, planar_state
from contacts.planar.statics import Region, state_constraints
from contacts.spec import PlanarSpec
from contacts.thesis_labels import thesis_label
from planner.planar.thesis.graph import GOAL, build_graph, candidate_paths, path_cost
from planner.planar.thesis.strategy import (
    EvaluatedState,
    PlannerOptions,
    Wrench,
    choose_wrench,
    empty_reasons,
    goal_tilt,
    margins,
    path_states,
)

START = "3"


@dataclass(frozen=True)
class PathResult:
    rank: int
    configurations: list[str]
    cost: float
    transitions: list[dict]
    states: list[EvaluatedState]
    region: Region
    wrench: Wrench | None
    reasons: dict | None  # why no single region (None when one exists)


@dataclass(frozen=True)
class PlanResult:
    spec: PlanarSpec
    options: PlannerOptions
    graph_edges: list[dict]
    paths: list[PathResult]
    chosen: PathResult | None
    corner_crossing: dict
    refinement: dict | None = None


def _transitions(graph, path):
    return [{"from": a, "to": b, "kind": graph.edges[a, b]["kind"],
             "event": graph.edges[a, b]["event"], "cost": graph.edges[a, b]["cost"]}
            for a, b in zip(path[:-1], path[1:], strict=False)]


def corner_crossing_analysis(spec: PlanarSpec, cap: float) -> dict:
    """Regions of configurations 3 and 5 at θc and their overlap (Fig. 2.21)."""
    tc = corner_crossing_tilt(spec)
    r3 = Region(state_constraints(planar_state("3", tc, spec), spec.mu), cap)
    r5 = Region(state_constraints(planar_state("5", tc, spec), spec.mu), cap)
    both = r3.intersect(r5)
    return {"theta_c": tc, "region_3": r3, "region_5": r5, "overlap": both,
            "alpha_limits": both.alpha_extent(), "area": both.area()}


def plan_planar(spec: PlanarSpec, progress=None, refinement: dict | None = None) -> PlanResult:
    """Plan the planar insertion.

    ``refinement`` (from ``chamferless plan --refine-from``) may carry
    ``extra_states``: a list of ``{"configuration": label, "tilt": rad}`` that
    are added to the discretisation of the paths containing that configuration,
    so that a state where a simulated trial failed is checked explicitly.
    """
    opts = PlannerOptions.from_spec(spec)
    extra: dict[str, list[float]] = {}
    for item in (refinement or {}).get("extra_states", []):
        extra.setdefault(str(item["configuration"]), []).append(float(item["tilt"]))
    graph = build_graph(opts.costs)
    start = START
    paths = candidate_paths(graph, start, opts.k_paths)
    results: list[PathResult] = []
    for rank, path in enumerate(paths, 1):
        if progress:
            progress(rank, len(paths), "->".join(path))
        states = path_states(path, spec, opts, extra)
        region = Region.of([s.constraints for s in states], opts.mf_cap)
        if region.is_empty():
            wrench, reasons = None, empty_reasons(states, opts.mf_cap)
        else:
            wrench, reasons = choose_wrench(region, opts), None
        results.append(PathResult(rank, path, path_cost(graph, path), _transitions(graph, path),
                                  states, region, wrench, reasons))
    # Cheapest path with a wrench; among equal costs the larger margin.
    feasible = [r for r in results if r.wrench is not None]
    chosen = min(feasible, key=lambda r: (r.cost, -r.wrench.radius, r.rank)) if feasible else None
    edges = [{"from": a, "to": b, "kind": d["kind"], "cost": d["cost"]}
             for a, b, d in sorted(graph.edges(data=True), key=lambda e: (e[0], e[1]))]
    return PlanResult(spec, opts, edges, results, chosen,
                      corner_crossing_analysis(spec, opts.mf_cap), refinement)


def describe_configuration(label: str) -> dict:
    info = CONFIGS[label]
    return {"contacts": [ids.format_contact(p, h) for p, h in info.contacts],
            "thesis": thesis_label(label), "dof": info.dof,
            "sliding": info.sliding, "description": info.description}


def path_margins(result: PathResult, spec: PlanarSpec) -> list[dict]:
    return margins(result.states, result.wrench, spec) if result.wrench else []


def goal_tilt_of(spec: PlanarSpec, opts: PlannerOptions) -> float:
    return goal_tilt(spec, opts.goal_depth)


__all__ = ["GOAL", "PlanResult", "PathResult", "plan_planar", "corner_crossing_analysis",
           "describe_configuration", "path_margins", "goal_tilt_of"]
