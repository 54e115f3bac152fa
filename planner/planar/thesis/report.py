"""The planar strategy report: ``report.yaml`` (machine-readable) and ``report.md``.

Everything in report.yaml is in the spec's display unit for lengths and M/F,
and radians for angles (its ``units:`` block says so); report.md shows
angles in the spec's ``angle_units`` and every number with its unit.  Floats
are written with 10 significant digits so that identical input gives
byte-identical reports.
"""

from __future__ import annotations

from collections.abc import Callable

from contacts.planar.statics import LinearConstraint, Region, hold_cone
from contacts.spec import PlanarSpec
from contacts.thesis_labels import FIG_2_8, thesis_label
from contacts.units import Display
from planner.planar.thesis.single_wrench import (
    PathResult,
    PlanResult,
    describe_configuration,
    goal_tilt_of,
    path_margins,
)
from planner.planar.thesis.strategy import PlannerOptions
from planner.report_text import display, figure, measured, report_preamble, state_tag

ASSUMPTIONS = [
    "quasi-static: inertia and damping negligible, the peg is massless (thesis §2.4.1)",
    "rigid parts, dry Coulomb friction with one coefficient mu (the static one: conservative)",
    "impending motion: reaction forces on the friction-cone edges; delta >= 0 (extra friction "
    "demanded, eq. 2.13) means the peg slides in the intended sense",
    "breaking-contact limits evaluated on the impending-motion boundary delta = 0 (eq. 2.11)",
    "point-on-plane contacts only; plane-plane contact and corner crossing are transitions",
    "the regions are evaluated at discrete states dense enough that every constraint curve moves "
    "less than tol_m and every alpha-limit less than tol_alpha between neighbouring states",
    "wedging (§2.2.2) is not modelled: the strategy avoids jamming altogether",
]

CONVENTIONS = {
    "peg_frame": "origin on the peg axis at L above the tip; x right, y up the axis",
    "force": "F (sin alpha, -cos alpha) through the peg-frame origin; alpha > 0 tilts it right",
    "moment": "M counter-clockwise positive; M/F in the spec's length unit",
    "tilt": "theta > 0: peg top leans right (unprimed configurations); primed are mirror images",
}


def _r(x: float) -> float:
    return float(f"{x:.10g}")


def _constraint(c: LinearConstraint, to_disp) -> dict:
    out = {"name": c.name, "kind": c.kind, "reads": c.describe_in(to_disp)}
    if c.on_moment:
        out["m_over_f_boundary"] = {"sin": _r(to_disp(-c.a / c.cm)), "cos": _r(to_disp(-c.b / c.cm)),
                                    "side": c.sense}
    else:
        lim = c.alpha_limit()
        out["alpha_limit"] = None if lim is None else _r(lim)
        out["side"] = c.sense
    return out


def region_dict(region: Region, to_disp, per_segment: int = 6) -> dict:
    poly = region.polygon(per_segment=per_segment)
    polys = [] if poly.is_empty else (list(poly.geoms) if poly.geom_type == "MultiPolygon" else [poly])
    ext = region.alpha_extent()
    return {
        "empty": region.is_empty(),
        "alpha_limits": None if ext is None else [_r(ext[0]), _r(ext[1])],
        "area": _r(to_disp(region.area())),
        "polygons": [[[_r(a), _r(to_disp(m))] for a, m in p.exterior.coords[:-1]] for p in polys],
    }


