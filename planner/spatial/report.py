"""The 3-D plan's report: ``report.yaml`` (everything, machine-readable) and
``report.md`` (the answer first, for an engineer), built from the results of
:func:`planner.spatial.plan.plan`.  report.yaml: lengths in the spec's units,
angles in radians, wrench moments as M/F in the spec's length unit (its
``units:`` block says so).  report.md: angles in the spec's ``angle_units``,
every number with its unit.
"""

from __future__ import annotations

import math

import numpy as np

from contacts.thesis_labels import thesis_label
from contacts.units import Display
from planner import __version__
from planner.report_text import display, figure, force_note, measured
from planner.spatial.exact_regions import passes
from planner.spatial.exact_report import (
    exact_checks,
    exact_options,
    exact_status,
    side_by_side,
    side_by_side_markdown,
)
from planner.spatial.graph import (
    GOAL_DEFINITION,
    contact_params,
    model,
    node_id,
)
from planner.spatial.states import MAX_BISECT, TOL_CHANGE
from planner.spatial.strategy import _grid, check_state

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


def _md_label(cid: str) -> str:
    """The thesis's case beside an id in report.md (contacts.thesis_labels)."""
    label = thesis_label(cid)
    return f" — {label}" if label else ""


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


def _chosen(plans):
    """The reported plan: the first with a single-step strategy, else the first with steps."""
    return next((p for p in plans if p.single is not None), None) or next(
        (p for p in plans if p.steps), plans[0])


THESIS_VERDICT = (
    "this strategy is certified only by the thesis's sliding model (the delta test), which is "
    "necessary for a wrench to work but not sufficient.  Run `chamferless check` (the exact "
    "damped Coulomb mode) and `chamferless simulate` before trusting it: on the thesis's own "
    "peg from Case 1, check refuses it and it inserts in 0 % of simulated trials.  For a "
    "strategy that inserts, plan without --start thesis (the planner's corner-first start).")


def graph_section(builder) -> dict:
    """The configurations and transitions the search discovered (``export --graphml``)."""
    g = builder.graph
    nodes = [{"id": n, "type": a.get("type"), "dof": a.get("dof"), "goal": bool(a.get("goal"))}
             for n, a in sorted(g.nodes(data=True))]
    edges = [{"from": a, "to": b, "kind": d.get("kind")} for a, b, d in sorted(g.edges(data=True))]
    return {"nodes": len(nodes), "node_list": nodes, "edges": edges}


