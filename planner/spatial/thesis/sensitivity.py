"""Sensitivity factors of 3-D states and trajectories (thesis §3.6.1, eqs 3.82-3.84).

Reading of eq. 3.84
-------------------
A state's solution region, for each moment ``i = x, y, z``, is the set of
``(alpha, beta, M_i/F)`` with ``(alpha, beta)`` in the state's two-dimensional
region (no contact breaks, and the force rows of states with fewer than three
contacts slide: the thesis's "bounding surfaces that vary in two or less
dimensions", ``alpha_bound``) and ``M_i/F`` on the sliding side of its
surface(s) (an interval ``[lower_i, upper_i]``, one side capped at ``+-cap``
when only one surface bounds it, exactly as :mod:`planner.spatial.thesis.strategy`
builds it).  Eq. 3.84 integrates, over the ``(alpha, beta)`` points that lie
in *both* state ``A``'s and the perturbed state ``A+eps``'s 2-D regions
(``alpha_bound = [∩ alpha^A] ∩ [∩ alpha^{A+eps}]``), the length
``|M_i^A/F - M_i^{A+eps}/F|`` by which the bounding surface moved, sums the
three moments and divides by the perturbation::

    S_A = (1/eps) * sum_i  ∫∫_{alpha_bound}  |I_i^A(a, b) Δ I_i^{A+eps}(a, b)|  da db

where ``|I Δ J|`` is the length of the symmetric difference of the two
``M_i/F`` intervals at ``(a, b)``.  For the thesis's three-contact states each
interval has one surface and one capped side shared by both states, so
``|I Δ J| = |G_i^A - G_i^{A+eps}|``: eq. 3.84 literally, independent of the
cap.  The absolute value is taken point by point (3.84), not of the volume
difference as a whole (3.83): a surface that tilts without changing the
enclosed volume is still sensitive.  Area that enters or leaves the 2-D region
is outside ``alpha_bound`` and is not counted by 3.84; it is reported
separately as ``area_change`` (rad^2 per unit parameter).

Integration: the strategy's ``(alpha, beta)`` grid over ``[-pi/2, pi/2]^2``
with trapezoid weights, vectorised.  Units: ``M_i/F`` in the spec's length
unit, angles in rad, so the "volume" is length * rad^2 (the thesis counts it as
length^3) and ``S`` per unit length of position is rad^2 (thesis: length^2).

Parameters perturbed
--------------------
* position: ``eps`` = the spec's ``uncertainty``; each of the state's
  ``DOF`` independent position parameters (the ones its velocity is given in:
  the thesis's ``a', b, c'`` for Case 1) is moved by ``+eps`` and by ``-eps``
  with the others held and the dependent unknowns re-solved from the contact
  equations (an angle, if one is independent, moves by ``eps / L``).  The
  rates (unit velocity) are held (§3.6.1: the sensitivity is "solely a function
  of the position states").  ``S_param = (S(+eps) + S(-eps)) / 2``; the
  state's position factor is the Euclidean norm over its parameters (the
  gradient magnitude ``|dV/dP|`` of 3.82).
* mu: ``D_MU`` (0.05), central (``mu +- D_MU``), pose and rates held.
* clearance: ``CLEARANCE_FRACTION`` (0.2) of the spec's smaller clearance
  ``min(l' - l, w' - w)``; the hole grows by that in both length and width
  (``l' + d``, ``w' + d``), the independent parameters are held and the pose
  re-solved for the larger hole; central.

States whose region needs a moment cross-section (more than three force
unknowns) or whose statics are undefined get ``None`` with a note.  The
trajectory's factor is the mean over the states that have one (3.84: "the
average sensitivity factors").
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from contacts.errors import InputError, MechanicsError
from contacts.spatial.statics import statics_state
from contacts.spec import SpatialSpec
from planner.spatial.graph import model, project
from planner.spatial.graph.states import State, make_pose
from planner.spatial.thesis.strategy import StateRegion, region_arrays

D_MU = 0.05
CLEARANCE_FRACTION = 0.2
ANGLES = ("tx", "ty", "tz")
PARAMETERS = ("position", "mu", "clearance")


@dataclass
class StateSensitivity:
    """S_A of one state per parameter (None when not computable), with notes."""

    position: float | None
    by_parameter: dict[str, float] = field(default_factory=dict)
    mu: float | None = None
    clearance: float | None = None
    area_change: dict[str, float] = field(default_factory=dict)
    note: str = ""

    def value(self, name: str) -> float | None:
        return getattr(self, name)


def trapezoid_weights(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Quadrature weights (rad^2) of the (alpha, beta) grid (``indexing="ij"``)."""
    def w1(x):
        h = np.diff(x)
        w = np.zeros(len(x))
        w[:-1] += h / 2
        w[1:] += h / 2
        return w

    return np.outer(w1(A[:, 0]), w1(B[0, :]))