def _path_dict(p: PathResult, res: PlanResult, full: bool) -> dict:
    sp = res.spec
    to = sp.to_display
    out = {
        "rank": p.rank,
        "configurations": p.configurations,
        "thesis": [thesis_label(c) for c in p.configurations],
        "cost": _r(p.cost),
        "score_explained": [f"{t['from']} -> {t['to']}: {t['kind']} (+{t['cost']:g}): {t['event']}"
                            for t in p.transitions],
        "states": len(p.states),
        "single_wrench_exists": p.wrench is not None,
    }
    if p.wrench is not None:
        out["intersection_area"] = _r(to(p.region.area()))
    else:
        out["why_no_wrench"] = _reasons(p, res)
    if full:
        out["state_list"] = [
            {"index": i, "configuration": es.state.label, "role": es.role, "tilt": _r(es.state.tilt),
             "parameter": None if es.state.parameter is None else _r(to(es.state.parameter)),
             "constraints": [_constraint(c, to) for c in es.constraints],
             "region": region_dict(es.region, to)}
            for i, es in enumerate(p.states)]
    return out


def _reasons(p: PathResult, res: PlanResult) -> dict:
    r = p.reasons or {}
    states = p.states
    out: dict = {}
    i = r.get("first_empty_index")
    if i is not None:
        s = states[i].state
        out["running_intersection_empties_at"] = (f"state {i}: configuration {s.label} at tilt "
                                                  f"{s.tilt:.6g} rad")
    pairs = r.get("disjoint_pairs", [])
    out["earlier_states_disjoint_from_it"] = len(pairs)
    out["examples"] = [f"{states[a].state.label}@{states[a].state.tilt:.6g} vs "
                       f"{states[b].state.label}@{states[b].state.tilt:.6g}" for a, b in pairs[:5]]
    return out


def _options(sp: PlanarSpec, opts: PlannerOptions) -> dict:
    """The planner options the report was made with (spec units, rad)."""
    to = sp.to_display
    return {
        "m_over_f_cap": _r(to(opts.mf_cap)),
        "margin_scale": f"1 rad of alpha weighs as {to(opts.mf_scale):.6g} {sp.units} of M/F",
        "goal_depth": _r(to(opts.goal_depth)),
        "initial_tilt": _r(opts.initial_tilt),
        "goal_tilt": _r(goal_tilt_of(sp, opts)),
        "tol_m": _r(to(opts.tol_m)),
        "tol_alpha": _r(opts.tol_alpha),
    }


def _initial_condition(sp: PlanarSpec, opts: PlannerOptions) -> dict:
    """The start (configuration 3 at the initial tilt) and when it is robust."""
    to = sp.to_display
    return {
        "configuration": "3", "thesis": thesis_label("3"),
        "tilt": _r(opts.initial_tilt),
        "robust_if": f"the peg's lowest corner lands inside the opening: position error "
                     f"epsilon = {to(sp.uncertainty):.6g} <= D/2 = {to(sp.D) / 2:.6g}",
        "epsilon_ok": sp.uncertainty <= sp.D / 2,
    }


def _corner_crossing(cc: dict, to: Callable[[float], float]) -> dict:
    """The corner crossing's tilt and the regions of configurations 3 and 5 there."""
    return {
        "theta_c": _r(cc["theta_c"]),
        "equation": "theta_c = arccos(d/D) (2.32)",
        "alpha_limits": None if cc["alpha_limits"] is None else [_r(a) for a in cc["alpha_limits"]],
        "area": _r(to(cc["area"])),
        "region_3": region_dict(cc["region_3"], to),
        "region_5": region_dict(cc["region_5"], to),
        "overlap": region_dict(cc["overlap"], to),
    }


def _single_step_strategy(chosen: PathResult, res: PlanResult) -> dict:
    """The single-step strategy of the chosen path: its wrench, margin and checks."""
    sp, opts = res.spec, res.options
    to = sp.to_display
    w = chosen.wrench
    return {
        "exists": True,
        "kind": "single-step",
        "formulation": "thesis (delta >= 0 sliding, f >= 0 on the impending-motion boundary)",
        "steps": [{
            "wrench": {"alpha": _r(w.alpha), "m_over_f": _r(to(w.m))},
            "segment": {"from": f"{chosen.states[0].state.label}@{chosen.states[0].state.tilt:.6g}",
                        "to": "inserted"},
            "switch_condition": None,
        }],
        "margin": {
            "inscribed_radius_scaled": _r(w.radius),
            "as_alpha": _r(w.radius),
            "as_m_over_f": _r(to(w.radius * opts.mf_scale)),
            "cap_binding": w.cap_binding,
            "per_state": [{**m, "margin": _r(m["margin"])} for m in path_margins(chosen, sp)],
        },
        "inside_every_state": bool(all(bool(es.region.contains(w.alpha, w.m))
                                       for es in chosen.states)),
        "static_hold_check": hold_summary(chosen, res.spec),
    }