def build_report(spec, opts, builder, res, plans, start, command="plan",
                 figures: list[str] | None = None) -> dict:
    from planner.spatial.sensitivity import (
        CLEARANCE_FRACTION,
        D_MU,
        path_sensitivity,
        rank_key,
    )

    to = spec.to_display
    chosen = _chosen(plans)
    A, B = _grid(opts.grid)
    cap = 3 * spec.to_display(spec.L + max(spec.l, spec.w))
    scache: dict = {}
    sens = {p.rank: path_sensitivity(p.states, p.regions, spec, A, B, cap, cache=scache)
            for p in plans}
    d_clear = CLEARANCE_FRACTION * min(spec.lp - spec.l, spec.wp - spec.w)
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
    st = chosen
    steps = []
    for k, s in enumerate(st.steps):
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
        del k
    checks = []
    exact = opts.formulation == "exact"
    evs = exact_checks(st) if exact else None
    for i, reg in enumerate(st.regions):
        seg = next((s for s in st.steps if s.first <= i <= s.last), None)
        checks.append(None if seg is None else bool(passes(evs[i])) if exact else
                      check_state(reg, seg.wrench, opts.formulation)["ok"])
    complete = bool(st.steps) and st.steps[-1].last == len(st.states) - 1
    x0 = start[1]
    cfg0 = model(start[0], spec)
    report = {
        "chamferless_version": __version__,
        "command": command,
        "kind": "spatial",
        "spec": spec.echo(),
        "units": {"length": spec.units, "angle": "rad", "m_over_f": spec.units},
        "parts": {"peg_length": _r(to(spec.l)), "peg_width": _r(to(spec.w)),
                  "hole_length": _r(to(spec.lp)), "hole_width": _r(to(spec.wp)),
                  "clearance_length": _r(to(spec.lp - spec.l)),
                  "clearance_width": _r(to(spec.wp - spec.w)),
                  "force_distance": _r(to(spec.L)), "mu": _r(spec.mu),
                  "uncertainty": _r(to(spec.uncertainty))},
        "conventions": {
            "peg_frame": "origin on the peg axis L above the bottom face; z up the axis, "
                         "x along l, y along w (Fig. 3.9)",
            "hole_frame": "origin at corner C00; z' up out of the hole (Fig. 3.9)",
            "pose": "the hole relative to the peg: R = C R' + R0, C = ROT(z',tz) ROT(y',ty) "
                    "ROT(x',tx) (3.35-3.41)",
            "force": "F (sin a cos b, sin a sin b, -cos a) through the peg-frame origin (3.73)",
            "moments": "M/F about the peg-frame origin, in the spec's length unit",
            "parameters": "contact parameters are named by contact position: contact k has "
                          "peg parameter letter k and hole parameter letter k + 'p'",
        },
        "status": exact_status(complete, st.reasons, st.steps) if exact else {
            "verdict": "certified by the thesis's sliding model only (necessary, not "
                       "sufficient): check and simulate it", "why": THESIS_VERDICT},
        "assumptions": ASSUMPTIONS,
        "options": {"k_paths": opts.k_paths, "weights": dict(opts.weights),
                    "formulation": opts.formulation, "grid": opts.grid,
                    **(exact_options(opts.exact_grid) if exact else {}),
                    "max_expansions": opts.max_expansions,
                    "goal_depth": _r(to(opts.goal_depth))},
        "goal": GOAL_DEFINITION,
        "initial_condition": {
            "configuration": node_id(start[0]), "thesis": thesis_label(node_id(start[0])),
            "pose": {n: _r(x0[i] if i < 3 else to(x0[i])) for i, n in
                     enumerate(("tx", "ty", "tz", "Rx", "Ry", "Rz"))},
            "contact_parameters": {k: _r(to(v)) for k, v in contact_params(cfg0, x0).items()},
        },
        "search": {"expansions": res.expansions, "exhausted": res.exhausted,
                   "configurations_discovered": builder.graph.number_of_nodes(),
                   "transitions_discovered": builder.graph.number_of_edges(),
                   "cone_rejection": _rejection_dict(res, spec)},
        "graph": graph_section(builder),
        "candidate_paths": cand,
        "chosen_path": {"rank": st.rank, "configurations": list(st.path.configurations),
                        "thesis": [thesis_label(c) for c in st.path.configurations],
                        "states": [_state_dict(i, s, r, spec, checks[i], sens[st.rank][0][i])
                                   for i, (s, r) in enumerate(zip(st.states, st.regions,
                                                                  strict=True))],
                        "error_cones": [_cone_dict(c, spec) for c in st.cones]},
        "strategy": {"formulation": opts.formulation,
                     "single_step_exists": st.single is not None,
                     "why_no_single_step": st.reasons or None,
                     "complete": complete,
                     "steps": steps},
        **({"verdicts_side_by_side": side_by_side(st)} if exact else {}),
        "sensitivity": {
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
                                 for k, v in sens[st.rank][1].items()},
            "candidate_order": "by score; equal scores (9 significant digits) by the lower "
                               "mean position sensitivity",
        },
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


