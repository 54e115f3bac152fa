"""Synthesis robust over the declared robot envelope (spec ``robot:``, :mod:`contacts.robot`).

The planar strategy is chosen so that the exact mechanics certifies it on
every robot of the envelope, not only on the nominal one:

* **Segments at the mechanics corners.**  Friction and damping length change
  the quasi-static motion.  Every segment's margin is the least over the
  robots (μ × factor, ℓ × factor) of :attr:`RobustEnvelope.conditions`: the
  nominal, each factor at each end of its range, and the four joint corners
  (:func:`planner.planar.exact.segments.evaluate_segment`).
* **A push with tilt feedback.**  The upright push's M/F is ``m − k·θ`` (θ the
  sensed signed CCW tilt, k ≥ 0 turns the peg back toward upright), re-read at
  every sensing.  Each push state is certified with its own wrench, the sensed
  tilt off by up to 3 σ of the declared noise.  k is taken from
  :data:`GAIN_LADDER` (multiples of L + d per radian) for the largest robust
  margin; k = 0 is the constant push.
* **A turn slow enough for its switch.**  The damped quasi-static motion is
  linear in the wrench and its direction alone decides the contacts, so driving
  the turn with a fraction s of the force keeps its certificate and scales the
  tilt rate, and with it the run-on after the sensed switch, by s.  The run-on
  over the latency and the response time is ω (latency + τ_eff) (:class:`Latency`);
  the turn's speed is the fastest of :data:`SPEED_LADDER` at which one threshold
  leaves every robot (every latency and τ corner, every mechanics corner, the
  sensed tilt off by ± 3 σ) at rest inside the tilts the push is certified to
  bring back: the end set of the turn inside the entry set of the push
  (preimage / funnel composition, Lozano-Pérez–Mason–Taylor, Burridge–Rizzi–
  Koditschek), computed with the exact model.

When no strategy holds over the whole envelope the synthesis retries over a
shrunk one (:data:`FRACTIONS` of every range, factors shrunk geometrically
toward the nominal, latency and noise linearly); the report and the exit code
say which envelope was certified (:mod:`planner.planar.exact.envelope`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from contacts.planar.exact import HOLD_BOUND, Admittance, hold_escape, state_from_planar, wrench_rows
from contacts.planar.model import corner_crossing_tilt, planar_state
from contacts.planar.motion import fr_cr_modes, integrate_turn
from contacts.robot import RobotEnvelope
from contacts.spec import PlanarSpec
from planner.planar.exact.switch import Latency, residual_band, residual_bound, switch_rule

if TYPE_CHECKING:
    from planner.planar.exact.steps import ExactOptions

# The turn's force as fractions of the full force, tried from the fastest (the slowest is
# 8 times slower: a turn of 0.2 rad in well under a second at 0.2 m/s).
SPEED_LADDER = (1.0, 0.5, 0.25, 0.125)
# The push's tilt gain in (L + d) per radian, tried in turn; the one with the largest
# robust margin is kept (0: the constant push).
GAIN_LADDER = (0.0, 1.0, 2.0, 4.0, 8.0)
GAIN_SUBSAMPLE = 3  # the ladder is compared on every third wrench row of the push's grid
# Fractions of the declared ranges tried, from the whole of them down to the nominal robot:
# the mechanics ranges (friction, damping length) and the switch ranges (latency, response
# time, noise) each shrink in turn when what they decide fails.
FRACTIONS = (1.0, 0.5, 0.0)
NOISE_SIGMAS = 3.0  # the sensed tilt is taken to be off by up to this many σ


@dataclass(frozen=True)
class RobustEnvelope:
    """The robots a planar strategy is certified on (SI; factors multiply μ and ℓ).

    ``fraction`` of the friction and damping-length ranges around the nominal,
    ``switch_fraction`` of the latency, response-time and noise ranges; ``conditions`` the
    mechanics robots (μ factor, ℓ factor), nominal first; ``latencies`` and
    ``response_times`` the ends of those ranges; ``noise`` the tilt-noise σ."""

    fraction: float
    switch_fraction: float
    conditions: tuple[tuple[float, float], ...]
    latencies: tuple[float, ...]
    response_times: tuple[float, ...]
    noise: float

    @staticmethod
    def from_robot(env: RobotEnvelope, mechanics: float, switch: float | None = None) -> RobustEnvelope:
        """``mechanics``: the fraction of the friction and damping-length ranges; ``switch``
        (default the same): of the latency, response-time and tilt-noise ranges."""
        e = env.entries()
        switch = mechanics if switch is None else switch

        def geo(k: str, q: float) -> tuple[float, ...]:  # the ends, shrunk in log toward the nominal
            n = e[k].nominal
            return tuple(dict.fromkeys(n * (x / n) ** q for x in (e[k].low, e[k].high)))

        def lin(k: str, q: float) -> tuple[float, ...]:
            n = e[k].nominal
            return tuple(dict.fromkeys(n + q * (x - n) for x in (e[k].low, e[k].high)))

        mus, ells = geo("friction_factor", mechanics), geo("damping_length_factor", mechanics)
        nom = (e["friction_factor"].nominal, e["damping_length_factor"].nominal)
        conds = [nom] + [(m, nom[1]) for m in mus] + [(nom[0], ell) for ell in ells] \
            + [(m, ell) for m in mus for ell in ells]
        return RobustEnvelope(mechanics, switch, tuple(dict.fromkeys(conds)), lin("latency", switch),
                              geo("response_time", switch), lin("tilt_noise", switch)[-1])

    @property
    def jitter(self) -> float:
        """How far off (rad) the sensed tilt is taken to be: NOISE_SIGMAS σ."""
        return NOISE_SIGMAS * self.noise

    def describe(self) -> dict:
        mus = sorted({c[0] for c in self.conditions})
        ells = sorted({c[1] for c in self.conditions})
        return {"fraction_of_declared": {"mechanics": self.fraction, "switch": self.switch_fraction},
                "friction_factor": [mus[0], mus[-1]], "damping_length_factor": [ells[0], ells[-1]],
                "latency": [min(self.latencies), max(self.latencies)],
                "response_time": [min(self.response_times), max(self.response_times)],
                "tilt_noise": self.noise}


def robust_options(opts: ExactOptions, renv: RobustEnvelope, adm: Admittance) -> ExactOptions:
    """``opts`` certifying over ``renv`` (its mechanics corners and its tilt noise) and over
    the spec's ``controller.rotational_damping_length_range``.

    The range's lengths (``opts.damping_lengths``) become damping-length factors relative
    to ``adm``: every robot of ``renv`` at every length of the range, the nominal robot
    first, so that one loop over ``conditions`` certifies both."""
    conds = renv.conditions
    if opts.damping_lengths:
        ratios = [ell / adm.length for ell in opts.damping_lengths]
        conds = tuple(dict.fromkeys([conds[0]] + [(m, e * r) for r in ratios for m, e in conds]))
    return replace(opts, conditions=conds, gain_jitter=renv.jitter)


def switch_run_ons(W: np.ndarray, spec: PlanarSpec, opts: ExactOptions, adm: Admittance, lat: Latency,
                   renv: RobustEnvelope, end_l: np.ndarray | None = None) -> tuple[list, list, list]:
    """Per wrench row, on every robot of ``renv`` (mechanics corner × latency × τ) and from
    both turn starts of :func:`planner.planar.exact.switch.switch_rule`: the tilt run on after
    the sensed switch at its earliest and latest (one sensing interval later), and the tilt
    rate there, at the full force.  ``end_l``: the nominal robot's turn end heights."""
    tc = corner_crossing_tilt(spec)
    lc = spec.D * math.sin(tc)
    overs, lows, rates = [], [], []
    for k, (mu_f, ell_f) in enumerate(renv.conditions):
        sp = replace(spec, mu=spec.mu * mu_f)
        ad = Admittance(adm.length * ell_f, adm.centre)
        for l0 in (lc, 0.99 * lc):
            ends = end_l if (k == 0 and l0 == lc and end_l is not None) else integrate_turn(
                W, sp, ad, [(tc, l0)], opts.switch_tilt, opts.min_push_depth, opts.contact_margin, 60).end_l
            b = fr_cr_modes(np.clip(ends, 1e-9, None), W, sp, ad)
            for late in renv.latencies:
                for tau in renv.response_times:
                    robot = replace(lat, latency=late, response_time=tau)
                    with np.errstate(invalid="ignore", divide="ignore"):
                        rate, _tau, over = robot.overshoot(b.V, ad)
                    rates.append(np.where(b.found, rate, np.inf))
                    overs.append(np.where(b.found, over, np.inf))
                    lows.append(overs[-1] + rates[-1] * lat.sense_interval)
    return overs, lows, rates


