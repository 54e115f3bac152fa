"""Path segments of the exact planar formulation: the motions a peg really makes.

A *segment* is one motion in one configuration (see :mod:`planner.planar.exact.steps`
for the list); its admissible wrench set is computed on the (α, M/F) grid
with the exact model (:mod:`contacts.planar.exact`).  :data:`MOTION_EDGES` is
the motion graph the search walks, with the sensed event between segments.
Frames, units and signs as in :mod:`contacts.planar` (metres, radians).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from contacts.planar.exact import (
    Admittance,
    Motion,
    contact_term,
    flat_state,
    solve_modes,
    state_from_planar,
    state_margin,
)
from contacts.planar.model import corner_crossing_tilt, planar_state
from contacts.planar.motion import integrate_turn
from contacts.spec import PlanarSpec
from planner.planar.thesis.strategy import goal_tilt

if TYPE_CHECKING:  # steps.py imports this module
    from planner.planar.exact.steps import ExactOptions

PUSH_TILT_FRACTION = 0.5
# The push funnel's inner band, as a fraction of the tilts it is certified from: inside it
# the peg need only go deeper, above it its tilt must fall (push_inner_tilt).
PUSH_INNER_FRACTION = 0.5
# The push must take the peg deeper at least this fraction of the free speed F/c at every
# state: a push that only creeps (pressed flat on the wall, its friction nearly balancing
# the downward force) is certified in the limit but times out in simulation.
PUSH_MIN_SPEED = 0.05
# Fraction of the boundary's closing rate the tilt must fall at; 0 keeps only "the tilt
# falls" (measured: at 1 no wrench certifies the push on planar-thesis, see docs/planar.md).
PUSH_SLOPE_FACTOR = 0.0

# ----------------------------------------------------------------------------- segments
@dataclass
class SegmentEval:
    name: str
    configuration: str
    motion: str
    description: str
    margin: np.ndarray  # (N,) on the wrench rows evaluated
    states: list[str]
    extra: dict = field(default_factory=dict)

    @property
    def certifiable(self) -> bool:
        return bool(np.any(self.margin > 0))


# The branch for starts the ε box puts off configuration 3 (the low corner on the top surface,
# or the peg left of 3 on CL): the tilt may drift by this fraction of the start's tilt
# uncertainty in each of its motions (slide, drop, bottom slide), so the peg lands in 3 at
# most BRANCH_DRIFT·εθ times the plan's number of branch motions (ExactOptions.branch) above
# the box.
BRANCH_DRIFT = 0.25
# The slide ends when the low corner is this fraction of the drop (D sin θ, the contact
# height at which FB meets CL) below the rim: a clear, sensed sign that it has passed CR.
DROP_SWITCH_FRACTION = 0.05


def slide_top(opts) -> float:
    """The highest tilt the 3 slide starts from: the start box's top, raised by the branch's
    drift when the plan has a branch for starts in configuration 1."""
    return opts.initial_tilt + opts.eps_tilt * (1.0 + opts.branch * BRANCH_DRIFT)


def branch_tilts(spec, opts, n: int = 5) -> np.ndarray:
    """Tilts of the branch's states: the start box widened by the drift, above θc."""
    tc = corner_crossing_tilt(spec)
    lo = max(opts.initial_tilt - opts.eps_tilt * (1 + opts.branch * BRANCH_DRIFT), 1.05 * tc)
    return np.linspace(lo, slide_top(opts), n)


def drop_switch_depth(spec, opts) -> float:
    """Depth of the low corner below the rim (m) at which the slide switches to the drop."""
    return DROP_SWITCH_FRACTION * spec.D * math.sin(float(branch_tilts(spec, opts)[0]))


