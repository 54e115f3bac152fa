"""The exact formulation's part of a 3-D report: its verdict, and the thesis's beside it.

Vocabulary as in the corner pipeline's side-by-side verdict
(:mod:`planner.feasibility.check.thesis_beside`): the *exact* verdict is the damped Coulomb mode's
(:mod:`planner.spatial.exact.regions`; the contact, no_hold and sliding tests of
``chamferless check`` at the planner's states), the *thesis* verdict is the δ test of
formulation (a), eq. 3.66 (smallest per-row δ at the state's phi cross-section, under the
same wrench).  δ ≥ 0 is necessary for impending sliding in the thesis's model, not
sufficient: a wrench can pass it and still be held (wedged) by the hold LP or break a
contact in the damped mode.
"""

from __future__ import annotations

import math

import numpy as np

from planner.spatial.exact.regions import EXACT_GRID, SLIP_TOL, passes

NECESSARY = ("the thesis presents its delta test (delta >= 0, formulation (a), eq. 3.66) as a "
             "necessary condition for the wrench to slide the peg, not a sufficient one: "
             "passing it certifies nothing.  The exact verdict (damped Coulomb mode with the "
             "hold LP, the tests of chamferless check) decides; where the two disagree the "
             "table shows it")


def _r(x):
    if x is None:
        return None
    x = float(x)
    if not math.isfinite(x):
        return ".inf" if x > 0 else "-.inf"
    return float(f"{x:.6g}")


def _tests(ev: dict) -> dict:
    return {"contact": _r(ev["contact"]), "no_hold": _r(ev["no_hold"]), "hold": ev.get("hold"),
            "sliding": _r(ev["sliding"]), "passes": passes(ev)}


def _thesis(delta) -> dict:
    if delta is None:
        return {"verdict": "undefined (no delta row at this state)", "delta_min": None}
    return {"verdict": "passes" if delta >= 0 else "fails", "delta_min": _r(delta)}


def exact_checks(plan) -> list:
    """Per state: the full check tests at its step's wrench (None outside every step)."""
    out = [None] * len(plan.states)
    for st in plan.steps:
        for k, ev in enumerate(st.wrench.confirmed):
            out[st.first + k] = ev
    return out


def side_by_side(plan) -> dict:
    """Per step and per state, the exact verdict beside the thesis's at the same wrench."""
    evs = exact_checks(plan)
    states = []
    for i, s in enumerate(plan.states):
        ex = plan.exact[i]
        alone = None if ex.margin is None or not np.isfinite(ex.margin).any() else \
            float(np.max(ex.margin))
        ev = evs[i]
        states.append({
            "state": i, "configuration": s.config_id, "role": s.role,
            "exact": {"region_alone_non_empty": alone is not None and alone > 0,
                      "best_margin_alone": _r(alone),
                      "note": ex.note or None,
                      **({"certified": None} if ev is None else
                         {"certified": passes(ev), "tests": _tests(ev)})},
            "thesis": {"contact_keeping_area_fraction": _r(plan.regions[i].area_fraction),
                       **({"verdict": "no wrench (no exact step covers this state)",
                           "delta_min": None} if ev is None else _thesis(ev.get("delta")))}})
    steps = []
    for k, st in enumerate(plan.steps):
        evk = st.wrench.confirmed
        deltas = [e.get("delta") for e in evk if e.get("delta") is not None]
        steps.append({
            "step": k + 1, "segment": [st.first, st.last],
            "exact": {"certified": all(passes(e) for e in evk) and not st.wrench.gaps,
                      "confirmed_at_states": all(passes(e) for e in evk),
                      "margin": _r(st.wrench.margin),
                      "poses_between_confirmed": st.wrench.samples_confirmed},
            "followable": not st.wrench.gaps,
            **({"not_followable": [f"the straight line of the independent parameters from "
                                   f"state {a} to state {a + 1} leaves the configuration (no "
                                   "pose solves the contact equations on part of it): the "
                                   "planner and check can test only the poses before it"
                                   for a in st.wrench.gaps]} if st.wrench.gaps else {}),
            "thesis": {"verdict": ("undefined" if not deltas else
                                   "passes" if min(deltas) >= 0 else "fails"),
                       "delta_min": _r(min(deltas)) if deltas else None}})
    th = plan.thesis
    thesis_alone = None if th is None else {
        "steps": len(th[1]), "single_step_exists": th[0] is not None,
        "complete": bool(th[1]) and th[1][-1].last == len(plan.states) - 1}
    return {"exact_model": "damped Coulomb mode (contacts kept with a margin, motion along the "
                           "planned rates, no hold by the LP): the tests of chamferless check "
                           "at the planner's states",
            "thesis_model": "delta test of formulation (a), eq. 3.66, at the same wrench",
            "necessary_not_sufficient": NECESSARY,
            "thesis_formulation_alone": thesis_alone,
            "steps": steps, "states": states}


