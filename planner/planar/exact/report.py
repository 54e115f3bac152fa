"""Report (``report.yaml`` / ``report.md``) of a planar plan made with the exact formulation.

report.yaml: lengths and M/F in the spec's display unit, angles in radians (its
``units:`` block says so); report.md shows angles in the spec's ``angle_units``.
Floats with
10 significant digits (identical input gives byte-identical reports).  The
layout keeps the keys ``chamferless simulate`` and ``check`` read
(:mod:`planner.feasibility.sim.report_io`): ``initial_condition``, ``options.goal_depth``,
``options.goal_tilt``, ``chosen_path.configurations`` and
``strategy.steps[].wrench`` / ``switch_condition``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from contacts.thesis_labels import FIG_2_8, thesis_label
from contacts.units import Display
from planner.planar.exact.steps import ExactOptions, ExactPlan, Step
from planner.planar.thesis.strategy import goal_tilt
from planner.report_text import display, figure, measured, report_preamble


def _r(x: float) -> float:
    return float(f"{x:.10g}")


SWITCH_TILT_RULE = ("theta_g = tilt of configuration 5 with its far corner max(mu d, "
                    "goal depth) deep (below it the peg cannot touch both walls "
                    "above that depth); the turn is certified down to theta_g. "
                    "Sensed switch: theta_s = max(theta_g, w tau_eff + w dt/2), "
                    "w the model's tilt rate at the end of the turn (free speed "
                    "F/c), tau_eff = tau (v^2 + l_I^2 w^2)/(v^2 + l^2 w^2) the "
                    "robot's response time along the turn's twist, dt the tilt "
                    "sensing interval: the peg comes to rest within +-w dt/2 of "
                    "upright, which must lie inside the tilts the push is "
                    "certified to bring back (both signs)")


def _options(o: ExactOptions, to: Callable[[float], float], tg: float) -> dict:
    """The exact formulation's options (spec units, rad) and the switch tilt rule."""
    return {"goal_depth": _r(to(o.goal_depth)), "goal_tilt": _r(tg),
            "initial_tilt": _r(o.initial_tilt), "start_tilt_uncertainty": _r(o.eps_tilt),
            "max_moment_over_force": _r(to(o.m_limit)),
            "contact_margin": _r(o.contact_margin),
            "min_step_margin": _r(o.min_step_margin),
            "switch_tilt": _r(o.switch_tilt),
            "switch_tilt_rule": SWITCH_TILT_RULE,
            "min_push_depth": _r(to(o.min_push_depth)),
            "grid": {"alpha": o.n_alpha, "m_over_f": o.n_m}}


def _segments(plan: ExactPlan) -> dict:
    """Every segment searched: configuration, motion, certifiable, admissible grid points."""
    return {name: {"configuration": ev.configuration, "motion": ev.motion,
                   "description": ev.description, "certifiable": ev.certifiable,
                   "admissible_grid_points": int(np.sum(ev.margin > 0)),
                   "states": ev.states[:3] + (["..."] if len(ev.states) > 3 else [])}
            for name, ev in plan.segments.items()}


TILT_FEEDBACK = ("M/F = m_over_f - tilt_gain * theta, theta the sensed signed CCW tilt (rad), "
                 "re-read at every sensing")


def _step_dict(i: int, st: Step, o: ExactOptions, to: Callable[[float], float]) -> dict:
    """One step of the strategy as the report writes it."""
    return {
        "wrench": {"alpha": _r(st.alpha), "m_over_f": _r(to(st.m)), "force_fraction": _r(st.speed),
                   "tilt_gain": _r(to(st.tilt_gain))},
        "segments": st.segments,
        "robust_margin_per_unit_load": _r(st.margin),
        "admissible_m_over_f_at_alpha": None if st.interval is None
        else [_r(to(st.interval[0])), _r(to(st.interval[1]))],
        "limit_binding": bool(st.interval is not None and abs(st.interval[1]) >= o.m_limit * 0.999
                              and abs(st.m - st.interval[1]) < 0.05 * o.m_limit),
        "switch_condition": _switch_condition(st.switch, to),
        "branch": st.branch,
        "tilt_feedback": None if not st.tilt_gain else TILT_FEEDBACK,
        "corner_crossing_escapes": st.crossing_escapes,
        "switch_prediction": None if st.switch is None or "residual_band" not in st.switch
        else {"tilt_rate_at_switch_rad_per_s": _r(st.switch["tilt_rate"]),
              "run_on_after_switch_rad": _r(st.switch["run_on"]),
              "residual_tilt_band_rad": [_r(x) for x in st.switch["residual_band"]],
              "push_certified_tilt_rad": _r(st.switch["residual_bound"])},
        "step": i + 1,  # counted from 1, as report.md and every other report does
    }


