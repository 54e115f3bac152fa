"""Regions of 3-D states and single- or multi-step wrench strategies (thesis §3.5.3-3.5.4).

Frames and units: peg frame; the wrench is ``(alpha, beta, Mx/F, My/F, Mz/F)``
with the force ``F (sin a cos b, sin a sin b, -cos a)`` (3.73) through the
peg-frame origin, moments per unit force in the spec's length unit.

Thesis formulation (default, :func:`contacts.spatial.statics.thesis_regions`)
on an ``(alpha, beta)`` grid over ``[-pi/2, pi/2]^2``:

1. *breaking contact*: every contact force ``f_i >= 0`` at ``delta = 0`` --
   a mask in the ``(alpha, beta)`` plane; a sliding surface of a *force* row
   (states with fewer than three contacts) is an ``(alpha, beta)`` mask too;
2. *sliding*: every moment row ``j`` gives ``M_j/F`` below (``h > 0``) or
   above its surface ``G_j(alpha, beta)``.

Intersecting states: the ``(alpha, beta)`` masks are AND-ed first (Fig. 3.28),
then for each moment the lowest upper and highest lower surface bound an
interval at every grid point; the projection of "interval non-empty for all
three moments" onto the plane is Fig. 3.29.  The wrench of largest margin is
the grid point maximising ``min(angle margin * L, moment half-widths)`` with the
moments at the interval midpoints (moments are capped at ``+-mf_cap``).  An
edge-corner contact's normal angle ``phi`` is a cross-section (§3.5.2): per
state the planner searches ``phi`` in ``[0, pi/2]`` for the largest contact-keeping
area (grid ``{0, pi/8, ..., pi/2}``, then hill-climb to ``pi/32``; see
:func:`state_region`).  States with more than three force unknowns need
cross-sections in a moment too; they are checked at the chosen wrench only.

``formulation="lp"`` keeps the search but accepts a wrench only if the stricter
LP (b) (one common ``delta >= 0`` for all six equations) holds at every state.

Multi-step (§3.5.4): greedy maximal segments of consecutive states with a
common region; at a switch state the closing wrench must still keep every
contact there (primary), and may jam there (secondary).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt

from contacts.errors import InputError, MechanicsError
from contacts.spatial.statics import (
    StaticsState,
    lp_check,
    statics_state,
    thesis_point,
    thesis_regions,
    wrench_from,
)
from planner.spatial.graph.states import State

PHIS = tuple(k * math.pi / 8 for k in range(5))
PHI_REFINE = (math.pi / 16, math.pi / 32)  # hill-climb steps after the PHIS grid
MOMENTS = ("Mx", "My", "Mz")


@dataclass
class StateRegion:
    """One state's region on the grid."""

    state: State
    statics: StaticsState
    mask: np.ndarray  # (alpha, beta) grid: contacts kept (and force-row sliding)
    lower: np.ndarray  # 3 x grid: lower bound on Mx, My, Mz (-inf if none)
    upper: np.ndarray  # 3 x grid
    phi: dict
    sectioned: bool  # needs a moment cross-section: checked at the wrench only
    note: str = ""

    @property
    def area_fraction(self) -> float:
        return float(self.mask.mean())


def alpha_beta_grid(n: int) -> list[np.ndarray]:
    """The (alpha, beta) force-direction grid: ``n`` points per axis on [-pi/2, pi/2] (``ij``)."""
    a = np.linspace(-math.pi / 2, math.pi / 2, n)
    b = np.linspace(-math.pi / 2, math.pi / 2, n)
    return np.meshgrid(a, b, indexing="ij")


