"""The 3-D configuration graph: realizable configurations and the transitions between them.

Nodes
-----
A node is a *configuration* (thesis §3.2.1.5): a set of single contacts
``(peg element, hole element)`` in the element names of
:mod:`contacts.elements`, with a peg edge in a hole corner written as one
edge-corner contact (``BEx-/C0w``; the thesis's Case 2 is the union of the two
edge-edge configurations ``BEx-/TEx0`` and ``BEx-/TEyw``).  The candidate
contact sets are those of the enumerator
(:func:`contacts.enumerate_configurations` with edge-edge, vertex-face and
edge-corner contacts and up to five constraints, so that the thesis's
one-degree-of-freedom Case 3 exists).  A node enters the graph only when the
spatial mechanics exhibits a *witness*: a pose, solved by Newton iteration on
the configuration's contact equations, at which every contact point lies on
its elements and the peg does not penetrate the hole
(:func:`contacts.spatial_kinematics.check_validity`).  Nothing is assumed
realizable from its name.

Edges
-----
Edges are discovered lazily, from a configuration *and the pose at which the
peg entered it* (the state: the planner needs the entry pose anyway to measure
how far the peg slides).  Each edge is an event of the sliding peg:

``corner reached``
    an edge-edge contact's point reaches the end of the hole's top edge: the
    peg edge lies in the corner (edge-edge -> edge-corner, +1 constraint);
``corner left``
    the reverse: the peg edge leaves a corner along one of its two top edges;
``peg corner crossed``
    a bottom edge's contact point reaches its bottom vertex and the vertex
    passes below the rim: the contact moves to the side edge above that
    vertex (same hole element), or -- when the hole element is a top edge
    and the enumerator's insertion rule allows it -- the vertex goes in and
    the edge-edge contact becomes vertex-face on the face below that edge;
``rim cleared``
    the same event, but the contact does not continue: the bottom edge goes
    below the rim and the contact is released (penalised like a break);
``contact made``
    a new edge-edge or vertex-face contact appears between elements not yet
    touching;
``contact broken``
    a contact is lifted off at the entry pose: allowed only as an explicit
    move, penalised by the ``break`` weight.

Every event pose is computed by the mechanics: from the entry pose the
configuration's (or the new configuration's) equations, plus the event's own
equation (a contact parameter at its bound), are solved by minimum-norm
Newton steps, which finds the event pose nearest the entry pose.  The event
is accepted only if that pose is valid for the old configuration (no other
contact has left its element first) and a pose slightly past the event
(``interior_step``) is valid for the new one.  Withdrawal events (a side edge
contact sliding down to its bottom vertex, a vertex rising to the rim) are not
generated: the planner plans insertions.

Frames and units: peg frame, metres and radians internally (see
:mod:`contacts.spatial_kinematics`); distances reported in the spec's units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import networkx as nx
import numpy as np

from contacts import elements as E
from contacts.configurations import enumerate_configurations
from contacts.errors import InputError, MechanicsError
from contacts.spatial.kinematics import (
    Configuration3D,
    build_configuration,
    check_validity,
    rpy_matrix,
)
from contacts.spec import SpatialSpec

ENUM_KINDS = ("edge-edge", "vertex-face", "edge-corner")
MAX_CONSTRAINTS = 5
# The enumerator's order (kind, then element-model order), so that node ids are its ids.
_KIND_ORDER = ("SE", "BE", "V", "F", "FB", "TE", "C", "S", "T")
_NAMES = list(E.SPATIAL)

Contacts = tuple[tuple[str, str], ...]


def canonical(contacts) -> Contacts:
    """Contacts in a fixed order (peg element order, then hole element order)."""
    def key(c):
        p, h = E.element(c[0]), E.element(c[1])
        return (_KIND_ORDER.index(p.kind), _NAMES.index(p.name), _KIND_ORDER.index(h.kind),
                _NAMES.index(h.name))
    return tuple(sorted((tuple(c) for c in contacts), key=key))


def node_id(contacts: Contacts) -> str:
    """The enumerator's id format: ``peg/hole`` pairs joined by commas."""
    return ",".join(f"{p}/{h}" for p, h in contacts)