def _damping_range(dr: dict, to: Callable[[float], float]) -> dict:
    """The rotational damping lengths over which every step stays certified."""
    return {
        "low": None if dr["low"] is None else _r(to(dr["low"])),
        "high": None if dr["high"] is None else _r(to(dr["high"])),
        "low_is_sweep_end": dr.get("low_is_sweep_end"), "high_is_sweep_end": dr.get("high_is_sweep_end"),
        "sweep": "0.2x to 5x the spec's length, 17 geometric samples"}


def build_exact_report(plan: ExactPlan, coverage: dict | None = None,
                       figures: list[dict] | None = None, robot: dict | None = None) -> dict:
    """The exact-formulation report; ``coverage`` is the ε-box start classification
    (:func:`planner.feasibility.sim.coverage.start_coverage`), when computed; ``robot`` the
    envelope the mechanics certifies (:func:`planner.planar.exact.envelope.certified_envelope`)."""
    sp, o = plan.spec, plan.opts
    to = sp.to_display
    tg = goal_tilt(sp, o.goal_depth)
    rep: dict = {
        **report_preamble(sp),
        "formulation": "exact",
        "model": ("exact damped Coulomb: W + sum_i (f_i n_i + g_i t_i) = C V, every contact sliding "
                  "(g = -mu f along its velocity) or sticking (|g| <= mu f); admissible = planned "
                  "contacts kept with f >= contact_margin, progress toward the goal, hold LP "
                  "(sum f <= 10 F) cannot hold"),
        "options": _options(o, to, tg),
        "controller": {"rotational_damping_length": _r(to(plan.admittance.length)),
                       "compliance_centre_above_force_point": _r(to(plan.admittance.centre)),
                       "damping_matrix_per_unit_translational_damping":
                           [[_r(x) for x in row] for row in plan.admittance.matrix()]},
        "initial_condition": {"configuration": "3", "thesis": thesis_label("3"),
                              "tilt": _r(o.initial_tilt)},
        "segments": _segments(plan),
        "candidate_paths": [{"segments": p["segments"], "certified": p["certified"],
                             "why_not": p["why_not"], "steps": p["steps"]} for p in plan.paths],
    }
    if plan.steps is None:
        rep["chosen_path"] = None
        rep["strategy"] = {"exists": False, "formulation": "exact", "why": plan.why_none, "steps": []}
        return rep
    rep["chosen_path"] = {"segments": plan.chosen_path,
                          "configurations": _configs(plan.chosen_path),
                          "thesis": [thesis_label(c) for c in _configs(plan.chosen_path)]}
    steps = [_step_dict(i, st, o, to) for i, st in enumerate(plan.steps)]
    rep["strategy"] = {"exists": True, "formulation": "exact",
                       "kind": "multi-step" if len(steps) > 1 else "single-step", "steps": steps}
    if plan.envelope is not None:
        rep["robust_synthesis"] = _robust_synthesis(plan.envelope)
    if plan.damping_range:
        rep["controller"]["certified_rotational_damping_length"] = _damping_range(plan.damping_range, to)
    if robot is not None:
        rep["robot_envelope"] = robot
    if coverage is not None:
        rep["start_coverage"] = coverage
    if figures:
        rep["figures"] = figures
    return rep


