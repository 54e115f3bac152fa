"""The robot a strategy must work on: the spec's ``robot:`` section, nominal and range.

A force-controlled robot has properties the quasi-static mechanics assumes
away and a strategy's switches depend on.  Each is declared here with a
nominal value (what the strategy is planned for) and a range (the envelope
it is certified and verified over).  One reader (:func:`robot_from_spec`)
serves the planner, ``check`` and ``simulate``; the report states every value.

Keys of ``robot:`` (SI units: seconds, radians; factors are dimensionless):

* ``sensing_period`` (s, one number, default 1e-3): how often the pose is
  sensed and a switch tested.
* ``latency`` (s, default nominal 0, range [0, 0.010]): from sensing to the
  new wrench taking effect.
* ``response_time`` (s, default nominal 80 ``simulation.dt`` = 8 ms, range
  [0.001, 0.016]): the compliant loop's relaxation time mass / damping.
* ``damping_length_factor`` (default nominal 1, range [0.5, 2]): the
  rotational damping length as a multiple of the controller's
  (``controller.rotational_damping_length``, default L + width).
* ``friction_factor`` (default nominal 1, range [0.7, 1.3]): μ as a multiple
  of the spec's ``mu``.
* ``tilt_noise`` (rad, standard deviation, default nominal 0, range
  [0, 0.003]): Gaussian noise on the sensed tilt, drawn at every sensing.

Each envelope entry is written either as ``{nominal: x, range: [low, high]}``
(either key may be left out for its default) or as one number, which fixes
it: nominal x and range [x, x].  The start box is the spec's ``uncertainty``
(and ``simulation.tilt_uncertainty``) and is stated beside these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from contacts.errors import InputError

SENSING_PERIOD = 1e-3  # s
RESPONSE_STEPS = 80  # default nominal response time in simulation time steps (8 ms at 1e-4 s)
MAX_MOMENT_KEY = "max_moment_over_force"  # planar planner's key in the same section


@dataclass(frozen=True)
class Entry:
    """One envelope entry: the nominal value and the range [low, high] around it."""

    nominal: float
    low: float
    high: float

    @property
    def fixed(self) -> bool:
        return self.low == self.high


# name: (unit, default nominal (None: from simulation.dt), default range, allowed [min, max], strict min)
ENTRIES: dict[str, tuple[str, float | None, tuple[float, float], tuple[float, float], bool]] = {
    "latency": ("s", 0.0, (0.0, 0.010), (0.0, 0.1), False),
    "response_time": ("s", None, (0.001, 0.016), (0.0, 0.2), True),
    "damping_length_factor": ("", 1.0, (0.5, 2.0), (0.0, 10.0), True),
    "friction_factor": ("", 1.0, (0.7, 1.3), (0.0, 10.0), True),
    "tilt_noise": ("rad", 0.0, (0.0, 0.003), (0.0, 0.1), False),
}
KEYS = ("sensing_period", *ENTRIES)


@dataclass(frozen=True)
class RobotCondition:
    """One robot: a point of the envelope (SI; factors multiply the spec's nominal ℓ and μ)."""

    latency: float
    response_time: float
    damping_length_factor: float
    friction_factor: float
    tilt_noise: float

    def describe(self) -> dict[str, float]:
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True)
class RobotEnvelope:
    """The declared robot: sensing period and the five envelope entries."""

    sensing_period: float
    latency: Entry
    response_time: Entry
    damping_length_factor: Entry
    friction_factor: Entry
    tilt_noise: Entry

    def entries(self) -> dict[str, Entry]:
        return {k: getattr(self, k) for k in ENTRIES}

    def nominal(self) -> RobotCondition:
        return RobotCondition(**{k: e.nominal for k, e in self.entries().items()})

    def corners(self) -> list[tuple[str, RobotCondition]]:
        """The nominal robot, then each entry at each end of its range with the others
        nominal (single-factor corners; an end equal to the nominal is left out).  A range
        with the nominal at one end (latency, noise: from 0) has one corner only, so its
        midpoint is added as well (latency 0-10 ms: 5 and 10 ms)."""
        nom = self.nominal()
        out = [("nominal", nom)]
        for k, e in self.entries().items():
            ends = [x for x in (e.low, e.high) if x != e.nominal]
            if len(ends) == 1:
                ends = [0.5 * (e.nominal + ends[0]), ends[0]]
            for end in ends:
                out.append((f"{k} {end:g}", RobotCondition(**{**nom.describe(), k: end})))
        return out

    def draw(self, rng: np.random.Generator) -> RobotCondition:
        """A joint draw: every entry uniform over its range (factors uniform in log)."""
        vals = {}
        for k, e in self.entries().items():
            if e.fixed:
                vals[k] = e.low
            elif k.endswith("_factor"):
                vals[k] = float(math.exp(rng.uniform(math.log(e.low), math.log(e.high))))
            else:
                vals[k] = float(rng.uniform(e.low, e.high))
        return RobotCondition(**vals)

    def describe(self) -> dict:
        out: dict = {"sensing_period": self.sensing_period}
        for k, e in self.entries().items():
            out[k] = {"nominal": e.nominal, "range": [e.low, e.high]}
        return out


