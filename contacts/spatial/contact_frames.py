"""Contact normals and unit contact velocities of a spatial pose (thesis §3.3.4-3.3.5).

All vectors are in peg coordinates (see :mod:`contacts.spatial.kinematics`).

Normals (3.54-3.56) are unit vectors pointing *into the peg* (the hole can only
push): for an edge-edge contact ``n = +-(e_peg x e_hole)/|e_peg x e_hole|``,
the sign chosen so that ``n`` points out of the hole's material and into the
peg's (the outward normals of the faces meeting at each edge decide; this is
the thesis's "z component positive" rule wherever that rule is defined); for a
vertex-face contact the face's inward normal; for a hole corner on a peg face,
minus the face's outward normal.  An edge-corner contact has the quarter plane
of 3.70 between ``n_a`` (peg edge with the corner's top edge along ``x'``) and
``n_b`` (with the top edge along ``y'``): ``N(phi) = n_a sin(phi) + n_b cos(phi)``,
``0 <= phi <= pi/2``, as in the case-2 and case-3 MACSYMA files (the case-4
file swaps the two, see docs/errata.md).

Velocities (3.57-3.60): the contact point fixed to the hole moves relative to
the peg with ``dR/dt = dC/dt R' + dR0/dt``; the unit velocity is that divided
by its length.  The pose rates come from prescribed rates of ``dof``
unknowns (3.63; the thesis normalises one linear rate to -1) through the exact
constraint Jacobian, so the velocities are exactly tangent to every contact.
The angular velocity ``omega`` is reported with ``dC/dt C^T = [omega]x``; the
thesis's [W'] of 3.62 is ``-[omega]x``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from contacts.errors import InputError, MechanicsError
from contacts.spatial.kinematics import ANGLE_NAMES, ContactModel, Pose, element_frame, rpy_partials

_X, _Y, _Z = np.eye(3)
# The two top edges meeting at each hole corner: (edge along x', edge along y').
CORNER_EDGES = {"C00": ("TEy0", "TEx0"), "Cl0": ("TEy0", "TExl"),
                "C0w": ("TEyw", "TEx0"), "Clw": ("TEyw", "TExl")}


@dataclass(frozen=True)
class ContactFrame:
    """Geometry of one contact at a pose: points, normal(s), kind."""

    index: int
    kind: str
    peg_element: str
    hole_element: str
    point: np.ndarray  # peg coordinates
    point_hole: np.ndarray  # hole coordinates
    normal: np.ndarray | None  # single normal (None for an edge-corner contact)
    normals: tuple[np.ndarray, np.ndarray] | None  # (n_a, n_b) of an edge-corner contact

    def normal_at(self, phi: float | None) -> np.ndarray:
        """``n`` or, for an edge-corner contact, ``n_a sin(phi) + n_b cos(phi)`` (3.70)."""
        if self.normals is None:
            return self.normal
        phi = check_phi(phi, self.index)
        return self.normals[0] * math.sin(phi) + self.normals[1] * math.cos(phi)


def check_phi(phi, index: int = 0) -> float:
    if phi is None:
        raise InputError(f"phi{index + 1}", None,
                         "an edge-corner contact needs phi in [0, pi/2] (3.70)")
    if isinstance(phi, bool) or not isinstance(phi, (int, float)) or not math.isfinite(phi):
        raise InputError(f"phi{index + 1}", phi, "must be a finite number")
    if phi < -1e-12 or phi > math.pi / 2 + 1e-12:
        raise MechanicsError(f"phi{index + 1} = {phi!r}: outside [0, pi/2]; the corner normal "
                             "must lie in the quarter plane between its two bounding normals")
    return min(max(float(phi), 0.0), math.pi / 2)


def _edge_normal(e_peg, e_hole, m_peg, m_hole, what) -> np.ndarray:
    n = np.cross(e_peg, e_hole)
    norm = np.linalg.norm(n)
    if norm < 1e-9:
        raise MechanicsError(f"{what}: the two edges are parallel; the common normal "
                             "of the edge-edge contact is undefined")
    n = n / norm
    # Out of the hole's material, into the peg's.
    if float(n @ (sum(m_hole) - sum(m_peg))) < 0:
        n = -n
    return n


def contact_frames(pose: Pose) -> list[ContactFrame]:
    """Contact points (both frames) and normals of every contact of ``pose``."""
    C = pose.C
    spec = pose.config.spec
    pts, hpts = pose.points_peg(), pose.points_hole()
    out = []
    for i, c in enumerate(pose.config.contacts):
        what = f"contact {i + 1} ({c.peg.name}/{c.hole.name})"
        normal, normals = None, None
        kind = c.kind
        if kind == "edge-edge":
            normal = _edge_normal(c.peg.direction, C @ c.hole.direction, c.peg.material,
                                  [C @ m for m in c.hole.material], what)
        elif kind == "vertex-face":
            normal = C @ c.hole.material[0]
        elif kind == "face-corner":
            normal = -c.peg.material[0]
        elif kind == "edge-corner":
            pair = []
            for ename in CORNER_EDGES[c.hole.name]:
                e = element_frame(ename, spec)
                pair.append(_edge_normal(c.peg.direction, C @ e.direction, c.peg.material,
                                         [C @ m for m in e.material], what))
            normals = (pair[0], pair[1])
        else:  # pragma: no cover - build_configuration rejects the rest
            raise MechanicsError(f"{what}: {kind} contacts have no normal model")
        out.append(ContactFrame(i, kind, c.peg.name, c.hole.name, pts[i], hpts[i], normal, normals))
    return out


@dataclass(frozen=True)
class Motion:
    """Pose rates and contact velocities for prescribed rates."""

    rates: dict[str, float]  # all unknowns' rates (``xdot``), metres/s and rad/s
    theta_dot: np.ndarray  # (tx, ty, tz) rates
    omega: np.ndarray  # angular velocity of the hole relative to the peg, peg frame
    R0_dot: np.ndarray
    velocities: np.ndarray  # n x 3, velocity of the hole-fixed contact points
    unit_velocities: np.ndarray  # n x 3 (3.60)


def pose_rates(pose: Pose, rates: dict[str, float]) -> np.ndarray:
    """Rates of all unknowns given rates of ``dof`` of them (tangent to the constraints)."""
    cfg = pose.config
    unknowns = cfg.unknowns
    rates = dict(rates)
    for k, v in rates.items():
        if k not in unknowns:
            raise InputError("rates", k, f"is not an unknown of this configuration "
                             f"({', '.join(unknowns)})")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InputError(f"rates.{k}", v, "must be a finite number")
    if len(rates) != cfg.dof:
        raise InputError("rates", sorted(rates), f"need exactly {cfg.dof} rates "
                         "(one per degree of freedom; the thesis normalises one to -1)")
    if all(v == 0 for v in rates.values()):
        raise InputError("rates", rates, "must not all be zero (a unit velocity needs motion)")
    fixed = [unknowns.index(k) for k in rates]
    free = [i for i in range(len(unknowns)) if i not in fixed]
    J = cfg.jacobian(pose.x)
    Jf = J[:, free]
    if np.linalg.cond(Jf) > 1e12:
        raise MechanicsError(f"rates of {', '.join(rates)} cannot be prescribed independently "
                             "here: the constraint Jacobian of the other unknowns is singular")
    xdot = np.zeros(len(unknowns))
    xdot[fixed] = list(rates.values())
    xdot[free] = np.linalg.solve(Jf, -J[:, fixed] @ xdot[fixed])
    return xdot


def rate_matrix(pose: Pose, rate_names, angle_names=None) -> np.ndarray:
    """The matrix [A] of 3.63: ``d(rate_names)/dt = A d(angle_names)/dt``.

    ``angle_names`` defaults to the first ``dof`` of (tx, ty, tz) that can be
    chosen independently.  Exact (from the constraint Jacobian).
    """
    cfg = pose.config
    rate_names = tuple(rate_names)
    if angle_names is None:
        import itertools

        for combo in itertools.combinations(ANGLE_NAMES, cfg.dof):
            try:
                return rate_matrix(pose, rate_names, combo)
            except MechanicsError:
                continue
        raise MechanicsError("no set of roll-pitch-yaw angles is independent at this pose")
    angle_names = tuple(angle_names)
    if len(angle_names) != cfg.dof or len(rate_names) != cfg.dof:
        raise InputError("rate_names", rate_names, f"need {cfg.dof} names")
    idx = [cfg.unknowns.index(n) for n in rate_names]
    cols = []
    for a in angle_names:
        xdot = pose_rates(pose, {b: (1.0 if b == a else 0.0) for b in angle_names})
        cols.append(xdot[idx])
    return np.column_stack(cols)


def motion(pose: Pose, rates: dict[str, float]) -> Motion:
    """Angular velocity and unit contact velocities (3.59, 3.60) for prescribed rates."""
    xdot = pose_rates(pose, rates)
    dC = rpy_partials(*pose.x[:3])
    Cdot = sum(d * xdot[i] for i, d in enumerate(dC))
    W = Cdot @ pose.C.T
    omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
    hp = pose.points_hole()
    vel = np.array([Cdot @ q + xdot[3:6] for q in hp])
    unit = np.empty_like(vel)
    scale = max(np.abs(xdot).max(), 1e-300)
    for i, v in enumerate(vel):
        n = np.linalg.norm(v)
        if n <= 1e-9 * scale * max(1.0, pose.config.spec.L):
            raise MechanicsError(f"contact {i + 1} does not move under these rates; its "
                                 "friction direction (unit velocity) is undefined")
        unit[i] = v / n
    names = pose.config.unknowns
    return Motion({n: float(v) for n, v in zip(names, xdot, strict=False)}, xdot[:3].copy(), omega,
                  xdot[3:6].copy(), vel, unit)


def unit_velocities(pose: Pose, rates: dict[str, float]) -> np.ndarray:
    """Unit contact velocities, n x 3 (see :func:`motion`)."""
    return motion(pose, rates).unit_velocities


__all__ = ["ContactFrame", "ContactModel", "Motion", "contact_frames", "motion", "pose_rates",
           "rate_matrix", "unit_velocities", "check_phi", "CORNER_EDGES"]
