"""The corner path: the configuration-graph search run from the corner-first start.

The corner-first plan (:mod:`planner.spatial.corner.strategy`) starts the peg leaning
toward a hole corner with a side edge in it (``SE/C``) and applies the strategy's
rules: the pivot, the re-aim, the free push.  Here the contact sequence those rules
drive the peg through is *found* by the k-best search of
:mod:`planner.spatial.graph.search` on the lazy configuration graph, not written in:

* **the motion** (:class:`PivotGraph`, the ``motion_events`` hook of
  :class:`planner.spatial.graph.GraphBuilder`): from a state whose contacts hold a
  side edge in a hole corner, the peg follows the twist of the damped Coulomb
  complementarity mode (:func:`contacts.spatial.coulomb.pose_mode`) of the rule of the
  step active at its sensed pose, in steps that turn it (or move its bottom) by
  ``TURN_STEP`` (rad, or bottom travel / damping length), each pose put back on the
  configuration's contact equations (the nearest solution).  The first pose that is
  invalid ends the motion at an event, located by bisection of the step: a contact
  parameter at the end of its element (the graph's bound events and their options:
  ``peg corner crossed``, ``rim cleared``, ``corner reached``), or the peg meeting a
  hole element it did not touch (``contact made``: the nearest of the graph's
  candidate pairs), or the mode lifting a contact off (``contact broken``: a touching
  contact released, the peg back in a configuration it was in, from a new pose -- the
  search allows ``REVISITS`` re-entries).  A turn that reaches the free push's tilt
  with every bottom vertex below the rim ends in ``released upright``; a state in the
  hole on its side edges (the graph's goal definition,
  :data:`planner.spatial.graph.GOAL_DEFINITION`) also goes ``in the hole``.  Both lead
  to the peg free in the hole (configuration ``free``, the search's goal), where the
  free push takes it to the goal depth.
* **the wrench** at a state is the strategy step active at its sensed pose (the
  steps' switch conditions: the pivot while both lean components are at least
  ``switch_1``, the re-aim while one is at least ``switch_2``, then the free push);
* **the margin** (:func:`state_margin`) of every target state under that wrench,
  from the exact damped-Coulomb mode, enters the heuristic ``margin`` score
  (:mod:`planner.spatial.graph.heuristics`): certified states cost less;
* **the wedge filter** (:func:`wedge_reason`): a transition into an in-hole
  two-point state with its contacts on opposite hole walls whose contacts can hold
  the step's wrench (friction-cone hold LP, :func:`contacts.spatial.statics.lp_check`)
  is not expanded; the search returns it with the reason.

Frames: world = hole frame, peg axes the columns of ``R = C^T``; metres, radians.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from contacts import elements as E
from contacts.errors import InputError, MechanicsError
from contacts.spatial.coulomb import pose_mode
from contacts.spatial.kinematics import Pose, rpy_matrix
from contacts.spatial.statics import StaticsState, lp_check
from contacts.spec import SpatialSpec
from planner.policy.pose import PoseRule, sensed
from planner.spatial.corner.starts import (
    CORNERS,
    CornerStart,
    axis_rotation,
    config_pose,
    pose_margin,
    thesis_angles,
)
from planner.spatial.graph import (
    GraphBuilder,
    Transition,
    canonical,
    is_goal,
    model,
    node_id,
    param_index,
)
from planner.spatial.graph.heuristics import DEFAULT_WEIGHTS
from planner.spatial.graph.nodes import bottom_vertex_heights
from planner.spatial.graph.poses import element_gap, move_distance, project, valid_pose
from planner.spatial.graph.search import SearchResult, k_best_paths

TURN_STEP = 0.0125  # rad per step of the motion (or bottom travel / damping length)
MAX_STEPS = 400  # steps of one state's motion before it is given up
BISECT = 30  # halvings of the step in which an event happens
# a touching contact the rule lifts off again returns the peg to the corner state: the
# path may re-enter a configuration (from a new pose) this many times
REVISITS = 3
FREE = "free"  # the id written for the configuration without contacts
STEP_NAMES = ("pivot", "re-aim", "free push")


def world_rotation(x: np.ndarray) -> np.ndarray:
    """Peg axes in the hole frame (columns) of a pose's angles."""
    return rpy_matrix(*x[:3]).T


def active_step(R: np.ndarray, params: dict) -> tuple[int, PoseRule]:
    """The strategy step active at sensed rotation ``R`` (its switch conditions, in
    order) and its rule (``params``: :data:`planner.spatial.corner.strategy.PARAMS`, m)."""
    s = sensed(R)
    lx, ly = abs(s["lean_x"]), abs(s["lean_y"])
    if min(lx, ly) >= params["switch_1"]:
        return 0, PoseRule(params["alpha_1"], params["m_1"])
    if max(lx, ly) >= params["switch_2"]:
        return 1, PoseRule(params["alpha_2"], 0.0, k_lean=params["m_2"] / params["switch_1"],
                           continuous=True)
    return 2, PoseRule(0.0, 0.0)