def _chosen_sections(res: PlanResult) -> dict:
    """``chosen_path``, ``intersection`` (when a wrench exists) and ``strategy``."""
    chosen = res.chosen
    if chosen is None:
        return {"chosen_path": None,
                "strategy": {"exists": False, "kind": None,
                             "why": "no candidate path has a single wrench valid in all its states",
                             "steps": []}}
    to = res.spec.to_display
    out = {"chosen_path": _path_dict(chosen, res, full=True),
           "intersection": region_dict(chosen.region, to, per_segment=24)}
    out["strategy"] = _single_step_strategy(chosen, res)
    return out


def build_report(res: PlanResult, figures: list[str]) -> dict:
    """report.yaml of a thesis-formulation planar plan."""
    sp, opts = res.spec, res.options
    to = sp.to_display
    cc = res.corner_crossing
    report: dict = {
        **report_preamble(sp),
        "parts": {"peg_width": _r(to(sp.d)), "hole_width": _r(to(sp.D)),
                  "clearance": _r(to(sp.clearance)), "force_distance": _r(to(sp.L)),
                  "mu": _r(sp.mu), "uncertainty": _r(to(sp.uncertainty))},
        "conventions": CONVENTIONS,
        "assumptions": ASSUMPTIONS,
        "options": _options(sp, opts),
        "initial_condition": _initial_condition(sp, opts),
        "configurations": {lab: describe_configuration(lab) for lab in
                           [str(i) for i in range(1, 8)] + [f"{i}'" for i in range(1, 8)]},
        "graph": {"nodes": 15, "edges": res.graph_edges},
        "corner_crossing": _corner_crossing(cc, to),
        "candidate_paths": [_path_dict(p, res, full=False) for p in res.paths],
    }
    report.update(_chosen_sections(res))
    if "passive" in sp.extra:
        from planner.planar.thesis.passive import passive_summary

        report["passive_mechanism"] = passive_summary(sp, cc)
    if res.refinement:
        report["refined_from"] = {
            "source": str(res.refinement.get("source", "")),
            "extra_states": [{"configuration": str(e["configuration"]), "tilt": _r(float(e["tilt"]))}
                             for e in res.refinement.get("extra_states", [])],
        }
    report["figures"] = figures
    return report


def hold_summary(chosen: PathResult, spec) -> dict:
    """The stricter test, reported beside the thesis's: can the contacts *hold* the
    chosen wrench with every force inside its friction cone (so the peg may stick)?

    Exact (the hold cone of :func:`contacts.planar.statics.hold_cone`, internal
    forces allowed).  Where the cones of the two contacts overlap the contacts can
    hold *every* wrench: the wedging geometry of §2.2.2, which the thesis's model
    assumes away.
    """
    w = chosen.wrench
    can_stick, wedging = [], []
    for es in chosen.states:
        cone = hold_cone(es.state, spec.mu)
        tag = f"{es.state.label}@{es.state.tilt:.6g}"
        if not cone.holds_nothing and all(e.cm == 0 and e.a == 0 and e.b < 0 for e in cone.escapes):
            wedging.append(tag)
        if bool(cone.holds(w.alpha, w.m)):
            can_stick.append(tag)
    return {
        "test": "exact friction-cone hold test at the chosen wrench (internal forces allowed)",
        "states": len(chosen.states),
        "states_where_the_peg_can_stick": len(can_stick),
        "states_where_any_wrench_can_be_held": len(wedging),
        "first_states_that_can_stick": can_stick[:5],
        "meaning": "the thesis's delta test is necessary for sliding, not sufficient; where the "
                   "contacts can hold the wrench a rigid peg may stick (jam or wedge) instead of "
                   "sliding; chamferless simulate/check measure what happens",
    }


