"""Exact-model regions of 3-D states: the damped Coulomb mode of ``chamferless check``.

Frames, units, signs.  Peg frame (Fig. 3.9).  The wrench is ``(alpha, beta, Mx/F, My/F,
Mz/F)``: the force ``F (sin a cos b, sin a sin b, -cos a)`` (3.73) acts through the
peg-frame origin and the moments are about it, per unit force, in the spec's display length
unit.  The damping metric ``C`` is :func:`contacts.spatial.damped.damping_metric` (the one
:mod:`planner.feasibility.check.spatial` uses); rates of the independent position
parameters are in display length units per second per unit force and unit translational
damping (angles rad/s), so speeds and forces are both per unit force and comparable.

The linear map.  A planner state is a pose and planned rates ``r_int`` (unit vector) of the
configuration's independent parameters.  ``T`` (6 x k) is the hole's twist relative to the
peg per unit rate, so the peg's twist is ``V = -T r``; ``u_i`` is the unit velocity of the
hole at contact ``i`` relative to the peg under ``r_int`` (the friction on the peg points
along ``u_i``: it drags the peg with the hole).  With those friction directions fixed, the
damped mode ``C V = W + sum_i J_i^T f_i`` with every contact kept (zero normal velocity,
built into ``V = -T r``) is the square linear system

    A x = -W,   x = (g, r),   A[:, q] = (n_q + mu u_i, p_i x (n_q + mu u_i)),  A[:, c:] = C T

in the ``c`` normal-force components ``g`` (one per contact normal; an edge-corner contact
has two) and the ``k = 6 - c`` rates.  So ``x = -K W`` with ``K = A^-1``: normal forces and
rates are linear in the wrench (the same system :func:`contacts.spatial.damped.damped_sliding`
iterates, here at its fixed point when the mode slides along ``r_int``).

The region.  At each ``(alpha, beta)`` the constraints are linear in the moments ``m``:
every ``g_q >= t``; progress ``s = r . r_int >= t``; the slip consistent with the assumed
friction directions, ``|q_j . r| + t <= tan(SLIP_TOL) s`` for an orthonormal basis ``q_j``
of the rates orthogonal to ``r_int`` (polyhedral).  The *margin* of a grid point for a set
of states is the largest ``t`` (per unit force) for which some ``m`` with ``|m_j| <= cap``
meets every constraint of every state: one LP in ``(m, t)`` (HiGHS), a Chebyshev-centre
style margin.  The region is where the margin is > 0.  The hold LP (no holding forces) is
not polyhedral in the wrench (its complement is), so it is not part of the region: each
candidate wrench, best margin first, is confirmed by the full check tests
(:func:`contacts.spatial.damped.evaluate_state`: complementarity mode with ``contact >= 0``
and ``sliding > 0``, and ``hold == "no"``) at every state of the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.ndimage import distance_transform_edt
from scipy.optimize import linprog

from contacts.errors import InputError, MechanicsError
from contacts.spatial.contact_frames import contact_frames
from contacts.spatial.damped import damping_metric, evaluate_state, rate_basis
from contacts.spatial.statics import wrench_from

EXACT_GRID = 21  # (alpha, beta) points per axis over [-pi/2, pi/2] (9 deg steps)
SLIP_TOL = math.radians(30.0)  # rate direction within this of the planned one (the LCP confirms)
T_CAP = 1.0  # the LP's margin is bounded above (forces and speeds per unit force)
CANDIDATES = 40  # grid points confirmed by the full tests before giving up
SAMPLES = 6  # poses between consecutive states of a configuration, as check follows them
FAMILIES = ("normal force", "progress", "slip direction")


@dataclass
class ExactState:
    """One state's linear map ``x = -K W`` and its constraints ``G m + a t <= h0 + H f``."""

    state: object
    K: np.ndarray | None  # (c + k) x 6
    c: int
    labels: list  # per constraint row: (family, text)
    G: np.ndarray | None = None  # rows x 3 (moments)
    H: np.ndarray | None = None  # rows x 3 (force direction)
    a: np.ndarray | None = None  # rows (coefficient of t)
    note: str = ""
    margin: np.ndarray | None = field(default=None, repr=False)  # grid, alone
    sample: bool = False  # a pose between two planner states (constraint rows only)


