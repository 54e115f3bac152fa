"""``contact made`` events: a new edge-edge or vertex-face contact between
elements not yet touching, at the nearest non-degenerate pose.  A mixin of
:class:`planner.spatial.graph.builder.GraphBuilder` (it uses the builder's
``spec``, ``max_gap`` and ``allowed``)."""

from __future__ import annotations

import math

import numpy as np

from contacts import elements as E
from contacts.errors import InputError, MechanicsError
from planner.spatial.graph.nodes import canonical, model, param_index
from planner.spatial.graph.poses import at_bound, element_gap, map_pose, move_distance, project, valid_pose
from planner.spatial.graph.transition import Pending, Transition


class ContactsMade:
    """Candidate and resolved ``contact made`` events of a state (mixin)."""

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
            if element_gap(self.spec, x, pair) > self.max_gap:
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
        tol = 1e-6 * self.spec.clearance
        for n_c, y in enumerate(cands):
            if n_c == 1 and best is not None:
                break  # the plain projection is non-degenerate: it is the nearest
            y = project(tcfg, y0, y)
            if y is None or valid_pose(tcfg, y) or at_bound(tcfg, y, tol):
                continue
            # the event pose as a pose of the source configuration
            xe = project(cfg, map_pose(tcfg, y, cfg))
            if xe is None or valid_pose(cfg, xe) or at_bound(cfg, xe, tol):
                continue
            move = move_distance(cfg, x, xe)
            if best is None or move < best[0] - 1e-15:
                best = (move, xe, y)
        return None if best is None else (best[1], best[2])
