"""The damped quasi-static Coulomb mode of a peg in contact, as a complementarity problem.

The peg is pushed by a wrench ``W`` (force and moment about the peg-frame origin,
per unit force, peg coordinates) and moves against a linear *admittance*: its
twist ``V = (v, omega)`` (velocity of the peg-frame origin, angular velocity,
peg coordinates; the hole is fixed) satisfies

    C V = W + sum_i J_i^T f_i,      J_i V = v + omega x p_i

where ``C`` is the symmetric positive-definite damping metric (the controller's
admittance inverted; default ``diag(1, 1, 1, l^2, l^2, l^2)``, the metric the
MuJoCo model damps with) and ``f_i`` the force of the hole on the peg at the
contact point ``p_i``.  Each contact has one or two normal directions ``n_ik``
(unit, pointing into the peg; an edge-corner contact has the normals of the
peg edge with the corner's two top edges) and Coulomb friction ``mu``:

* normal: ``g_ik >= 0``, separation speed ``n_ik . u_i >= 0``, one of them zero;
* friction: ``|f_t| <= mu sum_k g_ik``; a sliding contact (``u_t != 0``) has
  ``f_t = -mu (sum_k g_ik) u_t / |u_t|``.

This is the Stewart-Trinkle complementarity problem (with ``h = 1`` and the
damping metric in the place of the mass matrix), with the friction cone
replaced by a polyhedral cone: ``facets`` unit directions spanning the tangent
plane of a one-normal contact, and the two senses of the peg edge for an
edge-corner contact (its only tangent direction).  The LCP

    w = M z + q >= 0,  z >= 0,  w . z = 0,   z = (g, beta, lambda)

has ``M = [[N A N^T, N A D^T, 0], [D A N^T, D A D^T, E], [mu E_n^T, -E^T, 0]]``,
``A = J C^-1 J^T`` and is solved by Lemke's method, which terminates with a
solution for this class (copositive-plus ``M``: Stewart & Trinkle 1996).  No
friction direction is iterated, so nothing can flip-flop: every mode -- a
contact sticking, sliding, breaking toward free, an edge pivoting in a corner --
is a basis of the same problem.

Units: whatever the caller uses consistently (the check uses the spec's display
length unit and per-unit-force wrenches).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TOL = 1e-10


def lemke(M: np.ndarray, q: np.ndarray, max_iter: int = 2000) -> np.ndarray | None:
    """A solution ``z`` of LCP(M, q) by Lemke's complementary pivoting (covering vector
    of ones, lexicographic ratio test against degeneracy), or None on a ray."""
    n = len(q)
    if np.all(q >= 0):
        return np.zeros(n)
    # Tableau of w - M z - e z0 = q; columns: w (n), z (n), z0, rhs.
    T = np.hstack([np.eye(n), -M, -np.ones((n, 1)), q[:, None]]).astype(float)
    basis = list(range(n))
    z0 = 2 * n

    def pivot(r: int, c: int) -> None:
        T[r] /= T[r, c]
        col = T[:, c].copy()
        col[r] = 0.0
        T[:] -= np.outer(col, T[r])

    r = int(np.argmin(q))
    pivot(r, z0)
    leaving, basis[r] = basis[r], z0
    for _ in range(max_iter):
        entering = leaving + n if leaving < n else leaving - n
        col = T[:, entering]
        pos = np.where(col > TOL)[0]
        if len(pos) == 0:
            return None
        # Lexicographic minimum ratio over (rhs, then the inverse basis columns).
        rows = pos
        for k in [2 * n + 1] + list(range(n)):
            ratios = T[rows, k] / col[rows]
            m = ratios.min()
            rows = rows[ratios <= m + 1e-12 * max(1.0, abs(m))]
            if len(rows) == 1:
                break
        zr = [i for i in rows if basis[i] == z0]
        r = zr[0] if zr else int(rows[0])
        pivot(r, entering)
        leaving, basis[r] = basis[r], entering
        if leaving == z0:
            out = np.zeros(2 * n + 1)
            for i, b in enumerate(basis):
                out[b] = T[i, -1]
            return np.maximum(out[n:2 * n], 0.0)
    return None


@dataclass(frozen=True)
class ModeContact:
    """One contact of a damped mode: its normal-force components, friction force,
    the contact point's velocity and what it does."""

    normal_forces: np.ndarray  # g_ik >= 0
    friction: np.ndarray  # tangential force on the peg (3)
    velocity: np.ndarray  # velocity of the peg's contact point relative to the hole (3)
    separation: float  # largest n_ik . u_i (> 0: leaving the hole element)
    state: str  # "stick" | "slide" | "break"


