"""Dense quasi-static certification of a planar strategy (``chamferless check``).

Thesis §3.2.1.5 evaluates the regions at discrete states only, and its δ test
(eq. 2.13) is necessary for sliding but not sufficient.  Here every wrench of
a strategy is re-evaluated at states sampled densely along each segment of
the chosen path, with three tests per state:

``contact``  every normal force is at least 0 (contacts are kept);
``no_hold``  the friction-cone LP (:func:`contacts.planar.statics.static_hold`)
             finds no holding forces: the peg cannot stick;
``sliding``  the intended sliding mode is consistent: with every friction
             force on its cone edge, opposite the intended sliding velocity,
             the damped quasi-static balance ``W + sum f_i (n_i + mu t_i) =
             C V`` (V the peg's velocity twist at the force point, in the peg
             frame; every contact's normal velocity zero) has a solution with
             the peg moving in the intended sense at every contact
             (``-v_i . t_i > 0``), and, for one-point states, turning the
             intended way.  ``C = diag(1, 1, l^2)`` per unit force, with
             ``l = L + d`` the same metric the MuJoCo model damps with, so the
             test and the simulation describe the same motion.  The thesis's
             δ replaces ``C V`` by a common extra friction; the ``delta``
             margin is reported beside it for comparison.

Margins are per unit applied force (F = 1): ``contact`` the smallest normal
force, ``no_hold`` minus the LP's best cone slack (> 0: no hold), ``sliding``
the smallest intended sliding speed ``-v_i . t_i`` (metres per unit damping),
``delta`` the thesis's δ.  A test fails where its margin is < 0 (``contact``,
``no_hold``) or <= 0 (``sliding``).

Following the path: configurations 3 and 5 are 1-DOF, the strategy's unit
velocity moves the peg along a curve parametrised by the tilt, which is
integrated from state to state (closed form: eqs 2.4, 2.6); one-point
configurations (2 DOF) are sampled on a tilt x parameter grid.  Frames and
signs as in :mod:`contacts.planar`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from contacts.errors import InputError, MechanicsError
from contacts.planar.model import CONFIGS, PlanarState, corner_crossing_tilt, planar_state, tilt_range
from contacts.planar.statics import state_constraints, static_hold
from contacts.spec import PlanarSpec
from planner.feasibility.check import criteria
from planner.feasibility.check.criteria import TESTS


def _cross(p, v) -> float:
    return float(p[0] * v[1] - p[1] * v[0])


def damping_metric(spec: PlanarSpec) -> np.ndarray:
    """(vx, vy, omega) metric in SI units: rotational damping length L + d."""
    return criteria.damping_metric(2, 1, spec.L + spec.d)


def damped_sliding(state: PlanarState, spec: PlanarSpec, alpha: float, m: float,
                   sense: int = 1) -> dict:
    """Exact damped quasi-static motion with friction directions ``sense * tangent``.

    Unknowns: normal forces f_i and the twist V = (vx, vy, omega) (peg frame,
    at the force point).  Equations: force and moment balance (3) and zero
    normal velocity at each contact (k).  ``slides`` is True when every f_i >= 0
    and every contact slides against its friction (-v_i . t_i > 0), and a
    one-point state turns the intended way.
    """
    cts = state.contacts
    k = len(cts)
    C = damping_metric(spec)
    mu = spec.mu
    A = np.zeros((3 + k, k + 3))
    rhs = np.zeros(3 + k)
    W = np.array([math.sin(alpha), -math.cos(alpha), m])
    for i, c in enumerate(cts):
        w = c.normal + mu * sense * c.tangent
        A[:3, i] = [w[0], w[1], _cross(c.point, w)]
    A[:3, k:] = -C
    rhs[:3] = -W

    def point_velocity_rows(p):
        # v = v0 + omega x p = (vx - omega py, vy + omega px)
        return np.array([[1.0, 0.0, -p[1]], [0.0, 1.0, p[0]]])

    for i, c in enumerate(cts):
        A[3 + i, k:] = c.normal @ point_velocity_rows(c.point)
    try:
        x = np.linalg.solve(A, rhs)
    except np.linalg.LinAlgError:
        return {"slides": False, "singular": True, "forces": [], "speeds": [], "twist": None}
    f, V = x[:k], x[k:]
    speeds = [float(-(sense * c.tangent) @ (point_velocity_rows(c.point) @ V)) for c in cts]
    ok = bool(np.all(f >= 0) and min(speeds) > 0)
    turn = None
    if k == 1 and state.rotation:
        turn = float(state.rotation * V[2])
        ok = ok and turn > 0
    return {"slides": ok, "forces": f.tolist(), "speeds": speeds, "twist": V.tolist(),
            "turn": turn, "singular": False}


def evaluate_state(state: PlanarState, spec: PlanarSpec, alpha: float, m: float) -> dict:
    """Margins of the three tests (and the thesis's δ) at one state."""
    mode = damped_sliding(state, spec, alpha, m, +1)
    hold = static_hold(state.contacts, spec.mu, alpha, m)
    slack = hold["slack"]
    no_hold = math.inf if slack is None else -slack
    if mode.get("singular"):
        contact, sliding = -math.inf, -math.inf
    else:
        contact = min(mode["forces"])
        sliding = min(mode["speeds"])
        if mode["turn"] is not None:
            sliding = min(sliding, mode["turn"])
    delta = None
    for c in state_constraints(state, spec.mu):
        if c.kind == "sliding":
            delta = float(c.value(alpha, m) * c.scale)
    return {"contact": float(contact), "no_hold": float(no_hold), "sliding": float(sliding),
            "delta": delta}


def failed_tests(margins: dict) -> list[str]:
    return criteria.failed_tests(margins["contact"], margins["no_hold"] < 0, margins["sliding"])


@dataclass(frozen=True)
class Segment:
    label: str  # configuration
    tilt_from: float
    tilt_to: float
    step: int  # strategy step index whose wrench applies


def path_segments(configs: list[str], spec: PlanarSpec, t0: float, t_goal: float) -> list[Segment]:
    tc = corner_crossing_tilt(spec)
    out = []
    for label in configs:
        if label == "inserted":
            continue
        base = CONFIGS[label].base
        if base == "3":
            out.append(Segment(label, t0, tc, 0))
        elif base in ("5", "6"):
            out.append(Segment(label, tc, t_goal, 0))
        else:
            out.append(Segment(label, t0, tc, 0))
    return out


def segment_states(seg: Segment, spec: PlanarSpec, n: int, extra_tilts=()) -> list[PlanarState]:
    lo, hi = tilt_range(seg.label, spec)
    tilts = set(np.linspace(seg.tilt_from, seg.tilt_to, n).tolist()) | set(extra_tilts)
    tilts = sorted((t for t in tilts if lo <= t <= hi and t > 0), reverse=seg.tilt_from > seg.tilt_to)
    if CONFIGS[seg.label].dof == 1:
        return [planar_state(seg.label, t, spec) for t in tilts]
    base = CONFIGS[seg.label].base
    if base == "4":
        params = np.linspace(0.02, 0.98, 9) * spec.d
    elif base == "2":
        params = np.linspace(0.05, 0.95, 9) * (spec.L + spec.d)
    elif base == "6":
        params = np.linspace(0.1, 2.0, 9) * spec.d
    else:
        params = [None]
    return [planar_state(seg.label, t, spec, p) for t in tilts[:: max(1, len(tilts) // 40)]
            for p in params]


def certify_planar(spec: PlanarSpec, configs: list[str], wrenches: list[tuple[float, float]],
                   t0: float, t_goal: float, samples: int = 400, planner_tilts=None) -> dict:
    """Dense certification of a planar strategy (wrench per step, SI units)."""
    if not wrenches:
        raise InputError("strategy.steps", [], "the report has no wrench to check")
    segs = path_segments(configs, spec, t0, t_goal)
    planner_tilts = planner_tilts or {}
    seg_out = []
    all_ok = True
    for seg in segs:
        alpha, m = wrenches[min(seg.step, len(wrenches) - 1)]
        states = segment_states(seg, spec, samples, planner_tilts.get(seg.label, ()))
        worst = {t: (math.inf, None) for t in (*TESTS, "delta")}
        first = None
        for st in states:
            try:
                mg = evaluate_state(st, spec, alpha, m)
            except MechanicsError as exc:
                mg = {"contact": -math.inf, "no_hold": -math.inf, "sliding": -math.inf,
                      "delta": None, "error": str(exc)}
            for t in (*TESTS, "delta"):
                v = mg[t]
                if v is not None and v < worst[t][0]:
                    worst[t] = (v, st)
            bad = failed_tests(mg)
            if bad and first is None:
                first = {"state": _state_name(st), "tilt": st.tilt, "parameter": st.parameter,
                         "failed": bad, "margins": _round(mg)}
        ok = first is None
        all_ok &= ok
        seg_out.append({
            "configuration": seg.label, "tilt_from": seg.tilt_from, "tilt_to": seg.tilt_to,
            "wrench": {"alpha": alpha, "m_over_f": spec.to_display(m)},
            "states_checked": len(states), "certified": ok, "first_failure": first,
            "margins": {t: {"min": _num(v), "at": _state_name(s) if s is not None else None}
                        for t, (v, s) in worst.items()},
        })
    return {"verdict": "certified" if all_ok else "not certified", "segments": seg_out}


def _state_name(st: PlanarState) -> str:
    return f"{st.label}@{st.tilt:.6g}" + ("" if st.parameter is None else f",{st.parameter:.6g}")


_num = criteria.yaml_number


def _round(d: dict) -> dict:
    return {k: _num(v) if isinstance(v, float) else v for k, v in d.items()}
