"""Drive one simulated trial: apply a (multi-step) wrench strategy to the peg.

The wrench of a step is given in the peg frame, per unit force: the force
direction ``f`` (unit 3-vector) and ``M/F`` (3-vector, metres) about the
force point (the peg-frame origin, on the axis at L above the tip).  Planar
wrenches (alpha, M/F) map to ``f = (sin alpha, 0, -cos alpha)`` and a torque
``-M/F`` about the body y axis (a CCW moment in the x'-y' plane is a
rotation about world -y, see :mod:`planner.feasibility.sim.geometry`).

Two equivalent ways of applying it, both evaluated at the pose of the step
being integrated, so the wrench follows the peg exactly:

* ``per_step=True`` (reference): every step the wrench is rotated into world
  coordinates with the pose that ``mj_step1`` has just computed and written
  to ``xfrc_applied`` before ``mj_step2`` integrates (one Python round trip
  per step);
* default: a MuJoCo ``general`` actuator with a *site* transmission at the
  force point whose ``gear`` is the 6-D wrench in the site (= peg) frame;
  MuJoCo maps it to joint forces through the site Jacobian inside every
  step's forward pass, the same computation as the rotated ``xfrc_applied``
  (the suite compares the two trajectories).  ``ctrl`` carries the load
  ramp.  Between the 1 ms records the model is advanced with
  ``mj_step(nstep)``, without Python callbacks.

The load is ramped in linearly over ``settings.ramp`` (updated every step
during the ramp in both modes).

A multi-step strategy switches on a *state* condition, never on time: a
step ends when its ``until`` condition holds (depth reached, or a named set
of contacts present).
"""

from __future__ import annotations

import enum
import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from contacts import ids
from contacts.spatial.rotation import rpy_matrix
from planner.feasibility.sim.geometry import (  # noqa: F401  (the outcome tests, re-exported)
    bottom_corners,
    corner_in_opening,
    corners_inside_opening,
    depth,
    penetration,
)
from planner.feasibility.sim.model import Geometry
from planner.feasibility.sim.settings import SimSettings
from planner.policy.runtime import Command, Policy, rim_depth
from planner.policy.steps import SwitchCondition, SwitchKind, WrenchStep  # noqa: F401  (re-exported)

PENETRATION_TRIGGER = 0.025  # fraction of the clearance (see Driver.run)


class TrialStatus(enum.StrEnum):
    """How a simulated run ended (``stalled`` is reported as ``timeout``)."""

    INSERTED = "inserted"
    JAMMED = "jammed"
    STALLED = "stalled"
    CONTACT_LOST = "contact lost"
    TIMEOUT = "timeout"


@dataclass(frozen=True)
class SimContact:
    """A MuJoCo contact of the peg, in the peg frame: point (m), unit normal of the force
    on the peg, the hole geom, and its name (peg element - hole element)."""

    point: np.ndarray
    normal: np.ndarray
    hole_geom: str
    name: str


@dataclass
class Trace:
    t: list[float] = field(default_factory=list)
    depth: list[float] = field(default_factory=list)
    step: list[int] = field(default_factory=list)
    # (lean_x, lean_y) of the true pose, rad (atan2(a_x, a_z), atan2(a_y, a_z)): what the
    # 3-D switches read, for the plan's lean figure (run(trace_lean=True) only)
    lean: list[tuple[float, float]] = field(default_factory=list)


@dataclass
class RunResult:
    status: TrialStatus
    time: float
    depth: float
    step_index: int
    p: np.ndarray
    R: np.ndarray
    contacts: list[SimContact]
    trace: Trace
    max_penetration: float  # from the solver-independent geometric check, m
    nsteps: int
    recoveries: int = 0  # recovery moves the policy began (planner.policy.steps.Recovery)


def peg_pose(model, data, body: int) -> tuple[np.ndarray, np.ndarray]:
    return data.xpos[body].copy(), data.xmat[body].reshape(3, 3).copy()


