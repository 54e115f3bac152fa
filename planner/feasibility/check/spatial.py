"""Dense quasi-static certification of a 3-D strategy (``chamferless check`` on spatial reports).

The 3-D planner (:mod:`planner.spatial.graph.states`) checks its wrenches at the
transition states of the chosen path only (entry and event pose of every
configuration, the goal's entry and one deeper state).  Here every wrench is
re-evaluated at states sampled densely between consecutive planner states of
the same configuration.

Following the path.  Between two planner states of one configuration the
strategy's unit velocity is a constant rate vector of the configuration's
independent position parameters (the report's ``position`` and
``unit_velocity``), so integrating the kinematics with it moves the
independent parameters along the straight line from one state to the next;
every sample's pose is re-solved from the contact equations with those
parameters held (:func:`planner.spatial.graph.project`, continued from the
previous sample, the first one seeded with the report's angles), by the
follower the exact 3-D strategy's samples use too
(:class:`contacts.spatial.follow.PathFollower`).  The
friction directions are those of the state's unit velocity at the sample's
own pose (:func:`contacts.spatial.contact_frames.motion`).

Three tests per sample, per unit force (F = 1), lengths in the spec's units:

``contact``  no contact breaks in the damped Coulomb mode solved as a
             complementarity problem (:mod:`contacts.spatial.coulomb`; margin:
             the smallest normal-force total, or minus the largest separation
             speed when a contact breaks toward free);
``no_hold``  the friction-cone LP (:func:`contacts.spatial.statics.lp_check`,
             formulation (b)(ii), edge-corner contacts as the Minkowski sum of
             their two edge cones) finds no holding forces: ``hold == "no"``
             (margin: the LP's least L1 residual with the circumscribed cones;
             0 means the contacts can hold the wrench, "uncertain" fails too);
``sliding``  the same mode moves the peg along the strategy's unit velocity:
             ``r . r_int > 0`` for the rates ``r`` of the independent parameters
             that reproduce the mode's twist (margin: that speed).  The mode's
             twist obeys ``C V = W + sum_i J_i^T f_i`` with
             ``C = diag(1, 1, 1, l^2, l^2, l^2)``, ``l = L + max(l, w)``, the
             metric the MuJoCo model damps with; every contact may stick, slide
             or break, an edge-corner contact slides only along its peg edge
             (the edge pivoting in the corner) with friction ``mu (g_a + g_b)``.
             Before issue 11 the mode came from a fixed-point iteration of the
             friction directions (:func:`damped_sliding`, still run and reported
             as ``fixed_point_converged``), which flip-flops between the two
             senses of an edge in a corner and gave false negatives.

``delta`` (the thesis's smallest per-row δ_j of formulation (a), eq. 3.66,
at the report's ``phi`` cross-section) and ``mode_angle`` (largest angle,
rad, between a contact's damped sliding direction and its intended one) are
reported beside the margins, not tested.

A sample whose pose cannot be solved, or whose contacts do not move under the
unit velocity, fails every test (``error`` says why).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from contacts.errors import InputError, MechanicsError
from contacts.spatial.damped import (  # noqa: F401  (re-exported: the check's names)
    damped_sliding,
    damping_metric,
    evaluate_state,
    failed_margins,
    force_azimuth,
    force_tilt,
    lcp_sliding,
    rate_basis,
)
from contacts.spatial.follow import PathFollower
from contacts.spatial.statics import wrench_from
from contacts.spec import SpatialSpec
from planner.feasibility.check import criteria
from planner.feasibility.check.criteria import TESTS

INFO = ("delta", "mode_angle")


def failed_tests(m: dict) -> list[str]:
    return criteria.failed_tests(m["contact"], m["hold"] != "no", m["sliding"])


def _independent_si(pos: dict, spec) -> dict[str, float]:
    return {k: float(v) if k in ("tx", "ty", "tz") else float(v) * spec.scale
            for k, v in pos.items()}


def _phi(raw: dict) -> dict[int, float]:
    return {int(k.removeprefix("contact")) - 1: float(v) for k, v in (raw or {}).items()}


def state_pose(st: dict, spec, x_guess=None):
    """The pose of a report state: its independent parameters held, the rest solved."""
    from planner.spatial.graph import model, parse_id, project
    from planner.spatial.graph.states import make_pose

    cfg = model(parse_id(str(st["configuration"])), spec)
    ind = _independent_si(st["position"], spec)
    names = cfg.unknowns
    for k in ind:
        if k not in names:
            raise InputError(f"chosen_path.states[{st.get('index')}].position", k,
                             f"is not an unknown of {st['configuration']}")
    fixed = {names.index(k): v for k, v in ind.items()}
    if x_guess is None:
        from contacts.spatial.kinematics import solve_pose

        ang = st.get("angles") or {}
        pose = solve_pose(cfg, independent=ind, guess={k: float(v) for k, v in ang.items()})
        return make_pose(cfg, pose.x, tuple(ind))
    x = project(cfg, x_guess, fixed)
    if x is None:
        raise MechanicsError(f"{st['configuration']}: no pose with "
                             + ", ".join(f"{k}={v:.6g}" for k, v in ind.items()))
    return make_pose(cfg, x, tuple(ind))


def step_of(steps: list[dict], index: int) -> int:
    for k, s in enumerate(steps):
        seg = s.get("segment") or [0, 10 ** 9]
        if seg[0] <= index <= seg[1]:
            return k
    return len(steps) - 1


def segment_pairs(states: list[dict]) -> list[tuple[int, int]]:
    """Consecutive planner states of one configuration (a lone state: (i, i))."""
    out = []
    i = 0
    while i < len(states):
        j = i
        while j + 1 < len(states) and states[j + 1]["configuration"] == states[i]["configuration"]:
            out.append((j, j + 1))
            j += 1
        if j == i:
            out.append((i, i))
        i = j + 1
    return out


def certify_spatial(spec: SpatialSpec, data: dict, samples: int = 100, progress=None) -> dict:
    """Dense certification of a 3-D report's strategy (``data`` = report.yaml);
    ``progress(done, total)`` is called after each segment."""
    states = data.get("chosen_path", {}).get("states") or []
    steps = data.get("strategy", {}).get("steps") or []
    if not states:
        raise InputError("chosen_path.states", [], "the report lists no states to follow")
    if not steps:
        raise InputError("strategy.steps", [], "the report has no wrench to check")
    wrenches = _wrenches(steps)
    seg_out = []
    all_ok = True
    pairs = segment_pairs(states)
    for done, (a, b) in enumerate(pairs):
        if progress is not None:
            progress(done, len(pairs))
        k = step_of(steps, a)
        rec = _certify_segment(spec, states, steps, a, b, k, wrenches[k], samples)
        all_ok &= rec["certified"]
        seg_out.append(rec)
    if progress is not None:
        progress(len(pairs), len(pairs))
    return {"verdict": "certified" if all_ok else "not certified", "segments": seg_out,
            "method": (f"3-D: independent position parameters moved along each segment with the "
                       f"strategy's unit velocity, {samples} samples per segment (planner states "
                       "included), poses re-solved from the contact equations; tests contact "
                       "(damped sliding normal forces >= 0), no_hold (friction-cone LP finds no "
                       "holding forces), sliding (damped quasi-static sliding along the intended "
                       "unit velocity at every contact); margins per unit force")}


def _wrenches(steps: list[dict]) -> list[np.ndarray]:
    """The unit-force wrench of every step of ``strategy.steps``."""
    wrenches = []
    for k, s in enumerate(steps):
        w = s.get("wrench") or {}
        try:
            wrenches.append(wrench_from(float(w["alpha"]), float(w["beta"]),
                                        [float(w[m]) for m in ("mx_over_f", "my_over_f",
                                                                "mz_over_f")]))
        except (KeyError, TypeError, ValueError):
            raise InputError(f"strategy.steps[{k}].wrench", w,
                             "must give alpha, beta, mx_over_f, my_over_f, mz_over_f") from None
    return wrenches


@dataclass
class _Tally:
    """One segment's samples so far: the worst margin of every test (and where), the largest
    mode angle, the first failure and the first negative thesis delta."""

    worst: dict = field(default_factory=lambda: {t: (math.inf, None) for t in (*TESTS, "delta")})
    worst_angle: tuple = (0.0, None)
    first: dict | None = None
    first_thesis: dict | None = None
    n_checked: int = 0

    def add(self, mg: dict, label: str, ind: tuple[str, ...], vals: np.ndarray,
            spec: SpatialSpec) -> None:
        """Count the sample ``label`` (independent parameters ``ind`` at ``vals``) with margins ``mg``."""
        self.n_checked += 1
        for t in (*TESTS, "delta"):
            v = mg[t]
            if v is not None and v < self.worst[t][0]:
                self.worst[t] = (v, label)
        if mg["mode_angle"] is not None and mg["mode_angle"] > self.worst_angle[0]:
            self.worst_angle = (mg["mode_angle"], label)
        if self.first_thesis is None and mg["delta"] is not None and mg["delta"] < 0:
            self.first_thesis = {"state": label, "delta": _num(mg["delta"])}
        bad = failed_tests(mg)
        if bad and self.first is None:
            self.first = {"state": label, "position": {n: _num(spec.to_display(v) if n not in
                                                               ("tx", "ty", "tz") else v)
                                                       for n, v in zip(ind, vals, strict=True)},
                          "failed": bad, "hold": mg["hold"],
                          "margins": {t: _num(mg[t]) for t in (*TESTS, *INFO)}}
            if "error" in mg:
                self.first["error"] = mg["error"]


def _certify_segment(spec: SpatialSpec, states: list[dict], steps: list[dict], a: int, b: int, k: int,
                     W: np.ndarray, samples: int) -> dict:
    """The record of segment (a, b) (step ``k``, wrench ``W``), ``samples`` states checked
    on the way (one when a == b)."""
    from planner.spatial.graph import project

    sa, sb = states[a], states[b]
    rates = {n: float(v) for n, v in sa["unit_velocity"].items()}
    phi = _phi(sa.get("phi"))
    tally = _Tally()
    try:
        pa = state_pose(sa, spec)
        ind = tuple(sa["position"])
        pb = state_pose(sb, spec) if b != a else pa
        path = PathFollower(pa.config, pa.x, pb.x, ind, project)
    except (MechanicsError, InputError) as exc:
        return _seg_record(sa, sb, a, b, k, steps, 0, False,
                           {"state": f"{a}", "failed": list(TESTS), "error": str(exc)},
                           tally.worst, tally.worst_angle)
    ss = np.linspace(0.0, 1.0, samples) if b != a else np.array([0.0])
    for s in ss:
        label = f"{a}+{s:.4f}" if b != a else f"{a}"
        vals = path.values(s)
        tally.add(_sample_margins(path, vals, rates, phi, spec, W), label, ind, vals, spec)
    ok = tally.first is None
    rec = _seg_record(sa, sb, a, b, k, steps, tally.n_checked, ok, tally.first, tally.worst,
                      tally.worst_angle)
    # The thesis's own sliding test (delta >= 0) failing between the planner's states
    # is the discrete-state assumption of §3.2.1.5 at work.
    rec["first_thesis_delta_failure"] = tally.first_thesis
    return rec


def _sample_margins(path: PathFollower, vals: np.ndarray, rates: dict, phi: dict, spec: SpatialSpec,
                    W: np.ndarray) -> dict:
    """The tests' margins at the pose the path reaches with its independent parameters at
    ``vals`` (every test failed, with the error, when that pose cannot be solved)."""
    from planner.spatial.graph.states import make_pose

    try:
        x = path.advance(vals)
        if x is None:
            raise MechanicsError("the contact equations have no solution here")
        pose = make_pose(path.cfg, x, path.independent)
        return evaluate_state(pose, rates, phi, spec, W)
    except (MechanicsError, InputError, np.linalg.LinAlgError) as exc:
        return failed_margins(str(exc))


def _seg_record(sa, sb, a, b, k, steps, n, ok, first, worst, worst_angle) -> dict:
    w = steps[k].get("wrench", {})
    return {"configuration": str(sa["configuration"]), "states": [a, b],
            "roles": [sa.get("role"), sb.get("role")], "step": k,
            "wrench": {kk: w.get(kk) for kk in ("alpha", "beta", "mx_over_f", "my_over_f",
                                                  "mz_over_f")},
            "states_checked": n, "certified": ok, "first_failure": first,
            "margins": {**{t: {"min": _num(v), "at": at} for t, (v, at) in worst.items()},
                        "mode_angle": {"max": _num(worst_angle[0]), "at": worst_angle[1]}}}


def _num(v):
    return criteria.yaml_number(v, 6)
