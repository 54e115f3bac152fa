"""The corner-first 3-D plan: the planner chooses the start and a pose-feedback strategy.

Used by ``chamferless plan`` for a spatial spec without a ``start:`` section (give
``start:`` or ``--start thesis`` for the thesis's Case 1 pipeline of
:mod:`planner.spatial.graph.route`).

Steps (rules of :mod:`planner.policy.pose`, each evaluated from the pose sensed
when it begins):

0. **slide** (a branch, only when the start box can put the low corner on the top
   face: :mod:`planner.spatial.corner.slide`) -- the pivot's rule form with the force
   angle negative, toward the hole; skipped at the start when the low corner is
   already below the rim, it ends when the low corner has dropped over the rim.
   Certified by the mechanics at ``V/T`` over the orientation box; the hand-over to
   the pivot is verified by simulation only.  The report numbers it step 1 and the
   others after it.
1. **pivot** -- the rule of :func:`planner.spatial.corner.starts.choose_start`: a force into
   the corner the peg leans over and an upright-turning moment; the side edge
   pivots in the hole corner (SE/C).  Certified by the mechanics
   (:func:`planner.spatial.corner.starts.pivot_margin`, complementarity Coulomb mode) at
   the start family's poses and its orientation-uncertainty box; ends when either
   sensed lean component is below ``switch_1``, the tilt the pivot is certified down
   to (:data:`planner.spatial.corner.starts.PIVOT_END_TILT`).
2. **re-aim** -- the same rule form, re-evaluated from the sensed pose at every
   sensing interval (continuous feedback): the upright-turning axis follows the
   remaining lean, and the moment, ``m_2`` at the switch lean ``switch_1``, falls in
   proportion to the sensed tilt (``k_lean = m_2 / switch_1``), so that the peg does
   not over-rotate into an in-hole wedge; the sensed yaw is turned back with the same
   gain (``k_yaw = k_lean``); seeded with a third of the pivot's force
   angle and half its moment; ends when
   both lean components are below ``switch_2`` (the clearance angle).  Certified
   only by simulation (``plan --verify``).
3. **free push** -- straight down the peg axis, no moment, the peg nearly free in
   the hole.  Certified only by simulation.

The parameters ``(alpha_1, m_1, switch_1, alpha_2, m_2, switch_2)`` are what
``plan --verify`` refines with the simulator as an oracle when the verification
fails (:mod:`planner.feasibility.sim.refinement`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from contacts import ids
from contacts.spec import SpatialSpec
from contacts.units import Display
from planner import __version__
from planner.report_text import display, envelope_verdict, robot_section
from planner.spatial.corner.recovery import recovery_lines, recovery_section
from planner.spatial.corner.starts import (
    CORNERS,
    PIVOT_END_TILT,
    CornerStart,
    choose_start,
    thesis_angles,
)

PARAMS = ("alpha_1", "m_1", "switch_1", "alpha_2", "m_2", "switch_2")
# The slide's parameters (present when the plan has a slide): chosen by the mechanics and
# kept as they are by the refinement, which tunes PARAMS only.
SLIDE_PARAMS = ("alpha_0", "m_0", "slide_depth")
LENGTH_PARAMS = ("m_0", "m_1", "m_2", "slide_depth")
# The slide is skipped at a start whose low corner is this fraction of its end depth below
# the rim: in the opening, not on the top face (well above a robot's z resolution; a start
# on the face has its corner on the rim plane).  Measured: skipped only at its end depth,
# starts in the opening with the corner shallower ran the slide, and industreal at
# damping length x 0.5 lost 5 of 30 of them.
SKIP_FRACTION = 0.05  # metres inside, spec units in reports


def display_params(params: dict, scale: float) -> dict:
    """Parameters (SI) as a report writes them: lengths in the spec's unit."""
    return {k: (v / scale if k in LENGTH_PARAMS else v) for k, v in params.items()}