def rule_from_run_ons(runs: tuple[list, list, list], spec: PlanarSpec, opts: ExactOptions,
                      speed: float = 1.0, jitter: float = 0.0) -> dict:
    """The sensed switch tilt from the run-ons of :func:`switch_run_ons` (or
    :func:`planner.planar.exact.switch.turn_run_ons`), the turn driven at ``speed`` of the
    full force (every run-on scales by it), the sensed tilt off by up to ± ``jitter``.

    Rule: switch when the tilt falls below θs = max(θg, (least run-on + greatest run-on and
    sensing interval) / 2), which centres the residual band on upright; ``slack`` is the
    fraction of the push's certified tilts (± :func:`residual_bound`) the band leaves free,
    > 0 when it fits."""
    overs, lows, rates = ([speed * x for x in part] for part in runs)
    hi_over = np.maximum.reduce(overs)
    lo_over = np.minimum.reduce(overs)
    lo_full = np.maximum.reduce(lows)
    bound = residual_bound(spec, opts)
    with np.errstate(invalid="ignore"):  # a turn the model cannot follow runs on inf: no fit
        theta_s = np.maximum(opts.switch_tilt, 0.5 * (lo_over + lo_full))
        band_lo, band_hi = residual_band(theta_s, overs, lows, jitter)
        slack = 1.0 - np.maximum(np.abs(band_lo), np.abs(band_hi)) / bound
    slack = np.where(np.isfinite(slack), slack, -1.0)
    return {"tilt_below": theta_s, "band": (band_lo, band_hi), "bound": bound, "slack": slack,
            "rate": np.maximum.reduce(rates), "over": hi_over, "speed": speed}


