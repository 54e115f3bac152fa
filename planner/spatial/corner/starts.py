"""The start is the planner's choice: corner-first start families and the corner pivot.

A *corner-first* start leans the peg along the hole's diagonal toward one hole
corner ``c`` (its top over the corner), tilted ``tilt`` rad from upright, with
the peg's low bottom corner inside the opening at ``offset`` from both walls
of that corner and the side edge through it (SE) touching the hole corner: the
one-contact configuration ``SE/C`` (an edge-corner contact, 4 DOF).  Family
parameters: the corner (4), the tilt and the offset.

World frame = the hole frame (origin at C00, opening [0, l'] x [0, w'] at
z = 0, z up), a pose is ``(p, R)``: ``p`` the force point (metres), ``R``
the peg axes as columns; thesis angles and ``R0`` follow from ``C = R^T``,
``R0 = -C p`` (:mod:`contacts.spatial.kinematics`).

**The pivot** (first step).  The wrench is the rule of
:class:`planner.policy.pose.PoseRule`: a force tilted ``alpha`` from straight
down toward the lean direction (into the corner) and an upright-turning moment
``m_right``.  Its mechanics are certified with the complementarity damped
Coulomb mode (:func:`contacts.spatial.coulomb.pose_mode`) at poses along the
pivot (the peg turned about the contact point from the start tilt down to the
switch tilt) and at the corners of the uncertainty box (lean direction turned
by +-the orientation uncertainty, yaw +-the orientation uncertainty).  Each
pose must

* keep the SE/C contact (normal-force total >= 0, no separation);
* not slide down the corner: the edge sticks (friction slack
  ``mu (g_a + g_b) - |f_t|``) or slides up (the corner moves toward the low
  corner) -- sliding down puts the low corner deeper while the peg is still
  tilted, where it wedges against the far wall;
* turn the peg upright: the angular velocity about ``unit(a x e_z)`` > 0.

The margin of a pose is the smallest of: the normal force, the friction slack
(or upward slide speed), the righting rate x the damping length; all per unit
force.  A rule's margin is its worst pose's.

Rules are compared per unit *wrench*, ``margin / |W|`` with
``|W| = sqrt(|F|^2 + |M|^2 / l^2)`` in the damping metric (``l`` the damping
length): the damped Coulomb mode is positively homogeneous of degree one in the
wrench, so per unit force a larger moment is simply a larger wrench, and the margin
grows without bound with it (measured on thesis-3d: 0.25 at M = 1.5 L, 1.2 at 12 L,
force angle 1 rad).  Per unit wrench it has a maximum (thesis-3d: near M = 2.8 L at
1 rad).  A start's margin is its best rule's; the family with the largest margin per
unit wrench is chosen.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from contacts.errors import MechanicsError
from contacts.spatial.coulomb import pose_mode
from contacts.spatial.kinematics import build_configuration, solve_pose
from contacts.spec import SpatialSpec
from planner.policy.pose import UP, PoseRule

# hole corner -> (x side, y side, peg side edge through the low corner)
CORNERS = {"C00": (-1, -1, "SE--"), "Cl0": (1, -1, "SE+-"), "C0w": (-1, 1, "SE-+"),
           "Clw": (1, 1, "SE++")}
TILTS = (0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
OFFSETS = (1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0)  # x the position uncertainty (at least the clearance)
# The pivot is certified down to this tilt (rad), where the strategy switches to the re-aim.
PIVOT_END_TILT = 0.05
KEEP = 4  # families with the best landing fraction whose pivot is certified
ALPHAS = tuple(np.round(np.linspace(0.1, 1.3, 13), 3))
MOMENTS = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0)  # x L


def axis_rotation(axis, angle: float) -> np.ndarray:
    k = np.asarray(axis, float)
    k = k / np.linalg.norm(k)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def thesis_angles(R: np.ndarray) -> tuple[float, float, float]:
    """(tx, ty, tz) with ``rpy_matrix(tx, ty, tz) = R^T``."""
    C = R.T
    ty = -math.asin(max(-1.0, min(1.0, C[2, 0])))
    return math.atan2(C[2, 1], C[2, 2]), ty, math.atan2(C[1, 0], C[0, 0])


@dataclass(frozen=True)
class CornerStart:
    corner: str
    tilt: float  # rad
    offset: float  # m, low corner from both walls
    yaw: float = 0.0  # rad about the vertical
    lean_turn: float = 0.0  # rad: lean direction turned from the diagonal

    def configuration(self) -> str:
        return f"{CORNERS[self.corner][2]}/{self.corner}"

    def pose(self, spec: SpatialSpec) -> tuple[np.ndarray, np.ndarray, float]:
        """World pose (p, R) and the contact parameter (distance of the corner from the
        low corner along the side edge, m) with the side edge through the hole corner."""
        sx, sy, _ = CORNERS[self.corner]
        lean = axis_rotation(UP, self.lean_turn) @ np.array([sx, sy, 0.0]) / math.sqrt(2)
        R = axis_rotation(np.cross(UP, lean), self.tilt) @ axis_rotation(UP, self.yaw)
        c = np.array([0.0 if sx < 0 else spec.lp, 0.0 if sy < 0 else spec.wp, 0.0])
        v_loc = np.array([sx * spec.l / 2, sy * spec.w / 2, -spec.L])
        a = R[:, 2]
        # low corner V = c + off (-sx, -sy) horizontally; the edge V + t a meets c.
        vh = c[:2] - self.offset * np.array([sx, sy])
        # t a_h = c_h - V_h  (least squares: exact on the diagonal, nearest otherwise)
        ah = a[:2]
        t = float(ah @ (c[:2] - vh) / (ah @ ah))
        V = np.array([*vh, -t * a[2]])
        V[:2] = c[:2] - t * ah
        p = V - R @ v_loc
        return p, R, t


def pivot_configuration(spec: SpatialSpec, corner: str):
    return build_configuration(((CORNERS[corner][2], corner),), spec)


def config_pose(spec: SpatialSpec, corner: str, R: np.ndarray, t: float):
    """The kinematics pose of SE/C at rotation ``R`` with the corner ``t`` up the edge."""
    cfg = pivot_configuration(spec, corner)
    tx, ty, tz = thesis_angles(R)
    ind = {"tx": tx, "ty": ty, "tz": tz, cfg.unknowns[6]: t}
    return solve_pose(cfg, independent=ind)


def pivot_rotations(spec: SpatialSpec, start: CornerStart, unc: float,
                    switch_tilt: float = PIVOT_END_TILT, n: int = 3) -> list[tuple[float, np.ndarray]]:
    """(tilt, R) along the pivot (:func:`pivot_poses`), before the kinematics solves each."""
    out = []
    box = ((0.0, 0.0), (-unc, -unc), (-unc, unc), (unc, -unc), (unc, unc))
    for k, tilt in enumerate(np.linspace(start.tilt, max(switch_tilt, 0.02), n)):
        # A yawed peg does not fit upright in the hole (yaw x size > clearance): the pivot
        # itself must remove the yaw, so yaw is perturbed at the start tilt only and the
        # lean direction all along.
        for dl, dy in (box if k == 0 else ((0.0, 0.0), (-unc, 0.0), (unc, 0.0))):
            _, R, _ = CornerStart(start.corner, float(tilt), start.offset, dy, dl).pose(spec)
            out.append((float(tilt), R))
    return out


def pivot_poses(spec: SpatialSpec, start: CornerStart, unc: float,
                switch_tilt: float = PIVOT_END_TILT,
                n: int = 3) -> list:
    """(R, kinematics pose) along the pivot: the tilt from the start's down to the switch
    tilt about the fixed contact point; at the start tilt nominal and at the four corners
    of the (lean direction, yaw) uncertainty box, further down nominal and with the lean
    direction turned by +-unc.  Raises MechanicsError if one is invalid."""
    _, _, t = start.pose(spec)
    return [(R, config_pose(spec, start.corner, R, t))
            for _, R in pivot_rotations(spec, start, unc, switch_tilt, n)]


def pose_margin(spec: SpatialSpec, pose, R: np.ndarray, rule: PoseRule, C: np.ndarray,
                righting: bool = True) -> dict | None:
    """The exact-model margin terms at one pose under ``rule`` (module docstring; per unit
    force, the spec's display length), for any contacts: ``normal`` the smallest
    normal-force total, ``edge`` each edge-corner contact's friction slack (sticking) or
    upward slide speed (inf without one), ``righting`` the upright-turning rate x the
    damping length (when asked and the peg is not upright), and ``margin`` the smallest.
    None if a contact breaks."""
    sc = spec.scale
    f, m = rule.wrench(R)
    mode = pose_mode(pose, np.concatenate([f, m / sc]), C, sc)
    if any(c.state == "break" for c in mode.contacts):
        return None
    out = {"normal": min(float(c.normal_forces.sum()) for c in mode.contacts),
           "edge": math.inf}
    for mc, c in zip(mode.contacts, pose.config.contacts, strict=True):
        if c.kind == "edge-corner":
            out["edge"] = min(out["edge"], spec.mu * float(mc.normal_forces.sum())
                              - float(np.linalg.norm(mc.friction)) if mc.state == "stick"
                              else float(mc.velocity @ c.peg.direction))
    axis = np.cross(R[:, 2], UP)
    if righting and np.linalg.norm(axis) > 1e-9:
        axis /= np.linalg.norm(axis)
        out["righting"] = float((R @ mode.twist[3:]) @ axis) * math.sqrt(C[3, 3])
    out["margin"] = min(out.values())
    return out


def pivot_margin(spec: SpatialSpec, poses: list, rule: PoseRule, C: np.ndarray) -> dict:
    """Worst-pose margin of the pivot under ``rule`` at ``poses`` (from
    :func:`pivot_poses`; :func:`pose_margin` at each), and the worst margin per unit
    wrench; lengths in the spec's display unit, per unit force."""
    sc = spec.scale
    ell = math.sqrt(C[3, 3])
    worst = {"margin": math.inf, "normal": math.inf, "edge": math.inf, "righting": math.inf,
             "per_wrench": math.inf}
    for R, pose in poses:
        pm = pose_margin(spec, pose, R, rule, C)
        if pm is None:
            return {**worst, "margin": -math.inf, "per_wrench": -math.inf,
                    "why": "the corner contact breaks"}
        for k in ("normal", "edge", "righting"):
            worst[k] = min(worst[k], pm[k])
        f, m = rule.wrench(R)
        norm = math.sqrt(float(f @ f) + float(m @ m) / sc ** 2 / ell ** 2)
        worst["per_wrench"] = min(worst["per_wrench"], pm["margin"] / norm)
    worst["margin"] = min(worst["normal"], worst["edge"], worst["righting"])
    return worst


@dataclass
class StartChoice:
    start: CornerStart
    rule: PoseRule
    margin: dict
    candidates: list  # every family evaluated: (start, rule, margin)


def start_families(spec: SpatialSpec, eps: float) -> list[CornerStart]:
    """Every family member whose nominal pose is valid: low corner ``offset >= eps``
    from both walls (at least the clearance), far corners inside the opening."""
    out = []
    base = max(eps, spec.clearance)
    for corner, tilt, k in itertools.product(CORNERS, TILTS, OFFSETS):
        s = CornerStart(corner, tilt, k * base)
        p, R, t = s.pose(spec)
        try:
            config_pose(spec, corner, R, t)
        except MechanicsError:
            continue
        out.append(s)
    return out


def best_rule(spec: SpatialSpec, poses: list, C: np.ndarray) -> tuple[PoseRule, dict]:
    """The pivot rule of largest margin per unit wrench (module docstring) on the
    (alpha, m_right) grid, then refined by halving steps around the best point (a local
    maximum at 1/8 of the grid step)."""
    L = spec.L
    best = None
    for a, mm in itertools.product(ALPHAS, MOMENTS):
        rule = PoseRule(float(a), mm * L)
        mg = pivot_margin(spec, poses, rule, C)
        if best is None or mg["per_wrench"] > best[1]["per_wrench"]:
            best = (rule, mg)
    da, dm = ALPHAS[1] - ALPHAS[0], 0.25 * L
    for _ in range(3):
        da, dm = da / 2, dm / 2
        r0 = best[0]
        for sa, sm in itertools.product((-1, 0, 1), repeat=2):
            rule = PoseRule(r0.alpha + sa * da, max(r0.m_right + sm * dm, 0.0))
            mg = pivot_margin(spec, poses, rule, C)
            if mg["per_wrench"] > best[1]["per_wrench"]:
                best = (rule, mg)
    return best


LANDING_SAMPLES = 400
LANDING_SEED = 2024


def landing_fraction(spec: SpatialSpec, start: CornerStart, eps: float, unc: float) -> float:
    """Fraction of ``LANDING_SAMPLES`` starts drawn as the simulation draws them (uniform
    x, y shifts in [-eps, eps]; turns uniform in [-unc, unc] about the world x, y and z
    axes through the force point; fixed seed) whose four bottom corners are all
    horizontally inside the opening: the peg lowered vertically then lands with its low
    corner in the hole and its side edge on the corner or one of its two top edges (the
    planned start), not on the rim."""
    p, R, _ = start.pose(spec)
    sx, sy, _ = CORNERS[start.corner]
    low = np.array([sx * spec.l / 2, sy * spec.w / 2, -spec.L])
    rng = np.random.default_rng(LANDING_SEED)
    ok = 0
    for _ in range(LANDING_SAMPLES):
        dx, dy = rng.uniform(-eps, eps, 2)
        rx, ry, rz = rng.uniform(-unc, unc, 3)
        rot = (axis_rotation((0, 0, 1), rz) @ axis_rotation((0, 1, 0), ry)
               @ axis_rotation((1, 0, 0), rx))
        v = p + np.array([dx, dy, 0.0]) + low @ (rot @ R).T
        ok += bool(0 < v[0] < spec.lp and 0 < v[1] < spec.wp)
    return ok / LANDING_SAMPLES


def choose_start(spec: SpatialSpec, C: np.ndarray, eps: float, unc: float,
                 corners: tuple[str, ...] | None = None, progress=None) -> StartChoice | None:
    """The family and pivot rule of largest certified margin per unit wrench (None: none).

    Families are ranked first by their landing fraction (:func:`landing_fraction`, to
    0.05), the ``KEEP`` best get their pivot rule searched, and among those the largest
    certified margin per unit wrench wins.  The four corners are images of each other
    under the hole's symmetries (the reflections x -> l' - x, y -> w' - y map the parts, their contacts and
    friction onto themselves), so the search runs at C00 and the chosen rule is then
    re-evaluated at every other corner (the same margin, a check of the symmetry); ties
    keep C00.  ``progress(done, total)`` follows the pivot-rule searches."""
    fams = [(landing_fraction(spec, s, eps, unc), s) for s in start_families(spec, eps)
            if s.corner == "C00"]
    fams.sort(key=lambda x: (-round(x[0] * 20) / 20, x[1].tilt, x[1].offset))
    cands = []
    for frac, s in fams:
        if progress is not None:
            progress(len(cands), KEEP)
        if len(cands) >= KEEP:
            break
        try:
            poses = pivot_poses(spec, s, unc)
        except MechanicsError:
            continue
        rule, mg = best_rule(spec, poses, C)
        if mg["margin"] > 0:
            cands.append((s, rule, {**mg, "landing_fraction": frac}))
    if not cands:
        return None
    cands.sort(key=lambda c: (-round(c[2]["landing_fraction"] * 20) / 20, -c[2]["per_wrench"]))
    s, rule, mg = cands[0]
    others = {}
    for corner in (corners or tuple(CORNERS)):
        s2 = CornerStart(corner, s.tilt, s.offset)
        try:
            others[corner] = pivot_margin(spec, pivot_poses(spec, s2, unc), rule, C)["margin"]
        except MechanicsError:
            others[corner] = None
    return StartChoice(s, rule, {**mg, "by_corner": others}, cands)


DAMPING_FACTORS = tuple(float(x) for x in np.geomspace(0.2, 5.0, 17))


def pivot_damping_range(spec: SpatialSpec, poses: list, rule: PoseRule, metric) -> dict:
    """The rotational damping lengths (spec units) over which the pivot stays certified
    under ``rule`` at ``poses`` (:func:`pivot_poses`): the spec's length times
    ``DAMPING_FACTORS`` (0.2 to 5, 17 geometric samples), walked outward from the spec's
    own length to the first failure on each side.
    ``metric(spec)`` is the damping matrix of a spec (its ``controller:`` section); the
    sweep replaces the section's ``rotational_damping_length`` and keeps its compliance
    centre.  The range is a sampled one: the pivot is certified at every sample inside it,
    and fails at the first sample beyond each end unless that end is the sweep's."""
    import dataclasses

    from contacts.controller import certified_run, controller_values

    vals = controller_values(spec)
    ell0 = vals.get("rotational_damping_length", spec.L + max(spec.l, spec.w))
    raw = dict(spec.extra.get("controller") or {})

    def ok(j: int) -> bool:
        ctl = {**raw, "rotational_damping_length": ell0 * DAMPING_FACTORS[j] / spec.scale}
        s2 = dataclasses.replace(spec, extra={**spec.extra, "controller": ctl})
        return pivot_margin(s2, poses, rule, metric(s2))["margin"] > 0

    run = certified_run(ok, DAMPING_FACTORS)
    if run is None:
        return {"certified_at_spec": False, "low": None, "high": None}
    lo, hi = run
    return {"certified_at_spec": True,
            "low": spec.to_display(ell0 * DAMPING_FACTORS[lo]),
            "high": spec.to_display(ell0 * DAMPING_FACTORS[hi]),
            "low_is_sweep_end": lo == 0, "high_is_sweep_end": hi == len(DAMPING_FACTORS) - 1,
            "sweep": "0.2x to 5x the spec's length, 17 geometric samples",
            "applies_to": "step 1 (the pivot), the step certified by the mechanics"}
