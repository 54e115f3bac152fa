"""The sensed tilt switch of a planar turn, and the robot's run-on after it.

Switch tilt θs (spec units: radians; derivation in :mod:`planner.planar.exact.steps`):
the turn ends at a sensed tilt, and the robot runs on after it by the tilt rate times
its latency and response time (:class:`Latency`).  :func:`switch_rule` chooses the
threshold for the robots it is given, :func:`switch_holds` tests a fixed threshold on
other robots: the residual band must lie inside the tilts the next push is certified
to bring back (:func:`residual_bound`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from contacts.planar.exact import Admittance
from contacts.planar.model import corner_crossing_tilt
from contacts.planar.motion import fr_cr_modes, integrate_turn
from contacts.spec import PlanarSpec
from planner.planar.exact.segments import PUSH_TILT_FRACTION
from planner.planar.thesis.strategy import goal_tilt

if TYPE_CHECKING:
    from planner.planar.exact.steps import ExactOptions

SENSE_INTERVAL = 1e-3  # s: the tilt is sensed (and a switch tested) every 1 ms record
RESPONSE_STEPS = 80  # the controller's response time m/c in integration steps (the MuJoCo peg's)


@dataclass(frozen=True)
class Latency:
    """How late the robot's wrench change takes effect (SI), for one robot.

    The quasi-static model has no time; a switch on sensed tilt does.  The robot
    the strategy runs on (spec ``robot:``, :mod:`contacts.robot`) moves at the free
    speed ``F/c`` (``simulation.speed``), follows a change of wrench with its
    response time ``m/c`` (``robot.response_time``, default 80 ``simulation.dt``:
    the MuJoCo peg), its rotational inertia is that of a uniform bar of length
    L + d (inertia length (L + d)/√12), it senses the tilt every
    ``robot.sensing_period`` and the new wrench takes effect ``robot.latency``
    after the sensing.  Other robots of the envelope are this one with other
    fields (:func:`planner.planar.exact.envelope.holds_at`).
    """

    free_speed: float
    response_time: float
    inertia_length: float
    sense_interval: float = SENSE_INTERVAL
    latency: float = 0.0

    @staticmethod
    def from_spec(spec: PlanarSpec) -> Latency:
        """The spec's nominal robot."""
        from contacts.robot import robot_from_spec

        raw = spec.extra.get("simulation", {}) or {}
        raw = raw if isinstance(raw, dict) else {}
        speed = raw.get("speed")
        v = float(speed) * spec.scale if isinstance(speed, (int, float)) and speed > 0 else 0.2
        env = robot_from_spec(spec)
        nom = env.nominal()
        return Latency(v, nom.response_time, (spec.L + spec.d) / math.sqrt(12.0),
                       env.sensing_period, nom.latency)

    def overshoot(self, V: np.ndarray, adm: Admittance) -> tuple[float, float, float]:
        """(tilt rate rad/s, effective relaxation time s, tilt turned after the sensed switch).

        Along the turn the peg moves along the twist V (per unit free speed, at the
        force point); its effective mass over its effective damping along V is
        τ_eff = τ (v² + ℓ_I² ω²) / (v² + ℓ² ω²), and after the wrench changes the
        tilt runs on by ω (latency + τ_eff) (the friction forces do not depend on the
        rate; the old wrench acts for the latency, then the peg relaxes)."""
        V = np.asarray(V, float)
        tau0, late = self.response_time, self.latency
        v2 = V[..., 0] ** 2 + V[..., 1] ** 2
        om = V[..., 2]
        tau = tau0 * (v2 + (self.inertia_length * om) ** 2) / (v2 + (adm.length * om) ** 2)
        rate = om * self.free_speed
        return rate, tau, rate * (tau + late)


def residual_bound(spec: PlanarSpec, opts: ExactOptions) -> float:
    """The largest tilt (either sign) the push is certified to bring back at the shallowest
    depth it starts from: max(θg, PUSH_TILT_FRACTION · θ5(min_push_depth))."""
    return max(opts.switch_tilt, PUSH_TILT_FRACTION * goal_tilt(spec, opts.min_push_depth))