def parse_id(cid: str) -> Contacts:
    try:
        return canonical(tuple(part.split("/")) for part in cid.split(","))
    except ValueError:
        raise InputError("configuration", cid, "must be 'peg/hole' pairs joined by commas, "
                         "e.g. BEy-/TExl,SE--/TEy0,BEx-/TEx0") from None


@lru_cache(maxsize=4)
def catalog(shape: str = "rectangle") -> dict[frozenset, object]:
    """Enumerated contact sets (candidates for nodes) keyed by frozenset of contacts."""
    cs = enumerate_configurations(dim=3, kinds=ENUM_KINDS, max_contacts=MAX_CONSTRAINTS,
                                  shape=shape)
    return {frozenset(c.contacts): c for c in cs}


# --------------------------------------------------------------------------- kinematics
@lru_cache(maxsize=4096)
def _model(contacts: Contacts, spec: SpatialSpec) -> Configuration3D:
    return build_configuration(contacts, spec)


def model(contacts: Contacts, spec: SpatialSpec) -> Configuration3D:
    return _model(canonical(contacts), spec)


def param_index(cfg: Configuration3D) -> list[tuple[int, str, int, int]]:
    """``(contact index, 'peg'|'hole', component, index into x)`` for every contact parameter."""
    out = []
    k = 6
    for i, c in enumerate(cfg.contacts):
        for j in range(c.peg.dim):
            out.append((i, "peg", j, k))
            k += 1
        for j in range(c.hole.dim):
            out.append((i, "hole", j, k))
            k += 1
    return out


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
    """Contact parameters keyed ``'<peg element>/<hole element>:<name>'`` (metres)."""
    out = {}
    names = cfg.unknowns
    for i, _side, _j, k in param_index(cfg):
        c = cfg.contacts[i]
        out[f"{c.peg.name}/{c.hole.name}:{names[k]}"] = float(x[k])
    return out


def move_distance(cfg: Configuration3D, xa: np.ndarray, xb: np.ndarray) -> float:
    """Distance in contact parameters between two poses of one configuration (metres).

    The Euclidean norm of the change of every linear contact parameter
    (the thesis's ``a, a', b, b', ...``) -- the "small motions" measure of
    §3.3.2.  Angles are not included: they follow from the parameters.
    """
    idx = [k for *_, k in param_index(cfg)]
    return float(np.linalg.norm(np.asarray(xb)[idx] - np.asarray(xa)[idx]))


@lru_cache(maxsize=64)
def _geometry(spec: SpatialSpec) -> dict:
    return E.spatial_geometry(spec)


def bottom_vertex_heights(spec: SpatialSpec, x: np.ndarray) -> dict[str, float]:
    """Height z' of each bottom vertex in the hole frame (negative = below the rim)."""
    C = rpy_matrix(*x[:3])
    geom = _geometry(spec)
    return {v.name: float((C.T @ (geom[v.name].p - x[3:6]))[2]) for v in E.elements("V")}


# sin of the crossing angle below which an edge-edge contact counts as a line
# contact (parallel edges: a configuration the element model cannot name, whose
# normal and statics are undefined).  1e-3: the normal is then still known to
# ~1e-10 and a contact point moves at most 1000x a lateral error along the edges.
MIN_EDGE_ANGLE = 1e-3
# steps of the continuation that follows a configuration to a bound event when the
# direct minimum-norm jump gives no valid pose (GraphBuilder._continue_to)
CONTINUATION = 10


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


def _at_bound(cfg: Configuration3D, x: np.ndarray, tol: float) -> bool:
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
    """:func:`contacts.spatial_kinematics.element_frame`, cached (geometry is per spec)."""
    from contacts.spatial.kinematics import element_frame as ef

    return ef(name, spec)


def _gap(spec: SpatialSpec, x: np.ndarray, pair: tuple[str, str]) -> float:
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


