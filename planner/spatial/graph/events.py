"""Bound events of the sliding peg: a contact point reaching the end of its
edge (``corner reached``, ``peg corner crossed``, ``rim cleared``), and the
explicit moves out of a state (``corner left``, ``contact broken``).  A mixin
of :class:`planner.spatial.graph.builder.GraphBuilder` (it uses the builder's
``spec``, interior step ``h``, ``_witness``, ``_released`` and the
:class:`~planner.spatial.graph.continuation.Continuation` it is mixed with)."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from contacts import elements as E
from planner.spatial.graph.nodes import (
    Contacts,
    _geometry,
    bottom_vertex_heights,
    canonical,
    node_id,
    param_index,
)
from planner.spatial.graph.poses import element_frame, move_distance, project, valid_pose
from planner.spatial.graph.transition import Pending, Transition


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


class BoundEvents:
    """Bound events and explicit moves of a state (mixin)."""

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
        if el.dim != 1:
            # A point on a face (a vertex on the top surface) reaching one of the face's bounds
            # reaches an edge, not a vertex or corner: the transitions below name the end of an
            # edge.  That event is not modelled; the search takes no transition from it (met
            # on a generated 34 x 26 mm peg, mu 0.11: it raised before).
            return []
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

    def _from_vertex(self, edge: str, vertex: str) -> tuple[str, float]:
        """("seed", parameter value) a step ``h`` along peg edge ``edge`` from ``vertex``:
        the witness search starts there (the value itself is not held)."""
        el = element_frame(edge, self.spec)
        lo, hi = el.lower[0], el.upper[0]
        at_lo = _element_end_cached(edge, float(lo), self.spec) == vertex
        return ("seed", lo + self.h if at_lo else hi - self.h)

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