def si_params(par: dict, scale: float) -> dict:
    """A report's parameters back in SI (lengths in metres)."""
    return {k: (float(v) * scale if k in LENGTH_PARAMS else float(v)) for k, v in par.items()}


def step_index(steps: list[dict], name: str) -> int | None:
    """The 0-based index of the report step called ``name`` (None: there is none)."""
    return next((i for i, s in enumerate(steps) if s.get("name") == name), None)


def demote_step(report: dict, k: int, certified_by: str, refuted: bool = False) -> None:
    """Report step ``k`` (1-based) is no longer certified by the mechanics as a whole: it is
    certified in part, or (``refuted``) by simulation only; its ``certified_by`` and the
    status's step lists say so."""
    st = report["status"]
    report["strategy"]["steps"][k - 1]["certified_by"] = certified_by
    st["certified_steps"] = [j for j in st["certified_steps"] if j != k]
    part = {j for j in st.get("partly_certified_steps") or [] if j != k}
    if refuted:
        st["simulation_only_steps"] = sorted({k, *st["simulation_only_steps"]})
    else:
        part.add(k)
    st["partly_certified_steps"] = sorted(part)


# the captions of the figures planner.feasibility.sim.corner_figures draws
CAPTIONS = {
    "pivot.png": "The start (dark) and the pivot's end at its switch tilt (light): the peg's "
                 "side edge in the hole corner, over the opening (dashed); the pivot turns the "
                 "peg about that corner.",
    "lean_vs_time.png": "The two lean components the switches read, in a simulated run from "
                        "the nominal start; dashed: the switch thresholds, dotted: where the "
                        "step changed.",
    "verification_depth.png": "Depth of every verification trial over time, coloured by its "
                              "outcome; dashed: the goal depth.",
}


def orientation_uncertainty(spec: SpatialSpec) -> float:
    """The spec's ``orientation_uncertainty`` (rad); default: the position uncertainty
    over the peg's smaller width (the simulation's default tilt perturbation)."""
    v = getattr(spec, "orientation_uncertainty", None)
    return float(v) if v is not None else spec.uncertainty / min(spec.l, spec.w)


@dataclass
class CornerPlan:
    start: CornerStart
    params: dict  # PARAMS (and SLIDE_PARAMS with a slide), lengths in metres
    margin: dict
    candidates: list
    # the slide's report section (None: the start box keeps the low corner in the opening)
    slide: dict | None = None
    # the offsets were scaled by the clearance, not the position uncertainty (plan_corner)
    offsets_by_clearance: bool = False


def plan_corner(spec: SpatialSpec, C: np.ndarray, progress=None) -> CornerPlan | None:
    unc = orientation_uncertainty(spec)
    ch = choose_start(spec, C, spec.uncertainty, unc, progress=progress)
    by_clearance = False
    if ch is None:
        # No family whose offset covers the box has a certified pivot (a box wider than the
        # hole allows: industreal at 1 mm and 0.02 rad).  Offsets scaled by the clearance
        # leave more starts on the top face, which is what the slide is for: such a start
        # is kept only when its slide is certified.
        gap = spec.clearance
        ch = choose_start(spec, C, gap, unc, progress=progress) if gap < spec.uncertainty else None
        if ch is None or not (plan_slide(spec, ch.start, unc, C) or {}).get("certified"):
            return None
        by_clearance = True
    clear = spec.clearance / max(spec.l, spec.w)
    params = {"alpha_1": float(ch.rule.alpha), "m_1": float(ch.rule.m_right),
              "switch_1": PIVOT_END_TILT, "alpha_2": float(ch.rule.alpha) / 3,
              "m_2": float(ch.rule.m_right) / 2, "switch_2": max(clear, 1e-3)}
    # the lean toward the plan's hole corner (world, horizontal unit): the recovery re-tilts
    # along it (planner.spatial.corner.recovery), also from an upright peg
    sx, sy, _ = CORNERS[ch.start.corner]
    params.update(toward_x=sx / math.sqrt(2), toward_y=sy / math.sqrt(2))
    slide = plan_slide(spec, ch.start, unc, C)
    if slide is not None and slide["certified"]:
        params.update(slide.pop("params"))
    return CornerPlan(ch.start, params, ch.margin, ch.candidates, slide, by_clearance)


