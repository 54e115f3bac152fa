"""The peg's own motion on a one-contact segment, integrated with the exact model.

A one-contact state has two degrees of freedom, so the states a wrench
visits depend on the wrench.  Turning upright about a rim corner
(configuration 2: the right face FR on the right rim corner CR; 2′ by
mirroring) is therefore certified along the trajectory the exact damped
Coulomb model (:mod:`contacts.planar.exact`) predicts for every grid wrench
at once, not on a fixed set of states.

With the contact point on the face at height l above the tip (peg frame
(d/2, l − L)), the contact geometry in the peg frame depends on l alone, so
the twist V = (v_x, v_y, ω) under a wrench W depends on (l, W) and not on
the tilt: the trajectory is the ODE dl/dθ = l̇/θ̇ with θ̇ = −ω (tilt falls
while ω > 0) and l̇ = −(v_y + ω·d/2) (the contact moves down the face as the
peg material moves up past the corner).  It is integrated in θ (Heun's
method) from each start of the ε box down to the switch tilt.  Along it the
tests are the exact model's: a consistent Coulomb mode keeps the contact
with normal force ≥ the contact margin, the tilt falls, and the geometry
stays penetration-free — the bottom face stays off the far rim corner CL
(the FB/CL contact of configuration 3 breaks: 3 → 2) and, once past the
corner-crossing tilt θc, the far bottom corner VL stays off the far wall WL
and off the top surface (entering 5 there is the wedging zone).

Frames and signs as in :mod:`contacts.planar` (unprimed: the peg's top leans
right by θ > 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from contacts.planar.exact import Admittance
from contacts.spec import PlanarSpec


@dataclass
class Batch:
    """Coulomb mode of a single FR/CR contact at heights l (N,) under wrenches W (N, 3)."""

    found: np.ndarray
    f: np.ndarray
    V: np.ndarray
    kind: np.ndarray  # 1 slide, 2 stick, 0 none


def fr_cr_modes(l: np.ndarray, W: np.ndarray, spec: PlanarSpec, adm: Admittance) -> Batch:
    """Batched exact mode of the contact FR/CR (normal −x, tangent +y in the peg frame)."""
    N = len(W)
    mu = spec.mu
    C = adm.matrix()
    px = np.full(N, spec.d / 2)
    py = l - spec.L
    found = np.zeros(N, bool)
    f_out = np.zeros(N)
    V_out = np.zeros((N, 3))
    kind = np.zeros(N, int)
    n = np.array([-1.0, 0.0])
    t = np.array([0.0, 1.0])
    for s in (1.0, -1.0):
        u = n + mu * s * t
        A = np.zeros((N, 4, 4))
        A[:, 0, 0] = u[0]
        A[:, 1, 0] = u[1]
        A[:, 2, 0] = px * u[1] - py * u[0]
        A[:, :3, 1:] = -C
        # normal velocity n·(v + ω × p) = n_x (v_x − ω p_y) + n_y (v_y + ω p_x)
        A[:, 3, 1] = n[0]
        A[:, 3, 2] = n[1]
        A[:, 3, 3] = -n[0] * py + n[1] * px
        rhs = np.zeros((N, 4))
        rhs[:, :3] = -W
        X = np.linalg.solve(A, rhs[..., None])[..., 0]
        f, V = X[:, 0], X[:, 1:]
        vt = t[0] * (V[:, 0] - V[:, 2] * py) + t[1] * (V[:, 1] + V[:, 2] * px)
        ok = (f >= 0) & (-s * vt > 0) & ~found
        f_out[ok], V_out[ok], kind[ok] = f[ok], V[ok], 1
        found |= ok
    A = np.zeros((N, 5, 5))
    A[:, 0, 0], A[:, 1, 0], A[:, 2, 0] = n[0], n[1], px * n[1] - py * n[0]
    A[:, 0, 1], A[:, 1, 1], A[:, 2, 1] = t[0], t[1], px * t[1] - py * t[0]
    A[:, :3, 2:] = -C
    A[:, 3, 2], A[:, 3, 4] = 1.0, -py
    A[:, 4, 3], A[:, 4, 4] = 1.0, px
    rhs = np.zeros((N, 5))
    rhs[:, :3] = -W
    X = np.linalg.solve(A, rhs[..., None])[..., 0]
    f, g, V = X[:, 0], X[:, 1], X[:, 2:]
    ok = (f >= 0) & (np.abs(g) <= mu * f) & ~found
    f_out[ok], V_out[ok], kind[ok] = f[ok], V[ok], 2
    found |= ok
    return Batch(found, f_out, V_out, kind)


def clearances(theta: np.ndarray, l: np.ndarray, spec: PlanarSpec) -> tuple[np.ndarray, np.ndarray]:
    """(far corner VL's clearance, far rim corner CL's clearance) in metres, ≥ 0 when free.

    VL is free when it is above the top surface or inside the opening:
    max(y′, x′) ≥ 0.  CL is outside the peg when it is below the bottom face or
    beside the peg: max(−L − y, −d/2 − x, x − d/2) ≥ 0 in the peg frame.
    """
    d, D, L = spec.d, spec.D, spec.L
    c, s = np.cos(theta), np.sin(theta)
    # hole frame: point = origin + R p, R = [[c, s], [−s, c]]; origin = CR − R p_contact
    pcx, pcy = d / 2, l - L
    ox = D - (c * pcx + s * pcy)
    oy = 0.0 - (-s * pcx + c * pcy)
    vx = ox + c * (-d / 2) + s * (-L)
    vy = oy - s * (-d / 2) + c * (-L)
    vl_clear = np.maximum(vx, vy)
    # CL in the peg frame: Rᵀ (CL − origin)
    qx, qy = -ox, -oy
    clx = c * qx - s * qy
    cly = s * qx + c * qy
    cl_clear = np.maximum.reduce([-L - cly, -d / 2 - clx, clx - d / 2])
    return vl_clear, cl_clear


@dataclass
class TurnResult:
    """Per wrench: whether the turn is certified, its margin and where it ends."""

    ok: np.ndarray
    margin: np.ndarray  # smallest of (normal force − contact margin, tilt rate · (L + d))
    end_l: np.ndarray  # contact height at the switch tilt, from the nominal start (m)
    end_depth: np.ndarray  # depth of the peg's highest bottom corner there (m)
    why: np.ndarray  # first failing test per wrench (string codes)
    samples: int


def integrate_turn(W: np.ndarray, spec: PlanarSpec, adm: Admittance, starts: list[tuple[float, float]],
                   theta_end: float, min_end_depth: float, contact_margin: float,
                   steps: int = 120) -> TurnResult:
    """Integrate the turn about CR for every wrench of W from every (θ0, l0) start.

    Certified when, from every start, every integration sample has a consistent
    mode with f ≥ ``contact_margin``, ω > 0, both clearances ≥ −1e-9 m, and the
    peg ends at ``theta_end`` with its highest bottom corner at least
    ``min_end_depth`` below the rim.
    """
    ell = spec.L + spec.d
    N = len(W)
    ok = np.ones(N, bool)
    margin = np.full(N, np.inf)
    why = np.full(N, "", dtype=object)
    end_l = np.zeros(N)
    end_depth = np.zeros(N)
    tol = 1e-9
    for k, (t0, l0) in enumerate(starts):
        thetas = np.linspace(t0, theta_end, steps + 1)
        l = np.full(N, l0)

        def rate(lv):
            b = fr_cr_modes(lv, W, spec, adm)
            om = b.V[:, 2]
            l_dot = -(b.V[:, 1] + om * spec.d / 2)
            with np.errstate(divide="ignore", invalid="ignore"):
                dl_dth = np.where(om > 0, l_dot / -om, 0.0)
            return b, om, dl_dth

        for i in range(steps + 1):
            b, om, g1 = rate(l)
            m_here = np.minimum(b.f - contact_margin, om * ell)
            bad_mode = ~b.found
            vl_c, cl_c = clearances(np.full(N, thetas[i]), l, spec)
            geom_bad = (vl_c < -tol) | (cl_c < -tol) | (l <= 0) | (l > spec.L + spec.d)
            fail = ok & (bad_mode | (m_here <= 0) | geom_bad)
            why[fail & bad_mode] = "no Coulomb mode keeps FR/CR"
            why[fail & ~bad_mode & (b.f - contact_margin <= 0)] = "FR/CR force below the margin"
            why[fail & ~bad_mode & (om <= 0)] = "tilt does not fall"
            why[fail & ~bad_mode & (vl_c < -tol)] = "far corner VL meets the wall or top surface"
            why[fail & ~bad_mode & (cl_c < -tol)] = "bottom face comes down on CL (stays in 3)"
            why[fail & (l <= 0)] = "the peg slides off the rim corner"
            ok &= ~fail
            margin = np.where(ok, np.minimum(margin, m_here), margin)
            if i == steps:
                break
            h = thetas[i + 1] - thetas[i]
            lp = l + h * g1
            _, _, g2 = rate(np.clip(lp, 1e-9, None))
            l = l + 0.5 * h * (g1 + g2)
        dep = l * math.cos(theta_end) - spec.d * math.sin(theta_end)
        shallow = ok & (dep < min_end_depth)
        why[shallow] = "ends too shallow for the push"
        ok &= ~shallow
        if k == 0:
            end_l, end_depth = l.copy(), dep
    margin = np.where(ok, margin, -1.0)
    return TurnResult(ok, margin, end_l, end_depth, why, steps + 1)
