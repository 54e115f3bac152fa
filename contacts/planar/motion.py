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
    """Batched exact mode of the contact FR/CR (normal −x, tangent +y in the peg frame).

    Closed form of the damped Coulomb mode of one contact (the systems of
    :func:`contacts.planar.exact.modes`, solved by hand; cross-checked against them in
    the tests): with C the damping and a(u) = (u, p × u) the contact wrench of a unit
    force along u at p, the twist is V = C⁻¹ (W + Σ a f).  Sliding with friction sense
    s: u = n + μ s τ and the normal velocity b·V = 0 (b = (n, p × n)) give
    f = −(b C⁻¹ W) / (b C⁻¹ a(u)).  Sticking: both velocity components of the
    contact point vanish, a 2 × 2 system for (f, g), solved by Cramer's rule.
    """
    N = len(W)
    mu = spec.mu
    Ci = np.linalg.inv(adm.matrix())
    px = spec.d / 2
    py = np.asarray(l, float) - spec.L
    found = np.zeros(N, bool)
    f_out = np.zeros(N)
    V_out = np.zeros((N, 3))
    kind = np.zeros(N, int)
    n = np.array([-1.0, 0.0])
    t = np.array([0.0, 1.0])

    def wrench(u):  # (N, 3): the contact wrench of a unit force along u at (px, py)
        return np.column_stack([np.full(N, u[0]), np.full(N, u[1]), px * u[1] - py * u[0]])

    def rows(v):  # (N, 3): the row r with r·V the velocity of the contact point along v
        return np.column_stack([np.full(N, v[0]), np.full(N, v[1]), -v[0] * py + v[1] * px])

    CiW = W @ Ci.T
    bn, bt = rows(n), rows(t)
    for sg in (1.0, -1.0):
        Cia = wrench(n + mu * sg * t) @ Ci.T
        with np.errstate(divide="ignore", invalid="ignore"):
            f = -np.einsum("ij,ij->i", bn, CiW) / np.einsum("ij,ij->i", bn, Cia)
        V = CiW + f[:, None] * Cia
        vt = np.einsum("ij,ij->i", bt, V)
        ok = np.isfinite(f) & (f >= 0) & (-sg * vt > 0) & ~found
        f_out[ok], V_out[ok], kind[ok] = f[ok], V[ok], 1
        found |= ok
    Cn, Ct = wrench(n) @ Ci.T, wrench(t) @ Ci.T
    # [bn·Cn  bn·Ct] [f]   [−bn·CiW]
    # [bt·Cn  bt·Ct] [g] = [−bt·CiW]
    a11, a12 = np.einsum("ij,ij->i", bn, Cn), np.einsum("ij,ij->i", bn, Ct)
    a21, a22 = np.einsum("ij,ij->i", bt, Cn), np.einsum("ij,ij->i", bt, Ct)
    r1, r2 = -np.einsum("ij,ij->i", bn, CiW), -np.einsum("ij,ij->i", bt, CiW)
    det = a11 * a22 - a12 * a21
    with np.errstate(divide="ignore", invalid="ignore"):
        f = (r1 * a22 - a12 * r2) / det
        g = (a11 * r2 - a21 * r1) / det
    V = CiW + f[:, None] * Cn + g[:, None] * Ct
    ok = np.isfinite(f) & (f >= 0) & (np.abs(g) <= mu * f) & ~found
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


def _turn_rate(lv: np.ndarray, Wv: np.ndarray, spec: PlanarSpec, adm: Admittance
               ) -> tuple[Batch, np.ndarray, np.ndarray]:
    """The FR/CR mode at heights ``lv`` under ``Wv``, its ω and dl/dθ (0 where ω ≤ 0)."""
    b = fr_cr_modes(lv, Wv, spec, adm)
    om = b.V[:, 2]
    l_dot = -(b.V[:, 1] + om * spec.d / 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        dl_dth = np.where(om > 0, l_dot / -om, 0.0)
    return b, om, dl_dth


def _sample_tests(b: Batch, om: np.ndarray, theta: float, li: np.ndarray, spec: PlanarSpec,
                  contact_margin: float, ell: float, tol: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The tests at one integration sample: (margin, failed, first failing test's words)."""
    m_here = np.minimum(b.f - contact_margin, om * ell)
    bad_mode = ~b.found
    vl_c, cl_c = clearances(np.full(li.size, theta), li, spec)
    geom_bad = (vl_c < -tol) | (cl_c < -tol) | (li <= 0) | (li > spec.L + spec.d)
    fail = bad_mode | (m_here <= 0) | geom_bad
    w = np.full(li.size, "", dtype=object)
    w[fail & bad_mode] = "no Coulomb mode keeps FR/CR"
    w[fail & ~bad_mode & (b.f - contact_margin <= 0)] = "FR/CR force below the margin"
    w[fail & ~bad_mode & (om <= 0)] = "tilt does not fall"
    w[fail & ~bad_mode & (vl_c < -tol)] = "far corner VL meets the wall or top surface"
    w[fail & ~bad_mode & (cl_c < -tol)] = "bottom face comes down on CL (stays in 3)"
    w[fail & (li <= 0)] = "the peg slides off the rim corner"
    return m_here, fail, w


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

        for i in range(steps + 1):
            # Only the wrenches still certified are integrated on: a failed one stays failed
            # (its contact height is kept where it failed).
            idx = np.flatnonzero(ok)
            if idx.size == 0:
                break
            Wi, li = W[idx], l[idx]
            b, om, g1 = _turn_rate(li, Wi, spec, adm)
            m_here, fail, w = _sample_tests(b, om, thetas[i], li, spec, contact_margin, ell, tol)
            why[idx[fail]] = w[fail]
            ok[idx[fail]] = False
            keep = ~fail
            margin[idx[keep]] = np.minimum(margin[idx[keep]], m_here[keep])
            if i == steps:
                break
            h = thetas[i + 1] - thetas[i]
            idx, Wi, li, g1 = idx[keep], Wi[keep], li[keep], g1[keep]
            lp = li + h * g1
            _, _, g2 = _turn_rate(np.clip(lp, 1e-9, None), Wi, spec, adm)
            l[idx] = li + 0.5 * h * (g1 + g2)
        dep = l * math.cos(theta_end) - spec.d * math.sin(theta_end)
        shallow = ok & (dep < min_end_depth)
        why[shallow] = "ends too shallow for the push"
        ok &= ~shallow
        if k == 0:
            end_l, end_depth = l.copy(), dep
    margin = np.where(ok, margin, -1.0)
    return TurnResult(ok, margin, end_l, end_depth, why, steps + 1)