def plan_slide(spec: SpatialSpec, start: CornerStart, unc: float, C: np.ndarray) -> dict | None:
    """The slide branch (:mod:`planner.spatial.corner.slide`) where the start box can put
    the low corner on the top face: its report section, and its SI parameters under
    ``params`` when the mechanics certifies one (None: no start needs it)."""
    from planner.spatial.corner.slide import best_slide, low_corner_depth, needs_slide, reach

    if not needs_slide(spec, start, unc):
        return None
    sp = best_slide(spec, start, unc, C, low_corner_depth(spec, start))
    past, inside = spec.to_display(reach(spec, unc) / 2 ** 0.5), spec.to_display(start.offset)
    out = {"needed_because": f"the start box reaches {past:.4g} {spec.units} past the hole "
                             f"corner's walls, the start's low corner is {inside:.4g} "
                             f"{spec.units} inside them",
           "configuration": f"V{CORNERS[start.corner][2][2:]}/T",
           "certified": sp is not None}
    if sp is None:
        out["why_not"] = ("no rule on the slide grid keeps the corner on the top face, slides "
                          "it into the opening and holds the tilt at every pose of the box")
        return out
    out["margin"] = {k: float(v) for k, v in sp.margin.items() if isinstance(v, float)}
    out["params"] = {"alpha_0": float(sp.rule.alpha), "m_0": float(sp.rule.m_right),
                     "slide_depth": float(sp.end_depth)}
    return out


def strategy_steps(params: dict, spec: SpatialSpec, certified: dict | None = None) -> list[dict]:
    """The report's ``strategy.steps`` for a parameter set (lengths in spec units);
    ``certified`` maps a step's name to its ``certified_by`` (default: the slide and the
    pivot by the mechanics, the others by simulation only)."""
    sc = spec.scale
    cert = certified or {}
    steps = [] if "alpha_0" not in params else [
        {"name": "slide", "branch": True,
         "rule": {"alpha": params["alpha_0"], "m_right": params["m_0"] / sc, "k_yaw": 0.0},
         "switch_condition": {"low_corner_depth": params["slide_depth"] / sc},
         # skipped once the low corner is below the rim at all: a start in the opening,
         # however shallow, goes to the pivot (the slide's mechanics is the top face's)
         "skip_when": {"low_corner_depth": SKIP_FRACTION * params["slide_depth"] / sc},
         "certified_by": cert.get("slide", "mechanics")}]
    return steps + [
        {"name": "pivot", "rule": {"alpha": params["alpha_1"], "m_right": params["m_1"] / sc,
                                   "k_yaw": 0.0},
         "switch_condition": {"any_lean_below": params["switch_1"]},
         "certified_by": cert.get("pivot", "mechanics")},
        # Continuous feedback: the upright-turning moment m_2 at the switch lean switch_1,
        # scaled down with the sensed tilt at every sensing interval, so the peg cannot
        # over-rotate into an in-hole wedge (measured: thesis-3d 87 % -> 92 %, docs/planner.md).
        # k_yaw = k_lean: the rotational damping is isotropic (damping_metric), so yaw is
        # corrected with the bandwidth the lean loop is verified at.  Without it a start's
        # yaw is never taken out, and a peg yawed by 0.01 rad sits on the rim (measured:
        # thesis-3d nominal 54/60 -> 58/60, docs/simulation.md).
        {"name": "re-aim", "rule": {"alpha": params["alpha_2"], "m_right": 0.0,
                                    "k_lean": params["m_2"] / sc / params["switch_1"],
                                    "k_yaw": params["m_2"] / sc / params["switch_1"],
                                    "continuous": True},
         "switch_condition": {"lean_below": params["switch_2"]},
         "certified_by": cert.get("re-aim", "simulation only")},
        {"name": "free push", "rule": {"alpha": 0.0, "m_right": 0.0, "k_yaw": 0.0},
         "switch_condition": None, "certified_by": cert.get("free push", "simulation only")},
    ]