def _fmt_interval(iv, disp):
    return "none" if iv is None else f"[{disp.ang_f(iv[0], 6)}, {disp.ang_f(iv[1], 6)}]"


def figure_caption(name: str, report: dict) -> str:
    """The one-line caption of a figure of this report (what it shows, how to read it)."""
    disp = display(report)
    u = report["units"]["length"]
    cc = report["corner_crossing"]
    if name == "corner_crossing.png":
        return (f"Wrenches (α, M/F) under which the peg keeps sliding at the corner crossing "
                f"θc = {disp.ang(cc['theta_c'], 4)}: configuration 3 (blue outline, / hatch), "
                f"configuration 5 (orange outline, \\ hatch), both (grey); solid curves are "
                f"sliding limits, dashed lines contact-keeping limits; red star: the chosen wrench.")
    if name == "opposite_tilts.png":
        return ("Wrenches admissible for the peg leaning right (blue, / hatch) and left (orange, "
                "\\ hatch), outside the hole (3 vs 3′) and inside it (5 vs 5′); grey: wrenches "
                "that work for both leans (empty: the robot must know which way the peg leans).")
    if name == "path_intersection.png":
        ch = report.get("chosen_path") or {}
        mg = (report.get("strategy") or {}).get("margin") or {}
        return (f"Grey: the wrenches admissible at all {ch.get('states', '?')} states of the path "
                f"{' → '.join(ch.get('configurations', []))}; red circle: the largest circle "
                f"inside it, radius {disp.ang(mg.get('as_alpha', 0.0), 4)} in α "
                f"= {mg.get('as_m_over_f', 0.0):.4g} {u} in M/F ({report['options']['margin_scale']}); "
                f"red star: the chosen wrench at its centre.")
    if name.startswith("configuration_"):
        label = name[len("configuration_"):-len(".png")].replace("p", "′")
        return (f"Configuration {label}: the admissible region (outline and hatch) at up to four "
                f"tilts along the path, one colour per tilt, with its sliding (solid) and "
                f"contact-keeping (dashed) limits; red star: the chosen wrench.")
    if name == "passive_linkage.png":
        return ("The passive linkage's wrenches (dots; green: inside the corner-crossing overlap, "
                "grey: outside) over the regions of configurations 3 (blue) and 5 (orange) at θc "
                "and their overlap (grey).")
    return name


def _md_wrench(report: dict, disp: Display, u: str) -> list[str]:
    """The one wrench and what to sense, or why no single wrench exists."""
    st = report["strategy"]
    L = []
    if st["exists"]:
        w = st["steps"][0]["wrench"]
        path = report["chosen_path"]["configurations"]
        mg = st["margin"]
        L.append("## The wrench to command\n")
        L.append(f"**One wrench along the whole path {' → '.join(path)}:**\n")
        L.append(f"- push at **α = {disp.ang_f(w['alpha'], 6 if disp.angle == 'rad' else 3)}** "
                 f"from the peg axis, tilted toward the side the peg leans to,")
        L.append(f"- with **M/F = {w['m_over_f']:.6g} {u}** (moment per unit force about the force "
                 f"point, counter-clockwise positive); the force magnitude is free.")
        L.append(f"- admissible range: every wrench within {disp.ang(mg['as_alpha'], 4)} in α, or "
                 f"{mg['as_m_over_f']:.4g} {u} in M/F, of this one passes the test at every one "
                 f"of the {report['chosen_path']['states']} states "
                 f"({report['options']['margin_scale']}; checked: {st['inside_every_state']}).")
        if mg["cap_binding"]:
            L.append(f"- the margin is limited by the stated cap |M/F| ≤ "
                     f"{report['options']['m_over_f_cap']} {u}.")
        L.append("")
        L.append("## What to sense\n")
        L.append(f"Nothing switches: hold the one wrench until the peg's tip is "
                 f"{report['options']['goal_depth']:.6g} {u} deep (the goal, sensed as depth).\n")
    else:
        L.append(f"**No single wrench exists.** {st['why']}.\n")
        for p in report["candidate_paths"]:
            if "why_no_wrench" in p:
                why = p["why_no_wrench"]
                at = why.get("running_intersection_empties_at")
                L.append(f"- path {' → '.join(p['configurations'])}: the common region empties at "
                         f"{at}; {why.get('earlier_states_disjoint_from_it', 0)} earlier states "
                         "are disjoint from it")
        L.append("")
    return L