def interval_symdiff(lo1, hi1, lo2, hi2) -> np.ndarray:
    """Length of the symmetric difference of intervals ``[lo1, hi1]`` and ``[lo2, hi2]``
    (an interval with ``lo > hi`` is empty), element-wise."""
    w1 = np.clip(hi1 - lo1, 0, None)
    w2 = np.clip(hi2 - lo2, 0, None)
    ov = np.clip(np.minimum(hi1, hi2) - np.maximum(lo1, lo2), 0, None)
    ov = np.minimum(ov, np.minimum(w1, w2))
    return w1 + w2 - 2 * ov


def volume_change(ra: tuple, rb: tuple, W: np.ndarray) -> tuple[float, float]:
    """Eq. 3.84's integral (before dividing by eps) between two regions
    ``(mask, lower, upper)`` on one grid, and the 2-D area of the masks'
    symmetric difference (rad^2)."""
    ma, la, ua = ra
    mb, lb, ub = rb
    common = ma & mb
    d = interval_symdiff(la, ua, lb, ub).sum(axis=0)
    return float(np.sum(W * common * d)), float(np.sum(W * (ma ^ mb)))


def _arrays(statics, A, B, cap):
    mask, lo, hi = region_arrays(statics, A, B, cap)
    return mask, lo, hi


def perturbed_pose(state: State, name: str, delta: float, spec=None):
    """The state's pose with independent ``name`` moved by ``delta`` (metres, or rad for
    an angle) and, if ``spec`` is given, solved for that spec's geometry; ``None`` if the
    contact equations have no nearby solution."""
    cfg = state.pose.config if spec is None else model(state.contacts, spec)
    names = cfg.unknowns
    x = state.pose.x
    fixed = {names.index(n): float(x[names.index(n)]) for n in state.independent}
    if name:
        fixed[names.index(name)] += delta
    y = project(cfg, x, fixed)
    if y is None:
        return None
    return make_pose(cfg, y, state.independent)


def _statics(pose, state: State, phi: dict):
    return statics_state(pose, state.rates, phi)


def _central(make: Callable, step_disp: float, base: tuple, A: np.ndarray, B: np.ndarray, cap: float,
             W: np.ndarray) -> tuple[float | None, float | None, str]:
    """Eq. 3.84's central difference over +-d per unit parameter: (S, area change, why none)."""
    vals, areas, why = [], [], ""
    for sgn in (1.0, -1.0):
        try:
            st = make(sgn)
            if st is None:
                why = "no pose at the perturbed parameter"
                continue
            r = _arrays(st, A, B, cap)
        except (MechanicsError, InputError) as exc:
            why = str(exc)
            continue
        v, a = volume_change(base, r, W)
        vals.append(v / step_disp)
        areas.append(a / step_disp)
    if not vals:
        return None, None, why
    return float(np.mean(vals)), float(np.mean(areas)), ""


def _position_factors(out: StateSensitivity, state: State, spec: SpatialSpec, eps: float, phi: dict,
                      central: Callable) -> list[str]:
    """Set each independent position parameter's factor and their norm in ``out``; notes of none."""
    notes = []
    eps_disp = spec.to_display(eps)
    for n in state.independent:
        delta = eps / spec.L if n in ANGLES else eps

        def make(sgn, n=n, delta=delta):
            pose = perturbed_pose(state, n, sgn * delta)
            return None if pose is None else _statics(pose, state, phi)

        s, a, why = central(make, eps_disp)
        if s is None:
            notes.append(f"position {n}: {why}")
            continue
        out.by_parameter[n] = s
        out.area_change[n] = a
    if out.by_parameter and len(out.by_parameter) == len(state.independent):
        out.position = float(math.sqrt(sum(v * v for v in out.by_parameter.values())))
    return notes


