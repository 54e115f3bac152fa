"""The corner-first policy's recovery: a back-transition to the pivot when the peg stops short
of the hole.

What it is for.  From a start the pivot does not expect (the thesis's Case 1, a start far
from the hole corner) or on a robot off nominal (friction x 1.3), the pivot can end with the
peg nearly upright, its low corner just inside the opening and its bottom face held on the
far rim edges.  The re-aim's force, tilted ``alpha_2`` toward the lean, is then inside the
rim's friction cone and the peg stays there (measured: thesis-3d from Case 1 at friction
x 1.3, 6 of 30 trials, docs/planner.md).  The policy's answer is the one the thesis gives
for a wedge (§3.6: back out into a configuration with a way on): re-tilt the peg toward the
hole corner it leans over, pressed into that corner as the pivot is, until its tilt is past
the pivot's switch, and run the pivot again.

Its parameters come from the plan, not from the spec they are measured on:

* the move's force is the pivot's (``alpha_1``, toward the lean), so the low corner is
  pressed into the hole corner while the peg tilts;
* its moment is ``-L`` per unit force (turning away from upright about the same axis as the
  pivot's ``m_1`` turns toward it): the force distance is the arm of every M/F the plan
  writes, so this is the spec's own scale, not a number tuned on one spec;
* it ends when the tilt is ``RETILT_PAST`` x the pivot's switch lean, so that the pivot runs
  again rather than switching at once;
* the stop is read over ``STOP_PERIODS`` sensing periods (20 ms at 1 ms: shorter than the
  simulator's 30 ms stall window, so that the robot acts before a trial is called a jam)
  as a move of the force point under a tenth of the clearance;
* it applies only while the peg's highest bottom corner is above the rim (``above`` 0): in
  the hole a stop is a wedge of the in-hole states, which the re-tilt does not address;
* at most ``TRIES`` times in a run.

It is certified by simulation only: the exact model is quasi-static, and the move is a
recovery from a stop the plan did not intend.
"""

from __future__ import annotations

from contacts.robot import robot_from_spec
from contacts.spec import SpatialSpec

RETILT_PAST = 1.2
STOP_PERIODS = 20
STILL_OF_CLEARANCE = 0.1
TRIES = 3


def recovery_section(params: dict, spec: SpatialSpec, steps: list[dict]) -> dict | None:
    """The report's ``strategy.recovery`` for the corner-first ``steps`` with parameters
    ``params`` (SI; the section's lengths in the spec's unit), or None when there is no
    pivot to go back to."""
    names = [s.get("name") for s in steps]
    if "pivot" not in names:
        return None
    k = names.index("pivot")
    sc = spec.scale
    period = robot_from_spec(spec).sensing_period
    clearance = min(spec.lp - spec.l, spec.wp - spec.w)
    return {
        "name": "re-tilt",
        "during_steps": list(range(k + 1, len(steps) + 1)),
        "resume_step": k + 1,
        "move": {"rule": {"alpha": float(params["alpha_1"]), "m_right": -spec.L / sc,
                          "k_yaw": 0.0},
                 "switch_condition": {"tilt_above": RETILT_PAST * float(params["switch_1"])}},
        "stop": {"window_s": STOP_PERIODS * period,
                 "still": STILL_OF_CLEARANCE * clearance / sc},
        "above": 0.0,
        "tries": TRIES,
        "certified_by": "simulation only",
    }


def recovery_lines(r: dict, ang, u: str) -> list[str]:
    """report.md's lines for a report's ``strategy.recovery`` (none without one); ``ang``
    writes an angle in the report's display unit, ``u`` is the length unit."""
    rec = (r.get("strategy") or {}).get("recovery")
    if not rec:
        return []
    steps = r["strategy"]["steps"]
    during = ", ".join(f"{k} ({steps[k - 1]['name']})" for k in rec["during_steps"])
    mv, stop = rec["move"], rec["stop"]
    k = rec["resume_step"]
    return ["", f"## Recovery ({rec['name']})", "",
            f"During steps {during}: when the force point has moved less than "
            f"{stop['still']:.3g} {u} in the last {1000 * stop['window_s']:.3g} ms while the peg's "
            f"highest bottom corner is still above the rim, the peg has stopped short of the hole. "
            f"The robot then re-tilts it: the force at α {ang(mv['rule']['alpha'])} toward the "
            f"lean and M/F {mv['rule']['m_right']:.4g} {u} about unit(a × e_z) (away from upright), "
            f"evaluated once, until the tilt is at least "
            f"{ang(mv['switch_condition']['tilt_above'])}; then it goes back to step {k} "
            f"({steps[k - 1]['name']}). At most {rec['tries']} times a run. "
            f"Certified by: {rec['certified_by']}.", ""]