def peg_contacts(model, data, geom: Geometry, body: int, peg_geom: int) -> list[SimContact]:
    import mujoco

    p, R = peg_pose(model, data, body)
    out = []
    for i in range(data.ncon):
        c = data.contact[i]
        if c.geom1 != peg_geom and c.geom2 != peg_geom:
            continue
        if c.dist > 1e-9 + 2 * model.geom_margin[peg_geom]:
            continue
        n = c.frame[:3].copy()
        # MuJoCo's normal points from geom1 to geom2: the force on geom2 is along +n.
        other = c.geom1 if c.geom2 == peg_geom else c.geom2
        if c.geom1 == peg_geom:
            n = -n
        pt = R.T @ (c.pos - p)
        nl = R.T @ n
        hname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, other)
        out.append(SimContact(pt, nl, hname, contact_name(geom, pt, c.pos, hname)))
    return out


def contact_name(geom: Geometry, pt_peg: np.ndarray, pt_world: np.ndarray, hole_geom: str) -> str:
    """Element names of a contact (thesis names where they exist).

    Peg: a bottom corner (planar VL/VR, spatial V+-), the bottom face FB, or a
    side face.  Hole: the rim corner (planar CL/CR), a wall, or a top surface.
    """
    hx, hy = geom.peg_half
    # Contact points lie within the penetration (a few um) of both surfaces.
    tol = max(0.08 * geom.clearance, 2e-6)
    on_bottom = abs(pt_peg[2] + geom.L) < tol
    xs = "L" if pt_peg[0] < 0 else "R"
    at_x = abs(abs(pt_peg[0]) - hx) < tol
    rim = abs(pt_world[2]) < tol
    if geom.kind == "planar":
        peg = f"V{xs}" if (on_bottom and at_x) else ("FB" if on_bottom else f"F{xs}")
        side = "L" if hole_geom == "wall_left" else "R"
        if hole_geom == "base":
            hole = "B"
        elif rim and abs(pt_world[0] - (0.0 if side == "L" else geom.opening[0])) < tol:
            hole = f"C{side}"
        elif rim:
            hole = f"T{side}"
        else:
            hole = f"W{side}"
        return ids.format_contact(peg, hole)  # one id syntax (contacts.ids)
    # Spatial: the element names of contacts.elements, "<peg element>/<hole element>".
    at_y = abs(abs(pt_peg[1]) - hy) < tol
    sx = "-" if pt_peg[0] < 0 else "+"
    sy = "-" if pt_peg[1] < 0 else "+"
    if on_bottom:
        peg = f"V{sx}{sy}" if (at_x and at_y) else (f"BEy{sy}" if at_y else (f"BEx{sx}" if at_x else "Fb"))
    else:
        peg = f"SE{sx}{sy}" if (at_x and at_y) else (f"Fx{sx}" if at_x else f"Fy{sy}")
    lp, wp = geom.opening
    x, y = pt_world[0], pt_world[1]
    ex = "0" if abs(x) < tol else ("l" if abs(x - lp) < tol else None)
    ey = "0" if abs(y) < tol else ("w" if abs(y - wp) < tol else None)
    if hole_geom == "base":
        hole = "B"
    elif rim and ex and ey:
        hole = f"C{ex}{ey}"
    elif rim and ey and 0 <= x <= lp:
        hole = f"TEy{ey}"
    elif rim and ex and 0 <= y <= wp:
        hole = f"TEx{ex}"
    elif rim:
        hole = "T"
    else:
        hole = f"Sx{ex}" if ex else (f"Sy{ey}" if ey else "S")
    return f"{peg}/{hole}"


