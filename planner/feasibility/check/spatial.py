"""Dense quasi-static certification of a 3-D strategy (``chamferless check`` on spatial reports).

The 3-D planner (:mod:`planner.spatial.states`) checks its wrenches at the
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
previous sample, the first one seeded with the report's angles).  The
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

import numpy as np

from contacts.errors import InputError, MechanicsError
from contacts.spatial.contact_frames import contact_frames
from contacts.spatial.statics import StaticsState, lp_check, thesis_point, wrench_from
from planner.feasibility.check import common
from planner.feasibility.check.common import TESTS

INFO = ("delta", "mode_angle")


def damping_metric(spec) -> np.ndarray:
    """The controller's damping C at the force point, for twists (v, ω) in the peg frame, in
    the spec's length unit (:mod:`contacts.controller`): diag(1, 1, 1, ℓ², ℓ², ℓ²) at the
    compliance centre, a height c above the force point on the peg axis, moved to the force
    point as Tᵀ C T with v_centre = v + ω × (0, 0, c).  Default ℓ = L + max(l, w), c = 0."""
    from contacts.controller import controller_values

    vals = controller_values(spec)
    ell = spec.to_display(vals.get("rotational_damping_length", spec.L + max(spec.l, spec.w)))
    c = spec.to_display(vals.get("compliance_centre", spec.L) - spec.L)
    C = common.damping_metric(3, 3, ell)
    if c == 0.0:
        return C
    T = np.eye(6)
    # ω × (0, 0, c) = (c ω_y, −c ω_x, 0)
    T[0, 4], T[1, 3] = c, -c
    return T.T @ C @ T


def _rate_basis(pose, ind: tuple[str, ...], spec):
    """Per unit rate of each independent parameter (display units per second):
    the hole's twist relative to the peg at the peg origin ``(u0, omega)`` and
    the velocities of the hole points at the contacts (n x 3)."""
    from contacts.spatial.contact_frames import pose_rates
    from contacts.spatial.kinematics import rpy_partials

    sc = spec.scale
    dC = rpy_partials(*pose.x[:3])
    hp = pose.points_hole()
    pts = pose.points_peg()
    T, VEL = [], []
    for a in ind:
        unit = 1.0 if a in ("tx", "ty", "tz") else sc
        xdot = pose_rates(pose, {b: (unit if b == a else 0.0) for b in ind})
        Cdot = sum(d * xdot[i] for i, d in enumerate(dC))
        Wm = Cdot @ pose.C.T
        om = np.array([Wm[2, 1], Wm[0, 2], Wm[1, 0]])
        vel = np.array([Cdot @ q + xdot[3:6] for q in hp]) / sc
        u0 = vel[0] - np.cross(om, pts[0] / sc)
        T.append(np.concatenate([u0, om]))
        VEL.append(vel)
    return np.array(T).T, np.array(VEL)  # 6 x k, k x n x 3


def damped_sliding(pose, rates: dict, spec, wrench: np.ndarray, iterations: int = 200) -> dict:
    """Damped quasi-static Coulomb motion in the configuration's tangent space.

    Unknowns: the rates ``r`` of the independent parameters (the motion stays
    on the contact constraints by construction) and every normal-force
    component (one per constraint; an edge-corner contact has two, along the
    normals of its two edges).  Balance, peg frame, about the peg origin:
    ``W + sum_i (sum_k g_ik n_ik + mu g_i u_i) = C V_peg`` with
    ``V_peg = -T r`` (``T`` the hole's twist per unit rate) and ``g_i = sum_k
    g_ik``.  The friction directions ``u_i`` start at the intended unit
    velocities and are iterated to the directions of the resulting motion
    (a fixed point is the Coulomb sliding mode).  ``wrench`` per unit force,
    moments in display units.
    """

    ind = tuple(rates)
    r_int = np.array([rates[n] for n in ind], float)
    r_int /= np.linalg.norm(r_int)
    frames = contact_frames(pose)
    sc = spec.scale
    pts = np.array([fr.point for fr in frames]) / sc
    cols: list[tuple[int, np.ndarray]] = []
    for i, fr in enumerate(frames):
        for n in (fr.normals if fr.normals is not None else (fr.normal,)):
            cols.append((i, np.asarray(n, float)))
    T, VEL = _rate_basis(pose, ind, spec)
    k, c = len(ind), len(cols)
    if k + c != 6:
        return {"singular": True, "why": f"{c} normal components + {k} rates != 6"}
    Cm = damping_metric(spec)
    vh = np.einsum("j,jnd->nd", r_int, VEL)
    u = vh / np.maximum(np.linalg.norm(vh, axis=1, keepdims=True), 1e-300)
    W = np.asarray(wrench, float)
    converged = False
    x = None
    for _ in range(iterations):
        A = np.zeros((6, c + k))
        for q, (i, n) in enumerate(cols):
            g = n + spec.mu * u[i]
            A[:3, q] = g
            A[3:, q] = np.cross(pts[i], g)
        A[:, c:] = Cm @ T  # W + A_f f + C T r = 0
        if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1e12:
            return {"singular": True, "why": "the balance is singular"}
        x = np.linalg.solve(A, -W)
        r = x[c:]
        vh = np.einsum("j,jnd->nd", r, VEL)
        nv = np.linalg.norm(vh, axis=1, keepdims=True)
        if np.any(nv < 1e-12):
            break
        u_new = vh / nv
        if np.max(np.abs(u_new - u)) < 1e-10:
            converged = True
            u = u_new
            break
        avg = 0.5 * (u + u_new)
        na = np.linalg.norm(avg, axis=1, keepdims=True)
        # a reversed direction averages to ~0: take the new one there
        u = np.where(na > 1e-6, avg / np.maximum(na, 1e-300), u_new)
    f, r = x[:c], x[c:]
    vh = np.einsum("j,jnd->nd", r, VEL)
    totals = [float(sum(f[q] for q, (i, _n) in enumerate(cols) if i == ii))
              for ii in range(len(frames))]
    nr = float(np.linalg.norm(r))
    angle = math.pi if nr == 0 else math.acos(max(-1.0, min(1.0, float(r @ r_int) / nr)))
    return {"singular": False, "forces": f.tolist(), "rates": dict(zip(ind, r.tolist(), strict=True)),
            "speed": float(r @ r_int), "mode_angle": angle, "converged": converged,
            "twist": (-(T @ r)).tolist(), "contact_velocities": vh.tolist(),
            "friction_directions": u.tolist(), "normal_totals": totals}


def lcp_sliding(pose, rates: dict, spec, wrench: np.ndarray, C: np.ndarray | None = None) -> dict:
    """The damped Coulomb mode by complementarity (:func:`contacts.spatial.coulomb.pose_mode`):
    every contact may stick, slide (an edge-corner contact along its peg edge: the edge
    pivoting in the corner) or break toward free.  Returned in the same terms as
    :func:`damped_sliding`: the resulting rates ``r`` of the independent parameters
    (least squares of ``-T r = V``, exact when every contact is kept), the normal-force
    totals, and the largest separation speed."""
    from contacts.spatial.coulomb import pose_mode

    ind = tuple(rates)
    r_int = np.array([rates[n] for n in ind], float)
    r_int /= np.linalg.norm(r_int)
    C = damping_metric(spec) if C is None else C
    mode = pose_mode(pose, np.asarray(wrench, float), C, spec.scale)
    T, _vel = _rate_basis(pose, ind, spec)
    V = mode.twist
    r, *_ = np.linalg.lstsq(-T, V, rcond=None)
    kept = all(c.state != "break" for c in mode.contacts)
    sep = max(c.separation for c in mode.contacts)
    nr = float(np.linalg.norm(r))
    angle = math.pi if nr == 0 else math.acos(max(-1.0, min(1.0, float(r @ r_int) / nr)))
    return {"kept": kept, "separation": sep, "normal_totals": mode.normal_totals,
            "forces": [float(x) for c in mode.contacts for x in c.normal_forces],
            "states": mode.states, "rates": dict(zip(ind, r.tolist(), strict=True)),
            "speed": float(r @ r_int), "mode_angle": angle, "twist": V.tolist(),
            "residual": mode.residual}


def evaluate_state(pose, rates: dict, phi: dict, spec, wrench: np.ndarray,
                   C: np.ndarray | None = None) -> dict:
    """Margins of the three tests (and δ, mode angle) at one pose.

    ``contact`` and ``sliding`` come from the complementarity mode
    (:func:`lcp_sliding`): contact = the smallest normal-force total when every
    contact is kept, else minus the largest separation speed; sliding = ``r · r_int``
    of the resulting rates.  The fixed-point solver :func:`damped_sliding` is run
    beside it and reported (``fixed_point_converged``), not tested."""
    from contacts.spatial.statics import statics_state

    try:
        mode = lcp_sliding(pose, rates, spec, wrench, C)
    except (MechanicsError, ArithmeticError, np.linalg.LinAlgError) as exc:
        return _failed(str(exc))
    if mode["kept"]:
        contact = min(mode["normal_totals"])
    else:
        contact = -max(mode["separation"], 1e-12)
    sliding = mode["speed"]
    angle = mode["mode_angle"]
    try:
        fp = damped_sliding(pose, rates, spec, wrench)
        fp_conv = bool(not fp["singular"] and fp["converged"])
    except MechanicsError:
        fp_conv = False
    corner = {i for i, c in enumerate(pose.config.contacts) if c.kind == "edge-corner"}
    ph = {i: min(max(phi.get(i, math.pi / 4), 0.0), math.pi / 2) for i in corner}
    try:
        st: StaticsState = statics_state(pose, rates, ph)
    except (MechanicsError, InputError) as exc:
        return _failed(str(exc))
    lp = lp_check(st, wrench)
    no_hold = lp.hold_residual_outer if lp.hold == "no" else 0.0
    if lp.hold == "yes":
        no_hold = -lp.hold_residual_inner  # exactly 0: a hold exists; the test fails
    delta = None
    try:
        tp = thesis_point(st, float(_alpha(wrench)), float(_beta(wrench)), wrench[3:])
        if tp["rows"]:
            delta = min(r["delta"] for r in tp["rows"].values())
    except (MechanicsError, InputError):
        delta = None
    return {"contact": float(contact), "no_hold": float(no_hold), "sliding": float(sliding),
            "delta": delta, "mode_angle": angle, "hold": lp.hold,
            "contact_states": mode["states"], "fixed_point_converged": fp_conv}


def _alpha(w) -> float:
    return math.atan2(math.hypot(w[0], w[1]), -w[2])


def _beta(w) -> float:
    return math.atan2(w[1], w[0]) if math.hypot(w[0], w[1]) > 0 else 0.0


def _failed(msg: str) -> dict:
    return {"contact": -math.inf, "no_hold": -math.inf, "sliding": -math.inf,
            "delta": None, "mode_angle": None, "hold": None, "error": msg}


def failed_tests(m: dict) -> list[str]:
    return common.failed_tests(m["contact"], m["hold"] != "no", m["sliding"])


def _independent_si(pos: dict, spec) -> dict[str, float]:
    return {k: float(v) if k in ("tx", "ty", "tz") else float(v) * spec.scale
            for k, v in pos.items()}


def _phi(raw: dict) -> dict[int, float]:
    return {int(k.removeprefix("contact")) - 1: float(v) for k, v in (raw or {}).items()}


def state_pose(st: dict, spec, x_guess=None):
    """The pose of a report state: its independent parameters held, the rest solved."""
    from planner.spatial.graph import model, parse_id, project
    from planner.spatial.states import make_pose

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


def certify_spatial(spec, data: dict, samples: int = 100, progress=None) -> dict:
    """Dense certification of a 3-D report's strategy (``data`` = report.yaml);
    ``progress(done, total)`` is called after each segment."""
    states = data.get("chosen_path", {}).get("states") or []
    steps = data.get("strategy", {}).get("steps") or []
    if not states:
        raise InputError("chosen_path.states", [], "the report lists no states to follow")
    if not steps:
        raise InputError("strategy.steps", [], "the report has no wrench to check")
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
    seg_out = []
    all_ok = True
    pairs = segment_pairs(states)
    for done, (a, b) in enumerate(pairs):
        if progress is not None:
            progress(done, len(pairs))
        sa, sb = states[a], states[b]
        k = step_of(steps, a)
        W = wrenches[k]
        rates = {n: float(v) for n, v in sa["unit_velocity"].items()}
        phi = _phi(sa.get("phi"))
        worst = {t: (math.inf, None) for t in (*TESTS, "delta")}
        worst_angle = (0.0, None)
        first = None
        first_thesis = None
        n_checked = 0
        try:
            pa = state_pose(sa, spec)
            ind = tuple(sa["position"])
            pb = state_pose(sb, spec) if b != a else pa
            names = pa.config.unknowns
            va = np.array([pa.x[names.index(n)] for n in ind])
            vb = np.array([pb.x[names.index(n)] for n in ind]) if b != a else va
        except (MechanicsError, InputError) as exc:
            seg_out.append(_seg_record(sa, sb, a, b, k, steps, 0, False,
                                       {"state": f"{a}", "failed": list(TESTS),
                                        "error": str(exc)}, worst, worst_angle))
            all_ok = False
            continue
        ss = np.linspace(0.0, 1.0, samples) if b != a else np.array([0.0])
        x_prev = pa.x
        for s in ss:
            label = f"{a}+{s:.4f}" if b != a else f"{a}"
            vals = (1 - s) * va + s * vb
            try:
                from planner.spatial.graph import project
                from planner.spatial.states import make_pose

                fixed = {names.index(n): float(v) for n, v in zip(ind, vals, strict=True)}
                x = project(pa.config, x_prev, fixed)
                if x is None:
                    raise MechanicsError("the contact equations have no solution here")
                pose = make_pose(pa.config, x, ind)
                x_prev = x
                mg = evaluate_state(pose, rates, phi, spec, W)
            except (MechanicsError, InputError, np.linalg.LinAlgError) as exc:
                mg = _failed(str(exc))
            n_checked += 1
            for t in (*TESTS, "delta"):
                v = mg[t]
                if v is not None and v < worst[t][0]:
                    worst[t] = (v, label)
            if mg["mode_angle"] is not None and mg["mode_angle"] > worst_angle[0]:
                worst_angle = (mg["mode_angle"], label)
            if first_thesis is None and mg["delta"] is not None and mg["delta"] < 0:
                first_thesis = {"state": label, "delta": _num(mg["delta"])}
            bad = failed_tests(mg)
            if bad and first is None:
                first = {"state": label, "position": {n: _num(spec.to_display(v) if n not in
                                                              ("tx", "ty", "tz") else v)
                                                      for n, v in zip(ind, vals, strict=True)},
                         "failed": bad, "hold": mg["hold"],
                         "margins": {t: _num(mg[t]) for t in (*TESTS, *INFO)}}
                if "error" in mg:
                    first["error"] = mg["error"]
        ok = first is None
        all_ok &= ok
        rec = _seg_record(sa, sb, a, b, k, steps, n_checked, ok, first, worst, worst_angle)
        # The thesis's own sliding test (delta >= 0) failing between the planner's states
        # is the discrete-state assumption of §3.2.1.5 at work.
        rec["first_thesis_delta_failure"] = first_thesis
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
    return common.yaml_number(v, 6)
