"""The sections of the 3-D plan's ``report.md`` (thesis pipeline), each from the
report.yaml dict that :func:`planner.spatial.graph.report.build_report` makes: angles in the
spec's ``angle_units``, every number with its unit.  :func:`planner.spatial.graph.report.build_markdown`
puts them together.
"""

from __future__ import annotations

from contacts.thesis_labels import thesis_label
from contacts.units import Display
from planner.report_text import display, figure, force_note, measured


def md_label(cid: str) -> str:
    """The thesis's case beside an id in report.md (contacts.thesis_labels)."""
    label = thesis_label(cid)
    return f" — {label}" if label else ""


THESIS_VERDICT = (
    "this strategy is certified only by the thesis's sliding model (the delta test), which is "
    "necessary for a wrench to work but not sufficient.  Run `chamferless check` (the exact "
    "damped Coulomb mode) and `chamferless simulate` before trusting it: on the thesis's own "
    "peg from Case 1, check refuses it and it inserts in 0 of 100 simulated trials (100 contact "
    "lost).  For a "
    "strategy that inserts, plan without --start thesis (the planner's corner-first start).")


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


def tool_lines(steps: list[dict], disp: Display) -> list[str]:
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


def result_lines(r: dict) -> list[str]:
    """The title and the verdict."""
    st = r["strategy"]
    lines = [f"# 3-D insertion plan: {r['spec'].get('name') or 'rectangular peg'}", "",
             f"chamferless {r['chamferless_version']} · sliding model: `{st['formulation']}` · "
             "the thesis's start (`--start thesis`)", ""]
    verdict = THESIS_VERDICT
    if st["formulation"] == "exact":
        why = r["status"].get("why")
        verdict = r["status"]["verdict"] + (f": {why}" if why else "") + "."
    lines += ["## Result", "", f"**Verdict:** {verdict}  {measured(r)}", ""]
    return lines


def wrench_lines(st: dict, disp: Display, u: str) -> list[str]:
    """The wrench table, one row per step (and the tool-frame table)."""
    au = disp.angle_label
    lines = ["## The wrench to command", ""]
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
    lines += tool_lines(st["steps"], disp)
    return lines


def sense_lines(r: dict, u: str) -> list[str]:
    """What to sense between the steps, and why one wrench is not enough."""
    st = r["strategy"]
    lines = ["## What to sense", ""]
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
    return lines


def parts_lines(r: dict, u: str) -> list[str]:
    """The peg, the hole, the force point, friction, uncertainty and the start."""
    pt = r["parts"]
    ic = r["initial_condition"]["configuration"]
    return ["## The parts", "",
            f"- peg {pt['peg_length']:.6g} × {pt['peg_width']:.6g} {u}, hole "
            f"{pt['hole_length']:.6g} × {pt['hole_width']:.6g} {u} (clearances "
            f"{pt['clearance_length']:.4g} and {pt['clearance_width']:.4g} {u})",
            f"- the force acts on the peg axis {pt['force_distance']:.6g} {u} above the bottom "
            f"face; friction μ = {pt['mu']:.6g}; position uncertainty ε = "
            f"{pt['uncertainty']:.6g} {u}",
            f"- start: `{ic}`{md_label(ic)} (peg frame and angles as in the thesis, Fig. 3.9)", ""]


def evidence_lines(r: dict) -> list[str]:
    """The key figures, the chosen path, its states and their drawings."""
    figs = r.get("figures") or []
    lines = ["## Evidence", ""]
    key = [f for f in figs if f.startswith(("config_space", "strategy_step"))]
    for f in key:
        lines += figure(f, figure_caption(f, r))
    ch = r["chosen_path"]
    lines += ["### The chosen path", ""]
    lines += [f"{i + 1}. `{c}`{md_label(c)}" for i, c in enumerate(ch["configurations"])]
    lines += ["", "### Its states", ""]
    for s in ch["states"]:
        lines.append(f"- {s['index']}: `{s['configuration']}`{md_label(s['configuration'])} "
                     f"{s['role']}, DOF {s['dof']}, "
                     f"keeps-contact area {100 * s['contact_keeping_area_fraction']:.1f} % of the "
                     f"(α, β) grid, wrench ok: {s['wrench_check']}")
    lines.append("")
    drawings = [f for f in figs if f.startswith("state_")]
    if drawings:
        lines += ["### The peg and hole at each state", ""]
        for f in drawings:
            lines += figure(f, figure_caption(f, r))
    return lines


def candidate_lines(r: dict, u: str) -> list[str]:
    """Every candidate path: configurations, mean sensitivity, score, empty cones."""
    lines = ["## Candidate paths", ""]
    for p in r["candidate_paths"]:
        lines.append(f"### Path {p['rank']} (cost {p['cost']:.4g} score points; single step: "
                     f"{'yes' if p['single_step_strategy_exists'] else 'no'})")
        lines.append("")
        for c, ty in zip(p["configurations"], p["types"], strict=True):
            lines.append(f"- `{c}` ({ty}){md_label(c)}")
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
    return lines


def cone_lines(r: dict, u: str) -> list[str]:
    """The search's cone-rejection rule and the transitions it rejected."""
    cr = r["search"]["cone_rejection"]
    lines = ["## Velocity error cones in the search", "",
             f"Rule: {cr['rule']} (uncertainty {cr['uncertainty']:.4g} {u}).", ""]
    if cr.get("note"):
        lines += [f"**{cr['note']}.**", ""]
    if cr["rejected_transitions"]:
        lines.append("Rejected transitions:")
        lines.append("")
        lines += [f"- `{x['transition']}` ({x['kind']}): {x['why']}"
                  for x in cr["rejected_transitions"]]
        lines.append("")
    return lines


def sensitivity_lines(r: dict, u: str) -> list[str]:
    """The sensitivity table of the chosen path's states (none without a section)."""
    sv = r.get("sensitivity")
    if not sv:
        return []
    ch = r["chosen_path"]
    lines = ["## Sensitivity (§3.6.1, eq. 3.84)", "", sv["definition"] + ".", ""]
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
    return lines
