"""The 3-D plan's report: ``report.yaml`` (everything, machine-readable) and
``report.md`` (the answer first, for an engineer), built from the results of
:func:`planner.spatial.graph.route.plan`.  report.yaml: lengths in the spec's units,
angles in radians, wrench moments as M/F in the spec's length unit (its
``units:`` block says so).  report.md: angles in the spec's ``angle_units``,
every number with its unit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from contacts.spec import SpatialSpec
from contacts.thesis_labels import thesis_label
from contacts.units import Display
from planner.report_text import display, report_preamble
from planner.spatial.exact.regions import passes
from planner.spatial.exact.report import (
    exact_checks,
    exact_options,
    exact_status,
    side_by_side,
    side_by_side_markdown,
)
from planner.spatial.graph import (
    GOAL_DEFINITION,
    GraphBuilder,
    contact_params,
    model,
    node_id,
)
from planner.spatial.graph.report_markdown import (
    THESIS_VERDICT,
    candidate_lines,
    cone_lines,
    evidence_lines,
    parts_lines,
    result_lines,
    sense_lines,
    sensitivity_lines,
    wrench_lines,
)
from planner.spatial.graph.states import MAX_BISECT, TOL_CHANGE
from planner.spatial.thesis.strategy import alpha_beta_grid, check_state

if TYPE_CHECKING:
    from planner.spatial.graph.route import Options, PathPlan

ASSUMPTIONS = [
    "quasi-static, rigid parts, one Coulomb coefficient mu (thesis §3.3.6)",
    "the hole is infinitely deep; the peg's side edges are unbounded above",
    "configurations: edge-edge, vertex-face and edge-corner contacts, at most five "
    "constraints (the enumerator's thesis rules); line contacts are not modelled",
    "states: the transition states, the goal's entry and one deeper state, and bisection "
    f"states where the (alpha, beta) contact-keeping verdict of neighbouring states of one "
    f"configuration differs on more than {TOL_CHANGE:g} of the grid (at most {MAX_BISECT} "
    "bisection levels)",
    "edge-corner normals are cross-sections at one phi per state (§3.5.2), searched in "
    "[0, pi/2] for the largest contact-keeping area (grid pi/8, hill-climb to pi/32)",
    "moments per unit force are capped at +-cap when a moment is bounded on one side only",
    "error cones are linearized (3.76-3.81) about the exact nominal path with the spec's "
    "uncertainty on every bound event; the search rejects a transition whose cone is empty "
    "(search.cone_rejection); contact-made, corner-left and broken-contact moves have no "
    "linearized cone",
]


def tool_wrench(w: dict, tool: dict, disp: Display | None = None) -> dict:
    """The peg-frame wrench (F = force) at the tool frame: moments about the tool origin
    ``o`` are ``M - o x F``; components in tool axes (``R`` rows = tool axes in peg frame).
    ``tool.force`` is in the spec's force unit (lbf for inch specs, else N) and lengths in
    the spec's unit, so moments come out in force unit x spec length (the ``units`` entry
    says which)."""
    a, b = w["alpha"], w["beta"]
    F = tool["force"] * np.array([math.sin(a) * math.cos(b), math.sin(a) * math.sin(b),
                                  -math.cos(a)])
    M = tool["force"] * np.array([w["mx_over_f"], w["my_over_f"], w["mz_over_f"]])
    M_tool = M - np.cross(np.array(tool["offset"]), F)
    R = tool["R"]
    f, m = R @ F, R @ M_tool
    out = {"fx": _r(f[0]), "fy": _r(f[1]), "fz": _r(f[2]), "mx": _r(m[0]), "my": _r(m[1]),
           "mz": _r(m[2]), "axes": list(tool["axes"]), "offset": [_r(v) for v in tool["offset"]]}
    if disp is not None:
        out["units"] = {"force": disp.force_unit, "moment": f"{disp.force_unit}·{disp.length}",
                        "offset": disp.length}
    return out


def _r(x: float) -> float:
    return float(f"{x:.10g}")


def _state_dict(i, s, reg, spec, wrench_ok, sens=None):
    to = spec.to_display
    names = s.pose.config.unknowns
    pos = {n: _r(to(s.pose.x[names.index(n)]) if n not in ("tx", "ty", "tz")
                 else s.pose.x[names.index(n)]) for n in s.independent}
    rv = np.array([s.rates[n] for n in s.independent])
    unit = rv / np.linalg.norm(rv)
    return {"index": i, "configuration": s.config_id, "thesis": thesis_label(s.config_id),
            "role": s.role, "dof": s.dof,
            "position": pos,
            "unit_velocity": {n: _r(u) for n, u in zip(s.independent, unit, strict=True)},
            "parameters": 2 * s.dof - 1,
            "phi": {f"contact{k + 1}": _r(v) for k, v in sorted(reg.phi.items())},
            "angles": {n: _r(s.pose.x[k]) for k, n in enumerate(("tx", "ty", "tz"))},
            "contact_keeping_area_fraction": _r(reg.area_fraction),
            "note": reg.note or None, "wrench_check": wrench_ok,
            "sensitivity": None if sens is None else _sens_dict(sens)}


def _sens_dict(s) -> dict:
    def rr(v):
        return None if v is None else _r(v)

    return {"position": rr(s.position), "mu": rr(s.mu), "clearance": rr(s.clearance),
            "position_by_parameter": {k: _r(v) for k, v in s.by_parameter.items()},
            "area_change": {k: _r(v) for k, v in s.area_change.items()},
            "note": s.note or None}


def chosen_plan(plans: list[PathPlan]) -> PathPlan:
    """The reported plan: the first with a single-step strategy, else the first with steps."""
    return next((p for p in plans if p.single is not None), None) or next(
        (p for p in plans if p.steps), plans[0])


def graph_section(builder) -> dict:
    """The configurations and transitions the search discovered (``export --graphml``)."""
    g = builder.graph
    nodes = [{"id": n, "type": a.get("type"), "dof": a.get("dof"), "goal": bool(a.get("goal"))}
             for n, a in sorted(g.nodes(data=True))]
    edges = [{"from": a, "to": b, "kind": d.get("kind")} for a, b, d in sorted(g.edges(data=True))]
    return {"nodes": len(nodes), "node_list": nodes, "edges": edges}


CONVENTIONS = {
    "peg_frame": "origin on the peg axis L above the bottom face; z up the axis, "
                 "x along l, y along w (Fig. 3.9)",
    "hole_frame": "origin at corner C00; z' up out of the hole (Fig. 3.9)",
    "pose": "the hole relative to the peg: R = C R' + R0, C = ROT(z',tz) ROT(y',ty) "
            "ROT(x',tx) (3.35-3.41)",
    "force": "F (sin a cos b, sin a sin b, -cos a) through the peg-frame origin (3.73)",
    "moments": "M/F about the peg-frame origin, in the spec's length unit",
    "parameters": "contact parameters are named by contact position: contact k has "
                  "peg parameter letter k and hole parameter letter k + 'p'",
}


def _plan_sensitivities(spec: SpatialSpec, opts: Options, plans: list) -> dict:
    """Each plan's per-state sensitivities and their means, by rank (one shared cache)."""
    from planner.spatial.thesis.sensitivity import path_sensitivity

    A, B = alpha_beta_grid(opts.grid)
    cap = 3 * spec.to_display(spec.L + max(spec.l, spec.w))
    scache: dict = {}
    return {p.rank: path_sensitivity(p.states, p.regions, spec, A, B, cap, cache=scache)
            for p in plans}