class Driver:
    """One model, reused across trials (``reset`` between them)."""

    def __init__(self, geom: Geometry, settings: SimSettings):
        import mujoco

        from planner.feasibility.sim.model import build_model

        self.mj = mujoco
        self.geom = geom
        self.settings = settings
        self.model = build_model(geom, settings)
        self.data = mujoco.MjData(self.model)
        self.body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "peg")
        self.peg_geom = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, "peg")
        self.act = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, "wrench")

    def set_pose(self, p: np.ndarray, R: np.ndarray) -> None:
        mj, d = self.mj, self.data
        mj.mj_resetData(self.model, d)
        # The rotation joint sits at the compliance centre c (body frame (0, 0, centre)); the
        # slides then carry the body origin to q + c - R c, so q = p - c + R c.
        cz = self.settings.centre
        p = np.asarray(p, float) - np.array([0.0, 0.0, cz]) + cz * np.asarray(R)[:, 2]
        if self.geom.kind == "planar":
            d.qpos[:] = [p[0], p[2], math.atan2(R[0, 2], R[0, 0])]
        else:
            quat = np.zeros(4)
            mj.mju_mat2Quat(quat, np.ascontiguousarray(R).reshape(9))
            d.qpos[:3] = p
            d.qpos[3:7] = quat
        mj.mj_forward(self.model, d)

    # -- the engine primitives the run loop calls (planner.feasibility.sim.drake.engine has
    # the same ones on Drake) ----------------------------------------------------------------
    name = "mujoco"
    per_step_supported = True

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The force point (world, m) and the peg axes (columns of R) now."""
        return peg_pose(self.model, self.data, self.body)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def set_gear(self, gear: np.ndarray) -> None:
        """The wrench in the peg frame (N, N m about the force point) at full load: the site
        actuator's gear (ctrl carries the load)."""
        self.model.actuator_gear[self.act][:] = gear

    def step(self, k: int, load: float) -> None:
        """Advance ``k`` time steps with the wrench at ``load`` (the ramp's fraction)."""
        self.data.ctrl[self.act] = load
        self.mj.mj_step(self.model, self.data, k)

    def step_per_step(self, Wp: np.ndarray, ramp: float) -> None:
        """The reference mode: one step with the wrench ``Wp`` (peg frame, columns force and
        moment) rotated into the world at the pose ``mj_step1`` has just computed."""
        mj, m, d, body = self.mj, self.model, self.data, self.body
        mj.mj_step1(m, d)
        r = d.time / ramp
        w = d.xmat[body].reshape(3, 3) @ (Wp * r if r < 1.0 else Wp)
        d.xfrc_applied[body] = w.T.ravel()
        mj.mj_step2(m, d)

    def in_contact(self) -> bool:
        return self.data.ncon > 0

    def deep_contact(self, trigger: float) -> bool:
        """Whether a contact overlaps by more than ``-trigger`` (m; trigger < 0)."""
        d = self.data
        return bool(d.ncon and d.contact.dist[:d.ncon].min() < trigger)

    def contacts(self) -> list[SimContact]:
        """The peg's contacts now (peg frame, named by :func:`contact_name`)."""
        return peg_contacts(self.model, self.data, self.geom, self.body, self.peg_geom)

    def touching_contacts(self) -> list[SimContact]:
        """The contacts of a pose that touches without overlap (a start): MuJoCo reports
        them (margin 0, distance 0)."""
        return self.contacts()

    def run(self, steps: list[WrenchStep], goal_depth: float, *, record_dt: float | None = None,
            check_penetration: bool = True, certify=None, per_step: bool = False,
            penetration_every: int = 10, switch_every: int = 2, stall_every: int = 5,
            noise_seed=None, trace_lean: bool = False) -> RunResult:
        """Integrate until inserted, jammed, contact lost or timeout.

        ``certify(contacts, step)`` is called when the peg has stopped moving
        (``stall_time`` below ``stall_speed``); when it returns True the run
        ends as "jammed", otherwise it goes on.  Without it a stop ends the run
        as "stalled".  Every ``record_dt`` the depth is recorded and the
        outcome tests run; the solver-independent penetration check runs at every
        record where MuJoCo's collision detection reports a contact overlapping by
        more than ``PENETRATION_TRIGGER`` of the clearance (a trigger only: the
        depth recorded is the geometric one) and, whatever MuJoCo reports, every
        ``penetration_every`` records; a step's switch condition
        is tested every ``switch_every`` records, the stop (over the last
        ``stall_time``) every ``stall_every`` records.

        The robot (``settings``): records come every ``sensing_period`` unless
        ``record_dt`` is given; every wrench change decided at a record (a switch, a
        continuous rule's update) takes effect ``latency`` later; the rotation the
        switches and rules read is the sensed one, turned by Gaussian noise of
        ``tilt_noise`` (rad, std) about the world's horizontal axes (planar: the hinge),
        drawn at every record from ``numpy.random.default_rng(noise_seed)``.  ``trace_lean``
        also records the lean components in the trace (the plan's lean figure; trials do
        not need them).
        """
        return run_strategy(self, steps, goal_depth, record_dt=record_dt,
                            check_penetration=check_penetration, certify=certify, per_step=per_step,
                            penetration_every=penetration_every, switch_every=switch_every,
                            stall_every=stall_every, noise_seed=noise_seed, trace_lean=trace_lean)