def switch_rule(W: np.ndarray, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                lat: Latency, end_l: np.ndarray | None = None) -> dict:
    """The sensed switch tilt of a turn step, per wrench row of W (N, 3).

    The turn is integrated from the corner crossing (θc, D sin θc) and from a
    contact 1 % lower (the spread check uses) down to θg (``opts.switch_tilt``,
    the geometric bound).  At its end the model's twist V gives the tilt rate ω
    and the run-on after the switch ω τ_eff (:meth:`Latency.overshoot`); the
    switch is sensed within one sensing interval Δt.  Rule: switch when the tilt
    falls below θs = max(θg, ω τ_eff + ω Δt / 2) (worst case over the two starts:
    the peg then comes to rest within ±ω Δt / 2 of upright); the residual band
    [θs − ω (τ_eff + Δt), θs − ω τ_eff] must lie within ± :func:`residual_bound`,
    the tilts the push is certified to bring back from both sides.  ``end_l``: the
    contact heights the turn from (θc, D sin θc) ends at, when the caller has them (the
    ``2 turn`` segment integrates the same trajectory).

    The run-on includes the robot's latency: ω (latency + τ_eff).
    """
    overs, lows, rates = turn_run_ons(W, spec, opts, adm, lat, end_l)
    hi_over = np.maximum.reduce(overs)
    lo_over = np.minimum.reduce(overs)
    lo_full = np.maximum.reduce(lows)
    theta_s = np.maximum(opts.switch_tilt, 0.5 * (lo_over + lo_full))
    band_lo = theta_s - lo_full
    band_hi = theta_s - np.minimum(lo_over, hi_over)
    bound = residual_bound(spec, opts)
    # the fraction of the push's certified tilt range the residual band leaves free
    slack = 1.0 - np.maximum(np.abs(band_lo), np.abs(band_hi)) / bound
    return {"tilt_below": theta_s, "band": (band_lo, band_hi), "bound": bound, "slack": slack,
            "rate": np.maximum.reduce(rates), "over": hi_over}


def turn_run_ons(W: np.ndarray, spec: PlanarSpec, opts: ExactOptions, adm: Admittance, lat: Latency,
                 end_l: np.ndarray | None = None) -> tuple[list, list, list]:
    """Per wrench row, from both turn starts of :func:`switch_rule`: the tilt run on after
    the sensed switch at its earliest (the record at the threshold) and latest (one sensing
    interval later) on robot ``lat`` with admittance ``adm``, and the tilt rate there."""
    tc = corner_crossing_tilt(spec)
    lc = spec.D * math.sin(tc)
    overs, lows, rates = [], [], []
    for l0 in (lc, 0.99 * lc):
        if l0 == lc and end_l is not None:
            ends = end_l
        else:
            ends = integrate_turn(W, spec, adm, [(tc, l0)], opts.switch_tilt, opts.min_push_depth,
                                  opts.contact_margin, 60).end_l
        b = fr_cr_modes(np.clip(ends, 1e-9, None), W, spec, adm)
        with np.errstate(invalid="ignore", divide="ignore"):
            rate, _tau, over = lat.overshoot(b.V, adm)
        rate = np.where(b.found, rate, np.inf)
        over = np.where(b.found, over, np.inf)
        rates.append(rate)
        overs.append(over)
        lows.append(over + rate * lat.sense_interval)
    return overs, lows, rates


def residual_band(theta_s, overs: list, lows: list, jitter: float) -> tuple:
    """The tilts (rad) the peg comes to rest at after the sensed switch at ``theta_s``, per
    wrench row: from θs less the greatest run-on (the switch seen one sensing interval late,
    ``lows``) to θs less the least run-on (``overs``), widened by the sensing ``jitter``
    each way.  ``overs``, ``lows``: one array per turn start, as :func:`turn_run_ons` gives."""
    return (theta_s - np.maximum.reduce(lows) - jitter,
            theta_s - np.minimum.reduce(overs) + jitter)


def switch_holds(theta_s: float, W: np.ndarray, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                 lat: Latency, noise: float = 0.0, speed: float = 1.0) -> tuple[bool, tuple[float, float]]:
    """Whether the fixed threshold ``theta_s`` leaves robot ``lat`` at rest inside the
    push's certified tilts (± :func:`residual_bound`), the sensed tilt off by up to 3 ``noise``
    (rad, std); and the residual band [low, high] (rad).  The end set of the turn inside the
    entry set of the push: a switch for which this fails is refused.  ``speed``: the fraction
    of the full force the turn is driven with (every run-on scales by it)."""
    overs, lows, _ = turn_run_ons(W, spec, opts, adm, lat)
    lo, hi = residual_band(theta_s, [speed * x for x in overs], [speed * x for x in lows], 3 * noise)
    lo, hi = float(np.min(lo)), float(np.max(hi))
    bound = residual_bound(spec, opts)
    ok = bool(np.isfinite(lo) and np.isfinite(hi) and max(abs(lo), abs(hi)) < bound)
    return ok, (lo, hi)
