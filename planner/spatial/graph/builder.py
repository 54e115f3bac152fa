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
(:func:`contacts.spatial.kinematics.check_validity`).  Nothing is assumed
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
:mod:`contacts.spatial.kinematics`); distances reported in the spec's units.
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from contacts.errors import InputError, MechanicsError
from contacts.spatial.kinematics import Configuration3D, rpy_matrix
from contacts.spec import SpatialSpec
from planner.spatial.graph.contact_made import ContactsMade
from planner.spatial.graph.continuation import Continuation
from planner.spatial.graph.events import BoundEvents
from planner.spatial.graph.nodes import (
    Contacts,
    bottom_vertex_heights,
    catalog,
    is_goal,
    model,
    node_id,
    param_index,
)
from planner.spatial.graph.poses import map_pose, project, valid_pose
from planner.spatial.graph.transition import Pending, Transition


class GraphBuilder(BoundEvents, Continuation, ContactsMade):
    """Lazily discovers realizable configurations and transitions (module docstring)."""

    def __init__(self, spec: SpatialSpec, shape: str = "rectangle",
                 interior_step: float | None = None):
        self.spec = spec
        self.cat = catalog(shape)
        clearance = spec.clearance
        self.h = interior_step if interior_step is not None else 0.05 * clearance
        # A contact farther than this at the entry pose is not "about to be made".
        self.max_gap = 0.5 * min(spec.l, spec.w)
        self.graph = nx.DiGraph()
        self.rejected: list[dict] = []
        self._cache: dict = {}
        self._event_sets: dict = {}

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
        moved = self.motion_events(contacts, x)
        if moved is not None:
            self._cache[key] = (sorted(moved, key=lambda t: (t.kind, node_id(t.target), t.event)),
                                [])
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

    def motion_events(self, contacts: Contacts, x: np.ndarray) -> list[Transition] | None:
        """The events of a prescribed motion of the state, or None: the sliding events
        above (each event pose the contact-equation solution nearest the entry pose).
        The hook of :class:`planner.spatial.corner.path.PivotGraph` (the corner pivot:
        the peg turned upright about its side edge in a hole corner)."""
        return None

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

    def _released(self, tgt, src_cfg, xe, vertex) -> np.ndarray | None:
        if not self.allowed(tgt):
            return None
        cfg = model(tgt, self.spec)
        y = map_pose(src_cfg, xe, cfg)
        y = project(cfg, y)
        if y is None or valid_pose(cfg, y):
            return None
        return y