def choose_speed(runs: tuple[list, list, list], spec: PlanarSpec, opts: ExactOptions,
                 jitter: float) -> tuple[float, np.ndarray]:
    """The fastest turn speed of SPEED_LADDER at which some wrench row's switch fits, and
    which rows fit there (the slowest speed, no row fitting, when none does)."""
    for speed in SPEED_LADDER:
        fits = rule_from_run_ons(runs, spec, opts, speed, jitter)["slack"] > 0
        if fits.any():
            break
    return speed, fits


def best_gain(evaluate, spec: PlanarSpec, opts: ExactOptions, load) -> tuple[float, object]:
    """The push gain of GAIN_LADDER (m/rad) whose segment evaluation ``evaluate(opts, every)``
    (on every ``every``-th wrench row) on the
    nominal robot has the largest margin per unit load (``load(margin)``), and its evaluation
    over every robot of ``opts.conditions`` (the gain is chosen on one robot: a ladder over
    every corner would cost five times as much)."""
    best = None
    nominal = replace(opts, conditions=opts.conditions[:1])
    for g in GAIN_LADDER:
        k = g * (spec.L + spec.d)
        # on every GAIN_SUBSAMPLE-th wrench row: the ladder compares gains, the full grid
        # is evaluated for the one chosen
        score = float(np.max(load(evaluate(replace(nominal, push_gain=k), GAIN_SUBSAMPLE).margin)))
        if best is None or score > best[0] + 1e-12:
            best = (score, k)
    ev = evaluate(replace(opts, push_gain=best[1]), 1)
    ev.extra["push_gain"] = best[1]
    return best[1], ev


def crossing_escape(spec: PlanarSpec, opts: ExactOptions, W: np.ndarray) -> np.ndarray:
    """Per wrench row: how far the two-point state at the corner crossing is from holding it,
    the least over ``opts.conditions`` (> 0: it cannot hold it).

    When VL reaches CL at θc the peg touches both rim corners; a wrench that state can hold
    (configuration 5 at θc, the wedging zone) may stop the peg there instead of letting it
    turn upright.  The hold LP only says the peg *can* be held: measured in simulation, some
    held wrenches pass (planar-thesis's) and some jam (a turn pressing the peg into CR on
    planar-mu05), so the turn prefers the wrenches that escape when it has any
    (:func:`planner.planar.exact.steps._main_step`) and the report says which it got."""
    tc = corner_crossing_tilt(spec)
    st = state_from_planar(planar_state("5", tc * (1 - 1e-6), spec), spec)
    out = np.full(len(W), np.inf)
    for mu_f, _ell in opts.conditions:  # the hold LP does not depend on the damping
        out = np.minimum(out, hold_escape(st, spec.mu * mu_f, W, spec.L + spec.d, HOLD_BOUND))
    return out


def switch_fits(margin: np.ndarray, g, grid, last, spec: PlanarSpec,
                 opts: ExactOptions, adm: Admittance, lat: Latency,
                 renv: RobustEnvelope) -> tuple[np.ndarray, float]:
    """The margin, -1 at wrenches whose residual band after the switch the push cannot bring
    back on every robot of ``renv``, at the fastest turn speed at which some wrench fits;
    and that speed."""
    ok = np.where(margin > 0)[0]
    ends = last.extra.get("end_l")
    reuse = ends is not None and g is grid  # the turn's end heights: the nominal robot's
    runs = switch_run_ons(g.wrenches()[ok], spec, opts, adm, lat, renv, ends[ok] if reuse else None)
    speed, fits = choose_speed(runs, spec, opts, renv.jitter)
    margin = margin.copy()
    margin[ok[~fits]] = -1.0
    return margin, speed


def switch_at(a: float, m: float, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
               lat: Latency, renv: RobustEnvelope, speed: float) -> dict:
    """The switch rule of the turn with wrench (α, M/F) at ``speed`` over ``renv``."""
    W = wrench_rows(a, m)
    return rule_from_run_ons(switch_run_ons(W, spec, opts, adm, lat, renv), spec, opts, speed,
                             renv.jitter)


def tilt_switch(a: float, m: float, spec: PlanarSpec, opts: ExactOptions, adm: Admittance,
                 lat: Latency, renv: RobustEnvelope, speed: float) -> dict:
    """The sensed tilt switch at the end of a step with wrench (α, M/F), and its prediction
    (the run-on is the nominal robot's; the band covers every robot of ``renv``)."""
    sw = switch_at(a, m, spec, opts, adm, lat, renv, speed)
    nominal = switch_rule(wrench_rows(a, m), spec, opts, adm, lat)
    return {"tilt_below": float(sw["tilt_below"][0]),
            "residual_band": [float(sw["band"][0][0]), float(sw["band"][1][0])],
            "residual_bound": float(sw["bound"]), "tilt_rate": speed * float(nominal["rate"][0]),
            "run_on": speed * float(nominal["over"][0]), "speed": speed}
