"""The exact damped-Coulomb model of the planar peg, vectorised over the (α, M/F) grid.

This is the planner's default formulation (``--formulation exact``; the
thesis's δ model stays available as ``--formulation thesis``).  It is the
model ``chamferless check`` tests with (:func:`planner.feasibility.check.planar.damped_sliding`,
:func:`planner.feasibility.check.planar.evaluate_state`) and the one the MuJoCo model
integrates: a massless peg moving quasi-statically against a damper,

    W + Σ_i (f_i n_i + g_i τ_i) = C V,

with ``W = (sin α, −cos α, m)`` the applied wrench per unit force at the
force point (peg frame: origin on the axis L above the tip, x right, y up
the axis, moments CCW positive, m = M/F in metres), ``V = (v_x, v_y, ω)`` the
peg's twist at the force point in the peg frame, ``C`` the controller's
damping matrix per unit force (:class:`Admittance`), and at every contact a
normal force ``f_i ≥ 0`` along the normal ``n_i`` (force of the hole on the
peg) and a friction force ``g_i`` along the tangent ``τ_i``: either sliding
(``g_i = ∓μ f_i`` opposite the contact's sliding velocity) or sticking
(contact point at rest, ``|g_i| ≤ μ f_i``).  Every contact keeps zero normal
velocity.  For a given mode the solution is linear in W, so a state's modes
are solved once and evaluated on the whole grid by one matrix product.

A state's *admissible region* (issue 10) is the set of wrenches for which

* the damped Coulomb mode keeps every planned contact with normal force at
  least ``contact_margin`` (per unit applied force);
* the peg moves toward the goal (:data:`MOTIONS`: tilt falling, turning
  upright about a rim corner without its far corner closing on the far
  wall, or going deeper without the tilt growing);
* the hold LP (:func:`contacts.planar.statics.static_hold`, here in its
  closed form :func:`contacts.planar.statics.hold_cone`) cannot hold the peg.

Each test gives a dimensionless margin (forces per unit applied force,
speeds per free speed ``F/c``, rotation rates times ``L + d``, the hold
test's escape value with moments divided by ``L + d``); the state's margin is
the smallest, admissible where it is > 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from contacts.planar.model import PlanarContact
from contacts.spec import PlanarSpec

MOTIONS = ("tilt-down", "turn-upright", "push", "slide-toward-hole", "slide-down-face",
           "slide-along-bottom")


def _cross(p, v) -> float:
    return float(p[0] * v[1] - p[1] * v[0])


# ----------------------------------------------------------------------------- admittance
@dataclass(frozen=True)
class Admittance:
    """The robot controller's damping, per unit translational damping coefficient.

    ``C = diag(1, 1, ℓ²)`` at the compliance centre, a point on the peg axis
    ``centre`` metres above the force point (peg-frame y).  ``ℓ`` is the
    rotational damping length (m): rotating at ω costs the same damping force
    as translating at ℓ·ω.  The default, ℓ = L + d at the force point, is the
    metric the MuJoCo model damps with (:func:`planner.feasibility.check.planar.damping_metric`).
    """

    length: float
    centre: float = 0.0

    def matrix(self) -> np.ndarray:
        """C at the force point: Tᵀ diag(1, 1, ℓ²) T, T the twist transfer to the centre."""
        T = np.array([[1.0, 0.0, -self.centre], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        return T.T @ np.diag([1.0, 1.0, self.length ** 2]) @ T


def admittance_from_spec(spec: PlanarSpec, length: float | None = None) -> Admittance:
    """Spec section ``controller:`` (lengths in the spec's unit).

    ``rotational_damping_length`` (default L + d) and ``compliance_centre``:
    height of the compliance centre above the peg's tip (default L, the force
    point).  ``length`` overrides the damping length (metres), for the
    admittance-range study.
    """
    from contacts.controller import controller_values

    vals = controller_values(spec)
    ell = vals.get("rotational_damping_length", spec.L + spec.d) if length is None else length
    centre = vals.get("compliance_centre", spec.L) - spec.L
    return Admittance(ell, centre)


# ----------------------------------------------------------------------------- states
@dataclass(frozen=True)
class ExactState:
    """A contact state for the exact model (peg frame, metres).

    ``signed_tilt`` is the CCW tilt of the peg in the hole frame (unprimed
    configurations: −θ).  ``far`` is, for one-contact states on a rim corner,
    (peg-frame point of the far bottom corner, x′ of the far wall, +1 if the
    wall is left of it): its clearance from that wall is what must not
    close while the peg turns upright.  ``face_axis`` is the peg-frame unit
    vector along the face a rim corner touches (for the contact height rate).
    """

    name: str
    label: str
    signed_tilt: float
    contacts: tuple[PlanarContact, ...]
    far: tuple | None = None
    bottom: tuple = ()

    @property
    def tilt(self) -> float:
        return abs(self.signed_tilt)


def state_from_planar(st, spec: PlanarSpec, name: str | None = None) -> ExactState:
    """An :class:`ExactState` from a :class:`contacts.planar.PlanarState`.

    For configuration 2 (FR on CR; 2' mirrored) the far-side clearance that must
    not close while the peg turns upright about the rim corner: above the
    corner-crossing tilt θc the bottom face over the other rim corner CL (the
    peg must rise off it: 3 → 2 breaks the FB/CL contact), below θc the far
    bottom corner VL against the far wall WL (entering 5 there is the wedging
    zone).
    """
    from contacts.planar.model import corner_crossing_tilt

    d, L = spec.d, spec.L
    vl, vr = np.array([-d / 2, -L]), np.array([d / 2, -L])
    far = None
    base = st.label.rstrip("'")
    primed = st.label.endswith("'")
    if base == "2":
        Q = _rot(st.pose[2])
        origin = np.array(st.pose[:2])
        mir = -1.0 if primed else 1.0
        if st.tilt >= corner_crossing_tilt(spec):
            corner = np.array([spec.D if primed else 0.0, 0.0])
            p = Q.T @ (corner - origin)  # the peg-frame point of FB above the far rim corner
            far = (p, Q @ np.array([0.0, 1.0]))
        else:
            far = (vr if primed else vl, np.array([mir, 0.0]))
    tag = name or (f"{st.label}@{st.tilt:.6g}" + ("" if st.parameter is None
                                                 else f",{spec.to_display(st.parameter):.6g}"))
    return ExactState(tag, st.label, float(st.pose[2]), tuple(st.contacts), far, (vl, vr))


def flat_state(spec: PlanarSpec, side: str, depth: float) -> ExactState:
    """The peg upright against one wall of the hole, its face flat on it from the rim corner
    down to its bottom corner at ``depth`` below the rim (plane-plane contact, modelled by
    its two end contacts: the rim corner on the face and the bottom corner on the wall)."""
    d, L = spec.d, spec.L
    sgn = 1.0 if side == "R" else -1.0
    n = np.array([-sgn, 0.0])  # the wall pushes the peg away from it
    t = np.array([0.0, 1.0])  # friction up: the peg slides down
    cts = (PlanarContact(f"F{side}-C{side}", np.array([sgn * d / 2, -L + depth]), n, t),
           PlanarContact(f"V{side}-W{side}", np.array([sgn * d / 2, -L]), n, t))
    return ExactState(f"flat-{side}@{spec.to_display(depth):.6g}", f"flat-{side}", 0.0, cts, None,
                      (np.array([-d / 2, -L]), np.array([d / 2, -L])))


# ----------------------------------------------------------------------------- modes
def _J(p) -> np.ndarray:
    """Velocity of peg point p (peg frame) from the twist V at the origin: v = J V."""
    return np.array([[1.0, 0.0, -p[1]], [0.0, 1.0, p[0]]])


def _wrench(p, v) -> np.ndarray:
    return np.array([v[0], v[1], _cross(p, v)])


@dataclass(frozen=True)
class Mode:
    """One Coulomb mode: unknowns x = K W (K: n_unknowns × 3); twist V = x[-3:]."""

    kind: str  # "slide" | "stick"
    senses: tuple[int, ...]  # friction sense per contact (+1: along the contact's tangent)
    K: np.ndarray


def modes(state: ExactState, mu: float, C: np.ndarray) -> list[Mode]:
    cts = state.contacts
    k = len(cts)
    out = []
    combos = [(s,) for s in (1, -1)] if k == 1 else [(a, b) for a in (1, -1) for b in (1, -1)]
    for senses in combos:
        A = np.zeros((3 + k, k + 3))
        for i, (c, s) in enumerate(zip(cts, senses, strict=True)):
            A[:3, i] = _wrench(c.point, c.normal + mu * s * c.tangent)
            A[3 + i, k:] = c.normal @ _J(c.point)
        A[:3, k:] = -C
        try:
            Ainv = np.linalg.inv(A)
        except np.linalg.LinAlgError:
            continue
        out.append(Mode("slide", senses, -Ainv[:, :3]))
    if k == 1:  # sticking contact: the peg pivots about it
        c = cts[0]
        A = np.zeros((5, 5))
        A[:3, 0] = _wrench(c.point, c.normal)
        A[:3, 1] = _wrench(c.point, c.tangent)
        A[:3, 2:] = -C
        A[3:, 2:] = _J(c.point)
        try:
            out.append(Mode("stick", (0,), -np.linalg.inv(A)[:, :3]))
        except np.linalg.LinAlgError:
            pass
    return out


_MODE_CACHE: dict = {}


def _modes_cached(state: ExactState, mu: float, C: np.ndarray) -> list[Mode]:
    """:func:`modes`, computed once per (state object, μ, C): a plan evaluates the same
    states for many wrench batches.  The cache holds the state, so its id stays its own."""
    key = (id(state), float(mu), C.tobytes())
    hit = _MODE_CACHE.get(key)
    if hit is None or hit[0] is not state:
        if len(_MODE_CACHE) > 20000:
            _MODE_CACHE.clear()
        hit = (state, modes(state, mu, C))
        _MODE_CACHE[key] = hit
    return hit[1]


@dataclass
class ModeResult:
    """The consistent Coulomb mode at every grid wrench (arrays of shape (N,) or (N, k))."""

    found: np.ndarray  # bool: a consistent mode keeping every contact exists
    forces: np.ndarray  # (N, k) normal forces
    twist: np.ndarray  # (N, 3)
    stick_slack: np.ndarray  # μ f − |g| for sticking modes, +inf for sliding
    sliding_speed: np.ndarray  # smallest speed against friction (sliding), +inf for sticking
    kind: np.ndarray  # 0 none, 1 slide, 2 stick


def solve_modes(state: ExactState, mu: float, C: np.ndarray, W: np.ndarray) -> ModeResult:
    """The damped Coulomb mode that keeps every contact of ``state``, for each row of W (N, 3).

    Modes are tried in a fixed order; with damping the consistent mode is unique
    in the cases met here (the tests compare against :func:`planner.feasibility.check.planar.damped_sliding`).
    """
    N = len(W)
    k = len(state.contacts)
    found = np.zeros(N, bool)
    forces = np.full((N, k), -np.inf)
    twist = np.zeros((N, 3))
    slack = np.full(N, np.inf)
    speed = np.full(N, np.inf)
    kind = np.zeros(N, int)
    for mode in _modes_cached(state, mu, C):
        X = W @ mode.K.T
        V = X[:, -3:]
        if mode.kind == "slide":
            f = X[:, :k]
            sp = np.column_stack([-(s * c.tangent) @ (_J(c.point) @ V.T)
                                  for c, s in zip(state.contacts, mode.senses, strict=True)])
            ok = np.all(f >= 0, axis=1) & np.all(sp > 0, axis=1) & ~found
            forces[ok] = f[ok]
            speed[ok] = sp[ok].min(axis=1)
            kind[ok] = 1
        else:
            f, g = X[:, 0], X[:, 1]
            ok = (f >= 0) & (np.abs(g) <= mu * f) & ~found
            forces[ok, 0] = f[ok]
            slack[ok] = mu * f[ok] - np.abs(g[ok])
            kind[ok] = 2
        twist[ok] = V[ok]
        found |= ok
    return ModeResult(found, forces, twist, slack, speed, kind)


# ----------------------------------------------------------------------------- hold test
HOLD_BOUND = 10.0  # Σ f_i per unit applied force, as contacts.planar.statics.static_hold


def hold_escape(state: ExactState, mu: float, W: np.ndarray, ell: float,
                bound: float = HOLD_BOUND) -> np.ndarray:
    """How far each wrench of W is from being held; > 0: the hold LP cannot hold it.

    The wrenches the contacts hold with every force in its friction cone and
    Σ f_i ≤ ``bound`` (the LP :func:`contacts.planar.statics.static_hold` with
    its default bound, per unit load: the wrench is normalised to |(F, M/ℓ)| = 1
    first) are −(the polytope spanned by 0 and ``bound`` times the
    friction-cone edge wrenches).  Its facets are computed once per state
    (scipy's Qhull, moments scaled by 1/ℓ so the coordinates are
    dimensionless); the escape value is the largest facet violation, in those
    coordinates.  One contact spans a flat set that holds nothing (+inf).
    """
    from scipy.spatial import ConvexHull, QhullError

    N = len(W)
    if len(state.contacts) < 2:
        return np.full(N, np.inf)
    pts = [np.zeros(3)]
    for c in state.contacts:
        tau = np.array([-c.normal[1], c.normal[0]])
        for sg in (1.0, -1.0):
            v = c.normal + sg * mu * tau
            pts.append(bound * np.array([v[0], v[1], _cross(c.point, v) / ell]))
    try:
        hull = ConvexHull(np.array(pts))
    except QhullError:
        return np.full(N, np.inf)
    X = -np.column_stack([W[:, 0], W[:, 1], W[:, 2] / ell])
    # The bound is per unit *load*: a wrench with a large moment needs proportionally larger
    # forces just to be balanced, so the internal-force bound scales with its norm.
    X = X / np.linalg.norm(X, axis=1, keepdims=True)
    viol = X @ hull.equations[:, :3].T + hull.equations[:, 3]
    return viol.max(axis=1)


# ----------------------------------------------------------------------------- margins
@dataclass(frozen=True)
class Motion:
    """What 'toward the goal' means on a path segment (see :data:`MOTIONS`).

    ``tilt-down``: |tilt| falls (two-point states: the kinematics fixes the rest).
    ``turn-upright``: one contact on a rim corner, |tilt| falls, the contact does
    not slide down the face (the peg does not go deeper toward the wedging zone),
    the contact height falls no faster than ``l_rate`` per radian of tilt, and
    the far bottom corner does not close on the far wall.
    ``push``: the peg's highest bottom corner goes deeper, and a tilted state
    turns back toward upright by at least ``tilt_per_depth`` radians per metre of
    depth (so that it stays below the two-point boundary that closes in with depth);
    with ``tilt_must_fall`` False (a state inside the funnel's inner band) it need
    only go deeper.
    ``slide-toward-hole``: the corner on the top surface slides toward the
    opening (x′ velocity of sign ``toward``), its tilt changing by at most
    ``tilt_per_length`` radians per metre slid.
    ``slide-down-face``: one rim corner on a side face; the peg slides down
    along that face (the contact height grows), its tilt changing by at most
    ``tilt_per_length`` radians per metre slid — the drop from configuration 1
    into 3 once the low corner has passed the rim corner.
    ``slide-along-bottom``: one rim corner on the bottom face (configuration 4, CL on
    FB); the peg slides over it along its own x (material velocity at the contact of
    sign ``toward``), sliding not sticking, its tilt changing by at most
    ``tilt_per_length`` radians per metre slid -- back into configuration 3 from a
    peg that is left of it (a start of the box, or a slide that ran on past its switch).
    """

    kind: str
    l_rate: float = math.inf  # metres of contact height per radian of tilt
    toward: float = 0.0  # slide-toward-hole: +1 toward larger x′
    tilt_per_depth: float = 0.0  # push: the tilt must fall at least this fast per metre of depth
    tilt_per_length: float = math.inf  # slides: largest tilt change per metre slid
    # push: False inside the funnel's inner band (|tilt| at most the band), where the peg need
    # only go deeper: the tilt falls at the band's edge, so it cannot leave the band
    tilt_must_fall: bool = True
    # push: the depth must grow at least this fast, per free speed F/c (0: only that it grows)
    min_speed: float = 0.0
    # a face-on-wall state modelled by two end contacts: either may break (the peg then leans
    # into a one-contact state, certified on its own); where both hold it must go deeper
    contacts_may_break: bool = False

    def __post_init__(self):
        if self.kind not in MOTIONS:
            raise ValueError(f"unknown motion {self.kind!r}")


def _rot(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def _progress_terms(state: ExactState, motion: Motion, res: ModeResult, V: np.ndarray,
                    Q: np.ndarray, tilt_rate: np.ndarray, ell: float) -> list[np.ndarray]:
    """The progress test's terms for ``motion`` (its margin is the smallest), per wrench."""
    progress_terms = []
    if motion.kind == "tilt-down":
        progress_terms.append(-tilt_rate)
        progress_terms.append(np.where(res.kind == 1, res.sliding_speed, res.stick_slack))
    elif motion.kind == "turn-upright":
        c = state.contacts[0]
        vp = V @ _J(c.point).T  # material velocity at the contact, peg frame
        face = np.array([0.0, 1.0])
        l_dot = -(vp @ face)  # the contact point moves opposite to the material along the face
        progress_terms.append(-tilt_rate)
        progress_terms.append(np.where(res.kind == 2, res.stick_slack, res.sliding_speed))
        if math.isfinite(motion.l_rate):
            progress_terms.append(l_dot + motion.l_rate / ell * np.abs(tilt_rate))
        if state.far is not None:
            p, away = state.far
            vfar = (V @ _J(p).T) @ Q.T  # hole frame
            progress_terms.append(vfar @ away)
    elif motion.kind == "push":
        hi = max(state.bottom, key=lambda p: float((Q @ p)[1])) if state.bottom else np.zeros(2)
        vhi = (V @ _J(hi).T) @ Q.T
        progress_terms.append(-vhi[:, 1] - motion.min_speed)
        if state.tilt > 1e-12 and motion.tilt_must_fall:
            # The tilt must fall fast enough per unit depth to stay under the two-point
            # (wedging) boundary, which closes in as the peg goes deeper.
            progress_terms.append(-tilt_rate - motion.tilt_per_depth * ell * np.maximum(-vhi[:, 1], 0.0))
    elif motion.kind == "slide-toward-hole":
        c = state.contacts[0]
        vc = (V @ _J(c.point).T) @ Q.T
        progress_terms.append(motion.toward * vc[:, 0])
        progress_terms.append(np.where(res.kind == 1, res.sliding_speed, -1.0))
        if math.isfinite(motion.tilt_per_length):
            progress_terms.append(motion.tilt_per_length * ell * np.abs(vc[:, 0]) - np.abs(tilt_rate))
    elif motion.kind == "slide-along-bottom":
        c = state.contacts[0]
        vx = (V @ _J(c.point).T)[:, 0]  # material velocity at the contact along the peg's x
        progress_terms.append(motion.toward * vx)
        progress_terms.append(np.where(res.kind == 1, res.sliding_speed, -1.0))
        if math.isfinite(motion.tilt_per_length):
            progress_terms.append(motion.tilt_per_length * ell * np.abs(vx) - np.abs(tilt_rate))
    else:  # slide-down-face
        c = state.contacts[0]
        vp = V @ _J(c.point).T  # material velocity at the contact, peg frame (face along y)
        l_dot = -vp[:, 1]  # the contact point climbs the face as the peg slides down it
        progress_terms.append(l_dot)
        progress_terms.append(np.where(res.kind == 1, res.sliding_speed, -1.0))
        if math.isfinite(motion.tilt_per_length):
            progress_terms.append(motion.tilt_per_length * ell * np.abs(l_dot) - np.abs(tilt_rate))
    return progress_terms


def contact_term(res: ModeResult, contact_margin: float) -> np.ndarray:
    """The contact test's margin per wrench: the smallest normal force less ``contact_margin``
    in the mode that keeps every contact (−1 where none does)."""
    return np.where(res.found, res.forces.min(axis=1) - contact_margin, -1.0)


def state_margin(state: ExactState, motion: Motion, spec: PlanarSpec, adm: Admittance,
                 W: np.ndarray, contact_margin: float, detail: bool = False,
                 hold_bound: float = HOLD_BOUND):
    """Smallest dimensionless margin of the three tests at every wrench of W (N, 3).

    Returns an (N,) array (> 0: admissible); with ``detail`` also a dict of the
    per-test margins (contact, progress, no_hold).
    """
    ell = spec.L + spec.d  # normalising length, fixed by the parts (not the controller)
    res = solve_modes(state, spec.mu, adm.matrix(), W)
    V = res.twist
    contact = contact_term(res, contact_margin)
    Q = _rot(state.signed_tilt)
    sgn = -1.0 if state.signed_tilt < 0 else 1.0
    tilt_rate = sgn * V[:, 2] * ell  # d|tilt|/dt · ℓ
    progress_terms = _progress_terms(state, motion, res, V, Q, tilt_rate, ell)
    progress = np.minimum.reduce(progress_terms)
    progress = np.where(res.found, progress, -1.0)
    if motion.contacts_may_break:
        kept = res.found & (contact >= 0)
        contact = np.full(len(W), np.inf)
        progress = np.where(kept, progress, np.inf)
    no_hold = hold_escape(state, spec.mu, W, ell, hold_bound)
    total = np.minimum(np.minimum(contact, progress), no_hold)
    if detail:
        return total, {"contact": contact, "progress": progress, "no_hold": no_hold,
                       "mode": res.kind}
    return total


# ----------------------------------------------------------------------------- grid
@dataclass(frozen=True)
class Grid:
    """The (α, m) grid: α in radians, m = M/F in metres; W rows (sin α, −cos α, m)."""

    alpha: np.ndarray
    m: np.ndarray

    @staticmethod
    def make(m_limit: float, n_alpha: int = 161, n_m: int = 161, alpha_limit: float = 1.45) -> Grid:
        return Grid(np.linspace(-alpha_limit, alpha_limit, n_alpha), np.linspace(-m_limit, m_limit, n_m))

    def wrenches(self) -> np.ndarray:
        A, M = np.meshgrid(self.alpha, self.m, indexing="ij")
        return np.column_stack([np.sin(A).ravel(), -np.cos(A).ravel(), M.ravel()])

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.alpha), len(self.m))


def wrench_rows(alpha, m) -> np.ndarray:
    alpha = np.atleast_1d(np.asarray(alpha, float))
    m = np.broadcast_to(np.asarray(m, float), alpha.shape)
    return np.column_stack([np.sin(alpha), -np.cos(alpha), m])