def linear_map(pose, rates: dict, spec, C: np.ndarray | None = None):
    """``(K, c, r_int, frames)``: ``(g, r) = -K W`` for the friction directions of ``rates``.
    Raises MechanicsError when the system is not square or singular, or a contact does not
    slide under the planned rates (the fixed-direction model does not apply)."""
    ind = tuple(rates)
    r_int = np.array([rates[n] for n in ind], float)
    r_int /= np.linalg.norm(r_int)
    frames = contact_frames(pose)
    pts = np.array([fr.point for fr in frames]) / spec.scale
    cols = [(i, np.asarray(n, float)) for i, fr in enumerate(frames)
            for n in (fr.normals if fr.normals is not None else (fr.normal,))]
    T, VEL = rate_basis(pose, ind, spec)
    c, k = len(cols), len(ind)
    if c + k != 6:
        raise MechanicsError(f"{c} normal components + {k} rates != 6")
    C = damping_metric(spec) if C is None else C
    vh = np.einsum("j,jnd->nd", r_int, VEL)
    nv = np.linalg.norm(vh, axis=1)
    if np.any(nv < 1e-9 * max(1.0, float(nv.max()))):
        bad = int(np.argmin(nv))
        raise MechanicsError(f"contact {bad + 1} does not slide under the planned rates")
    u = vh / nv[:, None]
    A = np.zeros((6, 6))
    for q, (i, n) in enumerate(cols):
        g = n + spec.mu * u[i]
        A[:3, q] = g
        A[3:, q] = np.cross(pts[i], g)
    A[:, c:] = C @ T
    if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1e12:
        raise MechanicsError("the balance is singular")
    return np.linalg.inv(A), c, r_int, (frames, cols)


def exact_state(state, spec, C=None) -> ExactState:
    """The state's constraint rows (module docstring), or an empty-region state with a note."""
    try:
        K, c, r_int, (frames, cols) = linear_map(state.pose, state.rates, spec, C)
    except (MechanicsError, InputError, np.linalg.LinAlgError) as exc:
        return ExactState(state, None, 0, [], note=str(exc))
    k = 6 - c
    # x = -K W = -K[:, :3] f - K[:, 3:] m.  Each row "expr(x) >= t" is written as
    # -expr <= -t, i.e. (e K_m) m + t <= -(e K_f) f with expr = e . x.
    E, labels = [], []
    names = state.pose.config.contacts
    for q, (i, _n) in enumerate(cols):
        e = np.zeros(6)
        e[q] = 1.0
        E.append((e, 1.0))
        labels.append(("normal force", f"contact {i + 1} ({names[i].peg.name}/"
                                       f"{names[i].hole.name}) normal force >= margin"))
    er = np.zeros(6)
    er[c:] = r_int
    E.append((er, 1.0))
    labels.append(("progress", "progress along the planned rates >= margin"))
    if k > 1:
        Q = np.linalg.svd(r_int[None, :])[2][1:]  # orthonormal complement of r_int
        tan = math.tan(SLIP_TOL)
        for j, qv in enumerate(Q):
            for sgn in (1.0, -1.0):
                # tan s - sgn q.r >= t
                e = np.zeros(6)
                e[c:] = tan * r_int - sgn * qv
                E.append((e, 1.0))
                labels.append(("slip direction", f"rate direction within "
                               f"{math.degrees(SLIP_TOL):.0f} deg of the planned one "
                               f"(component {j + 1}, {'+' if sgn > 0 else '-'})"))
    # expr = e . x = -(e K) W ; expr >= t  <=>  (e K_m) m + t <= -(e K_f) f
    G = np.array([e @ K[:, 3:] for e, _ in E])
    H = np.array([-(e @ K[:, :3]) for e, _ in E])
    a = np.array([w for _, w in E])
    return ExactState(state, K, c, labels, G, H, a)


def force_dir(A, B) -> np.ndarray:
    return np.stack([np.sin(A) * np.cos(B), np.sin(A) * np.sin(B), -np.cos(A)], axis=-1)


def exact_grid(n: int = EXACT_GRID):
    a = np.linspace(-math.pi / 2, math.pi / 2, n)
    return np.meshgrid(a, a, indexing="ij")


T_FLOOR = -10.0  # margins below this are reported as no margin (-inf)


def margins(states: list[ExactState], A, B, cap: float, where=None):
    """Per grid point the common margin ``t`` and moments of ``states`` (-inf outside
    ``where``; a state without a map has none anywhere).

    One LP per grid point, max t s.t. ``G m + a t <= h(alpha, beta)``, ``|m_j| <= cap``,
    ``t <= T_CAP``; all of them solved as one block-diagonal LP (HiGHS): the objective
    (the sum of the points' ``t``) is separable and every block is feasible (``a = 1``,
    ``t`` unbounded below), so its optimum is every point's own optimum -- the same margins
    as point by point (to 1e-14 on thesis-3d's Case 1 path) at an eighth of the time,
    since scipy's per-call overhead dominates LPs this small."""
    T = np.full(A.shape, -math.inf)
    M = np.full(A.shape + (3,), np.nan)
    if any(s.K is None for s in states):
        return T, M
    G = np.vstack([s.G for s in states])
    H = np.vstack([s.H for s in states])
    a = np.concatenate([s.a for s in states])
    idx = np.argwhere(np.ones(A.shape, bool) if where is None else where)
    if len(idx) == 0:
        return T, M
    F = force_dir(A[idx[:, 0], idx[:, 1]], B[idx[:, 0], idx[:, 1]])
    b_ub = (F @ H.T).ravel()
    n = len(idx)
    A_ub = sparse.kron(sparse.identity(n, format="csr"),
                       sparse.csr_matrix(np.hstack([G, a[:, None]])), format="csr")
    res = linprog(np.tile([0.0, 0.0, 0.0, -1.0], n), A_ub=A_ub, b_ub=b_ub,
                  bounds=([(-cap, cap)] * 3 + [(None, T_CAP)]) * n,
                  method="highs")
    if res.status != 0:  # not expected (every block is feasible and bounded)
        raise MechanicsError(f"the exact-region LP failed: {res.message}")
    x = res.x.reshape(n, 4)
    keep = x[:, 3] >= T_FLOOR
    T[idx[keep, 0], idx[keep, 1]] = x[keep, 3]
    M[idx[keep, 0], idx[keep, 1]] = x[keep, :3]
    return T, M