def region_arrays(st: StaticsState, A: np.ndarray, B: np.ndarray, cap: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The thesis region of a statics state on the grid: (contact-kept mask, M/F lower, upper)."""
    reg = thesis_regions(st, A, B)
    mask = reg.contact_kept.copy()
    lo = np.full((3,) + A.shape, -cap)
    hi = np.full((3,) + A.shape, cap)
    F = {"Fx": np.sin(A) * np.cos(B), "Fy": np.sin(A) * np.sin(B), "Fz": -np.cos(A)}
    for s in reg.surfaces:
        G = reg.values[s.row]
        if s.row in F:
            mask &= reg.sliding(s.row, F[s.row])
        else:
            j = MOMENTS.index(s.row)
            if s.h > 0:
                hi[j] = np.minimum(hi[j], G)
            else:
                lo[j] = np.maximum(lo[j], G)
    return mask, lo, hi


def _evaluate_phi(state: State, phi: dict, A: np.ndarray, B: np.ndarray, cap: float
                  ) -> tuple[object, str | None]:
    """((area, statics, mask, lo, hi, phi), ("section", statics), "stop" or None; error) at ``phi``."""
    try:
        st = statics_state(state.pose, state.rates, phi)
    except MechanicsError as exc:
        return "stop", str(exc)
    try:
        mask, lo, hi = region_arrays(st, A, B, cap)
    except InputError:  # needs a moment cross-section
        return ("section", st), None
    except MechanicsError as exc:
        # e.g. a row from which delta drops out: sliding needs W_j = G_j exactly
        return None, str(exc)
    return (float(mask.mean()), st, mask, lo, hi, phi), None


def _hill_climb_phi(state: State, best: tuple, corner: list[int], A: np.ndarray, B: np.ndarray,
                    cap: float) -> tuple:
    """``best`` after a coordinate hill-climb of the corner normals in steps PHI_REFINE."""
    for step in PHI_REFINE:
        for c in corner:
            for sgn in (-1.0, 1.0):
                phi = dict(best[5])
                phi[c] = min(max(phi[c] + sgn * step, 0.0), math.pi / 2)
                if phi[c] == best[5][c]:
                    continue
                r, _ = _evaluate_phi(state, phi, A, B, cap)
                if isinstance(r, tuple) and r[0] != "section" and r[0] > best[0] + 1e-12:
                    best = r
    return best


def state_region(state: State, A, B, cap: float) -> StateRegion:
    """The state's region; edge-corner normals by the margin-maximising cross-section.

    §3.5.2: an edge-corner contact's normal angle ``phi`` in ``[0, pi/2]`` is a
    cross-section variable whose useful values must be searched for.  The planner
    takes the ``phi`` (per corner contact) that maximises the contact-keeping area of
    the (alpha, beta) plane: first the best of ``PHIS`` (0, pi/8, ..., pi/2, every
    combination), then a coordinate hill-climb in steps ``PHI_REFINE`` (pi/16, then
    pi/32), keeping a move only if the area grows.  Resolution pi/32 (5.6 deg).
    """
    pose = state.pose
    corner = [i for i, c in enumerate(pose.config.contacts) if c.kind == "edge-corner"]
    best = None
    last_error = ""
    for combo in itertools.product(PHIS, repeat=len(corner)):
        phi = dict(zip(corner, combo, strict=True))
        r, err = _evaluate_phi(state, phi, A, B, cap)
        if err is not None:
            last_error = err
        if r == "stop":
            break
        if isinstance(r, tuple) and r[0] == "section":
            st = r[1]
            return StateRegion(state, st, np.ones(A.shape, bool), np.full((3,) + A.shape, -cap),
                               np.full((3,) + A.shape, cap), phi, True)
        if r is None:
            continue
        if best is None or r[0] > best[0] + 1e-12:
            best = r
    if best is not None and corner:
        best = _hill_climb_phi(state, best, corner, A, B, cap)
    if best is None:
        st = None
        empty = np.zeros(A.shape, bool)
        r = StateRegion(state, st, empty, np.full((3,) + A.shape, cap),
                        np.full((3,) + A.shape, -cap), {i: math.pi / 4 for i in corner}, False)
        r.note = last_error
        return r
    _, st, mask, lo, hi, phi = best
    state.phi = phi
    return StateRegion(state, st, mask, lo, hi, phi, False)


@dataclass
class Wrench:
    alpha: float
    beta: float
    moments: tuple[float, float, float]
    margin: float  # length (spec units): min(angle margin * L, moment half-widths)
    angle_margin: float  # rad
    moment_halfwidths: tuple[float, float, float]

    def as_dict(self, r) -> dict:
        return {"alpha": r(self.alpha), "beta": r(self.beta), "mx_over_f": r(self.moments[0]),
                "my_over_f": r(self.moments[1]), "mz_over_f": r(self.moments[2])}


def intersect(regions: list[StateRegion]):
    mask = np.logical_and.reduce([r.mask for r in regions])
    lo = np.max(np.stack([r.lower for r in regions]), axis=0)
    hi = np.min(np.stack([r.upper for r in regions]), axis=0)
    ok = mask & np.all(lo <= hi, axis=0)
    return mask, lo, hi, ok


def best_wrench(regions, A, B, L_disp: float, formulation: str, extra_mask=None
                ) -> Wrench | None:
    mask, lo, hi, ok = intersect(regions)
    if extra_mask is not None:
        ok = ok & extra_mask
    if not ok.any():
        return None
    step = A[1, 0] - A[0, 0]
    angle_margin = distance_transform_edt(np.pad(ok, 1)) [1:-1, 1:-1] * step
    half = (hi - lo) / 2
    score = np.minimum(angle_margin * L_disp, half.min(axis=0))
    score = np.where(ok, score, -np.inf)
    order = np.argsort(-score, axis=None, kind="stable")
    for flat in order[:200]:
        i, j = np.unravel_index(flat, A.shape)
        if not ok[i, j]:
            break
        M = tuple(float((lo[m, i, j] + hi[m, i, j]) / 2) for m in range(3))
        w = Wrench(float(A[i, j]), float(B[i, j]), M, float(score[i, j]),
                   float(angle_margin[i, j]), tuple(float(half[m, i, j]) for m in range(3)))
        if all(check_state(r, w, formulation)["ok"] for r in regions):
            return w
    return None


def check_state(region: StateRegion, w: Wrench, formulation: str = "thesis") -> dict:
    """Recompute, from the mechanics, whether the wrench slides this state as intended."""
    st = region.statics
    if st is None:
        return {"ok": False, "contacts_kept": False, "slides": False, "error": region.note}
    try:
        p = thesis_point(st, w.alpha, w.beta, w.moments)
    except MechanicsError as exc:
        return {"ok": False, "contacts_kept": False, "slides": False, "error": str(exc)}
    out = {"contacts_kept": p["contacts_kept"], "slides": p["slides"], "forces": p["forces"],
           "deltas": {k: v["delta"] for k, v in p["rows"].items()}}
    ok = p["contacts_kept"] and p["slides"]
    if formulation == "lp":
        res = lp_check(st, wrench_from(w.alpha, w.beta, w.moments))
        out["lp_consistent"] = res.consistent
        ok = ok and res.consistent
    out["ok"] = bool(ok)
    return out


def why_empty(regions: list[StateRegion]) -> list[str]:
    """Which constraints make a common region impossible (first conflicts found)."""
    out = []
    for i, r in enumerate(regions):
        if not r.mask.any():
            out.append(f"state {i} ({r.state.config_id}, {r.state.role}) alone keeps no "
                       "contact set for any force direction")
    if out:  # an empty state explains everything; moment conflicts would be spurious
        return out
    run = np.ones_like(regions[0].mask)
    for i, r in enumerate(regions):
        new = run & r.mask
        if not new.any() and run.any():
            out.append(f"breaking-contact regions: states 0..{i - 1} have no (alpha, beta) in "
                       f"common with state {i} ({r.state.config_id}, {r.state.role})")
            break
        run = new
    if run.any():
        _, lo, hi, _ = intersect(regions)
        for m, name in enumerate(MOMENTS):
            if not np.any(run & (lo[m] <= hi[m])):
                lo_s = int(np.argmax([np.max(np.where(run, r.lower[m], -np.inf))
                                      for r in regions]))
                hi_s = int(np.argmin([np.min(np.where(run, r.upper[m], np.inf))
                                      for r in regions]))
                out.append(f"{name}/F sliding: state {lo_s} ({regions[lo_s].state.config_id}) "
                           f"needs {name}/F above its surface where state {hi_s} "
                           f"({regions[hi_s].state.config_id}) needs it below, on every "
                           "common (alpha, beta)")
        both = np.all(lo <= hi, axis=0) & run
        if not both.any() and not out:
            out.append("each moment interval is non-empty somewhere, but never all three at "
                       "the same (alpha, beta)")
    return out


@dataclass
class Step:
    wrench: Wrench
    first: int
    last: int  # inclusive, state indices
    switch_state: int | None
    switch_keeps_contacts: bool
    switch_jams: bool | None


def segment_greedy(n: int, best, keeping, jams, why_state, why_all):
    """Greedy maximal segments (§3.5.4), whatever the sliding model.

    ``best(i, j)``: the wrench for states ``i..j`` (inclusive) or None; ``keeping(i, j, k)``:
    the same, keeping every contact of state ``k`` too (primary switch rule) or None;
    ``jams(k, w)``: whether ``w`` stops sliding at state ``k``; ``why_state(i)``: why state
    ``i`` alone has no wrench (the whole reason); ``why_all()``: why no single wrench covers all states.
    Returns (single-step wrench or None, steps, reasons)."""
    w = best(0, n - 1)
    if w is not None:
        return w, [Step(w, 0, n - 1, None, True, None)], []
    reasons = list(why_all())
    steps: list[Step] = []
    i = 0
    while i < n:
        j = i
        wj = best(i, i)
        if wj is None:
            reasons.append(why_state(i))
            return None, steps, reasons
        while j + 1 < n:
            w2 = best(i, j + 1)
            if w2 is None:
                break
            j, wj = j + 1, w2
        if j + 1 < n:
            w3 = keeping(i, j, j + 1)  # primary: keep every contact at the switch state
            keeps = w3 is not None
            if keeps:
                wj = w3
            steps.append(Step(wj, i, j, j + 1, keeps, jams(j + 1, wj)))
        else:
            steps.append(Step(wj, i, j, None, True, None))
        i = j + 1
    return None, steps, reasons


def plan_strategy(regions: list[StateRegion], A, B, L_disp: float, formulation: str):
    """(single-step wrench or None, steps, reasons why no single step), thesis or lp."""
    def why_state(i):
        note = regions[i].note
        return (f"state {i} ({regions[i].state.config_id}, {regions[i].state.role}) "
                "has no wrench that slides it: no strategy, single- or multi-step, covers "
                "this path" + (f" ({note})" if note else ""))

    return segment_greedy(
        len(regions),
        lambda i, j: best_wrench(regions[i:j + 1], A, B, L_disp, formulation),
        lambda i, j, k: best_wrench(regions[i:j + 1], A, B, L_disp, formulation,
                                    extra_mask=regions[k].mask),
        lambda k, w: not check_state(regions[k], w, formulation)["slides"],
        why_state, lambda: why_empty(regions))


__all__ = ["StateRegion", "Wrench", "Step", "state_region", "plan_strategy", "check_state",
           "why_empty", "intersect", "best_wrench", "alpha_beta_grid", "region_arrays", "segment_greedy"]