def certified_lists(steps: list[dict]) -> tuple[list[int], list[int]]:
    """The 1-based numbers of the steps certified by the mechanics, and of the others."""
    mech = [k for k, s in enumerate(steps, 1) if s["certified_by"] == "mechanics"]
    return mech, [k for k in range(1, len(steps) + 1) if k not in mech]


def status_verdict(st: dict, ok: bool) -> str:
    """The status line, from the status's step lists and its verification (none, passed
    or failed; ``ok`` the exit code's verdict)."""
    mech, part, sim = st["certified_steps"], st.get("partly_certified_steps") or [], \
        st["simulation_only_steps"]
    by_mech = ", ".join(
        ([f"{steps_words(mech)} certified by the mechanics"] if mech else [])
        + ([f"{steps_words(part)} certified by the mechanics in part"] if part else [])
    ) or "no step certified by the mechanics"
    if not st.get("trials"):
        why = st.get("not_verified_because") or "run plan --verify N"
        return f"{by_mech}; {steps_words(sim)} not verified in simulation ({why})"
    corners = st.get("on_envelope_corners")
    if not ok and st.get("verified_at_nominal") and corners is not None:
        return ("works at the nominal robot only: not verified over the declared robot "
                f"envelope (its corners inserted {corners['inserted']} of {corners['trials']} "
                "after refinement; simulate --envelope N names the factors)")
    if not ok:
        return "not at all: no working strategy (verification failed after refinement)"
    where = "" if corners is None else ", at the nominal robot and on the robot envelope's corners"
    return f"works: {by_mech}, {steps_words(sim)} only by simulation{where}"


def steps_words(steps: list[int]) -> str:
    """``step 1``, ``steps 2 and 3``, ``steps 1, 2 and 3`` (not a Python list)."""
    if len(steps) == 1:
        return f"step {steps[0]}"
    return "steps " + ", ".join(str(s) for s in steps[:-1]) + f" and {steps[-1]}" if steps \
        else "no step"