def alone(st: ExactState, A, B, cap: float) -> np.ndarray:
    if st.margin is None:
        st.margin = margins([st], A, B, cap)[0]
    return st.margin


@dataclass
class ExactWrench:
    alpha: float
    beta: float
    moments: tuple[float, float, float]
    margin: float  # LP margin t (per unit force)
    angle_margin: float  # rad: grid distance to the nearest point outside the common region
    moment_halfwidths: tuple[float, float, float]  # each moment's range, the others held
    confirmed: list = field(default_factory=list)  # evaluate_state per state of the step
    samples_confirmed: int = 0  # poses between the states also passing the tests
    gaps: list = field(default_factory=list)  # states a: no pose on the line from a to a + 1

    def as_dict(self, r) -> dict:
        return {"alpha": r(self.alpha), "beta": r(self.beta), "mx_over_f": r(self.moments[0]),
                "my_over_f": r(self.moments[1]), "mz_over_f": r(self.moments[2])}

    @property
    def W(self) -> np.ndarray:
        return wrench_from(self.alpha, self.beta, self.moments)


def passes(ev: dict) -> bool:
    return ev["contact"] >= 0 and ev.get("hold") == "no" and ev["sliding"] > 0


def confirm(st: ExactState, W, spec, C=None) -> dict:
    """The check's tests at the state (the fixed-point solver, reported by check and not
    tested, is skipped)."""
    s = st.state
    return evaluate_state(s.pose, s.rates, s.phi or {}, spec, W, C, fixed_point=False)


def _halfwidths(states, alpha, beta, m) -> tuple[float, float, float]:
    G = np.vstack([s.G for s in states])
    h = np.vstack([s.H for s in states]) @ force_dir(np.array(alpha), np.array(beta))
    slack = h - G @ m
    out = []
    for k in range(3):
        g = G[:, k]
        up = np.min(np.where(g > 1e-15, slack / np.where(g > 1e-15, g, 1), np.inf))
        dn = np.min(np.where(g < -1e-15, slack / np.where(g < -1e-15, -g, 1), np.inf))
        out.append(float(min(up, dn)))
    return tuple(out)


def best_exact(states: list[ExactState], A, B, cap: float, spec, C=None, extra=None
               ) -> ExactWrench | None:
    """The confirmed wrench of largest margin for ``states`` (every one must slide), or
    None.  ``extra``: further states whose contacts must only be kept (normal-force rows;
    a switch state)."""
    where = np.ones(A.shape, bool)
    for s in states:
        if not s.sample:
            where &= alone(s, A, B, cap) > 0
    if not where.any():
        return None
    group = list(states)
    if extra is not None:
        if extra.K is None:
            return None
        nf = [q for q, (fam, _) in enumerate(extra.labels) if fam == "normal force"]
        group.append(ExactState(extra.state, extra.K, extra.c, [extra.labels[q] for q in nf],
                                extra.G[nf], extra.H[nf], extra.a[nf]))
    T, M = margins(group, A, B, cap, where)
    ok = T > 0
    if not ok.any():
        return None
    step = A[1, 0] - A[0, 0]
    am = distance_transform_edt(np.pad(ok, 1))[1:-1, 1:-1] * step
    order = np.argsort(-np.where(ok, T, -np.inf), axis=None, kind="stable")
    first = 0  # the state that refused the last candidate is tested first
    for flat in order[:CANDIDATES]:
        i, j = np.unravel_index(flat, A.shape)
        if not ok[i, j]:
            break
        m = M[i, j]
        w = ExactWrench(float(A[i, j]), float(B[i, j]), tuple(float(v) for v in m),
                        float(T[i, j]), float(am[i, j]),
                        _halfwidths(group, A[i, j], B[i, j], m))
        evs: dict[int, dict] = {}
        for q in [first] + [q for q in range(len(states)) if q != first]:
            evs[q] = confirm(states[q], w.W, spec, C)
            if not passes(evs[q]):
                first = q
                break
        else:
            w.confirmed = [evs[q] for q, s in enumerate(states) if not s.sample]
            w.samples_confirmed = len(states) - len(w.confirmed)
            return w
    return None


__all__ = ["ExactState", "ExactWrench", "linear_map", "exact_state", "margins", "alone",
           "best_exact", "exact_grid", "force_dir", "EXACT_GRID", "SLIP_TOL", "SAMPLES",
           "CANDIDATES", "FAMILIES", "passes", "confirm"]
