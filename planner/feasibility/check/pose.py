"""``chamferless check`` on a pose-feedback strategy (the 3-D corner-first plan).

Such a strategy has no searched path of states to follow: its steps compute the wrench
from the sensed pose.  What the mechanics can certify is the first step, the pivot in the
hole corner: :func:`planner.spatial.corner.dense.dense_pivot` re-solves the exact damped
Coulomb mode at ``samples`` tilts from the start's down to the pivot's switch tilt and at
the orientation-uncertainty box (the plan itself at 25).  A pose in the corner contact
must keep it, not slide down the corner and turn the peg upright; at a tilt where the
peg turning about its sticking corner would meet the far wall, another contact is made
and the one-contact model says nothing (simulation only there).

A slide branch (for starts with the low corner on the top face) is re-certified at
``V/T`` over the orientation box (:mod:`planner.spatial.corner.slide`).

The re-aim and the free push have no model verdict in either formulation: they are
*simulation only*, and the check reads whether the report's own verification
(``plan --verify N``) passed.

Verdicts: ``not certified`` when the mechanics refutes a pivot pose, ``partly
certified`` otherwise (the pivot certified where the model applies, the rest simulation
only).  The exit code is 0 when the pivot is not refuted *and* the report's verification
passed, 3 otherwise (the verdict line says which): a strategy is not called working on
the mechanics of part of its first step alone.
"""

from __future__ import annotations

from contacts.spec import SpatialSpec

METHOD = ("pose feedback: step 1 (the pivot in the hole corner) re-solved by the exact "
          "damped Coulomb mode at {n} poses, {k} tilts from the start's down to the switch "
          "tilt and the orientation-uncertainty box; tests contact (normal force >= 0), edge "
          "(the corner sticks or slides up, never down), righting (the peg turns upright); "
          "margins per unit force.  The re-aim and the push have no model verdict: simulation only")


def certify_pose(spec: SpatialSpec, data: dict, samples: int, progress=None) -> dict:
    """The certification of the pose-feedback report ``data`` (report.yaml), ``samples``
    tilts along the pivot; the shape of the other checks' results (``verdict``,
    ``method``, ``segments``: one entry per step) plus ``verification``."""
    from planner.feasibility.check.spatial import damping_metric
    from planner.feasibility.sim.feedback import rule_from_report
    from planner.spatial.corner.dense import dense_pivot
    from planner.spatial.corner.strategy import step_index

    steps = data["strategy"]["steps"]
    k = step_index(steps, "pivot") or 0
    rule = rule_from_report(steps[k]["rule"], spec.scale)
    switch = float(steps[k]["switch_condition"]["any_lean_below"])
    start = _start(spec, data["initial_condition"]["family"])
    unc = float(data["options"]["orientation_uncertainty"])
    C = damping_metric(spec)
    pivot = dense_pivot(spec, start, unc, switch, rule, C, samples, progress)
    pivot.update(step=k + 1, name=str(steps[k].get("name", "pivot")),
                 configuration=start.configuration(), certified_by="mechanics")
    ver = verification(data)
    segments = []
    for i, s in enumerate(steps):
        if i == k:
            segments.append(pivot)
        elif s.get("name") == "slide":
            segments.append(_slide_segment(spec, s, start, unc, C, i + 1))
        else:
            segments.append({"step": i + 1, "name": str(s.get("name", "")), "configuration": None,
                             "certified_by": "simulation only", "certified": None,
                             "verified_in_simulation": ver["passed"]})
    refuted = pivot["refuted"] or any(g.get("kind") == "slide" and not g["certified"]
                                      for g in segments)
    return {"verdict": "not certified" if refuted else "partly certified",
            "method": METHOD.format(n=pivot["states_checked"], k=samples),
            "segments": segments, "verification": ver,
            "working": bool(not refuted and ver["passed"])}


def _slide_segment(spec: SpatialSpec, step: dict, start, unc: float, C, number: int) -> dict:
    """The slide branch re-certified at ``V/T`` over the orientation box
    (:func:`planner.spatial.corner.slide.slide_margin`)."""
    from planner.feasibility.sim.feedback import rule_from_report
    from planner.spatial.corner.slide import LOW_VERTEX, slide_margin, slide_poses

    poses = slide_poses(spec, start, unc)
    mg = slide_margin(spec, poses, rule_from_report(step["rule"], spec.scale), C, start, unc)
    return {"step": number, "name": "slide", "kind": "slide",
            "configuration": f"{LOW_VERTEX[start.corner]}/T", "certified_by": "mechanics",
            "states_checked": len(poses), "certified": bool(mg["margin"] > 0),
            "refuted": bool(mg["margin"] <= 0),
            "margins": {k: float(mg[k]) for k in ("normal", "slide", "drift", "margin")}}