def run_strategy(eng, steps: list[WrenchStep], goal_depth: float, *, record_dt: float | None = None,
                 check_penetration: bool = True, certify=None, per_step: bool = False,
                 penetration_every: int = 10, switch_every: int = 2, stall_every: int = 5,
                 noise_seed=None, trace_lean: bool = False) -> RunResult:
    """:meth:`Driver.run` on any engine ``eng`` with the primitives of :class:`Driver`
    (MuJoCo) or :class:`planner.feasibility.sim.drake.engine.DrakeEngine`: one run loop, one
    policy runtime and one set of outcome tests whatever the physics."""
    if per_step and not eng.per_step_supported:
        raise ValueError(f"per_step is a MuJoCo reference mode, not available on {eng.name}")
    record_dt = eng.settings.sensing_period if record_dt is None else record_dt
    loop = _RunLoop(eng, list(steps), goal_depth, record_dt, check_penetration=check_penetration,
                    certify=certify, per_step=per_step, penetration_every=penetration_every,
                    switch_every=switch_every, stall_every=stall_every, noise_seed=noise_seed,
                    trace_lean=trace_lean)
    status = loop.integrate()
    p, R = eng.pose()
    return RunResult(status, eng.time, depth(eng.geom, p, R), loop.k_step, p, R, eng.contacts(),
                     loop.trace, loop.max_pen, loop.n, loop.policy.recoveries)


@dataclass(frozen=True)
class _Cadence:
    """A run's step counts (of ``settings.dt``) and thresholds: steps per record, the
    timeout and the ramp; records per stall window and per contact-loss window; the
    stall distance and the penetration trigger (a contact distance, m)."""

    every: int
    nmax: int
    nramp: int
    nstall: int
    nlost: int
    still: float
    trigger: float

    @staticmethod
    def of(s: SimSettings, g: Geometry, record_dt: float, slowest: float = 1.0) -> _Cadence:
        """The cadence of settings ``s`` on geometry ``g`` with records every ``record_dt``;
        ``slowest``: the smallest force fraction of the run's steps: a step at a fraction of
        the force moves that much slower, so the timeout is that much longer and the stall
        speed that much lower (else a slow step would read as a stall or a timeout)."""
        return _Cadence(every=max(1, round(record_dt / s.dt)), nmax=int(round(s.timeout / (s.dt * slowest))),
                        nramp=int(math.ceil(s.ramp / s.dt)),
                        nstall=max(1, round(s.stall_time / record_dt)),
                        nlost=max(1, round(s.lost_time / record_dt)),
                        still=s.stall_speed * slowest * s.stall_time,
                        trigger=-PENETRATION_TRIGGER * g.clearance)


