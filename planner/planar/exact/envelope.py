"""Over which robots the exact mechanics certifies a planar strategy (the ``robot:`` envelope).

The strategy's wrenches and its switch threshold are chosen for the nominal
robot.  This module asks, for each entry of the declared envelope
(:mod:`contacts.robot`) with the others nominal, how far from the nominal the
same strategy stays certified:

* every step's segments keep a positive exact margin at its wrench, at the
  friction (μ × factor) and damping length (ℓ × factor) of that robot;
* every tilt switch leaves the peg, after its run-on (latency + response time,
  :func:`planner.planar.exact.steps.switch_holds`) and with the sensed tilt off by
  up to 3 σ of the tilt noise, inside the tilts the next push is certified to
  bring back: the end set of the turn inside the entry set of the push.

Each side of each range is walked from the nominal: the declared end when it
passes, else bisected (``BISECT`` halvings) to the last value that passes,
assuming the certificate changes once along the way.  The result is what the
mechanics certifies; ``simulate --envelope`` measures what the simulator does.
"""

from __future__ import annotations

from dataclasses import replace

from contacts.planar.exact import Admittance, wrench_rows
from contacts.robot import RobotCondition, RobotEnvelope, robot_from_spec
from planner.planar.exact.robust import NOISE_SIGMAS
from planner.planar.exact.segments import evaluate_segment
from planner.planar.exact.steps import ExactPlan, Latency, switch_holds

BISECT = 5
# what each factor needs: friction and damping length change the mechanics, the rest the switch
FACTORS = ("latency", "response_time", "damping_length_factor", "friction_factor", "tilt_noise")


def holds_at(plan: ExactPlan, cond: RobotCondition, nominal: Latency | None = None) -> str | None:
    """None when the plan stays certified on robot ``cond``; else what fails.  ``nominal``:
    the spec's nominal robot (:meth:`Latency.from_spec`), when the caller has it."""
    spec = replace(plan.spec, mu=plan.spec.mu * cond.friction_factor)
    adm = Admittance(plan.admittance.length * cond.damping_length_factor, plan.admittance.centre)
    nominal = nominal or Latency.from_spec(plan.spec)
    lat = replace(nominal, latency=cond.latency, response_time=cond.response_time)
    # latency, response time and noise change only the switches, not the quasi-static segments
    mechanics = cond.friction_factor != 1.0 or cond.damping_length_factor != 1.0
    # this robot alone, the push's tilt feedback reading the tilt off by up to 3 σ of its noise
    opts = replace(plan.opts, conditions=((1.0, 1.0),), gain_jitter=NOISE_SIGMAS * cond.tilt_noise)
    for i, st in enumerate(plan.steps or []):
        W = wrench_rows(st.alpha, st.m)
        for s in st.segments if (mechanics or st.tilt_gain) else ():
            if float(evaluate_segment(s, spec, opts, adm, W).margin[0]) <= 0:
                return f"step {i + 1} segment '{s}' loses its certificate"
        if st.switch and "tilt_below" in st.switch:
            ok, _ = switch_holds(st.switch["tilt_below"], W, spec, opts, adm, lat, cond.tilt_noise,
                                 st.speed)
            if not ok:
                return f"step {i + 1}'s tilt switch leaves the peg outside the push's certified tilts"
    return None


def _side(plan: ExactPlan, nom: RobotCondition, k: str, start: float, end: float,
          lat: Latency) -> tuple[float, str | None]:
    """The farthest value from ``start`` toward ``end`` that holds, and what fails beyond it."""
    why = holds_at(plan, replace(nom, **{k: end}), lat)
    if why is None or end == start:
        return end, None
    good, bad = start, end
    for _ in range(BISECT):
        mid = 0.5 * (good + bad)
        if holds_at(plan, replace(nom, **{k: mid}), lat) is None:
            good = mid
        else:
            bad = mid
    return good, why


def certified_envelope(plan: ExactPlan, env: RobotEnvelope | None = None) -> dict:
    """Per entry: the declared range, the certified single-factor range and what limits it;
    ``covers_declared``: every declared end certified (None when nothing is planned)."""
    env = env or robot_from_spec(plan.spec)
    nom = env.nominal()
    if not plan.steps:
        return {"covers_declared": None, "entries": {}}
    lat = Latency.from_spec(plan.spec)  # read once, not at every robot tried
    if holds_at(plan, nom, lat) is not None:
        return {"covers_declared": False, "nominal_certified": False, "entries": {}}
    out = {}
    for k in FACTORS:
        e = env.entries()[k]
        lo, why_lo = _side(plan, nom, k, e.nominal, e.low, lat)
        hi, why_hi = _side(plan, nom, k, e.nominal, e.high, lat)
        out[k] = {"declared": [e.low, e.high], "certified": [lo, hi],
                  "limited_by": [w for w in (why_lo, why_hi) if w] or None}
    covers = all(v["certified"] == v["declared"] for v in out.values())
    return {"covers_declared": covers, "nominal_certified": True, "entries": out}