def _robust_synthesis(env: dict) -> dict:
    """The robots the wrenches were chosen on (planner.planar.exact.robust)."""
    return {"certified_over": {k: (_r(v) if isinstance(v, float) else [_r(x) for x in v])
                               for k, v in env.items() if k in ENTRY_TEXT},
            "fraction_of_declared_ranges": env["fraction_of_declared"],
            "full_envelope_why_not": env.get("full_envelope_why_not"),
            "method": ("every segment certified at the mechanics corners (friction and damping "
                       "length at each end of their ranges, and jointly); the turn driven at the "
                       "fastest fraction of the force (1, 1/2, 1/4, 1/8) at which one tilt threshold "
                       "leaves every latency, response time and mechanics corner, the sensed tilt "
                       "off by 3 sigma, inside the tilts the push is certified to bring back; the "
                       "push with the tilt gain (0, 1, 2, 4, 8 x (L + d) per rad) of the largest "
                       "margin; the ranges halved, then nominal, where that fails")}


def _switch_condition(sw: dict | None, to) -> dict | None:
    """The sensed switch of a step as the report writes it (lengths in spec units)."""
    if sw is None:
        return None
    if "tilt_below" in sw:
        return {"tilt_below": _r(sw["tilt_below"])}
    if "low_corner_depth" in sw:
        return {"low_corner_depth": _r(to(sw["low_corner_depth"]))}
    out = {"contacts": list(sw["contacts"])}
    if sw.get("or_tilt_below") is not None:
        out["or_tilt_below"] = _r(sw["or_tilt_below"])
    return out


def _configs(segments: list[str]) -> list[str]:
    out: list[str] = []
    for s in segments:
        for c in {"1 slide": ["1"], "2 drop": ["2"], "4 slide": ["4"], "3 slide": ["3"], "5 slide": ["5"],
                  "2 turn": ["2"], "upright push": ["2", "6'"]}[s]:
            if not out or out[-1] != c:
                out.append(c)
    return out + ["inserted"]


def _ends(sw: dict | None, disp, u: str) -> str:
    if sw is None:
        return "inserted"
    if "tilt_below" in sw:
        return f"tilt < {disp.ang(sw['tilt_below'])}"
    if "low_corner_depth" in sw:
        return f"lowest corner {sw['low_corner_depth']:.4g} {u} below the rim"
    return f"contact {', '.join(sw['contacts'])} made" + (
        f", or tilt < {disp.ang(sw['or_tilt_below'])}" if sw.get("or_tilt_below") else "")


def _switch_text(sw: dict, u: str, disp) -> str:
    """A branch step's switch (tilt switches are written with the display's angle unit)."""
    if "low_corner_depth" in sw:
        return (f"; **switch when the peg's lowest corner is {sw['low_corner_depth']:.4g} {u} below "
                "the rim** (it has passed the rim corner)")
    return (f"; **switch when contact {', '.join(sw['contacts'])} is made** (the peg stops dropping)"
            + (f", or at once when the sensed tilt is below {disp.ang(sw['or_tilt_below'])}, the "
               "corner-crossing tilt (the peg is already past it, where FB cannot meet CL)"
               if sw.get("or_tilt_below") else ""))


def _md_step_table(st: dict, disp: Display, u: str) -> list[str]:
    """The wrench table: one row per step, with its admissible M/F and its end."""
    L = [f"| step | segments | α ({disp.angle_label}) | M/F ({u}) | admissible M/F at "
         f"this α ({u}) | robust margin (per unit load) | ends when |",
         "|---|---|---|---|---|---|---|"]
    for s in st["steps"]:
        w = s["wrench"]
        iv = s["admissible_m_over_f_at_alpha"]
        sw = s["switch_condition"]
        ivs = (f"{iv[0]:.6g} to {iv[1]:.6g}" if iv else
               "narrower than the 801-point sampling")
        if s["limit_binding"]:
            ivs += " (the moment limit binds)"
        ends = _ends(sw, disp, u)
        L.append(f"| {s['step']}{' (branch)' if s.get('branch') else ''} | "
                 f"{', '.join(s['segments'])} | "
                 f"{disp.angle_value(w['alpha']):.{4 if disp.angle == 'rad' else 2}f} | "
                 f"{w['m_over_f']:.6g} | {ivs} | {s['robust_margin_per_unit_load']:.4g} | "
                 f"{ends} |")
    L.append("")
    return L