@lru_cache(maxsize=64)  # the same states for every wrench batch of one plan
def branch_slide_states(spec, opts, n_tilt: int = 5, n_x: int = 3):
    """1 (VR on TR) at x′ from just right of CR to 2ε right of it (a start lifted onto the
    top surface is at most ε right of the planned one) and tilts of the start box."""
    out = []
    for t in np.linspace(opts.initial_tilt - opts.eps_tilt, opts.initial_tilt + opts.eps_tilt, n_tilt):
        for x in np.linspace(spec.D * (1 + 1e-4), spec.D + 2 * spec.uncertainty, n_x):
            out.append(state_from_planar(planar_state("1", float(t), spec, float(x)), spec))
    return out


@lru_cache(maxsize=64)  # the same states for every wrench batch of one plan
def branch_drop_states(spec, opts, n_tilt: int = 5, n_l: int = 5):
    """2 (FR on CR) at the branch's tilts with the contact from near the corner VR up to where
    FB meets CL (l = D sin θ): the peg sliding down FR into configuration 3."""
    out = []
    for t in branch_tilts(spec, opts, n_tilt):
        top = spec.D * math.sin(float(t))
        for l in np.linspace(0.02 * top, 0.98 * top, n_l):
            out.append(state_from_planar(planar_state("2", float(t), spec, float(l)), spec))
    return out


def bottom_offset(spec, opts) -> float:
    """How far (m, along the bottom face) past configuration 3 a peg on CL is certified from:
    2ε (a start of the box is at most ε left of the planned one, as on the top surface), or
    the slide's run-on past its switch when that is longer (``opts.overtravel``)."""
    return max(2 * spec.uncertainty, opts.overtravel)


@lru_cache(maxsize=64)  # the same states for every wrench batch of one plan
def branch_bottom_states(spec, opts, n_tilt: int = 5, n_s: int = 4):
    """4 (CL on FB) at the branch's tilts, the contact from just past where it is in
    configuration 3 (s = d − D cos θ from VL) to :func:`bottom_offset` beyond it: the peg left
    of 3, its right face off CR."""
    out = []
    for t in branch_tilts(spec, opts, n_tilt):
        s3 = spec.d - spec.D * math.cos(float(t))
        hi = min(s3 + bottom_offset(spec, opts), 0.98 * spec.d)
        for x in np.linspace(s3 + 0.02 * (hi - s3), hi, n_s):
            out.append(state_from_planar(planar_state("4", float(t), spec, float(x)), spec))
    return out


@lru_cache(maxsize=64)  # the same states for every wrench batch of one plan
def branch_two_point_states(spec, opts, n_tilt: int = 5):
    """3 at the branch's tilts: where the bottom slide ends, and where it runs for a sensing
    or two when the drop has already brought the peg into 3 (its switch is sensed contact)."""
    return [state_from_planar(planar_state("3", float(t), spec), spec)
            for t in branch_tilts(spec, opts, n_tilt)]


def branch_states(name: str, spec, opts, n1: int | None = None, n2: int | None = None) -> list:
    """A branch segment's states (n1 tilts × n2 positions; by default the planner's)."""
    fn = {"1 slide": branch_slide_states, "2 drop": branch_drop_states}.get(name, branch_bottom_states)
    return fn(spec, opts) if n1 is None else fn(spec, opts, n1, n2)


def contacts_kept(states, spec, adm, W, cm) -> np.ndarray:
    """Per wrench row, the least over ``states`` of the smallest normal force less ``cm`` in
    the damped Coulomb mode that keeps every contact (−1 where none does)."""
    C = adm.matrix()
    return np.minimum.reduce([contact_term(solve_modes(st, spec.mu, C, W), cm) for st in states])


def branch_motion(name: str, spec, opts) -> Motion:
    """The motion a branch segment is certified with: the slide toward the hole over at most
    2ε, the drop down FR over D sin θ, or the bottom face's slide right over CL back into 3
    over :func:`bottom_offset`, each drifting in tilt by at most BRANCH_DRIFT·εθ."""
    if name == "1 slide":
        return Motion("slide-toward-hole", toward=-1.0,
                      tilt_per_length=BRANCH_DRIFT * opts.eps_tilt / (2 * spec.uncertainty))
    if name == "4 slide":
        return Motion("slide-along-bottom", toward=1.0,
                      tilt_per_length=BRANCH_DRIFT * opts.eps_tilt / bottom_offset(spec, opts))
    top = spec.D * math.sin(slide_top(opts))
    return Motion("slide-down-face", tilt_per_length=BRANCH_DRIFT * opts.eps_tilt / top)


