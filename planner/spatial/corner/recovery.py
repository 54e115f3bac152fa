"""The corner-first policy's recovery: a back-transition to step 1 when the peg stops short
of the hole.

What it is for.  On a robot off nominal, or from a start the pivot does not expect, the
pivot can end with the peg upright or nearly so and stopped short of the hole:

* on the far rim edges, its low corner just inside the opening (thesis-3d from Case 1 at
  friction x 1.3: 6 of 30 trials), where the re-aim's force, tilted ``alpha_2`` toward
  the lean, is inside the rim's friction cone;
* flat on the top face beside the opening (industreal at response time 1 ms: 5 of 30);
* upright on the rim, off the opening (thesis-3d from Case 1, joint envelope draws).

The policy's answer follows the thesis's multi-step strategies (§3.5.4: a step may end
jammed, and a new force-moment vector carries the peg on from that state): re-tilt the
peg toward the plan's hole corner, as the start family leans, and begin again at step 1,
its branch skipped where it does not apply, as at a start.  A peg with its low corner now
in the opening pivots again; one on the face slides toward the hole first.

Its parameters come from the plan, not from the spec they are measured on:

* the lean direction is the start family's (``toward_x``, ``toward_y``: the diagonal toward
  the hole corner), fixed in the world, so that an upright peg, whose sensed lean has no
  direction, is re-tilted the right way;
* the move's force is the pivot's (``alpha_1``, along that direction), so the low corner is
  pressed toward the hole corner while the peg tilts;
* its moment is ``-L`` per unit force (turning away from upright): the force distance is
  the arm of every M/F the plan writes, so this is the spec's own scale, not a number
  tuned on one spec;
* it ends when the tilt is ``RETILT_PAST`` x the pivot's switch lean, so that the pivot
  runs again rather than switching at once;
* the stop is read over ``STOP_PERIODS`` sensing periods (20 ms at 1 ms: shorter than the
  simulator's 30 ms stall window, so that the robot acts before a trial is called a jam)
  as a move of the force point under a tenth of the clearance;
* it applies only while the peg's highest bottom corner is less than that tenth of the
  clearance below the rim (``above``): a peg resting on the rim plane reads a depth of
  about 0, and in the hole a stop is a wedge of the in-hole states, which the re-tilt does
  not address;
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
    still = STILL_OF_CLEARANCE * spec.clearance
    rule = {"alpha": float(params["alpha_1"]), "m_right": -spec.L / sc, "k_yaw": 0.0}
    if "toward_x" in params:
        rule["toward"] = [float(params["toward_x"]), float(params["toward_y"])]
    return {
        "name": "re-tilt",
        "during_steps": list(range(k + 1, len(steps) + 1)),
        # back to the first step, its branch skipped where it does not apply, as at a start
        "resume_step": 1,
        "move": {"rule": rule,
                 "switch_condition": {"tilt_above": RETILT_PAST * float(params["switch_1"])}},
        "stop": {"window_s": STOP_PERIODS * period, "still": still / sc},
        "above": still / sc,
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
    tw = mv["rule"].get("toward")
    k = rec["resume_step"]
    return ["", f"## Recovery ({rec['name']})", "",
            f"During steps {during}: when the force point has moved less than "
            f"{stop['still']:.3g} {u} in the last {1000 * stop['window_s']:.3g} ms while the peg's "
            f"highest bottom corner is less than {rec['above']:.3g} {u} below the rim, the peg has "
            f"stopped short of the hole. "
            f"The robot then re-tilts it: the force at α {ang(mv['rule']['alpha'])} toward "
            + (f"the world direction h = ({tw[0]:.3g}, {tw[1]:.3g}) (the plan's hole corner)"
               if tw else "the lean")
            + f" and M/F {mv['rule']['m_right']:.4g} {u} about unit(h × e_z) (away from upright), "
            f"evaluated once, until the tilt is at least "
            f"{ang(mv['switch_condition']['tilt_above'])} or the move itself has stopped (still "
            f"for the same window); then it goes back to step {k} "
            f"({steps[k - 1]['name']}), a branch skipped where its condition already holds, as "
            f"at a start. At most {rec['tries']} times a run. Certified by: {rec['certified_by']}.",
            ""]