def _md_parts(report: dict, disp: Display, u: str) -> list[str]:
    """The peg, the hole, the force point, friction and the start."""
    pt = report["parts"]
    L = ["## The parts\n"]
    L.append(f"- peg width d = {pt['peg_width']:.6g} {u}, hole width D = {pt['hole_width']:.6g} {u} "
             f"(clearance {pt['clearance']:.6g} {u})")
    L.append(f"- the force acts on the peg axis L = {pt['force_distance']:.6g} {u} above the tip; "
             f"friction coefficient μ = {pt['mu']:.6g}")
    ic = report["initial_condition"]
    L.append(f"- start: tilted two-point contact (configuration 3) at tilt "
             f"{disp.ang(ic['tilt'])}; the peg's lowest corner lands inside the opening if the "
             f"position error ε = {pt['uncertainty']:.6g} {u} ≤ D/2 = {pt['hole_width'] / 2:.6g} "
             f"{u} ({'yes' if ic['epsilon_ok'] else 'no'})\n")
    return L


def _md_hold_and_crossing(report: dict, disp: Display, u: str) -> list[str]:
    """The stricter hold check (with a wrench) and the corner crossing's overlap."""
    st = report["strategy"]
    L = []
    if st["exists"]:
        hs = st["static_hold_check"]
        L.append(f"**Stricter check (reported, not used to choose):** with any contact forces "
                 f"inside their friction cones, the contacts could *hold* this wrench at "
                 f"{hs['states_where_the_peg_can_stick']} of the {hs['states']} states, so a rigid "
                 f"peg may stick there instead of sliding. At "
                 f"{hs['states_where_any_wrench_can_be_held']} states the two friction cones overlap "
                 "and *any* wrench can be held (the wedging geometry of thesis §2.2.2, which its "
                 "model assumes away). The thesis's δ test is necessary for sliding, not "
                 "sufficient; use `chamferless check` and `chamferless simulate` on this report to "
                 "see what happens.\n")
    cc = report["corner_crossing"]
    L.append("### Corner crossing (the critical transition)\n")
    L.append(f"The peg's upper bottom corner passes the hole corner at tilt θc = arccos(d/D) = "
             f"{disp.ang(cc['theta_c'])}. There the constraint regions of the two-point contact "
             f"outside the hole (configuration 3) and inside it (configuration 5) overlap for α in "
             f"{_fmt_interval(cc['alpha_limits'], disp)}, area {disp.angle_value(cc['area']):.6g} "
             f"{disp.angle_label}·{u} (under the "
             f"cap |M/F| ≤ {report['options']['m_over_f_cap']} {u}).\n")
    return L