@lru_cache(maxsize=64)  # the same states for every wrench batch of one plan
def _states_3(spec, opts):
    tc = corner_crossing_tilt(spec)
    top = slide_top(opts)
    return [state_from_planar(planar_state("3", t, spec), spec) for t in np.linspace(top, tc, 24)]


@lru_cache(maxsize=64)  # the same states for every wrench batch of one plan
def _states_5(spec, opts):
    tc = corner_crossing_tilt(spec)
    tg = goal_tilt(spec, opts.goal_depth)
    return [state_from_planar(planar_state("5", t, spec), spec)
            for t in np.linspace(tc * (1 - 1e-6), tg, 24)]


# The push's states are in configuration 2 (leaning right) or 6' (leaning left): not one
# id, so written as a choice; "/" is the contact separator of every id (contacts.ids).
PUSH_CONFIGURATIONS = "2 or 6'"


@lru_cache(maxsize=64)  # the same states for every wrench batch of one plan
def push_states(spec, opts, depth_from, n_depth: int = 4, n_tilt: int = 3):
    """2 (leaning right) and 6' (leaning left) at depths from ``depth_from`` to the goal and
    tilts from near zero up to PUSH_TILT_FRACTION of the tilt at which the peg would touch
    both walls at that depth (configuration 5 / 5'): the push must bring back any tilt the
    turn may overshoot to, short of a two-point contact."""
    out = []
    for h in np.linspace(depth_from, opts.goal_depth, n_depth):
        t5 = goal_tilt(spec, h)
        # |dθ5/dh| = sin²θ / (D − d cos θ) at θ = θ5(h) (from eqs 2.5-2.6); the bound
        # PUSH_TILT_FRACTION·θ5(h) closes in at that fraction of it.
        slope = PUSH_TILT_FRACTION * math.sin(t5) ** 2 / (spec.D - spec.d * math.cos(t5))
        mot = Motion("push", tilt_per_depth=PUSH_SLOPE_FACTOR * slope, min_speed=PUSH_MIN_SPEED)
        top = max(opts.switch_tilt, PUSH_TILT_FRACTION * t5)
        inner = push_inner_tilt(top)
        free = Motion("push", tilt_must_fall=False, min_speed=PUSH_MIN_SPEED)
        tilts = [(opts.switch_tilt / 8, free), (0.5 * inner, free)] + [
            (float(x), mot) for x in np.linspace(inner, top, n_tilt)]
        for t, m in tilts:
            out.append((state_from_planar(planar_state("2", t, spec, h), spec), m))
            out.append((state_from_planar(planar_state("6'", t, spec, h), spec), m))
        # upright, its face flat on the right wall (where the feedback brings it): it must slide
        # down, not stall on the wall's friction
        out.append((flat_state(spec, "R", h), replace(free, contacts_may_break=True)))
    return out


def push_inner_tilt(top: float) -> float:
    """The push funnel's inner band (rad) below the tilts ``top`` it is certified from: inside
    it the peg need only go deeper (contacts kept, not held), from it up to ``top`` its tilt
    must fall, so that a peg entering below ``top`` stays below it and ends in the band.  A
    constant push would have to turn both leans back at every tilt, down to upright, which
    leaves a band of M/F so narrow that it moves out from under itself when μ or the damping
    length changes (docs/planar.md)."""
    return PUSH_INNER_FRACTION * top