def exact_status(complete: bool, reasons: list, steps=()) -> dict:
    gaps = [a for st in steps for a in st.wrench.gaps]
    if complete and gaps:
        return {"verdict": "not certified: every state has a confirmed exact wrench, but the "
                           "path between states " + ", ".join(f"{a} and {a + 1}" for a in gaps)
                           + " leaves its configuration, so neither the planner nor check can "
                           "test the poses there", "certified": False,
                "why": "the path cannot be followed between the planner's states"}
    if complete:
        return {"verdict": "certified by the exact damped Coulomb model at every planner state "
                           "(the contact, no_hold and sliding tests of chamferless check); run "
                           "chamferless check for the dense certification between the states "
                           "and chamferless simulate to measure it",
                "certified": True}
    return {"verdict": "not certified: the exact damped Coulomb model finds no wrench for the "
                       "whole chosen path (no strategy; nothing is dressed up from the thesis's "
                       "δ model, which is only necessary)",
            "why": (reasons or ["no reason recorded"])[-1], "certified": False}


def exact_options(n_grid: int) -> dict:
    return {"exact_grid": n_grid, "exact_grid_default": EXACT_GRID,
            "slip_tolerance_deg": round(math.degrees(SLIP_TOL), 6)}


def side_by_side_markdown(r: dict) -> list[str]:
    sb = r.get("verdicts_side_by_side")
    if not sb:
        return []
    out = ["## Verdicts side by side", "", f"Exact: {sb['exact_model']}.  Thesis: "
           f"{sb['thesis_model']}.  {sb['necessary_not_sufficient'][0].upper()}"
           f"{sb['necessary_not_sufficient'][1:]}.", ""]
    ta = sb.get("thesis_formulation_alone")
    if ta:
        out += [f"The thesis formulation alone, on the same states, finds a {ta['steps']}-step "
                f"strategy (complete: {ta['complete']}).", ""]
    if sb["steps"]:
        for s in sb["steps"]:
            for x in s.get("not_followable") or []:
                out.append(f"Step {s['step']}: {x}.")
        out += [""] if any(s.get("not_followable") for s in sb["steps"]) else []
        out += ["| step | states | exact | margin | thesis δ | min δ |", "|---|---|---|---|---|---|"]
        for s in sb["steps"]:
            out.append(f"| {s['step']} | {s['segment'][0]}–{s['segment'][1]} | "
                       f"{'certified' if s['exact']['certified'] else 'not certified'} | "
                       f"{s['exact']['margin']} | {s['thesis']['verdict']} | "
                       f"{s['thesis']['delta_min']} |")
        out.append("")
    out += ["| state | configuration | exact region alone (best margin) | exact at the step's "
            "wrench | thesis δ at it (min δ) |", "|---|---|---|---|---|"]
    for s in sb["states"]:
        e, t = s["exact"], s["thesis"]
        at = "no step" if e["certified"] is None else (
            "certified" if e["certified"] else "refused (" + ", ".join(
                k for k in ("contact", "no_hold", "sliding")
                if (k == "no_hold" and e["tests"]["hold"] != "no")
                or (k != "no_hold" and isinstance(e["tests"][k], float) and
                    (e["tests"][k] < 0 if k == "contact" else e["tests"][k] <= 0))) + ")")
        out.append(f"| {s['state']} | `{s['configuration']}` | "
                   f"{'non-empty' if e['region_alone_non_empty'] else 'empty'} "
                   f"({e['best_margin_alone']}) | {at} | {t['verdict']} ({t['delta_min']}) |")
    return out + [""]


__all__ = ["side_by_side", "exact_checks", "exact_status", "exact_options",
           "side_by_side_markdown", "NECESSARY"]