def figure_caption(name: str, r: dict) -> str:
    """The one-line caption of a figure of this report."""
    disp = display(r)
    u = r["units"]["length"]
    au = disp.angle_label
    if name == "config_space_paths.png":
        return (f"Every candidate path in configuration space: the peg's roll, pitch and yaw "
                f"(tx, ty, tz, {au}) and the depth of its bottom-face centre ({u}) per state, "
                f"the chosen path thick (filled marker: a configuration's entry state, open: its "
                f"event state); bottom middle: the chosen path's states on (tx, ty) with their "
                f"linearized ±ε error boxes (outlines; dashed: clipped near a singularity).")
    if name.startswith("strategy_step"):
        k = int(name[len("strategy_step"):-len(".png")])
        st = r["strategy"]["steps"][k - 1]
        return (f"Step {k} (states {st['segment'][0]}–{st['segment'][1]}): left, the force "
                f"directions (α, β in {au}) that keep each state's contacts (one outline per "
                f"state; light grey: all of them, dark grey: and every M/F interval non-empty); "
                f"right, the Mx/F, My/F, Mz/F intervals ({u}) against α at the chosen β "
                f"(solid upper, dashed lower surfaces; dotted band: the common interval); red "
                f"star: the chosen wrench." + (
                    "  The regions drawn are the thesis's δ regions, for comparison only: the "
                    "wrench (star) was chosen from the exact damped-Coulomb regions, which are "
                    "not drawn." if r["strategy"]["formulation"] == "exact" else ""))
    if name.startswith("state_"):
        i = int(name[len("state_"):-len(".png")])
        states = r["chosen_path"]["states"]
        s = states[i] if i < len(states) else {"configuration": "?", "role": "?"}
        return (f"State {i} ({s['role']}) in the hole frame ({u}): the hole's rim and walls, the "
                f"peg (blue) from its bottom face up to the force point, its contacts "
                f"`{s['configuration']}` (red dots) and the force of the step covering it "
                f"(dark red arrow).")
    return name


def _tool_lines(steps: list[dict], disp) -> list[str]:
    """The tool-frame wrench table (only when the spec has a ``tool:`` section)."""
    if not any("tool_wrench" in s for s in steps):
        return []
    t0 = next(s["tool_wrench"] for s in steps if "tool_wrench" in s)
    fu, mu_ = disp.force_unit, disp.moment_unit
    lines = [f"**At the robot's tool frame** (axes {', '.join(t0['axes'])} as signed peg axes, "
             f"origin {', '.join(f'{v:g}' for v in t0['offset'])} {disp.length} from the force "
             f"point; {force_note(disp)}): command", "",
             f"| step | Fx ({fu}) | Fy ({fu}) | Fz ({fu}) | Mx ({mu_}) | My ({mu_}) | Mz ({mu_}) |",
             "|---|---|---|---|---|---|---|"]
    for k, s in enumerate(steps, 1):
        t = s.get("tool_wrench")
        if t is None:
            continue
        m = [disp.moment_value(t[c]) for c in ("mx", "my", "mz")]
        lines.append(f"| {k} | {t['fx']:.4g} | {t['fy']:.4g} | {t['fz']:.4g} | {m[0]:.4g} | "
                     f"{m[1]:.4g} | {m[2]:.4g} |")
    return lines + [""]