@dataclass(frozen=True)
class DampedMode:
    twist: np.ndarray  # (v, omega) of the peg, peg coordinates
    contacts: tuple[ModeContact, ...]
    residual: float  # largest violation of the complementarity conditions

    @property
    def normal_totals(self) -> list[float]:
        return [float(c.normal_forces.sum()) for c in self.contacts]

    @property
    def states(self) -> list[str]:
        return [c.state for c in self.contacts]


def tangent_directions(normals: list[np.ndarray], edge: np.ndarray | None, facets: int
                       ) -> np.ndarray:
    """Polyhedral friction directions: +-edge for a two-normal (edge-corner) contact,
    ``facets`` evenly spaced directions of the tangent plane for one normal."""
    if edge is not None:
        e = np.asarray(edge, float)
        e = e / np.linalg.norm(e)
        return np.array([e, -e])
    n = normals[0]
    a = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(n, a)
    ang = 2 * math.pi * np.arange(facets) / facets
    return np.cos(ang)[:, None] * a + np.sin(ang)[:, None] * b


def _contact_rows(pts: np.ndarray, normals, edges: list, facets: int
                  ) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]]:
    """Per contact: its Jacobian J_i, unit normals N_i and polyhedral friction directions D_i."""
    Js, Ns, Ds = [], [], []
    for i in range(len(pts)):
        p = pts[i]
        J = np.hstack([np.eye(3), -_skew(p)])  # u_i = v + omega x p = v - [p]x omega
        nrm = [np.asarray(x, float) / np.linalg.norm(x) for x in normals[i]]
        Js.append(J)
        Ns.append(np.array(nrm))
        edge = edges[i]
        if edge is None and len(nrm) > 1:
            edge = np.cross(nrm[0], nrm[1])
        Ds.append(tangent_directions(nrm, edge, facets))
    return Js, Ns, Ds