def _grid_margin(states, motion, spec, adm, W, cm, gain: float = 0.0, jitter: float = 0.0):
    """Smallest margin over states; ``states`` items are states or (state, motion) pairs.

    ``gain`` (m/rad): tilt feedback, each state gets its own wrench, M/F m − gain·θ (θ its
    signed CCW tilt: the moment turns the peg back toward upright); ``jitter`` (rad): the
    sensed tilt's magnitude the feedback reads may be off by up to ± this (3 σ of the noise)."""
    tot = np.full(len(W), np.inf)
    for item in states:
        st, mot = item if isinstance(item, tuple) else (item, motion)
        if gain == 0.0:
            tot = np.minimum(tot, state_margin(st, mot, spec, adm, W, cm))
            continue
        for off in ((0.0,) if jitter == 0.0 else (-jitter, jitter)):
            # the sensed tilt off by ``off``, its sign kept (within the noise of upright the
            # feedback is taken to read zero, not the other side: a limitation, docs/planar.md)
            sensed = math.copysign(max(abs(st.signed_tilt) + off, 0.0), st.signed_tilt)
            Ws = W.copy()
            Ws[:, 2] -= gain * sensed
            tot = np.minimum(tot, state_margin(st, mot, spec, adm, Ws, cm))
    return tot


def evaluate_segment(name: str, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                     W: np.ndarray, prefilter: np.ndarray | None = None) -> SegmentEval:
    """Margins of one segment at the wrench rows W (N, 3); rows where ``prefilter`` is False
    are not evaluated (margin −1).

    The margin is the least over the robots of ``opts.conditions`` (μ × factor, damping
    length × factor: the mechanics corners of the declared envelope, nominal first); the
    other fields (the turn's end heights) are the nominal robot's."""
    out = None
    for mu_f, ell_f in opts.conditions:
        sp = spec if mu_f == 1.0 else replace(spec, mu=spec.mu * mu_f)
        ad = adm if ell_f == 1.0 else Admittance(adm.length * ell_f, adm.centre)
        if out is None:
            out = _evaluate_one(name, sp, opts, ad, W, prefilter)
            continue
        # only the rows every robot so far admits (the others keep their negative margin)
        alive = out.margin > 0
        if not alive.any():
            break
        ev = _evaluate_one(name, sp, opts, ad, W, alive)
        out.margin = np.where(alive, np.minimum(out.margin, ev.margin), out.margin)
    return out


def _evaluate_branch_one(name: str, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                         W: np.ndarray, sel: np.ndarray) -> SegmentEval:
    """A branch segment of :func:`_evaluate_one` (rows ``sel`` evaluated, the rest −1)."""
    cm = opts.contact_margin
    margin = np.full(len(W), -1.0)
    sts = branch_states(name, spec, opts)
    if name == "4 slide":
        margin[sel] = np.minimum(
            _grid_margin(sts, branch_motion(name, spec, opts), spec, adm, W[sel], cm),
            contacts_kept(branch_two_point_states(spec, opts), spec, adm, W[sel], cm))
        return SegmentEval(name, "4", "slide-along-bottom", "branch for a peg left of "
                           "configuration 3 (CL on FB, FR off CR): the bottom face slides right "
                           "over CL back into 3, the tilt changing by at most "
                           f"{BRANCH_DRIFT * opts.eps_tilt:.3g} rad; in 3 both contacts kept",
                           margin, [s.name for s in sts])
    mot = branch_motion(name, spec, opts)
    margin[sel] = _grid_margin(sts, mot, spec, adm, W[sel], cm)
    what = ("branch for starts on the top surface: VR slides left on TR toward the hole, the "
            "tilt changing by at most {:.3g} rad over 2ε" if name == "1 slide" else
            "branch: past CR the peg slides down FR over CR into configuration 3 (FB meets "
            "CL), the tilt changing by at most {:.3g} rad")
    return SegmentEval(name, "1" if name == "1 slide" else "2", mot.kind,
                       what.format(BRANCH_DRIFT * opts.eps_tilt), margin, [s.name for s in sts])