def build_markdown(r: dict) -> str:
    """report.md: the answer first (verdict, wrench, what to sense), then the evidence."""
    disp = display(r)
    au = disp.angle_label
    u = r["units"]["length"]
    pt = r["parts"]
    ic = r["initial_condition"]["configuration"]
    st = r["strategy"]
    figs = r.get("figures") or []
    lines = [f"# 3-D insertion plan: {r['spec'].get('name') or 'rectangular peg'}", "",
             f"chamferless {r['chamferless_version']} · sliding model: `{st['formulation']}` · "
             "the thesis's start (`--start thesis`)", ""]
    verdict = THESIS_VERDICT
    if st["formulation"] == "exact":
        why = r["status"].get("why")
        verdict = r["status"]["verdict"] + (f": {why}" if why else "") + "."
    lines += ["## Result", "", f"**Verdict:** {verdict}  {measured(r)}", ""]
    lines += ["## The wrench to command", ""]
    if st["single_step_exists"]:
        lines.append("**One wrench carries the peg along the whole chosen path.**")
    else:
        lines.append(f"**No single wrench works for the whole chosen path** under the "
                     f"{st['formulation']} model; a {len(st['steps'])}-step strategy "
                     f"{'covers it' if st['complete'] else 'covers only part of it'}:")
    lines += ["", f"| step | states | α ({au}) | β ({au}) | Mx/F ({u}) | My/F ({u}) | "
              f"Mz/F ({u}) | admissible range | margin "
              f"({'per unit force' if st['formulation'] == 'exact' else u}) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for k, s in enumerate(st["steps"], 1):
        w = s["wrench"]
        hw = s.get("moment_halfwidths") or [0.0, 0.0, 0.0]
        rng = (f"α, β within {disp.ang(s['angle_margin'], 3)}; M/F within ±"
               + ", ±".join(f"{v:.3g}" for v in hw) + f" {u}")
        lines.append(f"| {k} | {s['segment'][0]}–{s['segment'][1]} | {disp.ang_num(w['alpha'])} | "
                     f"{disp.ang_num(w['beta'])} | {w['mx_over_f']:.4g} | {w['my_over_f']:.4g} | "
                     f"{w['mz_over_f']:.4g} | {rng} | {s['margin']:.3g} |")
    lines += ["", "α tilts the force from the peg axis, β is its azimuth; moments per unit force "
              "are about the force point, in the peg frame, and the force magnitude is free.", ""]
    lines += _tool_lines(st["steps"], disp)
    lines += ["## What to sense", ""]
    for k, s in enumerate(st["steps"], 1):
        sc = s["switch_condition"]
        if sc:
            lines.append(f"- step {k} → {k + 1}: sense contact (force/torque or position); "
                         f"switch when contacts {', '.join(sc['contacts'])} are made (state "
                         f"{sc['state']}; contacts kept: {sc['keeps_contacts']}, jams there: "
                         f"{sc['jams_there']}).")
        else:
            lines.append(f"- step {k}: hold the wrench until the goal (the bottom face "
                         f"{r['options']['goal_depth']:.4g} {u} into the hole)"
                         + ("" if st["complete"] else "; the strategy stops short of it") + ".")
    lines += ["", "A switch at a state where the peg jams is deliberate (§3.5.4): the next "
              "wrench starts from that known state.", ""]
    if st["why_no_single_step"]:
        lines.append("Why one wrench is not enough:")
        lines += [f"- {x}" for x in st["why_no_single_step"]]
        lines.append("")
    if not st["complete"]:
        lines += ["The strategy does not cover the whole path (see above).", ""]
    lines += side_by_side_markdown(r)
    lines += ["## The parts", "",
              f"- peg {pt['peg_length']:.6g} × {pt['peg_width']:.6g} {u}, hole "
              f"{pt['hole_length']:.6g} × {pt['hole_width']:.6g} {u} (clearances "
              f"{pt['clearance_length']:.4g} and {pt['clearance_width']:.4g} {u})",
              f"- the force acts on the peg axis {pt['force_distance']:.6g} {u} above the bottom "
              f"face; friction μ = {pt['mu']:.6g}; position uncertainty ε = "
              f"{pt['uncertainty']:.6g} {u}",
              f"- start: `{ic}`{_md_label(ic)} (peg frame and angles as in the thesis, Fig. 3.9)", ""]
    lines += ["## Evidence", ""]
    key = [f for f in figs if f.startswith(("config_space", "strategy_step"))]
    for f in key:
        lines += figure(f, figure_caption(f, r))
    ch = r["chosen_path"]
    lines += ["### The chosen path", ""]
    lines += [f"{i + 1}. `{c}`{_md_label(c)}" for i, c in enumerate(ch["configurations"])]
    lines += ["", "### Its states", ""]
    for s in ch["states"]:
        lines.append(f"- {s['index']}: `{s['configuration']}`{_md_label(s['configuration'])} "
                     f"{s['role']}, DOF {s['dof']}, "
                     f"keeps-contact area {100 * s['contact_keeping_area_fraction']:.1f} % of the "
                     f"(α, β) grid, wrench ok: {s['wrench_check']}")
    lines.append("")
    drawings = [f for f in figs if f.startswith("state_")]
    if drawings:
        lines += ["### The peg and hole at each state", ""]
        for f in drawings:
            lines += figure(f, figure_caption(f, r))
    lines += ["## Candidate paths", ""]
    for p in r["candidate_paths"]:
        lines.append(f"### Path {p['rank']} (cost {p['cost']:.4g} score points; single step: "
                     f"{'yes' if p['single_step_strategy_exists'] else 'no'})")
        lines.append("")
        for c, ty in zip(p["configurations"], p["types"], strict=True):
            lines.append(f"- `{c}` ({ty}){_md_label(c)}")
        lines.append("")
        ms = p.get("mean_sensitivity") or {}
        if ms:
            su = r["sensitivity"]["units"]
            lines.append("Mean sensitivity factor (§3.6.1): " + ", ".join(
                f"{k} n/a" if v is None else f"{k} {v:.4g} {su.get(k, '')}".rstrip()
                for k, v in ms.items()))
            lines.append("")
        lines.append("Score, per transition:")
        lines.append("")
        for s in p["score_explained"]:
            lines.append(f"- {s}")
        if p["cones_empty"]:
            lines.append("")
            lines.append("Empty velocity error cones (not guaranteed under the uncertainty): "
                         + "; ".join(p["cones_empty"]))
        lines.append("")
        lines.append(f"Largest uncertainty with every cone of this path non-empty: "
                     f"{p['max_uncertainty_with_nonempty_cones']:.4g} {u}")
        lines.append("")
    cr = r["search"]["cone_rejection"]
    lines += ["## Velocity error cones in the search", "",
              f"Rule: {cr['rule']} (uncertainty {cr['uncertainty']:.4g} {u}).", ""]
    if cr.get("note"):
        lines += [f"**{cr['note']}.**", ""]
    if cr["rejected_transitions"]:
        lines.append("Rejected transitions:")
        lines.append("")
        lines += [f"- `{x['transition']}` ({x['kind']}): {x['why']}"
                  for x in cr["rejected_transitions"]]
        lines.append("")
    sv = r.get("sensitivity")
    if sv:
        lines += ["## Sensitivity (§3.6.1, eq. 3.84)", "", sv["definition"] + ".", ""]
        lines += [f"- {k}: {v}" for k, v in sv["perturbations"].items()]
        lines += ["", "| state | configuration | S position (rad²) | S mu "
                  f"({u} rad²) | S clearance (rad²) | note |", "|---|---|---|---|---|---|"]

        def f(v):
            return "n/a" if v is None else f"{v:.4g}"

        for s in ch["states"]:
            x = s.get("sensitivity") or {}
            lines.append(f"| {s['index']} | `{s['configuration']}` | {f(x.get('position'))} | "
                         f"{f(x.get('mu'))} | {f(x.get('clearance'))} | {x.get('note') or ''} |")
        m = sv["chosen_path_mean"]
        lines.append(f"| mean | | {f(m['position'])} | {f(m['mu'])} | {f(m['clearance'])} | |")
        lines.append("")
    lines += ["## Goal", "", r["goal"], "", "## Assumptions", ""]
    lines += [f"- {a}" for a in r["assumptions"]]
    lines += ["", f"Units: lengths and M/F in {u}, angles in {au} here; report.yaml keeps "
              "angles in rad, as its `units:` block says."]
    return "\n".join(lines) + "\n"
