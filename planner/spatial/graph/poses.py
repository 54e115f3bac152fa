"""Poses of one configuration: mapping a pose between configurations, the
nearest solution of the contact equations (minimum-norm Newton), contact
parameters and motion between poses, validity, and element distances.

Frames: peg frame, metres and radians (:mod:`contacts.spatial.kinematics`).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from contacts.spatial.kinematics import Configuration3D, check_validity, qualified_names, rpy_matrix
from contacts.spec import SpatialSpec
from planner.spatial.graph.nodes import param_index


def map_pose(src: Configuration3D, x: np.ndarray, dst: Configuration3D,
             fill: dict | None = None) -> np.ndarray:
    """Initial guess for ``dst``'s unknowns from a pose of ``src``: same angles and R0,
    contact parameters copied where a contact shares its peg (hole) element."""
    y = np.zeros(len(dst.unknowns))
    y[:6] = x[:6]
    src_params = {}
    for i, side, j, k in param_index(src):
        c = src.contacts[i]
        name = c.peg.name if side == "peg" else c.hole.name
        src_params[(side, name, j)] = x[k]
    C = rpy_matrix(*x[:3])
    for i, side, j, k in param_index(dst):
        c = dst.contacts[i]
        name = c.peg.name if side == "peg" else c.hole.name
        if (side, name, j) in src_params:
            y[k] = src_params[(side, name, j)]
        else:
            # Project the other element's reference point onto this element.
            el = c.peg if side == "peg" else c.hole
            other = c.hole if side == "peg" else c.peg
            if side == "peg":
                p = C @ other.p0 + x[3:6]
            else:
                p = C.T @ (other.p0 - x[3:6])
            s = el.E.T @ (p - el.p0)
            y[k] = float(s[j])
    if fill:
        for k, v in fill.items():
            y[k] = v
    return y


class _Fast:
    """Vectorised residual and Jacobian of a configuration's contact equations.

    The same equations as :meth:`Configuration3D.residual` / ``jacobian``
    (``C (q0 + G t) + R0 - (p0 + E s) = 0`` per contact), assembled with array
    operations instead of a loop over contacts; the search evaluates them tens of
    thousands of times.  ``tests/test_splan_route.py`` checks that both agree.
    """

    def __init__(self, cfg: Configuration3D):
        n, m = len(cfg.contacts), len(cfg.unknowns) - 6
        self.n, self.m = n, m
        self.hp0 = np.array([c.hole.p0 for c in cfg.contacts])
        self.pp0 = np.array([c.peg.p0 for c in cfg.contacts])
        self.HE = np.zeros((n, 3, m))
        self.PE = np.zeros((n, 3, m))
        k = 0
        for i, c in enumerate(cfg.contacts):
            self.PE[i, :, k:k + c.peg.dim] = c.peg.E
            k += c.peg.dim
            self.HE[i, :, k:k + c.hole.dim] = c.hole.E
            k += c.hole.dim
        self.J = np.zeros((3 * n, 6 + m))
        self.J[:, 3:6] = np.tile(np.eye(3), (n, 1))

    def both(self, x, jac: bool = True):
        cx, sx = math.cos(x[0]), math.sin(x[0])
        cy, sy = math.cos(x[1]), math.sin(x[1])
        cz, sz = math.cos(x[2]), math.sin(x[2])
        # C = ROT(z) ROT(y) ROT(x) (3.41) and its exact partials, built in one array
        czsy, szsy = cz * sy, sz * sy
        if not jac:
            C = np.array((cz * cy, czsy * sx - sz * cx, czsy * cx + sz * sx,
                          sz * cy, szsy * sx + cz * cx, szsy * cx - cz * sx,
                          -sy, cy * sx, cy * cx)).reshape(3, 3)
            p = x[6:]
            q = self.hp0 + self.HE @ p
            return (q @ C.T + x[3:6] - self.pp0 - self.PE @ p).ravel(), None
        M = np.array((
            cz * cy, czsy * sx - sz * cx, czsy * cx + sz * sx,
            sz * cy, szsy * sx + cz * cx, szsy * cx - cz * sx,
            -sy, cy * sx, cy * cx,
            0.0, czsy * cx + sz * sx, -czsy * sx + sz * cx,
            0.0, szsy * cx - cz * sx, -szsy * sx - cz * cx,
            0.0, cy * cx, -cy * sx,
            -czsy, cz * cy * sx, cz * cy * cx,
            -szsy, sz * cy * sx, sz * cy * cx,
            -cy, -sy * sx, -sy * cx,
            -sz * cy, -szsy * sx - cz * cx, -szsy * cx + cz * sx,
            cz * cy, czsy * sx - sz * cx, czsy * cx + sz * sx,
            0.0, 0.0, 0.0)).reshape(4, 3, 3)
        C = M[0]
        p = x[6:]
        q = self.hp0 + self.HE @ p
        r = (q @ C.T + x[3:6] - self.pp0 - self.PE @ p).ravel()
        J = self.J
        # columns tx, ty, tz: (dC/dt_i) q per contact
        J[:, :3] = np.einsum("kab,nb->nak", M[1:], q).reshape(3 * self.n, 3)
        J[:, 6:] = (np.einsum("ab,nbm->nam", C, self.HE) - self.PE).reshape(3 * self.n, self.m)
        return r, J.copy()

    def residual(self, x):
        return self.both(x, jac=False)[0]


_FAST: dict[int, tuple[Configuration3D, _Fast]] = {}


def fast(cfg: Configuration3D) -> _Fast:
    hit = _FAST.get(id(cfg))
    if hit is None or hit[0] is not cfg:
        hit = (cfg, _Fast(cfg))
        _FAST[id(cfg)] = hit
    return hit[1]


def project(cfg: Configuration3D, x0: np.ndarray, fixed: dict[int, float] | None = None,
            tol: float | None = None, max_iter: int = 40) -> np.ndarray | None:
    """Nearest solution of the contact equations to ``x0`` (minimum-norm Newton).

    ``fixed`` maps unknown indices to values held exactly.  Angles are weighted
    by the force distance ``L`` so that both kinds of unknown are lengths.
    Returns ``None`` if the iteration does not converge.
    """
    spec = cfg.spec
    scale = max(spec.l, spec.w, spec.L)
    tol = 1e-12 * scale if tol is None else tol
    tol2 = tol * tol
    x = np.array(x0, float)
    fixed = dict(fixed or {})
    for k, v in fixed.items():
        x[k] = v
    free = np.array([i for i in range(len(x)) if i not in fixed], dtype=int)
    W = np.where(free < 3, spec.L, 1.0)
    ang = free < 3
    has_ang = bool(ang.any())
    fk = fast(cfg)
    for _ in range(max_iter):
        r, _ = fk.both(x, jac=False)
        rr = float(r @ r)
        if not math.isfinite(rr):
            return None
        if rr < tol2:
            return x
        _, J = fk.both(x)
        J = J[:, free] / W
        # Minimum-norm step J^T (J J^T)^-1 r: the nearest point of the linearised set.
        try:
            dz = -J.T @ np.linalg.solve(J @ J.T, r)
        except np.linalg.LinAlgError:
            return None
        dx = dz / W
        if has_ang:
            big = float(np.max(np.abs(dx[ang])))
            if big > 0.2:
                dx *= 0.2 / big
        x[free] += dx
        if abs(x[0]) > 1.2 or abs(x[1]) > 1.2 or abs(x[2]) > 1.2:
            return None
    return x if np.linalg.norm(fk.residual(x)) < tol * 100 else None


def contact_params(cfg: Configuration3D, x: np.ndarray) -> dict[str, float]:
    """Contact parameters keyed ``'<peg element>/<hole element>:<name>'`` (metres),
    the names of :func:`contacts.spatial.kinematics.qualified_names` (as ``state``)."""
    out = {}
    names = cfg.unknowns
    q = qualified_names(cfg)
    for _i, _side, _j, k in param_index(cfg):
        out[q[names[k]]] = float(x[k])
    return out


def move_distance(cfg: Configuration3D, xa: np.ndarray, xb: np.ndarray) -> float:
    """Distance in contact parameters between two poses of one configuration (metres).

    The Euclidean norm of the change of every linear contact parameter
    (the thesis's ``a, a', b, b', ...``) -- the "small motions" measure of
    §3.3.2.  Angles are not included: they follow from the parameters.
    """
    idx = [k for *_, k in param_index(cfg)]
    return float(np.linalg.norm(np.asarray(xb)[idx] - np.asarray(xa)[idx]))


# sin of the crossing angle below which an edge-edge contact counts as a line
# contact (parallel edges: a configuration the element model cannot name, whose
# normal and statics are undefined).  1e-3: the normal is then still known to
# ~1e-10 and a contact point moves at most 1000x a lateral error along the edges.
MIN_EDGE_ANGLE = 1e-3


def valid_pose(cfg: Configuration3D, x: np.ndarray) -> tuple[str, ...]:
    """:func:`check_validity` plus non-degeneracy: two edges in contact must cross
    (parallel edges would be a line contact, another configuration)."""
    viol = list(check_validity(cfg, x))
    C = None
    for c in cfg.contacts:
        if c.kind == "edge-edge":
            if C is None:
                C = rpy_matrix(*x[:3])
            a, b = c.peg.direction, C @ c.hole.direction
            s = math.sqrt(max(1.0 - float(a @ b) ** 2, 0.0))  # both unit vectors
            if s < MIN_EDGE_ANGLE or (MIN_EDGE_ANGLE == 0.0 and s == 0.0):
                viol.append(f"{c.peg.name}/{c.hole.name}: edges parallel (line contact)")
    return tuple(viol)


def at_bound(cfg: Configuration3D, x: np.ndarray, tol: float) -> bool:
    """Some contact parameter within ``tol`` of a finite end of its element."""
    for i, side, j, k in param_index(cfg):
        c = cfg.contacts[i]
        el = c.peg if side == "peg" else c.hole
        for b in (el.lower[j], el.upper[j]):
            if math.isfinite(b) and abs(x[k] - b) < tol:
                return True
    return False


def is_valid(cfg: Configuration3D, x: np.ndarray | None) -> tuple[str, ...] | None:
    """Violations at ``x`` (empty tuple = valid); ``None`` if there is no pose."""
    if x is None:
        return None
    return check_validity(cfg, x)


@lru_cache(maxsize=256)
def element_frame(name: str, spec: SpatialSpec):
    """:func:`contacts.spatial.kinematics.element_frame`, cached (geometry is per spec)."""
    from contacts.spatial.kinematics import element_frame as ef

    return ef(name, spec)


def element_gap(spec: SpatialSpec, x: np.ndarray, pair: tuple[str, str]) -> float:
    """Distance between two elements at a pose (segments/points/face planes), metres."""
    C, r0 = rpy_matrix(*x[:3]), x[3:6]
    pe, he = element_frame(pair[0], spec), element_frame(pair[1], spec)
    if pe.kind == "vertex":  # vertex to the face's plane (hole frame)
        v = C.T @ (pe.p0 - r0)
        return abs(float(he.material[0] @ (v - he.p0)))
    # segment-segment distance in peg coordinates (side edges clipped at 2 L)
    a0 = pe.p0
    a1 = pe.p0 + pe.direction * min(pe.upper[0], 2 * spec.L)
    b0 = C @ he.p0 + r0
    b1 = C @ he.point(np.array([he.upper[0]])) + r0
    return _segment_distance(a0, a1, b0, b1)


def _segment_distance(p0, p1, q0, q1) -> float:
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    c, b = d1 @ r, d1 @ d2
    den = a * e - b * b
    s = np.clip((b * f - c * e) / den, 0, 1) if den > 1e-18 else 0.0
    t = np.clip((b * s + f) / e, 0, 1)
    s = np.clip((b * t - c) / a, 0, 1)
    return float(np.linalg.norm(p0 + d1 * s - q0 - d2 * t))