def _pose(contacts, x, spec) -> Pose:
    cfg = model(contacts, spec)
    return Pose(cfg, np.asarray(x, float), (), float(np.linalg.norm(cfg.residual(x))))


def state_margin(spec: SpatialSpec, contacts, x: np.ndarray, rule: PoseRule,
                 C: np.ndarray) -> dict:
    """Exact-model margin of a state under ``rule`` (per unit force, the spec's display
    length): the smallest of every contact's normal-force total, each corner edge's
    friction slack (sticking) or upward slide speed, and the upright-turning rate
    times the damping length -- :func:`planner.spatial.corner.starts.pivot_margin` at one pose,
    for any contacts.  ``-inf`` if a contact breaks; ``inf`` for the free peg."""
    if not contacts:
        return {"margin": math.inf}
    out = pose_margin(spec, _pose(contacts, x, spec), world_rotation(x), rule, C,
                      righting=bool(rule.m_right or rule.k_lean))
    return out if out is not None else {"margin": -math.inf, "why": "a contact breaks"}


_WALLS = {"x0": ("Sx0", "TEx0", "C00", "C0w"), "xl": ("Sxl", "TExl", "Cl0", "Clw"),
          "y0": ("Sy0", "TEy0", "C00", "Cl0"), "yw": ("Syw", "TEyw", "C0w", "Clw")}
_OPPOSITE = (("x0", "xl"), ("y0", "yw"))


def opposite_walls(contacts) -> tuple[str, str] | None:
    """The pair of opposite hole walls two contacts' hole elements lie on (a top edge or
    corner counts for its walls), or None."""
    if len(contacts) != 2:
        return None
    sides = [{w for w, els in _WALLS.items() if h in els} for _, h in contacts]
    for a, b in _OPPOSITE:
        if (a in sides[0] and b in sides[1]) or (b in sides[0] and a in sides[1]):
            return a, b
    return None


def wedge_reason(spec: SpatialSpec, contacts, x: np.ndarray, rule: PoseRule) -> str | None:
    """Why a state wedges, or None: two contacts on opposite hole walls, every bottom
    vertex below the rim, and the hold LP (:func:`lp_check`, linearised friction cones)
    says the contacts can hold the rule's wrench (hold ``yes``: the peg stays)."""
    walls = opposite_walls(contacts)
    if walls is None or any(z >= 0 for z in bottom_vertex_heights(spec, x).values()):
        return None
    from contacts.spatial.contact_frames import contact_frames

    sc = spec.scale
    frames = contact_frames(_pose(contacts, x, spec))
    normals = tuple(fr.normals if fr.normals is not None else fr.normal for fr in frames)
    st = StaticsState(np.array([fr.point for fr in frames]) / sc, normals,
                      np.zeros((len(frames), 3)), spec.mu,
                      tuple(math.pi / 4 if fr.normals is not None else None for fr in frames))
    f, m = rule.wrench(world_rotation(x))
    res = lp_check(st, np.concatenate([f, m / sc]))
    if res.hold != "yes":
        return None
    return (f"wedged: two-point contact on opposite walls {walls[0]}/{walls[1]} below the "
            f"rim; the contacts can hold the step's wrench (hold LP: {res.hold})")


def _corner_contact(cfg) -> tuple[int, int] | None:
    """(contact index, x index of its peg-edge parameter) of the first side edge in a
    hole corner."""
    for i, _side, _j, k in param_index(cfg):
        c = cfg.contacts[i]
        if c.kind == "edge-corner" and _side == "peg" and c.peg.name.startswith("SE"):
            return i, k
    return None


def _out_of_element(cfg, y: np.ndarray, tol: float):
    for i, side, j, k in param_index(cfg):
        el = cfg.contacts[i].peg if side == "peg" else cfg.contacts[i].hole
        for b in (el.lower[j], el.upper[j]):
            if math.isfinite(b) and ((b == el.lower[j] and y[k] < b - tol) or
                                     (b == el.upper[j] and y[k] > b + tol)):
                return i, side, j, k, float(b)
    return None