def _md_paths(report: dict, disp: Display, u: str) -> list[str]:
    """The candidate paths, the chosen one's costs and its tightest constraints."""
    st = report["strategy"]
    L = ["### Candidate paths\n"]
    L.append("| rank | path | cost (score points) | states | single wrench |")
    L.append(f"Configurations are numbered as in {FIG_2_8} (a prime: the mirror image).\n")
    L.append("|---|---|---|---|---|")
    for p in report["candidate_paths"]:
        L.append(f"| {p['rank']} | {' → '.join(p['configurations'])} | {p['cost']:g} | {p['states']} | "
                 f"{'yes' if p['single_wrench_exists'] else 'no'} |")
    L.append("")
    L.append("Costs add up per transition: " + "; ".join(
        f"{k}" for k in sorted({s.split(':')[1].strip() for p in report['candidate_paths']
                                for s in p['score_explained']})) + ".\n")
    if st["exists"]:
        L.append("### Why the chosen path costs what it does\n")
        for s in report["chosen_path"]["score_explained"]:
            L.append(f"- {s}")
        L.append("")
        L.append("### Tightest constraint per state (first and last five)\n")
        rows = st["margin"]["per_state"]
        show = rows if len(rows) <= 10 else rows[:5] + rows[-5:]
        L.append("| state | tightest constraint | margin |")
        L.append("|---|---|---|")
        for m in show:
            margin = disp.ang(m["margin"], 4) if m["axis"] == "alpha" else f"{m['margin']:.4g} {u}"
            L.append(f"| {state_tag(m['state'], disp)} | {m['tightest'].split(': ', 1)[1]} | "
                     f"{margin} |")
        L.append("")
    return L


def _md_how_to_read(report: dict, disp: Display, u: str) -> list[str]:
    """How to read α and M/F, the constraints, the units and the assumptions."""
    return [
        "## How to read this\n",
        "- α is the angle of the applied force from the peg axis; M/F is the applied moment "
        "divided by the force magnitude. Only their ratio matters for rigid parts, so the force "
        "magnitude is free (keep it small enough to avoid elastic wedging).",
        "- 'keep X (f ≥ 0)' constraints stop contact X from lifting off; 'slide (δ ≥ 0)' "
        "constraints stop the peg from jamming (sticking with friction forces inside their cones).",
        f"- Units: lengths and M/F in {u}, angles in {disp.angle_label} (report.yaml keeps "
        "angles in rad, as its `units:` block says).",
        "- Assumptions: " + "; ".join(report["assumptions"]) + ".",
        "",
    ]


def build_markdown(report: dict) -> str:
    """report.md of a thesis-formulation planar plan: the verdict first, then the evidence."""
    disp = display(report)
    u = report["units"]["length"]
    L = []
    L.append(f"# Insertion strategy: {report['spec'].get('name', '') or 'planar peg'}\n")
    L.append(f"chamferless {report['chamferless_version']} · planar (tab-and-slot) peg and hole · "
             "thesis formulation (`--formulation thesis`)\n")
    L.append("## Result\n")
    L.append("**Verdict:** not certified to insert.  This wrench passes the thesis's sliding "
             "test (δ ≥ 0, the only model this formulation uses), which is necessary but not "
             "sufficient.  On the thesis's peg `chamferless check` refuses it and it inserts in "
             "0 of 30 simulated trials (29 jammed; docs/simulation.md); run `chamferless check` "
             "and `chamferless simulate` on "
             "this report to measure it on yours.  The default exact formulation plans "
             "strategies that insert (README).  " + measured(report) + "\n")
    L += _md_wrench(report, disp, u)
    L += _md_parts(report, disp, u)
    L.append("## Evidence\n")
    L += _md_hold_and_crossing(report, disp, u)
    L += _md_paths(report, disp, u)
    if "passive_mechanism" in report:
        pm = report["passive_mechanism"]
        L.append("### The passive linkage (§4.1)\n")
        L.append(pm["summary"] + "\n")
    if report["figures"]:
        L.append("### Figures\n")
        for f in report["figures"]:
            L += figure(f, figure_caption(f, report))
    L += _md_how_to_read(report, disp, u)
    return "\n".join(L)