def _md_controller(c: dict, u: str) -> str:
    """The damping the robot's controller must have (and the certified range of it)."""
    cr = c.get("certified_rotational_damping_length")
    return (f"The robot's controller must damp rotation with a length of "
            f"{c['rotational_damping_length']:.6g} {u} (rotational damping = translational "
            f"damping × length²) about a compliance centre "
            f"{c['compliance_centre_above_force_point']:.6g} {u} above the force point"
            + (f"; its quasi-static segments (not its switch: see 'Robot envelope') stay certified "
               f"for lengths from {cr['low']:.4g} to {cr['high']:.4g} {u}"
               if cr and cr["low"] is not None else "") + ".\n")


ENTRY_TEXT = {"latency": ("latency", "s"), "response_time": ("response time", "s"),
              "damping_length_factor": ("damping length", "x nominal"),
              "friction_factor": ("friction", "x mu"), "tilt_noise": ("tilt noise (std)", "rad")}


def md_robot_envelope(rob: dict | None) -> list[str]:
    """The robot envelope: declared, and certified by the mechanics, per entry."""
    if not rob or rob.get("covers_declared") is None:
        return []
    L = ["## Robot envelope\n",
         "The robot the strategy is planned for is the nominal one of the spec's `robot:` section. "
         "Each entry with the others nominal, the range over which the exact mechanics still "
         "certifies every step and every switch (run-on = latency + response time, the sensed tilt "
         "off by 3 σ of its noise):\n"]
    if not rob.get("nominal_certified", True):
        return L + ["**Not certified even at the nominal robot.**\n"]
    L += ["| entry | declared | certified by the mechanics | limited by |", "|---|---|---|---|"]
    for k, v in rob["entries"].items():
        name, unit = ENTRY_TEXT[k]
        d, c = v["declared"], v["certified"]
        why = "; ".join(v["limited_by"]) if v["limited_by"] else "-"
        L.append(f"| {name} | [{d[0]:.4g}, {d[1]:.4g}] {unit} | [{c[0]:.4g}, {c[1]:.4g}] {unit} | {why} |")
    L.append("")
    L.append("**The mechanics certifies the whole declared envelope.**\n" if rob["covers_declared"] else
             "**The mechanics does not certify the whole declared envelope** (the rows whose certified "
             "range is narrower than declared).  `chamferless simulate REPORT --envelope 30` measures "
             "the strategy on every corner of the declared envelope.\n")
    return L



def _md_drive(st: dict, u: str, disp: Display) -> list[str]:
    """How each step is driven where it is not a constant full-force wrench."""
    L = []
    per = 1.0 if disp.angle == "rad" else math.pi / 180.0  # the gain per displayed angle unit
    for s in st["steps"]:
        w, n = s["wrench"], s["step"]
        if w.get("force_fraction", 1.0) != 1.0:
            L.append(f"- Step {n} is driven with **{w['force_fraction']:g} of the full force** (same "
                     "direction and M/F): slower, so that it runs on less after its tilt switch, "
                     "whatever the robot's latency and response time in the declared range.")
        if w.get("tilt_gain"):
            L.append(f"- Step {n} is a **push with tilt feedback**: M/F = {w['m_over_f']:.6g} − "
                     f"{w['tilt_gain'] * per:.6g} θ {u} (θ the sensed signed tilt in "
                     f"{disp.angle_label}, counter-clockwise positive; re-read at every sensing), "
                     "which turns the peg back toward upright the more it leans.  Each push state "
                     "is certified with its own M/F.")
        if s.get("corner_crossing_escapes") is False:
            L.append(f"- Step {n}'s wrench can be held by the two-point state at the corner crossing "
                     "(configuration 5 at θc, where VL meets CL); no certified wrench escapes it. The "
                     "hold LP says it *can* be held, not that it will be: simulate to measure.")
    return L + [""] if L else []


