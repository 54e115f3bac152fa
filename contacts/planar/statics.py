"""General planar quasi-static solver and the (α, M/F) constraint regions.

Thesis §2.4.4–2.4.5.  Frames and signs as in :mod:`contacts.planar`: F = 1
acts through the peg-frame origin along (sin α, −cos α); m = M/F is the
applied moment per unit force, counter-clockwise positive, in metres.

The model (impending motion, eqs 2.8–2.9 and the δ device of eq. 2.13)
-----------------------------------------------------------------------
Every contact i carries a normal force f_i along its normal n_i and a
friction force (μ f_i + δ) along its friction direction t_i (opposite to its
sliding velocity).  One common δ is added to every friction force, as the
thesis does: δ ≥ 0 means the applied wrench asks for more friction than the
cones can give, so the peg slides in the intended sense (no jam).  The three
equilibrium equations are linear in (sin α, cos α, m), hence so are the
unknowns, and every constraint is exactly of the form

    c(α, m) = cm·m + a·sin α + b·cos α ≥ 0.

* Two contacts (1 DOF): unknowns (f1, f2, δ) from all three equations.
  δ ≥ 0 is the sliding (no-jam) constraint on m; f_i ≥ 0 evaluated on the
  impending-motion boundary δ = 0 (force equations only, as eqs 2.11 and the
  f_i of configuration 5 are) are the breaking-contact constraints on α.
* One contact (2 DOF): unknowns (f1, δ) from the force equations give the
  contact (f1 ≥ 0) and sliding (δ ≥ 0) constraints on α; the moment of the
  applied loads about the contact point must turn the peg the intended way
  (eqs 2.18–2.20): rotation·(m − p × F) ≥ 0.

Because every constraint is a sinusoid in α, the region's α-limits, curve
intersections and area are computed exactly (closed form), and its polygon
(for shapely operations, plots and reports) is sampled between exact
breakpoints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from contacts.errors import MechanicsError
from contacts.planar.model import PlanarContact, PlanarState

HALF_PI = math.pi / 2


def _cross(p: np.ndarray, v: np.ndarray) -> float:
    return float(p[0] * v[1] - p[1] * v[0])


@dataclass(frozen=True)
class LinearConstraint:
    """cm·m + a·sin α + b·cos α ≥ 0, normalised (|cm| = 1, or hypot(a, b) = 1 if cm = 0)."""

    name: str  # e.g. "3@0.1: f[FB/CL] >= 0"
    kind: str  # "contact" | "sliding" | "rotation"
    cm: float
    a: float
    b: float
    scale: float = 1.0  # the factor divided out: raw quantity (δ or f) = scale · value

    @staticmethod
    def make(name: str, kind: str, cm: float, a: float, b: float) -> LinearConstraint:
        scale = abs(cm) if abs(cm) > 1e-14 else math.hypot(a, b)
        if scale < 1e-300:
            raise MechanicsError(f"constraint {name} is degenerate (all coefficients zero)")
        cm = 0.0 if abs(cm) <= 1e-14 else cm
        return LinearConstraint(name, kind, cm / scale, a / scale, b / scale, scale)

    @property
    def on_moment(self) -> bool:
        return self.cm != 0.0

    def value(self, alpha, m):
        alpha = np.asarray(alpha, dtype=float)
        return self.cm * np.asarray(m, dtype=float) + self.a * np.sin(alpha) + self.b * np.cos(alpha)

    def boundary(self, alpha):
        """For a moment constraint: the curve m = g(α) on which c = 0."""
        alpha = np.asarray(alpha, dtype=float)
        return -(self.a * np.sin(alpha) + self.b * np.cos(alpha)) / self.cm

    @property
    def sense(self) -> str:
        if self.on_moment:
            return ">=" if self.cm > 0 else "<="
        # α-only: a sin α + b cos α ≥ 0 on (−π/2, π/2) ⇔ a tan α + b ≥ 0
        return ">=" if self.a > 0 else "<="

    def alpha_limit(self) -> float | None:
        """For an α-only constraint: α* with c(α*) = 0 in (−π/2, π/2) (None if none)."""
        if self.on_moment or self.a == 0.0:
            return None
        return math.atan(-self.b / self.a)

    def describe(self) -> str:
        return self.describe_in(lambda x: x)

    def describe_in(self, to_display) -> str:
        """Human-readable form, M/F coefficients converted by ``to_display``."""
        if self.on_moment:
            A, B = to_display(-self.a / self.cm), to_display(-self.b / self.cm)
            return f"M/F {self.sense} {A:+.6g}·sin α {B:+.6g}·cos α"
        lim = self.alpha_limit()
        if lim is None:
            return "always" if self.b >= 0 else "never"
        return f"α {self.sense} {lim:+.9f} rad"


def state_constraints(state: PlanarState, mu: float) -> tuple[LinearConstraint, ...]:
    """The sliding and breaking-contact constraints of one state (general solver)."""
    cts = state.contacts
    tag = f"{state.label}@{state.tilt:.6g}"
    if len(cts) == 2:
        w = [np.array([*(c.normal + mu * c.tangent), _cross(c.point, c.normal + mu * c.tangent)])
             for c in cts]
        wd = np.array([*(cts[0].tangent + cts[1].tangent),
                       _cross(cts[0].point, cts[0].tangent) + _cross(cts[1].point, cts[1].tangent)])
        A = np.column_stack([w[0], w[1], wd])
        # applied load = sinα·(1,0,0) + cosα·(0,−1,0) + m·(0,0,1);  A x = −load
        if abs(np.linalg.det(A)) < 1e-14 * max(1.0, np.abs(A).max() ** 3):
            raise MechanicsError(f"state {tag}: equilibrium matrix is singular "
                                 "(δ does not enter the moment balance)")
        Ainv = np.linalg.inv(A)
        cs, cc, cmm = -Ainv[:, 0], Ainv[:, 1], -Ainv[:, 2]  # x = cs sinα + cc cosα + cmm m
        out = [LinearConstraint.make(f"{tag}: slide (delta >= 0)", "sliding",
                                     cmm[2], cs[2], cc[2])]
        B = np.column_stack([w[0][:2], w[1][:2]])
        if abs(np.linalg.det(B)) < 1e-14:
            raise MechanicsError(f"state {tag}: contact normals are parallel")
        Binv = np.linalg.inv(B)
        fs, fc = -Binv[:, 0], Binv[:, 1]
        for i, c in enumerate(cts):
            out.append(LinearConstraint.make(f"{tag}: keep {c.name} (f >= 0)", "contact",
                                             0.0, fs[i], fc[i]))
        return tuple(out)
    if len(cts) == 1:
        c = cts[0]
        B = np.column_stack([c.normal + mu * c.tangent, c.tangent])
        if abs(np.linalg.det(B)) < 1e-14:
            raise MechanicsError(f"state {tag}: friction direction parallel to the normal")
        Binv = np.linalg.inv(B)
        fs, fc = -Binv[:, 0], Binv[:, 1]
        p = c.point
        rot = state.rotation
        return (
            LinearConstraint.make(f"{tag}: keep {c.name} (f >= 0)", "contact", 0.0, fs[0], fc[0]),
            LinearConstraint.make(f"{tag}: slide (delta >= 0)", "sliding", 0.0, fs[1], fc[1]),
            # m − p×F with F = (sin α, −cos α): p×F = −px cos α − py sin α
            LinearConstraint.make(f"{tag}: rotate {'ccw' if rot > 0 else 'cw'}", "rotation",
                                  float(rot), rot * p[1], rot * p[0]),
        )
    raise MechanicsError(f"state {tag}: the planar solver handles one or two contacts, "
                         f"got {len(cts)}")


def normal_forces(state: PlanarState, mu: float, alpha) -> np.ndarray:
    """Normal forces per unit F on the impending-motion boundary (δ = 0), shape (k, n)."""
    cts = state.contacts
    alpha = np.atleast_1d(np.asarray(alpha, dtype=float))
    load = np.vstack([np.sin(alpha), -np.cos(alpha)])
    if len(cts) == 2:
        B = np.column_stack([c.normal + mu * c.tangent for c in cts])
    else:
        B = np.column_stack([cts[0].normal + mu * cts[0].tangent, cts[0].tangent])
    x = np.linalg.solve(B, -load)
    return x[: len(cts)] if len(cts) == 2 else x[:1]


# ----------------------------------------------------------------------------- static hold
def static_hold(contacts: tuple[PlanarContact, ...], mu: float, alpha: float, m: float,
                force_bound: float | None = 10.0) -> dict:
    """Can the contacts hold the wrench with every force inside its friction cone?

    LP (HiGHS) over normal forces f_i ≥ 0 and tangential forces g_i with
    |g_i| ≤ μ f_i.  It maximises the smallest cone slack s (μ f_i − |g_i| ≥ s)
    with Σ f_i ≤ ``force_bound`` (per unit applied force; None: unbounded, the
    exact rigid-body test that :class:`HoldCone` answers in closed form).  A
    bound excludes holds that need very large internal (wedging) forces.
    ``holds`` is True when a holding set of forces exists (the peg can stick,
    i.e. it may jam); ``slack`` > 0 means strictly inside every cone.
    """
    k = len(contacts)
    F = np.array([math.sin(alpha), -math.cos(alpha)])
    # variables: f_1..f_k, g_1..g_k, s
    n = 2 * k + 1
    Aeq = np.zeros((3, n))
    for i, c in enumerate(contacts):
        tau = np.array([-c.normal[1], c.normal[0]])
        Aeq[:2, i] = c.normal
        Aeq[2, i] = _cross(c.point, c.normal)
        Aeq[:2, k + i] = tau
        Aeq[2, k + i] = _cross(c.point, tau)
    beq = -np.array([F[0], F[1], m])
    Aub, bub = [], []
    for i in range(k):
        for sign in (1.0, -1.0):
            row = np.zeros(n)
            row[k + i] = sign
            row[i] = -mu
            row[-1] = 1.0
            Aub.append(row)
            bub.append(0.0)
    if force_bound is not None:
        row = np.zeros(n)
        row[:k] = 1.0
        Aub.append(row)
        bub.append(float(force_bound))
    c = np.zeros(n)
    c[-1] = -1.0
    bounds = [(0, None)] * k + [(None, None)] * k + [(None, 1.0)]
    res = linprog(c, A_ub=np.array(Aub), b_ub=np.array(bub), A_eq=Aeq, b_eq=beq,
                  bounds=bounds, method="highs")
    if res.status == 2:
        return {"holds": False, "slack": None}
    if res.status != 0:
        raise MechanicsError(f"static-hold LP failed: {res.message}")
    slack = float(res.x[-1])
    return {"holds": slack >= -1e-12, "slack": slack, "normal_forces": res.x[:k].tolist()}


@dataclass(frozen=True)
class HoldCone:
    """The wrenches the contacts can resist with every force inside its friction cone.

    The contacts resist −w for w in the polyhedral cone generated by the
    friction-cone edges (n_i ± μ τ_i, p_i × (n_i ± μ τ_i)) in (F_x, F_y, M)
    space.  The applied wrench w(α, m) = (sin α, −cos α, m) can be *held*
    (the peg may stick, thesis §2.2.2) iff −w lies in that cone, i.e. iff
    every facet inequality holds.  Each facet is returned as an *escape*
    constraint e_f(α, m) = cm·m + a sin α + b cos α: the wrench cannot be
    held iff e_f > 0 for at least one facet.  A single contact generates a
    flat cone, which holds no open set of wrenches (``escapes`` empty,
    ``holds_nothing`` True).  This closed form is cross-checked against the
    LP :func:`static_hold` in the tests.
    """

    escapes: tuple[LinearConstraint, ...]
    holds_nothing: bool

    def holds(self, alpha, m):
        alpha = np.asarray(alpha, dtype=float)
        m = np.asarray(m, dtype=float)
        if self.holds_nothing:
            return np.zeros(np.broadcast(alpha, m).shape, dtype=bool)
        out = np.ones(np.broadcast(alpha, m).shape, dtype=bool)
        for e in self.escapes:
            out &= e.value(alpha, m) <= 0.0
        return out


def hold_cone(state: PlanarState, mu: float) -> HoldCone:
    gens = []
    for c in state.contacts:
        tau = np.array([-c.normal[1], c.normal[0]])
        for sgn in (1.0, -1.0):
            v = c.normal + sgn * mu * tau
            gens.append(np.array([v[0], v[1], _cross(c.point, v)]))
    if len(state.contacts) < 2:
        return HoldCone((), True)
    G = np.array(gens)
    if np.linalg.matrix_rank(G, tol=1e-12 * np.abs(G).max()) < 3:
        return HoldCone((), True)
    tag = f"{state.label}@{state.tilt:.6g}"
    escapes = []
    for i in range(len(G)):
        for j in range(i + 1, len(G)):
            n = np.cross(G[i], G[j])
            if np.linalg.norm(n) < 1e-12:
                continue
            side = G @ n
            tol = 1e-12 * np.linalg.norm(n) * np.abs(G).max()
            if np.all(side >= -tol):
                inward = n
            elif np.all(side <= tol):
                inward = -n
            else:
                continue
            # −w in cone needs inward·(−w) ≥ 0; escape: inward·w > 0, with
            # w = (sin α, −cos α, m): inward·w = i0 sin α − i1 cos α + i2 m
            escapes.append(LinearConstraint.make(f"{tag}: escape hold facet {i}{j}", "no-hold",
                                                 inward[2], inward[0], -inward[1]))
    if not escapes:  # the generators span all of R³: every wrench can be held
        return HoldCone((LinearConstraint("never", "no-hold", 0.0, 0.0, -1.0),), False)
    uniq: dict[tuple, LinearConstraint] = {}
    for e in escapes:
        uniq.setdefault((round(e.cm, 12), round(e.a, 12), round(e.b, 12)), e)
    return HoldCone(tuple(uniq.values()), False)


# ----------------------------------------------------------------------------- regions
@dataclass(frozen=True)
class Region:
    """The admissible (α, m) set of a conjunction of linear constraints, capped |m| ≤ cap.

    α is restricted to the open interval (−π/2, π/2) (the force pushes the
    peg toward the hole); ``cap`` is the explicit M/F limit stated in reports.
    """

    constraints: tuple[LinearConstraint, ...]
    cap: float

    def intersect(self, other: Region) -> Region:
        return Region(self.constraints + other.constraints, min(self.cap, other.cap))

    @staticmethod
    def of(constraint_sets, cap: float) -> Region:
        """The intersection of many constraint sets, with redundant constraints dropped."""
        cons: list[LinearConstraint] = []
        for cs in constraint_sets:
            cons.extend(cs)
        return Region(tuple(cons), cap).simplified()

    def simplified(self) -> Region:
        """The same set with redundant constraints removed.

        Only the binding lower and upper α-limits are kept, and a moment curve is
        dropped when another curve of the same side bounds the set at least as
        tightly over the whole α-interval (the difference of two sinusoids is
        checked exactly at the interval ends and at its stationary point).
        """
        bind = self.binding_alpha_constraints()
        iv = self.alpha_interval()
        alpha_cons = [c for c in (bind["lower"], bind["upper"]) if c is not None]
        never = [c for c in self.constraints if not c.on_moment and c.alpha_limit() is None
                 and c.b < 0]
        if iv is None or never:
            return Region(tuple(alpha_cons + never[:1]), self.cap)
        lo, hi = iv
        lower, upper = self._curves()
        return Region(tuple(alpha_cons + _undominated(lower, lo, hi, +1)
                            + _undominated(upper, lo, hi, -1)), self.cap)

    # --- α-only part
    def alpha_interval(self) -> tuple[float, float] | None:
        lo, hi = -HALF_PI, HALF_PI
        for c in self.constraints:
            if c.on_moment:
                continue
            lim = c.alpha_limit()
            if lim is None:
                if c.b < 0:
                    return None
                continue
            if c.sense == ">=":
                lo = max(lo, lim)
            else:
                hi = min(hi, lim)
        return (lo, hi) if lo < hi else None

    def binding_alpha_constraints(self) -> dict[str, LinearConstraint | None]:
        """Which α-only constraints set the lower and upper α-limits."""
        out: dict[str, LinearConstraint | None] = {"lower": None, "upper": None}
        lo, hi = -HALF_PI, HALF_PI
        for c in self.constraints:
            lim = c.alpha_limit()
            if lim is None:
                continue
            if c.sense == ">=" and lim > lo:
                lo, out["lower"] = lim, c
            elif c.sense == "<=" and lim < hi:
                hi, out["upper"] = lim, c
        return out

    def _curves(self):
        lower = [c for c in self.constraints if c.on_moment and c.cm > 0]
        upper = [c for c in self.constraints if c.on_moment and c.cm < 0]
        return lower, upper

    def bounds(self, alpha):
        """(lower, upper) envelopes of m at α, cap included."""
        alpha = np.asarray(alpha, dtype=float)
        lower, upper = self._curves()
        lo = np.full(alpha.shape, -self.cap)
        hi = np.full(alpha.shape, self.cap)
        for c in lower:
            lo = np.maximum(lo, c.boundary(alpha))
        for c in upper:
            hi = np.minimum(hi, c.boundary(alpha))
        return lo, hi

    def contains(self, alpha, m, tol: float = 0.0):
        alpha = np.asarray(alpha, dtype=float)
        m = np.asarray(m, dtype=float)
        ok = (np.abs(alpha) < HALF_PI) & (np.abs(m) <= self.cap + tol)
        for c in self.constraints:
            ok &= c.value(alpha, m) >= -tol
        return ok

    def breakpoints(self) -> list[float]:
        """Sorted α values where the active envelope curves can change (exact)."""
        iv = self.alpha_interval()
        if iv is None:
            return []
        lo, hi = iv
        pts = {lo, hi}
        lower, upper = self._curves()
        curves = [(-c.a / c.cm, -c.b / c.cm) for c in lower + upper]
        caps = [self.cap, -self.cap]
        for i, (A1, B1) in enumerate(curves):
            for A2, B2 in curves[i + 1:]:
                dA, dB = A1 - A2, B1 - B2
                if abs(dA) > 1e-15:
                    pts.add(math.atan(-dB / dA))
            R, psi = math.hypot(A1, B1), math.atan2(B1, A1)
            for cap in caps:
                if R > abs(cap):
                    base = math.asin(cap / R)
                    for root in (base - psi, math.pi - base - psi):
                        pts.add(math.remainder(root, 2 * math.pi))
        return sorted(p for p in pts if lo <= p <= hi)

    def _segments(self):
        """Consecutive breakpoint pairs with positive height at their midpoint."""
        bp = self.breakpoints()
        segs = []
        for a0, a1 in zip(bp[:-1], bp[1:], strict=False):
            if a1 - a0 < 1e-15:
                continue
            lo, hi = self.bounds(0.5 * (a0 + a1))
            if hi > lo:
                segs.append((a0, a1))
        return segs

    def area(self) -> float:
        """Exact area in (rad × metres): ∫ (upper − lower) dα over the feasible segments."""
        total = 0.0
        lower, upper = self._curves()
        for a0, a1 in self._segments():
            mid = 0.5 * (a0 + a1)
            lo_c = _active(lower, mid, -self.cap, max)
            hi_c = _active(upper, mid, self.cap, min)
            total += _integral(hi_c, a0, a1) - _integral(lo_c, a0, a1)
        return total

    def alpha_extent(self) -> tuple[float, float] | None:
        """Smallest and largest α of the 2-D region (exact breakpoints), None if empty."""
        segs = self._segments()
        if not segs:
            return None
        return segs[0][0], segs[-1][1]

    def is_empty(self) -> bool:
        return not self._segments()

    def polygon(self, per_segment: int = 48):
        """shapely (Multi)Polygon of the region in (α [rad], m [metres]) coordinates."""
        from shapely.geometry import MultiPolygon, Polygon

        runs: list[list[tuple[float, float]]] = []
        for a0, a1 in self._segments():
            if runs and abs(runs[-1][-1][1] - a0) < 1e-15:
                runs[-1].append((a0, a1))
            else:
                runs.append([(a0, a1)])
        polys = []
        for run in runs:
            alphas = [run[0][0]]
            for a0, a1 in run:
                alphas.extend(np.linspace(a0, a1, per_segment + 1)[1:].tolist())
            al = np.array(alphas)
            lo, hi = self.bounds(al)
            hi = np.maximum(hi, lo)
            coords = list(zip(al, lo, strict=True)) + list(zip(al[::-1], hi[::-1], strict=True))
            poly = Polygon(coords).buffer(0)
            if not poly.is_empty:
                polys.append(poly)
        if not polys:
            return Polygon()
        return polys[0] if len(polys) == 1 else MultiPolygon(polys).buffer(0)


def _min_on(dA: float, dB: float, lo: float, hi: float) -> float:
    """Minimum of dA sin α + dB cos α over [lo, hi] (a sinusoid: ends or stationary point)."""
    vals = [dA * math.sin(lo) + dB * math.cos(lo), dA * math.sin(hi) + dB * math.cos(hi)]
    if dB != 0.0 or dA != 0.0:
        crit = math.atan2(dA, dB)  # derivative dA cos α − dB sin α = 0
        for c in (crit, crit - math.pi, crit + math.pi):
            if lo < c < hi:
                vals.append(dA * math.sin(c) + dB * math.cos(c))
    return min(vals)


def _undominated(curves: list[LinearConstraint], lo: float, hi: float, side: int):
    """Curves not dominated by another on [lo, hi]; side +1 for lower bounds (m ≥ g)."""
    coef = [(-c.a / c.cm, -c.b / c.cm) for c in curves]
    keep: list[int] = []
    for i, (Ai, Bi) in enumerate(coef):
        dominated = False
        for j, (Aj, Bj) in enumerate(coef):
            if j == i:
                continue
            # j dominates i if side·(g_j − g_i) ≥ 0 throughout; ties keep the lower index
            m = _min_on(side * (Aj - Ai), side * (Bj - Bi), lo, hi)
            if m > 1e-15 or (m >= -1e-15 and j < i and
                             _min_on(side * (Ai - Aj), side * (Bi - Bj), lo, hi) >= -1e-15) \
                    or (m >= -1e-15 and _min_on(side * (Ai - Aj), side * (Bi - Bj), lo, hi) < -1e-15):
                dominated = True
                break
        if not dominated:
            keep.append(i)
    return [curves[i] for i in keep]


def _active(curves, alpha: float, cap: float, pick) -> tuple[float, float, float]:
    """(A, B, const) of the envelope curve active at α: m = A sin α + B cos α + const."""
    best = (0.0, 0.0, cap)
    best_v = cap
    for c in curves:
        A, B = -c.a / c.cm, -c.b / c.cm
        v = A * math.sin(alpha) + B * math.cos(alpha)
        if pick(v, best_v) == v and v != best_v:
            best, best_v = (A, B, 0.0), v
    return best


def _integral(curve: tuple[float, float, float], a0: float, a1: float) -> float:
    A, B, k = curve
    return (-A * (math.cos(a1) - math.cos(a0)) + B * (math.sin(a1) - math.sin(a0))
            + k * (a1 - a0))