# --------------------------------------------------------------------------- events
@dataclass(frozen=True)
class Transition:
    """One discovered edge of the graph, from one entry state."""

    source: Contacts
    target: Contacts
    kind: str
    event: str
    event_x: np.ndarray  # pose at the event, unknowns of the *source* configuration
    target_x: np.ndarray  # witness pose a little past the event, target's unknowns
    move: float  # metres of contact-parameter motion from the entry pose to the event
    bound: tuple | None = None  # (x index in source, bound value, sense) of a bound event
    new_contact: tuple | None = None  # the contact made (contact-made events)
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Pending:
    """An event not yet computed (the costly part of expanding a state): a bound event
    whose pose needs a continuation -- from state ``(source, x)``, unknown ``k``
    (parameter ``j`` of contact ``i``, ``side``) to ``bound`` -- or a ``contact made``
    candidate (``pair``).  ``min_move`` (a bound event's own travel; 0 for a contact
    made) is a lower bound on the move of every transition it can give, ``targets`` the
    contact sets it can lead to: the search uses both for a lower bound on the cost
    before resolving it (:meth:`GraphBuilder.resolve`)."""

    source: Contacts
    x: np.ndarray
    i: int
    side: str
    j: int
    k: int
    bound: float
    min_move: float
    targets: tuple
    kind: str = "bound"
    pair: tuple | None = None
    resolved: tuple | None = None


@lru_cache(maxsize=1024)
def _element_end_cached(name: str, bound: float, spec) -> str | None:
    el = element_frame(name, spec)
    p = el.point(np.array([bound]))
    geom = _geometry(spec)
    kind = "V" if el.body == "peg" else "C"
    for e in E.elements(kind):
        if np.linalg.norm(geom[e.name].p - p) < 1e-9 * max(spec.l, 1e-3):
            return e.name
    return None


def _element_end(el, value_index: int, bound: float, spec) -> str | None:
    """Name of the vertex/corner at parameter ``bound`` of an edge element."""
    return _element_end_cached(el.name, float(bound), spec)


# the event set is scanned (GraphBuilder._event_set) in steps of max(l, w) / EVENT_SCAN,
# at most EVENT_REACH x max(l, w) each way
EVENT_SCAN = 20
EVENT_REACH = 0.5
# valid event poses tried, nearest first, by the straight-path continuation
EVENT_TRIES = 4


def _path_to(cfg: Configuration3D, x: np.ndarray, ks: list[int], targets: list[float]
             ) -> tuple[np.ndarray, float] | None:
    """Move unknowns ``ks`` linearly from ``x`` to ``targets`` in ``CONTINUATION`` steps
    (minimum-norm projection of the rest from the previous pose); every pose valid.
    Returns the final pose and the path length in contact parameters."""
    xc = np.array(x, float)
    v0 = [float(xc[k]) for k in ks]
    move = 0.0
    for n in range(1, CONTINUATION + 1):
        f = n / CONTINUATION
        xn = project(cfg, xc, {k: a + (b - a) * f for k, a, b in zip(ks, v0, targets,
                                                                       strict=True)})
        if xn is None or valid_pose(cfg, xn):
            return None
        move += move_distance(cfg, xc, xn)
        xc = xn
    return xc, move


def _drop(x: np.ndarray, k: int) -> np.ndarray:
    """``x`` with unknown ``k`` marked as not at a bound (NaN), for :func:`_at_bound`."""
    y = np.array(x, float)
    y[k] = np.nan
    return y