def _number(v, name: str, lo: float, hi: float, strict: bool) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(name, v, "must be a finite number")
    ok = (v > lo if strict else v >= lo) and v <= hi
    if not ok:
        raise InputError(name, v, f"must be in {'(' if strict else '['}{lo:g}, {hi:g}]")
    return float(v)


def _entry(raw, name: str, nominal: float, rng: tuple[float, float], allowed, strict) -> Entry:
    lo, hi = allowed
    if not isinstance(raw, dict):
        x = _number(raw, name, lo, hi, strict)
        return Entry(x, x, x)
    for k in raw:
        if k not in ("nominal", "range"):
            raise InputError(f"{name}.{k}", raw[k], "unknown key (allowed: nominal, range)")
    nom = _number(raw.get("nominal", nominal), f"{name}.nominal", lo, hi, strict)
    r = raw.get("range", list(rng))
    if not isinstance(r, (list, tuple)) or len(r) != 2:
        raise InputError(f"{name}.range", r, "must be [low, high]")
    a = _number(r[0], f"{name}.range", lo, hi, strict)
    b = _number(r[1], f"{name}.range", lo, hi, strict)
    if not a <= nom <= b:
        raise InputError(f"{name}.range", list(r),
                         f"must be [low, high] with low <= nominal ({nom:g}) <= high")
    return Entry(nom, a, b)


def robot_from_spec(spec) -> RobotEnvelope:
    """Validate ``spec.extra['robot']`` into the envelope (InputError naming the field)."""
    raw = spec.extra.get("robot", {}) or {}
    if not isinstance(raw, dict):
        raise InputError("robot", raw, "must be a mapping")
    for k in raw:
        if k not in (*KEYS, MAX_MOMENT_KEY):
            allowed = ", ".join((MAX_MOMENT_KEY, *KEYS))
            raise InputError(f"robot.{k}", raw[k], f"unknown key (allowed: {allowed})")
    sim = spec.extra.get("simulation", {}) or {}
    dt = sim.get("dt", 1e-4) if isinstance(sim, dict) else 1e-4
    dt = float(dt) if isinstance(dt, (int, float)) and not isinstance(dt, bool) and dt > 0 else 1e-4
    period = _number(raw.get("sensing_period", SENSING_PERIOD), "robot.sensing_period", dt, 0.05, False)
    vals = {}
    for k, (_unit, nominal, rng, allowed, strict) in ENTRIES.items():
        nom = RESPONSE_STEPS * dt if nominal is None else nominal
        rng = (min(rng[0], nom), max(rng[1], nom))
        vals[k] = _entry(raw.get(k, {}), f"robot.{k}", nom, rng, allowed, strict)
    return RobotEnvelope(period, **vals)