def build_corner_report(spec: SpatialSpec, cp: CornerPlan, C: np.ndarray) -> dict:
    p, R, t = cp.start.pose(spec)
    tx, ty, tz = thesis_angles(R)
    R0 = -R.T @ p
    sc = spec.scale
    side = CORNERS[cp.start.corner][2]
    corner = cp.start.corner
    edges = {"C00": ("TEx0", "TEy0"), "Cl0": ("TExl", "TEy0"), "C0w": ("TEx0", "TEyw"),
             "Clw": ("TExl", "TEyw")}[corner]
    unc = orientation_uncertainty(spec)
    m = cp.margin
    report = {
        "chamferless_version": __version__, "command": "plan", "kind": "spatial",
        "spec": spec.echo(),
        "units": {"length": spec.units, "angle": "rad", "m_over_f": spec.units},
        "robot": robot_section(spec),
        "status": {"verdict": None, "certified_steps": None, "simulation_only_steps": None,
                   "success_rate": None, "trials": 0},
        "options": {"goal_depth": spec.to_display(min(spec.l, spec.w) / 2),
                    "orientation_uncertainty": unc,
                    "damping_metric": np.diag(C).tolist()},
        "controller": _controller(spec, C),
        "initial_condition": {
            "configuration": ids.format_contact(side, corner),
            "start_contacts_accepted": [f"{side}/{corner}", f"{side}/{edges[0]}",
                                        f"{side}/{edges[1]}"],
            "chosen_by": "start search (corner-first families; largest certified pivot margin)"
                         + ("; offsets scaled by the clearance: no family whose offset covers "
                            "the start box has a certified pivot, and the slide takes the "
                            "starts on the top face" if cp.offsets_by_clearance else ""),
            "offsets_scaled_by": "clearance" if cp.offsets_by_clearance else "position uncertainty",
            "family": {"corner": corner, "tilt": cp.start.tilt,
                       "offset": spec.to_display(cp.start.offset)},
            "contact_parameter": spec.to_display(t),
            "pose": {"tx": tx, "ty": ty, "tz": tz, "Rx": spec.to_display(R0[0]),
                     "Ry": spec.to_display(R0[1]), "Rz": spec.to_display(R0[2])}},
        "start_search": {
            "orientation_uncertainty": unc, "position_uncertainty": spec.to_display(spec.uncertainty),
            "margin": {k: float(v) for k, v in m.items() if isinstance(v, float)},
            "margin_by_corner": m.get("by_corner"),
            "candidates": [{"corner": s.corner, "tilt": s.tilt, "offset": spec.to_display(s.offset),
                            "alpha": float(r.alpha), "m_right": r.m_right / sc,
                            "margin": float(mg["margin"]),
                            "margin_per_unit_wrench": float(mg["per_wrench"])}
                           for s, r, mg in cp.candidates]},
        "strategy": {"exists": True, "kind": "pose feedback", "formulation": "exact (damped Coulomb "
                     "complementarity mode)", "parameters": display_params(cp.params, sc),
                     "steps": strategy_steps(cp.params, spec)},
    }
    report["strategy"]["recovery"] = recovery_section(cp.params, spec, report["strategy"]["steps"])
    if cp.slide is not None:
        report["slide"] = cp.slide
    st = report["status"]
    st["certified_steps"], st["simulation_only_steps"] = certified_lists(report["strategy"]["steps"])
    report["status"]["verdict"] = status_verdict(report["status"], True)
    report["path"] = corner_path(spec, cp, C, min(spec.l, spec.w) / 2)
    return report


def corner_path(spec: SpatialSpec, cp: CornerPlan, C: np.ndarray, goal_depth: float) -> dict:
    """The report's ``path``: the configuration-graph search from the chosen start under
    the strategy's rules (:mod:`planner.spatial.corner.path`), at ``cp.params`` (``plan
    --verify`` runs it again when the simulator refines them)."""
    from contacts.errors import InputError, MechanicsError
    from planner.spatial.corner.path import search_corner_path
    from planner.spatial.corner.path_report import path_section
    from planner.spatial.graph.heuristics import DEFAULT_WEIGHTS

    try:
        graph, res, _start = search_corner_path(spec, cp.start, cp.params, C)
    except (MechanicsError, InputError, ArithmeticError, np.linalg.LinAlgError) as exc:
        return {"found": False, "why": f"the search failed ({type(exc).__name__}: {exc})",
                "configurations": [], "transitions": [], "forbidden": [], "explored": []}
    return path_section(spec, graph, res, goal_depth, DEFAULT_WEIGHTS)


def _controller(spec: SpatialSpec, C: np.ndarray) -> dict:
    """The admittance the pivot is certified under (spec ``controller:``; spec units)."""
    from contacts.controller import controller_values

    vals = controller_values(spec)
    return {"rotational_damping_length": spec.to_display(
                vals.get("rotational_damping_length", spec.L + max(spec.l, spec.w))),
            "compliance_centre_above_force_point": spec.to_display(
                vals.get("compliance_centre", spec.L) - spec.L),
            "from_spec": bool(vals),
            "damping_matrix_at_force_point": [[float(x) for x in row] for row in C]}


_SWITCH_WORDS = {"any_lean_below": "either lean component falls below",
                 "lean_below": "the lean falls below"}


