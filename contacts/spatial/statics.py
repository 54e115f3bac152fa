"""Quasi-static regions of a spatial state in the 5-D force-moment space (thesis §3.3.6-3.4).

Frames, units, signs
--------------------
Peg coordinates throughout.  The applied force is ``F (sin a cos b,
sin a sin b, -cos a)`` (3.73) with ``F = 1``; moments are about the peg-frame
origin and, with ``F = 1``, are the thesis's ``M/F`` (a length, in the spec's
*display* units when the inputs are).  Contact ``i`` at ``R_i`` pushes the peg
with ``f_i N_i + (mu f_i + delta) v_i`` (3.67-3.69): ``N_i`` the unit normal
into the peg (for an edge-corner contact ``n_a sin phi + n_b cos phi``, 3.70),
``v_i`` the unit velocity of the hole-fixed contact point relative to the peg,
``delta`` the common infinitesimal departure of 3.66.  Equilibrium (3.71, 3.72)
is ``W + A f + delta d = 0`` with ``W = (F, M)``, ``A`` the 6 x n matrix of
columns ``(N_i + mu v_i, R_i x (N_i + mu v_i))`` and ``d = (sum v_i,
sum R_i x v_i)``.

Two formulations, always reported side by side
----------------------------------------------
(a) :func:`thesis_regions` - the thesis's (MACSYMA frchbl/Case files): solve
    ``n`` of the six rows (the force rows first) for ``f``; each remaining row
    ``j`` then gives its own ``delta_j = -(W_j - G_j)/h_j``.  ``f_i >= 0`` at
    ``delta = 0`` are the breaking-contact curves in the (alpha, beta) plane;
    ``W_j = G_j`` are the sliding surfaces, sliding (``delta_j >= 0``) below
    them where ``h_j > 0`` and above where ``h_j < 0``.  With three force
    unknowns ``G_j(alpha, beta) = aa sin a sin b + bb sin a cos b + cc cos a``.
    With more unknowns than three, moment rows are eliminated too and the
    remaining surfaces are cross-sections at given values of those moments
    (§3.5.2; edge-corner contacts are sectioned by their ``phi``).
(b) :func:`lp_check` - linear programming (HiGHS): (i) are all six equations
    consistent with one ``delta >= 0`` and ``f >= 0``?  (ii) static hold: can
    the contacts hold the wrench with every force inside its friction cone
    (linearised cones, inscribed and circumscribed, so the answer is
    ``yes``/``no``/``uncertain``)?  If so the peg may stick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linprog

from contacts.errors import InputError, MechanicsError
from contacts.spatial.contact_frames import check_phi, contact_frames, motion
from contacts.spatial.kinematics import Pose

ROW_NAMES = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


@dataclass(frozen=True)
class StaticsState:
    """Everything the statics need: points, normals, unit velocities, mu (peg frame).

    ``normals[i]`` is a 3-vector or, for an edge-corner contact, the pair
    ``(n_a, n_b)``; ``phi[i]`` is then its angle (3.70).  ``points`` in display
    units if moments are to come out in display units.
    """

    points: np.ndarray  # n x 3
    normals: tuple
    velocities: np.ndarray  # n x 3, unit
    mu: float
    phi: tuple = ()
    labels: tuple = ()

    def __post_init__(self):
        n = len(self.points)
        if len(self.normals) != n or len(self.velocities) != n:
            raise InputError("state", n, "points, normals and velocities must have equal counts")
        phi = tuple(self.phi) + (None,) * (n - len(self.phi))
        object.__setattr__(self, "phi", phi)
        for i, nm in enumerate(self.normals):
            if isinstance(nm, tuple):
                check_phi(phi[i], i)
        if not self.labels:
            object.__setattr__(self, "labels", tuple(f"f{i + 1}" for i in range(n)))

    @property
    def n(self) -> int:
        return len(self.points)

    def effective_normals(self) -> np.ndarray:
        out = []
        for i, nm in enumerate(self.normals):
            if isinstance(nm, tuple):
                p = check_phi(self.phi[i], i)
                out.append(nm[0] * math.sin(p) + nm[1] * math.cos(p))
            else:
                out.append(np.asarray(nm, float))
        return np.array(out)

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """``A`` (6 x n) and ``d`` (6,) of ``W + A f + delta d = 0``."""
        N = self.effective_normals()
        V = np.asarray(self.velocities, float)
        R = np.asarray(self.points, float)
        Wc = N + self.mu * V
        A = np.vstack([Wc.T, np.cross(R, Wc).T])
        d = np.concatenate([V.sum(axis=0), np.cross(R, V).sum(axis=0)])
        return A, d


def statics_state(pose: Pose, rates: dict, phi: dict | None = None, *,
                  display_units: bool = True) -> StaticsState:
    """Build a :class:`StaticsState` from a pose, prescribed rates and corner angles.

    ``phi`` maps contact indices (0-based) of edge-corner contacts to their
    angle.  Points are in the spec's display units when ``display_units``, so
    that moments per unit force come out as the thesis's ``M/F`` in inches.
    """
    frames = contact_frames(pose)
    mot = motion(pose, rates)
    phi = dict(phi or {})
    scale = pose.config.spec.scale if display_units else 1.0
    normals, phis = [], []
    for fr in frames:
        if fr.normals is not None:
            normals.append(fr.normals)
            if fr.index not in phi:
                raise InputError(f"phi{fr.index + 1}", None,
                                 f"contact {fr.index + 1} is an edge-corner contact; give its phi")
            phis.append(check_phi(phi[fr.index], fr.index))
        else:
            normals.append(fr.normal)
            phis.append(None)
    extra = set(phi) - {fr.index for fr in frames if fr.normals is not None}
    if extra:
        raise InputError("phi", sorted(i + 1 for i in extra), "only edge-corner contacts have phi")
    return StaticsState(np.array([f.point for f in frames]) / scale, tuple(normals),
                        mot.unit_velocities, pose.config.spec.mu, tuple(phis))


def force_direction(alpha, beta) -> np.ndarray:
    """Unit applied force of 3.73, shape (3, ...)."""
    alpha, beta = np.asarray(alpha, float), np.asarray(beta, float)
    return np.stack([np.sin(alpha) * np.cos(beta), np.sin(alpha) * np.sin(beta), -np.cos(alpha)])


# --------------------------------------------------------------------------- (a)
@dataclass(frozen=True)
class Surface:
    """A sliding boundary ``W_row = G(alpha, beta[, sectioned moments])``.

    ``coeff`` gives ``G`` as a linear form in ``W_E`` (the eliminated rows);
    for the thesis's three-contact cases ``aa, bb, cc`` are the coefficients of
    ``sin a sin b``, ``sin a cos b``, ``cos a`` (intsect file).  Sliding
    (``delta >= 0``) is ``below`` the surface when ``h > 0`` (as MACSYMA's sign
    test reports it) and above when ``h < 0``.
    """

    row: str
    coeff: dict[str, float]
    h: float
    section: dict[str, float] = field(default_factory=dict)

    @property
    def sliding_side(self) -> str:
        return "below" if self.h > 0 else "above"

    @property
    def thesis_coefficients(self) -> tuple[float, float, float]:
        """(aa, bb, cc) of ``aa sin a sin b + bb sin a cos b + cc cos a``."""
        return (self.coeff.get("Fy", 0.0), self.coeff.get("Fx", 0.0), -self.coeff.get("Fz", 0.0))

    def value(self, alpha, beta) -> np.ndarray:
        F = force_direction(alpha, beta)
        out = np.zeros(np.shape(F[0]))
        for k, c in self.coeff.items():
            if k in ("Fx", "Fy", "Fz"):
                out = out + c * F[("Fx", "Fy", "Fz").index(k)]
            else:
                out = out + c * self.section[k]
        return out


@dataclass(frozen=True)
class ThesisRegions:
    """Formulation (a) of a state on an (alpha, beta) grid."""

    alpha: np.ndarray
    beta: np.ndarray
    eliminated: tuple[str, ...]
    forces: np.ndarray  # n x grid, f_i at delta = 0
    force_coeff: np.ndarray  # n x 3: f_i = force_coeff[i] . F (F = 1)
    surfaces: tuple[Surface, ...]
    values: dict[str, np.ndarray]  # G_j on the grid
    labels: tuple[str, ...]

    @property
    def contact_kept(self) -> np.ndarray:
        """Grid mask: every f_i >= 0 (no contact breaks)."""
        return np.all(self.forces >= 0, axis=0)

    def sliding(self, row: str, value) -> np.ndarray:
        """Grid mask: ``W_row = value`` is on the sliding side (delta_j >= 0)."""
        s = next(s for s in self.surfaces if s.row == row)
        diff = np.asarray(value) - self.values[row]
        return diff <= 0 if s.h > 0 else diff >= 0

    def breaking_curve(self, i: int, beta) -> np.ndarray:
        """alpha on the curve f_i = 0 at each beta, in (-pi/2, pi/2] (NaN-free: inf if none)."""
        kx, ky, kz = self.force_coeff[i]
        beta = np.asarray(beta, float)
        den = kx * np.cos(beta) + ky * np.sin(beta)
        # f = sin a (kx cos b + ky sin b) - kz cos a = 0
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(np.abs(den) > 1e-15, np.arctan(kz / np.where(den == 0, 1, den)),
                            np.pi / 2)


def _eliminate(A: np.ndarray) -> tuple[list[int], list[int]]:
    n = A.shape[1]
    rows: list[int] = []
    for r in range(6):
        trial = rows + [r]
        if np.linalg.matrix_rank(A[trial], tol=1e-10 * max(1.0, np.abs(A).max())) == len(trial):
            rows = trial
        if len(rows) == n:
            break
    if len(rows) < n:
        raise MechanicsError("the contact forces are linearly dependent (statically "
                             "indeterminate): formulation (a) cannot solve for them")
    return rows, [r for r in range(6) if r not in rows]


def thesis_regions(state: StaticsState, alpha, beta, section: dict | None = None
                   ) -> ThesisRegions:
    """Formulation (a), vectorised over any (alpha, beta) arrays (broadcast together).

    ``section`` gives values of eliminated moment rows (needed only when the
    state has more than three force unknowns, e.g. four contacts without
    corners), keyed ``"Mx"``, ``"My"``, ``"Mz"`` (per unit force).
    """
    if state.n > 6:
        raise MechanicsError(f"{state.n} force unknowns exceed the six equilibrium equations")
    A, d = state.matrices()
    E, rest = _eliminate(A)
    AE_inv = np.linalg.inv(A[E])
    elim = tuple(ROW_NAMES[r] for r in E)
    section = dict(section or {})
    need = [r for r in elim if r.startswith("M")]
    missing = [r for r in need if r not in section]
    if missing:
        raise InputError("section", sorted(section), f"this state eliminates {', '.join(need)}: "
                         "give their values (a cross-section, §3.5.2)")
    alpha, beta = np.broadcast_arrays(np.asarray(alpha, float), np.asarray(beta, float))
    F = force_direction(alpha, beta)

    def W_E(grid_shape):
        out = []
        for r in elim:
            if r.startswith("F"):
                out.append(F[("Fx", "Fy", "Fz").index(r)])
            else:
                out.append(np.full(grid_shape, float(section[r])))
        return np.stack(out)

    WE = W_E(alpha.shape)
    forces = -np.tensordot(AE_inv, WE, axes=1)
    # f_i as a linear form of F (only meaningful when force rows are eliminated)
    fcoeff = np.zeros((state.n, 3))
    for k, r in enumerate(elim):
        if r.startswith("F"):
            fcoeff[:, ("Fx", "Fy", "Fz").index(r)] = -AE_inv[:, k]
    surfaces, values = [], {}
    for j in rest:
        P = A[j] @ AE_inv
        h = float(d[j] - P @ d[E])
        if abs(h) < 1e-12:
            raise MechanicsError(f"{ROW_NAMES[j]}: delta drops out of this row; its sliding "
                                 "side is undefined")
        coeff = {r: float(p) for r, p in zip(elim, P, strict=False)}
        s = Surface(ROW_NAMES[j], coeff, h, {r: float(section[r]) for r in need})
        surfaces.append(s)
        values[ROW_NAMES[j]] = np.tensordot(P, WE, axes=1)
    return ThesisRegions(alpha, beta, elim, forces, fcoeff, tuple(surfaces), values,
                         state.labels)


def thesis_point(state: StaticsState, alpha: float, beta: float, moments) -> dict:
    """Formulation (a) at one wrench: forces at delta=0, per-row delta_j and sides."""
    names = ("Mx", "My", "Mz")
    reg = thesis_regions(state, alpha, beta,
                         {k: v for k, v in zip(names, moments, strict=False)})
    W = dict(zip(ROW_NAMES, list(force_direction(alpha, beta)) + list(moments), strict=False))
    rows = {}
    for s in reg.surfaces:
        G = float(reg.values[s.row])
        delta = -(W[s.row] - G) / s.h
        rows[s.row] = {"surface": G, "value": float(W[s.row]), "delta": float(delta),
                       "sliding": bool(delta >= 0), "sliding_side": s.sliding_side}
    forces = [float(f) for f in np.atleast_1d(reg.forces.reshape(state.n, -1)[:, 0])]
    return {"forces": dict(zip(state.labels, forces, strict=False)),
            "contacts_kept": bool(all(f >= 0 for f in forces)),
            "rows": rows,
            "slides": bool(all(r["sliding"] for r in rows.values())),
            "consistent": _consistent(rows)}


def _consistent(rows: dict, tol: float = 1e-9) -> bool:
    ds = [r["delta"] for r in rows.values()]
    return bool(ds and max(ds) - min(ds) <= tol * max(1.0, max(abs(x) for x in ds)))


# --------------------------------------------------------------------------- (b)
@dataclass(frozen=True)
class LPResult:
    consistent: bool  # (i): all six equations with one delta >= 0, f >= 0
    residual: float  # (i): least L1 equation residual
    forces: dict[str, float]
    delta: float
    hold: str  # (ii): "yes" | "no" | "uncertain"
    hold_residual_inner: float
    hold_residual_outer: float


def _lp_min_residual(G: np.ndarray, rhs: np.ndarray) -> tuple[float, np.ndarray]:
    # min sum(s+ + s-) s.t. G y + s+ - s- = rhs, y, s >= 0: residual 0 iff feasible.
    m, k = G.shape
    c = np.concatenate([np.zeros(k), np.ones(2 * m)])
    Aeq = np.hstack([G, np.eye(m), -np.eye(m)])
    res = linprog(c, A_eq=Aeq, b_eq=rhs, bounds=[(0, None)] * (k + 2 * m), method="highs")
    if res.status != 0:
        raise MechanicsError(f"linear program failed: {res.message}")
    return float(res.fun), res.x[:k]


def _cone_generators(n: np.ndarray, mu: float, k: int, outer: bool) -> np.ndarray:
    t1 = np.cross(n, [1.0, 0, 0])
    if np.linalg.norm(t1) < 0.5:
        t1 = np.cross(n, [0, 1.0, 0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    r = mu / math.cos(math.pi / k) if outer else mu
    th = 2 * math.pi * np.arange(k) / k
    return n[None, :] + r * (np.cos(th)[:, None] * t1 + np.sin(th)[:, None] * t2)


def lp_check(state: StaticsState, wrench, *, facets: int = 16, tol: float = 1e-9,
             hold_only: bool = False) -> LPResult:
    """Formulation (b) at one wrench ``(Fx, Fy, Fz, Mx, My, Mz)`` (peg frame).

    (i) uses the state's normals (edge-corner ``phi`` fixed) and velocities;
    (ii) lets every contact force lie anywhere in its friction cone, an
    edge-corner contact being the two edge contacts of its corner (the
    Minkowski sum of their cones, which contains the thesis's swept cone).

    ``hold_only`` (the hold test of ``check``): (i) is skipped (``consistent`` False,
    ``residual`` inf, no forces, ``delta`` 0), and when the inscribed cones already hold the wrench the
    circumscribed LP is skipped too (``hold_residual_outer`` is then the inner residual,
    an upper bound on it: the outer cones contain the inner ones).
    """
    W = np.asarray(wrench, float).reshape(6)
    if not np.all(np.isfinite(W)):
        raise InputError("wrench", list(W), "must be finite")
    scale = max(1.0, np.abs(W).max())
    if hold_only:
        r1, y, ok = math.inf, np.zeros(len(state.labels) + 1), False
    else:
        A, d = state.matrices()
        r1, y = _lp_min_residual(np.column_stack([A, d]), -W)
        ok = r1 <= tol * scale
    # (ii)
    R = np.asarray(state.points, float)

    def gens(outer):
        cols = []
        for i, nm in enumerate(state.normals):
            for n in (nm if isinstance(nm, tuple) else (nm,)):
                g = _cone_generators(np.asarray(n, float), state.mu, facets, outer)
                cols.append(np.hstack([g, np.cross(R[i], g)]))
        return np.vstack(cols).T

    ri, _ = _lp_min_residual(gens(False), -W)
    if hold_only and ri <= tol * scale:
        ro = ri
    else:
        ro, _ = _lp_min_residual(gens(True), -W)
    hold = "yes" if ri <= tol * scale else ("no" if ro > tol * scale else "uncertain")
    forces = {} if hold_only else dict(zip(state.labels, map(float, y[:-1]), strict=False))
    return LPResult(bool(ok), r1, forces, float(y[-1]), hold, ri, ro)


def wrench_from(alpha: float, beta: float, moments) -> np.ndarray:
    """``(Fx, Fy, Fz, Mx, My, Mz)`` for F = 1 (3.73) and ``M/F``."""
    return np.concatenate([force_direction(alpha, beta), np.asarray(moments, float)])


def evaluate_wrench(state: StaticsState, alpha: float, beta: float, moments) -> dict:
    """Both formulations at one wrench, side by side (never one silently)."""
    a = thesis_point(state, alpha, beta, moments)
    b = lp_check(state, wrench_from(alpha, beta, moments))
    return {"thesis": a,
            "lp": {"consistent": b.consistent, "residual": b.residual, "forces": b.forces,
                   "delta": b.delta, "hold": b.hold}}