def _start(spec: SpatialSpec, family: dict):
    """The report's corner-first start family (offset in the spec's unit)."""
    from contacts.errors import InputError
    from planner.spatial.corner.starts import CORNERS, CornerStart

    corner = family["corner"]
    if corner not in CORNERS:
        raise InputError("initial_condition.family.corner", corner, f"must be one of {sorted(CORNERS)}")
    return CornerStart(str(corner), float(family["tilt"]), float(family["offset"]) * spec.scale)


def verification(data: dict) -> dict:
    """Whether the report's own verification in simulation (``plan --verify N``) passed:
    its rate over every start it drew, and on the robot envelope's corners where it ran
    them, against the rate it needs."""
    from planner.feasibility.sim.refinement import REQUIRED, passes

    st = data.get("status") or {}
    rate, n = st.get("success_rate"), int(st.get("trials") or 0)
    if rate is None or n == 0:
        return {"passed": False, "trials": 0, "required": REQUIRED,
                "why": "not verified in simulation (run plan --verify N)"}
    rate = float(rate)
    corners = st.get("on_envelope_corners") or None
    c_rate = None if corners is None else float(corners["success_rate"])
    on_corners = "" if corners is None else (
        f" and {100 * c_rate:.0f} % of {corners['trials']} on the robot envelope's corners")
    return {"passed": passes(rate, c_rate), "trials": n,
            "required": REQUIRED, "success_rate": rate, "success_rate_on_envelope_corners": c_rate,
            "why": f"plan --verify measured {100 * rate:.0f} % of {n} trials, every start "
                   f"counted{on_corners} (needs {100 * REQUIRED:.0f} %)"}


def pose_markdown(result: dict, spec: SpatialSpec) -> str:
    """The pose-feedback certification's table."""
    from contacts.units import Display
    from planner.spatial.corner.dense import pivot_sentence

    disp = Display.of_spec(spec)
    lines = [f"Verdict: **{result['verdict']}**.  {result['method']}.", "",
             "| step | certified by | poses | certified | first failure | min contact | min "
             "edge | min righting |", "|---|---|---|---|---|---|---|---|"]
    for s in result["segments"]:
        if s["certified_by"] != "mechanics":
            lines.append(f"| {s['step']} {s['name']} | simulation only | — | — | — | — | — | — |")
            continue
        if s.get("kind") == "slide":
            mg = s["margins"]
            lines.append(f"| {s['step']} slide ({s['configuration']}) | mechanics | "
                         f"{s['states_checked']} | {'yes' if s['certified'] else 'no'} | — | "
                         f"{_cell(mg['normal'])} | slide {_cell(mg['slide'])} | "
                         f"tilt drift {_cell(mg['drift'])} |")
            continue
        ff, mg = s["first_failure"], s["margins"]
        fail = "—" if ff is None else f"{ff['state']} at tilt {disp.ang(ff['tilt'], 4)}: " \
                                      f"{', '.join(ff['failed'])}"
        lines.append(f"| {s['step']} {s['name']} ({s['configuration']}) | mechanics | "
                     f"{s['states_checked']} | {_yes(s)} | {fail} | {_cell(mg['normal'])} | "
                     f"{_cell(mg['edge'])} | {_cell(mg['righting'])} |")
    for s in result["segments"]:
        if s["certified_by"] == "mechanics" and s.get("kind") != "slide":
            lines += ["", f"Step {s['step']}: {pivot_sentence(s, lambda v: disp.ang(v, 3))}."]
    lines += ["", f"Simulation: {result['verification']['why']}.",
              "Margins per unit force; righting is the upright-turning rate x the damping length."]
    return "\n".join(lines) + "\n"


def _yes(s: dict) -> str:
    return "yes" if s["certified"] else ("no" if s["refuted"] else "where the model applies")


def _cell(v) -> str:
    return "—" if v is None else (v if isinstance(v, str) else f"{v:.4g}")