def _switch_text(sc: dict, disp: Display, u: str = "") -> str:
    """A step's switch condition in words (lean angles in the display's unit, depths in
    the spec's length unit ``u``)."""
    def one(a, b) -> str:
        if a == "low_corner_depth":
            return f"the low corner is at least {b:.4g} {u} below the rim"
        return f"{_SWITCH_WORDS.get(a, a)} {disp.ang(b, 4)}" if isinstance(b, float) else f"{a} {b}"
    return ", ".join(one(a, b) for a, b in sc.items())


def _measured(r: dict) -> str:
    """The measured success rate after the status (the verification's, else simulate's)."""
    st = r["status"]
    simulated = (r.get("simulation") or {}).get("summary", {}).get("planner strategy")
    from planner.report_text import rates_sentence

    return (f" Verification in simulation: {rates_sentence(st)}."
            if st.get("success_rate") is not None else
            f" `chamferless simulate`: {100 * simulated['success_rate']:.1f} % of "
            f"{simulated['trials']} trials inserted." if simulated else "")


def _steps_lines(r: dict, disp: Display, u: str) -> list[str]:
    """The status, the steps table, the controller's rule and what to sense."""
    au = disp.angle_label
    lines = [f"# 3-D insertion plan: {r['spec'].get('name') or 'rectangular peg'}", "",
             f"**Status: {r['status']['verdict']}.**" + _measured(r)
             + (" " + envelope_verdict(r) if envelope_verdict(r) else ""), "",
             "## Steps (each wrench computed from the sensed pose)", "",
             f"| step | α ({au}) | m_right ({u}) | k_lean ({u}/rad) | wrench evaluated | ends when | "
             "certified by |",
             "|---|---|---|---|---|---|---|"]
    for k, s in enumerate(r["strategy"]["steps"], 1):
        sc = s["switch_condition"]
        when = "inserted" if not sc else _switch_text(sc, disp, u)
        ru = s["rule"]
        lines.append(f"| {k} {s['name']} | {disp.ang_num(ru['alpha'])} | "
                     f"{ru['m_right']:.4g} | {ru.get('k_lean', 0.0):.4g} | "
                     f"{'every 1 ms (continuous)' if ru.get('continuous') else 'once, at the step start'}"
                     f" | {when} | {s['certified_by']} |")
    lines += ["", "Rule for a controller: with the sensed peg axis a (world), h = unit((a_x, a_y, 0)) "
              "and tilt = acos(a_z) (radians), command the force direction f = −cos α e_z + sin α h "
              "and the moment M/F = (m_right + k_lean · tilt) · unit(a × e_z) about the force point, "
              "both rotated into the tool frame: once at the start of a step and then held, or at "
              "every sensing interval for a continuous step.  The force magnitude does not change which "
              "contacts hold or slide, but it sets the speed, and with it the run-on after a switch "
              "(measure it over the robot envelope: `simulate --envelope N`).", "",
              "## What to sense", "",
              "The peg's lean, from its sensed axis a (world): the two components atan2(a_x, a_z) "
              f"and atan2(a_y, a_z), in {au} below"
              + ("; and for the slide the depth of the peg's lowest bottom corner below the rim, "
                 "from the robot's kinematics." if (r.get("slide") or {}).get("certified") else "."),
              ""]
    for k, s in enumerate(r["strategy"]["steps"], 1):
        sc = s["switch_condition"]
        if sc:
            skip = ("" if not s.get("branch") else
                    " (a branch: skipped at the start when "
                    + _switch_text(s.get("skip_when") or sc, disp, u) + ")")
            lines.append(f"- step {k} ({s['name']}) → {k + 1}: switch when "
                         + _switch_text(sc, disp, u) + skip + ".")
        else:
            lines.append(f"- step {k} ({s['name']}): hold until inserted.")
    return lines