class GraphBuilder:
    """Lazily discovers realizable configurations and transitions (module docstring)."""

    def __init__(self, spec: SpatialSpec, shape: str = "rectangle",
                 interior_step: float | None = None):
        self.spec = spec
        self.cat = catalog(shape)
        clearance = min(spec.lp - spec.l, spec.wp - spec.w)
        self.h = interior_step if interior_step is not None else 0.05 * clearance
        # A contact farther than this at the entry pose is not "about to be made".
        self.max_gap = 0.5 * min(spec.l, spec.w)
        self.graph = nx.DiGraph()
        self.rejected: list[dict] = []
        self._cache: dict = {}
        self._event_sets: dict = {}

    # -- nodes
    def allowed(self, contacts: Contacts) -> bool:
        return frozenset(contacts) in self.cat

    def add_node(self, contacts: Contacts, x: np.ndarray) -> None:
        cid = node_id(contacts)
        if cid in self.graph:
            return
        info = self.cat.get(frozenset(contacts))
        cfg = model(contacts, self.spec)
        heights = bottom_vertex_heights(self.spec, x)
        self.graph.add_node(cid, contacts=contacts, type=info.type if info else "?",
                            orbit=info.orbit if info else cid, dof=cfg.dof,
                            corners=sum(1 for _, h in contacts if h.startswith("C")),
                            witness=x.copy(), vertices_below=sorted(
                                n for n, z in heights.items() if z < 0),
                            goal=is_goal(contacts, self.spec, x))

    def add_edge(self, t: Transition) -> None:
        a, b = node_id(t.source), node_id(t.target)
        self.add_node(t.target, t.target_x)
        if not self.graph.has_edge(a, b):
            self.graph.add_edge(a, b, kind=t.kind, event=t.event)

    # -- edges from a state
    def transitions(self, contacts: Contacts, x: np.ndarray) -> list[Transition]:
        """Every transition from the state (continuation events resolved)."""
        out, pending = self.transitions_lazy(contacts, x)
        for p in pending:
            out = out + self.resolve(p)
        out.sort(key=lambda t: (t.kind, node_id(t.target), t.event))
        return out

    def transitions_lazy(self, contacts: Contacts, x: np.ndarray
                         ) -> tuple[list[Transition], list[Pending]]:
        """The transitions from the state, except bound events that need a continuation
        (:meth:`_continue_to`, the costly part): those come back as :class:`Pending`
        events with the target sets they can lead to, for :meth:`resolve` later."""
        key = (contacts, tuple(np.round(x, 12)))
        if key in self._cache:
            return self._cache[key]
        cfg = model(contacts, self.spec)
        out: list[Transition] = []
        pending: list[Pending] = []
        out += self._bound_events(contacts, cfg, x, pending)
        out += self._contacts_made(contacts, cfg, x, pending)
        out += self._leave_and_break(contacts, cfg, x)
        out.sort(key=lambda t: (t.kind, node_id(t.target), t.event))
        self._cache[key] = (out, pending)
        return out, pending

    def resolve(self, p: Pending) -> list[Transition]:
        """The transitions of a pending bound event (continuation, then its options)."""
        if p.resolved is None and p.kind == "contact made":
            out = self._made_transition(p.source, model(p.source, self.spec), p.x, p.pair)
            object.__setattr__(p, "resolved", tuple(out))
        if p.resolved is None:
            cfg = model(p.source, self.spec)
            xe, move, held = self._continue_to(cfg, p.x, p.k, p.bound)
            out = [] if xe is None else self._event_transitions(
                p.source, cfg, p.x, p.i, p.side, p.j, p.k, p.bound, xe, move, held)
            out.sort(key=lambda t: (t.kind, node_id(t.target), t.event))
            object.__setattr__(p, "resolved", tuple(out))
        return list(p.resolved)

    def _witness(self, target: Contacts, src_cfg: Configuration3D, xs: np.ndarray,
                 step: dict[tuple[str, str, str], float]) -> np.ndarray | None:
        """A valid pose of ``target`` just past the event (``step``: parameter moved in)."""
        if not self.allowed(target):
            return None
        try:
            cfg = model(target, self.spec)
        except (InputError, MechanicsError):
            return None
        y0 = map_pose(src_cfg, xs, cfg)
        absolute = {key for key, st in step.items() if isinstance(st, tuple)}
        if absolute:
            # seed new contacts given at a peg-edge position: that point, and its
            # projection onto the hole element, instead of the elements' reference ends
            C, r0 = rpy_matrix(*y0[:3]), y0[3:6]
            for i, side, _j, k in param_index(cfg):
                c = cfg.contacts[i]
                if side == "peg" and (c.peg.name, c.hole.name, "peg") in absolute:
                    y0[k] = step[(c.peg.name, c.hole.name, "peg")][1]
                    q = C.T @ (c.peg.point(y0[k:k + 1]) - r0)
                    for i2, side2, j2, k2 in param_index(cfg):
                        if i2 == i and side2 == "hole":
                            y0[k2] = float(c.hole.E[:, j2] @ (q - c.hole.p0))
        y0 = project(cfg, y0)
        if y0 is None:
            return None
        fixed = {}
        for i, side, j, k in param_index(cfg):
            c = cfg.contacts[i]
            key = (c.peg.name, c.hole.name, side)
            if side == "hole" and c.hole.kind == "face" and j == 0:
                continue  # a face's step is in its depth (second parameter) only
            if key in step:
                st = step[key]
                if not isinstance(st, tuple):
                    fixed[k] = y0[k] + st
                elif st[0] == "abs":
                    fixed[k] = st[1]
        y = project(cfg, y0, fixed) if fixed else y0
        if y is None or valid_pose(cfg, y):
            return None
        return y

    def _bound_events(self, contacts, cfg, x, pending: list | None = None
                      ) -> list[Transition]:
        out = []
        for i, side, j, k in param_index(cfg):
            c = cfg.contacts[i]
            el = c.peg if side == "peg" else c.hole
            if el.kind != "edge":
                continue  # face parameters: withdrawal/along-wall moves are not events here
            pe = c.peg.name
            for bound in (el.lower[j], el.upper[j]):
                if not math.isfinite(bound):
                    continue
                end = _element_end(el, j, bound, self.spec)
                if end is None:
                    continue
                if side == "peg" and E.element(pe).kind == "SE":
                    continue  # side edge sliding down to its vertex: withdrawal
                xe = project(cfg, x, {k: bound})
                move = None
                held: tuple[int, ...] = ()
                if (xe is None or valid_pose(cfg, xe)) and side == "peg":
                    # a vertex reaching the rim: the peg may have to rotate first
                    if pending is not None:
                        targets = tuple(t for t, _k, _s in self._options(contacts, i, cfg, end))
                        pending.append(Pending(contacts, x, i, side, j, k, float(bound),
                                               abs(float(x[k]) - float(bound)), targets))
                        continue
                    xe, move, held = self._continue_to(cfg, x, k, bound)
                    if xe is None:
                        continue
                elif xe is None or valid_pose(cfg, xe):
                    continue
                if move is None:
                    move = move_distance(cfg, x, xe)
                out += self._event_transitions(contacts, cfg, x, i, side, j, k, bound, xe,
                                               move, held)
        return out

    def _options(self, contacts, i, cfg, v) -> list[tuple[Contacts, str, dict]]:
        """Targets when vertex ``v`` at the end of contact ``i``'s bottom edge passes the
        rim: (contact set, kind, interior step of the new contacts)."""
        c = cfg.contacts[i]
        pe, he = c.peg.name, c.hole.name
        rest = tuple(cc for cc in contacts if cc != (pe, he))
        se = E.side_edge_at(v).name
        options = []
        if E.element(he).kind == "TE":
            options.append((canonical(rest + ((se, he),)), "peg corner crossed",
                            {(se, he, "peg"): self.h}))
            face = E.face_of(he).name
            options.append((canonical(rest + ((v, face),)), "peg corner crossed",
                            {(v, face, "hole"): self.h}))
        else:  # in a corner: the side edge stays in it or slides along one edge
            options.append((canonical(rest + ((se, he),)), "peg corner crossed",
                            {(se, he, "peg"): self.h}))
            tes = [te.name for te in E.top_edges_at(he)]
            for te in tes:
                options.append((canonical(rest + ((se, te),)), "peg corner crossed",
                                {(se, te, "peg"): self.h}))
            # The vertex enters the corner itself: the corner's two top edges
            # now touch the two other peg edges at the vertex, the side edge
            # on one top edge and the other bottom edge on the other (issue 4
            # item 1; the edge-edge pair that a vertex-corner contact resolves
            # into once the vertex is below the rim).
            other = next(b.name for b in E.bottom_edges_at(v) if b.name != pe)
            s_in = self._from_vertex(other, v)
            for te, te2 in (tes, tes[::-1]):
                options.append((canonical(rest + ((se, te), (other, te2))),
                                "peg corner crossed",
                                {(se, te, "peg"): self.h, (other, te2, "peg"): s_in}))
        if rest:
            options.append((canonical(rest), "rim cleared", {}))
        return [o for o in options if o[0] != contacts and self.allowed(o[0])]

    def _event_transitions(self, contacts, cfg, x, i, side, j, k, bound, xe, move, held
                           ) -> list[Transition]:
        c = cfg.contacts[i]
        el = c.peg if side == "peg" else c.hole
        pe, he = c.peg.name, c.hole.name
        end = _element_end(el, j, bound, self.spec)
        sense = -1.0 if bound == el.lower[j] else 1.0
        what = (f"the contact point of {pe}/{he} on {el.name} reaches {end} "
                f"(moves {self.spec.to_display(move):.4g} {self.spec.units})")
        rest = tuple(cc for cc in contacts if cc != (pe, he))
        if side == "hole":
            # corner reached: the peg edge now lies in corner `end`
            tgt = canonical(rest + ((pe, end),))
            y = self._witness(tgt, cfg, xe, {})
            return [] if y is None else [Transition(contacts, tgt, "corner reached", what,
                                                    xe, y, move, (k, bound, sense))]
        # peg corner crossed: vertex `end` of a bottom edge passes the rim
        v = end
        out = []
        for tgt, kind, step in self._options(contacts, i, cfg, v):
            if kind == "rim cleared":
                y = self._released(tgt, cfg, xe, v)
            else:
                y = self._witness(tgt, cfg, xe, step)
                if y is not None and kind == "peg corner crossed" and \
                        bottom_vertex_heights(self.spec, y)[v] >= 0:
                    y = None
            if y is None:
                continue
            desc = what + ("; " + ("contact moves to " + node_id(
                canonical(set(tgt) - set(contacts))) if kind != "rim cleared"
                else f"{pe}/{he} is released"))
            out.append(Transition(contacts, tgt, kind, desc, xe, y, move, (k, bound, sense),
                                  extra={"continuation": held} if held else {}))
        return out

    def _continue_to(self, cfg, x, k, bound
                     ) -> tuple[np.ndarray | None, float | None, tuple[int, ...]]:
        """Follow the configuration from ``x`` to a pose with unknown ``k`` at ``bound``.

        The single minimum-norm jump to the event can land on a pose the sliding
        peg never reaches (past a rotation the contacts force on it: e.g. the
        peg must straighten up before its far vertex can reach the rim).  Two
        continuations are tried, each in ``CONTINUATION`` equal steps, every
        intermediate pose required valid for the configuration (no contact leaves
        its element, no penetration):

        1. the event parameter moves to its bound, each step a minimum-norm
           projection from the previous pose (the remaining freedom takes the path
           of least motion);
        2. if that fails and the configuration has more than one degree of
           freedom: the event set (``k`` at ``bound``, ``DOF - 1`` dimensional) is
           sampled (:meth:`_event_set`), and for the valid event poses, nearest
           first, a straight path in ``DOF`` independent contact parameters (the
           event one and those that vary along the sample) from the entry pose to
           the event pose is followed.  The free rates of a configuration with
           DOF > 1 are chosen by the applied wrench (§3.5.1: the state's unit
           velocity is the planner's to choose), so any valid sliding path is
           a candidate motion; the nearest valid event pose along a straight path
           is the one the states' velocities then point to.

        Returns the event pose, the path length in contact parameters and the
        unknowns moved linearly (``Transition.extra["continuation"]``), or
        ``(None, None, ())`` when neither reaches a valid event pose.
        """
        out = _path_to(cfg, x, [k], [bound])
        if out is not None:
            return out[0], out[1], (k,)
        if cfg.dof < 2:
            return None, None, ()
        cands = self._event_set(cfg, x, k, bound)
        for _d, j, xe in cands[:EVENT_TRIES]:
            out = _path_to(cfg, x, [k, j], [bound, float(xe[j])])
            if out is not None:
                return out[0], out[1], (k, j)
        return None, None, ()

    def _event_set(self, cfg, x, k, bound) -> list[tuple[float, int, np.ndarray]]:
        """Valid poses of ``cfg`` with unknown ``k`` at ``bound``, nearest first.

        Each other contact parameter ``j`` that can be held together with ``k`` is
        scanned in turn (steps of ``max(l, w) / EVENT_SCAN``, at most
        ``EVENT_REACH max(l, w)`` each way, within its element), ``k`` held at
        the bound, every sample a minimum-norm projection from the previous one;
        a sample is kept if it is valid, non-degenerate and puts no other parameter
        exactly at an element end.  Distances are in contact parameters
        (:func:`move_distance`)."""
        key = (tuple((c.peg.name, c.hole.name) for c in cfg.contacts), k, float(bound))
        found = self._event_sets.get(key)
        if found is None:
            found = self._event_sets[key] = self._scan_event_set(cfg, x, k, bound)
        out = [(move_distance(cfg, x, y), j, y) for j, y in found]
        out.sort(key=lambda t: (round(t[0], 15), t[1]))
        return out

    def _scan_event_set(self, cfg, x, k, bound) -> list[tuple[int, np.ndarray]]:
        spec = self.spec
        x0 = project(cfg, x, {k: bound})
        if x0 is None:
            return []
        tol = 1e-6 * min(spec.lp - spec.l, spec.wp - spec.w)
        step = max(spec.l, spec.w) / EVENT_SCAN
        out = []
        J = cfg.jacobian(x0)
        for i, side, jj, j in param_index(cfg):
            if j == k:
                continue
            # only parameters that can be held together with the event one (the others
            # are functions of those along the event set: scanning them repeats it)
            rest = [m for m in range(len(x0)) if m not in (k, j)]
            if np.linalg.cond(J[:, rest]) > 1e10:
                continue
            c = cfg.contacts[i]
            el = c.peg if side == "peg" else c.hole
            lo, hi = el.lower[jj], el.upper[jj]
            for sgn in (1.0, -1.0):
                prev = x0
                for n in range(1, int(EVENT_SCAN * EVENT_REACH) + 1):
                    v = x0[j] + sgn * n * step
                    if v < lo or v > hi:
                        break
                    y = project(cfg, prev, {k: bound, j: v})
                    if y is None:
                        break
                    prev = y
                    if not valid_pose(cfg, y) and not _at_bound(cfg, _drop(y, k), tol):
                        out.append((j, y))
                        break  # the nearest valid sample in this direction
        return out

    def _from_vertex(self, edge: str, vertex: str) -> tuple[str, float]:
        """("seed", parameter value) a step ``h`` along peg edge ``edge`` from ``vertex``:
        the witness search starts there (the value itself is not held)."""
        el = element_frame(edge, self.spec)
        lo, hi = el.lower[0], el.upper[0]
        at_lo = _element_end_cached(edge, float(lo), self.spec) == vertex
        return ("seed", lo + self.h if at_lo else hi - self.h)

    def _released(self, tgt, src_cfg, xe, vertex) -> np.ndarray | None:
        if not self.allowed(tgt):
            return None
        cfg = model(tgt, self.spec)
        y = map_pose(src_cfg, xe, cfg)
        y = project(cfg, y)
        if y is None or valid_pose(cfg, y):
            return None
        return y

    def _contacts_made(self, contacts, cfg, x, pending: list | None = None
                       ) -> list[Transition]:
        out = []
        used_p = {p for p, _ in contacts}
        used_h = {h for _, h in contacts}
        cands = []
        for pe in E.elements(part="peg"):
            if pe.name in used_p or pe.kind not in ("SE", "BE", "V"):
                continue
            for he in E.elements(part="hole"):
                if he.name in used_h:
                    continue
                if pe.kind in ("SE", "BE") and he.kind == "TE" or pe.kind == "V" and he.kind == "S":
                    cands.append((pe.name, he.name))
        for pair in cands:
            tgt = canonical(contacts + (pair,))
            if not self.allowed(tgt):
                continue
            if _gap(self.spec, x, pair) > self.max_gap:
                continue
            if pending is not None:  # buildability is checked when it is resolved
                pending.append(Pending(contacts, x, -1, "made", -1, -1, math.nan, 0.0,
                                       (tgt,), kind="contact made", pair=pair))
                continue
            out += self._made_transition(contacts, cfg, x, pair)
        return out

    def _made_transition(self, contacts, cfg, x, pair) -> list[Transition]:
        tgt = canonical(contacts + (pair,))
        try:
            tcfg = model(tgt, self.spec)
        except (InputError, MechanicsError):
            return []
        found = self._made_event(cfg, x, tcfg)
        if found is None:
            return []
        xe, y = found
        move = move_distance(cfg, x, xe)
        what = (f"{pair[0]} meets {pair[1]} "
                f"(moves {self.spec.to_display(move):.4g} {self.spec.units})")
        return [Transition(contacts, tgt, "contact made", what, xe, y, move, new_contact=pair)]

    def _made_event(self, cfg, x, tcfg) -> tuple[np.ndarray, np.ndarray] | None:
        """The nearest *non-degenerate* pose at which the new contact is made.

        Candidates: the minimum-norm projection of the entry pose onto the target's
        contact equations, and the same projection with one of the source's contact
        parameters held at its entry value (the peg slides in the source
        configuration with that parameter still; these are other points of the
        target's solution set, reached by other sliding directions).  A candidate is
        kept if it is valid for both configurations, non-degenerate (no edge-edge
        contact within ``MIN_EDGE_ANGLE`` of parallel: a line contact) and does not put
        a source contact parameter exactly at an element end (a simultaneous second
        event, whose state is ambiguous).  Of the kept ones the smallest move wins.
        """
        y0 = map_pose(cfg, x, tcfg)
        cands: list = [None]
        src_idx = {}
        for i, side, j, k in param_index(cfg):
            c = cfg.contacts[i]
            src_idx[(c.peg.name, c.hole.name, side, j)] = k
        for i, side, j, k in param_index(tcfg):
            c = tcfg.contacts[i]
            key = (c.peg.name, c.hole.name, side, j)
            if key in src_idx:
                cands.append({k: x[src_idx[key]]})
        best = None
        tol = 1e-6 * min(self.spec.lp - self.spec.l, self.spec.wp - self.spec.w)
        for n_c, y in enumerate(cands):
            if n_c == 1 and best is not None:
                break  # the plain projection is non-degenerate: it is the nearest
            y = project(tcfg, y0, y)
            if y is None or valid_pose(tcfg, y) or _at_bound(tcfg, y, tol):
                continue
            # the event pose as a pose of the source configuration
            xe = project(cfg, map_pose(tcfg, y, cfg))
            if xe is None or valid_pose(cfg, xe) or _at_bound(cfg, xe, tol):
                continue
            move = move_distance(cfg, x, xe)
            if best is None or move < best[0] - 1e-15:
                best = (move, xe, y)
        return None if best is None else (best[1], best[2])

    def _leave_and_break(self, contacts, cfg, x) -> list[Transition]:
        out = []
        for pe, he in contacts:
            rest = tuple(cc for cc in contacts if cc != (pe, he))
            if he.startswith("C"):
                for te in E.top_edges_at(he):
                    tgt = canonical(rest + ((pe, te.name),))
                    y = self._witness(tgt, cfg, x, {})
                    if y is not None:
                        out.append(Transition(contacts, tgt, "corner left",
                                              f"{pe} leaves {he} along {te.name}", x.copy(), y,
                                              0.0))
            if rest:
                y = self._released(canonical(rest), cfg, x, None)
                if y is not None:
                    out.append(Transition(contacts, canonical(rest), "contact broken",
                                          f"{pe}/{he} is lifted off", x.copy(), y, 0.0))
        return out


# --------------------------------------------------------------------------- goal
GOAL_DEFINITION = (
    "a realizable configuration whose every contact is a side edge on a top edge or "
    "in a corner (SE/TE, SE/C) or a bottom vertex on a side face (V/S), with at least "
    "two contacts and at least one side-edge contact, whose witness pose has all four "
    "bottom vertices below the rim (z' < 0): the peg is in the hole, sliding on its side "
    "edges (the thesis's Case 4 is such a configuration)")


def is_goal(contacts: Contacts, spec: SpatialSpec, x: np.ndarray) -> bool:
    kinds = [(E.element(p).kind, E.element(h).kind) for p, h in contacts]
    if len(contacts) < 2 or not any(pk == "SE" for pk, _ in kinds):
        return False
    if not all((pk == "SE" and hk in ("TE", "C")) or (pk == "V" and hk == "S")
               for pk, hk in kinds):
        return False
    return all(z < 0 for z in bottom_vertex_heights(spec, x).values())


__all__ = ["GraphBuilder", "Transition", "Pending", "canonical", "node_id", "parse_id", "model",
           "project", "move_distance", "contact_params", "is_goal", "GOAL_DEFINITION",
           "bottom_vertex_heights", "param_index", "map_pose", "catalog"]