class PivotGraph(GraphBuilder):
    """The configuration graph whose states move by the corner pivot (module docstring);
    ``params`` the strategy's (:data:`planner.spatial.corner.strategy.PARAMS`, m), ``C`` the
    damping metric the margins are computed with."""

    def __init__(self, spec: SpatialSpec, params: dict, C: np.ndarray):
        super().__init__(spec)
        self.params, self.C = params, C
        self.tol = 1e-9 * spec.l

    def add_node(self, contacts, x) -> None:
        if contacts:
            return super().add_node(contacts, x)
        self.graph.add_node(node_id(contacts), contacts=(), type="free", dof=6, corners=0,
                            witness=np.asarray(x, float).copy(), goal=True)

    def rule_at(self, x: np.ndarray) -> tuple[int, PoseRule]:
        return active_step(world_rotation(x), self.params)

    def annotate(self, t: Transition) -> Transition:
        """The transition with its target's step, margin and wedge verdict in ``extra``."""
        step, rule = self.rule_at(t.target_x)
        try:
            mg = state_margin(self.spec, t.target, t.target_x, rule, self.C)
            wedge = wedge_reason(self.spec, t.target, t.target_x, rule)
        except (ArithmeticError, MechanicsError, InputError, np.linalg.LinAlgError) as exc:
            mg, wedge = {"margin": -math.inf, "why": f"no mode ({exc})"}, None
        return dataclasses.replace(t, extra={**t.extra, "motion": "rule mode",
                                             "margin": mg["margin"], "margin_terms": mg,
                                             "step": STEP_NAMES[step], "wedge": wedge})

    def motion_events(self, contacts, x):
        if not contacts:
            return []
        cfg = model(contacts, self.spec)
        if _corner_contact(cfg) is None:
            return []  # no side edge in a corner: nothing pivots
        ts, seen = self._walk(contacts, cfg, np.asarray(x, float))
        along = [STEP_NAMES[i] for i in sorted(seen)]
        ts = [dataclasses.replace(t, extra={**t.extra, "steps_along": along}) for t in ts]
        if is_goal(contacts, self.spec, x):
            # in the hole on its side edges (the graph's goal definition, the thesis's
            # Case 4): from here the free push slides the peg down (left at the entry pose)
            ts.append(Transition(contacts, (), "in the hole",
                                 f"{node_id(contacts)} has every bottom vertex below the rim, "
                                 "the peg on its side edges: the free push takes it down",
                                 np.array(x, float), np.array(x, float), 0.0,
                                 extra={"steps_along": [STEP_NAMES[self.rule_at(x)[0]]]}))
        return [self.annotate(t) for t in ts]

    def _twist(self, contacts, x):
        """The damped mode of the active step's rule at pose ``x``: (world angular
        velocity, world velocity of the peg-frame origin in metres, mode)."""
        sc = self.spec.scale
        R = world_rotation(x)
        f, m = self.rule_at(x)[1].wrench(R)
        mode = pose_mode(_pose(contacts, x, self.spec), np.concatenate([f, m / sc]), self.C, sc)
        return R @ mode.twist[3:], R @ mode.twist[:3] * sc, mode

    def _moved(self, cfg, x, w, v, d):
        """Pose ``x`` moved by the twist ``(w, v)`` for ``d`` and put back on the
        configuration's contact equations (nearest solution)."""
        R = world_rotation(x)
        p = -R @ x[3:6]  # the peg-frame origin in the hole frame (R0 = -C p)
        nw = float(np.linalg.norm(w))
        Rn = axis_rotation(w, nw * d) @ R if nw * d > 1e-15 else R
        g = np.array(x, float)
        g[:3] = thesis_angles(Rn)
        g[3:6] = -Rn.T @ (p + v * d)
        return project(cfg, g)

    def _cause(self, cfg, y):
        """Why pose ``y`` is not in the configuration: ('bound', i, side, j, k, b),
        ('contact',) for a penetration / line contact, or None (valid)."""
        if y is None:
            return ("lost",)
        b = _out_of_element(cfg, y, self.tol)
        if b is not None:
            return ("bound",) + b
        return ("contact",) if valid_pose(cfg, y) else None

    def _walk(self, contacts, cfg, x) -> list[Transition]:
        """Follow the rule's damped mode from ``x`` in steps that turn the peg (or move
        its bottom) by ``TURN_STEP`` to the first event (module docstring)."""
        ell = math.sqrt(self.C[3, 3]) * self.spec.scale  # damping length, m
        prev, move = x, 0.0
        seen: set[int] = set()
        below = False
        for _ in range(MAX_STEPS):
            step, _rule = self.rule_at(prev)
            seen.add(step)
            below = all(z < 0 for z in bottom_vertex_heights(self.spec, prev).values())
            if step == 2 and below:  # the free push's tilt, in the hole: upright
                break
            try:
                w, v, mode = self._twist(contacts, prev)
            except (ArithmeticError, MechanicsError, InputError, np.linalg.LinAlgError):
                return [], seen  # no mode here: the motion is not followed
            broken = [i for i, c in enumerate(mode.contacts) if c.state == "break"]
            if broken:
                return self._broken(contacts, cfg, prev, move, broken), seen
            speed = max(float(np.linalg.norm(w)) * ell, float(np.linalg.norm(v)))
            if speed < 1e-12:
                return [], seen  # held: the contacts hold the rule's wrench (no motion)
            d = TURN_STEP * ell / speed
            y = self._moved(cfg, prev, w, v, d)
            cause = self._cause(cfg, y)
            if cause is None:
                move += move_distance(cfg, prev, y)
                prev = y
                continue
            lo, hi = 0.0, d
            for _ in range(BISECT):
                mid = 0.5 * (lo + hi)
                ym = self._moved(cfg, prev, w, v, mid)
                cm = self._cause(cfg, ym)
                if cm is None:
                    lo, xe = mid, ym
                else:
                    hi, cause = mid, cm
            xe = self._moved(cfg, prev, w, v, lo) if lo > 0 else prev
            move += move_distance(cfg, prev, xe)
            return self._event(contacts, cfg, x, xe, move, cause), seen
        else:
            return [], seen
        if below:
            return [Transition(contacts, (), "released upright",
                               "the peg is upright with every bottom vertex below the rim: "
                               f"{node_id(contacts)} releases, the peg is free in the hole "
                               f"(moves {self.spec.to_display(move):.4g} {self.spec.units})",
                               prev.copy(), prev.copy(), move)], seen
        return [], seen

    def _broken(self, contacts, cfg, xe, move, broken) -> list[Transition]:
        """The rule's mode lifts contacts off: the state goes on without them."""
        rest = tuple(c for i, c in enumerate(contacts) if i not in broken)
        gone = ", ".join(f"{contacts[i][0]}/{contacts[i][1]}" for i in broken)
        if not rest:
            return []
        y = self._released(canonical(rest), cfg, xe, None)
        return [] if y is None else [Transition(contacts, canonical(rest), "contact broken",
                                                f"the rule's mode lifts {gone} off", xe, y, move)]

    def _event(self, contacts, cfg, x, xe, move, cause) -> list[Transition]:
        if cause[0] == "bound":
            _, i, side, j, k, b = cause
            if side == "peg" and E.element(cfg.contacts[i].peg.name).kind == "SE":
                return []  # a side edge slid down to its vertex: a withdrawal
            xb = project(cfg, xe, {k: b})
            if xb is None or valid_pose(cfg, xb):
                xb = xe
            return self._event_transitions(contacts, cfg, x, i, side, j, k, b, xb, move, ())
        if cause[0] != "contact":
            return []
        used_p, used_h = {p for p, _ in contacts}, {h for _, h in contacts}
        pairs = []
        for pe in E.elements(part="peg"):
            for he in E.elements(part="hole"):
                if pe.name in used_p or he.name in used_h:
                    continue
                if (pe.kind in ("SE", "BE") and he.kind == "TE") or (pe.kind == "V" and he.kind == "S"):
                    tgt = canonical(contacts + ((pe.name, he.name),))
                    if self.allowed(tgt):
                        pairs.append((element_gap(self.spec, xe, (pe.name, he.name)), (pe.name, he.name)))
        pairs.sort()
        out = []
        near = 1e-6 * self.spec.clearance
        for gap, pair in pairs:
            if gap > max(near, 2 * pairs[0][0]):
                break
            for t in self._made_transition(contacts, cfg, xe, pair):
                out.append(dataclasses.replace(
                    t, move=move + t.move, event=f"pivoting: {pair[0]} meets {pair[1]} (moves "
                    f"{self.spec.to_display(move + t.move):.4g} {self.spec.units})"))
        return out


def free_goal(contacts, spec, x) -> bool:
    """The corner search's goal: the peg free in the hole."""
    return not contacts


def search_corner_path(spec: SpatialSpec, start: CornerStart, params: dict, C: np.ndarray,
                       k: int = 2, weights: dict | None = None,
                       max_expansions: int = 40) -> tuple[PivotGraph, SearchResult, tuple]:
    """k best pivot paths from the corner start to the free peg (module docstring).
    Returns the graph, the search result and the start state ``(contacts, x)``."""
    _, R, t = start.pose(spec)
    x0 = config_pose(spec, start.corner, R, t).x
    contacts = canonical(((CORNERS[start.corner][2], start.corner),))
    g = PivotGraph(spec, params, C)
    res = k_best_paths(g, contacts, x0, k, dict(weights or DEFAULT_WEIGHTS),
                       max_expansions=max_expansions, max_depth=12, max_breaks=REVISITS, goal=free_goal,
                       forbid=lambda t: t.extra.get("wedge"), revisits=REVISITS)
    return g, res, (contacts, x0)




__all__ = ["PivotGraph", "search_corner_path", "state_margin", "wedge_reason", "active_step",
           "opposite_walls", "free_goal", "FREE", "TURN_STEP"]