def _candidate_paths(plans: list, builder: GraphBuilder, sens: dict, spec: SpatialSpec) -> list[dict]:
    """Every candidate path, in listing order, with its score explained."""
    from planner.spatial.thesis.sensitivity import rank_key

    to = spec.to_display
    cand = []
    # Listing order: score, then (ties only) the mean position sensitivity (§3.6.1).
    for p in sorted(plans, key=lambda q: rank_key(q.path.cost, sens[q.rank][1]["position"])):
        cand.append({
            "rank": p.rank, "configurations": list(p.path.configurations),
            "types": [builder.graph.nodes[c]["type"] for c in p.path.configurations],
            "cost": _r(p.path.cost),
            "score_explained": [
                f"{t.kind} -> {node_id(t.target)}: " + ", ".join(
                    f"{k} {v:.4g}" for k, v in sc.items()) + f"; {t.event}"
                for t, sc in zip(p.path.transitions, p.path.scores, strict=True)],
            "single_step_strategy_exists": p.single is not None,
            "steps": len(p.steps),
            "cones_empty": [c["transition"] for c in p.cones if c.get("empty")],
            "guaranteed_under_uncertainty": not any(c.get("empty") for c in p.cones),
            "max_uncertainty_with_nonempty_cones": _r(to(p.max_eps)),
            "mean_sensitivity": {k: (None if v is None else _r(v))
                                 for k, v in sens[p.rank][1].items()},
        })
    return cand


def _strategy_steps(st: PathPlan, opts: Options, spec: SpatialSpec) -> list[dict]:
    """The chosen plan's steps: wrench, segment, margins, switch condition (and tool wrench)."""
    steps = []
    for s in st.steps:
        w = s.wrench.as_dict(_r)
        step = {"wrench": w, "segment": [s.first, s.last],
                "margin": _r(s.wrench.margin), "angle_margin": _r(s.wrench.angle_margin),
                "moment_halfwidths": [_r(v) for v in s.wrench.moment_halfwidths],
                "switch_condition": None if s.switch_state is None else {
                    "state": s.switch_state,
                    "configuration": st.states[s.switch_state].config_id,
                    "contacts": [f"{a}/{b}" for a, b in st.states[s.switch_state].contacts],
                    "keeps_contacts": s.switch_keeps_contacts, "jams_there": s.switch_jams}}
        if opts.tool:
            step["tool_wrench"] = tool_wrench(w, opts.tool, Display.of_spec(spec))
        steps.append(step)
    return steps