def _md_synthesis(syn: dict | None) -> list[str]:
    """The robots the wrenches were chosen to hold on."""
    if not syn:
        return []
    c, f = syn["certified_over"], syn["fraction_of_declared_ranges"]
    L = ["The wrenches, the turn's speed, its switch and the push's gain were chosen to hold on "
         f"every robot with friction × [{c['friction_factor'][0]:.4g}, {c['friction_factor'][1]:.4g}], "
         f"damping length × [{c['damping_length_factor'][0]:.4g}, {c['damping_length_factor'][1]:.4g}], "
         f"latency [{c['latency'][0]:.4g}, {c['latency'][1]:.4g}] s, response time "
         f"[{c['response_time'][0]:.4g}, {c['response_time'][1]:.4g}] s and tilt noise up to "
         f"{c['tilt_noise']:.4g} rad (σ): {f['mechanics']:g} of the declared friction and damping "
         f"ranges, {f['switch']:g} of the declared switch ranges."]
    if syn.get("full_envelope_why_not"):
        L.append(f"Over the whole declared envelope: {syn['full_envelope_why_not']}.")
    return [" ".join(L) + "\n"]


def _md_sense(rep: dict, disp: Display, u: str) -> list[str]:
    """What to sense: each step's switch (with the model's prediction there) or the goal."""
    L = ["## What to sense\n"]
    for s in rep["strategy"]["steps"]:
        sw = s["switch_condition"]
        if sw:
            pred = s.get("switch_prediction")
            extra = "" if not pred else (
                f"; the model's tilt rate there is {disp.ang(pred['tilt_rate_at_switch_rad_per_s'], 4)}"
                f"/s, the peg runs on {disp.ang(pred['run_on_after_switch_rad'], 4)} after the "
                f"switch and comes to rest within "
                f"[{disp.ang(pred['residual_tilt_band_rad'][0], 4)}, "
                f"{disp.ang(pred['residual_tilt_band_rad'][1], 4)}] of upright (the next push "
                f"is certified to bring back up to {disp.ang(pred['push_certified_tilt_rad'], 4)})")
            if "tilt_below" in sw:
                L.append(f"- step {s['step']} → {s['step'] + 1}: sense the peg's tilt (its "
                         f"axis from the hole's axis); **switch when it falls below "
                         f"{disp.ang(sw['tilt_below'])}**{extra}.")
            else:
                L.append(f"- step {s['step']} → {s['step'] + 1}: {_switch_text(sw, u, disp)[2:]}"
                         + (" (skipped when it already holds at the start)" if s.get("branch")
                            else "") + ".")
        else:
            L.append(f"- step {s['step']}: hold the wrench until the peg is inserted "
                     f"(its tip {rep['options']['goal_depth']:.6g} {u} deep).")
    L.append("")
    return L


