"""``chamferless check`` for reports of the exact planar formulation.

Every step's wrench is re-evaluated, with the exact damped-Coulomb model
(:mod:`contacts.planar.exact`), on states far denser than the planner's:
configuration 3 at ``samples`` tilts from the top of the start box to θc,
the turn about the rim corner integrated with ``samples`` steps from θc (and
from θc ± 1 % of the contact height there, the model's own sensitivity), the
upright push on a ``samples``-point grid of depths × tilts.  The tests are
the planner's (:func:`contacts.planar.exact.state_margin`): contact (normal
forces ≥ the contact margin in the damped Coulomb mode), progress (the peg
moves toward the goal: tilt falling, turning upright about the corner
without the far corner closing on the wall, going deeper — *not* one sliding
sense fixed in advance) and no_hold (the hold LP cannot hold).  Margins are
dimensionless, per unit applied force (see :mod:`contacts.planar.exact`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from contacts.planar.exact import Motion, admittance_from_spec, state_from_planar, state_margin, wrench_rows
from contacts.planar.model import corner_crossing_tilt, planar_state
from contacts.planar.motion import integrate_turn
from planner.feasibility.check.criteria import yaml_number
from planner.planar.exact.segments import (
    BRANCH,
    PUSH_CONFIGURATIONS,
    branch_motion,
    branch_states,
    evaluate_segment,
    push_states,
    slide_top,
)
from planner.planar.exact.steps import ExactOptions


def _seg(name, cfg, n, ok, first, mins, wrench, spec):
    return {"configuration": cfg, "segment": name, "states_checked": n, "certified": ok,
            "first_failure": first,
            "wrench": {"alpha": wrench[0], "m_over_f": spec.to_display(wrench[1])},
            "margins": {k: {"min": yaml_number(v), "at": None}
                        for k, v in mins.items()} | {"delta": {"min": None, "at": None}}}


def certify_exact(spec, data: dict, samples: int = 400) -> dict:
    opts = ExactOptions.from_spec(spec)
    # the branch motions the strategy has (they widen the 3 slide's tilts, as in the plan)
    n_branch = sum(s in BRANCH for st in data["strategy"]["steps"] for s in st["segments"])
    if n_branch:
        opts = replace(opts, branch=n_branch)
    adm = admittance_from_spec(spec)
    tc = corner_crossing_tilt(spec)
    out = []
    for st in data["strategy"]["steps"]:
        w = (float(st["wrench"]["alpha"]), float(st["wrench"]["m_over_f"]) * spec.scale)
        W = wrench_rows(*w)
        for name in st["segments"]:
            if name in ("3 slide", "5 slide"):
                cfg = name[0]
                if cfg == "3":
                    tilts = np.linspace(slide_top(opts), tc, samples)
                else:
                    from planner.planar.thesis.strategy import goal_tilt
                    tilts = np.linspace(tc * (1 - 1e-6), goal_tilt(spec, opts.goal_depth), samples)
                items = [(state_from_planar(planar_state(cfg, float(t), spec), spec), Motion("tilt-down"))
                         for t in tilts]
                first, mins = _check_states(items, spec, adm, W, opts.contact_margin)
                out.append(_seg(name, cfg, len(tilts), first is None, first, mins, w, spec))
            elif name in BRANCH:
                # denser than the planner's 5 x 3 (slide) and 5 x 5 (drop) states
                k = max(5, int(round(math.sqrt(samples))))
                sts = branch_states(name, spec, opts, k, k)
                ev = evaluate_segment(name, spec, opts, adm, W)  # the planner's motion and bounds
                mot = branch_motion(name, spec, opts)
                first, mins = _check_states([(es, mot) for es in sts], spec, adm, W, opts.contact_margin)
                ok = first is None and bool(ev.margin[0] > 0)
                out.append(_seg(name, ev.configuration, len(sts), ok, first, mins, w, spec))
            elif name == "2 turn":
                lc = spec.D * math.sin(tc)
                starts = [(tc, lc), (tc, 0.99 * lc)]
                r = integrate_turn(W, spec, adm, starts, opts.switch_tilt, opts.min_push_depth,
                                   opts.contact_margin, samples)
                ok = bool(r.ok[0])
                first = None if ok else {"state": "2 trajectory", "tilt": None,
                                         "failed": [str(r.why[0])], "margins": {}}
                out.append(_seg(name, "2", 2 * r.samples, ok, first,
                                {"contact": float(r.margin[0]), "sliding": float(r.margin[0]),
                                 "no_hold": math.inf}, w, spec))
            else:  # upright push, denser than the planner's; each state its own M/F with a tilt gain
                k = max(4, int(round(math.sqrt(samples / 2))))
                sts = push_states(spec, opts, opts.min_push_depth, k, k)
                gain = float(st["wrench"].get("tilt_gain", 0.0) or 0.0) * spec.scale
                first, mins = _check_states(sts, spec, adm, W, opts.contact_margin, gain)
                out.append(_seg(name, PUSH_CONFIGURATIONS, len(sts), first is None, first, mins, w, spec))
    verdict = "certified" if all(s["certified"] for s in out) else "not certified"
    return {"verdict": verdict, "segments": out,
            "method": f"exact damped-Coulomb model, {samples} samples per segment; tests contact "
                      "(f >= contact margin in the Coulomb mode), sliding = progress toward the goal "
                      "(not a sliding sense fixed in advance), no_hold (hold LP); margins per unit force"}


def _check_states(items, spec, adm, W, contact_margin: float,
                  gain: float = 0.0) -> tuple[dict | None, dict]:
    """The first failing state and the smallest margin of each test over ``items``
    ((state, motion) pairs) at the one wrench W; ``gain`` (m/rad): the M/F is m − gain·θ at
    a state of signed tilt θ (the push with tilt feedback)."""
    mins = {"contact": math.inf, "sliding": math.inf, "no_hold": math.inf}
    first = None
    for es, mot in items:
        Ws = W.copy()
        Ws[:, 2] -= gain * es.signed_tilt
        tot, det = state_margin(es, mot, spec, adm, Ws, contact_margin, detail=True)
        vals = {"contact": det["contact"][0], "sliding": det["progress"][0],
                "no_hold": det["no_hold"][0]}
        for k, v in vals.items():
            mins[k] = min(mins[k], float(v))
        if tot[0] <= 0 and first is None:
            first = {"state": es.name, "tilt": es.tilt, "failed": [k for k, v in vals.items() if v <= 0],
                     "margins": {k: yaml_number(v) for k, v in vals.items()}}
    return first, mins
