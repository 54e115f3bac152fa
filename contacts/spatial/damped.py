"""The damped Coulomb mode of a 3-D peg at a configuration pose, and the three tests of
``chamferless check`` at one pose (moved here from :mod:`planner.feasibility.check.spatial`
so that the planner's exact regions, :mod:`planner.spatial.exact.regions`, and the check
share one implementation; the check re-exports every name).

Frames and units: peg frame; a wrench is ``(Fx, Fy, Fz, Mx, My, Mz)`` per unit force, the
force through the peg-frame origin and the moments about it in the spec's display length
unit; rates of independent position parameters in display length units per second (angles
rad per second); the damping metric ``C`` acts on the peg's twist ``(v, omega)`` at the
peg-frame origin (:func:`damping_metric`).
"""

from __future__ import annotations

import math

import numpy as np

from contacts.errors import InputError, MechanicsError
from contacts.spatial.contact_frames import contact_frames
from contacts.spatial.statics import StaticsState, lp_check, statics_state, thesis_point


def damping_metric(spec) -> np.ndarray:
    """The controller's damping C at the force point, for twists (v, ω) in the peg frame, in
    the spec's length unit (:mod:`contacts.controller`): diag(1, 1, 1, ℓ², ℓ², ℓ²) at the
    compliance centre, a height c above the force point on the peg axis, moved to the force
    point as Tᵀ C T with v_centre = v + ω × (0, 0, c).  Default ℓ = L + max(l, w), c = 0."""
    from contacts.controller import controller_values

    vals = controller_values(spec)
    ell = spec.to_display(vals.get("rotational_damping_length", spec.L + max(spec.l, spec.w)))
    c = spec.to_display(vals.get("compliance_centre", spec.L) - spec.L)
    C = np.diag([1.0, 1.0, 1.0, ell * ell, ell * ell, ell * ell])
    if c == 0.0:
        return C
    T = np.eye(6)
    # ω × (0, 0, c) = (c ω_y, −c ω_x, 0)
    T[0, 4], T[1, 3] = c, -c
    return T.T @ C @ T


def rate_basis(pose, ind: tuple[str, ...], spec):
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


def _normal_columns(frames) -> list[tuple[int, np.ndarray]]:
    """One (contact index, normal) per normal-force component: two for an edge-corner contact."""
    cols: list[tuple[int, np.ndarray]] = []
    for i, fr in enumerate(frames):
        for n in (fr.normals if fr.normals is not None else (fr.normal,)):
            cols.append((i, np.asarray(n, float)))
    return cols


def _friction_fixed_point(cols: list[tuple[int, np.ndarray]], pts: np.ndarray, u: np.ndarray,
                          T: np.ndarray, VEL: np.ndarray, Cm: np.ndarray, W: np.ndarray, mu: float,
                          k: int, iterations: int
                          ) -> tuple[np.ndarray | None, np.ndarray, bool] | None:
    """Solve the balance for forces and rates, friction directions iterated to the motion's:
    ``(x, u, converged)``, or None when the balance is singular."""
    c = len(cols)
    converged = False
    x = None
    for _ in range(iterations):
        A = np.zeros((6, c + k))
        for q, (i, n) in enumerate(cols):
            g = n + mu * u[i]
            A[:3, q] = g
            A[3:, q] = np.cross(pts[i], g)
        A[:, c:] = Cm @ T  # W + A_f f + C T r = 0
        if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1e12:
            return None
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
    return x, u, converged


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
    cols = _normal_columns(frames)
    T, VEL = rate_basis(pose, ind, spec)
    k, c = len(ind), len(cols)
    if k + c != 6:
        return {"singular": True, "why": f"{c} normal components + {k} rates != 6"}
    Cm = damping_metric(spec)
    vh = np.einsum("j,jnd->nd", r_int, VEL)
    u = vh / np.maximum(np.linalg.norm(vh, axis=1, keepdims=True), 1e-300)
    W = np.asarray(wrench, float)
    solved = _friction_fixed_point(cols, pts, u, T, VEL, Cm, W, spec.mu, k, iterations)
    if solved is None:
        return {"singular": True, "why": "the balance is singular"}
    x, u, converged = solved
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
    T, _vel = rate_basis(pose, ind, spec)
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
                   C: np.ndarray | None = None, fixed_point: bool = True) -> dict:
    """Margins of the three tests (and δ, mode angle) at one pose.

    ``contact`` and ``sliding`` come from the complementarity mode
    (:func:`lcp_sliding`): contact = the smallest normal-force total when every
    contact is kept, else minus the largest separation speed; sliding = ``r · r_int``
    of the resulting rates.  The fixed-point solver :func:`damped_sliding` is run
    beside it and reported (``fixed_point_converged``), not tested; ``fixed_point=False``
    skips it (``fixed_point_converged`` is then None)."""
    try:
        mode = lcp_sliding(pose, rates, spec, wrench, C)
    except (MechanicsError, ArithmeticError, np.linalg.LinAlgError) as exc:
        return failed_margins(str(exc))
    if mode["kept"]:
        contact = min(mode["normal_totals"])
    else:
        contact = -max(mode["separation"], 1e-12)
    sliding = mode["speed"]
    angle = mode["mode_angle"]
    fp_conv = None
    if fixed_point:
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
        return failed_margins(str(exc))
    lp = lp_check(st, wrench, hold_only=True)  # (i) is not one of the tests
    no_hold = lp.hold_residual_outer if lp.hold == "no" else 0.0
    if lp.hold == "yes":
        no_hold = -lp.hold_residual_inner  # exactly 0: a hold exists; the test fails
    delta = None
    try:
        tp = thesis_point(st, float(force_tilt(wrench)), float(force_azimuth(wrench)), wrench[3:])
        if tp["rows"]:
            delta = min(r["delta"] for r in tp["rows"].values())
    except (MechanicsError, InputError):
        delta = None
    return {"contact": float(contact), "no_hold": float(no_hold), "sliding": float(sliding),
            "delta": delta, "mode_angle": angle, "hold": lp.hold,
            "contact_states": mode["states"], "fixed_point_converged": fp_conv}


def force_tilt(w) -> float:
    """α of a wrench: the angle of its force from the downward peg axis (−z), rad."""
    return math.atan2(math.hypot(w[0], w[1]), -w[2])


def force_azimuth(w) -> float:
    """β of a wrench: the azimuth of its force's horizontal part about the peg axis, rad (0 if none)."""
    return math.atan2(w[1], w[0]) if math.hypot(w[0], w[1]) > 0 else 0.0


def failed_margins(msg: str) -> dict:
    """The margins of a sample that could not be evaluated: every test fails, ``error`` says why."""
    return {"contact": -math.inf, "no_hold": -math.inf, "sliding": -math.inf,
            "delta": None, "mode_angle": None, "hold": None, "error": msg}