def _md_strategy(rep: dict, disp: Display, u: str) -> list[str]:
    """The verdict of a certified strategy, its wrenches, its controller, what to sense."""
    st = rep["strategy"]
    rob = rep.get("robot_envelope") or {}
    robot = ("" if rob.get("covers_declared") is not False else
             "  **At the nominal robot only:** the mechanics does not certify it over the "
             "spec's whole declared robot envelope (see 'Robot envelope'), so `plan` exits 3.")
    L = ["**Verdict:** certified by the exact damped Coulomb model at every planned state "
         "(contacts kept, motion toward the goal, no hold)." + robot + "  That is a model's verdict: "
         "`chamferless check` re-tests it densely and simulation measures it.  "
         + measured(rep) + "\n"]
    L.append("## The wrench to command\n")
    L.append(f"A {len(st['steps'])}-step strategy along "
             f"{' → '.join(rep['chosen_path']['segments'])} → inserted.  Push at angle α from "
             f"the peg axis with moment per unit force M/F about the force point.  The force "
             f"magnitude does not change which contacts hold or slide (the quasi-static model is "
             f"linear in the wrench), but it sets the speed, and with it how far the peg runs on "
             f"after a tilt switch: the switches are predicted for the robot's free speed "
             f"(`simulation.speed`) and response (see Robot envelope).\n")
    if any(s.get("branch") for s in st["steps"]):
        bottom = any("4 slide" in s["segments"] for s in st["steps"])
        L.append("Steps marked *branch* are for starts the ±ε box puts in configuration 1 (the "
                 "low corner on the top surface beside the hole)"
                 + (" or in configuration 4 (the bottom face on CL, the right face off CR: left of "
                    "the planned start, or where the slide ran on past its switch)" if bottom else "")
                 + "; the robot skips each one whose switch condition already holds when it starts, "
                 "so a start in configuration 3 begins at the first step after them.\n")
    L += _md_step_table(st, disp, u)
    L += _md_drive(st, u, disp)
    L.append(_md_controller(rep["controller"], u))
    L += md_robot_envelope(rep.get("robot_envelope"))
    L += _md_synthesis(rep.get("robust_synthesis"))
    L += _md_sense(rep, disp, u)
    return L


def _md_evidence(rep: dict, disp: Display, u: str) -> list[str]:
    """The start coverage, the figures, the segments and paths searched, model and units."""
    st = rep["strategy"]
    L = ["## Evidence\n"]
    cov = rep.get("start_coverage")
    if cov and st["exists"]:
        L.append(f"Start box (±ε, geometry, {cov['samples']} samples): "
                 f"{100 * cov['covered_fraction']:.1f} % of starts are in a configuration the "
                 f"strategy is certified from ({', '.join(cov.get('covered_configurations', ['3']))}); "
                 f"{100 * cov['uncovered_fraction']:.1f} % are elsewhere "
                 "(samples by configuration: " + ", ".join(
                     f"{k}: {v}" for k, v in cov["by_configuration"].items())
                 + ") and this strategy is not certified for them.\n")
    figs = rep.get("figures") or []
    if figs:
        L.append("### Figures\n")
        for f in figs:
            L += figure(f["file"], f["caption"])
    L.append("### Segments searched\n")
    L.append(f"Configurations are numbered as in {FIG_2_8} (a prime: the mirror image).\n")
    L.append("| segment | configuration | motion | certifiable | admissible grid points |")
    L.append("|---|---|---|---|---|")
    for name, s in rep["segments"].items():
        L.append(f"| {name} | {s['configuration']} | {s['motion']} | {s['certifiable']} | "
                 f"{s['admissible_grid_points']} |")
    L.append("")
    for p in rep["candidate_paths"]:
        L.append(f"- {' → '.join(p['segments'])}: " + ("certified, steps "
                 + " | ".join(", ".join(s) for s in p["steps"]) if p["certified"] else p["why_not"]))
    L.append("")
    L.append(f"Model: {rep['model']}.  Switch tilt rule: {rep['options']['switch_tilt_rule']}.\n")
    L.append(f"Units: lengths and M/F in {u}, angles in {disp.angle_label}; robust margins are "
             "forces per unit applied force (report.yaml keeps angles in rad, as its `units:` "
             "block says).\n")
    return L


def build_exact_markdown(rep: dict) -> str:
    """report.md of an exact-formulation planar plan: the verdict first, then the evidence."""
    disp = display(rep)
    u = rep["units"]["length"]
    sp = rep["spec"]
    L = [f"# Insertion strategy: {sp.get('name', '') or 'planar peg'}\n",
         f"chamferless {rep['chamferless_version']} · planar peg · exact damped-Coulomb formulation\n",
         "## Result\n"]
    st = rep["strategy"]
    if not st["exists"]:
        L.append(f"**No certified strategy.** {st['why']}.\n")
        L.append("`chamferless plan` exits with code 3 (no certified path).\n")
    else:
        L += _md_strategy(rep, disp, u)
    L += _md_evidence(rep, disp, u)
    return "\n".join(L)