def _lcp_matrix(Js: list[np.ndarray], Ns: list[np.ndarray], Ds: list[np.ndarray], mu: float,
                Cinv: np.ndarray, W: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The LCP ``(M, q)`` of the module docstring, with the stacked normal and friction rows."""
    nc = len(Js)
    kn = [len(x) for x in Ns]
    kd = [len(x) for x in Ds]
    Nrow = np.vstack([Ns[i] @ Js[i] for i in range(nc)])  # (sum kn) x 6
    Drow = np.vstack([Ds[i] @ Js[i] for i in range(nc)])  # (sum kd) x 6
    gn, gd = Nrow.shape[0], Drow.shape[0]
    E = np.zeros((gd, nc))
    En = np.zeros((gn, nc))
    a = b = 0
    for i in range(nc):
        E[b:b + kd[i], i] = 1.0
        En[a:a + kn[i], i] = 1.0
        a += kn[i]
        b += kd[i]
    NA, DA = Nrow @ Cinv, Drow @ Cinv
    M = np.block([[NA @ Nrow.T, NA @ Drow.T, np.zeros((gn, nc))],
                  [DA @ Nrow.T, DA @ Drow.T, E],
                  [mu * En.T, -E.T, np.zeros((nc, nc))]])
    q = np.concatenate([NA @ W, DA @ W, np.zeros(nc)])
    return M, q, Nrow, Drow


def _solve_lcp(M: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Lemke's solution of LCP(M, q), retried with a vanishing regularisation on a ray."""
    z = lemke(M, q)
    # A ray is excluded in exact arithmetic (Stewart-Trinkle); in floating point a
    # degenerate basis can end on one: retry with a vanishing diagonal regularisation
    # (damped_mode's residual reports how far the answer is from complementary).
    for reg in (1e-12, 1e-9, 1e-6):
        if z is not None:
            break
        z = lemke(M + reg * max(1.0, float(np.abs(M).max())) * np.eye(len(q)), q)
    if z is None:
        raise ArithmeticError("Lemke's method ended on a ray")
    return z


def _mode_contacts(g: np.ndarray, beta: np.ndarray, V: np.ndarray, Js: list[np.ndarray],
                   Ns: list[np.ndarray], Ds: list[np.ndarray]) -> tuple[ModeContact, ...]:
    """Each contact's forces, velocity and state (stick, slide or break) under twist ``V``."""
    kn = [len(x) for x in Ns]
    kd = [len(x) for x in Ds]
    out = []
    a = b = 0
    scale = max(1.0, float(np.abs(V).max()))
    for i in range(len(Js)):
        gi = g[a:a + kn[i]]
        ft = Ds[i].T @ beta[b:b + kd[i]]
        u = Js[i] @ V
        sep = float((Ns[i] @ u).max())
        total = float(gi.sum())
        ut = u - Ns[i].T @ np.linalg.lstsq(Ns[i] @ Ns[i].T, Ns[i] @ u, rcond=None)[0]
        if total <= 1e-9 and sep > 1e-9 * scale:
            state = "break"
        elif np.linalg.norm(ut) > 1e-8 * scale:
            state = "slide"
        else:
            state = "stick"
        out.append(ModeContact(gi.copy(), ft, u, sep, state))
        a += kn[i]
        b += kd[i]
    return tuple(out)


def damped_mode(points, normals, mu: float, C: np.ndarray, W: np.ndarray, *,
                edges=None, facets: int = 16) -> DampedMode:
    """Solve the damped Coulomb mode (module docstring).

    ``points``: n x 3 contact points; ``normals``: per contact a list of one or two
    unit normals (into the peg); ``edges``: per contact the peg edge direction of an
    edge-corner contact (its only sliding direction) or None.
    """
    pts = np.asarray(points, float).reshape(-1, 3)
    nc = len(pts)
    edges = list(edges) if edges is not None else [None] * nc
    Cinv = np.linalg.inv(np.asarray(C, float))
    W = np.asarray(W, float)
    Js, Ns, Ds = _contact_rows(pts, normals, edges, facets)
    M, q, Nrow, Drow = _lcp_matrix(Js, Ns, Ds, mu, Cinv, W)
    gn, gd = Nrow.shape[0], Drow.shape[0]
    z = _solve_lcp(M, q)
    g, beta = z[:gn], z[gn:gn + gd]
    lam = Nrow.T @ g + Drow.T @ beta
    V = Cinv @ (W + lam)
    w = M @ z + q
    res = float(max(0.0, -w.min(), -z.min(), np.abs(w * z).max()))
    return DampedMode(V, _mode_contacts(g, beta, V, Js, Ns, Ds), res)


def _skew(p) -> np.ndarray:
    x, y, z = p
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def pose_mode(pose, W: np.ndarray, C: np.ndarray, scale: float, facets: int = 16) -> DampedMode:
    """The damped mode at a configuration pose (:mod:`contacts.spatial.kinematics`), every
    contact of the configuration present; points divided by ``scale`` (metres to the
    caller's length unit)."""
    from contacts.spatial.contact_frames import contact_frames

    frames = contact_frames(pose)
    pts = [fr.point / scale for fr in frames]
    nrm = [list(fr.normals) if fr.normals is not None else [fr.normal] for fr in frames]
    edges = [pose.config.contacts[i].peg.direction if fr.normals is not None else None
             for i, fr in enumerate(frames)]
    return damped_mode(pts, nrm, pose.config.spec.mu, C, W, edges=edges, facets=facets)