def _evaluate_one(name: str, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                  W: np.ndarray, prefilter: np.ndarray | None = None) -> SegmentEval:
    """:func:`evaluate_segment` on one robot."""
    tc = corner_crossing_tilt(spec)
    cm = opts.contact_margin
    sel = np.arange(len(W)) if prefilter is None else np.where(prefilter)[0]
    margin = np.full(len(W), -1.0)
    extra: dict = {}
    if name == "3 slide":
        sts = _states_3(spec, opts)
        margin[sel] = _grid_margin(sts, Motion("tilt-down"), spec, adm, W[sel], cm)
        return SegmentEval(name, "3", "tilt-down", "both contacts slide, the tilt falls from the top "
                           f"of the start box ({slide_top(opts):.6g} rad) to θc",
                           margin, [s.name for s in sts])
    if name in BRANCH:
        return _evaluate_branch_one(name, spec, opts, adm, W, sel)
    if name == "5 slide":
        sts = _states_5(spec, opts)
        margin[sel] = _grid_margin(sts, Motion("tilt-down"), spec, adm, W[sel], cm)
        return SegmentEval(name, "5", "tilt-down", "VL slides down the wall, FR over CR, the tilt "
                           "falls from θc to the goal tilt", margin, [s.name for s in sts])
    if name == "2 turn":
        lc = spec.D * math.sin(tc)
        r = integrate_turn(W[sel], spec, adm, [(tc, lc)], opts.switch_tilt, opts.min_push_depth, cm, 60)
        margin[sel] = r.margin
        end = np.zeros(len(W))
        end[sel] = r.end_depth
        end_l = np.zeros(len(W))
        end_l[sel] = r.end_l
        why = np.full(len(W), "not evaluated", dtype=object)
        why[sel] = r.why
        extra = {"end_depth": end, "end_l": end_l, "why": why}
        return SegmentEval(name, "2", "turn-upright", "one contact FR/CR: the peg turns upright about "
                           f"the rim corner CR from θc to the switch tilt {opts.switch_tilt:.6g} rad "
                           "(model trajectory)", margin,
                           [f"2 trajectory from θc, {r.samples} samples"], extra)
    if name == "upright push":
        sts = push_states(spec, opts, opts.min_push_depth)
        margin[sel] = _grid_margin(sts, Motion("push"), spec, adm, W[sel], cm,
                                   opts.push_gain, opts.gain_jitter)
        return SegmentEval(name, PUSH_CONFIGURATIONS, "push", "nearly upright against the right "
                           "wall (2 leaning right, 6' leaning left, tilt up to the switch "
                           "tilt): deeper, and back toward upright, from the depth the turn "
                           "ends at to the goal",
                           margin, [s[0].name for s in sts])
    raise ValueError(name)


# The motion graph: which segment may follow which, with the sensed event between them.
MOTION_EDGES = {
    "start": [("3 slide", None)],
    "3 slide": [("5 slide", "corner crossing: VL passes CL at θc"),
                ("2 turn", "corner crossing: VL passes CL at θc, FB leaves CL")],
    "5 slide": [("goal", "depth reached")],
    "2 turn": [("upright push", "tilt falls below the switch tilt")],
    "upright push": [("goal", "depth reached")],
}
SENSED = {("2 turn", "upright push"): "tilt"}
# The branch for starts off configuration 3, run before the main path; each of its steps is
# skipped when its switch condition already holds at the start (a start in 3 skips all).
# The plan needs the first two (starts in 1); the bottom slide (starts in 4, and a slide
# that ran on past its switch) joins them when a wrench certifies it.
BRANCH = ("1 slide", "2 drop", "4 slide")
REQUIRED_BRANCH = ("1 slide", "2 drop")
BRANCH_SWITCH = {"1 slide": "low corner below the rim", "2 drop": "contact FB/CL made",
                 "4 slide": "contact FR/CR made (back in configuration 3)"}


def motion_paths() -> list[list[str]]:
    out: list[list[str]] = []

    def walk(node, path):
        for nxt, _ in MOTION_EDGES.get(node, []):
            if nxt == "goal":
                out.append(path)
            elif nxt not in path:
                walk(nxt, path + [nxt])

    walk("start", [])
    return out


