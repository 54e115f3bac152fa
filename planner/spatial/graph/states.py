"""Discrete states along a 3-D path, their unit velocities and velocity error cones.

A *state* (thesis §3.2.3, §3.5.1) is a pose of a configuration plus the unit
velocity of the hole relative to the peg: ``DOF`` position parameters and
``DOF - 1`` unit-velocity parameters (3.33).  The planner picks them:

* every transition state (the event pose at which the path enters and leaves
  each configuration) is a state;
* between them, states are added by bisection in contact-parameter space
  wherever neighbouring states' regions differ by more than ``tol_change``
  (fraction of the (alpha, beta) grid whose contact-keeping verdict changes),
  up to ``max_depth`` bisections -- "states where the regions change fast";
* the goal configuration gets its entry state and one state ``goal_depth``
  deeper.

Position parameters are ``DOF`` contact parameters chosen as independent
(the thesis's ``a', b, c'`` for Case 1).  The unit velocity comes from the
linearized velocity error cone (3.76-3.81) of the transition that ends the
configuration: the rates of the independent parameters with the event
parameter's rate normalised to -1 (towards its bound) or +1, the others
bounded so that, from anywhere in the uncertainty box ``+-eps`` of every
position parameter, no other contact parameter leaves its element before the
event one does.  Dependent parameters enter through the exact rate matrix of
the contact equations (:func:`contacts.spatial.contact_frames.pose_rates`).  The
cone is a polytope in the ``DOF - 1`` free rates (two linear inequalities per
bound, one for each end of the travel interval ``dt in [d - eps, d + eps]``);
its bounds come from linear programs, and the state's velocity is its
Chebyshev centre (the rate farthest from every bound).  An empty cone rejects
the transition.  Uncertainty is propagated to the event: each parameter's
half-width grows by ``|rate| eps`` (Fig. 3.32).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linprog

from contacts.errors import InputError, MechanicsError
from contacts.spatial.contact_frames import pose_rates
from contacts.spatial.kinematics import Configuration3D, Pose, check_validity
from planner.spatial.graph import Transition, model, param_index, project

# |rate - chord rate| bound that keeps the cone's LPs bounded (rates per unit event rate;
# an angle's rate is per unit length, so its bound is RATE_BOX / L)
RATE_BOX = 20.0
# an independent parameter within this fraction of the clearance of an element end at the
# entry pose was put there by the previous event: no start uncertainty (Fig. 3.32)
EVENT_FIXED = 0.1


@dataclass
class State:
    config_id: str
    contacts: tuple
    pose: Pose
    independent: tuple[str, ...]
    rates: dict[str, float]
    role: str  # "entry" | "event" | "intermediate" | "goal"
    phi: dict = field(default_factory=dict)
    cone: dict | None = None

    @property
    def dof(self) -> int:
        return self.pose.config.dof


def state_key(s: State) -> tuple:
    """Identity of a state for caching its region/sensitivity (candidate paths share their
    first states): configuration, pose and rates."""
    return (s.config_id, tuple(np.round(s.pose.x, 13)),
            tuple(sorted((k, round(v, 13)) for k, v in s.rates.items())))


def make_pose(cfg: Configuration3D, x: np.ndarray, independent=()) -> Pose:
    return Pose(cfg, np.array(x, float), tuple(independent),
                float(np.linalg.norm(cfg.residual(x))))


def choose_independent(cfg: Configuration3D, x: np.ndarray, must: str | None = None
                       ) -> tuple[str, ...]:
    """``DOF`` contact parameters that can be prescribed independently at ``x``.

    Hole-edge parameters first (the thesis's primed ones), then peg
    parameters, then roll-pitch-yaw angles; ``must`` (an event parameter) is
    always included.
    """
    names = cfg.unknowns
    cands = [names[k] for *_, k in param_index(cfg)]
    cands.sort(key=lambda n: (0 if n == must else 1, 0 if "p" in n else 1, n))
    cands += ["tx", "ty", "tz"]  # when the contact parameters alone cannot fix the pose
    J = cfg.jacobian(x)
    for combo in itertools.combinations(cands, cfg.dof):
        if must is not None and must not in combo:
            continue
        free = [i for i, n in enumerate(names) if n not in combo]
        if np.linalg.cond(J[:, free]) < 1e10:
            return tuple(combo)
    raise MechanicsError(f"no {cfg.dof} contact parameters of "
                         f"{'/'.join(c.peg.name + ':' + c.hole.name for c in cfg.contacts)} "
                         "are independent here")


def rate_jacobian(pose: Pose, independent: tuple[str, ...]) -> np.ndarray:
    """``d x / d(independent rates)``: columns are the pose rates for unit rates."""
    cols = []
    for a in independent:
        cols.append(pose_rates(pose, {b: (1.0 if b == a else 0.0) for b in independent}))
    return np.column_stack(cols)


def _start_box(cfg: Configuration3D, x: np.ndarray, ind: tuple[str, ...], eps: float
               ) -> tuple[dict[int, tuple[float, float]], dict[str, float]]:
    """Element ends per contact parameter (by unknown index), start-box half-width per independent."""
    names = cfg.unknowns
    # Half-widths of the start box (Fig. 3.32): eps on each independent parameter, except
    # one that the event ending the previous configuration put at an element end (the
    # entry pose is the graph's interior step past it): the peg is there by construction,
    # as state B of Fig. 3.32 lies in the plane c' = 0 of the event that made it.
    fix_tol = EVENT_FIXED * cfg.spec.clearance
    ends: dict[int, tuple[float, float]] = {}
    for i, sd, jj, kk in param_index(cfg):
        el = cfg.contacts[i].peg if sd == "peg" else cfg.contacts[i].hole
        ends[kk] = (el.lower[jj], el.upper[jj])
    hw = {}
    for n in ind:
        kk = names.index(n)
        lo_, hi_ = ends.get(kk, (-math.inf, math.inf))
        hw[n] = 0.0 if min(abs(x[kk] - lo_), abs(hi_ - x[kk])) < fix_tol else eps
    return ends, hw


def _bound_rows(cfg: Configuration3D, x: np.ndarray, k: int, ind: tuple[str, ...], free: list[str],
                G: np.ndarray, hw: dict[str, float], dts: tuple[float, float], xe: np.ndarray,
                z0: np.ndarray, d: float) -> tuple[list, list, list[str]]:
    """The cone's rows A_ub z <= b_ub (with labels): the other parameters stay on their elements."""
    names = cfg.unknowns
    f_cols = [ind.index(n) for n in free]
    A_ub, b_ub, labels = [], [], []
    for i, side, j, kk in param_index(cfg):
        if kk == k:
            continue
        c = cfg.contacts[i]
        el = c.peg if side == "peg" else c.hole
        lo, hi = el.lower[j], el.upper[j]
        g = G[kk]  # d q / d ind-rate (= d q / d independent position, linearized)
        # Where q can end at the event, for a start anywhere in the +-eps box of the
        # independent parameters and the free rates z (3.79):
        #   q1 = q0 + sum_{i != event} g_i delta_i + g_event sense d + (g_free . z) dt,
        # dt the travel: the event parameter's own offset only changes dt (it ends at the
        # bound whatever its start), so it enters through dt, not through the box.
        spread = float(sum(hw[ind[c_]] * abs(g[c_]) for c_ in f_cols))
        gf = np.array([g[c_] for c_ in f_cols])
        # Linearized about the exact nominal path (the graph's event pose xe, reached with
        # the chord rates z0): q1 = qe + sum g_i delta_i + g_free . (z dt - z0 d).  Where
        # the rates are constant this is 3.79 (qe = q0 + (g_event sense + g_free . z0) d);
        # on a curved path (Case 3, the vertex entering the corner) 3.79's extrapolation of
        # the entry rates over the whole move leaves the element even at eps = 0, which the
        # exact mechanics contradicts.
        base = float(xe[kk] - x[kk]) - float(gf @ z0) * d
        # The box is clipped by the configuration's own extent (Fig. 3.32): a start
        # outside an element is not in this configuration at all.
        eq_lo = min(spread, x[kk] - lo) if math.isfinite(lo) else spread
        eq_hi = min(spread, hi - x[kk]) if math.isfinite(hi) else spread
        for dt in dts:
            # q1 within [lo, hi] for every start in the box and both ends of the travel
            if math.isfinite(lo):
                A_ub.append(-gf * dt)
                b_ub.append(x[kk] - eq_lo - lo + base)
                labels.append(f"{c.peg.name}/{c.hole.name}:{names[kk]} >= "
                              f"{cfg.spec.to_display(lo):.4g}")
            if math.isfinite(hi):
                A_ub.append(gf * dt)
                b_ub.append(hi - x[kk] - eq_hi - base)
                labels.append(f"{c.peg.name}/{c.hole.name}:{names[kk]} <= "
                              f"{cfg.spec.to_display(hi):.4g}")
    return A_ub, b_ub, labels


def _rate_lp(cfg: Configuration3D, free: list[str], A_ub: list, b_ub: list, labels: list[str],
             z0: np.ndarray, ev: str, sense: float, rate_bounds: bool) -> dict:
    """The cone's LPs: ``bounds``, ``center`` (Chebyshev), ``empty``, ``reason``, ``chebyshev_radius``."""
    nf = len(free)
    A = np.array(A_ub).reshape(-1, nf)
    b = np.array(b_ub)
    # Work in u = z sc (sc = L for an angle's rate: every u per unit event rate is
    # dimensionless), inside the box |u - u0| <= RATE_BOX about the chord rates u0;
    # the box's faces bound the Chebyshev radius too (else it is unbounded where no
    # element bound constrains a rate).
    sc = np.array([cfg.spec.L if n in ("tx", "ty", "tz") else 1.0 for n in free])
    Au = A / sc
    u0 = z0 * sc
    box = [(float(v) - RATE_BOX, float(v) + RATE_BOX) for v in u0]
    Ab = np.r_[Au, np.eye(nf), -np.eye(nf)]
    bb = np.r_[b, u0 + RATE_BOX, RATE_BOX - u0]
    norms = np.linalg.norm(Ab, axis=1)
    # Chebyshev centre: max r s.t. A u + |A_i| r <= b
    res = linprog(np.r_[np.zeros(nf), -1.0], A_ub=np.c_[Ab, norms], b_ub=bb,
                  bounds=[(None, None)] * nf + [(0, None)], method="highs")
    if res.status != 0:
        worst = int(np.argmin(b - A @ z0))
        return dict(bounds={n: None for n in free}, center=None, empty=True,
                    reason=f"no rate satisfies every bound; tightest: {labels[worst]}")
    z = res.x[:nf] / sc
    bounds = {}
    for m, n in enumerate(free if rate_bounds else ()):
        lo_hi = []
        for s in (1.0, -1.0):
            cvec = np.zeros(nf)
            cvec[m] = s
            r2 = linprog(cvec, A_ub=Au, b_ub=b, bounds=box, method="highs")
            lo_hi.append(s * r2.fun / sc[m] if r2.status == 0 else None)
        bounds[n] = lo_hi
    center = {ev: sense}
    center.update({n: float(z[m]) for m, n in enumerate(free)})
    return dict(bounds=bounds, center=center, empty=False, reason=None,
                chebyshev_radius=float(res.x[-1]))


def error_cone(cfg: Configuration3D, x: np.ndarray, event: Transition, eps: float,
               rate_bounds: bool = True) -> dict:
    """Linearized velocity error cone (3.76-3.81) for reaching ``event`` first.

    Returns a dict with ``independent`` names, ``event_parameter``, ``sense``,
    ``distance`` (metres), ``bounds`` per free rate (or None), ``center``
    (rates of all independent parameters, event one = sense), ``empty`` and
    ``reason``, and ``propagated`` half-widths (metres) at the event.
    ``rate_bounds=False`` skips the per-rate bound LPs (the search only needs emptiness).
    """
    names = cfg.unknowns
    k, bound, _ = event.bound
    ev = names[k]
    ind = choose_independent(cfg, x, must=ev)
    pose = make_pose(cfg, x, ind)
    G = rate_jacobian(pose, ind)  # unknowns x dof
    d = abs(x[k] - bound)
    sense = -1.0 if bound < x[k] else 1.0
    free = [n for n in ind if n != ev]
    # Travel to the event (3.78: dt = c'_0 for the unit event rate): d from the nominal
    # start, d -+ eps from a start offset along the event parameter (clipped: a start past
    # the bound is not before the event, one past the element's other end is not in it).
    ends, hw = _start_box(cfg, x, ind, eps)
    other = ends[k][1] if sense < 0 else ends[k][0]
    room = abs(other - x[k]) if math.isfinite(other) else hw[ev]
    dts = (max(d - hw[ev], 0.0), d + min(hw[ev], room))
    xe = event.event_x
    z0 = np.array([(xe[names.index(n)] - x[names.index(n)]) / d if d > 0 else 0.0
                   for n in free])
    A_ub, b_ub, labels = _bound_rows(cfg, x, k, ind, free, G, hw, dts, xe, z0, d)
    nf = len(free)
    out = {"independent": list(ind), "event_parameter": ev, "sense": sense, "distance": d,
           "eps": eps, "free": free, "halfwidths": hw}
    if nf == 0:
        viol = [lab for b, lab in zip(b_ub, labels, strict=True) if b < -1e-12 * cfg.spec.l]
        out.update(bounds={}, center={ev: sense}, empty=bool(viol),
                   reason=("; ".join(viol[:3]) if viol else None))
    else:
        out.update(_rate_lp(cfg, free, A_ub, b_ub, labels, z0, ev, sense, rate_bounds))
    if not out["empty"]:
        rvec = np.array([out["center"][n] for n in ind])
        qdot = G @ rvec
        out["propagated"] = {
            f"{cfg.contacts[i].peg.name}/{cfg.contacts[i].hole.name}:{names[kk]}":
                float(eps + abs(qdot[kk]) * eps)
            for i, _s, _j, kk in param_index(cfg) if kk != k}
    return out


def cone_verdict(t: Transition, x_entry: np.ndarray, spec, eps: float) -> dict | None:
    """Emptiness of a bound event's linearized cone for the search (None: no cone --
    not a bound event, or not linearizable at the entry pose)."""
    if t.bound is None:
        return None
    try:
        c = error_cone(model(t.source, spec), x_entry, t, eps, rate_bounds=False)
    except MechanicsError:
        return None
    return {"empty": bool(c["empty"]), "reason": c.get("reason"),
            "event_parameter": c["event_parameter"]}


def max_eps(path, spec, hi: float | None = None, iters: int = 10) -> float:
    """Largest uncertainty (metres) for which every bound event's cone on ``path`` is
    non-empty (bisection; cones are monotone in eps: the box and the travel interval
    grow with it).  0 if some cone is empty already at eps = 0."""
    hi = 0.5 * max(spec.l, spec.w) if hi is None else hi
    x = path.start_x
    entries = []
    for t in path.transitions:
        entries.append((t, x))
        x = t.target_x

    def ok(eps):
        return all(not (v := cone_verdict(t, xe, spec, eps)) or not v["empty"]
                   for t, xe in entries)

    if not ok(0.0):
        return 0.0
    if ok(hi):
        return hi
    lo = 0.0
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def _rates_toward(cfg, x_from, x_to, ind) -> dict[str, float] | None:
    names = cfg.unknowns
    dv = {n: float(x_to[names.index(n)] - x_from[names.index(n)]) for n in ind}
    m = max(abs(v) for v in dv.values())
    if m < 1e-12 * cfg.spec.l:
        return None
    return {n: v / m for n, v in dv.items()}


def _fit(state: State, ref: State | None) -> State:
    """Make the state's rates prescribable at its own pose (re-choosing the independent
    parameters there and carrying over the reference state's pose rates)."""
    try:
        pose_rates(state.pose, state.rates)
        return state
    except (MechanicsError, InputError):
        pass
    cfg, x = state.pose.config, state.pose.x
    src = ref if ref is not None else state
    try:
        xdot = pose_rates(src.pose, src.rates)
    except (MechanicsError, InputError):
        xdot = np.ones(len(x))
    for must in (None,):
        ind = choose_independent(cfg, x, must=must)
        names = cfg.unknowns
        rates = {n: float(xdot[names.index(n)]) for n in ind}
        m = max(abs(v) for v in rates.values())
        if m == 0:
            rates = {n: (1.0 if i == 0 else 0.0) for i, n in enumerate(ind)}
        else:
            rates = {n: v / m for n, v in rates.items()}
        state.independent, state.rates = ind, rates
        state.pose = make_pose(cfg, x, ind)
    return state


def goal_rates(cfg: Configuration3D, x: np.ndarray) -> tuple[tuple[str, ...], dict[str, float]]:
    """Sliding deeper: the depth of a vertex on a face (e') or a side edge's contact
    height (b) increases at unit rate, the other independent parameters held."""
    names = cfg.unknowns
    depth = []
    for i, side, j, k in param_index(cfg):
        c = cfg.contacts[i]
        if side == "hole" and c.hole.kind == "face" and j == 1:
            depth.append(names[k])
        elif side == "peg" and c.peg.name.startswith("SE"):
            depth.append(names[k])
    for d in depth:
        try:
            ind = choose_independent(cfg, x, must=d)
        except MechanicsError:
            continue
        return ind, {n: (1.0 if n == d else 0.0) for n in ind}
    raise MechanicsError("the goal configuration has no depth parameter to slide along")


def states_for_path(path, spec, eps: float, goal_depth: float) -> tuple[list[State], list[dict]]:
    """Transition and goal states of a candidate path, with velocities from the cones.

    Returns the states and one cone record per transition (in path order).
    """
    states: list[State] = []
    cones: list[dict] = []
    x_entry = path.start_x
    for idx, t in enumerate(path.transitions):
        cfg = model(t.source, spec)
        cid = path.configurations[idx]
        cone = None
        if t.bound is not None:
            try:
                cone = error_cone(cfg, x_entry, t, eps)
            except MechanicsError as exc:
                cone = {"event_parameter": None, "empty": False, "reason": None,
                        "note": f"not linearizable here ({exc}); the velocity points "
                                "straight at the event pose"}
        if cone is None:
            cone = {"event_parameter": None, "empty": False, "reason": None,
                    "note": f"{t.kind}: no contact parameter reaches a bound; the velocity "
                            "points straight at the event pose (not a linearized cone)"}
        cone["transition"] = f"{cid} -> {path.configurations[idx + 1]}"
        cones.append(cone)
        if cone.get("center"):
            ind = tuple(cone["independent"])
            rates = cone["center"]
        else:
            ind = choose_independent(cfg, x_entry)
            rates = _rates_toward(cfg, x_entry, t.event_x, ind)
            if rates is None:  # zero-length move (corner left, contact broken)
                rates = {n: (1.0 if i == 0 else 0.0) for i, n in enumerate(ind)}
        first = _fit(State(cid, t.source, make_pose(cfg, x_entry, ind), ind, dict(rates),
                           "entry" if idx else "start", cone=cone), None)
        states.append(first)
        if t.move > 1e-9 * spec.l:
            states.append(_fit(State(cid, t.source, make_pose(cfg, t.event_x, ind), ind,
                                     dict(rates), "event"), first))
        x_entry = t.target_x
    # goal configuration
    last = path.contacts[-1]
    cfg = model(last, spec)
    ind, rates = goal_rates(cfg, x_entry)
    states.append(State(path.configurations[-1], last, make_pose(cfg, x_entry, ind), ind, rates,
                        "goal"))
    names = cfg.unknowns
    deeper = dict(zip(ind, [x_entry[names.index(n)] for n in ind], strict=True))
    d = next(n for n, r in rates.items() if r)
    deeper[d] += goal_depth
    y = project(cfg, x_entry, {names.index(n): v for n, v in deeper.items()})
    if y is not None:
        from contacts.spatial.kinematics import check_validity

        if not check_validity(cfg, y):
            states.append(State(path.configurations[-1], last, make_pose(cfg, y, ind), ind,
                                rates, "goal"))
    return states, cones


def bisect(a: State, b: State) -> State | None:
    """The state halfway (in contact parameters) between two states of one configuration."""
    if a.config_id != b.config_id:
        return None
    cfg = a.pose.config
    names = cfg.unknowns
    mid = {names.index(n): 0.5 * (a.pose.x[names.index(n)] + b.pose.x[names.index(n)])
           for n in a.independent}
    y = project(cfg, 0.5 * (a.pose.x + b.pose.x), mid)
    if y is None or check_validity(cfg, y):
        return None
    return State(a.config_id, a.contacts, make_pose(cfg, y, a.independent), a.independent,
                 a.rates, "intermediate", cone=None)


# Adaptive states (issue 4 item 4): between two states of one configuration a state is
# added halfway (in the independent contact parameters) while their (alpha, beta)
# contact-keeping masks differ on more than TOL_CHANGE of the grid, at most MAX_BISECT
# levels deep (so at most 2**MAX_BISECT - 1 states between two transition states).
TOL_CHANGE = 0.10
MAX_BISECT = 2


def region_change(ra, rb) -> float:
    """Fraction of the (alpha, beta) grid whose contact-keeping verdict differs."""
    return float(np.mean(ra.mask != rb.mask))


def refine_states(states: list[State], regions: list, region_fn, tol: float = TOL_CHANGE,
                  max_depth: int = MAX_BISECT) -> tuple[list[State], list]:
    """Insert bisection states where neighbouring regions change fast.

    ``region_fn(state)`` computes a state's region (``.mask`` on the grid).  Only
    neighbours of the same configuration are bisected (across a transition the
    region changes by construction).  Returns the new states and regions, in path order.
    """
    out_s, out_r = [states[0]], [regions[0]]
    for a, b, rb in zip(states, states[1:], regions[1:], strict=False):
        ra = out_r[-1]
        out_s_mid, out_r_mid = _refine_pair(a, ra, b, rb, region_fn, tol, max_depth)
        out_s += out_s_mid + [b]
        out_r += out_r_mid + [rb]
    return out_s, out_r


def _refine_pair(a, ra, b, rb, region_fn, tol, depth):
    if depth <= 0 or a.config_id != b.config_id or region_change(ra, rb) <= tol:
        return [], []
    m = bisect(a, b)
    if m is None:
        return [], []
    try:
        m = _fit(m, a)
        rm = region_fn(m)
    except (MechanicsError, InputError):
        return [], []
    left_s, left_r = _refine_pair(a, ra, m, rm, region_fn, tol, depth - 1)
    right_s, right_r = _refine_pair(m, rm, b, rb, region_fn, tol, depth - 1)
    return left_s + [m] + right_s, left_r + [rm] + right_r


def validate_eps(eps: float) -> float:
    if not eps >= 0:
        raise InputError("uncertainty", eps, "must be >= 0")
    return eps


__all__ = ["State", "state_key", "states_for_path", "error_cone", "cone_verdict", "max_eps",
           "choose_independent", "goal_rates", "bisect", "refine_states", "region_change",
           "TOL_CHANGE", "MAX_BISECT", "make_pose", "rate_jacobian"]
