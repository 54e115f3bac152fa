"""A witness pose for a configuration from nothing: is the contact set realizable for
these dimensions?  (``chamferless enumerate --realizable``.)

The graph builder finds its nodes' witnesses from the pose of a neighbouring
configuration (:meth:`GraphBuilder._witness`).  Counting the realizable members of
a whole catalogue has no neighbour to start from, so here the same contact
equations (:func:`planner.spatial.graph.poses.fast`) are solved by minimum-norm
Gauss-Newton steps from a fixed set of seed poses, all seeds at once, with every
contact parameter held inside its element, and a solution is a witness when the
builder's own test accepts it (:func:`planner.spatial.graph.poses.valid_pose`: on the elements, no
penetration, edges crossing).

The answer is one-sided: a witness proves the set realizable; finding none from
the seeds does not prove it is not.  Realizability is invariant under the
rectangle's symmetries applied to peg and hole together (:func:`joint_orbit`), so
:func:`realizable_counts` solves one member of each such orbit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

import numpy as np

from contacts import elements as E
from contacts import ids
from contacts.errors import InputError, MechanicsError
from contacts.spec import SpatialSpec
from planner.spatial.graph.nodes import Contacts, model, param_index
from planner.spatial.graph.poses import fast, valid_pose

# Seed poses: the peg centred over the opening, leaning by (tx, ty) (upright, about
# the clearance, moderately, steeply; both senses), its bottom centre at each of
# DEPTHS x L below the rim; each contact parameter starts at the projection of the
# other element's reference point onto its element, so that the minimum-norm steps
# start from a peg that is nearly in contact and move it as little as possible.
_LEANS = (0.0, 0.003, -0.003, 0.15, -0.15, 0.5, -0.5)
SEEDS = tuple((a, b, 0.0) for a in _LEANS for b in _LEANS)
DEPTHS = (0.0, 0.15, 0.7)
DAMPING = 1e-12  # of J J^T (weighted lengths, m^2): far below any step that matters
ANGLE_BOUND = 1.2  # rad, as the graph's projection (poses.project)
INTERIOR = 1e-6  # fraction of an element's extent kept clear of its ends
# Converged but invalid (penetrating) poses are moved along the contact manifold by
# this many rounds of a random step (fractions of the part size, and rad) and re-solved.
WALK_ROUNDS = 2
WALK_STEP = (0.02, 0.05)


def witness(contacts: Contacts, spec: SpatialSpec) -> np.ndarray | None:
    """A valid pose of ``contacts`` (the configuration's unknowns), or None if none of
    the seeds leads to one."""
    try:
        cfg = model(contacts, spec)
    except (InputError, MechanicsError):
        return None
    n = len(cfg.unknowns)
    scale = max(spec.l, spec.w, spec.L)
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    lo[:3], hi[:3] = -ANGLE_BOUND, ANGLE_BOUND
    for i, side, j, k in param_index(cfg):
        el = cfg.contacts[i].peg if side == "peg" else cfg.contacts[i].hole
        a, b = el.lower[j], el.upper[j]
        span = (b - a) if math.isfinite(b) else scale
        lo[k] = a + INTERIOR * span
        hi[k] = b - INTERIOR * span if math.isfinite(b) else np.inf
    x = _seeds(cfg, spec, lo, hi)
    fk = fast(cfg)
    tol = 1e-10 * scale
    rng = np.random.default_rng(0)  # the same answer on every run
    for _round in range(WALK_ROUNDS + 1):
        found, on = _solve(fk, cfg, x, lo, hi, spec.L, tol)
        if found is not None:
            return found
        if not len(on):
            return None  # no seed satisfies the contact equations: nothing to walk from
        x = on + rng.normal(size=on.shape) * np.where(np.arange(n) < 3, WALK_STEP[1],
                                                      WALK_STEP[0] * scale)
        x = np.clip(x, lo, hi)
    return None


def _seeds(cfg, spec: SpatialSpec, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The seed poses (module constants) as rows of the configuration's unknowns."""
    S = len(SEEDS) * len(DEPTHS)
    x = np.zeros((S, len(cfg.unknowns)))
    x[:, :3] = np.tile(SEEDS, (len(DEPTHS), 1))
    C = _batch(fast(cfg), x)[2][:, 0]  # peg frame <- hole frame, per seed
    axis = C[:, 2, :]  # the peg's z axis in hole coordinates (row 2 of C)
    bottom = np.column_stack([np.full(S, spec.lp / 2), np.full(S, spec.wp / 2),
                              -np.repeat(DEPTHS, len(SEEDS)) * spec.L])
    origin = bottom + spec.L * axis  # the peg frame's origin, hole coordinates
    x[:, 3:6] = -np.einsum("sab,sb->sa", C, origin)  # C q + R0 = p at q = origin, p = 0
    for i, side, j, k in param_index(cfg):
        c = cfg.contacts[i]
        el, other = (c.peg, c.hole) if side == "peg" else (c.hole, c.peg)
        if side == "peg":  # the other element's reference point, in this body's frame
            p = np.einsum("sab,b->sa", C, other.p0) + x[:, 3:6]
        else:
            p = np.einsum("sba,sb->sa", C, other.p0 - x[:, 3:6])
        x[:, k] = (p - el.p0) @ el.E[:, j]
    return np.clip(x, lo, hi)


def _batch(fk, x: np.ndarray, jac: bool = False):
    """Residuals (and Jacobians) of the contact equations at many poses at once: the
    equations of :class:`planner.spatial.graph.poses._Fast`, vectorised over the rows
    of ``x``.  Returns ``(r, J, dC)``, ``dC[:, 0]`` the attitude C."""
    cx, sx = np.cos(x[:, 0]), np.sin(x[:, 0])
    cy, sy = np.cos(x[:, 1]), np.sin(x[:, 1])
    cz, sz = np.cos(x[:, 2]), np.sin(x[:, 2])
    czsy, szsy, z = cz * sy, sz * sy, np.zeros_like(cx)
    # C = ROT(z) ROT(y) ROT(x) (3.41) and its partials, as _Fast.both writes them
    M = np.stack((
        cz * cy, czsy * sx - sz * cx, czsy * cx + sz * sx,
        sz * cy, szsy * sx + cz * cx, szsy * cx - cz * sx,
        -sy, cy * sx, cy * cx,
        z, czsy * cx + sz * sx, -czsy * sx + sz * cx,
        z, szsy * cx - cz * sx, -szsy * sx - cz * cx,
        z, cy * cx, -cy * sx,
        -czsy, cz * cy * sx, cz * cy * cx,
        -szsy, sz * cy * sx, sz * cy * cx,
        -cy, -sy * sx, -sy * cx,
        -sz * cy, -szsy * sx - cz * cx, -szsy * cx + cz * sx,
        cz * cy, czsy * sx - sz * cx, czsy * cx + sz * sx,
        z, z, z), axis=1).reshape(-1, 4, 3, 3)
    C = M[:, 0]
    p = x[:, 6:]
    q = fk.hp0[None] + np.einsum("nam,sm->sna", fk.HE, p)
    r = (np.einsum("sab,snb->sna", C, q) + x[:, None, 3:6] - fk.pp0[None]
         - np.einsum("nam,sm->sna", fk.PE, p)).reshape(len(x), -1)
    if not jac:
        return r, None, M
    S, n3 = r.shape
    J = np.zeros((S, n3, x.shape[1]))
    J[:, :, :3] = np.einsum("skab,snb->snak", M[:, 1:], q).reshape(S, n3, 3)
    J[:, :, 3:6] = np.tile(np.eye(3), (fk.n, 1))[None]
    J[:, :, 6:] = (np.einsum("sab,nbm->snam", C, fk.HE) - fk.PE[None]).reshape(S, n3, fk.m)
    return r, J, M


def _solve(fk, cfg, x, lo, hi, L, tol, iters: int = 40):
    """Minimum-norm Gauss-Newton steps inside the bounds, for all seeds at once (as
    :func:`planner.spatial.graph.poses.project`, angles weighted by L); a variable
    held at a bound with the step pushing it out is dropped from that step.

    Returns ``(witness or None, converged invalid poses)``.  A seed leaves the batch
    when it converges (the first valid one ends the search) or stalls (its residual
    no longer halves in five steps: the bounds or a singular set stop it)."""
    W = np.where(np.arange(x.shape[1]) < 3, L, 1.0)
    x = np.clip(x, lo, hi)
    history: list[np.ndarray] = []
    invalid: list[np.ndarray] = []
    for it in range(iters + 1):
        if not len(x):
            break
        r, J, _ = _batch(fk, x, jac=True)
        rn = np.sqrt(np.einsum("si,si->s", r, r))
        done = rn < tol
        for k in np.flatnonzero(done):
            if not valid_pose(cfg, x[k]):
                return x[k], np.empty((0, x.shape[1]))
            invalid.append(x[k])
        history.append(rn)
        keep = ~done
        if len(history) > 5:
            keep &= rn < 0.5 * history[-6]
        if it == iters or not keep.any():
            break
        x, r, J = x[keep], r[keep], J[keep]
        history = [h[keep] for h in history[-5:]]
        Jw = J / W
        held = np.zeros(x.shape, bool)
        for _pass in range(2):
            Jh = np.where(held[:, None, :], 0.0, Jw)
            A = np.einsum("sij,skj->sik", Jh, Jh)
            try:  # damped: a set with redundant equations (Case 3's corners) is singular
                y = np.linalg.solve(A + DAMPING * np.eye(r.shape[1])[None], r[..., None])
            except np.linalg.LinAlgError:
                y = np.linalg.pinv(A) @ r[..., None]
            dz = -np.einsum("sji,sj->si", Jh, y[..., 0])
            dx = dz / W
            out = ((x <= lo) & (dx < 0)) | ((x >= hi) & (dx > 0))
            if not out.any():
                break
            held |= out
        big = np.max(np.abs(dx[:, :3]), axis=1, keepdims=True)
        dx *= np.minimum(1.0, 0.2 / np.maximum(big, 1e-300))
        x = np.clip(x + dx, lo, hi)
    return None, np.array(invalid).reshape(-1, x.shape[1])


def joint_orbit(contacts: Contacts) -> str:
    """The id naming ``contacts``' orbit under the rectangle's symmetries applied to peg
    and hole together (the smallest id of the orbit).

    Not the enumerator's orbit (:attr:`Configuration.orbit`), which also turns the
    peg alone (``V++/Sx0`` is ``V--/Sx0`` with the peg turned half a turn): the
    element names fix the peg's frame and a pose's yaw is bounded, so only a
    symmetry of both parts maps a witness to a witness."""
    out = []
    for g in E.rectangle_symmetries():
        out.append(ids.format_id([(g(E.element(p)).name, g(E.element(h)).name)
                                  for p, h in contacts]))
    return min(out)


def _has_witness(job) -> bool:
    contacts, spec = job
    return witness(contacts, spec) is not None


def realizable_counts(configs: Iterable, spec: SpatialSpec,
                      progress: Callable[[int, int], None] | None = None,
                      workers: int = 1) -> dict:
    """Per contact type, how many of ``configs`` (enumerated configurations) have a
    witness pose for ``spec``; one witness is solved per :func:`joint_orbit`, in
    ``workers`` processes.  ``progress(done, total)`` is called as orbits finish."""
    items = list(configs)
    orbit_of = {c.id: joint_orbit(c.contacts) for c in items}
    by_orbit: dict[str, list] = {}
    for c in items:
        by_orbit.setdefault(orbit_of[c.id], []).append(c)
    jobs = [(members[0].contacts, spec) for members in by_orbit.values()]
    if progress is not None:
        progress(0, len(jobs))
    if workers > 1:
        import multiprocessing as mp

        # the same spawn context as the simulator's trials (no forked numpy state)
        with mp.get_context("spawn").Pool(workers) as pool:
            answers = []
            for a in pool.imap(_has_witness, jobs, chunksize=16):
                answers.append(a)
                if progress is not None:
                    progress(len(answers), len(jobs))
    else:
        answers = []
        for job in jobs:
            answers.append(_has_witness(job))
            if progress is not None:
                progress(len(answers), len(jobs))
    found = dict(zip(by_orbit, answers, strict=True))
    types: dict[str, dict[str, int]] = {}
    for c in items:
        t = types.setdefault(c.type, {"configurations": 0, "realizable": 0})
        t["configurations"] += 1
        t["realizable"] += int(found[orbit_of[c.id]])
    return {"types": types, "configurations": len(items),
            "realizable": sum(t["realizable"] for t in types.values()),
            "orbits": len(by_orbit), "orbits_realizable": sum(found.values()),
            "realizable_ids": frozenset(c.id for c in items if found[orbit_of[c.id]])}