def _wrench_checks(st: PathPlan, formulation: str) -> list:
    """Per state of the chosen plan: does its step's wrench pass (None: no step covers it)."""
    checks = []
    exact = formulation == "exact"
    evs = exact_checks(st) if exact else None
    for i, reg in enumerate(st.regions):
        seg = next((s for s in st.steps if s.first <= i <= s.last), None)
        checks.append(None if seg is None else bool(passes(evs[i])) if exact else
                      check_state(reg, seg.wrench, formulation)["ok"])
    return checks


def _parts(spec: SpatialSpec) -> dict:
    """The peg and hole dimensions, friction and uncertainty (spec units)."""
    to = spec.to_display
    return {"peg_length": _r(to(spec.l)), "peg_width": _r(to(spec.w)),
            "hole_length": _r(to(spec.lp)), "hole_width": _r(to(spec.wp)),
            "clearance_length": _r(to(spec.lp - spec.l)),
            "clearance_width": _r(to(spec.wp - spec.w)),
            "force_distance": _r(to(spec.L)), "mu": _r(spec.mu),
            "uncertainty": _r(to(spec.uncertainty))}


def _options(opts: Options, to: Callable[[float], float]) -> dict:
    """The planner options the report was made with."""
    exact = opts.formulation == "exact"
    return {"k_paths": opts.k_paths, "weights": dict(opts.weights),
            "formulation": opts.formulation, "grid": opts.grid,
            **(exact_options(opts.exact_grid) if exact else {}),
            "max_expansions": opts.max_expansions,
            "goal_depth": _r(to(opts.goal_depth))}


def _initial_condition(start: tuple, spec: SpatialSpec) -> dict:
    """The start configuration, its pose and contact parameters (spec units, rad)."""
    to = spec.to_display
    x0 = start[1]
    cfg0 = model(start[0], spec)
    return {
        "configuration": node_id(start[0]), "thesis": thesis_label(node_id(start[0])),
        "pose": {n: _r(x0[i] if i < 3 else to(x0[i])) for i, n in
                 enumerate(("tx", "ty", "tz", "Rx", "Ry", "Rz"))},
        "contact_parameters": {k: _r(to(v)) for k, v in contact_params(cfg0, x0).items()},
    }


def _chosen_path(st: PathPlan, spec: SpatialSpec, checks: list, sens_states: list) -> dict:
    """The chosen path: configurations, states (with checks and sensitivities), error cones."""
    return {"rank": st.rank, "configurations": list(st.path.configurations),
            "thesis": [thesis_label(c) for c in st.path.configurations],
            "states": [_state_dict(i, s, r, spec, checks[i], sens_states[i])
                       for i, (s, r) in enumerate(zip(st.states, st.regions,
                                                      strict=True))],
            "error_cones": [_cone_dict(c, spec) for c in st.cones]}


def _sensitivity_section(spec: SpatialSpec, chosen_mean: dict) -> dict:
    """Eq. 3.84's definition, the perturbations used and the chosen path's mean factors."""
    from planner.spatial.thesis.sensitivity import CLEARANCE_FRACTION, D_MU

    to = spec.to_display
    d_clear = CLEARANCE_FRACTION * spec.clearance
    return {
        "definition": "eq. 3.84: S_A = (1/d) sum over Mx/F, My/F, Mz/F of the integral, "
                      "over the (alpha, beta) points kept by both A and A+d, of the length "
                      "of the symmetric difference of the two M_i/F sliding intervals; "
                      "central (mean of +d and -d); trapezoid rule on the strategy grid",
        "perturbations": {
            "position": f"each independent position parameter of the state by +-eps = "
                        f"{_r(to(spec.uncertainty))} {spec.units} (angles by eps/L), the "
                        "others held, dependents re-solved; S_position = Euclidean norm "
                        "over the parameters",
            "mu": f"+-{D_MU}",
            "clearance": f"hole length and width by +-{CLEARANCE_FRACTION} x min(l'-l, "
                         f"w'-w) = {_r(to(d_clear))} {spec.units}, independent "
                         "parameters held",
        },
        "units": {"position": "rad^2", "mu": f"{spec.units} rad^2",
                  "clearance": "rad^2",
                  "area_change": "rad^2 per unit parameter (2-D region change, not in "
                                 "3.84)"},
        "chosen_path_mean": {k: (None if v is None else _r(v))
                             for k, v in chosen_mean.items()},
        "candidate_order": "by score; equal scores (9 significant digits) by the lower "
                           "mean position sensitivity",
    }