def _controller_lines(ctl: dict | None, u: str) -> list[str]:
    """The damper controller the pivot is certified under, and its certified range."""
    if not ctl:
        return []
    lines = ["", "## What the robot's controller must be", "",
             f"A damper (admittance) controller with rotational damping length "
             f"{ctl['rotational_damping_length']:.4g} {u} (rotational damping = translational "
             f"damping × length²) about a compliance centre "
             f"{ctl['compliance_centre_above_force_point']:.4g} {u} above the force point"
             + (" (from the spec's `controller:` section)" if ctl["from_spec"] else
                " (the default; set `controller:` in the spec for yours)")
             + ": the pivot is certified, and the strategy simulated, under it."]
    cr = ctl.get("certified_rotational_damping_length")
    if cr and cr.get("certified_at_spec"):
        lo = f"{cr['low']:.4g}" + (" (the sweep's end)" if cr["low_is_sweep_end"] else "")
        hi = f"{cr['high']:.4g}" + (" (the sweep's end)" if cr["high_is_sweep_end"] else "")
        lines += ["", f"The pivot stays certified for rotational damping lengths from {lo} to "
                  f"{hi} {u} (sampled {cr['sweep']}, the compliance centre kept); the re-aim and "
                  "the free push were simulated at the spec's length only."]
    return lines


def _given_lines(r: dict) -> list[str]:
    """A start the configuration graph handed over: where it is, why the graph's own
    strategy does not take it, and what the trials draw around."""
    ic, g = r["initial_condition"], r.get("graph_search") or {}
    who = f", {ic['thesis']}," if ic.get("thesis") else ""
    return ["", "## Start (given)", "",
            f"The trials start around the given pose{who}, in `{ic['configuration']}`. The "
            "configuration graph's exact strategy from it is blocked: "
            f"{g.get('why', 'no reason recorded')}. Its chosen path was "
            + " → ".join(f"`{c}`" for c in g.get("chosen_path", []))
            + f"; its report is in `{g.get('report', 'graph/report.yaml')}` (`plan --graph-only` "
            "writes it alone). The pose-feedback steps below take over from the sensed pose: "
            "the pivot's certificate covers its own configuration "
            f"(`{ic['pivot_start']['configuration']}`) on, and the move into it is certified "
            "by simulation only."]


def _start_lines(r: dict, disp: Display, u: str) -> list[str]:
    """The start the planner chose, and why (or the given one, and the pivot's family)."""
    ic = r["initial_condition"]
    given = bool(ic.get("given"))
    config = ic["pivot_start"]["configuration"] if given else ic["configuration"]
    search = r["start_search"]
    return (_given_lines(r) if given else []) + [
        "", "## Pivot start family" if given else "## Start (the planner's choice)", "",
        f"Lean the peg along the hole's diagonal toward corner {ic['family']['corner']}, "
        f"tilted {disp.ang(ic['family']['tilt'], 4)}, its low corner "
        f"{ic['family']['offset']:.4g} {u} inside both walls, side edge on the corner: "
        f"`{config}`. Chosen among {len(search['candidates'])} "
        f"families for the largest certified pivot margin per unit wrench "
        f"({search['margin'].get('per_wrench', 0.0):.3g}; "
        f"{search['margin'].get('margin', 0.0):.3g} per unit force) under "
        f"orientation uncertainty {disp.ang(search['orientation_uncertainty'], 3)}."
        + (" The families' offsets are multiples of the clearance, not of the position "
           "uncertainty: no family whose offset covers the start box has a certified pivot "
           "in this hole, and the slide takes the starts it puts on the top face."
           if ic.get("offsets_scaled_by") == "clearance" else ""),
        ""] + _slide_lines(r.get("slide")) + _coverage_lines(r.get("start_coverage"))