def _clearance_factor(out: StateSensitivity, state: State, spec: SpatialSpec, d_clearance: float, phi: dict,
                      central: Callable) -> list[str]:
    """Set the clearance factor in ``out`` (hole length and width by +-d); its note if none."""
    def make_c(sgn):
        sp = spec.replace(lp=spec.lp + sgn * d_clearance, wp=spec.wp + sgn * d_clearance)
        pose = perturbed_pose(state, "", 0.0, sp)
        return None if pose is None else _statics(pose, state, phi)

    s, a, why = central(make_c, spec.to_display(d_clearance))
    out.clearance = s
    if s is None:
        return [f"clearance: {why}"]
    out.area_change["clearance"] = a
    return []


def state_sensitivity(state: State, region: StateRegion, spec, A, B, cap: float,
                      eps: float | None = None, d_mu: float = D_MU,
                      d_clearance: float | None = None, W: np.ndarray | None = None
                      ) -> StateSensitivity:
    """Sensitivity factors of one state (see the module docstring)."""
    eps = spec.uncertainty if eps is None else eps
    if d_clearance is None:
        d_clearance = CLEARANCE_FRACTION * spec.clearance
    W = trapezoid_weights(A, B) if W is None else W
    out = StateSensitivity(None)
    if region.statics is None:
        out.note = f"statics undefined ({region.note})" if region.note else "statics undefined"
        return out
    if region.sectioned:
        out.note = "more than three force unknowns: the region needs a moment cross-section"
        return out
    base = (region.mask, region.lower, region.upper)
    phi = dict(region.phi)

    def central(make, step_disp: float) -> tuple[float | None, float | None, str]:
        return _central(make, step_disp, base, A, B, cap, W)

    notes = []
    if eps > 0:
        notes += _position_factors(out, state, spec, eps, phi, central)
    else:
        notes.append("position: the spec's uncertainty is 0")

    def make_mu(sgn):
        return replace(region.statics, mu=region.statics.mu + sgn * d_mu)

    s, a, why = central(make_mu, d_mu)
    out.mu = s
    if s is None:
        notes.append(f"mu: {why}")
    else:
        out.area_change["mu"] = a
    if d_clearance > 0:
        notes += _clearance_factor(out, state, spec, d_clearance, phi, central)
    out.note = "; ".join(notes)
    return out


def path_sensitivity(states, regions, spec, A, B, cap: float, cache: dict | None = None, **kw
                     ) -> tuple[list[StateSensitivity], dict[str, float | None]]:
    """Per-state factors and the trajectory's mean per parameter (over the states that
    have one; None if none has).  ``cache`` (optional, keyed by
    :func:`planner.spatial.graph.states.state_key` and phi) shares factors between paths."""
    from planner.spatial.graph.states import state_key

    W = trapezoid_weights(A, B)
    per = []
    for s, r in zip(states, regions, strict=True):
        key = (state_key(s), tuple(sorted(r.phi.items())))
        if cache is not None and key in cache:
            per.append(cache[key])
            continue
        v = state_sensitivity(s, r, spec, A, B, cap, W=W, **kw)
        if cache is not None:
            cache[key] = v
        per.append(v)
    return per, mean_sensitivity(per)


def mean_sensitivity(per: list[StateSensitivity]) -> dict[str, float | None]:
    out = {}
    for name in PARAMETERS:
        vals = [p.value(name) for p in per if p.value(name) is not None]
        out[name] = float(np.mean(vals)) if vals else None
    return out


def rank_key(path_score: float, mean_sensitivity: float | None, digits: int = 9
             ) -> tuple[float, float]:
    """Sort key for candidate paths: the heuristic score first (lower is better); paths
    whose scores agree to ``digits`` significant digits are ordered by their mean
    position sensitivity factor (lower = more robust, §3.6.1); a path without one goes
    last among its equals.  A total order, usable with ``sorted``."""
    bucket = float(f"{path_score:.{digits}g}") if math.isfinite(path_score) else path_score
    return (bucket, math.inf if mean_sensitivity is None else float(mean_sensitivity))


__all__ = ["StateSensitivity", "state_sensitivity", "path_sensitivity", "mean_sensitivity",
           "rank_key", "trapezoid_weights", "interval_symdiff", "volume_change",
           "perturbed_pose", "D_MU", "CLEARANCE_FRACTION"]