def build_report(spec, opts, builder, res, plans, start, command="plan",
                 figures: list[str] | None = None) -> dict:
    """report.yaml of the thesis pipeline: everything, machine-readable."""
    to = spec.to_display
    st = chosen_plan(plans)
    sens = _plan_sensitivities(spec, opts, plans)
    cand = _candidate_paths(plans, builder, sens, spec)
    steps = _strategy_steps(st, opts, spec)
    exact = opts.formulation == "exact"
    checks = _wrench_checks(st, opts.formulation)
    complete = bool(st.steps) and st.steps[-1].last == len(st.states) - 1
    report = {
        **report_preamble(spec, command),
        "parts": _parts(spec),
        "conventions": dict(CONVENTIONS),
        "status": exact_status(complete, st.reasons, st.steps) if exact else {
            "verdict": "certified by the thesis's sliding model only (necessary, not "
                       "sufficient): check and simulate it", "why": THESIS_VERDICT},
        "assumptions": ASSUMPTIONS,
        "options": _options(opts, to),
        "goal": GOAL_DEFINITION,
        "initial_condition": _initial_condition(start, spec),
        "search": {"expansions": res.expansions, "exhausted": res.exhausted,
                   "configurations_discovered": builder.graph.number_of_nodes(),
                   "transitions_discovered": builder.graph.number_of_edges(),
                   "cone_rejection": _rejection_dict(res, spec)},
        "graph": graph_section(builder),
        "candidate_paths": cand,
        "chosen_path": _chosen_path(st, spec, checks, sens[st.rank][0]),
        "strategy": {"formulation": opts.formulation,
                     "single_step_exists": st.single is not None,
                     "why_no_single_step": st.reasons or None,
                     "complete": complete,
                     "steps": steps},
        **({"verdicts_side_by_side": side_by_side(st)} if exact else {}),
        "sensitivity": _sensitivity_section(spec, sens[st.rank][1]),
        "figures": list(figures or []),
    }
    return report


def _rejection_dict(res, spec) -> dict:
    to = spec.to_display
    rej = [{"transition": f"{node_id(t.source)} -> {node_id(t.target)}", "kind": t.kind,
            "why": why} for t, why, _x in res.rejected]
    out = {"uncertainty": _r(to(spec.uncertainty)),
           "rule": "a bound event whose linearized velocity error cone (3.76-3.81) is empty "
                   "for the spec's uncertainty from the entry pose is rejected",
           "rejected_transitions": rej, "paths_surviving": not res.strict_failed}
    if res.strict_failed:
        out["note"] = (f"no path to the goal survives the cone rejection at uncertainty "
                       f"{to(spec.uncertainty):.4g} {spec.units} ({res.strict_expansions} "
                       "expansions); the candidate paths below come from the search without "
                       "it and are not guaranteed under that uncertainty (see each path's "
                       "max_uncertainty_with_nonempty_cones)")
    return out


def _cone_dict(c, spec):
    to = spec.to_display
    out = {"transition": c["transition"], "event_parameter": c.get("event_parameter"),
           "empty": bool(c.get("empty")), "why_empty": c.get("reason")}
    if c.get("bounds") is not None:
        out["rate_bounds"] = {k: (None if v is None else [None if b is None else _r(b)
                                                          for b in v])
                              for k, v in c["bounds"].items()}
    if c.get("center"):
        out["chosen_rates"] = {k: _r(v) for k, v in c["center"].items()}
    if c.get("propagated"):
        out["propagated_halfwidth"] = {k: _r(to(v)) for k, v in c["propagated"].items()}
    if c.get("note"):
        out["note"] = c["note"]
    return out


def build_markdown(r: dict) -> str:
    """report.md: the answer first (verdict, wrench, what to sense), then the evidence."""
    disp = display(r)
    au = disp.angle_label
    u = r["units"]["length"]
    lines = result_lines(r)
    lines += wrench_lines(r["strategy"], disp, u)
    lines += sense_lines(r, u)
    lines += side_by_side_markdown(r)
    lines += parts_lines(r, u)
    lines += evidence_lines(r)
    lines += candidate_lines(r, u)
    lines += cone_lines(r, u)
    lines += sensitivity_lines(r, u)
    lines += ["## Goal", "", r["goal"], "", "## Assumptions", ""]
    lines += [f"- {a}" for a in r["assumptions"]]
    lines += ["", f"Units: lengths and M/F in {u}, angles in {au} here; report.yaml keeps "
              "angles in rad, as its `units:` block says."]
    return "\n".join(lines) + "\n"
