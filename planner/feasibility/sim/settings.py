"""Settings of the physics-simulated trials (spec section ``simulation:``).

Units: SI throughout the simulation (metres, newtons, seconds, radians).
Lengths written in the spec's ``simulation:`` section are in the spec's
display unit (``units:``) like every other spec length; they are converted
to metres here, once.

The defaults are the settings known to resolve a 0.005 in clearance on a
1.25 in peg with penetration held to about 5 % of the clearance (issue 5):
dt 1e-4 s, ``implicitfast``, Newton, elliptic cones with impratio 10, solref
(5 dt, 1), solimp (0.99, 0.999, 1e-5), 3 noslip iterations and the load
ramped in over 50 ms.  The suggested geom margin of 1e-6 m is replaced by 0
(measured reason at ``margin`` below).  MuJoCo's own defaults
penetrate about 20x the clearance and are never used.

Force magnitude: ``force`` newtons (default 10 N).  The strategy fixes only
the *direction* of the wrench (alpha, beta, M/F); the magnitude sets the
time scale together with the damping, which is chosen so that a free peg
under the full force would move at ``speed`` (default 0.2 m/s): linear
damping c = force / speed, angular damping c (L + w)^2, i.e. the same
relaxation time for rotation over the peg's own length scale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from contacts.errors import InputError

# the keys a spec's ``simulation:`` section may set (the rest is the fixed contact model)
USER_KEYS = ("force", "speed", "dt", "timeout", "ramp", "tilt_uncertainty",
             "stall_time", "stall_speed", "lost_time")


@dataclass(frozen=True)
class SimSettings:
    force: float = 10.0  # N, magnitude of the applied force
    speed: float = 0.2  # m/s, free-peg speed under the full force (sets the damping)
    dt: float = 1e-4  # s
    timeout: float = 2.0  # s of simulated time per trial
    ramp: float = 0.05  # s, linear load ramp
    tilt_uncertainty: float | None = None  # rad; None: epsilon / peg width
    stall_time: float = 0.03  # s without motion before a jam is tested
    stall_speed: float = 1e-4  # m/s (and rad/s x length scale) below which the peg is still
    lost_time: float = 0.02  # s without any contact after the ramp: contact lost
    # Fixed contact model (not user-settable: these are what the penetration test validates)
    impratio: float = 10.0
    solimp: tuple[float, float, float] = (0.99, 0.999, 1e-5)
    # m.  The issue suggests ~1e-6 m; measured here, a margin > 0 makes a loaded
    # two-point contact chatter at the detection threshold (the equilibrium sits at
    # dist = margin), so the CI jam at mu = 0.9 creeps (0.013 rad in 0.5 s); with
    # margin 0 it holds (see docs/simulation.md).
    margin: float = 0.0
    noslip: int = 3
    # The controller's admittance (spec section ``controller:``, metres): rotational damping
    # length (None: the peg's length scale L + width, today's metric) and the compliance
    # centre's height above the force point (the hinge / ball joint sits there).
    rot_length: float | None = None
    centre: float = 0.0
    # The robot (spec section ``robot:``, contacts.robot): the sensing period (s), the latency
    # from sensing to the new wrench (s), the response time mass / damping (s; None: 80 dt),
    # the rotational damping length's factor and the sensed tilt's noise (rad, std).  The
    # friction factor is applied to the geometry's mu (Geometry.mu), not here.
    sensing_period: float = 1e-3
    latency: float = 0.0
    response_time: float | None = None
    rot_factor: float = 1.0
    tilt_noise: float = 0.0

    @property
    def solref(self) -> tuple[float, float]:
        return (5 * self.dt, 1.0)

    def damping(self, length_scale: float) -> tuple[float, float]:
        """(linear N s/m, angular N m s/rad); the rotational damping length is the
        controller's when the spec gives one, else ``length_scale``."""
        c = self.force / self.speed
        ell = self.rot_length if self.rot_length is not None else length_scale
        if self.rot_factor != 1.0:
            ell = ell * self.rot_factor
        return c, c * ell ** 2

    @property
    def tau(self) -> float:
        """The compliant loop's response time mass / damping (s)."""
        return 80 * self.dt if self.response_time is None else self.response_time

    def with_robot(self, cond) -> SimSettings:
        """These settings on robot ``cond`` (a contacts.robot.RobotCondition; its friction
        factor goes to the geometry).  The nominal response time keeps ``None`` when it
        equals 80 dt, so that nominal models are built exactly as before."""
        tau = None if cond.response_time == 80 * self.dt else cond.response_time
        return replace(self, latency=cond.latency, response_time=tau,
                       rot_factor=cond.damping_length_factor, tilt_noise=cond.tilt_noise)

    def replace(self, **kw) -> SimSettings:
        return replace(self, **kw)


def settings_from_spec(spec) -> SimSettings:
    """Validate ``spec.extra['simulation']`` (display units) into SimSettings (SI)."""
    raw = spec.extra.get("simulation", {}) or {}
    if not isinstance(raw, dict):
        raise InputError("simulation", raw, "must be a mapping")
    for k in raw:
        if k not in USER_KEYS:
            raise InputError(f"simulation.{k}", raw[k], f"unknown key (allowed: {', '.join(USER_KEYS)})")
    out = {}
    for k, v in raw.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise InputError(f"simulation.{k}", v, "must be a finite number > 0")
        out[k] = float(v)
    if "stall_speed" in out:
        out["stall_speed"] *= spec.scale
    if "speed" in out:
        out["speed"] *= spec.scale
    if out.get("dt", 1e-4) > 1e-3:
        raise InputError("simulation.dt", out["dt"], "must be <= 1e-3 s (contacts are not resolved)")
    from contacts.controller import controller_values

    ctrl = controller_values(spec)  # metres; bad input raises InputError
    if "rotational_damping_length" in ctrl:
        out["rot_length"] = ctrl["rotational_damping_length"]
    if "compliance_centre" in ctrl:
        out["centre"] = ctrl["compliance_centre"] - spec.L
    from contacts.robot import robot_from_spec

    robot = robot_from_spec(spec)
    out["sensing_period"] = robot.sensing_period
    s = SimSettings(**out).with_robot(robot.nominal())
    if s.sensing_period < s.dt:
        raise InputError("robot.sensing_period", s.sensing_period, f"must be >= simulation.dt ({s.dt} s)")
    if s.ramp >= s.timeout:
        raise InputError("simulation.ramp", s.ramp, f"must be shorter than timeout ({s.timeout} s)")
    return s