class _RunLoop:
    """One :meth:`Driver.run` under way: the step being applied and its wrench, the stall
    window, the trace, and the step and record counts."""

    def __init__(self, eng, steps: list[WrenchStep], goal_depth: float, record_dt: float, *,
                 check_penetration: bool, certify: Callable[[list[SimContact], WrenchStep], bool] | None,
                 per_step: bool, penetration_every: int, switch_every: int, stall_every: int,
                 noise_seed=None, trace_lean: bool = False):
        self.eng = eng  # the engine (Driver, DrakeEngine): pose, step, set_gear, contacts
        self.s, self.g = eng.settings, eng.geom
        self.F = self.s.force
        self.F_now = self.F  # the current step's force (fraction × F)
        self.cad = _Cadence.of(self.s, self.g, record_dt, min((st.fraction for st in steps), default=1.0))
        self.goal_depth = goal_depth
        self.check_penetration, self.certify, self.per_step = check_penetration, certify, per_step
        self.penetration_every, self.switch_every = penetration_every, switch_every
        self.stall_every = stall_every
        self.trace = Trace()
        self.trace_lean = trace_lean
        # wrench changes not yet in effect: (step count they take effect at, gear, Wp)
        self.pending: deque = deque()
        self.nlat = int(round(self.s.latency / self.s.dt))
        self.noise = (np.random.default_rng(noise_seed) if self.s.tilt_noise > 0 else None)
        self.loc = bottom_corners(self.g)
        # the strategy runs as the robot runs it (planner.policy.runtime); the start pose is
        # read exactly (the noise is the sensing's, from the first record on)
        self.policy = Policy(steps, self.loc)
        if per_step:
            eng.set_gear(np.zeros(6))
        p0, R0 = eng.pose()
        self._issue(self.policy.start(p0, R0, self._contact_names), now=True)
        self.hist_p: list[np.ndarray] = []
        self.hist_R: list[np.ndarray] = []
        self.no_contact = 0
        self.max_pen = 0.0
        self.n = 0
        self.nrec = 0
        self.ls = self.g.length_scale

    @property
    def k_step(self) -> int:
        """The index (0-based) of the step being applied."""
        return self.policy.k

    def _issue(self, cmd: Command, now: bool = False) -> None:
        """A command of the policy: its force fraction, then its wrench."""
        self.F_now = self.F * cmd.fraction
        self._command(cmd.force, cmd.moment, now)

    def _contact_names(self) -> set[str]:
        return {c.name for c in self._contacts()}

    def _command(self, f, m, now: bool = False) -> None:
        """Command the wrench (f, M/F) in the peg frame: in effect now, or after the latency."""
        # Columns: force and moment in the peg frame; one 3x3 @ 3x2 product per step.
        gear = np.concatenate([f, m]) * self.F_now
        Wp = np.column_stack([f, m]) * self.F_now
        if now or self.nlat == 0:
            self._apply(gear, Wp)
        else:
            self.pending.append((self.n + self.nlat, gear, Wp))

    def _apply(self, gear: np.ndarray, Wp: np.ndarray) -> None:
        if not self.per_step:
            self.eng.set_gear(gear)
        self.Wp = Wp

    def _due(self) -> int:
        """Apply the commands whose latency has passed; the steps until the next one."""
        while self.pending and self.pending[0][0] <= self.n:
            _, gear, Wp = self.pending.popleft()
            self._apply(gear, Wp)
        return self.pending[0][0] - self.n if self.pending else 1 << 62

    def _sensed_rotation(self, R: np.ndarray) -> np.ndarray:
        """The rotation the robot senses now."""
        if self.noise is None:
            return R
        return sensed_rotation(R, self.noise, self.s.tilt_noise, self.g.kind == "planar")

    def integrate(self) -> str:
        """Step and record until an outcome is reached; the outcome ("timeout" if none)."""
        c = self.cad
        while self.n < c.nmax:
            self._advance()
            if self.n % c.every:
                continue
            status = self._record()
            if status is not None:
                return status
        return TrialStatus.TIMEOUT

    def _advance(self) -> None:
        """One step (per-step wrench, or during the ramp), else the steps up to the next record."""
        eng, s, c = self.eng, self.s, self.cad
        until_due = self._due()
        if self.per_step:
            eng.step_per_step(self.Wp, s.ramp)
            self.n += 1
        elif self.n < c.nramp:
            eng.step(1, min(1.0, eng.time / s.ramp))
            self.n += 1
        else:
            k = min(c.every - self.n % c.every, c.nmax - self.n, until_due)
            eng.step(k, 1.0)
            self.n += k

    def _record(self) -> str | None:
        """A record: the trace, the penetration check and the outcome tests; the outcome
        reached, if any."""
        self.nrec += 1
        eng, g = self.eng, self.g
        p, R = eng.pose()
        dep = rim_depth(p, R, self.loc)
        Rs = self._sensed_rotation(R)
        cmd = self.policy.continuous(Rs)
        if cmd is not None:
            self._issue(cmd)
        now = eng.time
        self.trace.t.append(now)
        self.trace.depth.append(dep)
        self.trace.step.append(self.k_step)
        if self.trace_lean:
            self.trace.lean.append((math.atan2(R[0, 2], R[2, 2]), math.atan2(R[1, 2], R[2, 2])))
        if self.check_penetration and (self.nrec % self.penetration_every == 0
                                       or eng.deep_contact(self.cad.trigger)):
            self.max_pen = max(self.max_pen, penetration(g, p, R))
        # Inserted only when the goal depth is reached with every bottom corner below the
        # rim inside the opening: depth alone would count a peg that slipped off the block.
        if dep >= self.goal_depth and corners_inside_opening(g, p, R, self.loc):
            return TrialStatus.INSERTED
        self._switch(p, Rs, dep)
        if now > self.s.ramp:
            self._watch(p, Rs, now, dep)
            return self._lost_or_stopped(p, R)
        return None

    def _watch(self, p: np.ndarray, R: np.ndarray, now: float, dep: float) -> None:
        """The policy watches for a stop short of the hole (its recovery); a recovery that
        begins starts the stall window anew, as a switch does."""
        self._begin_step(self.policy.watch(p, R, now, dep, self._contact_names))

    def _contacts(self) -> list[SimContact]:
        """The peg's contacts now."""
        return self.eng.contacts()

    def _switch(self, p: np.ndarray, R: np.ndarray, dep: float) -> None:
        """The next step begins when the current step's switch condition holds (the
        policy's test, at the sensed rotation ``R``)."""
        pol = self.policy
        # A tilt switch is tested at every record: the turn it ends is fast, and the
        # latency (one record) is what the planner's push states allow for.  The others
        # every switch_every records: contact naming costs, and they end slow motions.
        if not pol.can_switch or not (
                self.nrec % self.switch_every == 0 or pol.switch_kind == "tilt"):
            return
        self._begin_step(pol.switch(p, R, self._contact_names, depth=dep))

    def _begin_step(self, cmd: Command | None) -> None:
        """A step (or a recovery move) the policy began: its command issued and the stall
        window started anew, since a stop is judged within one step."""
        if cmd is not None:
            self._issue(cmd)
            self.hist_p.clear()
            self.hist_R.clear()

    def _lost_or_stopped(self, p: np.ndarray, R: np.ndarray) -> str | None:
        """After the ramp: "contact lost", or the outcome of a stop over the stall window."""
        c = self.cad
        # Contact is lost only when the peg has left the hole region: no contact and
        # no bottom corner below the rim inside the opening.  A peg free inside the
        # clearance, or dropping into the hole past a rim corner, is moving on, not
        # lost.  Below the rim outside the opening is off the block (a peg pushed across
        # the top face and over its edge): lost, not a creep until the timeout.  (The
        # hole's geoms are all static: every contact is the peg's.)
        has = self.eng.in_contact() or corner_in_opening(self.g, p, R, self.loc)
        self.no_contact = 0 if has else self.no_contact + 1
        if self.no_contact >= c.nlost:
            return TrialStatus.CONTACT_LOST
        hist_p, hist_R = self.hist_p, self.hist_R
        hist_p.append(p)
        hist_R.append(R)
        if len(hist_p) > c.nstall:
            hist_p.pop(0)
            hist_R.pop(0)
        if len(hist_p) == c.nstall and self.nrec % self.stall_every == 0:
            return self._stopped()
        return None

    def _stopped(self) -> str | None:
        """Over a full stall window: "stalled" (no certifier) or "jammed" (certified) when
        the peg has not moved; a stop the certifier refuses starts a new window."""
        hist_p, hist_R = self.hist_p, self.hist_R
        moved = np.linalg.norm(hist_p[-1] - hist_p[0])
        turned = np.linalg.norm(hist_R[-1] - hist_R[0]) * self.ls
        if max(moved, turned) < self.cad.still:
            if self.certify is None:
                return TrialStatus.STALLED
            cts = self._contacts()
            if self.certify(cts, self.policy.current):
                return TrialStatus.JAMMED
            hist_p.clear()
            hist_R.clear()
        return None


def sensed_rotation(R: np.ndarray, rng: np.random.Generator, sigma: float, planar: bool) -> np.ndarray:
    """R turned by Gaussian noise of std ``sigma`` (rad) about world y, and about world x
    too unless ``planar`` (the planar peg turns about its hinge, world y, only)."""
    sx, sy = rng.normal(0.0, sigma, size=2)
    return rpy_matrix(0.0 if planar else float(sx), float(sy), 0.0) @ R