def _coverage_lines(cov: dict | None) -> list[str]:
    """The start box's classes and which step each has."""
    if not cov:
        return []
    words = {"start": "with the low corner in the opening",
             "corner on top surface": "with the low corner on the top face"}
    parts = [f"{k} {words.get(c, c)} ("
             + (f"{cov['steps'][c]}" if c in cov["steps"] else "no step") + ")"
             for c, k in sorted(cov["by_configuration"].items(), key=lambda x: -x[1])]
    return [f"Start coverage, by geometry, of {cov['samples']} starts drawn from the box as the "
            "trials draw them: " + ", ".join(parts)
            + f"; {100 * cov['covered_fraction']:.1f} % have a step.", ""]


def _slide_lines(sl: dict | None) -> list[str]:
    """Why the plan has a slide branch, or why it needs one and has none."""
    if not sl:
        return []
    if not sl["certified"]:
        return [f"Starts with the low corner on the top face (`{sl['configuration']}`): "
                f"{sl['needed_because']}, and {sl['why_not']}; such starts have no step.", ""]
    return [f"Starts with the low corner on the top face (`{sl['configuration']}`): "
            f"{sl['needed_because']}, so the plan begins with the slide, a branch the robot "
            "skips when the low corner is already below the rim.  The mechanics certifies it "
            f"at every pose of the orientation box (margin {sl['margin']['margin']:.3g} per "
            "unit force: the corner keeps the face, slides into the opening and the tilt "
            "changes by at most half); the hand-over to the pivot is verified by simulation "
            "only.", ""]


def corner_markdown(r: dict) -> str:
    """report.md of a pose-feedback plan: the status (and measured rate) first, then the
    steps, what to sense, the start; angles in the spec's ``angle_units``."""
    disp = display(r)
    au = disp.angle_label
    u = r["units"]["length"]
    lines = _steps_lines(r, disp, u) + recovery_lines(r, lambda v: disp.ang(v, 3), u)
    sbs = r.get("verdicts_side_by_side")
    if sbs:
        lines += ["", f"## Verdicts side by side (step {sbs['step']}, the pivot)", "",
                  "| model | verdict |", "|---|---|",
                  f"| exact damped Coulomb (complementarity mode) | {sbs['exact']['verdict']}, "
                  f"margin {sbs['exact']['margin_per_unit_force']:.3g} per unit force |",
                  f"| the thesis's δ test (eq. 3.66) | {sbs['thesis']['verdict']} |", "",
                  f"{steps_words(sbs.get('later_steps', [2, 3])).capitalize()}: "
                  f"{sbs.get('steps_after', sbs.get('steps_2_3'))}."]
    if r.get("pivot_check"):
        pc = r["pivot_check"]
        from planner.spatial.corner.dense import pivot_sentence

        said = pivot_sentence({**pc, "states_checked": pc["poses"]}, lambda v: disp.ang(v, 3))
        lines += ["", f"Dense pivot check ({pc['poses']} poses at {pc['tilts']} tilts): "
                  f"{said}; `chamferless check` repeats it at more tilts."]
    lines += _controller_lines(r.get("controller"), u)
    lines += _start_lines(r, disp, u)
    if r.get("verification"):
        v = r["verification"]
        lines += ["## Verification in simulation", "", f"{v['summary']}", ""]
    lines += _path_lines(r)
    lines += _figure_lines(r)
    lines += [f"Units: lengths and M/F in {u}, angles in {au}; report.yaml keeps angles in rad, "
              "as its `units:` block says.", ""]
    # each section opens and closes with its own blank line: one between sections is enough
    return re.sub(r"\n{3,}", "\n\n", "\n".join(lines) + "\n")


def _figure_lines(r: dict) -> list[str]:
    """The plan's figures (planner.feasibility.sim.corner_figures), each with its caption."""
    from planner.report_text import figure

    files = r.get("figures") or []
    out = ["## Figures", ""] if files else []
    for f in files:
        out += figure(f, CAPTIONS.get(f, f))
    return out


def _path_lines(r: dict) -> list[str]:
    from planner.spatial.corner.path_report import path_markdown

    disp = display(r)
    return path_markdown(r.get("path"), lambda v: disp.ang(v, 3))
